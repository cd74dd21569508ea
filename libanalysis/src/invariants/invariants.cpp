#include "motionkit/invariants/invariants.hpp"

#include <unsupported/Eigen/FFT>

#include <algorithm>
#include <array>
#include <cmath>
#include <complex>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"
#include "motionkit/smoothing/smoother.hpp"
#include "smoothing/ja_system.hpp"

namespace motionkit {

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

double rowdot(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b, Eigen::Index i) { return a.row(i).dot(b.row(i)); }

// First sample index with t ≥ a, and last with t ≤ b.
Eigen::Index first_at_or_after(const Eigen::VectorXd& t, double a) {
  return static_cast<Eigen::Index>(std::lower_bound(t.data(), t.data() + t.size(), a) - t.data());
}
Eigen::Index last_at_or_before(const Eigen::VectorXd& t, double b) {
  return static_cast<Eigen::Index>(std::upper_bound(t.data(), t.data() + t.size(), b) - t.data()) - 1;
}

struct Stats {
  double mean = kNan, sd = kNan, cv = kNan;
};
Stats stats(const std::vector<double>& v) {
  Stats s;
  if (v.empty()) return s;
  double sum = 0;
  for (double x : v) sum += x;
  s.mean = sum / static_cast<double>(v.size());
  double ss = 0;
  for (double x : v) ss += (x - s.mean) * (x - s.mean);
  s.sd = v.size() > 1 ? std::sqrt(ss / static_cast<double>(v.size() - 1)) : 0.0;
  s.cv = s.mean != 0 ? s.sd / std::abs(s.mean) : kNan;
  return s;
}

}  // namespace

Kinematics rest_to_rest_kinematics(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double start_t, double stop_t,
                                   const Eigen::VectorXd& start, const Eigen::VectorXd& end, double lambda,
                                   double lambda_factor) {
  const Eigen::Index d = y.cols();
  detail::check_rows("rest_to_rest_kinematics", "t", t.size(), "y", y.rows());
  detail::check_coordinates("rest_to_rest_kinematics", "y", d, 1, 3);
  detail::check_size("rest_to_rest_kinematics", "start", start.size(), d, "coordinates (one per column of y)");
  detail::check_size("rest_to_rest_kinematics", "end", end.size(), d, "coordinates (one per column of y)");
  // Samples closer than half the median step to an end are left out: a piece much shorter than
  // the others makes derivatives 3–5 near that end differences of nearly equal states (rounding
  // amplified by h⁻³…h⁻⁵; a first piece of 9 µs at 500 Hz gave jerk 10⁴ × too large).
  // The samples from the last before start_t to the first after stop_t (binary search: a
  // long trial has many movements).
  const Eigen::Index lo = std::max<Eigen::Index>(0, first_at_or_after(t, start_t) - 1);
  const Eigen::Index hi = std::min<Eigen::Index>(t.size() - 1, last_at_or_before(t, stop_t) + 1);
  std::vector<double> steps;
  for (Eigen::Index i = lo; i + 1 <= hi; ++i) {
    if (t(i + 1) > start_t && t(i) < stop_t) steps.push_back(t(i + 1) - t(i));
  }
  double guard = 1e-6;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    guard = std::max(guard, 0.5 * steps[steps.size() / 2]);
  }
  std::vector<Eigen::Index> inside;
  for (Eigen::Index i = lo; i <= hi; ++i) {
    if (t(i) > start_t + guard && t(i) < stop_t - guard) inside.push_back(i);
  }
  if (inside.size() < 3) {
    throw InputError("rest-to-rest fit: " + std::to_string(inside.size()) + " samples inside [" + format_number(start_t) +
                     ", " + format_number(stop_t) + "] s; at least 3 needed");
  }
  const auto n = static_cast<Eigen::Index>(inside.size()) + 2;
  Eigen::VectorXd knots(n);
  Eigen::MatrixXd data(n, d);
  knots(0) = start_t;
  knots(n - 1) = stop_t;
  data.row(0).setConstant(kNan);  // the ends carry the prescribed state, not data
  data.row(n - 1).setConstant(kNan);
  for (size_t j = 0; j < inside.size(); ++j) {
    knots(static_cast<Eigen::Index>(j) + 1) = t(inside[j]);
    data.row(static_cast<Eigen::Index>(j) + 1) = y.row(inside[j]);
  }
  JaOptions o;
  o.boundary = JaBoundary::given;
  o.start = {start, Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d)};
  o.end = {end, Eigen::VectorXd::Zero(d), Eigen::VectorXd::Zero(d)};
  o.validate(d);
  detail::JaSystem system(knots, data, o.boundary, o.start, o.end);
  // GCV leaves the system solved (refined) at its λ: re-solved only for another factor.
  const bool searched = !(lambda > 0);
  if (searched) lambda = detail::select_lambda(system, knots, data, LambdaMode::gcv, LambdaSearch{}, 0.0).lambda[0];
  o.lambda = lambda * lambda_factor;
  if (!searched || lambda_factor != 1.0) system.solve(o.lambda);
  return detail::kinematics_at_knots(system, knots);
}

