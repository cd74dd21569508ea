#include "motionkit/fitting/macc_fit.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <limits>

#include "ceres_support.hpp"
#include "levenberg_marquardt.hpp"
#include "models/macc_closed_form.hpp"
#include "models/minimum_jerk_closed_form.hpp"
#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"
#include "motionkit/models/macc.hpp"

namespace motionkit {

void MaccFitOptions::validate() const {
  if (!(max_deviation > 0 && max_deviation < M_PI)) {
    throw OptionError("max-deviation = " + format_number(max_deviation) + ": must be in (0, π) rad");
  }
  if (!(timing_margin >= 0) || !std::isfinite(timing_margin)) {
    throw OptionError("timing-margin = " + format_number(timing_margin) + ": must be ≥ 0 (a fraction of T)");
  }
  if (max_iterations < 1) throw OptionError("max-iterations = " + std::to_string(max_iterations) + ": must be ≥ 1");
  if (window != "half" && window != "full") throw OptionError("macc-window = '" + window + "': must be half or full");
  if (data != "position" && data != "speed") throw OptionError("macc-data = '" + data + "': must be position or speed");
  if (!(min_r2 >= 0 && min_r2 < 1)) throw OptionError("min-r2 = " + format_number(min_r2) + ": must be in [0, 1)");
}

namespace {

// θ bounds: u_norm from 24 (1 + 2e-9) to 24 (1 + e^5) ≈ 3586 L/T³, far beyond the outlier
// bound 65; a fit that ends at the upper bound says the data look like unbounded jerk.
constexpr double kThetaLow = -20.0, kThetaHigh = 5.0;

// u = 24 L/T³ (1 + e^θ): feasible for every θ (formulas.md §5: u_m2 ≥ 24 L/T³).
template <typename S, typename SL>
S jerk_limit(const SL& L, const S& T, const S& theta) {
  using std::exp;
  return 24.0 * L / (T * T * T) * (1.0 + exp(theta));
}

struct SpeedResidual {
  const double* t;
  const double* speed;
  int n;
  double L;
  template <typename S>
  bool operator()(const S* theta, const S* t0, const S* T, S* r) const {
    const S u = jerk_limit(L, T[0], theta[0]);
    for (int i = 0; i < n; ++i) r[i] = detail::macc_speed(S(L), T[0], u, t[i] - t0[0]) - speed[i];
    return true;
  }
};

// The position fit on the internal Levenberg–Marquardt: θ = [θ_u, t0, T, L, start (D)],
// residuals r_ic = start_c + e_c x_macc(t_i − t0; L, T, u(θ_u)) − x_ic along the unit direction
// e. x_macc and its derivatives in (θ_u, t0, T, L) come from one 4-wide jet per sample, so
// with |e| = 1 the normal equations are, per sample, a·aᵀ for the model block, e_c a for the
// coupling to start_c and 1 on start's diagonal (a = ∂x_macc/∂(θ_u, t0, T, L)). L is held
// (equal bounds) unless `free_L`.
// Leaves JᵀJ at the solution in `jtj` (the Fisher information times σ²).
template <int D>
void solve_positions(const Eigen::VectorXd& t, const Eigen::MatrixXd& x, double& L, bool free_L,
                     const Eigen::VectorXd& direction, double& theta, double& t0, double& T, const FitBounds& b,
                     int max_iterations, FitSummary& summary, Eigen::MatrixXd& jtj) {
  using Jet = ceres::Jet<double, 4>;
  const Eigen::Index n = t.size();
  constexpr int p = 4 + D;
  Eigen::MatrixXd residuals(n, D);
  const Eigen::Matrix<double, D, 1> e = direction;  // fixed size: no temporaries per sample
  auto evaluate = [&](const Eigen::VectorXd& q, Eigen::VectorXd* g, Eigen::MatrixXd* a) {
    if (g) g->setZero(), a->setZero();
    const Jet theta_u(q(0), 0), start_t(q(1), 1), duration(q(2), 2), length(q(3), 3);
    const Jet u = jerk_limit(length, duration, theta_u);
    const detail::MaccSwitching<Jet> switching = detail::macc_switching(length, duration, u);
    for (Eigen::Index i = 0; i < n; ++i) {
      const Jet along = detail::macc_position(length, duration, u, switching, Jet(t(i)) - start_t);
      double projected = 0.0;
      Eigen::Matrix<double, D, 1> r;
      for (int c = 0; c < D; ++c) {
        r(c) = q(4 + c) + e(c) * along.a - x(i, c);
        residuals(i, c) = r(c);
        projected += r(c) * e(c);
      }
      if (!g) continue;
      const Eigen::Vector4d partial = along.v;
      g->head<4>() += projected * partial;
      g->tail<D>() += r;
      a->topLeftCorner<4, 4>() += partial * partial.transpose();
      a->topRightCorner<4, D>() += partial * e.transpose();
    }
    if (a) {
      a->bottomRightCorner<D, D>() = static_cast<double>(n) * Eigen::Matrix<double, D, D>::Identity();
      a->bottomLeftCorner<D, 4>() = a->topRightCorner<4, D>().transpose();
    }
    return 0.5 * residuals.squaredNorm();
  };
  detail::LmProblem problem(p, evaluate);
  problem.lower(0) = kThetaLow;
  problem.upper(0) = kThetaHigh;
  problem.lower(1) = b.t0_min;
  problem.upper(1) = b.t0_max;
  problem.lower(2) = b.T_min;
  problem.upper(2) = b.T_max;
  problem.lower(3) = free_L ? b.L_min : L;
  problem.upper(3) = free_L ? b.L_max : L;
  Eigen::VectorXd q(p);
  q << theta, t0, T, L, x.row(0).transpose();
  detail::LmOptions lm;
  lm.max_iterations = max_iterations;
  summary = detail::levenberg_marquardt(problem, q, lm);
  Eigen::VectorXd g(p);
  jtj.resize(p, p);
  evaluate(q, &g, &jtj);
  theta = q(0);
  t0 = q(1);
  T = q(2);
  L = q(3);
}

// Minimum-jerk speed L/T · 30τ²(1 − τ)² at s after the onset.
double minimum_jerk_speed(double L, double T, double s) { return L / T * detail::minimum_jerk_shape_rate(s / T); }

}  // namespace

MaccFit fit_macc(const Kinematics& k, const Eigen::VectorXd& t_x, const Eigen::MatrixXd& x, const Movement& m,
                 const FitWindow& window, const MaccFitOptions& o) {
  o.validate();
  detail::check_kinematics("fit_macc", "k", k, 2);
  detail::check_rows("fit_macc", "t_x", t_x.size(), "x", x.rows());
  MaccFit fit;
  fit.index = m.index;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto fail = [&](const std::string& why) {
    fit.T = fit.t0 = fit.u_max = fit.u_norm = fit.t1 = fit.t2 = fit.c0 = fit.vmax_pred = nan;
    fit.vel_mse_macc = fit.vel_mse_mjc = fit.r2 = fit.u_norm_se = fit.t0_se = fit.T_se = nan;
    fit.summary.message = why;
    fit.reason = "not fitted: " + why;
    fit.better_model = "none";
    return fit;
  };
  const int d = static_cast<int>(x.cols());
  if (d < 1 || d > 3) throw InputError("MACC fit: " + std::to_string(d) + " coordinates; 1 to 3 supported");
  const Eigen::VectorXd& t = k.t;
  // The speed at sample i (computed where needed: a long trial has many movements).
  auto speed = [&](Eigen::Index i) { return k.value[1].row(i).norm(); };
  if (!(m.offset_t > m.onset_t)) return fail("the movement has no duration (offset ≤ onset)");
  const auto [first, last] = detail::sample_range(t, m.onset_t, m.offset_t);
  if (last - first < 4) return fail("too few samples in the movement");
  Eigen::Index peak = first;
  for (Eigen::Index i = first; i < last; ++i) {
    if (speed(i) > speed(peak)) peak = i;
  }
  // L: the displacement between the rests around the movement (the threshold crossings miss
  // the slow start and end, ≈0.4% of L at 5%).
  {
    const double rest = 0.5 * m.duration() * o.timing_margin;
    fit.L = (interpolate_row(k.t, k.value[0], std::min(window.stop, m.offset_t + rest)) -
             interpolate_row(k.t, k.value[0], std::max(window.start, m.onset_t - rest)))
                .norm();
  }
  fit.vmax_meas = speed(peak);
  if (!(fit.L > 0)) return fail("the movement has zero amplitude");
  // Peak time between samples: the vertex of the parabola through the three samples around it.
  double t_peak = t(peak);
  if (peak > 0 && peak + 1 < t.size()) {
    const double a = speed(peak - 1), b = speed(peak), c = speed(peak + 1);
    const double den = a - 2 * b + c;
    if (den < 0) t_peak += std::clamp(0.5 * (a - c) / den, -0.5, 0.5) * 0.5 * (t(peak + 1) - t(peak - 1));
  }
  double onset = m.method == "macc" ? m.onset_t : macc_onset(k, peak, o.max_deviation);
  onset = std::max(onset, window.start);
  double T = 2 * (t_peak - onset);  // paper 001 §4.2
  const double step = (t(last - 1) - t(first)) / static_cast<double>(std::max<Eigen::Index>(1, last - first - 1));
  if (!(T > 4 * step)) return fail("onset to peak speed spans fewer than 2 samples; no MACC window");
  FitBounds bounds = fit_bounds(m);
  bounds.T_min = std::max(bounds.T_min, 4 * step);
  bounds.T_max = std::max(bounds.T_max, 2 * bounds.T_min);
  bounds.L_min = std::max(bounds.L_min, 1e-3 * fit.L);  // an unknown amplitude leaves L_min 0
  const bool free_timing = o.fit_timing || o.data == "position";
  // Fitted timing starts inside its bounds; the paper's fixed timing is kept as it is and
  // judged against them below.
  if (free_timing) T = std::clamp(T, bounds.T_min, bounds.T_max);

  // Initial θ from the peak speed: with g = 8 V T / L and w = u T³ / L, the peak speed formula
  // V = (T² u − sqrt(T u (T³ u − 24 L))) / 8 inverts to w = g² / (2g − 24) (g > 12).
  auto theta_for = [&](double duration) {
    const double g = 8 * fit.vmax_meas * duration / fit.L;
    const double w = std::clamp(g > 12.5 ? g * g / (2 * g - 24) : 1000.0, 24.5, 1000.0);
    return std::log(w / 24 - 1);
  };
  double theta = theta_for(T);
  double t0 = free_timing ? std::clamp(onset, bounds.t0_min, bounds.t0_max) : onset;
  Eigen::MatrixXd information;  // JᵀJ of the position fit at its solution
  ceres::Solver::Summary summary;
  FitSummary position_summary;
  const double window_start = free_timing ? std::max(window.start, onset - o.timing_margin * T) : onset;
  FitWindow fit_range{window_start, t_peak};  // the data the fit uses
  // The minimum-jerk comparison profile (peak speed 1.875 L/T), fitted to the same positions.
  double mj_t0 = nan, mj_T = nan, mj_L = nan;
  if (o.data == "position") {
    const bool full = o.window == "full";
    fit_range.stop = full ? std::min(window.stop, m.offset_t + o.timing_margin * T) : t_peak;
    const auto [a, b] = detail::sample_range(t_x, window_start, fit_range.stop);
    const int n = static_cast<int>(b - a);
    if (n < 4 + d) return fail("onset to peak speed holds fewer than " + std::to_string(4 + d) + " samples");
    Eigen::VectorXd direction =
        interpolate_row(k.t, k.value[0], m.offset_t) - interpolate_row(k.t, k.value[0], m.onset_t);
    direction /= direction.norm();
    const Eigen::VectorXd ts = t_x.segment(a, n);
    const Eigen::MatrixXd xs = x.middleRows(a, n);
    MinimumJerkFitOptions mo;
    mo.margin = fit_range.stop - fit_range.start;  // covers the whole range; the window clips it
    mo.standard_errors = false;                     // only its timing and amplitude are used
    const MinimumJerkFit mj = fit_minimum_jerk(t_x, x, m, fit_range, mo);
    if (std::isfinite(mj.T)) {
      mj_t0 = mj.t0;
      mj_T = mj.T;
      mj_L = (mj.end - mj.start).norm();
    }
    // One start, from the onset rule. (A second start from the minimum-jerk fit's timing was
    // tried: it changed no result on the 150 MACC reaches of bench/fit_targets and cost 40%
    // more time. The u_norm outliers there are ties in the data: a slow, small reach at
    // 0.3 mm noise is fitted as well by a near-constant-acceleration profile with a shorter T.)
    switch (d) {
      case 1: solve_positions<1>(ts, xs, fit.L, full, direction, theta, t0, T, bounds, o.max_iterations, position_summary, information); break;
      case 2: solve_positions<2>(ts, xs, fit.L, full, direction, theta, t0, T, bounds, o.max_iterations, position_summary, information); break;
      default: solve_positions<3>(ts, xs, fit.L, full, direction, theta, t0, T, bounds, o.max_iterations, position_summary, information); break;
    }
    fit.samples = n;
    // r² over the fitted samples, and the standard errors (JᵀJ)⁻¹ σ² with σ² = SS_res / (n·d − p)
    // (p = 4 + d, or 3 + d with L held), the Cramér–Rao bound evaluated at the estimate;
    // u_norm = 24 (1 + e^θ) so SE(u_norm) = 24 e^θ SE(θ).
    const double ss_res = 2 * position_summary.cost;
    const double ss_tot = (xs.rowwise() - xs.colwise().mean()).squaredNorm();
    fit.r2 = ss_tot > 0 ? 1 - ss_res / ss_tot : nan;
    std::vector<Eigen::Index> free = {0, 1, 2};
    if (full) free.push_back(3);
    for (int c = 0; c < d; ++c) free.push_back(4 + c);
    const auto p = static_cast<Eigen::Index>(free.size());
    Eigen::MatrixXd held(p, p);
    for (Eigen::Index i = 0; i < p; ++i) {
      for (Eigen::Index j = 0; j < p; ++j) held(i, j) = information(free[static_cast<size_t>(i)], free[static_cast<size_t>(j)]);
    }
    const double dof = static_cast<double>(n) * d - static_cast<double>(p);
    const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(held);
    const Eigen::VectorXd values = eig.eigenvalues();
    if (dof > 0 && values(0) > 1e-14 * values(p - 1)) {
      const Eigen::MatrixXd covariance =
          eig.eigenvectors() * values.cwiseInverse().asDiagonal() * eig.eigenvectors().transpose() * (ss_res / dof);
      fit.u_norm_se = 24 * std::exp(theta) * std::sqrt(covariance(0, 0));
      fit.t0_se = std::sqrt(covariance(1, 1));
      fit.T_se = std::sqrt(covariance(2, 2));
    }
  } else {
    const auto [a, b] = detail::sample_range(t, window_start, t_peak);
    const int n = static_cast<int>(b - a);
    if (n < 4) return fail("onset to peak speed holds fewer than 4 samples");
    const Eigen::VectorXd window_speed = k.value[1].middleRows(a, n).rowwise().norm();
    ceres::Problem problem;
    auto* cost = new ceres::AutoDiffCostFunction<SpeedResidual, ceres::DYNAMIC, 1, 1, 1>(
        new SpeedResidual{t.data() + a, window_speed.data(), n, fit.L}, n);
    problem.AddResidualBlock(cost, nullptr, &theta, &t0, &T);
    problem.SetParameterLowerBound(&theta, 0, kThetaLow);
    problem.SetParameterUpperBound(&theta, 0, kThetaHigh);
    if (o.fit_timing) {
      problem.SetParameterLowerBound(&T, 0, bounds.T_min);
      problem.SetParameterUpperBound(&T, 0, bounds.T_max);
      problem.SetParameterLowerBound(&t0, 0, bounds.t0_min);
      problem.SetParameterUpperBound(&t0, 0, bounds.t0_max);
    } else {
      problem.SetParameterBlockConstant(&t0);
      problem.SetParameterBlockConstant(&T);
    }
    ceres::Solve(detail::solver_options(o.max_iterations), &problem, &summary);
    fit.samples = n;
    // r² of the speed over the window; no standard errors (the smoothed speed's errors are
    // correlated, so least squares on it has no Fisher information to report).
    const double ss_tot = (window_speed.array() - window_speed.mean()).square().sum();
    fit.r2 = ss_tot > 0 ? 1 - 2 * summary.final_cost / ss_tot : nan;
  }
  fit.summary = o.data == "position" ? position_summary : detail::summarize(summary);
  fit.t0 = t0;
  fit.T = T;
  fit.u_max = jerk_limit(fit.L, T, theta);
  fit.u_norm = fit.u_max * T * T * T / fit.L;
  const MaccProfile profile = macc_profile(fit.L, T, fit.u_max);
  fit.t1 = profile.t1;
  fit.t2 = profile.t2;
  fit.c0 = profile.c0;
  fit.vmax_pred = macc_peak_speed(profile);
  // Both models on the same window of the measured speed, each with its own best timing (the
  // speed fit compares minimum jerk with its own L, T and t0).
  if (!std::isfinite(mj_T)) {
    mj_t0 = t0;
    mj_T = T;
    mj_L = fit.L;
  }
  const double compare_stop = o.data == "position" && o.window == "full" ? fit_range.stop : t0 + T / 2;
  const auto [a, b] = detail::sample_range(t, std::max(fit_range.start, std::min(t0, mj_t0)), compare_stop);
  double macc_se = 0, mjc_se = 0;
  for (Eigen::Index i = a; i < b; ++i) {
    macc_se += std::pow(detail::macc_speed(fit.L, T, fit.u_max, t(i) - t0) - speed(i), 2);
    mjc_se += std::pow(minimum_jerk_speed(mj_L, mj_T, t(i) - mj_t0) - speed(i), 2);
  }
  const double count = static_cast<double>(std::max<Eigen::Index>(1, b - a));
  fit.vel_mse_macc = macc_se / count;
  fit.vel_mse_mjc = mjc_se / count;
  fit.outlier = fit.u_norm < 27 || fit.u_norm > 65;
  fit.lower_limit_feasible = macc_lower_limit_feasible(profile, fit.u_max);
  std::vector<BoundedValue> checked = {{"u_norm", fit.u_norm, 24 * (1 + std::exp(kThetaLow)), 24 * (1 + std::exp(kThetaHigh))}};
  checked.push_back({"t0", t0, bounds.t0_min, bounds.t0_max});
  checked.push_back({"T", T, bounds.T_min, bounds.T_max});
  checked.push_back({"L", fit.L, bounds.L_min, bounds.L_max});
  fit.reason = fit_invalid_reason(fit.summary, checked, fit.r2, o.min_r2);
  fit.valid = fit.reason.empty();
  // The comparison needs a valid MACC fit and a minimum-jerk profile fitted on the same data.
  fit.better_model = !fit.valid || !std::isfinite(fit.vel_mse_mjc) ? "none"
                     : fit.vel_mse_macc <= fit.vel_mse_mjc      ? "macc"
                                                                : "mjc";
  return fit;
}

Table macc_table(const std::vector<MaccFit>& fits) {
  using F = MaccFit;
  Table t;
  t.add_column("index", fits, [](const F& f) { return f.index; });
  t.add_column("L", fits, [](const F& f) { return f.L; });
  t.add_column("T", fits, [](const F& f) { return f.T; });
  t.add_column("t0", fits, [](const F& f) { return f.t0; });
  t.add_column("u_max", fits, [](const F& f) { return f.u_max; });
  t.add_column("u_norm", fits, [](const F& f) { return f.u_norm; });
  t.add_column("t1", fits, [](const F& f) { return f.t1; });
  t.add_column("t2", fits, [](const F& f) { return f.t2; });
  t.add_column("c0", fits, [](const F& f) { return f.c0; });
  t.add_column("vmax_pred", fits, [](const F& f) { return f.vmax_pred; });
  t.add_column("vmax_meas", fits, [](const F& f) { return f.vmax_meas; });
  t.add_column("vel_mse_macc", fits, [](const F& f) { return f.vel_mse_macc; });
  t.add_column("vel_mse_mjc", fits, [](const F& f) { return f.vel_mse_mjc; });
  t.add_column("outlier", fits, [](const F& f) { return f.outlier; });
  t.add_column("lower_limit_feasible", fits, [](const F& f) { return f.lower_limit_feasible; });
  t.add_column("better_model", fits, [](const F& f) { return f.better_model; });
  t.add_column("r2", fits, [](const F& f) { return f.r2; });
  t.add_column("u_norm_se", fits, [](const F& f) { return f.u_norm_se; });
  t.add_column("t0_se", fits, [](const F& f) { return f.t0_se; });
  t.add_column("T_se", fits, [](const F& f) { return f.T_se; });
  add_fit_columns(t, fits);
  return t;
}

}  // namespace motionkit
