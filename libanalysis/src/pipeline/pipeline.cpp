#include "motionkit/pipeline.hpp"

#include <algorithm>
#include <limits>
#include <utility>

#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

namespace motionkit {

SmoothingOptions movement_smoothing() {
  SmoothingOptions s;
  s.max_cutoff_hz = 12.0;
  s.boundary = JaBoundary::free;
  return s;
}

void PipelineOptions::validate() const {
  quality.validate();
  smoothing.validate();
  segmentation.validate();
  fits.validate();
  invariants.validate();
}

void smooth_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r) {
  SmoothingOptions smoothing = options.smoothing;
  if (options.progress) {
    smoothing.progress = options.progress;
    options.progress("data quality", 0, trial.samples());
  }
  r.checked = check_recording(trial, options.quality);
  r.smoothed = smooth(r.checked->smoother_input(trial), smoothing, r.checked->breaks);
}

void segment_stage(const Trial&, const PipelineOptions& options, PipelineResult& r) {
  r.segmented = segment(r.kinematics(), options.segmentation,
                        r.checked ? r.checked->holds : std::vector<std::pair<double, double>>{});
  r.movements = r.segmented->movements;
}

void fit_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r) {
  FitOptions fits = options.fits;
  if (r.smoothed) fits.submovements.noise_sd = r.smoothed->summary.noise_sd;  // the criterion's σ
  r.fitted = fits;
  if (options.progress) fits.progress = options.progress;
  r.fits = fit_movements(r.samples(trial), r.kinematics(), r.movements, fits);
}

namespace {

MovementInvariants not_computed(double start, double stop) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  MovementInvariants r;
  r.start_t = start;
  r.stop_t = stop;
  r.T_measured = stop - start;
  r.L = r.D3_mean = r.D3_sd = r.D3_cv = r.G5_mean = r.G5_cv = r.G3_mean = r.G3_cv = r.G1_mean = r.G1_cv = nan;
  r.A2 = r.A3 = r.T_eq18_jerk = r.T_eq18_r5 = r.T_eq19_A2 = r.T_eq19_A3 = r.T_eq23 = r.T_eq20 = nan;
  r.power_law_exponent = r.power_law_gain = r.power_law_r2 = r.sparc = r.ldlj = r.ldlj_jerk = r.lambda = nan;
  return r;
}

}  // namespace