double invariant_lambda_cap(double dt, double L, double T, double scale) {
  // The 5th derivative of the JA spline jumps by λ⁶ w_i (r_i − y_i) at knot i (docs/smoothing.md);
  // the residual r_i − y_i cannot be resolved below the rounding of the coordinates, ε·scale, so
  // each jump carries an error of about λ⁶ dt ε scale, i.e. (λ dt)⁶ ε scale / dt⁵ in crackle,
  // against the signal's 720 L / T⁵ (a rest-to-rest reach, formulas.md §2). Kept below 1e-3 of
  // it: (λ dt)⁶ ≤ 1e-3 · 720 (L / scale) (dt / T)⁵ / ε. And λ dt ≤ 1 whatever that gives: beyond,
  // the fit nearly interpolates and the Hermite pieces difference states (docs/smoothing.md).
  constexpr double eps = std::numeric_limits<double>::epsilon();
  const double bound = std::pow(1e-3 * 720 * (L / scale) * std::pow(dt / T, 5) / eps, 1.0 / 6);
  return std::min(1.0, bound) / dt;
}

Kinematics movement_kinematics(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double start_t, double stop_t,
                               double lambda, double lambda_factor, double* used) {
  detail::check_rows("movement_kinematics", "t", t.size(), "y", y.rows());
  detail::check_coordinates("movement_kinematics", "y", y.cols(), 1, 3);
  // The samples inside the window (the ends are free: no knot is added there).
  const Eigen::Index lo = first_at_or_after(t, start_t), hi = last_at_or_before(t, stop_t);
  std::vector<double> steps;
  for (Eigen::Index i = lo; i + 1 <= hi; ++i) steps.push_back(t(i + 1) - t(i));
  double dt = 0;
  if (!steps.empty()) {
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    dt = steps[steps.size() / 2];
  }
  std::vector<Eigen::Index> inside;
  Eigen::Index observed = 0;
  for (Eigen::Index i = lo; i <= hi; ++i) {
    inside.push_back(i);
    observed += y.row(i).allFinite();
  }
  if (observed < 4 || !(dt > 0)) {
    throw InputError("movement smooth: " + std::to_string(observed) + " observed samples inside [" + format_number(start_t) +
                     ", " + format_number(stop_t) + "] s; at least 4 needed");
  }
  const auto n = static_cast<Eigen::Index>(inside.size());
  Eigen::VectorXd knots(n);
  Eigen::MatrixXd data(n, y.cols());
  double scale = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    knots(j) = t(inside[static_cast<size_t>(j)]);
    data.row(j) = y.row(inside[static_cast<size_t>(j)]);
    if (data.row(j).allFinite()) scale = std::max(scale, data.row(j).cwiseAbs().maxCoeff());
  }
  // Extent for the cap: the largest distance from the first observed sample.
  double L = 0;
  Eigen::Index first = 0;
  while (!data.row(first).allFinite()) ++first;
  for (Eigen::Index j = first; j < n; ++j) {
    if (data.row(j).allFinite()) L = std::max(L, (data.row(j) - data.row(first)).norm());
  }
  JaOptions o;
  o.boundary = JaBoundary::corrected;
  o.spline = false;
  if (!(lambda > 0)) {
    LambdaSearch search;
    lambda = select_lambda(knots, data, o, LambdaMode::gcv, search).lambda[0];
  }
  o.lambda = lambda * lambda_factor;
  if (L > 0 && scale > 0) o.lambda = std::min(o.lambda, invariant_lambda_cap(dt, L, stop_t - start_t, scale));
  if (used) *used = o.lambda;
  return ja_smooth(knots, data, o).kinematics;
}

