#include "motionkit/models/macc.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

double at(const MaccProfile& p, double t, int order) {
  Eigen::VectorXd v(1);
  v << t;
  return evaluate(p, v, order)(0);
}

TEST(Macc, FormulaSheetTestVector) {
  // formulas.md §5: L = 0.1, T = 0.4, u = 40 L/T³ = 62.5 → V_max = 0.459431, t1 = 0.07351, c0 = −36.32.
  const MaccProfile p = macc_profile(0.1, 0.4, 62.5);
  EXPECT_NEAR(macc_peak_speed(p), 0.459431, 5e-7);
  EXPECT_NEAR(p.t1, 0.07351, 5e-6);
  EXPECT_NEAR(p.t2, 0.4 - p.t1, 1e-15);
  EXPECT_NEAR(p.c0, -36.32, 5e-3);
  EXPECT_NEAR(at(p, 0.2, 1), macc_peak_speed(p), 1e-12);
}

TEST(Macc, ContinuousStateAndRestToRestEnds) {
  for (double u_norm : {24.5, 32.0, 40.0, 65.0, 500.0}) {
    const double L = 0.15, T = 0.6;
    const MaccProfile p = macc_profile(L, T, u_norm * L / std::pow(T, 3));
    for (double s : {p.t1, p.t2}) {
      for (int order = 0; order <= 2; ++order) {
        EXPECT_NEAR(at(p, s - 1e-10, order), at(p, s + 1e-10, order), 1e-7) << "u_norm " << u_norm << " order " << order;
      }
    }
    EXPECT_NEAR(at(p, T - 1e-12, 0), L, 1e-10);
    EXPECT_NEAR(at(p, T - 1e-12, 1), 0.0, 1e-9);
    EXPECT_NEAR(at(p, T - 1e-12, 2), 0.0, 1e-6);
    EXPECT_NEAR(at(p, 1e-12, 2), 0.0, 1e-6);
    EXPECT_DOUBLE_EQ(at(p, 0.5 * (p.t1 + p.t2), 3), p.c0);
  }
}

TEST(Macc, MiddleSegmentEqualsThePrintedLemma2Cubic) {
  // Lemma 2: x(t) = c0 t³/6 − c1 t²/2 + c2 t + c3 on [t1, t2] (formulas.md: correct as printed).
  const double L = 0.1, T = 0.4, u = 62.5, uT3 = u * T * T * T;
  const double root = std::sqrt(uT3 * (uT3 - 24 * L));
  const double c1 = -12 * u * L * T / (uT3 - 24 * L + root);
  const double c2 = ((12 * L - uT3) * std::sqrt(u * T) + u * T * T * std::sqrt(uT3 - 24 * L)) / (4 * std::sqrt(uT3 - 24 * L));
  const double c3 = ((6 * L - uT3) * std::sqrt(uT3 - 24 * L) + (uT3 - 18 * L) * std::sqrt(uT3)) / (12 * std::sqrt(uT3 - 24 * L));
  const MaccProfile p = macc_profile(L, T, u);
  for (double t = p.t1; t <= p.t2; t += 0.01) {
    EXPECT_NEAR(at(p, t, 0), p.c0 * t * t * t / 6 - c1 * t * t / 2 + c2 * t + c3, 1e-12) << t;
  }
}

TEST(Macc, SymmetricLimitsNeedAtLeast32) {
  // With u_m1 = u_m2 = u the smallest feasible u is 32 L/T³: there c0 = −u.
  const double L = 1, T = 1;
  EXPECT_NEAR(macc_profile(L, T, 32).c0, -32.0, 1e-10);
  EXPECT_TRUE(macc_lower_limit_feasible(macc_profile(L, T, 33), 33));
  EXPECT_FALSE(macc_lower_limit_feasible(macc_profile(L, T, 30), 30));
}

TEST(Macc, LargeJerkLimitTendsToMinimumAcceleration) {
  const MaccProfile p = macc_profile(1.0, 1.0, 1e9);
  for (double tau : {0.1, 0.3, 0.5, 0.8}) EXPECT_NEAR(at(p, tau, 0), 3 * tau * tau - 2 * tau * tau * tau, 1e-3);
}

TEST(Macc, InfeasibleLimitNamesTheBound) {
  try {
    macc_profile(0.1, 0.4, 30.0);
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_NE(std::string(e.what()).find("below 24 L/T³ = 37.5"), std::string::npos) << e.what();
  }
  EXPECT_THROW(macc_profile(0.0, 0.4, 100), OptionError);
  EXPECT_THROW(macc_profile(0.1, -1, 100), OptionError);
}

}  // namespace
}  // namespace motionkit
