#include "motionkit/invariants/invariants.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <iostream>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "motionkit/pipeline.hpp"
#include "motionkit/smoothing/smoother.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

// Samples at 200 Hz of a trajectory given by its derivatives (order → N × d).
Kinematics sampled(double duration, const std::function<Eigen::MatrixXd(const Eigen::VectorXd&, int)>& derivative) {
  Kinematics k;
  const auto n = static_cast<Eigen::Index>(duration * 200) + 1;
  k.t = Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n - 1) / 200);
  for (int order = 0; order < 6; ++order) k.value[static_cast<size_t>(order)] = derivative(k.t, order);
  return k;
}

// A rest-to-rest minimum-jerk reach starting between samples.
struct Reach {
  MinimumJerkReach r{Eigen::Vector2d(0.01, -0.02), Eigen::Vector2d(0.19, 0.06), 0.2013, 0.6377};
  double L() const { return (r.end - r.start).norm(); }
  Kinematics k() const { return sampled(1.2, [&](const Eigen::VectorXd& t, int o) { return evaluate(r, t, o); }); }
};

TEST(Invariants, ConstantsAndDurationsOfAnExactMinimumJerkReach) {
  const Reach reach;
  const double L = reach.L(), T = reach.r.T;
  const MovementInvariants m = movement_invariants(reach.k(), reach.r.t0, reach.r.t0 + T, InvariantOptions{});
  EXPECT_NEAR(m.L, L, 1e-12);
  EXPECT_NEAR(m.D3_mean / (3600 * L * L / std::pow(T, 6)), 1.0, 1e-9);  // formulas.md §3
  EXPECT_LT(m.D3_cv, 1e-9);
  EXPECT_LT(m.G5_cv, 1e-9);
  EXPECT_LT(m.G3_cv, 1e-9);
  EXPECT_LT(m.G1_cv, 1e-9);
  EXPECT_NEAR(m.A2 / (120.0 / 7 * L * L / std::pow(T, 3)), 1.0, 1e-9);  // formulas.md §2
  EXPECT_NEAR(m.A3 / (720 * L * L / std::pow(T, 5)), 1.0, 1e-9);
  for (double predicted : {m.T_eq18_jerk, m.T_eq18_r5, m.T_eq19_A2, m.T_eq19_A3, m.T_eq23}) {
    EXPECT_NEAR(predicted / T, 1.0, 1e-6);
  }
  EXPECT_GT(m.T_eq20, 1e6 * T);  // minimum acceleration: r2(0) = 0 for minimum jerk
  // LDLJ (speed, and jerk vector) of minimum jerk: −ln(720 / 1.875²) (∫ (d²v/dt²)² = A3 on a
  // straight path); the authors' convention (N samples × dt, second differences) leaves out up
  // to 1.5 dt at each end, where (d²v/dt²)² = 3600 L²/T⁶ against the mean 720 L²/T⁶: 15 dt / T
  // of the integral, and N dt is T ± dt (3 dt / T on T³).
  const double ldlj = -std::log(720 / (1.875 * 1.875)), dt = 1.0 / 200;
  EXPECT_NEAR(m.ldlj, ldlj, 18 * dt / T);
  EXPECT_NEAR(m.ldlj_jerk, ldlj, 18 * dt / T);
  EXPECT_TRUE(std::isnan(m.power_law_r2));  // a straight movement has no curvature
}

