add_executable(motionkit_io_bench io_bench.cpp)
target_link_libraries(motionkit_io_bench PRIVATE motionkit::analysis motionkit::datasets benchmark::benchmark)
