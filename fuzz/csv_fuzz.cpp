// CSV/TSV recordings (motionkit/io/csv.hpp) through read_csv, with the extension and the
// reader options picked from the input's hash: column maps of the kinesis and pen-tablet
// layouts, position and time units, --rate, --invalid-when.

#include "fuzz_support.hpp"
#include "motionkit/io/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const char* const names[] = {"input.csv", "input.tsv", "input.txt", "input.dat"};
  static const char* const columns[] = {"", "", "", "", "t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,subject=subjName",
                                        "t=time,x=x,y=y", "x=x,y=y"};
  static const char* const units[] = {"", "mm", "cm", "px"};
  static const char* const time_units[] = {"s", "ms"};
  static const double rates[] = {0.0, 0.0, 100.0};
  static const char* const invalid[] = {"", "", "fingersOccluded=1", "flag"};
  const std::string name = fuzz::pick(h, names);
  ReadOptions options;
  const std::string column_map = fuzz::pick(h, columns);
  options.unit = fuzz::pick(h, units);
  options.time_unit = fuzz::pick(h, time_units);
  options.rate_hz = fuzz::pick(h, rates);
  const std::string validity = fuzz::pick(h, invalid);
  fuzz::note(name + " columns '" + column_map + "' unit '" + options.unit + "' time unit " + options.time_unit +
             " rate " + std::to_string(options.rate_hz) + " invalid-when '" + validity + "'");
  if (!column_map.empty()) options.columns = parse_column_map(column_map);
  if (!validity.empty()) options.invalid_when.push_back(parse_validity(validity));
  const auto path = fuzz::write_input(data, size, name);
  fuzz::expect_errors_only("csv", [&] { fuzz::check_result("csv", read_csv(path, options)); });
  return 0;
}
