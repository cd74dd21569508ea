// INI config files (`motionkit run --config FILE`): tools/cli.cpp's parse() with the options
// of `motionkit run` (built as tools/run.cpp builds them: every stage's flags, [import] …
// [fitts] sections allowed), then every conversion of the parsed values that run makes before
// it reads an input (reader, smoothing, quality, segmentation, fit, invariant and Fitts
// options, the config JSON). Expected outcomes for a bad file: motionkit::Error and
// boost::program_options::error (the CLI prints both as one line and exits 2).

#include <Eigen/Core>

#include "cli.hpp"
#include "fuzz_support.hpp"
#include "stages.hpp"

namespace {

namespace po = boost::program_options;
using namespace motionkit;
using namespace motionkit::cli;

po::options_description run_options() {
  po::options_description own = fitts_flags();
  own.add(fit_flags());
  own.add(invariant_flags());
  po::options_description resumable("Resuming");
  resumable.add_options()("resume", po::bool_switch(), "")("part-size", po::value<size_t>()->default_value(64), "");
  own.add(resumable);
  return analysis_options("Run options", "trial sheet", false, own);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const po::options_description options = run_options();
  const auto path = fuzz::write_input(data, size, "study.ini");
  fuzz::expect_errors_only("ini", [&] {
    try {
      const auto parsed = parse(command_named("run"), {"--config", path.string(), "input.csv", "-o", "out.h5"},
                                options, "input");
      if (!parsed) fuzz::finding("ini", "parse() returned no options without --help");
      const po::variables_map& vm = *parsed;
      read_options_from(vm);
      analysis_smoothing(vm);
      quality_from(vm);
      fit_options_from(vm);
      invariant_options_from(vm);
      fitts_settings_from(vm);
      Trial trial;
      trial.id = "1";
      trial.t = Eigen::VectorXd::LinSpaced(3, 0.0, 0.02);
      trial.positions = Eigen::MatrixXd::Zero(3, 2);
      segmentation_from(vm, trial);
      fuzz::note(config_json(vm).dump());
    } catch (const po::error& e) {
      fuzz::note(std::string("boost::program_options::error: ") + e.what());
    }
  });
  return 0;
}
