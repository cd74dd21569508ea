// motionkit denoise: smoothed position and derivatives 1–5 for every trial.

#include <sstream>

#include "cli.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit::cli {

// Writes the smooth/ group of one trial (datasets position … crackle, _sd with bands, t when
// resampled; attributes method, parameters, lambda, cutoff_hz, dof, noise_sd).
void write_smoothing(ResultsWriter& writer, const Trial& trial, const SmoothingResult& result, const std::string& group) {
  const Kinematics& k = result.kinematics;
  const SmoothingSummary& s = result.summary;
  if (k.t.size() != trial.t.size() || k.t != trial.t) writer.write_trial_dataset(trial, group + "/t", k.t);
  for (size_t order = 0; order < 6; ++order) {
    writer.write_trial_dataset(trial, group + "/" + kDerivativeNames[order], k.value[order]);
    if (k.sd[order].size()) writer.write_trial_dataset(trial, group + "/" + kDerivativeNames[order] + "_sd", k.sd[order]);
  }
  for (const auto& [key, value] : s.parameters) writer.write_trial_attribute(trial, group, key, value);
  if (s.method == "ja") {
    if (s.per_order()) {
      writer.write_trial_attribute(trial, group, "lambda", std::vector<double>(s.lambda.begin(), s.lambda.end()));
      writer.write_trial_attribute(trial, group, "cutoff_hz", std::vector<double>(s.cutoff_hz.begin(), s.cutoff_hz.end()));
    } else {
      writer.write_trial_attribute(trial, group, "lambda", MetaValue(s.lambda[0]));
      writer.write_trial_attribute(trial, group, "cutoff_hz", MetaValue(s.cutoff_hz[0]));
    }
    writer.write_trial_attribute(trial, group, "dof", MetaValue(s.dof));
  }
  writer.write_trial_attribute(trial, group, "noise_sd", MetaValue(s.noise_sd));
  writer.write_trial_attribute(trial, group, "gaps", MetaValue(static_cast<double>(s.gaps)));
}

int run_denoise(const std::vector<std::string>& args) {
  const Command& command = command_named("denoise");
  po::options_description options("Denoise options");
  options.add_options()
    ("input", po::value<std::vector<std::string>>()->value_name("INPUT"), "input files or directories")
    ("output,o", po::value<std::string>()->value_name("OUT.h5"), "results file to write")
    ("method", po::value<std::string>()->default_value("ja")->value_name("ja|fir|butterworth|savgol"), "smoothing method")
    ("lambda", po::value<std::string>()->default_value("auto")->value_name("auto|gcv|ml|discrepancy|L"),
     "JA smoothing parameter λ in s⁻¹ (cutoff λ/2π Hz), or how to choose it: auto = one λ per derivative order")
    ("noise-sd", po::value<double>()->default_value(0.0)->value_name("S"),
     "known per-sample noise SD in the data's unit (needed by --lambda discrepancy); 0 = estimate")
    ("boundary", po::value<std::string>()->default_value("free")->value_name("free|rest"),
     "free (natural) ends, or velocity and acceleration zero at both ends")
    ("bands", po::bool_switch(), "also write posterior SDs <order>_sd (at the sample times)")
    ("resample", po::value<double>()->default_value(0.0)->value_name("HZ"),
     "evaluate the fit on an even grid at HZ (writes smooth/t); 0 = at the sample times")
    ("taps", po::value<int>()->default_value(25)->value_name("N"), "fir: filter length (odd)")
    ("cutoff", po::value<double>()->value_name("HZ"), "fir and butterworth: cutoff frequency (default fir 2 Hz, butterworth 6 Hz)")
    ("fir-window", po::value<std::string>()->default_value("hamming")->value_name("NAME"), "fir: hamming, hann, blackman or boxcar")
    ("order", po::value<int>()->default_value(4)->value_name("N"), "butterworth: order of each pass (even)")
    ("dual-pass-correction", po::bool_switch(), "butterworth: raise the design cutoff so the two passes are −3 dB at --cutoff")
    ("window", po::value<double>()->default_value(0.1)->value_name("S"), "savgol: window length, s (rounded to odd samples)")
    ("window-samples", po::value<int>()->default_value(0)->value_name("N"), "savgol: window length in samples (odd; overrides --window)")
    ("poly", po::value<int>()->default_value(5)->value_name("N"), "savgol: polynomial order")
    ("compare", po::value<std::string>()->value_name("M1,M2,..."), "also write smooth_<method>/ for each listed method")
    ("trials", po::value<std::string>()->value_name("META.csv"), "trial sheet, as for import")
    ("force", po::bool_switch(), "overwrite an existing output");
  options.add(reader_options());
  const auto parsed = parse(command, args, options, "input");
  if (!parsed) return 0;
  const po::variables_map& vm = *parsed;
  SmoothingOptions smoothing;
  smoothing.method = vm["method"].as<std::string>();
  smoothing.lambda = vm["lambda"].as<std::string>();
  smoothing.noise_sd = vm["noise-sd"].as<double>();
  smoothing.boundary = vm["boundary"].as<std::string>();
  smoothing.bands = vm["bands"].as<bool>();
  smoothing.resample_hz = vm["resample"].as<double>();
  smoothing.fir.taps = vm["taps"].as<int>();
  smoothing.fir.window = vm["fir-window"].as<std::string>();
  smoothing.butterworth.order = vm["order"].as<int>();
  smoothing.butterworth.dual_pass_correction = vm["dual-pass-correction"].as<bool>();
  if (vm.count("cutoff")) smoothing.fir.cutoff_hz = smoothing.butterworth.cutoff_hz = vm["cutoff"].as<double>();
  smoothing.savgol.window_s = vm["window"].as<double>();
  smoothing.savgol.window_samples = vm["window-samples"].as<int>();
  smoothing.savgol.poly = vm["poly"].as<int>();
  smoothing.validate();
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
  batch.for_each_trial([&](const Trial& trial) {
    const SmoothingResult result = smooth(trial, smoothing);
    std::vector<SmoothingResult> extra;
    for (const auto& other : compared) extra.push_back(smooth(trial, other));
    batch.writer().write_trial(trial);
    write_smoothing(batch.writer(), trial, result, "smooth");
    for (const auto& r : extra) write_smoothing(batch.writer(), trial, r, "smooth_" + r.summary.method);
  });
  return batch.finish("smoothed");
}

}  // namespace motionkit::cli