double dimensionless_jerk(const Eigen::VectorXd& speed, double rate_hz) {
  const Eigen::Index n = speed.size();
  if (n < 3 || !(rate_hz > 0)) return kNan;
  const double dt = 1.0 / rate_hz, duration = static_cast<double>(n) * dt;  // N dt, as the reference code
  const double peak = speed.cwiseAbs().maxCoeff();
  double sum = 0;
  for (Eigen::Index i = 1; i + 1 < n; ++i) {
    const double second = (speed(i + 1) - 2 * speed(i) + speed(i - 1)) / (dt * dt);
    sum += second * second;
  }
  return -std::pow(duration, 3) / (peak * peak) * sum * dt;
}

double log_dimensionless_jerk(const Eigen::VectorXd& speed, double rate_hz) {
  return -std::log(std::abs(dimensionless_jerk(speed, rate_hz)));
}

Kinematics metrics_kinematics(const Trial& samples, const MetricsSmoothing& m, double max_gap, double max_cutoff_hz,
                              const std::vector<Eigen::Index>& breaks, double velocity_lambda) {
  detail::check_trial_shape("metrics_kinematics", "samples", samples);
  if (m.method == "ja") {
    SmoothingOptions o;
    o.method = SmoothingMethod::ja;
    o.boundary = JaBoundary::corrected;
    o.max_gap = max_gap;
    o.max_cutoff_hz = max_cutoff_hz;
    double lambda = 2 * std::numbers::pi * m.cutoff_hz;
    if (m.cutoff_hz == 0) {
      lambda = velocity_lambda;
      if (!(lambda > 0)) {
        o.lambda = Lambda::automatic();
        lambda = smooth(samples, o, breaks).summary.lambda[1];
      }
    }
    o.lambda = Lambda::fixed(lambda);
    return smooth(samples, o, breaks).kinematics;
  }
  if (m.method != "butterworth") throw OptionError("metrics smoothing '" + m.str() + "': computed by the caller");
  // An even grid at the median step over the observed span, positions linear between observed
  // samples (gaps), then scipy's butter(4, HZ) + filtfilt and central differences.
  const Eigen::VectorXd& t = samples.t;
  const Eigen::MatrixXd& y = samples.positions;
  std::vector<Eigen::Index> obs;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    if (y.row(i).allFinite()) obs.push_back(i);
  }
  if (obs.size() < 2) throw InputError("butterworth metrics smoothing: fewer than 2 observed samples");
  std::vector<double> steps;
  for (size_t j = 1; j < obs.size(); ++j) {
    if (obs[j] == obs[j - 1] + 1) steps.push_back(t(obs[j]) - t(obs[j - 1]));
  }
  if (steps.empty()) throw InputError("butterworth metrics smoothing: no two consecutive observed samples");
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  const double dt = steps[steps.size() / 2];
  const double t0 = t(obs.front()), span = t(obs.back()) - t0;
  const auto n = static_cast<Eigen::Index>(std::floor(span / dt + 1e-9)) + 1;
  Eigen::VectorXd grid(n);
  Eigen::MatrixXd positions(n, y.cols());
  size_t k = 0;
  for (Eigen::Index j = 0; j < n; ++j) {
    grid(j) = t0 + static_cast<double>(j) * dt;
    while (k + 2 < obs.size() && t(obs[k + 1]) <= grid(j)) ++k;
    const double ta = t(obs[k]), tb = t(obs[k + 1]);
    const double w = std::clamp((grid(j) - ta) / (tb - ta), 0.0, 1.0);
    positions.row(j) = (1 - w) * y.row(obs[k]) + w * y.row(obs[k + 1]);
  }
  ButterworthOptions b;
  b.order = 4;
  b.cutoff_hz = m.cutoff_hz;
  b.validate(1.0 / dt);
  if (n <= 3 * (b.order + 1)) {
    throw InputError("butterworth metrics smoothing: " + std::to_string(n) + " samples; filtfilt needs more than " +
                     std::to_string(3 * (b.order + 1)));
  }
  return butterworth_smooth(grid, positions, b);
}

