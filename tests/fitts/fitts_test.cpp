#include "motionkit/fitts/fitts.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <map>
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

FittsOptions nominal_on_trials() {
  FittsOptions o;
  o.id = "nominal";
  o.fit_on = "trials";
  return o;
}

TEST(Fitts, SquareRootLawIsRecoveredAndBestExplains) {
  for (uint64_t subject = 1; subject <= 3; ++subject) {
    const FittsResult r = fitts_statistics(block(0.2, 0.1, 0.03, subject), nominal_on_trials());
    const LinearFit& shannon = r.fits[0];
    const LinearFit& root = r.fits[2];
    ASSERT_EQ(root.model, "sqrt");
    EXPECT_EQ(root.group, "all");
    EXPECT_EQ(root.id, "nominal");
    EXPECT_EQ(root.on, "trials");
    EXPECT_NEAR(root.a, 0.2, 0.02);
    EXPECT_NEAR(root.b, 0.1, 0.01);
    EXPECT_GT(root.r2, shannon.r2);
    EXPECT_GT(root.r2, r.fits[1].r2);
    EXPECT_EQ(root.n, 48);
    EXPECT_EQ(r.conditions.size(), 12u);
    EXPECT_GT(r.throughput, 0);
    // On the condition means: one point per condition, the same law.
    FittsOptions means = nominal_on_trials();
    means.fit_on = "means";
    const LinearFit on_means = fitts_statistics(block(0.2, 0.1, 0.03, subject), means).fits[2];
    EXPECT_EQ(on_means.n, 12);
    EXPECT_NEAR(on_means.b, 0.1, 0.01);
  }
}

TEST(Fitts, TableOneRulesHoldForTheSquareRootLawInItsUnits) {
  // With MT = sqrt(A/W) exactly (a = 0, b = 1), A3 = 720 sqrt(W⁵/A), A2/MT = (120/7) W²,
  // D3 = 3600 W³/A and A3/A2 = 42 W/A (formulas.md §4).
  const FittsResult r = fitts_statistics(block(0.0, 1.0, 0.0, 7), nominal_on_trials());
  for (size_t i = 3; i < 7; ++i) {
    EXPECT_NEAR(r.fits[i].b / r.fits[i].theory, 1.0, 0.02) << r.fits[i].model;
    EXPECT_GT(r.fits[i].r2, 0.99) << r.fits[i].model;  // the amplitudes scatter by 2%
  }
}

FittsMovement movement(const std::string& trial, double MT, double A, double W, const std::string& condition) {
  FittsMovement m;
  m.trial = trial;
  m.MT = MT;
  m.A = A;
  m.W = W;
  m.condition = condition;
  return m;
}

TEST(Fitts, WithoutEndpointsTheEffectiveWidthIs4133TimesTheAmplitudeSpread) {
  std::vector<FittsMovement> m;
  for (int i = 0; i < 5; ++i) m.push_back(movement("t" + std::to_string(i), 0.5, 0.1 + 0.01 * (i - 2), 0.02, "c"));
  const FittsResult r = fitts_statistics(m);
  ASSERT_EQ(r.conditions.size(), 1u);
  EXPECT_EQ(r.conditions[0].endpoint, "amplitude");
  EXPECT_NEAR(r.conditions[0].We, 4.133 * std::sqrt(0.00025), 1e-12);
  EXPECT_NEAR(r.conditions[0].IDe, std::log2(0.1 / r.conditions[0].We + 1), 1e-12);
  EXPECT_NEAR(r.throughput, r.conditions[0].IDe / 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(r.conditions[0].error_rate));  // no hit known, no endpoint to judge it
}

