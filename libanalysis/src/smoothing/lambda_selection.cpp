#include "motionkit/smoothing/lambda_selection.hpp"

#include <Eigen/QR>
#include <unsupported/Eigen/FFT>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <complex>
#include <functional>
#include <limits>
#include <map>

#include "ja_system.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

struct Bracket {
  double lo, hi;  // log λ
};

// The searches' tolerance in log λ: 0.3% in λ.
constexpr double kLogTolerance = 1.5e-3;

// Brent's method (parabolic steps, golden-section fallback) for a minimum of f in [a, b] from its
// best point so far (x, fx), to 0.3% in λ.
std::pair<double, double> brent(const std::function<double(double)>& f, double a, double b, double x, double fx,
                                int& evaluations) {
  const double golden = 0.3819660112501051;
  const double tol = kLogTolerance;
  double w = x, v = x, fw = fx, fv = fx;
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

// Minimises f over log λ in [lo, hi]: coarse grid, then Brent around the best grid point.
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
  return brent(f, xs[static_cast<size_t>(std::max(best - 1, 0))], xs[static_cast<size_t>(std::min(best + 1, grid - 1))],
               xs[static_cast<size_t>(best)], fs[static_cast<size_t>(best)], evaluations);
}

// Minimises f over log λ in [lo, hi] from a first guess: three points `step` apart around it,
// moved downhill (step growing by 2.5) until the middle one is the lowest or the range ends.
// The bracket is then refined by successive parabolic interpolation (two or three evaluations
// when the guess was close), Brent as the fallback. Costs ≈ 5 solves where the grid costs
// ≈ 18; like the grid, it finds one local minimum.
std::pair<double, double> minimise_from(const std::function<double(double)>& f, Bracket range, double guess, double step,
                                        int& evaluations, bool& at_bound) {
  auto clamp = [&](double x) { return std::clamp(x, range.lo, range.hi); };
  auto eval = [&](double x) {
    ++evaluations;
    return f(x);
  };
  double xm = clamp(guess), xa = clamp(xm - step), xb = clamp(xm + step);
  double fm = eval(xm), fa = xa < xm ? eval(xa) : fm, fb = xb > xm ? eval(xb) : fm;
  while (true) {
    if (fa < fm && xa > range.lo) {  // downhill towards smaller λ
      step *= 2.5;
      xb = xm, fb = fm, xm = xa, fm = fa;
      xa = clamp(xm - step);
      fa = eval(xa);
    } else if (fb < fm && xb < range.hi) {
      step *= 2.5;
      xa = xm, fa = fm, xm = xb, fm = fb;
      xb = clamp(xm + step);
      fb = eval(xb);
    } else {
      break;
    }
  }
  // At a range end the lowest point may be the end itself.
  if (fa < fm) {
    at_bound = true;
    return {xa, fa};
  }
  if (fb < fm) {
    at_bound = true;
    return {xb, fb};
  }
  // Started at a range end and the next point inwards is higher: the end (a minimum within
  // that first step would be as close to the end as the range's own arbitrariness).
  if (!(xa < xm && xm < xb)) {
    at_bound = true;
    return {xm, fm};
  }
  at_bound = false;
  // Successive parabolic interpolation: the vertex through the lowest point and its two
  // neighbours, until two vertices agree to 0.3% in λ; Brent on the last bracket if they do
  // not within six steps.
  std::vector<std::pair<double, double>> points = {{xa, fa}, {xm, fm}, {xb, fb}};
  auto lowest = [&] {
    std::sort(points.begin(), points.end());
    return std::min_element(points.begin(), points.end(), [](const auto& u, const auto& v) { return u.second < v.second; });
  };
  double previous = std::numeric_limits<double>::quiet_NaN();
  for (int iteration = 0; iteration < 6; ++iteration) {
    const auto best = lowest();
    if (best == points.begin() || best + 1 == points.end()) break;
    const auto [x0, f0] = *(best - 1);
    const auto [x1, f1] = *best;
    const auto [x2, f2] = *(best + 1);
    const double p = (x1 - x0) * (x1 - x0) * (f1 - f2) - (x1 - x2) * (x1 - x2) * (f1 - f0);
    const double q = (x1 - x0) * (f1 - f2) - (x1 - x2) * (f1 - f0);
    const double vertex = std::abs(q) > 0 ? std::clamp(x1 - 0.5 * p / q, x0, x2) : x1;
    if (std::abs(vertex - previous) < kLogTolerance ||
        std::any_of(points.begin(), points.end(), [&](const auto& u) { return std::abs(u.first - vertex) < 1e-6; })) {
      return *lowest();
    }
    points.emplace_back(vertex, eval(vertex));
    previous = vertex;
  }
  const auto best = lowest();
  if (best == points.begin() || best + 1 == points.end()) return *best;
  return brent(f, (best - 1)->first, (best + 1)->first, best->first, best->second, evaluations);
}