Kinematics metrics_kinematics_around(const Trial& samples, const MetricsSmoothing& m, double max_gap,
                                     double max_cutoff_hz, const std::vector<Eigen::Index>& breaks,
                                     double velocity_lambda, double start_t, double stop_t) {
  detail::check_trial_shape("metrics_kinematics_around", "samples", samples);
  const double lambda = m.cutoff_hz > 0 ? 2 * std::numbers::pi * m.cutoff_hz : velocity_lambda;
  if (m.method != "ja" || !(lambda > 0)) return metrics_kinematics(samples, m, max_gap, max_cutoff_hz, breaks, velocity_lambda);
  const double margin = 80 / lambda;
  const Eigen::VectorXd& t = samples.t;
  const double* begin = t.data();
  const auto first = static_cast<Eigen::Index>(std::lower_bound(begin, begin + t.size(), start_t - margin) - begin);
  const auto last = static_cast<Eigen::Index>(std::upper_bound(begin, begin + t.size(), stop_t + margin) - begin);
  if (first == 0 && last == t.size()) return metrics_kinematics(samples, m, max_gap, max_cutoff_hz, breaks, lambda);
  Trial window = samples.description();
  window.t = t.segment(first, last - first);
  window.positions = samples.positions.middleRows(first, last - first);
  std::vector<Eigen::Index> inside;
  for (Eigen::Index b : breaks) {
    if (b > first && b < last) inside.push_back(b - first);
  }
  return metrics_kinematics(window, m, max_gap, max_cutoff_hz, inside, lambda);
}

void movement_smoothness(const Kinematics& k, double start, double stop, const InvariantOptions& o, MovementInvariants& out) {
  detail::check_kinematics("movement_smoothness", "k", k, 3);
  out.sparc = out.ldlj = out.ldlj_jerk = kNan;
  const Eigen::VectorXd& t = k.t;
  Eigen::Index i0 = first_at_or_after(t, start), i1 = last_at_or_before(t, stop);
  // A window reaching beyond the smooth's support (a movement under way when the recording
  // starts, samples the quality step removed there) is cut to it.
  while (i0 <= i1 && !k.value[1].row(i0).allFinite()) ++i0;
  while (i1 >= i0 && !k.value[1].row(i1).allFinite()) --i1;
  if (i1 - i0 < 3) return;
  if (i0 > 0 && !k.value[1].row(i0 - 1).allFinite()) start = std::max(start, t(i0));
  if (i1 + 1 < t.size() && !k.value[1].row(i1 + 1).allFinite()) stop = std::min(stop, t(i1));
  std::vector<double> steps;
  for (Eigen::Index i = i0 + 1; i <= i1; ++i) steps.push_back(t(i) - t(i - 1));
  const auto [lo, hi] = std::minmax_element(steps.begin(), steps.end());
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  const double dt = steps[steps.size() / 2];
  // Evenly sampled (steps within 1e-6 relative): the samples themselves; else an even grid from
  // `start` at the median step, from the Taylor expansion of the sample at or before each point.
  const bool even = *hi - *lo <= 1e-6 * dt;
  const Eigen::Index m = even ? i1 - i0 + 1 : static_cast<Eigen::Index>(std::floor((stop - start) / dt)) + 1;
  Eigen::VectorXd speed(m), jerk(m);
  for (Eigen::Index j = 0; j < m; ++j) {
    if (even) {
      speed(j) = k.value[1].row(i0 + j).norm();
      jerk(j) = k.value[3].row(i0 + j).norm();
    } else {
      const double time = start + static_cast<double>(j) * dt;
      const Eigen::Index anchor = std::clamp(last_at_or_before(t, time), i0, i1);
      speed(j) = derivative_at(k, anchor, time, 1).norm();
      jerk(j) = derivative_at(k, anchor, time, 3).norm();
    }
  }
  if (m < 4 || !speed.allFinite()) return;
  out.sparc = sparc(speed, 1.0 / dt, o);
  out.ldlj = log_dimensionless_jerk(speed, 1.0 / dt);
  // The jerk-vector form on the same points and with the same conventions (T = N dt, Σ dt).
  const double duration = static_cast<double>(m) * dt, peak = speed.maxCoeff();
  if (jerk.allFinite()) out.ldlj_jerk = -std::log(std::pow(duration, 3) / (peak * peak) * jerk.squaredNorm() * dt);
}

