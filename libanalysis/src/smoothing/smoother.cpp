#include "motionkit/smoothing/smoother.hpp"

#include <charconv>
#include <cmath>
#include <optional>

#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"
#include "ja_system.hpp"

namespace motionkit {
namespace {

// A fixed λ when `text` is a number, else nullopt.
std::optional<double> fixed_lambda(const std::string& text) {
  double value = 0;
  auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec != std::errc() || ptr != text.data() + text.size()) return std::nullopt;
  return value;
}

Eigen::VectorXd resampling_grid(const Eigen::VectorXd& t, double rate_hz) {
  const double span = t(t.size() - 1) - t(0);
  const auto m = static_cast<Eigen::Index>(std::floor(span * rate_hz + 1e-9)) + 1;
  return Eigen::VectorXd::LinSpaced(m, t(0), t(0) + static_cast<double>(m - 1) / rate_hz);
}

}  // namespace

void SmoothingOptions::validate() const {
  if (method != "ja" && method != "fir" && method != "butterworth" && method != "savgol") {
    throw OptionError("method = '" + method + "': must be ja, fir, butterworth or savgol");
  }
  if (auto value = fixed_lambda(lambda)) {
    if (!(*value > 0) || !std::isfinite(*value)) {
      throw OptionError("lambda = " + lambda + ": must be a finite number > 0 (s⁻¹), or auto, gcv, ml, discrepancy");
    }
  } else {
    parse_lambda_mode(lambda);
  }
  if (lambda == "discrepancy" && !(noise_sd > 0)) throw OptionError("lambda = discrepancy needs --noise-sd > 0");
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) throw OptionError("noise-sd = " + format_number(noise_sd) + ": must be ≥ 0");
  if (boundary != "corrected" && boundary != "free" && boundary != "rest") {
    throw OptionError("boundary = '" + boundary + "': must be corrected, free or rest");
  }
  if (!(resample_hz >= 0) || !std::isfinite(resample_hz)) {
    throw OptionError("resample = " + format_number(resample_hz) + ": must be ≥ 0 Hz (0 = the sample times)");
  }
}

namespace {

SmoothingResult smooth_baseline(const Trial& trial, const SmoothingOptions& options) {
  SmoothingResult result;
  SmoothingSummary& s = result.summary;
  s.method = options.method;
  auto& p = s.parameters;
  p["method"] = options.method;
  if (options.method == "fir") {
    result.kinematics = fir_smooth(trial.t, trial.positions, options.fir);
    s.cutoff_hz.fill(options.fir.cutoff_hz);
    p["taps"] = static_cast<double>(options.fir.taps);
    p["cutoff_hz"] = options.fir.cutoff_hz;
    p["window"] = options.fir.window;
    p["derivatives"] = std::string("central differences");
  } else if (options.method == "butterworth") {
    result.kinematics = butterworth_smooth(trial.t, trial.positions, options.butterworth);
    s.cutoff_hz.fill(options.butterworth.cutoff_hz);
    p["order"] = static_cast<double>(options.butterworth.order);
    p["cutoff_hz"] = options.butterworth.cutoff_hz;
    p["dual_pass_correction"] = options.butterworth.dual_pass_correction ? 1.0 : 0.0;
    p["derivatives"] = std::string("central differences");
  } else {
    result.kinematics = savitzky_golay(trial.t, trial.positions, options.savgol);
    const double rate = 1.0 / ((trial.t(trial.samples() - 1) - trial.t(0)) / static_cast<double>(trial.samples() - 1));
    p["window_samples"] = static_cast<double>(options.savgol.samples(rate));
    p["window_s"] = static_cast<double>(options.savgol.samples(rate)) / rate;
    p["poly"] = static_cast<double>(options.savgol.poly);
    p["derivatives"] = std::string("analytic");
  }
  const Eigen::MatrixXd residual = result.kinematics.value[0] - trial.positions;
  s.noise_sd = std::sqrt(residual.squaredNorm() / static_cast<double>(residual.size()));
  s.parameters["noise_sd_is"] = std::string("rms residual");
  return result;
}

}  // namespace

