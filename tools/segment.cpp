// motionkit segment: movements (onset, offset, peak speed, amplitude, ...) of every trial.

#include <iostream>

#include "cli.hpp"
#include "stages.hpp"

namespace motionkit::cli {

int run_segment(const std::vector<std::string>& args) {
  const Command& command = command_named("segment");
  const po::options_description options = analysis_options(
      "Segment options", "trial sheet (start_t, stop_t for --segment-method trial)", true, {});
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const PipelineOptions pipeline = pipeline_options(analysis_smoothing(vm));
  Batch batch(command, args, vm);
  size_t movements = 0;
  batch.for_each_trial<Analysed>(
      vm["threads"].as<unsigned>(),
      [&](const Trial& trial, const std::filesystem::path& input) {
        return prepare(trial, input, pipeline, vm, true, true);
      },
      [&](const Trial& trial, Analysed& a) {
        batch.writer().write_trial(trial);
        write_prepared(batch.writer(), trial, a, true);
        movements += a.result.movements.size();
      });
  const int code = batch.finish("segmented");
  std::cout << "found " << movements << " movements\n";
  return code;
}

}  // namespace motionkit::cli