TEST(Invariants, TotalCostOfTheOrderNOptimumIsFnL2OverT2nMinus1) {
  // Order n optimum: 1 the ramp L τ, 2 minimum acceleration L(3τ² − 2τ³), 3 minimum jerk.
  const double L = 0.3, T = 0.5, t0 = 0.1023;
  const std::array<double, 4> f = {0, 1, 12, 720};  // formulas.md §2
  for (int n = 1; n <= 3; ++n) {
    const Kinematics k = sampled(0.8, [&](const Eigen::VectorXd& t, int order) {
      Eigen::MatrixXd out = Eigen::MatrixXd::Zero(t.size(), 1);
      for (Eigen::Index i = 0; i < t.size(); ++i) {
        const double tau = std::clamp((t(i) - t0) / T, 0.0, 1.0);
        const bool inside = t(i) > t0 && t(i) < t0 + T;
        // Coefficients of the polynomial in τ, differentiated `order` times (d/dt = 1/T d/dτ).
        std::vector<double> c = n == 1 ? std::vector<double>{0, 1} : n == 2 ? std::vector<double>{0, 0, 3, -2}
                                                                            : std::vector<double>{0, 0, 0, 10, -15, 6};
        for (int o = 0; o < order; ++o) {
          for (size_t p = 0; p + 1 < c.size(); ++p) c[p] = c[p + 1] * static_cast<double>(p + 1);
          c.back() = 0;
        }
        double v = 0;
        for (size_t p = c.size(); p-- > 0;) v = v * tau + c[p];
        out(i, 0) = order == 0 ? L * v : (inside ? L * v / std::pow(T, order) : 0.0);
      }
      return out;
    });
    EXPECT_NEAR(mean_squared_derivative_cost(k, t0, t0 + T, n) / (f[static_cast<size_t>(n)] * L * L / std::pow(T, 2 * n - 1)),
                1.0, 1e-9)
        << "n = " << n;
    if (n == 2) {
      // Minimum acceleration: eq. (20), T = sqrt(6 L / |r2(0)|).
      EXPECT_NEAR(movement_invariants(k, t0, t0 + T, {}).T_eq20 / T, 1.0, 1e-9);
    }
  }
}

TEST(Invariants, ViaPointAtTheOptimalPassageTimeKeepsD3WhileG5Jumps) {
  const Eigen::MatrixXd points = (Eigen::MatrixXd(3, 2) << 0, 0, 0.2, 0.12, 0.25, 0.0).finished();
  auto path_at = [&](double via) { return minimum_jerk_through({0.1, via, 1.1}, points); };
  auto kinematics = [&](double via) {
    const PiecewiseQuintic p = path_at(via);
    return sampled(1.2, [&](const Eigen::VectorXd& t, int o) { return evaluate(p, t, o); });
  };
  // The optimal passage time minimises the total jerk (paper 000 eq. 9): golden section.
  double lo = 0.4, hi = 0.9;
  const double g = (std::sqrt(5.0) - 1) / 2;
  for (int i = 0; i < 80; ++i) {
    const double a = hi - g * (hi - lo), b = lo + g * (hi - lo);
    if (mean_squared_derivative_cost(kinematics(a), 0.1, 1.1, 3) < mean_squared_derivative_cost(kinematics(b), 0.1, 1.1, 3)) hi = b;
    else lo = a;
  }
  const double via = 0.5 * (lo + hi);
  const Kinematics k = kinematics(via);
  const MovementInvariants before = movement_invariants(k, 0.1, via, {}), after = movement_invariants(k, via, 1.1, {});
  EXPECT_LT(before.D3_cv, 1e-6);
  EXPECT_LT(after.D3_cv, 1e-6);
  EXPECT_NEAR(before.D3_mean / after.D3_mean, 1.0, 1e-4);  // eq. (17)
  EXPECT_GT(std::abs(before.G5_mean / after.G5_mean - 1), 0.05);
  // At a non-optimal passage time D3 differs between the segments.
  const Kinematics off = kinematics(via + 0.1);
  EXPECT_GT(std::abs(movement_invariants(off, 0.1, via + 0.1, {}).D3_mean / movement_invariants(off, via + 0.1, 1.1, {}).D3_mean - 1), 0.05);
}