MetricsSmoothing MetricsSmoothing::parse(const std::string& text) {
  const auto bad = [&] {
    return OptionError("metrics-smoothing = '" + text +
                       "': must be trial, ja:auto, ja:HZ or butterworth:HZ (HZ the cutoff in Hz, a number > 0)");
  };
  MetricsSmoothing m;
  if (text == "trial") {
    m.method = "trial";
    m.cutoff_hz = 0;
    return m;
  }
  const auto colon = text.find(':');
  if (colon == std::string::npos) throw bad();
  m.method = text.substr(0, colon);
  const std::string value = text.substr(colon + 1);
  if (m.method != "ja" && m.method != "butterworth") throw bad();
  if (m.method == "ja" && value == "auto") {
    m.cutoff_hz = 0;
    return m;
  }
  size_t used = 0;
  try {
    m.cutoff_hz = std::stod(value, &used);
  } catch (const std::exception&) {
    throw bad();
  }
  if (used != value.size() || !(m.cutoff_hz > 0) || !std::isfinite(m.cutoff_hz)) throw bad();
  return m;
}

std::string MetricsSmoothing::str() const {
  if (method == "trial") return method;
  if (method == "ja" && cutoff_hz == 0) return "ja:auto";
  return method + ":" + format_number(cutoff_hz);
}

void InvariantOptions::validate() const {
  if (lambda != "gcv" && lambda != "crackle") throw OptionError("invariants-lambda = '" + lambda + "': must be crackle or gcv");
  if (ends != "corrected" && ends != "rest") throw OptionError("invariants-ends = '" + ends + "': must be corrected or rest");
  MetricsSmoothing::parse(metrics_smoothing);
  if (!(lambda_factor > 0) || !std::isfinite(lambda_factor)) {
    throw OptionError("lambda-factor = " + format_number(lambda_factor) + ": must be > 0");
  }
  if (!(middle_fraction > 0 && middle_fraction <= 1)) {
    throw OptionError("middle-fraction = " + format_number(middle_fraction) + ": must be in (0, 1]");
  }
  if (!(sparc_cutoff_hz > 0) || !std::isfinite(sparc_cutoff_hz)) {
    throw OptionError("sparc-cutoff = " + format_number(sparc_cutoff_hz) + ": must be > 0 Hz");
  }
  if (!(sparc_amplitude_threshold > 0 && sparc_amplitude_threshold < 1)) {
    throw OptionError("sparc-threshold = " + format_number(sparc_amplitude_threshold) + ": must be in (0, 1)");
  }
  if (sparc_padding < 0 || sparc_padding > 8) {
    throw OptionError("sparc-padding = " + std::to_string(sparc_padding) + ": must be in [0, 8]");
  }
}

InvariantSeries invariant_series(const Kinematics& k) {
  detail::check_kinematics("invariant_series", "k", k, 5);
  const Eigen::Index n = k.t.size();
  InvariantSeries s;
  s.G5.resize(n);
  s.G3.resize(n);
  s.G1.resize(n);
  s.D3.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto& r = k.value;
    s.G5(i) = 0.5 * rowdot(r[5], r[5], i);
    s.G3(i) = rowdot(r[3], r[5], i) - 0.5 * rowdot(r[4], r[4], i);
    s.G1(i) = rowdot(r[1], r[5], i) - rowdot(r[2], r[4], i) + 0.5 * rowdot(r[3], r[3], i);
    s.D3(i) = 2 * s.G1(i);  // formulas.md §3 (with the factor 2 of Appendix B)
  }
  return s;
}

CoordinateVector derivative_at(const Kinematics& k, Eigen::Index anchor, double t, int order) {
  if (k.value[0].cols() > 3) {
    throw InputError("derivative_at: " + std::to_string(k.value[0].cols()) + " coordinates; at most 3 are supported");
  }
  if (order < 0 || order > 5) throw OptionError("derivative_at: order = " + std::to_string(order) + ": must be 0–5");
  if (anchor < 0 || anchor >= k.t.size()) {
    throw InputError("derivative_at: anchor = " + std::to_string(anchor) + " is outside the " +
                     std::to_string(k.t.size()) + " samples of k");
  }
  for (int j = order; j <= 5; ++j) {
    const Eigen::MatrixXd& v = k.value[static_cast<size_t>(j)];
    if (v.rows() <= anchor || v.cols() != k.value[0].cols()) detail::check_kinematics("derivative_at", "k", k, 5);
  }
  const double h = t - k.t(anchor);
  CoordinateVector out = CoordinateVector::Zero(k.value[0].cols());
  double factor = 1.0;  // h^j / j!
  for (int j = 0; order + j <= 5; ++j) {
    out += factor * k.value[static_cast<size_t>(order + j)].row(anchor).transpose();
    factor *= h / (j + 1);
  }
  return out;
}

