# One libFuzzer harness per reader: fuzz/<target>_fuzz.cpp defines LLVMFuzzerTestOneInput.
#  - MOTIONKIT_FUZZ=ON (clang): motionkit_fuzz_<target>, linked with libFuzzer's main
#    (-fsanitize=fuzzer), and motionkit_fuzz_seeds, which writes the seed corpora
#    (scripts/fuzz runs them);
#  - MOTIONKIT_BUILD_TESTS=ON (any compiler): motionkit_fuzz_<target>_replay, the same harness
#    with replay_main.cpp's main, and the test fuzz.regressions.<target>, which replays every
#    file of fuzz/regressions/<target>/ (under ASan + UBSan in the MOTIONKIT_SANITIZE tree).
set(MOTIONKIT_FUZZ_TARGETS csv sheet trc svc c3d mat results ini bids)

# The CLI's option parsing (tools/cli.cpp, tools/stages.cpp) for the ini harness and the seeds,
# with commands.cpp standing in for tools/main.cpp's command table.
add_library(motionkit_fuzz_cli STATIC ${PROJECT_SOURCE_DIR}/tools/cli.cpp ${PROJECT_SOURCE_DIR}/tools/console.cpp ${PROJECT_SOURCE_DIR}/tools/stages.cpp
            commands.cpp)
target_include_directories(motionkit_fuzz_cli PUBLIC ${PROJECT_SOURCE_DIR}/tools)
target_link_libraries(motionkit_fuzz_cli PUBLIC motionkit::analysis Boost::program_options)

add_library(motionkit_fuzz_support STATIC fuzz_support.cpp)
target_include_directories(motionkit_fuzz_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(motionkit_fuzz_support PUBLIC motionkit::analysis)

function(motionkit_fuzz_harness target executable)
  add_executable(${executable} ${target}_fuzz.cpp ${ARGN})
  target_link_libraries(${executable} PRIVATE motionkit_fuzz_support)
  target_compile_options(${executable} PRIVATE -Wall -Wextra -Wpedantic)
  if(target STREQUAL "ini")
    target_link_libraries(${executable} PRIVATE motionkit_fuzz_cli)
  endif()
endfunction()

if(MOTIONKIT_FUZZ)
  foreach(target IN LISTS MOTIONKIT_FUZZ_TARGETS)
    motionkit_fuzz_harness(${target} motionkit_fuzz_${target})
    target_link_options(motionkit_fuzz_${target} PRIVATE -fsanitize=fuzzer)
  endforeach()
  add_executable(motionkit_fuzz_seeds make_seeds.cpp ${PROJECT_SOURCE_DIR}/tests/support/c3d_writer.cpp)
  target_include_directories(motionkit_fuzz_seeds PRIVATE ${PROJECT_SOURCE_DIR}/tests)
  target_link_libraries(motionkit_fuzz_seeds PRIVATE motionkit_fuzz_cli motionkit::datasets PkgConfig::MATIO)
  add_custom_target(motionkit_fuzz_all)
  foreach(target IN LISTS MOTIONKIT_FUZZ_TARGETS)
    add_dependencies(motionkit_fuzz_all motionkit_fuzz_${target})
  endforeach()
  add_dependencies(motionkit_fuzz_all motionkit_fuzz_seeds)
endif()

if(MOTIONKIT_BUILD_TESTS)
  foreach(target IN LISTS MOTIONKIT_FUZZ_TARGETS)
    motionkit_fuzz_harness(${target} motionkit_fuzz_${target}_replay replay_main.cpp)
    add_test(NAME fuzz.regressions.${target}
             COMMAND motionkit_fuzz_${target}_replay ${CMAKE_CURRENT_SOURCE_DIR}/regressions/${target})
    set_tests_properties(fuzz.regressions.${target} PROPERTIES TIMEOUT 300
                         ENVIRONMENT "LSAN_OPTIONS=suppressions=${CMAKE_CURRENT_SOURCE_DIR}/lsan.supp:print_suppressions=0")
  endforeach()
endif()