TEST(Invariants, DurationIdentityHoldsForAnySmoothTrajectory) {
  // A movement that optimises nothing: a via-point path at an arbitrary passage time (C⁴,
  // piecewise quintic, the via point on a sample), over a window that cuts both segments.
  const Eigen::MatrixXd points = (Eigen::MatrixXd(3, 3) << 0, 0, 0, 0.2, 0.12, -0.05, 0.25, 0.0, 0.1).finished();
  const PiecewiseQuintic path = minimum_jerk_through({0.1, 0.45, 1.1}, points);
  const Kinematics k = sampled(1.2, [&](const Eigen::VectorXd& t, int o) { return evaluate(path, t, o); });
  const double a = 0.2337, b = 0.9712;
  auto at = [&](double t, int order) {
    return derivative_at(k, static_cast<Eigen::Index>(std::floor(t * 200)), t, order);
  };
  auto boundary = [&](double t) { return 2 * at(t, 1).dot(at(t, 4)) - 4 * at(t, 2).dot(at(t, 3)); };
  const double lhs = d3_time_average(k, a, b) * (b - a);                                           // D3 · T
  const double rhs = 5 * mean_squared_derivative_cost(k, a, b, 3) + boundary(b) - boundary(a);  // eq. (21–23)
  EXPECT_NEAR(lhs / rhs, 1.0, 1e-9) << lhs << " vs " << rhs;
  // D3 itself is not constant here: the identity is about its time average.
  EXPECT_GT(movement_invariants(k, a, b, {}).D3_cv, 0.05);
}

TEST(Invariants, SparcMatchesTheReferenceImplementation) {
  // tests/data/sparc/make_reference.py (Balasubramanian et al. 2015's code).
  Eigen::VectorXd tau = Eigen::VectorXd::LinSpaced(201, 0, 1), one(201), two(201);
  for (Eigen::Index i = 0; i < 201; ++i) one(i) = 30 * std::pow(tau(i) * (1 - tau(i)), 2);
  for (Eigen::Index i = 0; i < 201; ++i) {
    // np.interp(tau, 0.45 + 0.5 tau, one, left=0, right=0)
    const double x = tau(i);
    double v = 0;
    if (x >= 0.45 && x <= 0.95) {
      const double u = (x - 0.45) / 0.5 * 200;
      const auto j = std::min<Eigen::Index>(static_cast<Eigen::Index>(std::floor(u)), 199);
      v = one(j) + (u - static_cast<double>(j)) * (one(j + 1) - one(j));
    }
    two(i) = one(i) + 1.2 * v;
  }
  EXPECT_NEAR(sparc(one, 200, {}), -1.405829284155858, 1e-9);
  EXPECT_NEAR(sparc(two, 200, {}), -1.467200734223622, 1e-9);
}

TEST(Invariants, SparcAndLdljMatchTheAuthorsTestVectors) {
  // The doctests of Balasubramanian et al.'s reference smoothness.py: speed exp(−5 t²),
  // t = −1, −0.99, …, 0.99, fs = 100 Hz.
  Eigen::VectorXd speed(200);
  for (Eigen::Index i = 0; i < 200; ++i) speed(i) = std::exp(-5 * std::pow(-1 + 0.01 * static_cast<double>(i), 2));
  EXPECT_NEAR(sparc(speed, 100, {}), -1.41403, 5e-6);
  EXPECT_NEAR(dimensionless_jerk(speed, 100), -335.74684, 5e-6);
  EXPECT_NEAR(log_dimensionless_jerk(speed, 100), -5.81636, 5e-6);
}

