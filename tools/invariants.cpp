// motionkit invariants: constants of motion, duration predictions, the two-thirds power law
// and smoothness (SPARC, LDLJ) of every movement (smoothing and segmenting first when needed).

#include <iostream>

#include "cli.hpp"
#include "stages.hpp"

namespace motionkit::cli {

int run_invariants(const std::vector<std::string>& args) {
  const Command& command = command_named("invariants");
  const po::options_description options =
      analysis_options("Invariants options", "trial sheet, as for import", true, invariant_flags());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const PipelineOptions pipeline =
      pipeline_options(analysis_smoothing(vm), minimum_jerk_only(), invariant_options_from(vm));
  const bool series = vm["series"].as<bool>();
  Batch batch(command, args, vm);
  size_t movements = 0;
  batch.for_each_trial<Analysed>(
      vm["threads"].as<unsigned>(),
      [&](const Trial& trial, const std::filesystem::path& input) {
        return analyse(trial, input, pipeline, vm);
      },
      [&](const Trial& trial, Analysed& a) {
        batch.writer().write_trial(trial);
        write_analysed(batch.writer(), trial, a, series);
        movements += a.result.invariants.size();
      });
  const int code = batch.finish("analysed");
  std::cout << "invariants of " << movements << " movements\n";
  return code;
}

}  // namespace motionkit::cli