namespace {

// ∫_a^b f(t) dt with f evaluated from the Taylor expansion of a sample inside [a, b] on each
// sample interval (and of the end samples beyond them): 6-point Gauss–Legendre, exact to
// degree 11, so exact for the squares and products of the derivatives of piecewise quintics.
template <class F>
double integrate(const Kinematics& k, double a, double b, F f) {
  static const std::array<double, 6> x = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                          0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
  static const std::array<double, 6> w = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                          0.4679139345726910, 0.3607615730481386, 0.1713244923791704};
  const Eigen::VectorXd& t = k.t;
  const Eigen::Index n = t.size();
  double total = 0;
  auto add = [&](double lo, double hi, Eigen::Index anchor) {
    if (!(hi > lo)) return;
    const double mid = 0.5 * (lo + hi), half = 0.5 * (hi - lo);
    for (size_t q = 0; q < 6; ++q) total += w[q] * half * f(anchor, mid + half * x[q]);
  };
  if (n == 0) return total;
  // Before the first and after the last sample (a movement's smooth has knots only at its
  // samples): the end pieces continued, from the end samples.
  add(a, std::min(b, t(0)), 0);
  for (Eigen::Index j = 0; j + 1 < n; ++j) add(std::max(a, t(j)), std::min(b, t(j + 1)), t(j) >= a ? j : j + 1);
  add(std::max(a, t(n - 1)), b, n - 1);
  return total;
}

}  // namespace

double mean_squared_derivative_cost(const Kinematics& k, double a, double b, int n) {
  if (n < 1 || n > 5) throw OptionError("A_n: n = " + std::to_string(n) + ": must be 1–5");
  detail::check_kinematics("mean_squared_derivative_cost", "k", k, 5);
  return integrate(k, a, b, [&](Eigen::Index anchor, double t) { return derivative_at(k, anchor, t, n).squaredNorm(); });
}

double d3_time_average(const Kinematics& k, double a, double b) {
  detail::check_kinematics("d3_time_average", "k", k, 5);
  const double total = integrate(k, a, b, [&](Eigen::Index anchor, double t) {
    const auto r = [&](int order) { return derivative_at(k, anchor, t, order); };
    return 2 * r(1).dot(r(5)) - 2 * r(2).dot(r(4)) + r(3).squaredNorm();
  });
  return total / (b - a);
}

double sparc(const Eigen::VectorXd& speed, double rate_hz, const InvariantOptions& o) {
  const auto n = static_cast<size_t>(speed.size());
  if (n < 2) return kNan;
  const size_t nfft = size_t{1} << (static_cast<int>(std::ceil(std::log2(static_cast<double>(n)))) + o.sparc_padding);
  std::vector<double> padded(nfft, 0.0);
  for (size_t i = 0; i < n; ++i) padded[i] = speed(static_cast<Eigen::Index>(i));
  Eigen::FFT<double> fft;
  std::vector<std::complex<double>> spectrum;
  fft.fwd(spectrum, padded);
  std::vector<double> magnitude(nfft);
  double peak = 0;
  for (size_t i = 0; i < nfft; ++i) peak = std::max(peak, magnitude[i] = std::abs(spectrum[i]));
  if (!(peak > 0)) return kNan;
  // Frequencies up to the cutoff, then from the first to the last above the amplitude threshold.
  std::vector<double> f, m;
  for (size_t i = 0; i < nfft; ++i) {
    const double fi = static_cast<double>(i) * rate_hz / static_cast<double>(nfft);
    if (fi > o.sparc_cutoff_hz) break;
    f.push_back(fi);
    m.push_back(magnitude[i] / peak);
  }
  size_t first = m.size(), last = 0;
  for (size_t i = 0; i < m.size(); ++i) {
    if (m[i] >= o.sparc_amplitude_threshold) {
      first = std::min(first, i);
      last = i;
    }
  }
  if (first >= last) return 0.0;
  const double span = f[last] - f[first];
  double arc = 0;
  for (size_t i = first + 1; i <= last; ++i) {
    arc += std::sqrt(std::pow((f[i] - f[i - 1]) / span, 2) + std::pow(m[i] - m[i - 1], 2));
  }
  return -arc;
}

