#include "motionkit/fitting/macc_fit.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

struct Case {
  GeneratedTrial g;
  Kinematics k;
  Movement m;
};

Case make_case(const std::string& kind, double u_norm, double noise_sd, uint64_t seed) {
  GenerateOptions o;
  o.kind = kind;
  o.jerk_limit = u_norm;
  o.noise_sd = noise_sd;
  o.seed = seed;
  o.dims = 2;
  Case c{generate(o).front(), {}, {}};
  if (noise_sd > 0) {
    c.k = test::movement_kinematics(c.g.trial);
  } else {
    c.k.t = c.g.trial.t;
    for (size_t i = 0; i < 6; ++i) c.k.value[i] = c.g.truth[i];
  }
  const auto found = segment(c.k, SegmentOptions{}).movements;
  EXPECT_EQ(found.size(), 1u);
  c.m = found.at(0);
  return c;
}

MaccFit fit(const Case& c, const MaccFitOptions& o = {}) {
  return fit_macc(c.k, c.g.trial.t, c.g.trial.positions, c.m, {c.k.t(0), c.k.t(c.k.t.size() - 1)}, o);
}

TEST(MaccFit, RecoversTheJerkLimitOfExactProfiles) {
  for (double u : {28.0, 40.0, 60.0}) {
    const Case c = make_case("macc", u, 0.0, 1);
    const MaccFit f = fit(c);
    EXPECT_TRUE(f.summary.converged) << f.summary.message;
    EXPECT_NEAR(f.u_norm, u, 1e-4 * u);
    EXPECT_NEAR(f.T, std::get<double>(c.g.parameters.at("T")), 1e-6);
    EXPECT_NEAR(f.t0, std::get<double>(c.g.parameters.at("t0")), 1e-6);
    EXPECT_NEAR(f.vmax_pred, std::get<double>(c.g.parameters.at("vmax")), 1e-6);
    EXPECT_NEAR(f.c0, std::get<double>(c.g.parameters.at("c0")), 1e-4 * std::abs(f.c0));
    EXPECT_EQ(f.better_model, "macc");
    EXPECT_EQ(f.outlier, u < 27 || u > 65);
    EXPECT_TRUE(f.valid) << f.reason;
    EXPECT_GE(f.u_norm_se, 0.0);
    EXPECT_LT(f.u_norm_se, 1e-3 * u);
  }
}

TEST(MaccFit, StandardErrorsDescribeTheErrors) {
  // Noisy MACC reaches (0.3 mm, 200 Hz): (fitted − true u_norm) / u_norm_se is about a unit
  // normal when the standard error comes from the information in the positions.
  double sum = 0;
  int n = 0;
  for (uint64_t seed = 30; seed < 54; ++seed) {
    const double u = 34 + static_cast<double>(seed - 30);
    const MaccFit f = fit(make_case("macc", u, 0.0003, seed));
    if (!f.valid) continue;
    ASSERT_TRUE(std::isfinite(f.u_norm_se) && f.u_norm_se > 0) << "seed " << seed;
    const double z = (f.u_norm - u) / f.u_norm_se;
    EXPECT_LT(std::abs(z), 4.0) << "seed " << seed << ": u_norm " << f.u_norm << " ± " << f.u_norm_se << ", true " << u;
    EXPECT_TRUE(std::isfinite(f.t0_se) && std::isfinite(f.T_se));
    sum += z * z;
    ++n;
  }
  ASSERT_GE(n, 20);
  const double rms = std::sqrt(sum / n);
  EXPECT_GT(rms, 0.5);
  EXPECT_LT(rms, 1.6);
}