// A 2-D reciprocal condition: start and target swap every trial, so the task axis reverses; the
// endpoints' deviations along it are `along`, across it `across`.
std::vector<FittsMovement> reciprocal(const std::vector<double>& along, const std::vector<double>& across, double W) {
  std::vector<FittsMovement> out;
  const double A = 0.3;
  for (size_t i = 0; i < along.size(); ++i) {
    const double sign = i % 2 == 0 ? 1.0 : -1.0;
    FittsMovement m = movement("t" + std::to_string(i), 0.6 + 0.01 * static_cast<double>(i), 0.0, W, "A0.3");
    m.A = std::numeric_limits<double>::quiet_NaN();
    // The axis at 30° to x: u = (cos 30°, sin 30°), its normal (−sin 30°, cos 30°).
    const double c = std::cos(M_PI / 6), s = std::sin(M_PI / 6);
    const std::vector<double> a = {0.1, 0.2}, b = {0.1 + A * c, 0.2 + A * s};
    m.start = sign > 0 ? a : b;
    m.target = sign > 0 ? b : a;
    m.end = {m.target[0] + sign * (along[i] * c - across[i] * s), m.target[1] + sign * (along[i] * s + across[i] * c)};
    out.push_back(m);
  }
  return out;
}

double sample_sd(const std::vector<double>& v) {
  double m = 0, ss = 0;
  for (double x : v) m += x / static_cast<double>(v.size());
  for (double x : v) ss += (x - m) * (x - m);
  return std::sqrt(ss / static_cast<double>(v.size() - 1));
}

TEST(Fitts, EffectiveMeasuresProjectTheEndpointsOnTheTaskAxis) {
  const std::vector<double> along = {0.004, -0.006, 0.001, 0.009, -0.002, 0.0, 0.012, -0.011};
  const std::vector<double> across = {0.02, -0.01, 0.03, 0.0, -0.02, 0.01, 0.005, -0.03};
  const double W = 0.02;
  const FittsResult r = fitts_statistics(reciprocal(along, across, W));
  ASSERT_EQ(r.conditions.size(), 1u);
  const FittsCondition& c = r.conditions[0];
  double mean_along = 0, mt = 0;
  for (size_t i = 0; i < along.size(); ++i) {
    mean_along += along[i] / 8;
    mt += (0.6 + 0.01 * static_cast<double>(i)) / 8;
  }
  EXPECT_EQ(c.endpoint, "selection");
  EXPECT_NEAR(c.A, 0.3, 1e-12);  // |target − start|
  EXPECT_NEAR(c.Ae, 0.3 + mean_along, 1e-12);
  EXPECT_NEAR(c.We, 4.133 * sample_sd(along), 1e-12);  // the spread across the axis does not count
  EXPECT_NEAR(c.IDe, std::log2(c.Ae / c.We + 1), 1e-12);
  EXPECT_NEAR(c.MT, mt, 1e-12);
  EXPECT_NEAR(c.throughput, c.IDe / mt, 1e-12);
  // Hits judged on the axis (|dx| ≤ W/2 = 0.01): the 0.012 and −0.011 deviations are misses,
  // which stay in We (ISO 9241-9).
  EXPECT_EQ(c.misses, 2);
  EXPECT_NEAR(c.error_rate, 0.25, 1e-12);
  // Bivariate: the deviations' spread around their centroid, along and across the axis.
  FittsOptions o;
  o.deviation = "bivariate";
  const FittsCondition b = fitts_statistics(reciprocal(along, across, W), o).conditions[0];
  const double s_along = sample_sd(along), s_across = sample_sd(across);
  EXPECT_NEAR(b.We, 4.133 * std::sqrt(s_along * s_along + s_across * s_across), 1e-12);
  EXPECT_NEAR(b.Ae, c.Ae, 1e-12);
}

TEST(Fitts, GivenMissesAreCountedAndStayInTheEffectiveWidth) {
  std::vector<double> along = {0.0, 0.001, -0.001, 0.03, 0.002, -0.002};
  auto m = reciprocal(along, std::vector<double>(6, 0.0), 0.02);
  for (auto& x : m) x.hit = 1;
  m[3].hit = 0;  // the click 3 cm off the centre missed
  m[1].hit = 0;  // a miss recorded by the task though the endpoint is near the centre
  const FittsCondition c = fitts_statistics(m).conditions[0];
  EXPECT_EQ(c.misses, 2);
  EXPECT_NEAR(c.error_rate, 2.0 / 6, 1e-12);
  EXPECT_NEAR(c.We, 4.133 * sample_sd(along), 1e-12);
  // Left out of the measures on request, still counted.
  FittsOptions o;
  o.misses = "exclude";
  const FittsCondition hits = fitts_statistics(m, o).conditions[0];
  EXPECT_EQ(hits.n, 4);
  EXPECT_EQ(hits.misses, 2);
  EXPECT_NEAR(hits.error_rate, 2.0 / 6, 1e-12);
  EXPECT_NEAR(hits.We, 4.133 * sample_sd({0.0, -0.001, 0.002, -0.002}), 1e-12);
  EXPECT_NEAR(hits.MT, (0.6 + 0.62 + 0.64 + 0.65) / 4, 1e-12);
}