MovementInvariants movement_invariants(const Kinematics& k, double start, double stop, const InvariantOptions& o) {
  o.validate();
  detail::check_kinematics("movement_invariants", "k", k, 5);
  const Eigen::VectorXd& t = k.t;
  const Eigen::Index i0 = first_at_or_after(t, start), i1 = last_at_or_before(t, stop);
  if (i1 - i0 < 1) {
    throw InputError("invariants: the movement [" + format_number(start) + ", " + format_number(stop) +
                     "] s holds fewer than 2 samples");
  }
  MovementInvariants r;
  r.start_t = start;
  r.stop_t = stop;
  const double T = stop - start;
  r.T_measured = T;
  auto at = [&](double time, int order) { return derivative_at(k, time <= t(i0) ? i0 : i1, time, order); };
  r.L = (at(stop, 0) - at(start, 0)).norm();
  const double L = r.L;

  // Constants over the middle of the movement.
  const double margin = 0.5 * (1 - o.middle_fraction) * T;
  const InvariantSeries series = invariant_series(k);
  std::vector<double> d3, g5, g3, g1, r5;
  for (Eigen::Index i = i0; i <= i1; ++i) {
    if (t(i) < start + margin || t(i) > stop - margin) continue;
    d3.push_back(series.D3(i));
    g5.push_back(series.G5(i));
    g3.push_back(series.G3(i));
    g1.push_back(series.G1(i));
    r5.push_back(k.value[5].row(i).norm());
  }
  const Stats sd3 = stats(d3), sg5 = stats(g5), sg3 = stats(g3), sg1 = stats(g1), sr5 = stats(r5);
  r.D3_mean = sd3.mean;
  r.D3_sd = sd3.sd;
  r.D3_cv = sd3.cv;
  r.G5_mean = sg5.mean;
  r.G5_cv = sg5.cv;
  r.G3_mean = sg3.mean;
  r.G3_cv = sg3.cv;
  r.G1_mean = sg1.mean;
  r.G1_cv = sg1.cv;

  r.A2 = mean_squared_derivative_cost(k, start, stop, 2);
  r.A3 = mean_squared_derivative_cost(k, start, stop, 3);
  r.T_eq18_jerk = std::cbrt(60 * L / at(start, 3).norm());              // eq. (18)
  r.T_eq18_r5 = std::pow(720 * L / sr5.mean, 0.2);                     // eq. (18)
  r.T_eq19_A2 = std::cbrt(120 * L * L / (7 * r.A2));                   // eq. (19)
  r.T_eq19_A3 = std::pow(720 * L * L / r.A3, 0.2);                     // eq. (19)
  auto boundary = [&](double time) { return 2 * at(time, 1).dot(at(time, 4)) - 4 * at(time, 2).dot(at(time, 3)); };
  r.T_eq23 = (5 * r.A3 + boundary(stop) - boundary(start)) / r.D3_mean;  // eq. (23)
  r.T_eq20 = std::sqrt(6 * L / at(start, 2).norm());                   // eq. (20)

  // Two-thirds power law: log speed on log curvature over the middle (d ≥ 2).
  r.power_law_exponent = r.power_law_gain = r.power_law_r2 = kNan;
  if (k.value[1].cols() >= 2) {
    std::vector<double> lx, ly;
    for (Eigen::Index i = i0; i <= i1; ++i) {
      if (t(i) < start + margin || t(i) > stop - margin) continue;
      const Eigen::VectorXd v = k.value[1].row(i).transpose(), a = k.value[2].row(i).transpose();
      const double speed = v.norm();
      const double cross2 = v.squaredNorm() * a.squaredNorm() - std::pow(v.dot(a), 2);  // |v × a|²
      const double kappa = std::sqrt(std::max(0.0, cross2)) / (speed * speed * speed);
      if (!(speed > 0) || !(kappa * L > 1e-6)) continue;  // straight stretches carry no curvature
      lx.push_back(std::log(kappa));
      ly.push_back(std::log(speed));
    }
    if (lx.size() >= 3) {
      const Stats sx = stats(lx), sy = stats(ly);
      double sxy = 0, sxx = 0, syy = 0;
      for (size_t i = 0; i < lx.size(); ++i) {
        sxy += (lx[i] - sx.mean) * (ly[i] - sy.mean);
        sxx += (lx[i] - sx.mean) * (lx[i] - sx.mean);
        syy += (ly[i] - sy.mean) * (ly[i] - sy.mean);
      }
      if (sxx > 0 && syy > 0) {
        r.power_law_exponent = sxy / sxx;
        r.power_law_gain = std::exp(sy.mean - r.power_law_exponent * sx.mean);
        r.power_law_r2 = sxy * sxy / (sxx * syy);
      }
    }
  }

  // Smoothness of this trajectory (analyse_movement takes it from the metrics smoothing instead).
  r.lambda = kNan;
  movement_smoothness(k, start, stop, o, r);
  return r;
}

