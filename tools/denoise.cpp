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
  options.add(smoothing_flags("method", SmoothingOptions{}));
  options.add(quality_flags());
  options.add(reader_options());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const SmoothingOptions smoothing = smoothing_from(vm, "method");
  quality_from(vm);  // bad options fail before any input is read
  std::vector<SmoothingOptions> compared;
  if (vm.count("compare")) {
    std::stringstream list(vm["compare"].as<std::string>());
    for (std::string name; std::getline(list, name, ',');) {
      SmoothingOptions other = smoothing;
      other.method = parse_smoothing_method(name);
      other.validate();
      compared.push_back(other);
    }
  }
  Batch batch(command, args, vm);
  struct Results {
    CheckedRecording checked;
    std::vector<SmoothingResult> smoothed;  // the main method's, then each compared one's
  };
  batch.for_each_trial<Results>(
      vm["threads"].as<unsigned>(),
      [&](const Trial& trial, const std::filesystem::path& input) {
        std::optional<StageProgress> progress;
        SmoothingOptions main = smoothing;
        if (trial.samples() >= kLongTrial) {
          progress.emplace(trial.label());
          main.progress = [&progress](auto&&... a) { (*progress)(a...); };
        }
        Results r{check_recording(trial, quality_for(vm, input)), {}};
        const Trial& data = r.checked.smoother_input(trial);
        r.smoothed.push_back(smooth(data, main, r.checked.breaks));
        for (const auto& other : compared) r.smoothed.push_back(smooth(data, other, r.checked.breaks));
        return r;
      },
      [&](const Trial& trial, Results& r) {
        batch.writer().write_trial(trial);
        write_quality(batch.writer(), trial, r.checked);
        write_smoothing(batch.writer(), trial, r.smoothed[0], "smooth");
        for (size_t i = 1; i < r.smoothed.size(); ++i) {
          write_smoothing(batch.writer(), trial, r.smoothed[i], "smooth_" + r.smoothed[i].summary.method);
        }
      });
  return batch.finish("smoothed");
}

}  // namespace motionkit::cli
