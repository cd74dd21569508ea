// The closed forms of paper 000 §IV: ζ⁶ = I, the fixed-target reach's test vectors, the
// boundary conditions and the Euler–Lagrange equation hold, the affine-orbit form equals the
// scalar form, both equal the numeric JA solution, and they stay finite for large λT.

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/regeneration/closed_form.hpp"
#include "motionkit/smoothing/ja.hpp"

namespace motionkit {
namespace {

Eigen::VectorXd grid(double T, int n) { return Eigen::VectorXd::LinSpaced(n, 0.0, T); }

PolynomialTemplate random_template(std::mt19937& rng, int d, int degree) {
  std::normal_distribution<double> g(0.0, 1.0);
  PolynomialTemplate p;
  p.coefficients = Eigen::MatrixXd::NullaryExpr(degree + 1, d, [&] { return 0.1 * g(rng); });
  return p;
}

EndState random_state(std::mt19937& rng, int d) {
  std::normal_distribution<double> g(0.0, 1.0);
  auto v = [&](double s) { return Eigen::VectorXd(Eigen::VectorXd::NullaryExpr(d, [&] { return s * g(rng); })); };
  return {v(0.1), v(0.2), v(1.0)};
}

TEST(Zeta, GeneratesACyclicGroupOfOrderSix) {
  const Eigen::Matrix2d z = zeta();
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  for (int k = 1; k <= 6; ++k) {
    p = p * z;
    EXPECT_EQ(p, zeta_power(k));
    if (k < 6) EXPECT_NE(p, Eigen::Matrix2d::Identity()) << k;
  }
  EXPECT_EQ(p, Eigen::Matrix2d::Identity());  // exactly: integer entries
  EXPECT_EQ(zeta_power(3), -Eigen::Matrix2d::Identity());
  EXPECT_EQ(zeta_power(-1), zeta_power(5));
}

TEST(Zeta, OrbitExponentialMatchesTheSeries) {
  for (int k = 1; k <= 6; ++k) {
    for (double s : {-2.0, -0.3, 0.0, 0.7, 3.0}) {
      // exp(sM) by a long Taylor series with scaling and squaring.
      const Eigen::Matrix2d M = zeta_power(k) * (s / 64);
      Eigen::Matrix2d e = Eigen::Matrix2d::Identity(), term = Eigen::Matrix2d::Identity();
      for (int n = 1; n < 30; ++n) {
        term = term * M / n;
        e += term;
      }
      for (int n = 0; n < 6; ++n) e = e * e;
      EXPECT_LT((orbit_exponential(k, s) - e).norm(), 1e-12 * e.norm()) << k << " " << s;
    }
  }
}

TEST(QuinticBetween, MeetsBothStates) {
  std::mt19937 rng(3);
  for (int n = 0; n < 20; ++n) {
    const EndState a = random_state(rng, 3), b = random_state(rng, 3);
    const double T = 0.3 + n * 0.1;
    const PolynomialTemplate p = quintic_between(a, b, T);
    const EndState s0 = p.state(0), s1 = p.state(T);
    EXPECT_LT((s0.position - a.position).norm() + (s0.velocity - a.velocity).norm() +
                  (s0.acceleration - a.acceleration).norm(), 1e-12);
    EXPECT_LT((s1.position - b.position).norm() + (s1.velocity - b.velocity).norm() +
                  (s1.acceleration - b.acceleration).norm(), 1e-10);
  }
}

TEST(JaReach, FormulasSheetVectors) {
  const Eigen::VectorXd start = Eigen::VectorXd::Zero(1), target = Eigen::VectorXd::Ones(1);
  const Eigen::VectorXd t = grid(1.0, 100001);
  // λ = 6.5: velocity negative from t ≈ 0.737 to the end; maximum position ≈ 1.0198.
  const JaClosedForm r = ja_reach(start, target, 1.0, 6.5);
  const Eigen::MatrixXd x = r.evaluate(t, 0), v = r.evaluate(t, 1);
  Eigen::Index first_negative = -1;
  for (Eigen::Index i = 1; i < t.size() - 1; ++i) {
    if (v(i, 0) < 0) {
      first_negative = i;
      break;
    }
  }
  ASSERT_GE(first_negative, 0);
  EXPECT_NEAR(t[first_negative], 0.737, 0.001);
  EXPECT_NEAR(x.maxCoeff(), 1.0198, 0.0001);
  // The reversal appears between λ = 5.50 and 5.60 (λ_c ≈ 5.5496).
  const Eigen::MatrixXd v_below = ja_reach(start, target, 1.0, 5.50).evaluate(t, 1);
  const Eigen::MatrixXd v_above = ja_reach(start, target, 1.0, 5.60).evaluate(t, 1);
  EXPECT_GE(v_below.block(1, 0, t.size() - 2, 1).minCoeff(), 0.0);
  EXPECT_LT(v_above.block(1, 0, t.size() - 2, 1).minCoeff(), 0.0);
  // λ → 0: the minimum-jerk polynomial, peak speed 1.875 at t = 0.5.
  const JaClosedForm slow = ja_reach(start, target, 1.0, 0.05);
  EXPECT_NEAR(slow.evaluate(Eigen::VectorXd::Constant(1, 0.5), 1)(0, 0), 1.875, 1e-4);
}

TEST(JaClosedForm, BoundaryConditionsAndEulerLagrangeHold) {
  std::mt19937 rng(11);
  for (int n = 0; n < 30; ++n) {
    const int d = 1 + n % 3, degree = n % 6;
    const double T = 0.5 + 0.1 * n, lambda = 2.0 + 3.0 * n;
    const PolynomialTemplate r0 = random_template(rng, d, degree);
    const EndState a = random_state(rng, d), b = random_state(rng, d);
    const JaClosedForm r = ja_closed_form(r0, T, lambda, a, b);
    const Eigen::VectorXd ends = (Eigen::VectorXd(2) << 0.0, T).finished();
    for (int j = 0; j < 3; ++j) {
      const Eigen::MatrixXd at = r.evaluate(ends, j);
      const Eigen::VectorXd& want0 = j == 0 ? a.position : j == 1 ? a.velocity : a.acceleration;
      const Eigen::VectorXd& want1 = j == 0 ? b.position : j == 1 ? b.velocity : b.acceleration;
      const double scale = std::pow(lambda, j) * 1.0 + 1.0;
      EXPECT_LT((at.row(0).transpose() - want0).norm(), 1e-9 * scale) << n << " order " << j;
      EXPECT_LT((at.row(1).transpose() - want1).norm(), 1e-9 * scale) << n << " order " << j;
    }
  }
}

TEST(JaClosedForm, ModesSolveTheEulerLagrangeEquation) {
  // r⁽⁶⁾ = λ⁶ (r − r0) holds because every basis function satisfies φ⁽⁶⁾ = λ⁶ φ and r0⁽⁶⁾ = 0.
  for (double lambda : {0.5, 3.0, 25.0}) {
    for (double t : {0.0, 0.3, 1.0, 1.7}) {
      const auto phi0 = ja_mode_values(lambda, 1.5, t, 0), phi6 = ja_mode_values(lambda, 1.5, t, 6);
      for (size_t m = 0; m < 6; ++m) {
        EXPECT_NEAR(phi6[m], std::pow(lambda, 6) * phi0[m], 1e-12 * std::pow(lambda, 6) * (std::abs(phi0[m]) + 1e-3));
      }
      // Derivatives chain: order 1 of the cos/sin pair from the complex exponent.
      const double h = 1e-6;
      const auto up = ja_mode_values(lambda, 1.5, t + h, 2), down = ja_mode_values(lambda, 1.5, t - h, 2),
                 d3 = ja_mode_values(lambda, 1.5, t, 3);
      for (size_t m = 0; m < 6; ++m) {
        EXPECT_NEAR((up[m] - down[m]) / (2 * h), d3[m], 1e-6 * std::pow(lambda, 3) + 1e-4 * std::abs(d3[m]));
      }
    }
  }
}

TEST(JaClosedForm, AffineOrbitsEqualTheScalarForm) {
  std::mt19937 rng(17);
  for (int n = 0; n < 40; ++n) {
    const double T = 0.5 + 0.05 * n, lambda = 1.0 + 2.5 * n;
    const PolynomialTemplate r0 = random_template(rng, 2, n % 6);
    const EndState a = random_state(rng, 2), b = random_state(rng, 2);
    const JaClosedForm scalar = ja_closed_form(r0, T, lambda, a, b);
    const AffineOrbits orbits = ja_affine_orbits(r0, T, lambda, a, b);
    const Eigen::VectorXd t = grid(T, 201);
    for (int order = 0; order <= 5; ++order) {
      const Eigen::MatrixXd x = scalar.evaluate(t, order), y = orbits.evaluate(t, order);
      const double scale = std::max(1.0, x.cwiseAbs().maxCoeff());
      EXPECT_LT((x - y).cwiseAbs().maxCoeff(), 1e-9 * scale) << n << " order " << order;
    }
    // The six orbits, each exp(λ ζ^k t) p_k, add up to r − r0.
    Eigen::MatrixXd sum = Eigen::MatrixXd::Zero(t.size(), 2);
    for (int k = 1; k <= 6; ++k) sum += orbits.orbit(k, t);
    EXPECT_LT((sum - (scalar.evaluate(t, 0) - r0.evaluate(t, 0))).cwiseAbs().maxCoeff(), 1e-9) << n;
    // p_k and q_k describe the same orbit where exp(−λ ζ^k T) does not underflow.
    if (lambda * T < 30) {
      for (int k = 1; k <= 6; ++k) {
        const Eigen::Vector2d direct = orbit_exponential(k, lambda * 0.3 * T) * orbits.p[static_cast<size_t>(k - 1)];
        EXPECT_LT((direct - orbits.orbit(k, Eigen::VectorXd::Constant(1, 0.3 * T)).row(0).transpose()).norm(),
                  1e-8 * (1 + direct.norm()));
      }
    }
  }
}

TEST(JaClosedForm, StableForLargeLambdaT) {
  std::mt19937 rng(23);
  const PolynomialTemplate r0 = random_template(rng, 2, 5);
  const EndState a = random_state(rng, 2), b = random_state(rng, 2);
  for (double lambda : {100.0, 1e3, 1e4}) {
    const double T = 2.0;  // e^{λT} = e^{20000}: overflows unless the growing modes are anchored at T
    const JaClosedForm r = ja_closed_form(r0, T, lambda, a, b);
    const AffineOrbits o = ja_affine_orbits(r0, T, lambda, a, b);
    const Eigen::VectorXd t = grid(T, 2001);
    const Eigen::MatrixXd x = r.evaluate(t, 0), y = o.evaluate(t, 0);
    ASSERT_TRUE(x.allFinite() && y.allFinite()) << lambda;
    EXPECT_LT((x - y).cwiseAbs().maxCoeff(), 1e-10) << lambda;
    // Away from the ends, the regeneration is the template.
    EXPECT_LT((x.row(1000) - r0.evaluate(Eigen::VectorXd::Constant(1, 1.0), 0)).norm(), 1e-9) << lambda;
    EXPECT_LT((r.evaluate(Eigen::VectorXd::Constant(1, T), 0).row(0).transpose() - b.position).norm(), 1e-10);
  }
}

TEST(JaClosedForm, EqualsTheNumericJaSolution) {
  // The JA smoother with `given` ends on samples of the polynomial template (the numeric
  // boundary-value problem) against the closed form. The smoother's sum over samples equals
  // the integral once the boundary layers (width 1/λ) span many samples: λh ≤ 0.01.
  std::mt19937 rng(29);
  for (int n = 0; n < 12; ++n) {
    const int d = 1 + n % 3;
    const double T = 1.0 + 0.2 * n, lambda = 4.0 + 3.0 * n;
    const PolynomialTemplate r0 = random_template(rng, d, n % 6);
    const EndState a = random_state(rng, d), b = random_state(rng, d);
    const JaClosedForm exact = ja_closed_form(r0, T, lambda, a, b);
    JaOptions o;
    o.lambda = lambda;
    o.boundary = JaBoundary::given;
    o.start = a;
    o.end = b;
    const Eigen::VectorXd t = grid(T, std::max(2001, static_cast<int>(std::ceil(100 * lambda * T)) + 1));
    const JaResult numeric = ja_smooth(t, r0.evaluate(t, 0), o);
    const Eigen::VectorXd at = grid(T, 101);
    for (int order = 0; order <= 2; ++order) {
      const Eigen::MatrixXd x = evaluate(numeric.spline, at).value[static_cast<size_t>(order)];
      const Eigen::MatrixXd want = exact.evaluate(at, order);
      const double scale = want.cwiseAbs().maxCoeff();
      EXPECT_LT((x - want).cwiseAbs().maxCoeff(), 1e-8 * scale) << n << " order " << order;
    }
  }
}

TEST(JaClosedForm, BadProblemsNameTheField) {
  PolynomialTemplate r0;
  r0.coefficients = Eigen::MatrixXd::Zero(7, 2);
  const EndState s{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2)};
  EXPECT_THROW(ja_closed_form(r0, 1.0, 5.0, s, s), OptionError);
  r0.coefficients = Eigen::MatrixXd::Zero(6, 2);
  try {
    ja_closed_form(r0, 1.0, -1.0, s, s);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "lambda = -1: must be > 0");
  }
  EndState missing = s;
  missing.velocity.resize(0);
  try {
    ja_closed_form(r0, 1.0, 5.0, s, missing);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "end.velocity has 0 entries: the closed form needs all 2");
  }
  r0.coefficients = Eigen::MatrixXd::Zero(6, 3);
  const EndState s3{Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(3)};
  EXPECT_THROW(ja_affine_orbits(r0, 1.0, 5.0, s3, s3), OptionError);
}

}  // namespace
}  // namespace motionkit
