// MATLAB .mat files (motionkit/io/mat.hpp) through read_mat, with the variable, the
// orientation and the rate picked from the input's hash.

#include "fuzz_support.hpp"
#include "motionkit/io/mat.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const char* const variables[] = {"", "", "demos", "data"};
  static const char* const orientations[] = {"auto", "auto", "rows", "columns"};
  static const double rates[] = {0.0, 0.0, 100.0};
  static const char* const time_units[] = {"s", "ms"};
  ReadOptions options;
  options.mat_variable = fuzz::pick(h, variables);
  options.mat_orientation = fuzz::pick(h, orientations);
  options.rate_hz = fuzz::pick(h, rates);
  options.time_unit = fuzz::pick(h, time_units);
  fuzz::note("variable '" + options.mat_variable + "' orientation " + options.mat_orientation + " rate " +
             std::to_string(options.rate_hz) + " time unit " + options.time_unit);
  const auto path = fuzz::write_input(data, size, "input.mat");
  fuzz::expect_errors_only("mat", [&] { fuzz::check_result("mat", read_mat(path, options)); });
  return 0;
}