TEST(Fitts, GroupsAreFittedApartAndPooled) {
  // Two instructions: "fast" with MT = 0.1 + 0.2 ID, "slow" with MT = 0.3 + 0.3 ID (nominal ID).
  std::vector<FittsMovement> m;
  for (const std::string group : {"fast", "slow"}) {
    for (double A : {0.1, 0.2, 0.4}) {
      for (double W : {0.01, 0.02}) {
        for (int r = 0; r < 3; ++r) {
          const double id = std::log2(A / W + 1);
          FittsMovement x = movement(group + std::to_string(m.size()), group == "fast" ? 0.1 + 0.2 * id : 0.3 + 0.3 * id,
                                     A * (1 + 0.01 * (r - 1)), W, "A" + std::to_string(A) + "_W" + std::to_string(W));
          x.A_nominal = A;
          x.group = group;
          m.push_back(x);
        }
      }
    }
  }
  FittsOptions o;
  o.id = "nominal";
  const FittsResult r = fitts_statistics(m, o);
  EXPECT_EQ(r.conditions.size(), 12u);
  std::map<std::string, LinearFit> shannon;
  for (const auto& f : r.fits) {
    if (f.model == "shannon") shannon[f.group] = f;
  }
  ASSERT_EQ(shannon.size(), 3u);
  EXPECT_NEAR(shannon["fast"].a, 0.1, 1e-12);
  EXPECT_NEAR(shannon["fast"].b, 0.2, 1e-12);
  EXPECT_NEAR(shannon["slow"].a, 0.3, 1e-12);
  EXPECT_NEAR(shannon["slow"].b, 0.3, 1e-12);
  EXPECT_EQ(shannon["fast"].n, 6);
  EXPECT_EQ(shannon["all"].n, 12);
  EXPECT_NEAR(shannon["all"].b, 0.25, 1e-12);  // the two lines pooled over the same IDs
  EXPECT_NEAR(shannon["fast"].r2, 1.0, 1e-12);
  EXPECT_LT(shannon["all"].r2, 0.99);
}

TEST(Fitts, EffectiveIdNeedsAnEffectiveWidth) {
  std::vector<FittsMovement> m;
  for (int i = 0; i < 4; ++i) {
    FittsMovement x = movement("t" + std::to_string(i), 0.5, 0.0, 0.02, "c" + std::to_string(i));
    x.A = std::numeric_limits<double>::quiet_NaN();
    x.A_nominal = 0.1 * (i + 1);
    m.push_back(x);
  }
  try {
    fitts_statistics(m);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pass --id nominal"), std::string::npos) << e.what();
  }
  FittsOptions o;
  o.id = "nominal";
  EXPECT_EQ(fitts_statistics(m, o).fits[0].n, 4);
}

TEST(Fitts, OptionsNameTheFieldAndTheRule) {
  FittsOptions o;
  o.id = "iso";
  EXPECT_THROW(o.validate(), OptionError);
  try {
    o.validate();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "id = 'iso': must be nominal or effective");
  }
  o = FittsOptions{};
  o.fit_on = "all";
  EXPECT_THROW(o.validate(), OptionError);
  o = FittsOptions{};
  o.deviation = "2d";
  EXPECT_THROW(o.validate(), OptionError);
  o = FittsOptions{};
  o.misses = "drop";
  EXPECT_THROW(o.validate(), OptionError);
}

TEST(Fitts, BadMovementsNameTheTrial) {
  std::vector<FittsMovement> m(3, movement("S1/t7", 0.5, 0.1, 0.0, "c"));
  try {
    fitts_statistics(m);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "trial S1/t7: target_width = 0: must be > 0");
  }
}

}  // namespace
}  // namespace motionkit
