#include "motionkit/smoothing/lambda_selection.hpp"

#include <unsupported/Eigen/FFT>
#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>

#include "ja_system.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

struct Bracket {
  double lo, hi;  // log λ
};

// Minimises f over log λ in [lo, hi]: coarse grid, then golden section around the best point.
std::pair<double, double> minimise_log(const std::function<double(double)>& f, Bracket range, int grid, int& evaluations,
                                       bool& at_bound) {
  std::vector<double> xs(static_cast<size_t>(grid)), fs(static_cast<size_t>(grid));
  for (int i = 0; i < grid; ++i) {
    xs[static_cast<size_t>(i)] = range.lo + (range.hi - range.lo) * i / (grid - 1);
    fs[static_cast<size_t>(i)] = f(xs[static_cast<size_t>(i)]);
    ++evaluations;
  }
  const auto best = static_cast<int>(std::min_element(fs.begin(), fs.end()) - fs.begin());
  at_bound = best == 0 || best == grid - 1;
  // Brent's method (parabolic steps, golden-section fallback) on the bracket around the best
  // grid point, to 0.3% in λ: ≈ 6 solves where plain golden section needs ≈ 14.
  double a = xs[static_cast<size_t>(std::max(best - 1, 0))], b = xs[static_cast<size_t>(std::min(best + 1, grid - 1))];
  const double golden = 0.3819660112501051;
  const double tol = 1.5e-3;
  double x = xs[static_cast<size_t>(best)], w = x, v = x;
  double fx = fs[static_cast<size_t>(best)], fw = fx, fv = fx;
  double d = 0, e = 0;
  for (int iteration = 0; iteration < 60; ++iteration) {
    const double xm = 0.5 * (a + b);
    if (std::abs(x - xm) <= 2 * tol - 0.5 * (b - a)) break;
    bool parabolic = false;
    if (std::abs(e) > tol) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2 * (q - r);
      if (q > 0) p = -p;
      q = std::abs(q);
      const double previous = e;
      e = d;
      if (std::abs(p) < std::abs(0.5 * q * previous) && p > q * (a - x) && p < q * (b - x)) {
        d = p / q;
        const double u = x + d;
        if (u - a < 2 * tol || b - u < 2 * tol) d = xm >= x ? tol : -tol;
        parabolic = true;
      }
    }
    if (!parabolic) {
      e = x >= xm ? a - x : b - x;
      d = golden * e;
    }
    const double u = std::abs(d) >= tol ? x + d : x + (d >= 0 ? tol : -tol);
    const double fu = f(u);
    ++evaluations;
    if (fu <= fx) {
      (u >= x ? a : b) = x;
      v = w, fv = fw, w = x, fw = fx, x = u, fx = fu;
    } else {
      (u < x ? a : b) = u;
      if (fu <= fw || w == x) {
        v = w, fv = fw, w = u, fw = fu;
      } else if (fu <= fv || v == x || v == w) {
        v = u, fv = fu;
      }
    }
  }
  return {x, fx};
}

struct Fit {
  double rss;      // Σ w̃ e² / mean(w̃), all coordinates (per-sample scale)
  double dof;      // per coordinate
  double penalty;  // scaled
  double log_det;
};

// The search needs residuals, dof and log det, not derivatives 3–5: no refinement.
Fit fit_at(detail::JaSystem& system, double lambda, bool need_dof, bool refined = false) {
  system.solve(lambda, refined);
  Fit f{system.weighted_rss() / system.mean_weight(), 0.0, system.penalty_scaled(), system.log_det()};
  if (need_dof) {
    system.compute_marginals(false);
    f.dof = system.trace_hat();
  }
  return f;
}

// Per-sample noise variance from a fit: RSS / (d (n − dof)).
double noise_variance(const Fit& f, double n, double d) { return f.rss / (d * std::max(1.0, n - f.dof)); }

}  // namespace

