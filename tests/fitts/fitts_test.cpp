#include "motionkit/fitts/fitts.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

TEST(Fitts, LinearFitOfAnExactLineAndItsStandardErrors) {
  const LinearFit exact = linear_fit({1, 2, 3, 4}, {0.5, 0.7, 0.9, 1.1});
  EXPECT_NEAR(exact.a, 0.3, 1e-12);
  EXPECT_NEAR(exact.b, 0.2, 1e-12);
  EXPECT_NEAR(exact.r2, 1.0, 1e-12);
  EXPECT_NEAR(exact.b_se, 0.0, 1e-7);
  // y = 1, 3, 2 at x = 0, 1, 2: b = 0.5, a = 1.5, RSS = 1.5, s² = 1.5, SE(b) = sqrt(1.5 / 2).
  const LinearFit f = linear_fit({0, 1, 2}, {1, 3, 2});
  EXPECT_NEAR(f.b, 0.5, 1e-12);
  EXPECT_NEAR(f.a, 1.5, 1e-12);
  EXPECT_NEAR(f.b_se, std::sqrt(0.75), 1e-12);
  EXPECT_NEAR(f.a_se, std::sqrt(1.5 * (1.0 / 3 + 1.0 / 2)), 1e-12);
  EXPECT_NEAR(f.r2, 0.25, 1e-12);
  EXPECT_TRUE(std::isnan(linear_fit({1, 2}, {1, 2}).b));
}

std::vector<FittsMovement> block(double a, double b, double noise, uint64_t seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::normal_distribution<double> n01(0, 1);
  std::vector<FittsMovement> out;
  for (double A : {0.08, 0.16, 0.32}) {
    for (double W : {0.005, 0.01, 0.02, 0.04}) {
      for (int r = 0; r < 4; ++r) {
        FittsMovement m;
        m.trial = "t" + std::to_string(out.size());
        m.W = W;
        m.A = A * (1 + 0.02 * n01(rng));
        m.MT = (a + b * std::sqrt(A / W)) * (1 + noise * n01(rng));
        m.condition = "A" + std::to_string(A) + "W" + std::to_string(W);
        // A rest-to-rest minimum-jerk movement of this A and MT (formulas.md §2, §3).
        m.A2 = 120.0 / 7 * m.A * m.A / std::pow(m.MT, 3);
        m.A3 = 720 * m.A * m.A / std::pow(m.MT, 5);
        m.D3 = 3600 * m.A * m.A / std::pow(m.MT, 6);
        out.push_back(m);
      }
    }
  }
  return out;
}

TEST(Fitts, SquareRootLawIsRecoveredAndBestExplains) {
  for (uint64_t subject = 1; subject <= 3; ++subject) {
    const FittsResult r = fitts_statistics(block(0.2, 0.1, 0.03, subject));
    const LinearFit& shannon = r.fits[0];
    const LinearFit& root = r.fits[2];
    ASSERT_EQ(root.model, "sqrt");
    EXPECT_NEAR(root.a, 0.2, 0.02);
    EXPECT_NEAR(root.b, 0.1, 0.01);
    EXPECT_GT(root.r2, shannon.r2);
    EXPECT_GT(root.r2, r.fits[1].r2);
    EXPECT_EQ(root.n, 48);
    EXPECT_EQ(r.conditions.size(), 12u);
    EXPECT_GT(r.throughput, 0);
  }
}

TEST(Fitts, TableOneRulesHoldForTheSquareRootLawInItsUnits) {
  // With MT = sqrt(A/W) exactly (a = 0, b = 1), A3 = 720 sqrt(W⁵/A), A2/MT = (120/7) W²,
  // D3 = 3600 W³/A and A3/A2 = 42 W/A (formulas.md §4).
  const FittsResult r = fitts_statistics(block(0.0, 1.0, 0.0, 7));
  for (size_t i = 3; i < 7; ++i) {
    EXPECT_NEAR(r.fits[i].b / r.fits[i].theory, 1.0, 0.02) << r.fits[i].model;
    EXPECT_GT(r.fits[i].r2, 0.99) << r.fits[i].model;  // the amplitudes scatter by 2%
  }
}

TEST(Fitts, EffectiveWidthIs4133TimesTheSpread) {
  std::vector<FittsMovement> m;
  for (int i = 0; i < 5; ++i) m.push_back({"t" + std::to_string(i), 0.5, 0.1 + 0.01 * (i - 2), 0.02, "c"});
  const FittsResult r = fitts_statistics(m);
  ASSERT_EQ(r.conditions.size(), 1u);
  EXPECT_NEAR(r.conditions[0].We, 4.133 * std::sqrt(0.00025), 1e-12);
  EXPECT_NEAR(r.conditions[0].IDe, std::log2(0.1 / r.conditions[0].We + 1), 1e-12);
  EXPECT_NEAR(r.throughput, r.conditions[0].IDe / 0.5, 1e-12);
}

TEST(Fitts, BadMovementsNameTheTrial) {
  std::vector<FittsMovement> m(3, FittsMovement{"S1/t7", 0.5, 0.1, 0.0, "c"});
  try {
    fitts_statistics(m);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "trial S1/t7: target_width = 0: must be > 0");
  }
}

}  // namespace
}  // namespace motionkit