TEST(Invariants, MetricsOfAMovementsWindowEqualThoseOfTheWholeTrial) {
  // A recording of 8 reaches with a gap and a break: each movement's SPARC and LDLJ from the
  // JA smooth of its window ± 80/λ equal those from the smooth of the whole trial.
  GenerateOptions g;
  g.kind = "recording";
  g.movements = 8;
  g.noise_sd = 0.0003;
  g.seed = 5;
  Trial trial = generate(g).front().trial;
  const Eigen::Index n = trial.samples();
  trial.positions.middleRows(n / 3, 20).setConstant(std::nan(""));  // a 0.1 s gap, bridged
  const std::vector<Eigen::Index> breaks = {2 * n / 3};
  const auto movements = segment(smooth(trial, SmoothingOptions{}).kinematics, {}).movements;
  ASSERT_GE(movements.size(), 6u);
  for (const char* name : {"ja:10", "ja:4"}) {
    const MetricsSmoothing m = MetricsSmoothing::parse(name);
    const Kinematics whole = metrics_kinematics(trial, m, 0.2, 12, breaks);
    for (const Movement& mv : movements) {
      MovementInvariants a, b;
      movement_smoothness(whole, mv.onset_t, mv.offset_t, InvariantOptions{}, a);
      const Kinematics window = metrics_kinematics_around(trial, m, 0.2, 12, breaks, 0.0, mv.onset_t, mv.offset_t);
      EXPECT_LT(window.t.size(), n) << name;
      movement_smoothness(window, mv.onset_t, mv.offset_t, InvariantOptions{}, b);
      ASSERT_TRUE(std::isfinite(a.sparc) && std::isfinite(a.ldlj)) << name << " movement " << mv.index;
      EXPECT_NEAR(b.sparc, a.sparc, 1e-9 * std::abs(a.sparc)) << name << " movement " << mv.index;
      EXPECT_NEAR(b.ldlj, a.ldlj, 1e-9 * std::abs(a.ldlj)) << name << " movement " << mv.index;
      EXPECT_NEAR(b.ldlj_jerk, a.ldlj_jerk, 1e-9 * std::abs(a.ldlj_jerk)) << name << " movement " << mv.index;
    }
  }
}

TEST(Invariants, MetricsSmoothingSyntax) {
  EXPECT_EQ(MetricsSmoothing::parse("trial").method, "trial");
  const MetricsSmoothing ja = MetricsSmoothing::parse("ja:7.5"), automatic = MetricsSmoothing::parse("ja:auto"),
                         bw = MetricsSmoothing::parse("butterworth:10");
  EXPECT_EQ(ja.method, "ja");
  EXPECT_EQ(ja.cutoff_hz, 7.5);
  EXPECT_EQ(automatic.cutoff_hz, 0);
  EXPECT_EQ(automatic.str(), "ja:auto");
  EXPECT_EQ(bw.method, "butterworth");
  EXPECT_EQ(bw.str(), "butterworth:10");
  for (const char* bad : {"ja", "ja:", "ja:0", "ja:-3", "ja:10Hz", "butterworth:auto", "butterworth:inf", "fir:10", ""}) {
    try {
      MetricsSmoothing::parse(bad);
      ADD_FAILURE() << bad;
    } catch (const OptionError& e) {
      EXPECT_EQ(std::string(e.what()), std::string("metrics-smoothing = '") + bad +
                                           "': must be trial, ja:auto, ja:HZ or butterworth:HZ (HZ the cutoff in Hz, a number > 0)");
    }
  }
  InvariantOptions o;
  o.ends = "model";
  EXPECT_THROW(o.validate(), OptionError);
}

// What `motionkit invariants` does with one trial (tools/stages.cpp, analyse_prepared): smooth
// (JA auto, 12 Hz cap, free ends), segment, fit minimum jerk; the window is the fit's
// [t0, t0 + T] when it is valid and covers half the movement, else onset..offset; then analyse_movement
// with the trial's crackle λ and the metrics smoothing of `o`.
std::vector<MovementInvariants> pipeline(const Trial& trial, const InvariantOptions& o = {}) {
  const SmoothingOptions s = movement_smoothing();
  const SmoothingResult smoothed = smooth(trial, s);
  const auto movements = segment(smoothed.kinematics, {}).movements;
  FitOptions f;
  f.models = {"minjerk"};
  const auto fits = fit_movements(trial, smoothed.kinematics, movements, f).minjerk;
  const Kinematics metrics = metrics_kinematics(trial, MetricsSmoothing::parse(o.metrics_smoothing), s.max_gap, s.max_cutoff_hz);
  std::vector<MovementInvariants> out;
  for (size_t i = 0; i < movements.size(); ++i) {
    const MinimumJerkFit& fit = fits[i];
    const Movement& m = movements[i];
    const double overlap = std::min(fit.t0 + fit.T, m.offset_t) - std::max(fit.t0, m.onset_t);
    const bool fitted = fit.valid && overlap >= 0.5 * m.duration();
    const double start = fitted ? std::max(fit.t0, trial.t(0)) : m.onset_t;
    const double stop = fitted ? std::min(fit.t0 + fit.T, trial.t(trial.t.size() - 1)) : m.offset_t;
    out.push_back(analyse_movement(trial.t, trial.positions, start, stop, smoothed.summary.lambda[5], fit.start, fit.end,
                                   metrics, o));
  }
  return out;
}