// y (N × d, at offsets u from the first sample, s) less the quintic with states a at u = 0 and b
// at u = u(N − 1) (rows: position, velocity, acceleration), so that the periodic extension of
// the rest is smooth and leakage does not raise the high frequencies.
Eigen::MatrixXd less_quintic(const Eigen::MatrixXd& y, const detail::Block& a, const detail::Block& b,
                             const Eigen::VectorXd& u) {
  const Eigen::Index n = y.rows(), d = y.cols();
  detail::Block left, right;
  detail::hermite_high_orders(a, b, u(n - 1), left, right);
  Eigen::MatrixXd out = y;
  for (Eigen::Index i = 0; i < n; ++i) {
    const double s = u(i);
    const auto poly = (a.row(0) + a.row(1) * s + a.row(2) * (s * s / 2) + left.row(0) * (s * s * s / 6) +
                       left.row(1) * (s * s * s * s / 24) + left.row(2) * (s * s * s * s * s / 120))
                          .eval();
    out.row(i) -= poly.head(d);
  }
  return out;
}

// Samples detrended by less_quintic with, at each end, the position, velocity and
// acceleration of a least-squares quadratic over the first (last) `k` samples. y: N × d,
// evenly spaced by `step` (s).
Eigen::MatrixXd detrended_ends(const Eigen::MatrixXd& y, double step, Eigen::Index k) {
  const Eigen::Index n = y.rows(), d = y.cols();
  detail::Block a = detail::Block::Zero(), b = detail::Block::Zero();
  for (int end = 0; end < 2; ++end) {
    // Quadratic in u = (sample − end sample) · step, fitted to k samples from the end.
    Eigen::MatrixXd design(k, 3);
    Eigen::MatrixXd rhs(k, d);
    for (Eigen::Index i = 0; i < k; ++i) {
      const Eigen::Index row = end == 0 ? i : n - 1 - i;
      const double u = static_cast<double>(end == 0 ? i : -i) * step;
      design.row(i) << 1.0, u, u * u / 2;
      rhs.row(i) = y.row(row);
    }
    const Eigen::MatrixXd c = design.colPivHouseholderQr().solve(rhs);
    detail::Block& state = end == 0 ? a : b;
    for (int o = 0; o < 3; ++o) state.row(o).head(d) = c.row(o);
  }
  return less_quintic(y, a, b, Eigen::VectorXd::LinSpaced(n, 0.0, static_cast<double>(n - 1) * step));
}

// The smallest length ≥ n whose only prime factors are 2, 3 and 5 (fast for kissfft).
Eigen::Index smooth_length(Eigen::Index n) {
  for (Eigen::Index m = std::max<Eigen::Index>(n, 1);; ++m) {
    Eigen::Index r = m;
    for (const Eigen::Index p : {2, 3, 5}) {
      while (r % p == 0) r /= p;
    }
    if (r == 1) return m;
  }
}

// Periodogram |DFT|² of each column of x zero-padded to m ≥ rows, summed over columns.
Eigen::VectorXd padded_power(const Eigen::MatrixXd& x, Eigen::Index m) {
  Eigen::FFT<double> fft;
  Eigen::VectorXd power = Eigen::VectorXd::Zero(m / 2 + 1);
  std::vector<double> series(static_cast<size_t>(m));
  std::vector<std::complex<double>> spectrum;
  for (Eigen::Index c = 0; c < x.cols(); ++c) {
    std::fill(series.begin(), series.end(), 0.0);
    std::copy(x.col(c).data(), x.col(c).data() + x.rows(), series.begin());
    fft.fwd(spectrum, series);
    for (Eigen::Index j = 0; j <= m / 2; ++j) power(j) += std::norm(spectrum[static_cast<size_t>(j)]);
  }
  return power;
}