LambdaMode parse_lambda_mode(const std::string& text) {
  if (text == "auto") return LambdaMode::per_order;
  if (text == "gcv") return LambdaMode::gcv;
  if (text == "ml") return LambdaMode::ml;
  if (text == "discrepancy") return LambdaMode::discrepancy;
  if (text == "fixed") return LambdaMode::fixed;
  throw OptionError("lambda = '" + text + "': must be auto, gcv, ml, discrepancy or a number (s⁻¹)");
}

const char* lambda_mode_name(LambdaMode mode) {
  switch (mode) {
    case LambdaMode::fixed: return "fixed";
    case LambdaMode::gcv: return "gcv";
    case LambdaMode::ml: return "ml";
    case LambdaMode::discrepancy: return "discrepancy";
    case LambdaMode::per_order: return "auto";
  }
  return "unknown";
}

void LambdaSearch::validate() const {
  if (!(min_cutoff_hz > 0)) throw OptionError("min_cutoff_hz = " + format_number(min_cutoff_hz) + ": must be > 0");
  if (!(max_cutoff_hz >= 0) || !std::isfinite(max_cutoff_hz)) {
    throw OptionError("max-cutoff = " + format_number(max_cutoff_hz) + ": must be ≥ 0 Hz (0 = no cap)");
  }
  if (!(max_cutoff_fraction > 0 && max_cutoff_fraction <= 0.5)) {
    throw OptionError("max_cutoff_fraction = " + format_number(max_cutoff_fraction) + ": must be in (0, 0.5]");
  }
  if (grid_points < 5) throw OptionError("grid_points = " + std::to_string(grid_points) + ": must be ≥ 5");
  if (!(noise_sd >= 0) || !std::isfinite(noise_sd)) throw OptionError("noise-sd = " + format_number(noise_sd) + ": must be ≥ 0");
}

