find_package(GTest REQUIRED)
include(GoogleTest)

add_library(motionkit_test_support STATIC support/test_support.cpp support/c3d_writer.cpp)
target_include_directories(motionkit_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(motionkit_test_support PUBLIC motionkit::analysis GTest::gtest)
get_filename_component(MOTIONKIT_SHARED_DATASETS "${PROJECT_SOURCE_DIR}/../shared/datasets" ABSOLUTE)
target_compile_definitions(motionkit_test_support PUBLIC
  MOTIONKIT_SHARED_DATASETS="${MOTIONKIT_SHARED_DATASETS}"
  MOTIONKIT_BINARY="$<TARGET_FILE:motionkit>"
  MOTIONKIT_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
  MOTIONKIT_TEST_SUPPORT="${CMAKE_CURRENT_SOURCE_DIR}/support")

# One executable per test file; tests/<area>/<name>_test.cpp → motionkit_<area>_<name>_test.
function(motionkit_test source)
  get_filename_component(name ${source} NAME_WE)
  get_filename_component(dir ${source} DIRECTORY)
  get_filename_component(area ${dir} NAME)
  set(target motionkit_${area}_${name})
  add_executable(${target} ${source})
  target_link_libraries(${target} PRIVATE motionkit_test_support motionkit::datasets GTest::gtest_main ${ARGN})
  gtest_discover_tests(${target} DISCOVERY_TIMEOUT 60)
endfunction()

motionkit_test(core/trial_test.cpp)
motionkit_test(core/units_test.cpp)
motionkit_test(core/json_test.cpp)
motionkit_test(core/parallel_test.cpp)
motionkit_test(io/csv_test.cpp)
motionkit_test(io/metadata_test.cpp)
motionkit_test(io/trc_test.cpp)
motionkit_test(io/c3d_test.cpp)
motionkit_test(io/mat_test.cpp PkgConfig::MATIO)
motionkit_test(io/names_test.cpp)
motionkit_test(io/results_test.cpp)
motionkit_test(io/reader_test.cpp)
motionkit_test(models/minimum_jerk_test.cpp)
motionkit_test(models/macc_test.cpp)
motionkit_test(smoothing/ja_test.cpp)
motionkit_test(smoothing/lambda_selection_test.cpp)
motionkit_test(smoothing/smoother_test.cpp)
motionkit_test(smoothing/baselines_test.cpp)
motionkit_test(datasets/synthetic_test.cpp)
motionkit_test(segmentation/segmentation_test.cpp)
motionkit_test(fitting/minimum_jerk_fit_test.cpp)
motionkit_test(fitting/macc_fit_test.cpp)
motionkit_test(fitting/submovements_test.cpp)
motionkit_test(fitting/movement_fits_test.cpp)
motionkit_test(invariants/invariants_test.cpp)
motionkit_test(fitts/fitts_test.cpp)
motionkit_test(cli/cli_test.cpp)
add_dependencies(motionkit_cli_cli_test motionkit)
motionkit_test(cli/segment_fit_cli_test.cpp)
add_dependencies(motionkit_cli_segment_fit_cli_test motionkit)
motionkit_test(cli/invariants_fitts_cli_test.cpp)
add_dependencies(motionkit_cli_invariants_fitts_cli_test motionkit)
motionkit_test(cli/run_cli_test.cpp)
add_dependencies(motionkit_cli_run_cli_test motionkit)
motionkit_test(report/plot_test.cpp motionkit::report)
motionkit_test(report/report_test.cpp motionkit::report)
add_dependencies(motionkit_report_report_test motionkit)

# The report drawn in headless Chromium (Debian chromium; scripts/test installs it): every
# figure's plot area has coloured pixels, and a control page without data is flagged.
add_test(NAME Report.FiguresAreDrawnInChromium
         COMMAND /usr/bin/python3 ${CMAKE_CURRENT_SOURCE_DIR}/report/check_report.py $<TARGET_FILE:motionkit>
                 ${CMAKE_CURRENT_BINARY_DIR}/report-chromium)
set_tests_properties(Report.FiguresAreDrawnInChromium PROPERTIES SKIP_RETURN_CODE 77 TIMEOUT 600)
motionkit_test(regeneration/closed_form_test.cpp)
