add_library(motionkit_report src/plot.cpp src/html.cpp src/report_data.cpp src/figures.cpp src/report.cpp
            src/conditions.cpp src/trial_list.cpp)
add_library(motionkit::report ALIAS motionkit_report)
set_target_properties(motionkit_report PROPERTIES EXPORT_NAME report)
target_include_directories(motionkit_report PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_options(motionkit_report PRIVATE -Wall -Wextra -Wpedantic)
find_package(ZLIB REQUIRED)
target_link_libraries(motionkit_report PUBLIC motionkit::analysis PRIVATE ZLIB::ZLIB Threads::Threads)