LambdaChoice select_lambda(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const JaOptions& base, LambdaMode mode,
                           const LambdaSearch& search) {
  search.validate();
  base.validate(y.cols());
  detail::JaSystem system(t, y, base.boundary, base.start, base.end);
  const double n = static_cast<double>(system.observed()), d = static_cast<double>(y.cols());
  const double rate = 1.0 / system.scale();
  double top_hz = search.max_cutoff_fraction * rate;
  if (search.max_cutoff_hz > 0) top_hz = std::min(top_hz, search.max_cutoff_hz);
  Bracket range{std::log(2 * M_PI * search.min_cutoff_hz), std::log(2 * M_PI * top_hz)};
  if (!(range.hi > range.lo)) {
    throw InputError("the search range of λ is empty: its lower end " + format_number(search.min_cutoff_hz) +
                     " Hz is above its upper end " + format_number(top_hz) + " Hz (median sample rate " +
                     format_number(rate) + " Hz); check the time column and its unit");
  }
  LambdaChoice choice;
  choice.mode = mode;
  const double k = system.nullity();

  auto gcv = [&](double log_lambda) {
    const Fit f = fit_at(system, std::exp(log_lambda), true);
    const double denominator = 1.0 - f.dof / n;
    return (f.rss / (n * d)) / (denominator * denominator);
  };
  auto ml = [&](double log_lambda) {
    const Fit f = fit_at(system, std::exp(log_lambda), false);
    const double lambda6 = system.lambda_scaled6();
    const double j = f.penalty + lambda6 * f.rss * system.mean_weight();
    const double sigma2 = j / (lambda6 * d * (n - k));
    return d * (n - k) * std::log(sigma2) - 6.0 * d * k * std::log(std::exp(log_lambda) * system.scale()) + d * f.log_det;
  };

  switch (mode) {
    case LambdaMode::fixed:
      choice.lambda.fill(base.lambda);
      break;
    case LambdaMode::gcv:
    case LambdaMode::ml: {
      auto [x, fx] = minimise_log(mode == LambdaMode::gcv ? std::function<double(double)>(gcv) : std::function<double(double)>(ml),
                                  range, search.grid_points, choice.evaluations, choice.at_bound);
      choice.lambda.fill(std::exp(x));
      choice.criterion = fx;
      break;
    }
    case LambdaMode::discrepancy: {
      if (!(search.noise_sd > 0)) throw OptionError("lambda = discrepancy needs the noise SD (--noise-sd > 0)");
      const double target = search.noise_sd * search.noise_sd;
      auto excess = [&](double log_lambda) {
        ++choice.evaluations;
        return fit_at(system, std::exp(log_lambda), false).rss / (n * d) - target;
      };
      double lo = range.lo, hi = range.hi;  // the mean square residual falls as λ grows
      if (excess(hi) > 0) {
        lo = hi;
        choice.at_bound = true;
      } else if (excess(lo) < 0) {
        hi = lo;
        choice.at_bound = true;
      }
      while (hi - lo > 1e-4) {
        const double mid = 0.5 * (lo + hi);
        (excess(mid) > 0 ? lo : hi) = mid;
      }
      choice.lambda.fill(std::exp(0.5 * (lo + hi)));
      break;
    }
    case LambdaMode::per_order: {
      // Pilot: GCV, for the noise level and the gap filling.
      auto [x, fx] = minimise_log(gcv, range, search.grid_points, choice.evaluations, choice.at_bound);
      const double pilot = std::exp(x);
      const Fit f = fit_at(system, pilot, true, true);  // its spline fills the periodogram's grid
      ++choice.evaluations;
      const double noise_var = search.noise_sd > 0 ? search.noise_sd * search.noise_sd : noise_variance(f, n, d);
      // Data on an even grid of the median step; gaps and uneven samples from the pilot spline.
      JaSpline spline;
      const Kinematics at_knots = detail::kinematics_at_knots(system, t, &spline);
      const double step = system.scale();
      const auto m = static_cast<Eigen::Index>(std::floor((t(t.size() - 1) - t(0)) / step + 1e-6)) + 1;
      const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(m, t(0), t(0) + step * static_cast<double>(m - 1));
      const Kinematics pilot_grid = evaluate(spline, grid);
      Eigen::MatrixXd data = pilot_grid.value[0];
      const bool even = m == t.size() && (grid - t).cwiseAbs().maxCoeff() < 1e-9 * step;
      // Evenly sampled: the data themselves (the pilot only fills gaps). Uneven: the pilot on
      // the even grid, which holds no noise, so no noise floor is subtracted below.
      if (even) {
        for (Eigen::Index i = 0; i < m; ++i) {
          if (!y.row(i).array().isNaN().any()) data.row(i) = y.row(i);
        }
      }
      // Remove the quintic matching the pilot's position, velocity and acceleration at both ends,
      // so that the periodic extension is smooth and leakage does not raise the high frequencies.
      const double T = grid(m - 1) - grid(0);
      Eigen::MatrixXd detrended = data;
      {
        detail::Block a = detail::Block::Zero(), b = detail::Block::Zero(), left, right;
        for (int o = 0; o < 3; ++o) {
          a.row(o).head(y.cols()) = at_knots.value[static_cast<size_t>(o)].row(0);
          b.row(o).head(y.cols()) = at_knots.value[static_cast<size_t>(o)].row(t.size() - 1);
        }
        detail::hermite_high_orders(a, b, T, left, right);
        for (Eigen::Index i = 0; i < m; ++i) {
          const double u = grid(i) - grid(0);
          const auto poly = (a.row(0) + a.row(1) * u + a.row(2) * (u * u / 2) + left.row(0) * (u * u * u / 6) +
                             left.row(1) * (u * u * u * u / 24) + left.row(2) * (u * u * u * u * u / 120))
                                .eval();
          detrended.row(i) -= poly.head(y.cols());
        }
      }
      // One-sided periodogram (power per bin, all coordinates) and the noise floor per bin.
      Eigen::FFT<double> fft;
      const Eigen::Index bins = m / 2 + 1;
      Eigen::VectorXd power = Eigen::VectorXd::Zero(bins);
      for (Eigen::Index c = 0; c < y.cols(); ++c) {
        std::vector<double> series(detrended.col(c).data(), detrended.col(c).data() + m);
        std::vector<std::complex<double>> spectrum;
        fft.fwd(spectrum, series);
        for (Eigen::Index j = 0; j < bins; ++j) power(j) += std::norm(spectrum[static_cast<size_t>(j)]) / static_cast<double>(m);
      }
      const double floor = even ? d * noise_var : 0.0;
      // Smooth the periodogram over neighbouring bins (its raw values scatter by 100%), and keep
      // signal power only below the band edge: the first bin where the smoothed power falls to
      // twice the noise floor. Beyond it, power minus floor is noise (biased up by max(0, ·) and
      // weighted by ω^{2k}), not signal.
      const Eigen::Index half_width = std::max<Eigen::Index>(2, bins / 200);
      Eigen::VectorXd signal = Eigen::VectorXd::Zero(bins);
      for (Eigen::Index j = 1; j < bins; ++j) {
        const Eigen::Index lo = std::max<Eigen::Index>(1, j - half_width), hi = std::min(bins - 1, j + half_width);
        const double smoothed = power.segment(lo, hi - lo + 1).mean();
        if (even && smoothed < 2.0 * floor) break;
        signal(j) = std::max(0.0, smoothed - floor);
      }
      const double noise_per_bin = d * noise_var;
      const double d_omega = 2 * M_PI / (static_cast<double>(m) * step);
      std::array<double, 6> best_error;
      best_error.fill(std::numeric_limits<double>::infinity());
      const int candidates = 240;
      for (int c = 0; c < candidates; ++c) {
        const double log_lambda = range.lo + (range.hi - range.lo) * c / (candidates - 1);
        const double lambda6 = std::exp(6 * log_lambda);
        std::array<double, 6> error{};
        for (Eigen::Index j = 1; j < bins; ++j) {
          const double omega = d_omega * static_cast<double>(j), omega6 = std::pow(omega, 6);
          const double h = lambda6 / (lambda6 + omega6);
          const double term = (1 - h) * (1 - h) * signal(j) + h * h * noise_per_bin;
          double weight = 1.0;
          for (int o = 0; o < 6; ++o, weight *= omega * omega) error[static_cast<size_t>(o)] += weight * term;
        }
        for (int o = 0; o < 6; ++o) {
          if (error[static_cast<size_t>(o)] < best_error[static_cast<size_t>(o)]) {
            best_error[static_cast<size_t>(o)] = error[static_cast<size_t>(o)];
            choice.lambda[static_cast<size_t>(o)] = std::exp(log_lambda);
          }
        }
      }
      // GCV is close to the position optimum (order 0); the spectral estimate, whose absolute
      // level depends on how far the signal band is resolved, supplies the ratios λ_k / λ_0.
      const double spectral_position = choice.lambda[0];
      for (double& l : choice.lambda) l = pilot * l / spectral_position;
      choice.criterion = fx;
      choice.noise_sd = std::sqrt(noise_var);
      break;
    }
  }
  if (choice.noise_sd == 0.0) {
    const Fit f = fit_at(system, choice.lambda[0], true);
    ++choice.evaluations;
    choice.noise_sd = search.noise_sd > 0 ? search.noise_sd : std::sqrt(noise_variance(f, n, d));
  }
  choice.message = std::string("λ (") + lambda_mode_name(mode) + ") = " + format_number(choice.lambda[0]) + " s⁻¹" +
                   (choice.at_bound ? " (at the end of the search range)" : "");
  return choice;
}

}  // namespace motionkit
