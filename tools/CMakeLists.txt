add_executable(motionkit main.cpp cli.cpp console.cpp stages.cpp import.cpp info.cpp generate.cpp denoise.cpp segment.cpp fit.cpp invariants.cpp fitts.cpp run.cpp export.cpp report.cpp regenerate.cpp summary.cpp)
target_compile_options(motionkit PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(motionkit PRIVATE motionkit::analysis motionkit::datasets motionkit::report Boost::program_options
  glog::glog)