TEST(MaccFit, UnboundedJerkIsAtTheBoundAndNotValid) {
  // The minimum-acceleration reach x = L (3τ² − 2τ³) is MACC's u → ∞ limit: the fit ends at
  // u_norm's upper bound, is not valid, and no model is declared better.
  const double L = 0.15, T = 0.6, t0 = 0.3;
  Kinematics k;
  k.t = Eigen::VectorXd::LinSpaced(241, 0.0, 1.2);
  for (auto& v : k.value) v = Eigen::MatrixXd::Zero(k.t.size(), 2);
  for (Eigen::Index i = 0; i < k.t.size(); ++i) {
    const double tau = std::clamp((k.t(i) - t0) / T, 0.0, 1.0);
    const bool in = tau > 0 && tau < 1;
    k.value[0](i, 0) = L * (3 * tau * tau - 2 * tau * tau * tau);
    k.value[1](i, 0) = in ? L / T * (6 * tau - 6 * tau * tau) : 0.0;
    k.value[2](i, 0) = in ? L / (T * T) * (6 - 12 * tau) : 0.0;
  }
  const auto found = segment(k, SegmentOptions{}).movements;
  ASSERT_EQ(found.size(), 1u);
  const MaccFit f = fit_macc(k, k.t, k.value[0], found[0], {k.t(0), k.t(k.t.size() - 1)}, MaccFitOptions{});
  EXPECT_FALSE(f.valid);
  EXPECT_NE(f.reason.find("u_norm"), std::string::npos) << f.reason;
  EXPECT_EQ(f.better_model, "none");
}

TEST(MaccFit, SpeedProfileFitOnExactData) {
  const Case c = make_case("macc", 45.0, 0.0, 2);
  MaccFitOptions o;
  o.data = "speed";
  // With T = 2 (t_peak − onset) from the sampled onset rule and peak (paper 001 §4.2), u
  // absorbs their sampling error: within 10% at 200 Hz.
  const MaccFit fixed = fit(c, o);
  EXPECT_TRUE(fixed.summary.converged) << fixed.summary.message;
  EXPECT_NEAR(fixed.u_norm, 45.0, 0.1 * 45);
  o.fit_timing = true;
  const MaccFit timed = fit(c, o);
  EXPECT_NEAR(timed.u_norm, 45.0, 1e-3 * 45);
  EXPECT_NEAR(timed.T, std::get<double>(c.g.parameters.at("T")), 1e-5);
}

TEST(MaccFit, NoisyJerkLimitsWithinFivePercentOnMedian) {
  std::vector<double> errors;
  for (uint64_t seed = 10; seed < 22; ++seed) {
    const double u = 34 + 2 * static_cast<double>(seed - 10);
    const MaccFit f = fit(make_case("macc", u, 0.0003, seed));
    ASSERT_TRUE(std::isfinite(f.u_norm)) << f.summary.message;
    EXPECT_GT(f.u_norm, 24.0);  // feasible by construction
    errors.push_back(std::abs(f.u_norm / u - 1));
    EXPECT_EQ(f.better_model, "macc") << "seed " << seed;
  }
  std::sort(errors.begin(), errors.end());
  EXPECT_LT(errors[errors.size() / 2], 0.05);
  EXPECT_LT(errors.back(), 0.15);
}

TEST(MaccFit, MinimumJerkReachesPreferTheMinimumJerkModel) {
  int right = 0;
  for (uint64_t seed = 1; seed <= 10; ++seed) right += fit(make_case("reach", 40, 0.0003, seed)).better_model == "mjc";
  EXPECT_GE(right, 9);
}

TEST(MaccFit, TableColumns) {
  const Table t = macc_table({fit(make_case("macc", 40.0, 0.0, 3))});
  for (const char* c : {"index", "L", "T", "u_max", "u_norm", "t1", "t2", "c0", "vmax_pred", "vmax_meas", "vel_mse_macc",
                        "vel_mse_mjc", "outlier", "better_model", "r2", "u_norm_se", "t0_se", "T_se", "valid",
                        "reason"}) {
    EXPECT_TRUE(t.has(c)) << c;
  }
  EXPECT_EQ(t.strings("better_model")[0], "macc");
}

TEST(MaccFit, OptionErrorsNameTheField) {
  MaccFitOptions o;
  o.data = "velocity";
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "macc-data = 'velocity': must be position or speed");
  }
}

}  // namespace
}  // namespace motionkit
