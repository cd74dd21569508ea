# Programs that use motionkit as an installed package: configure with
#   cmake -S examples -B build-examples -DCMAKE_PREFIX_PATH=<motionkit's install prefix>
# (scripts/test does this against a fresh install and runs each program).
cmake_minimum_required(VERSION 3.20)
project(motionkit_examples LANGUAGES CXX)

find_package(motionkit 0.1 REQUIRED)

add_executable(smooth_signal smooth_signal.cpp)
target_link_libraries(smooth_signal PRIVATE motionkit::analysis)

add_executable(analyse_trial analyse_trial.cpp)
target_link_libraries(analyse_trial PRIVATE motionkit::analysis motionkit::datasets)

add_executable(read_results read_results.cpp)
target_link_libraries(read_results PRIVATE motionkit::analysis)
