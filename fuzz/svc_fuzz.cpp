// SVC pen-tablet files (motionkit/io/svc.hpp) through read_svc, with the time unit, the unit,
// --scale and the unit conversion picked from the input's hash.

#include "fuzz_support.hpp"
#include "motionkit/io/svc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const char* const time_units[] = {"", "", "s", "ms"};
  static const char* const units[] = {"", "", "device", "mm"};
  static const double scales[] = {0.0, 0.0, 200.0, 1e-300};
  static const char* const to_units[] = {"", "", "m", "cm"};
  ReadOptions options;
  options.time_unit = fuzz::pick(h, time_units);
  options.unit = fuzz::pick(h, units);
  options.scale = fuzz::pick(h, scales);
  options.to_unit = fuzz::pick(h, to_units);
  fuzz::note("time-unit '" + options.time_unit + "' unit '" + options.unit + "' scale " + format_number(options.scale) +
             " to-unit '" + options.to_unit + "'");
  const auto path = fuzz::write_input(data, size, "input.svc");
  fuzz::expect_errors_only("svc", [&] { fuzz::check_result("svc", read_svc(path, options)); });
  return 0;
}
