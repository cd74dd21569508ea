add_executable(motionkit_io_bench io_bench.cpp)
target_link_libraries(motionkit_io_bench PRIVATE motionkit::analysis motionkit::datasets benchmark::benchmark)

add_executable(motionkit_ja_bench ja_bench.cpp)
target_link_libraries(motionkit_ja_bench PRIVATE motionkit::analysis benchmark::benchmark)

add_executable(motionkit_accuracy_bench accuracy_bench.cpp)
target_link_libraries(motionkit_accuracy_bench PRIVATE motionkit::analysis motionkit::datasets)

add_executable(motionkit_fit_bench fit_bench.cpp)
target_link_libraries(motionkit_fit_bench PRIVATE motionkit::analysis benchmark::benchmark)

add_executable(motionkit_fit_targets fit_targets.cpp)
target_link_libraries(motionkit_fit_targets PRIVATE motionkit::analysis motionkit::datasets)

add_executable(motionkit_rtjamg_bench rtjamg_bench.cpp)
target_link_libraries(motionkit_rtjamg_bench PRIVATE motionkit::analysis motionkit::datasets benchmark::benchmark)

add_executable(motionkit_generator_tuning generator_tuning.cpp)
target_link_libraries(motionkit_generator_tuning PRIVATE motionkit::analysis motionkit::datasets)

add_executable(motionkit_quality_bench quality_bench.cpp)
target_link_libraries(motionkit_quality_bench PRIVATE motionkit::analysis motionkit::datasets)

add_executable(motionkit_submovement_confusion submovement_confusion.cpp)
target_link_libraries(motionkit_submovement_confusion PRIVATE motionkit::analysis motionkit::datasets)