SmoothingResult smooth(const Trial& trial, const SmoothingOptions& options) {
  options.validate();
  if (options.method != "ja") {
    try {
      return smooth_baseline(trial, options);
    } catch (const InputError& e) {
      throw InputError(trial.source_file + ": trial '" + trial.id + "' of subject '" + trial.subject + "': " + e.what());
    }
  }
  JaOptions ja;
  ja.boundary = options.boundary == "rest"   ? JaBoundary::rest
                : options.boundary == "free" ? JaBoundary::free
                                             : JaBoundary::corrected;
  ja.bands = options.bands;
  ja.noise_sd = options.noise_sd;
  SmoothingResult result;
  SmoothingSummary& s = result.summary;
  s.method = "ja";
  try {
    ja.validate(trial.positions.cols());
    // One system for every fit: the λ search leaves it solved at λ_0, the other orders re-solve it.
    detail::JaSystem system(trial.t, trial.positions, ja.boundary, ja.start, ja.end);
    if (auto value = fixed_lambda(options.lambda)) {
      s.lambda.fill(*value);
      s.lambda_mode = "fixed";
      system.solve(*value);
      system.compute_marginals(false);
    } else {
      LambdaSearch search;
      search.noise_sd = options.noise_sd;
      search.max_cutoff_hz = options.max_cutoff_hz;
      search.validate();
      const LambdaChoice choice =
          detail::select_lambda(system, trial.t, trial.positions, parse_lambda_mode(options.lambda), search, 0.0);
      s.lambda = choice.lambda;
      s.lambda_mode = lambda_mode_name(choice.mode);
    }
    const bool resample = options.resample_hz > 0;
    Kinematics& out = result.kinematics;
    out.t = resample ? resampling_grid(trial.t, options.resample_hz) : trial.t;
    const Eigen::VectorXd& grid = out.t;
    // One fit per distinct λ; order k comes from the fit with λ_k.
    for (int k = 0; k < 6; ++k) {
      const auto order = static_cast<size_t>(k);
      if (k > 0 && s.lambda[order] == s.lambda[order - 1]) continue;
      ja.lambda = s.lambda[order];
      int last = k;  // the orders sharing this λ: k … last
      while (last + 1 < 6 && s.lambda[static_cast<size_t>(last + 1)] == s.lambda[order]) ++last;
      if (k > 0) system.solve(ja.lambda);
      JaSpline spline;
      Kinematics at;
      if (k == 0 || options.bands) {
        if (options.bands) system.compute_marginals(true);
        JaResult fit = detail::ja_result(system, trial.t, ja, resample);
        if (k == 0) {
          s.dof = fit.summary.dof;
          s.noise_sd = fit.summary.noise_sd;
          s.gaps = fit.summary.gaps;
        }
        at = std::move(fit.kinematics);
        spline = std::move(fit.spline);
      } else {
        at = detail::kinematics_at_knots(system, trial.t, resample ? &spline : nullptr, resample ? 2 : last);
      }
      if (resample) at = evaluate(spline, grid);
      for (int j = k; j <= last; ++j) {
        out.value[static_cast<size_t>(j)] = std::move(at.value[static_cast<size_t>(j)]);
        if (options.bands && !resample) out.sd[static_cast<size_t>(j)] = at.sd[static_cast<size_t>(j)];
      }
    }
  } catch (const InputError& e) {
    throw InputError(trial.source_file + ": trial '" + trial.id + "' of subject '" + trial.subject + "': " + e.what());
  }
  for (int k = 0; k < 6; ++k) s.cutoff_hz[static_cast<size_t>(k)] = s.lambda[static_cast<size_t>(k)] / (2 * M_PI);
  s.parameters["method"] = std::string("ja");
  s.parameters["lambda_mode"] = s.lambda_mode;
  s.parameters["boundary"] = options.boundary;
  s.parameters["bands"] = options.bands ? 1.0 : 0.0;
  s.parameters["resample_hz"] = options.resample_hz;
  if (options.noise_sd > 0) s.parameters["noise_sd_given"] = options.noise_sd;
  return result;
}

}  // namespace motionkit
