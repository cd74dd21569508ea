#include "motionkit/invariants/invariants.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/models/minimum_jerk.hpp"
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
  EXPECT_NEAR(m.ldlj, -std::log(720 / (1.875 * 1.875)), 1e-3);  // peak speed sampled on a grid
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

// What `motionkit invariants` does with one trial: smooth (JA auto, 12 Hz cap), segment, fit
// minimum jerk, then the invariants of the rest-to-rest JA fit between the fitted rest states
// at λ by GCV on the movement (crackle = false, the default) or the trial's crackle λ.
std::vector<MovementInvariants> pipeline(const GeneratedTrial& g, bool crackle) {
  SmoothingOptions s;
  s.max_cutoff_hz = 12;
  const SmoothingResult smoothed = smooth(g.trial, s);
  const auto movements = segment(smoothed.kinematics, {}).movements;
  FitOptions f;
  f.models = {"minjerk"};
  std::vector<MovementInvariants> out;
  for (const auto& fit : fit_movements(g.trial, smoothed.kinematics, movements, f).minjerk) {
    const Kinematics local = rest_to_rest_kinematics(g.trial.t, g.trial.positions, fit.t0, fit.t0 + fit.T, fit.start,
                                                     fit.end, crackle ? smoothed.summary.lambda[5] : 0.0);
    out.push_back(movement_invariants(local, fit.t0, fit.t0 + fit.T, {}));
  }
  return out;
}

TEST(Invariants, NoiseFreeReachesThroughThePipelineAreExact) {
  GenerateOptions o;
  o.kind = "reach";
  o.trials = 3;
  for (const auto& g : generate(o)) {
    const auto m = pipeline(g, true);
    ASSERT_EQ(m.size(), 1u);
    const double T = std::get<double>(g.parameters.at("T"));
    // The rest-to-rest JA fit of exact minimum-jerk samples is the minimum-jerk profile between
    // its knots; what remains is the fifth derivative's jumps there and the solver's precision
    // (measured 4e-10–9e-9; 1e-5 while the 5th derivative of fixed-end fits came from
    // differences of the states), and the exact-derivative test above shows the quadrature
    // itself is exact to 1e-9.
    EXPECT_LT(m[0].D3_cv, 3e-8);
    EXPECT_LT(m[0].G5_cv, 3e-8);
    EXPECT_LT(m[0].G3_cv, 3e-8);
    EXPECT_LT(m[0].G1_cv, 3e-8);
    for (double predicted : {m[0].T_eq18_jerk, m[0].T_eq18_r5, m[0].T_eq19_A2, m[0].T_eq19_A3, m[0].T_eq23}) {
      EXPECT_NEAR(predicted / T, 1.0, 1e-6);
    }
  }
}

TEST(Invariants, NoisyReachesAfterSmoothing) {
  // Noise SD 0.2 mm, 200 Hz, 8–32 cm, 0.3–0.8 s; MACC reaches (u_norm 40) of the same sizes.
  std::vector<double> cv, a2, a3, macc_cv, crackle_cv, crackle_macc_cv, crackle_a3;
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
        const auto m = pipeline(g, false);
        ASSERT_EQ(m.size(), 1u);
        const double T = std::get<double>(g.parameters.at("T"));
        cv.push_back(m[0].D3_cv);
        a2.push_back(std::abs(m[0].T_eq19_A2 / T - 1));
        a3.push_back(std::abs(m[0].T_eq19_A3 / T - 1));
        const auto c = pipeline(g, true);
        crackle_cv.push_back(c[0].D3_cv);
        crackle_a3.push_back(std::abs(c[0].T_eq19_A3 / T - 1));
      }
      o.kind = "macc";
      o.jerk_limit = 40;
      for (const auto& g : generate(o)) {
        macc_cv.push_back(pipeline(g, false).at(0).D3_cv);
        crackle_macc_cv.push_back(pipeline(g, true).at(0).D3_cv);
      }
    }
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  // The targets, with λ by GCV on each movement's boundary-value problem (default):
  EXPECT_LT(median(cv), 0.10);
  EXPECT_LT(median(a3), 0.03);
  EXPECT_LT(median(a2), 0.03);
  // GCV keeps the minimum-jerk prior only where the data allow it: MACC reaches stay far
  // from constant D3.
  EXPECT_GT(median(macc_cv), 1.0);
  // With the trial's crackle λ (--invariants-lambda crackle): A3 still right, D3_cv ≈ 0.3
  // for minimum jerk and several times larger for MACC.
  EXPECT_LT(median(crackle_a3), 0.03);
  EXPECT_LT(median(crackle_cv), 0.5);
  EXPECT_GT(median(crackle_macc_cv), 2 * median(crackle_cv));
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
