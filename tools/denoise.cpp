// motionkit denoise: smoothed position and derivatives 1–5 for every trial.

#include <sstream>

#include "cli.hpp"
#include "stages.hpp"

namespace motionkit::cli {

int run_denoise(const std::vector<std::string>& args) {
  const Command& command = command_named("denoise");
  po::options_description options =
      batch_options("Denoise options", "input files or directories", "trial sheet, as for import", true);
  options.add_options()
    ("compare", po::value<std::string>()->value_name("M1,M2,..."), "also write smooth_<method>/ for each listed method");
  options.add(smoothing_flags("method", 0.0, "corrected"));
  options.add(reader_options());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const SmoothingOptions smoothing = smoothing_from(vm, "method");
  std::vector<SmoothingOptions> compared;
  if (vm.count("compare")) {
    std::stringstream list(vm["compare"].as<std::string>());
    for (std::string name; std::getline(list, name, ',');) {
      SmoothingOptions other = smoothing;
      other.method = name;
      other.validate();
      compared.push_back(other);
    }
  }
  Batch batch(command, args, vm);
  using Results = std::vector<SmoothingResult>;  // the main method's, then each compared one's
  batch.for_each_trial<Results>(
      vm["threads"].as<unsigned>(),
      [&](const Trial& trial, const std::filesystem::path&) {
        Results results = {smooth(trial, smoothing)};
        for (const auto& other : compared) results.push_back(smooth(trial, other));
        return results;
      },
      [&](const Trial& trial, Results& results) {
        batch.writer().write_trial(trial);
        write_smoothing(batch.writer(), trial, results[0], "smooth");
        for (size_t i = 1; i < results.size(); ++i) {
          write_smoothing(batch.writer(), trial, results[i], "smooth_" + results[i].summary.method);
        }
      });
  return batch.finish("smoothed");
}

}  // namespace motionkit::cli