MovementInvariants analyse_movement(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, double start, double stop,
                                    double crackle_lambda, const Eigen::VectorXd& start_position,
                                    const Eigen::VectorXd& end_position, const Kinematics& metrics, const InvariantOptions& o) {
  detail::check_rows("analyse_movement", "t", t.size(), "y", y.rows());
  const double lambda = o.lambda == "crackle" ? crackle_lambda : 0.0;  // 0: GCV on the movement
  double used = kNan;
  Kinematics local;
  if (o.ends == "rest") {
    local = rest_to_rest_kinematics(t, y, start, stop, start_position, end_position, lambda, o.lambda_factor);
  } else {
    local = movement_kinematics(t, y, start, stop, lambda, o.lambda_factor, &used);
  }
  MovementInvariants r = movement_invariants(local, start, stop, o);
  r.lambda = used;
  movement_smoothness(metrics, start, stop, o, r);
  return r;
}

Table invariants_table(const std::vector<MovementInvariants>& rows) {
  using R = MovementInvariants;
  Table t;
  t.add_column("index", rows, [](const R& r) { return r.index; });
  t.add_column("start_t", rows, [](const R& r) { return r.start_t; });
  t.add_column("L", rows, [](const R& r) { return r.L; });
  t.add_column("D3_mean", rows, [](const R& r) { return r.D3_mean; });
  t.add_column("D3_cv", rows, [](const R& r) { return r.D3_cv; });
  t.add_column("G5_cv", rows, [](const R& r) { return r.G5_cv; });
  t.add_column("G3_cv", rows, [](const R& r) { return r.G3_cv; });
  t.add_column("G1_cv", rows, [](const R& r) { return r.G1_cv; });
  t.add_column("A2", rows, [](const R& r) { return r.A2; });
  t.add_column("A3", rows, [](const R& r) { return r.A3; });
  t.add_column("T_measured", rows, [](const R& r) { return r.T_measured; });
  t.add_column("T_eq18_jerk", rows, [](const R& r) { return r.T_eq18_jerk; });
  t.add_column("T_eq18_r5", rows, [](const R& r) { return r.T_eq18_r5; });
  t.add_column("T_eq19_A2", rows, [](const R& r) { return r.T_eq19_A2; });
  t.add_column("T_eq19_A3", rows, [](const R& r) { return r.T_eq19_A3; });
  t.add_column("T_eq23", rows, [](const R& r) { return r.T_eq23; });
  t.add_column("T_eq20", rows, [](const R& r) { return r.T_eq20; });
  t.add_column("power_law_exponent", rows, [](const R& r) { return r.power_law_exponent; });
  t.add_column("power_law_gain", rows, [](const R& r) { return r.power_law_gain; });
  t.add_column("power_law_r2", rows, [](const R& r) { return r.power_law_r2; });
  t.add_column("sparc", rows, [](const R& r) { return r.sparc; });
  t.add_column("ldlj", rows, [](const R& r) { return r.ldlj; });
  t.add_column("ldlj_jerk", rows, [](const R& r) { return r.ldlj_jerk; });
  t.add_column("lambda", rows, [](const R& r) { return r.lambda; });
  return t;
}

}  // namespace motionkit