// A rest-to-rest minimum-jerk reach in a random direction (d = 2 or 3), 0.3 s of rest each side.
struct RandomReach {
  MinimumJerkReach r;
  Trial trial;
};
RandomReach random_reach(std::mt19937_64& rng, double rate_hz, int dims, double noise_sd) {
  std::uniform_real_distribution<double> u(0, 1);
  std::normal_distribution<double> n(0, 1);
  RandomReach out;
  const double T = 0.3 + 0.5 * u(rng), L = 0.05 + 0.25 * u(rng);
  Eigen::VectorXd direction(dims), start(dims);
  for (int c = 0; c < dims; ++c) {
    direction(c) = n(rng);
    start(c) = 0.4 * (u(rng) - 0.5);
  }
  direction.normalize();
  const double dt = 1.0 / rate_hz;
  out.r = MinimumJerkReach{start, start + L * direction, 0.3 + u(rng) * dt, T};  // onset anywhere between samples
  const auto samples = static_cast<Eigen::Index>(std::ceil((T + 0.6 + dt) * rate_hz)) + 1;
  out.trial.id = "reach";
  out.trial.t = Eigen::VectorXd::LinSpaced(samples, 0, static_cast<double>(samples - 1) * dt);
  out.trial.positions = evaluate(out.r, out.trial.t, 0);
  for (Eigen::Index i = 0; i < samples; ++i) {
    for (int c = 0; c < dims; ++c) out.trial.positions(i, c) += noise_sd * n(rng);
  }
  return out;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.size() % 2 ? v[v.size() / 2] : 0.5 * (v[v.size() / 2 - 1] + v[v.size() / 2]);
}

TEST(Invariants, NoiseFreeReachesWithTheDefaultsMeasureTheData) {
  // Issue 18 item 4: T 0.3–0.8 s, L 5–30 cm, random direction, 200 and 500 Hz, onset anywhere
  // between samples; every prediction within 1% of T and D3 within 1% of 3600 L²/T⁶, on the
  // JA smooth of the samples (no model profile) at the defaults.
  std::mt19937_64 rng(18);
  double worst_prediction = 0, worst_d3 = 0, worst_cv = 0;
  for (double rate : {200.0, 500.0}) {
    for (int k = 0; k < 6; ++k) {
      const RandomReach reach = random_reach(rng, rate, 2 + k % 2, 0.0);
      const auto m = pipeline(reach.trial);
      ASSERT_EQ(m.size(), 1u) << rate << " Hz, reach " << k;
      const double T = reach.r.T, L = (reach.r.end - reach.r.start).norm();
      EXPECT_LE(m[0].lambda * (1 / rate), 1.0);
      for (double predicted : {m[0].T_eq18_jerk, m[0].T_eq18_r5, m[0].T_eq19_A2, m[0].T_eq19_A3, m[0].T_eq23}) {
        EXPECT_NEAR(predicted / T, 1.0, 0.01) << rate << " Hz, reach " << k;
        worst_prediction = std::max(worst_prediction, std::abs(predicted / T - 1));
      }
      const double d3 = m[0].D3_mean / (3600 * L * L / std::pow(T, 6));
      EXPECT_NEAR(d3, 1.0, 0.01) << rate << " Hz, reach " << k;
      worst_d3 = std::max(worst_d3, std::abs(d3 - 1));
      worst_cv = std::max(worst_cv, m[0].D3_cv);
    }
  }
  std::cout << "noise-free: worst |prediction/T - 1| " << worst_prediction << ", worst |D3/(3600 L^2/T^6) - 1| " << worst_d3
            << ", largest D3_cv " << worst_cv << "\n";
}

