#include "stages.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <map>
#include <mutex>
#include <sstream>

#include "cli.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

namespace motionkit::cli {

po::options_description smoothing_flags(const std::string& method_flag, const SmoothingOptions& defaults) {
  const double max_cutoff_hz = defaults.max_cutoff_hz;
  const std::string boundary = boundary_name(defaults.boundary);
  po::options_description options("Smoothing options");
  options.add_options()
    (method_flag.c_str(), po::value<std::string>()->default_value("ja")->value_name("ja|fir|butterworth|savgol"),
     "smoothing method")
    ("lambda", po::value<std::string>()->default_value("auto")->value_name("auto|gcv|ml|discrepancy|L"),
     "JA smoothing parameter λ in s⁻¹ (cutoff λ/2π Hz), or how to choose it: auto = one λ per derivative order")
    ("noise-sd", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("S"),
     "known per-sample noise SD in the data's unit (needed by --lambda discrepancy); 0 = estimate")
    ("boundary", po::value<std::string>()->default_value(boundary)->value_name("corrected|free|rest"),
     "JA ends: corrected = free ends without the natural spline's end bias (jerk, snap, crackle not pulled to 0); "
     "free = natural ends (the exact minimiser); rest = velocity and acceleration zero at both ends")
    ("max-cutoff", po::value<double>()->default_value(max_cutoff_hz, format_number(max_cutoff_hz))->value_name("HZ"),
     "automatic λ: the largest cutoff λ/2π searched, Hz (0 = 0.45 × the sample rate)")
    ("bands", po::bool_switch(), "also write posterior SDs <order>_sd (at the sample times)")
    ("resample", po::value<double>()->default_value(0.0, format_number(0.0))->value_name("HZ"),
     "evaluate the fit on an even grid at HZ (writes smooth/t); 0 = at the sample times")
    ("taps", po::value<int>()->default_value(25)->value_name("N"), "fir: filter length (odd)")
    ("cutoff", po::value<double>()->value_name("HZ"), "fir and butterworth: cutoff frequency (default fir 2 Hz, butterworth 6 Hz)")
    ("fir-window", po::value<std::string>()->default_value("hamming")->value_name("NAME"), "fir: hamming, hann, blackman or boxcar")
    ("order", po::value<int>()->default_value(4)->value_name("N"), "butterworth: order of each pass (even)")
    ("dual-pass-correction", po::bool_switch(), "butterworth: raise the design cutoff so the two passes are −3 dB at --cutoff")
    ("window", po::value<double>()->default_value(0.1, format_number(0.1))->value_name("S"), "savgol: window length, s (rounded to odd samples)")
    ("window-samples", po::value<int>()->default_value(0)->value_name("N"), "savgol: window length in samples (odd; overrides --window)")
    ("poly", po::value<int>()->default_value(5)->value_name("N"), "savgol: polynomial order");
  return options;
}

po::options_description quality_flags() {
  const QualityOptions d;
  const SmoothingOptions s;
  po::options_description options("Data quality options (docs/data-quality.md)");
  options.add_options()
    ("max-gap", po::value<double>()->default_value(s.max_gap, format_number(s.max_gap))->value_name("S"),
     "JA: gaps up to S seconds are bridged; a longer gap splits the trial into segments smoothed on their own "
     "(inf = bridge every gap)")
    ("no-artefacts", po::bool_switch(), "keep held values, spikes and jumps (no artefact step)")
    ("max-acceleration", po::value<double>()->default_value(d.max_acceleration, format_number(d.max_acceleration))->value_name("M/S2"),
     "artefacts: accelerations (second differences) beyond this and beyond --noise-factor noise SDs are suspect, m/s²")
    ("noise-factor", po::value<double>()->default_value(d.noise_factor, format_number(d.noise_factor))->value_name("K"),
     "artefacts: … and beyond K times their robust noise SD")
    ("max-burst", po::value<int>()->default_value(d.max_burst)->value_name("N"),
     "artefacts: the longest burst of samples removed as a spike")
    ("sampling", po::value<std::string>()->default_value(d.sampling)->value_name("auto|regular|events"),
     "events: the device reports only changes; resampled sample-and-hold before smoothing (auto: from the time steps)")
    ("event-rate", po::value<double>()->default_value(d.event_rate_hz, format_number(d.event_rate_hz))->value_name("HZ"),
     "events: the grid's rate (0 = 1 / the median time step)");
  return options;
}

QualityOptions quality_for(const po::variables_map& vm, const std::filesystem::path& input) {
  QualityOptions q = quality_from(vm);
  if (q.sampling == "auto") {
    if (const auto events = input_event_driven(input)) q.sampling = *events ? "events" : "regular";
  }
  return q;
}

QualityOptions quality_from(const po::variables_map& vm) {
  QualityOptions q;
  q.artefacts = !vm["no-artefacts"].as<bool>();
  q.max_acceleration = vm["max-acceleration"].as<double>();
  q.noise_factor = vm["noise-factor"].as<double>();
  q.max_burst = vm["max-burst"].as<int>();
  q.sampling = vm["sampling"].as<std::string>();
  q.event_rate_hz = vm["event-rate"].as<double>();
  q.validate();
  return q;
}

SmoothingOptions smoothing_from(const po::variables_map& vm, const std::string& method_flag) {
  SmoothingOptions s;
  s.max_gap = vm["max-gap"].as<double>();
  s.method = parse_smoothing_method(vm[method_flag].as<std::string>());
  s.lambda = parse_lambda(vm["lambda"].as<std::string>());
  s.noise_sd = vm["noise-sd"].as<double>();
  s.boundary = parse_boundary(vm["boundary"].as<std::string>());
  s.bands = vm["bands"].as<bool>();
  s.resample_hz = vm["resample"].as<double>();
  s.max_cutoff_hz = vm["max-cutoff"].as<double>();
  s.fir.taps = vm["taps"].as<int>();
  s.fir.window = vm["fir-window"].as<std::string>();
  s.butterworth.order = vm["order"].as<int>();
  s.butterworth.dual_pass_correction = vm["dual-pass-correction"].as<bool>();
  if (vm.count("cutoff")) s.fir.cutoff_hz = s.butterworth.cutoff_hz = vm["cutoff"].as<double>();
  s.savgol.window_s = vm["window"].as<double>();
  s.savgol.window_samples = vm["window-samples"].as<int>();
  s.savgol.poly = vm["poly"].as<int>();
  s.validate();
  return s;
}

po::options_description segmentation_flags() {
  const SegmentOptions d;
  po::options_description options("Segmentation options");
  options.add_options()
    ("segment-method", po::value<std::string>()->value_name("speed|macc|trial|pen|events:START,END"),
     "speed: threshold on each movement's peak speed; macc: the onset rule of paper 001 §4.2 with "
     "T = 2 (t_peak − onset); trial: the whole trial, or metadata start_t..stop_t; pen: each pen-down stroke "
     "(pen_status channel); events:START,END: from each event START to the next event END (e.g. C3D "
     "events:Left Foot Strike,Left Foot Off). Default: pen for trials with a pen_status channel (SVC), else speed")
    ("threshold", po::value<double>()->default_value(d.threshold, format_number(d.threshold))->value_name("F"),
     "onset and offset at this fraction of the movement's peak speed")
    ("hysteresis", po::value<double>()->default_value(d.hysteresis, format_number(d.hysteresis))->value_name("H"),
     "split two movements only where the speed falls below (1 − H) × threshold × peak")
    ("min-duration", po::value<double>()->default_value(d.min_duration, format_number(d.min_duration))->value_name("S"),
     "reject movements shorter than S seconds")
    ("min-rest", po::value<double>()->default_value(d.min_rest, format_number(d.min_rest))->value_name("S"),
     "merge movements separated by less than S seconds of rest")
    ("min-peak-speed", po::value<double>()->default_value(d.min_peak_speed, format_number(d.min_peak_speed))->value_name("V"),
     "speed peaks below V m/s are rest (in the data's unit/s when it is not a length)")
    ("min-amplitude", po::value<double>()->default_value(d.min_amplitude, format_number(d.min_amplitude))->value_name("M"),
     "reject movements whose path is shorter than M metres (in the data's unit when it is not a length)")
    ("max-deviation", po::value<double>()->default_value(d.max_deviation, format_number(d.max_deviation))->value_name("RAD"),
     "macc: path-direction deviation bound of the onset rule, rad")
    ("resegment", po::bool_switch(), "segment again even when an HDF5 input holds movements");
  return options;
}

namespace {

// The segmentation flags as given (lengths in m; method events not yet turned into a trial's
// windows); without --segment-method, `method`.
SegmentOptions segmentation_flags_from(const po::variables_map& vm, const std::string& method) {
  SegmentOptions o;
  o.set_method(vm.count("segment-method") ? vm["segment-method"].as<std::string>() : method);
  o.threshold = vm["threshold"].as<double>();
  o.hysteresis = vm["hysteresis"].as<double>();
  o.min_duration = vm["min-duration"].as<double>();
  o.min_rest = vm["min-rest"].as<double>();
  o.max_deviation = vm["max-deviation"].as<double>();
  o.min_peak_speed = vm["min-peak-speed"].as<double>();  // m/s
  o.min_amplitude = vm["min-amplitude"].as<double>();    // m
  return o;
}

}  // namespace

SegmentOptions segmentation_from(const po::variables_map& vm, const Trial& trial) {
  return segmentation_for_trial(segmentation_flags_from(vm, default_segment_method(trial)), trial);
}

po::options_description fit_flags() {
  const FitOptions d;
  po::options_description options("Fit options");
  options.add_options()
    ("model", po::value<std::string>()->default_value("minjerk,macc,submovements")->value_name("LIST"),
     "models to fit: minjerk, macc, submovements")
    ("fit-data", po::value<std::string>()->default_value(d.data)->value_name("smooth|raw"),
     "minjerk and macc positions: the smoothed trajectory or the raw samples")
    ("margin", po::value<double>()->default_value(d.minjerk.margin, format_number(d.minjerk.margin))->value_name("S"),
     "minjerk, submovements: seconds of rest used each side of the movement")
    ("loss", po::value<std::string>()->default_value(d.minjerk.loss)->value_name("none|huber|cauchy|soft_l1"),
     "minjerk: robust loss")
    ("loss-scale", po::value<double>()->default_value(d.minjerk.loss_scale, format_number(d.minjerk.loss_scale))->value_name("X"),
     "minjerk: robust loss scale in the data's unit; 0 = 2 × the robust SD of a plain fit's residuals")
    ("macc-data", po::value<std::string>()->default_value(d.macc.data)->value_name("position|speed"),
     "macc: fit t0, T and u to the positions up to peak speed, or u to the smoothed speed profile")
    ("macc-window", po::value<std::string>()->default_value(d.macc.window)->value_name("half|full"),
     "macc with --macc-data position: fit onset to peak speed (half) or the whole movement (full)")
    ("macc-fit-timing", po::bool_switch(), "macc with --macc-data speed: fit the onset t0 and T too")
    ("min-r2", po::value<double>()->default_value(d.minjerk.min_r2, format_number(d.minjerk.min_r2))->value_name("R"),
     "minjerk, macc: a fit is valid only when it explains at least this share of the fitted data's variance")
    ("max-submovements", po::value<int>()->default_value(d.submovements.max_submovements)->value_name("K"),
     "submovements: try K = 1 … at most this, chosen by BIC with the smoother's noise SD")
    ("min-submovement-fraction", po::value<double>()->default_value(d.submovements.min_fraction,
                                                                     format_number(d.submovements.min_fraction))->value_name("F"),
     "submovements: a further submovement must move ≥ F × the movement's path length")
    ("threads", threads_value(), "threads; 0 = all cores");
  return options;
}

FitOptions fit_options_from(const po::variables_map& vm) {
  FitOptions o;
  o.models.clear();
  std::stringstream list(vm["model"].as<std::string>());
  for (std::string name; std::getline(list, name, ',');) o.models.push_back(name);
  o.data = vm["fit-data"].as<std::string>();
  o.minjerk.margin = o.submovements.margin = vm["margin"].as<double>();
  o.minjerk.loss = vm["loss"].as<std::string>();
  o.minjerk.loss_scale = vm["loss-scale"].as<double>();
  o.macc.data = vm["macc-data"].as<std::string>();
  o.macc.window = vm["macc-window"].as<std::string>();
  o.macc.fit_timing = vm["macc-fit-timing"].as<bool>();
  o.minjerk.min_r2 = o.macc.min_r2 = vm["min-r2"].as<double>();
  o.submovements.max_submovements = vm["max-submovements"].as<int>();
  o.submovements.min_fraction = vm["min-submovement-fraction"].as<double>();
  o.threads = vm["threads"].as<unsigned>();
  o.validate();
  return o;
}

po::options_description analysis_options(const std::string& title, const std::string& trials_help, bool threads,
                                         const po::options_description& own) {
  po::options_description options = batch_options(
      title, "input files or directories (a results file's smooth/ and movements are used when present)", trials_help,
      threads);
  options.add(own);
  options.add(segmentation_flags());
  options.add(smoothing_flags("smoother", movement_smoothing()));
  options.add(quality_flags());
  options.add(reader_options());
  return options;
}

SmoothingOptions analysis_smoothing(const po::variables_map& vm) {
  const SmoothingOptions smoothing = smoothing_from(vm, "smoother");
  segmentation_flags_from(vm, SegmentOptions{}.method).validate();
  quality_from(vm);
  return smoothing;
}

void write_smoothing(ResultsWriter& writer, const Trial& trial, const SmoothingResult& result, const std::string& group) {
  const Kinematics& k = result.kinematics;
  const SmoothingSummary& s = result.summary;
  if (k.t.size() != trial.t.size() || k.t != trial.t) writer.write_trial_vector(trial, group + "/t", k.t);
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
  writer.write_trial_attribute(trial, group, "unsupported", MetaValue(static_cast<double>(s.unsupported)));
  writer.write_trial_attribute(trial, group, "segments", MetaValue(static_cast<double>(s.segments)));
  if (!result.support.empty()) writer.write_trial_flags(trial, group + "/support", result.support);
  if (!result.segments.empty()) {
    const auto& g = result.segments;
    Table table;
    table.add_column("first", g, [](const SmoothedSegment& x) { return static_cast<int64_t>(x.first); });
    table.add_column("last", g, [](const SmoothedSegment& x) { return static_cast<int64_t>(x.last); });
    table.add_column("start_t", g, [](const SmoothedSegment& x) { return x.start_t; });
    table.add_column("stop_t", g, [](const SmoothedSegment& x) { return x.stop_t; });
    table.add_column("observed", g, [](const SmoothedSegment& x) { return static_cast<int64_t>(x.observed); });
    writer.write_trial_table(trial, group + "/segments", table);
  }
}

void write_quality(ResultsWriter& writer, const Trial& trial, const CheckedRecording& checked) {
  const QualityReport& r = checked.report;
  writer.write_trial_flags(trial, "quality/flags", checked.flags);
  auto number = [](auto v) { return MetaValue(static_cast<double>(v)); };
  for (const auto& [key, value] : std::vector<std::pair<std::string, MetaValue>>{
           {"samples", number(r.samples)},
           {"missing", number(r.missing)},
           {"invalid", number(r.invalid)},
           {"held", number(r.held)},
           {"spikes", number(r.spikes)},
           {"jumps", number(r.jumps)},
           {"artefacts_checked", number(r.artefacts_checked)},
           {"events", number(r.events)},
           {"event_rate_hz", MetaValue(r.event_rate_hz)},
           {"noise_sd", MetaValue(r.noise_sd)}}) {
    writer.write_trial_attribute(trial, "quality", key, value);
  }
  const Trial& input = checked.smoother_input(trial);
  std::vector<double> breaks;
  for (const Eigen::Index b : checked.breaks) breaks.push_back(input.t(b));
  writer.write_trial_attribute(trial, "quality", "breaks_t", breaks);
}

namespace {

// Whether an input is a results file with a stored smooth/ in any trial, looked up once per
// input (inputs do not change during a command): an imported recording holds none, and then
// no trial needs its file opened again to look.
bool stores_smooth(const std::filesystem::path& input) {
  static std::mutex mutex;
  static std::map<std::filesystem::path, bool> known;
  std::lock_guard<std::mutex> lock(mutex);
  const auto found = known.find(input);
  if (found != known.end()) return found->second;
  return known[input] = detect_format(input) == InputFormat::results && results_have_stage(input, "smooth");
}

}  // namespace

PipelineOptions pipeline_options(const SmoothingOptions& smoothing, const FitOptions& fits,
                                 const InvariantOptions& invariants) {
  PipelineOptions o;
  o.smoothing = smoothing;
  o.fits = fits;
  o.invariants = invariants;
  return o;
}

void prepare(Analysed& a, const Trial& trial, const std::filesystem::path& input, PipelineOptions& options,
             const po::variables_map& vm, bool segment_movements, bool resegment) {
  a.input = input;
  PipelineResult& r = a.result;
  const bool stored_smooth = !input.empty() && stores_smooth(input);
  std::optional<Kinematics> stored;
  if (stored_smooth) stored = read_trial_kinematics(input, trial);
  if (stored) {
    r.given = std::move(*stored);
  } else {
    if (trial.samples() >= kLongTrial) {
      options.progress = [progress = std::make_shared<StageProgress>(trial.label())](auto&&... x) { (*progress)(x...); };
    }
    options.quality = quality_for(vm, input);
    smooth_stage(trial, options, r);
  }
  if (!segment_movements) return;
  std::optional<Table> movements;
  if (stored && !resegment) movements = read_trial_table(input, trial, "movements");
  if (movements) {
    r.movements = movements_from_table(*movements);
  } else {
    segment_trial(a, trial, options, vm);
  }
}

Analysed prepare(const Trial& trial, const std::filesystem::path& input, PipelineOptions options,
                 const po::variables_map& vm, bool segment_movements, bool resegment) {
  Analysed a;
  prepare(a, trial, input, options, vm, segment_movements, resegment);
  return a;
}

void segment_trial(Analysed& a, const Trial& trial, PipelineOptions& options, const po::variables_map& vm) {
  options.segmentation = segmentation_from(vm, trial);
  segment_stage(trial, options, a.result);
}

void write_prepared(ResultsWriter& writer, const Trial& trial, const Analysed& a, bool with_movements) {
  const std::filesystem::path& input = a.input;
  const PipelineResult& r = a.result;
  if (r.checked) write_quality(writer, trial, *r.checked);
  else writer.copy_trial_object(input, trial, "quality", false);
  if (r.smoothed) write_smoothing(writer, trial, *r.smoothed, "smooth");
  else writer.copy_trial_object(input, trial, "smooth");
  if (!with_movements) return;
  if (r.segmented) {
    writer.write_trial_table(trial, "movements", movements_table(r.movements),
                             {{"rejected_short", MetaValue(static_cast<double>(r.segmented->rejected_short))},
                              {"rejected_small", MetaValue(static_cast<double>(r.segmented->rejected_small))},
                              {"merged", MetaValue(static_cast<double>(r.segmented->merged))},
                              {"rejected_held", MetaValue(static_cast<double>(r.segmented->rejected_held))},
                              {"rejected_unsupported", MetaValue(static_cast<double>(r.segmented->rejected_unsupported))}});
  } else {
    writer.copy_trial_object(input, trial, "movements");
  }
}

po::options_description invariant_flags() {
  const InvariantOptions d;
  po::options_description options("Invariant options");
  options.add_options()
    ("series", po::bool_switch(), "also write the time series G5, G3, G1, D3 under invariant_series/")
    ("middle-fraction", po::value<double>()->default_value(d.middle_fraction, format_number(d.middle_fraction))->value_name("F"),
     "statistics of the constants over the middle F of each movement")
    ("invariants-ends", po::value<std::string>()->default_value(d.ends)->value_name("corrected|rest"),
     "each movement's trajectory: the JA smooth of its samples with free (corrected) ends, or the rest-to-rest JA "
     "fit between the minimum-jerk fit's end states (imposes the model's ends)")
    ("invariants-lambda", po::value<std::string>()->default_value(d.lambda)->value_name("crackle|gcv"),
     "λ of that trajectory: the trial's automatic crackle (order-5) λ, or GCV on the movement; capped so that "
     "rounding stays below 1e-3 of the 5th derivative (docs/invariants.md)")
    ("lambda-factor", po::value<double>()->default_value(d.lambda_factor, format_number(d.lambda_factor))->value_name("F"),
     "multiplies that λ")
    ("metrics-smoothing", po::value<std::string>()->default_value(d.metrics_smoothing)->value_name("ja:auto|ja:HZ|butterworth:HZ|trial"),
     "smoothing behind SPARC and LDLJ: JA at the automatic velocity λ, JA at cutoff HZ, 4th-order zero-phase "
     "Butterworth at HZ with central differences, or the trial's smooth");
  return options;
}

InvariantOptions invariant_options_from(const po::variables_map& vm) {
  InvariantOptions o;
  o.middle_fraction = vm["middle-fraction"].as<double>();
  o.ends = vm["invariants-ends"].as<std::string>();
  o.lambda = vm["invariants-lambda"].as<std::string>();
  o.lambda_factor = vm["lambda-factor"].as<double>();
  o.metrics_smoothing = vm["metrics-smoothing"].as<std::string>();
  o.validate();
  return o;
}

Analysed analyse(const Trial& trial, const std::filesystem::path& input, PipelineOptions options,
                 const po::variables_map& vm) {
  Analysed a;
  prepare(a, trial, input, options, vm, true, vm.count("resegment") && vm["resegment"].as<bool>());
  analyse_prepared(a, trial, std::move(options));
  return a;
}

void analyse_prepared(Analysed& a, const Trial& trial, PipelineOptions options) {
  if (!options.fits.wants("minjerk")) options.fits.models.push_back("minjerk");
  fit_stage(trial, options, a.result);
  // The warnings as they were found, also when a later movement throws.
  const auto print_warnings = [&] {
    for (const std::string& w : a.result.warnings) std::cerr << "warning: " << w << "\n";
    a.result.warnings.clear();
  };
  try {
    invariants_stage(trial, options, a.result);
  } catch (...) {
    print_warnings();
    throw;
  }
  print_warnings();
}

void write_analysed(ResultsWriter& writer, const Trial& trial, const Analysed& a, bool series) {
  write_prepared(writer, trial, a, true);
  const int dims = static_cast<int>(trial.dims());
  writer.write_trial_table(trial, "fits/minjerk", minimum_jerk_table(a.result.fits.minjerk, dims));
  if (a.result.fitted.wants("macc")) writer.write_trial_table(trial, "fits/macc", macc_table(a.result.fits.macc));
  if (a.result.fitted.wants("submovements")) {
    writer.write_trial_table(trial, "fits/submovements", submovements_table(a.result.fits.submovements, dims));
  }
  writer.write_trial_table(trial, "invariants", invariants_table(a.result.invariants));
  if (!series) return;
  const InvariantSeries s = invariant_series(a.result.kinematics());
  if (a.result.kinematics().t.size() != trial.t.size() || a.result.kinematics().t != trial.t) {
    writer.write_trial_vector(trial, "invariant_series/t", a.result.kinematics().t);
  }
  writer.write_trial_vector(trial, "invariant_series/G5", s.G5);
  writer.write_trial_vector(trial, "invariant_series/G3", s.G3);
  writer.write_trial_vector(trial, "invariant_series/G1", s.G1);
  writer.write_trial_vector(trial, "invariant_series/D3", s.D3);
}

po::options_description fitts_flags() {
  po::options_description options("Fitts options");
  options.add_options()
    ("mt", po::value<std::string>()->default_value("fit")->value_name("fit|threshold|column:NAME"),
     "Fitts movement time: the minimum-jerk fit's T, offset − onset, or metadata time NAME (s) − --mt-from")
    ("mt-from", po::value<std::string>()->default_value("movement")->value_name("movement|trial|column:NAME"),
     "with --mt column:NAME, MT is measured from the main movement's onset, the trial's t = 0 (the target's "
     "appearance when the trial starts with it) or metadata time NAME (s)")
    ("id", po::value<std::string>()->default_value("effective")->value_name("effective|nominal"),
     "index of difficulty of the regressions: effective log2(Ae/We + 1) (ISO 9241-9) or nominal log2(A/W + 1)")
    ("fit-on", po::value<std::string>()->default_value("means")->value_name("means|trials"),
     "regress the condition means (one point per condition) or every trial")
    ("deviation", po::value<std::string>()->default_value("univariate")->value_name("univariate|bivariate"),
     "effective width from the endpoints' spread along the task axis (ISO) or around their centroid")
    ("misses", po::value<std::string>()->default_value("include")->value_name("include|exclude"),
     "misses (hit = 0) in the effective measures (ISO 9241-9) or left out of them (still counted)")
    ("by", po::value<std::string>()->value_name("COLUMN[,COLUMN]"),
     "fit per subject × group of these sheet columns (e.g. an instruction), and pooled");
  return options;
}

FittsSettings fitts_settings_from(const po::variables_map& vm) {
  std::map<std::string, std::string> values;
  for (const char* key : {"mt", "mt-from", "by", "id", "fit-on", "deviation", "misses"}) {
    if (vm.count(key)) values[key] = vm[key].as<std::string>();
  }
  if (vm.count("by") && values["by"].empty()) throw OptionError("by = '': must name columns, e.g. --by instruction");
  return fitts_settings_from(values);
}

FittsSettings fitts_settings_from(const std::map<std::string, std::string>& values) {
  const auto value = [&values](const std::string& key) {
    const auto it = values.find(key);
    return it == values.end() ? std::string() : it->second;
  };
  FittsSettings s;
  s.mt = value("mt");
  s.mt_from = value("mt-from");
  const std::string by = value("by");
  if (!by.empty()) {
    std::stringstream list(by);
    for (std::string name; std::getline(list, name, ',');) {
      if (name.empty()) throw OptionError("by = '" + by + "': an empty column name");
      s.by.push_back(name);
    }
    if (s.by.empty()) throw OptionError("by = '" + by + "': must name columns, e.g. --by instruction");
  }
  s.statistics.id = value("id");
  s.statistics.fit_on = value("fit-on");
  s.statistics.deviation = value("deviation");
  s.statistics.misses = value("misses");
  s.validate();
  s.statistics.validate();
  return s;
}

namespace {
// `table` with a first column `subject`.
Table with_subject(const std::string& subject, const Table& table) {
  Table out;
  out.add("subject", std::vector<std::string>(table.rows(), subject));
  for (size_t c = 0; c < table.names.size(); ++c) out.add(table.names[c], table.columns[c]);
  return out;
}

// Appends the rows of `piece` (the same columns) to `into`.
void append_rows(Table& into, const Table& piece) {
  if (into.names.empty()) {
    into = piece;
    return;
  }
  for (size_t c = 0; c < piece.columns.size(); ++c) {
    std::visit(
        [&](auto& to) {
          using V = std::decay_t<decltype(to)>;
          const auto& from = std::get<V>(piece.columns[c]);
          to.insert(to.end(), from.begin(), from.end());
        },
        into.columns[c]);
  }
}
}  // namespace

void write_fitts(ResultsWriter& writer, const std::string& subject, const FittsResult& r, const FittsSettings& settings,
                 Table& fitts, Table& conditions) {
  std::string by;
  for (size_t k = 0; k < settings.by.size(); ++k) by += (k ? "," : "") + settings.by[k];
  const Table fits = fitts_table(r), per_condition = fitts_conditions_table(r);
  writer.write_subject_table(subject, "fitts", fits,
                             {{"We", MetaValue(r.We)},
                              {"throughput", MetaValue(r.throughput)},
                              {"mt", MetaValue(settings.mt_definition())},
                              {"id", MetaValue(r.options.id)},
                              {"fit_on", MetaValue(r.options.fit_on)},
                              {"deviation", MetaValue(r.options.deviation)},
                              {"misses", MetaValue(r.options.misses)},
                              {"by", MetaValue(by)}});
  writer.write_subject_table(subject, "fitts_conditions", per_condition);
  Table summary = with_subject(subject, fits);
  summary.add("mt", std::vector<std::string>(fits.rows(), settings.mt_definition()));
  append_rows(fitts, summary);
  append_rows(conditions, with_subject(subject, per_condition));
  for (const LinearFit& f : r.fits) {
    if (f.model != "shannon" || f.group != "all") continue;
    std::cout << subject << ": MT = " << format_number(f.a) << " + " << format_number(f.b) << " log2("
              << (f.id == "effective" ? "Ae/We" : "A/W") << " + 1) s (" << f.on << ", R² " << format_number(f.r2)
              << ", n " << f.n << "), We " << format_number(r.We) << ", throughput " << format_number(r.throughput)
              << " bits/s\n";
  }
}

void add_fitts_columns(std::map<std::string, MetaValue>& row, std::vector<std::string>& order, const FittsResult& r) {
  for (const auto& fit : r.fits) {
    if ((fit.model != "shannon" && fit.model != "fitts" && fit.model != "sqrt") || fit.group != "all") continue;
    for (const auto& [name, value] : {std::pair<std::string, double>{"a", fit.a}, {"b", fit.b}, {"r2", fit.r2}}) {
      row["fitts_" + fit.model + "_" + name] = value;
      order.push_back("fitts_" + fit.model + "_" + name);
    }
  }
  row["fitts_We"] = r.We;
  row["fitts_throughput"] = r.throughput;
  order.push_back("fitts_We");
  order.push_back("fitts_throughput");
}

void write_fitts_summary(ResultsWriter& writer, const Table& fitts, const Table& conditions) {
  Table f = fitts, c = conditions;
  if (f.names.empty()) {
    // The columns without rows: the layout does not depend on whether a subject had statistics.
    const Table empty = with_subject("", fitts_table(FittsResult{}));
    for (size_t i = 0; i < empty.names.size(); ++i) f.add(empty.names[i], empty.columns[i]);
    f.add("mt", std::vector<std::string>());
    const Table none = with_subject("", fitts_conditions_table(FittsResult{}));
    for (size_t i = 0; i < none.names.size(); ++i) c.add(none.names[i], none.columns[i]);
  }
  writer.write_table("summary/fitts", f);
  writer.write_table("summary/fitts_conditions", c);
}

FitOptions minimum_jerk_only() {
  FitOptions o;
  o.models = {"minjerk"};
  return o;
}

}  // namespace motionkit::cli
