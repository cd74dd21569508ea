// BIDS motion recordings (motionkit/io/bids.hpp) through read_bids. The input is one recording's
// files separated by lines "====": motion.tsv, channels.tsv, motion.json, events.tsv,
// scans.tsv (a part not given is an absent file); the tracked-point selection and the unit
// override and conversion are picked from the input's hash.

#include <string_view>
#include <vector>
#include <system_error>

#include "fuzz_support.hpp"
#include "motionkit/io/bids.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const char* const points[] = {"", "", "hand", "n/a"};
  static const char* const units[] = {"", "", "mm", "m"};
  static const char* const to_units[] = {"", "", "m", "cm"};
  ReadOptions options;
  const std::string point = fuzz::pick(h, points);
  if (!point.empty()) options.markers.push_back(point);
  options.unit = fuzz::pick(h, units);
  options.to_unit = fuzz::pick(h, to_units);
  fuzz::note("tracked point '" + point + "' unit '" + options.unit + "' to-unit '" + options.to_unit + "'");
  static const char* const names[] = {"sub-a_task-x_tracksys-k_motion.tsv", "sub-a_task-x_tracksys-k_channels.tsv",
                                      "sub-a_task-x_tracksys-k_motion.json", "sub-a_task-x_tracksys-k_events.tsv",
                                      "sub-a_scans.tsv"};
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::vector<std::string_view> parts;
  size_t start = 0;
  while (parts.size() < 4) {
    const size_t end = text.find("\n====\n", start);
    if (end == std::string_view::npos) break;
    parts.push_back(text.substr(start, end + 1 - start));
    start = end + 6;
  }
  parts.push_back(text.substr(start));
  std::filesystem::path motion;
  for (size_t part = 0; part < 5; ++part) {
    const bool given = part < parts.size();
    const auto bytes = given ? parts[part] : std::string_view();
    const auto path = fuzz::write_input(reinterpret_cast<const std::uint8_t*>(given ? bytes.data() : text.data()), bytes.size(), names[part]);
    if (part == 0) motion = path;
    if (!given) {
      std::error_code ec;
      std::filesystem::remove(path, ec);
    }
  }
  fuzz::expect_errors_only("bids", [&] { fuzz::check_result("bids", read_bids(motion, options)); });
  return 0;
}