TEST(Invariants, NoiseFreeMaccReachesAreMeasuredAsTheyAre) {
  // The default trajectory follows the samples, so a movement that is not minimum jerk does not
  // come out as one (as it did from the rest-to-rest fit at GCV's λ on minimum-jerk data): on
  // noise-free MACC reaches D3 is far from constant and the local predictions miss T.
  GenerateOptions o;
  o.kind = "macc";
  o.trials = 3;
  o.jerk_limit = 40;
  for (const auto& g : generate(o)) {
    const auto m = pipeline(g.trial);
    ASSERT_EQ(m.size(), 1u);
    EXPECT_GT(m[0].D3_cv, 0.1);
    EXPECT_GT(std::abs(m[0].T_eq18_r5 / m[0].T_measured - 1), 0.02);
  }
}

TEST(Invariants, TheLambdaCapKeepsGcvOutOfTheRoundingRegime) {
  // With --invariants-lambda gcv GCV takes the largest λ it may on noise-free samples; the cap
  // (invariant_lambda_cap) keeps D3 and the predictions right (the rest-to-rest fit at λΔt ≥ 5
  // had D3 off by up to 2.3×).
  std::mt19937_64 rng(5);
  InvariantOptions o;
  o.lambda = "gcv";
  double worst = 0;
  for (double rate : {200.0, 500.0}) {
    for (int k = 0; k < 3; ++k) {
      const RandomReach reach = random_reach(rng, rate, 2, 0.0);
      const auto m = pipeline(reach.trial, o);
      ASSERT_EQ(m.size(), 1u);
      const double T = reach.r.T, L = (reach.r.end - reach.r.start).norm();
      EXPECT_LE(m[0].lambda / rate, 1.0 + 1e-12);
      const double d3 = m[0].D3_mean / (3600 * L * L / std::pow(T, 6));
      EXPECT_NEAR(d3, 1.0, 0.01) << rate << " Hz, reach " << k;
      worst = std::max(worst, std::abs(d3 - 1));
      for (double predicted : {m[0].T_eq18_jerk, m[0].T_eq18_r5, m[0].T_eq19_A2, m[0].T_eq19_A3, m[0].T_eq23}) {
        EXPECT_NEAR(predicted / T, 1.0, 0.01) << rate << " Hz, reach " << k;
        worst = std::max(worst, std::abs(predicted / T - 1));
      }
    }
  }
  std::cout << "gcv, capped: worst |error| of D3 and the predictions " << worst << "\n";
  // The cap itself: λΔt ≤ 1, and lower for long, slow movements far from the origin.
  EXPECT_DOUBLE_EQ(invariant_lambda_cap(0.005, 0.1, 0.5, 0.5) * 0.005, 1.0);
  EXPECT_LT(invariant_lambda_cap(0.001, 0.01, 4.0, 1.0) * 0.001, 0.5);
}

