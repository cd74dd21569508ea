// motionkit fit: minimum-jerk, MACC and submovement fits of every movement (smoothing and
// segmenting first when the input holds no smooth/ or movements).

#include <iostream>

#include "cli.hpp"
#include "stages.hpp"

namespace motionkit::cli {

int run_fit(const std::vector<std::string>& args) {
  const Command& command = command_named("fit");
  // --threads is among the fit flags.
  const po::options_description options =
      analysis_options("Fit options", "trial sheet, as for import", false, fit_flags());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  const SmoothingOptions smoothing = analysis_smoothing(vm);
  FitOptions fitting = fit_options_from(vm);
  const unsigned threads = fitting.threads;
  fitting.threads = 1;  // parallel over trials; each trial's movements on its thread
  const bool resegment = vm["resegment"].as<bool>();
  Batch batch(command, args, vm);
  size_t movements = 0, failed_fits = 0;
  const PipelineOptions pipeline = pipeline_options(smoothing, fitting);
  batch.for_each_trial<Analysed>(
      threads,
      [&](const Trial& trial, const std::filesystem::path& input) {
        PipelineOptions o = pipeline;
        Analysed a;
        prepare(a, trial, input, o, vm, true, resegment);
        // Only the models asked for; the submovement criterion's σ: this trial's noise SD.
        fit_stage(trial, o, a.result);
        return a;
      },
      [&](const Trial& trial, Analysed& a) {
        ResultsWriter& w = batch.writer();
        w.write_trial(trial);
        write_prepared(w, trial, a, true);
        const MovementFits& fits = a.result.fits;
        const int dims = static_cast<int>(trial.dims());
        if (fitting.wants("minjerk")) w.write_trial_table(trial, "fits/minjerk", minimum_jerk_table(fits.minjerk, dims));
        if (fitting.wants("macc")) w.write_trial_table(trial, "fits/macc", macc_table(fits.macc));
        if (fitting.wants("submovements")) {
          w.write_trial_table(trial, "fits/submovements", submovements_table(fits.submovements, dims));
        }
        movements += a.result.movements.size();
        for (const auto& fit : fits.minjerk) {
          if (!fit.valid) {
            ++failed_fits;
            std::cerr << "warning: " << trial.label() << " movement " << fit.index
                      << ": minimum-jerk fit not valid: " << fit.reason << "\n";
          }
        }
        for (const auto& fit : fits.macc) {
          if (!fit.valid) {
            ++failed_fits;
            std::cerr << "warning: " << trial.label() << " movement " << fit.index << ": MACC fit not valid: " << fit.reason
                      << "\n";
          }
        }
      });
  const int code = batch.finish("fitted");
  std::cout << "fitted " << movements << " movements; " << failed_fits
            << " fits not valid (see the tables' valid and reason columns)\n";
  return code;
}

}  // namespace motionkit::cli