void invariants_stage(const Trial& trial, const PipelineOptions& options, PipelineResult& r) {
  const InvariantOptions& o = options.invariants;
  const SmoothingOptions& smoothing = options.smoothing;
  if (r.fits.minjerk.size() != r.movements.size()) {
    throw OptionError("fits.models: the invariants need the minjerk fit of every movement (" +
                      std::to_string(r.fits.minjerk.size()) + " fits of " + std::to_string(r.movements.size()) +
                      " movements)");
  }
  const Trial& samples = r.samples(trial);
  // The crackle λ of the trial's automatic smoothing (chosen here when the trajectory was
  // supplied or smoothed by another method), computed once when needed.
  std::optional<double> crackle;
  auto crackle_lambda = [&] {
    if (!crackle) {
      if (r.smoothed && r.smoothed->summary.method == "ja") {
        crackle = r.smoothed->summary.lambda[5];
      } else {
        LambdaSearch search;
        search.max_cutoff_hz = smoothing.max_cutoff_hz;
        crackle = select_lambda(samples.t, samples.positions, JaOptions{}, LambdaMode::per_order, search).lambda[5];
      }
    }
    return *crackle;
  };
  // The trajectory behind SPARC and LDLJ (metrics_smoothing) of the movement in [start, stop]:
  // the trial's smooth; a Butterworth smooth of the whole trial, computed once; or the JA smooth
  // of the movement's window with margins (metrics_kinematics_around: equal to the whole trial's
  // to rounding, in memory of the window). A trajectory that cannot be made gives NaN metrics.
  const MetricsSmoothing metrics_smoothing = MetricsSmoothing::parse(o.metrics_smoothing);
  std::optional<Kinematics> metrics_k;
  bool metrics_whole = false;
  auto metrics = [&](double start, double stop) -> const Kinematics& {
    if (metrics_smoothing.method == "trial") return r.kinematics();
    if (metrics_whole) return *metrics_k;
    try {
      // The trial smoother's own input (event-driven recordings resampled) and its breaks;
      // ja:auto takes the velocity λ of the trial's automatic JA smooth when it has one.
      const auto* s = r.smoothed ? &r.smoothed->summary : nullptr;
      const double velocity_lambda = s && s->method == "ja" && s->lambda_mode == "auto" ? s->lambda[1] : 0.0;
      const Trial& input = r.checked ? r.checked->smoother_input(trial) : trial;
      const std::vector<Eigen::Index> none;
      const std::vector<Eigen::Index>& breaks = r.checked ? r.checked->breaks : none;
      // Without a known λ (ja:auto on a trial smoothed otherwise) λ is chosen on the whole trial, once.
      metrics_whole = metrics_smoothing.method != "ja" || (metrics_smoothing.cutoff_hz == 0 && !(velocity_lambda > 0));
      metrics_k = metrics_whole ? metrics_kinematics(input, metrics_smoothing, smoothing.max_gap, smoothing.max_cutoff_hz,
                                                     breaks, velocity_lambda)
                                : metrics_kinematics_around(input, metrics_smoothing, smoothing.max_gap,
                                                            smoothing.max_cutoff_hz, breaks, velocity_lambda, start, stop);
    } catch (const InputError& e) {
      r.warnings.push_back(trial.label() + ": " + metrics_smoothing.str() + " metrics smoothing: " + e.what());
      metrics_k = Kinematics{};
    }
    return *metrics_k;
  };
  r.invariants.clear();
  const Kinematics& k = r.kinematics();
  for (size_t i = 0; i < r.movements.size(); ++i) {
    const Movement& m = r.movements[i];
    const MinimumJerkFit& f = r.fits.minjerk[i];
    // The fit's [t0, t0 + T] when it is valid (fitting.md, "Bounds and validity") and covers at
    // least half of onset..offset, else the segmentation's onset..offset.
    const auto& t = k.t;
    const double fit_start = std::max(f.t0, t(0)), fit_stop = std::min(f.t0 + f.T, t(t.size() - 1));
    const double overlap = std::min(fit_stop, m.offset_t) - std::max(fit_start, m.onset_t);
    const bool fitted = f.valid && overlap >= 0.5 * m.duration();
    const double start = fitted ? fit_start : m.onset_t;
    const double stop = fitted ? fit_stop : m.offset_t;
    MovementInvariants inv;
    try {
      // The JA smooth of the movement's samples (or, with ends = rest, the rest-to-rest fit
      // between the fit's end states) at the λ of invariants.lambda × lambda_factor; without
      // a fitted window and with rest ends, the trial's smooth.
      const double lambda = o.lambda == "crackle" ? crackle_lambda() : 0.0;
      if (fitted || o.ends == "corrected") {
        inv = analyse_movement(samples.t, samples.positions, start, stop, lambda, f.start, f.end, metrics(start, stop), o);
      } else {
        inv = movement_invariants(k, start, stop, o);
        movement_smoothness(metrics(start, stop), start, stop, o, inv);
      }
    } catch (const InputError& e) {
      // Too few samples in this movement (sparse event-driven recordings): a row of NaN, the
      // trial's other movements and stages stand.
      inv = not_computed(start, stop);
      r.warnings.push_back(trial.label() + " movement " + std::to_string(m.index) + ": " + e.what());
    }
    inv.index = m.index;
    r.invariants.push_back(inv);
    if (options.progress) {
      options.progress("invariants", static_cast<Eigen::Index>(i + 1), static_cast<Eigen::Index>(r.movements.size()));
    }
  }
}

void analyse_trial(const Trial& trial, const PipelineOptions& options, PipelineResult& r) {
  PipelineOptions o = options;
  if (!o.fits.wants("minjerk")) o.fits.models.push_back("minjerk");
  o.validate();
  smooth_stage(trial, o, r);
  segment_stage(trial, o, r);
  fit_stage(trial, o, r);
  invariants_stage(trial, o, r);
}

PipelineResult analyse_trial(const Trial& trial, const PipelineOptions& options) {
  PipelineResult r;
  analyse_trial(trial, options, r);
  return r;
}

}  // namespace motionkit