TEST(Invariants, NoisyReachesWithTheDefaults) {
  // 0.2 mm noise, 200 Hz, minimum-jerk reaches and MACC reaches (u_norm 40) of the same sizes
  // (8–32 cm, 0.3–0.8 s). The defaults measure the data: D3 of MACC reaches varies more than
  // that of minimum-jerk ones, A2 and A3 still give T; the previous default (rest-to-rest fit,
  // GCV) printed beside them.
  std::vector<double> cv, a2, a3, jerk, r5, eq23, macc_cv, rest_cv, rest_a3, crackle_cv, crackle_a3, sp, ld;
  InvariantOptions rest, rest_crackle;
  rest.ends = rest_crackle.ends = "rest";
  rest.lambda = "gcv";
  uint64_t seed = 1;
  for (double amplitude : {0.1, 0.2, 0.27}) {
    for (double duration : {0.38, 0.55, 0.66}) {
      GenerateOptions o;
      o.kind = "reach";
      o.seed = seed++;
      o.trials = 3;
      o.noise_sd = 0.0002;
      o.amplitude = amplitude;
      o.duration = duration;
      for (const auto& g : generate(o)) {
        const auto m = pipeline(g.trial);
        ASSERT_EQ(m.size(), 1u);
        const double T = std::get<double>(g.parameters.at("T"));
        cv.push_back(m[0].D3_cv);
        a2.push_back(std::abs(m[0].T_eq19_A2 / T - 1));
        a3.push_back(std::abs(m[0].T_eq19_A3 / T - 1));
        jerk.push_back(std::abs(m[0].T_eq18_jerk / T - 1));
        r5.push_back(std::abs(m[0].T_eq18_r5 / T - 1));
        eq23.push_back(std::abs(m[0].T_eq23 / T - 1));
        sp.push_back(m[0].sparc);
        ld.push_back(m[0].ldlj);
        const auto r = pipeline(g.trial, rest);
        rest_cv.push_back(r[0].D3_cv);
        rest_a3.push_back(std::abs(r[0].T_eq19_A3 / T - 1));
        const auto c = pipeline(g.trial, rest_crackle);
        crackle_cv.push_back(c[0].D3_cv);
        crackle_a3.push_back(std::abs(c[0].T_eq19_A3 / T - 1));
      }
      o.kind = "macc";
      o.jerk_limit = 40;
      for (const auto& g : generate(o)) macc_cv.push_back(pipeline(g.trial).at(0).D3_cv);
    }
  }
  std::cout << "noisy (" << cv.size() << " reaches): median D3_cv " << median(cv) << " (MACC " << median(macc_cv)
            << "); median |T/T - 1|: eq18_jerk " << median(jerk) << ", eq18_r5 " << median(r5) << ", eq19_A2 "
            << median(a2) << ", eq19_A3 " << median(a3) << ", eq23 " << median(eq23) << "; sparc " << median(sp)
            << ", ldlj " << median(ld) << "; rest-to-rest + gcv: D3_cv " << median(rest_cv) << ", eq19_A3 "
            << median(rest_a3) << "; rest-to-rest + crackle: D3_cv " << median(crackle_cv) << ", eq19_A3 "
            << median(crackle_a3) << "\n";
  EXPECT_LT(median(a3), 0.03);
  EXPECT_LT(median(a2), 0.03);
  EXPECT_GT(median(macc_cv), median(cv));
}

// A movement that starts (or ends) a few µs from a sample: the rest-to-rest fit must not keep a
// piece that short (its derivatives 3–5 would be differences of nearly equal states). Exact
// minimum-jerk samples make every duration prediction equal T.
TEST(Invariants, RestToRestFitIgnoresASampleJustInsideAnEnd) {
  for (double offset : {9e-6, 1e-4, 7e-4}) {
    MinimumJerkReach r{Eigen::Vector2d(0.01, -0.02), Eigen::Vector2d(0.19, 0.06), 0.0, 0.6};
    const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(601, 0, 1.2);  // 500 Hz
    r.t0 = t(100) - offset;
    r.T = t(400) + offset - r.t0;  // ends `offset` after a sample
    const Eigen::MatrixXd y = evaluate(r, t, 0);
    for (double lambda : {0.0, 40.0}) {
      const Kinematics k = rest_to_rest_kinematics(t, y, r.t0, r.t0 + r.T, r.start, r.end, lambda);
      const MovementInvariants m = movement_invariants(k, r.t0, r.t0 + r.T, {});
      for (double predicted : {m.T_eq18_jerk, m.T_eq18_r5, m.T_eq19_A3, m.T_eq23}) {
        EXPECT_NEAR(predicted / r.T, 1.0, 1e-5) << "offset " << offset << " s, lambda " << lambda;
      }
    }
  }
}

TEST(Invariants, TooFewSamplesIsAnInputError) {
  const Reach reach;
  EXPECT_THROW(movement_invariants(reach.k(), 0.3001, 0.3002, {}), InputError);
}

}  // namespace
}  // namespace motionkit
