// C3D files (motionkit/io/c3d.hpp) through read_c3d, with the marker selection, the unit
// override and conversion and the analog channels picked from the input's hash.

#include "fuzz_support.hpp"
#include "motionkit/io/c3d.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const char* const markers[] = {"", "", "M1", "RFHD"};
  static const char* const units[] = {"", "", "mm", "m"};
  static const char* const to_units[] = {"", "", "m", "cm"};
  static const char* const analog[] = {"", "", "all", "FZ1"};
  ReadOptions options;
  const std::string marker = fuzz::pick(h, markers);
  if (!marker.empty()) options.markers.push_back(marker);
  options.unit = fuzz::pick(h, units);
  options.to_unit = fuzz::pick(h, to_units);
  const std::string channel = fuzz::pick(h, analog);
  if (!channel.empty()) options.analog.push_back(channel);
  fuzz::note("marker '" + marker + "' unit '" + options.unit + "' to-unit '" + options.to_unit + "' analog '" + channel + "'");
  const auto path = fuzz::write_input(data, size, "input.c3d");
  fuzz::expect_errors_only("c3d", [&] { fuzz::check_result("c3d", read_c3d(path, options)); });
  return 0;
}
