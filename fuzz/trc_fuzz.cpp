// TRC marker files (motionkit/io/trc.hpp) through read_trc, with the marker selection and
// the unit override and conversion picked from the input's hash.

#include "fuzz_support.hpp"
#include "motionkit/io/trc.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const char* const markers[] = {"", "", "RFHD", "genou1_NewMarker1"};
  static const char* const units[] = {"", "", "mm", "m"};
  static const char* const to_units[] = {"", "", "m", "cm"};
  ReadOptions options;
  const std::string marker = fuzz::pick(h, markers);
  if (!marker.empty()) options.markers.push_back(marker);
  options.unit = fuzz::pick(h, units);
  options.to_unit = fuzz::pick(h, to_units);
  fuzz::note("marker '" + marker + "' unit '" + options.unit + "' to-unit '" + options.to_unit + "'");
  const auto path = fuzz::write_input(data, size, "input.trc");
  fuzz::expect_errors_only("trc", [&] { fuzz::check_result("trc", read_trc(path, options)); });
  return 0;
}
