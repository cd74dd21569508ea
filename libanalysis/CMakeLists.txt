add_library(motionkit_analysis
  src/core/error.cpp
  src/core/trial.cpp
  src/core/units.cpp
  src/core/json.cpp
  src/core/table.cpp
  src/core/parallel.cpp
  src/core/statistics.cpp
  src/core/memory.cpp
  src/core/shapes.cpp
  src/io/text.cpp
  src/io/csv.cpp
  src/io/metadata.cpp
  src/io/mat.cpp
  src/io/svc.cpp
  src/io/trc.cpp
  src/io/c3d.cpp
  src/io/bids.cpp
  src/io/names.cpp
  src/io/hdf5_driver.cpp
  src/io/output.cpp
  src/io/hdf5_handle.cpp
  src/io/hdf5_untrusted.cpp
  src/io/compound_table.cpp
  src/io/results.cpp
  src/io/results_reader.cpp
  src/io/results_writer.cpp
  src/io/derive.cpp
  src/io/reader.cpp
  src/models/minimum_jerk.cpp
  src/models/macc.cpp
  src/smoothing/ja_system.cpp
  src/smoothing/ja_banded.cpp
  src/smoothing/ja_banded_symbol.cpp
  src/smoothing/ja_banded_cascade.cpp
  src/smoothing/ja_banded_corner.cpp
  src/smoothing/ja_banded_refine.cpp
  src/smoothing/ja_banded_kinematics.cpp
  src/smoothing/ja_ends.cpp
  src/smoothing/ja.cpp
  src/smoothing/lambda_selection.cpp
  src/smoothing/lambda_tradeoff.cpp
  src/smoothing/comparison_fir.cpp
  src/smoothing/smoother.cpp
  src/smoothing/filtering.cpp
  src/smoothing/baselines.cpp
  src/segmentation/segmentation.cpp
  src/fitting/fitting.cpp
  src/fitting/minimum_jerk_fit.cpp
  src/fitting/macc_fit.cpp
  src/fitting/levenberg_marquardt.cpp
  src/fitting/submovements.cpp
  src/fitting/movement_fits.cpp
  src/regeneration/closed_form.cpp
  src/regeneration/regenerate.cpp
  src/regeneration/rtjamg.cpp
  src/regeneration/benchmark.cpp
  src/generators/generator.cpp
  src/generators/gmm.cpp
  src/generators/promp.cpp
  src/generators/tpgmm.cpp
  src/generators/clfdm.cpp
  src/generators/dmp.cpp
  src/invariants/invariants.cpp
  src/fitts/fitts.cpp
  src/fitts/fitts_movement.cpp
  src/io/fitts_table.cpp
  src/quality/quality.cpp
  src/pipeline/pipeline.cpp
)
add_library(motionkit::analysis ALIAS motionkit_analysis)
set_target_properties(motionkit_analysis PROPERTIES EXPORT_NAME analysis)
target_include_directories(motionkit_analysis
  PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_compile_definitions(motionkit_analysis PUBLIC MOTIONKIT_VERSION="${PROJECT_VERSION}")
target_compile_options(motionkit_analysis PRIVATE -Wall -Wextra -Wpedantic)
target_link_libraries(motionkit_analysis
  PUBLIC Eigen3::Eigen
  PRIVATE ${HDF5_C_LIBRARIES} PkgConfig::MATIO Ceres::ceres Threads::Threads)
target_compile_features(motionkit_analysis PUBLIC cxx_std_20)
target_include_directories(motionkit_analysis SYSTEM PRIVATE ${HDF5_C_INCLUDE_DIRS})
target_compile_definitions(motionkit_analysis PRIVATE ${HDF5_C_DEFINITIONS})