// A first guess of the GCV minimum (log λ) for evenly sampled, gap-free samples, without solves.
// On a long even grid the JA fit acts on a DFT frequency ω (rad per sample) as
//   H(ω) = λ̃⁶ b(ω) / (λ̃⁶ b(ω) + (2 sin(ω/2))⁶),  b(ω) = (66 + 52 cos ω + 2 cos 2ω) / 120,
// λ̃ = λ Δt (b is the quintic B-spline at the integers; H → λ⁶/(λ⁶ + ω⁶) at low ω), so
// RSS ≈ Σ (1 − H)² P / m and dof ≈ (n/m) Σ H + nullity − 1 over the periodogram P of the
// detrended samples, zero-padded to m.
double spectral_gcv_guess(const Eigen::MatrixXd& y, double step, Bracket range, int nullity) {
  const Eigen::Index n = y.rows(), d = y.cols();
  const Eigen::MatrixXd x = detrended_ends(y, step, std::clamp<Eigen::Index>(n / 20, 8, 50));
  const Eigen::Index m = smooth_length(n);
  const Eigen::VectorXd power = padded_power(x, m);
  const Eigen::Index bins = m / 2 + 1;
  Eigen::VectorXd b(bins), s6(bins), count(bins);
  for (Eigen::Index j = 0; j < bins; ++j) {
    const double omega = 2 * M_PI * static_cast<double>(j) / static_cast<double>(m);
    b(j) = (66 + 52 * std::cos(omega) + 2 * std::cos(2 * omega)) / 120;
    s6(j) = std::pow(2 * std::sin(omega / 2), 6);
    count(j) = (j == 0 || 2 * j == m) ? 1.0 : 2.0;  // bins j and m − j
  }
  const double nn = static_cast<double>(n);
  double best = range.lo, best_value = std::numeric_limits<double>::infinity();
  const int candidates = 80;
  for (int c = 0; c < candidates; ++c) {
    const double log_lambda = range.lo + (range.hi - range.lo) * c / (candidates - 1);
    const double l6 = std::pow(std::exp(log_lambda) * step, 6);
    double rss = 0.0, trace = 0.0;
    for (Eigen::Index j = 0; j < bins; ++j) {
      const double h = l6 * b(j) / (l6 * b(j) + s6(j));
      rss += count(j) * (1 - h) * (1 - h) * power(j);
      trace += count(j) * h;
    }
    rss /= static_cast<double>(m);
    const double dof = nn / static_cast<double>(m) * trace + (nullity - 1);
    const double denominator = 1.0 - dof / nn;
    if (!(denominator > 0)) continue;
    const double value = rss / (nn * static_cast<double>(d)) / (denominator * denominator);
    if (value < best_value) best_value = value, best = log_lambda;
  }
  return best;
}

struct Fit {
  double rss;      // Σ w̃ e² / mean(w̃), all coordinates (per-sample scale)
  double dof;      // per coordinate
  double penalty;  // scaled
  double log_det;
};

