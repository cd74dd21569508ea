// motionkit HDF5 results files (motionkit/io/results.hpp): read_input (format detection and
// the results reader), then a ResultsReader over the file: contents, command line, the trials
// and, for the first few, each table, flag set and smoothed trajectory a command reads back.

#include <algorithm>

#include "fuzz_support.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace motionkit;
  std::uint64_t h = fuzz::input_hash(data, size);
  static const ResultsReader::Cache caches[] = {ResultsReader::Cache::standard, ResultsReader::Cache::small};
  const ResultsReader::Cache cache = fuzz::pick(h, caches);
  const auto path = fuzz::write_input(data, size, "input.h5");
  const ReadOptions options;
  fuzz::expect_errors_only("results", [&] { fuzz::check_result("results", read_input(path, options)); });
  fuzz::expect_errors_only("results", [&] {
    const ResultsReader reader(path, cache);
    const ResultsContents contents = reader.contents();
    fuzz::note("format " + contents.format + " version " + std::to_string(contents.format_version) + ", " +
               std::to_string(reader.trial_count()) + " trials; command line '" + reader.command_line() + "'");
    reader.has_stage("smooth");
    reader.table("summary/movements");
    reader.table("summary/trials", {"subject", "trial", "samples"});
    const ReadResult read = reader.trials(options, 0, 4);
    fuzz::check_result("results", read);
    for (const Trial& trial : read.trials) {
      for (const char* table : {"movements", "fits/minjerk", "fits/macc", "invariants", "quality/report",
                                "smooth/segments"}) {
        fuzz::expect_errors_only("results", [&] { reader.trial_table(trial, table); });
      }
      for (const char* flags : {"invalid", "smooth/support", "quality/flags"}) {
        fuzz::expect_errors_only("results", [&] { reader.trial_flags(trial, flags); });
      }
      fuzz::expect_errors_only("results", [&] { reader.trial_kinematics(trial); });
      fuzz::expect_errors_only("results", [&] { reader.subject_table(trial.subject, "fitts"); });
    }
  });
  return 0;
}