// The search needs residuals, dof and log det, not derivatives 3–5: no refinement.
// The penalty only for ml. With corrected ends, rss and dof are those of the corrected fit in its
// least-squares form (a linear smoother, as the criteria assume; the natural fit's end bias
// would raise its residuals and push λ up by ≈ 15%), with the layers' positions only, to e⁻¹²;
// except for ml (`natural`), whose likelihood is the natural spline's.
Fit fit_at(detail::JaSystem& system, const Eigen::VectorXd& t, double lambda, bool need_dof, bool refined = false,
           bool need_penalty = false, bool natural = false) {
  system.solve(lambda, refined);
  Fit f{system.weighted_rss() / system.mean_weight(), 0.0, need_penalty ? system.penalty_scaled() : 0.0, system.log_det()};
  if (need_dof) {
    system.compute_marginals(false);
    f.dof = system.trace_hat();
  }
  if (system.corrected_ends() && !natural) {
    const detail::EndCorrection c = detail::fit_end_correction(system, t, detail::EndPrecision::search, need_dof, false);
    f.rss = std::max(0.0, f.rss - c.rss_drop / system.mean_weight());
    f.dof += c.dof;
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

void Lambda::validate() const {
  if (mode == LambdaMode::fixed && (!(value > 0) || !std::isfinite(value))) {
    throw OptionError("lambda = " + format_number(value) + ": must be a finite number > 0 (s⁻¹), or auto, gcv, ml, discrepancy");
  }
}

Lambda parse_lambda(const std::string& text) {
  double value = 0;
  const auto [ptr, ec] = std::from_chars(text.data(), text.data() + text.size(), value);
  if (ec == std::errc() && ptr == text.data() + text.size()) {
    if (!(value > 0) || !std::isfinite(value)) {
      throw OptionError("lambda = " + text + ": must be a finite number > 0 (s⁻¹), or auto, gcv, ml, discrepancy");
    }
    return Lambda::fixed(value);
  }
  const LambdaMode mode = parse_lambda_mode(text);
  if (mode == LambdaMode::fixed) {
    throw OptionError("lambda = 'fixed': must be auto, gcv, ml, discrepancy or a number (s⁻¹)");
  }
  return Lambda::automatic(mode);
}

std::string lambda_name(const Lambda& lambda) {
  return lambda.is_fixed() ? format_number(lambda.value) : std::string(lambda_mode_name(lambda.mode));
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
  return detail::select_lambda(system, t, y, mode, search, base.lambda);
}

LambdaChoice detail::select_lambda(JaSystem& system, const Eigen::VectorXd& t, const Eigen::MatrixXd& y, LambdaMode mode,
                                   const LambdaSearch& search, double fixed) {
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

  std::map<double, double> gcv_values;  // by log λ: the searches revisit points (range ends)
  auto gcv = [&](double log_lambda) {
    if (const auto known = gcv_values.find(log_lambda); known != gcv_values.end()) return known->second;
    const Fit f = fit_at(system, t, std::exp(log_lambda), true);
    const double denominator = 1.0 - f.dof / n;
    return gcv_values[log_lambda] = (f.rss / (n * d)) / (denominator * denominator);
  };
  auto ml = [&](double log_lambda) {
    const Fit f = fit_at(system, t, std::exp(log_lambda), false, false, true, true);
    const double lambda6 = system.lambda_scaled6();
    const double j = f.penalty + lambda6 * f.rss * system.mean_weight();
    const double sigma2 = j / (lambda6 * d * (n - k));
    return d * (n - k) * std::log(sigma2) - 6.0 * d * k * std::log(std::exp(log_lambda) * system.scale()) + d * f.log_det;
  };

  // Evenly sampled: the GCV search starts from its spectral estimate. It needs a run of at
  // least 64 evenly spaced observed samples covering every knot but unobserved ends (the
  // rest-to-rest fits of the invariants put knots without data at both ends).
  auto missing = [&](Eigen::Index i) { return y.row(i).array().isNaN().any(); };
  Eigen::Index first = 0, last = system.knots() - 1;
  while (first < last && missing(first)) ++first;
  while (last > first && missing(last)) --last;
  bool even_run = last - first + 1 >= 64;
  for (Eigen::Index i = first; even_run && i < last; ++i) {
    even_run = !missing(i) && std::abs(system.tau()(i + 1) - system.tau()(i) - 1.0) < 1e-9;
  }
  auto minimise_gcv = [&]() {
    if (!even_run) return minimise_log(gcv, range, search.grid_points, choice.evaluations, choice.at_bound);
    const double guess = spectral_gcv_guess(y.middleRows(first, last - first + 1), system.scale(), range, system.nullity());
    auto best = minimise_from(gcv, range, guess, 0.1, choice.evaluations, choice.at_bound);
    // When the boundary conditions fix every polynomial (nullity 0), the λ → 0 limit is a curve
    // of its own (the minimum-jerk path between the given end states) whose GCV can be below
    // every interior λ; the estimate, blind to the boundaries, cannot see it, so the lower end
    // of the range is compared and, when lower, searched from.
    if (system.nullity() == 0 && best.first > range.lo) {
      ++choice.evaluations;
      if (gcv(range.lo) < best.second) best = minimise_from(gcv, range, range.lo, 0.1, choice.evaluations, choice.at_bound);
    }
    return best;
  };

  switch (mode) {
    case LambdaMode::fixed:
      choice.lambda.fill(fixed);
      break;
    case LambdaMode::gcv:
    case LambdaMode::ml: {
      auto [x, fx] = mode == LambdaMode::gcv ? minimise_gcv()
                                             : minimise_log(ml, range, search.grid_points, choice.evaluations, choice.at_bound);
      choice.lambda.fill(std::exp(x));
      choice.criterion = fx;
      break;
    }
    case LambdaMode::discrepancy: {
      if (!(search.noise_sd > 0)) throw OptionError("lambda = discrepancy needs the noise SD (--noise-sd > 0)");
      const double target = search.noise_sd * search.noise_sd;
      auto excess = [&](double log_lambda) {
        ++choice.evaluations;
        return fit_at(system, t, std::exp(log_lambda), false).rss / (n * d) - target;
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
      auto [x, fx] = minimise_gcv();
      const double pilot = std::exp(x);
      const Fit f = fit_at(system, t, pilot, true, true);  // its spline fills the periodogram's grid
      ++choice.evaluations;
      const double noise_var = search.noise_sd > 0 ? search.noise_sd * search.noise_sd : noise_variance(f, n, d);
      // Data on an even grid of the median step; gaps and uneven samples from the pilot spline.
      JaSpline spline;
      const Kinematics at_knots = detail::kinematics_at_knots(system, t, &spline, 2);
      const double step = system.scale();
      const auto m = static_cast<Eigen::Index>(std::floor((t(t.size() - 1) - t(0)) / step + 1e-6)) + 1;
      const Eigen::VectorXd grid = Eigen::VectorXd::LinSpaced(m, t(0), t(0) + step * static_cast<double>(m - 1));
      // (1e-6 of a step: the grid from the median step drifts from t by the step's rounding
      // times m, ≈ 5e-12 s at 10⁵ samples, which a tighter test took for uneven sampling.)
      const bool even = m == t.size() && (grid - t).cwiseAbs().maxCoeff() < 1e-6 * step;
      // Evenly sampled: the data themselves (the pilot only fills gaps). Uneven: the pilot on
      // the even grid, which holds no noise, so no noise floor is subtracted below.
      Eigen::MatrixXd data = even && system.gaps() == 0 ? y : evaluate(spline, grid).value[0];
      if (even && system.gaps() > 0) {
        for (Eigen::Index i = 0; i < m; ++i) {
          if (!y.row(i).array().isNaN().any()) data.row(i) = y.row(i);
        }
      }
      // Less the quintic matching the pilot's position, velocity and acceleration at both ends.
      detail::Block a = detail::Block::Zero(), b = detail::Block::Zero();
      for (int o = 0; o < 3; ++o) {
        a.row(o).head(y.cols()) = at_knots.value[static_cast<size_t>(o)].row(0);
        b.row(o).head(y.cols()) = at_knots.value[static_cast<size_t>(o)].row(t.size() - 1);
      }
      const Eigen::MatrixXd detrended = less_quintic(data, a, b, (grid.array() - grid(0)).matrix());
      // One-sided periodogram (power per bin, all coordinates; zero-padded to a length the FFT
      // factors well, the padding continuing the detrended ends) and the noise floor per bin.
      const Eigen::Index padded = smooth_length(m);
      const Eigen::Index bins = padded / 2 + 1;
      const Eigen::VectorXd power = padded_power(detrended, padded) / static_cast<double>(m);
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
      const double d_omega = 2 * M_PI / (static_cast<double>(padded) * step);
      // Candidates 0.08 apart in log λ over the search range; each order's minimum is refined by
      // the parabola through the log error at the best candidate and its neighbours.
      const int candidates = std::max(16, static_cast<int>(std::ceil((range.hi - range.lo) / 0.08)) + 1);
      const double spacing = (range.hi - range.lo) / (candidates - 1);
      // Long trials: bins from 4,096 on are summed in groups no wider than 1/256 of their
      // frequency (ω^{2k} and H vary by < 4% across a group, so its midpoint stands for it); the
      // smoothed periodogram is flat over far wider spans. ≈ 4,700 groups instead of 50,000 bins
      // at 10⁵ samples; shorter trials keep every bin.
      std::vector<double> omega2, group_signal, group_noise;
      for (Eigen::Index j = 1; j < bins;) {
        const Eigen::Index width = j < 4096 ? 1 : std::max<Eigen::Index>(1, j / 256);
        const Eigen::Index end = std::min(bins, j + width);
        const double middle = 0.5 * static_cast<double>(j + end - 1);
        omega2.push_back(std::pow(d_omega * middle, 2));
        group_signal.push_back(signal.segment(j, end - j).sum());
        group_noise.push_back(noise_per_bin * static_cast<double>(end - j));
        j = end;
      }
      // Columns: ω^{2k} per group, k = 0 … 5 (ω⁶ is column 3); a candidate's error per order is
      // one matrix–vector product of the per-group terms (1 − H)² S + H² N.
      const auto groups = static_cast<Eigen::Index>(omega2.size());
      Eigen::MatrixXd weight(groups, 6);
      for (Eigen::Index g = 0; g < groups; ++g) {
        double w = 1.0;
        for (int o = 0; o < 6; ++o, w *= omega2[static_cast<size_t>(g)]) weight(g, o) = w;
      }
      const Eigen::Map<const Eigen::ArrayXd> s_group(group_signal.data(), groups), n_group(group_noise.data(), groups);
      Eigen::MatrixXd log_error(candidates, 6);
      for (int c = 0; c < candidates; ++c) {
        const double lambda6 = std::exp(6 * (range.lo + spacing * c));
        const Eigen::ArrayXd h = lambda6 / (lambda6 + weight.col(3).array());
        const Eigen::ArrayXd term = (1 - h).square() * s_group + h.square() * n_group;
        log_error.row(c) = (weight.transpose() * term.matrix()).array().max(std::numeric_limits<double>::min()).log().transpose();
      }
      for (int o = 0; o < 6; ++o) {
        Eigen::Index best = 0;
        log_error.col(o).minCoeff(&best);
        double offset = 0.0;  // vertex, in candidate steps from the best
        if (best > 0 && best + 1 < candidates) {
          const double e0 = log_error(best - 1, o), e1 = log_error(best, o), e2 = log_error(best + 1, o);
          const double curvature = e0 - 2 * e1 + e2;
          if (curvature > 0) offset = std::clamp(0.5 * (e0 - e2) / curvature, -0.5, 0.5);
        }
        choice.lambda[static_cast<size_t>(o)] = std::exp(range.lo + spacing * (static_cast<double>(best) + offset));
      }
      // GCV is close to the position optimum (order 0); the spectral estimate, whose absolute
      // level depends on how far the signal band is resolved, supplies the ratios λ_k / λ_0.
      const double spectral_position = choice.lambda[0];
      for (double& l : choice.lambda) l = pilot * (l / spectral_position);
      choice.lambda[0] = pilot;  // the system holds this solve
      choice.criterion = fx;
      choice.noise_sd = std::sqrt(noise_var);
      break;
    }
  }
  if (choice.noise_sd == 0.0) {
    const Fit f = fit_at(system, t, choice.lambda[0], true, true);
    ++choice.evaluations;
    choice.noise_sd = search.noise_sd > 0 ? search.noise_sd : std::sqrt(noise_variance(f, n, d));
  }
  choice.message = std::string("λ (") + lambda_mode_name(mode) + ") = " + format_number(choice.lambda[0]) + " s⁻¹" +
                   (choice.at_bound ? " (at the end of the search range)" : "");
  return choice;
}

}  // namespace motionkit
