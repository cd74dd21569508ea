#include "motionkit/datasets/synthetic.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "motionkit/core/error.hpp"
#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

GenerateOptions options_for(const std::string& kind) {
  GenerateOptions o;
  o.kind = kind;
  o.seed = 17;
  o.trials = 2;
  o.subjects = 2;
  return o;
}

// Central differences of truth[k] match truth[k + 1] away from the breakpoints, where the
// higher derivatives of piecewise models jump.
void expect_consistent_derivatives(const GeneratedTrial& g, int max_order) {
  const Eigen::VectorXd& t = g.trial.t;
  const double h = t(1) - t(0);
  for (int k = 0; k < max_order; ++k) {
    const Eigen::MatrixXd& f = g.truth[static_cast<size_t>(k)];
    const Eigen::MatrixXd& df = g.truth[static_cast<size_t>(k + 1)];
    const double scale = df.cwiseAbs().maxCoeff() + 1e-12;
    for (Eigen::Index i = 1; i + 1 < t.size(); ++i) {
      bool near_breakpoint = false;
      for (double b : g.breakpoints) near_breakpoint |= std::abs(t(i) - b) < 2.5 * h;
      if (near_breakpoint) continue;
      const Eigen::RowVectorXd fd = (f.row(i + 1) - f.row(i - 1)) / (2 * h);
      ASSERT_LT((fd - df.row(i)).cwiseAbs().maxCoeff(), 5e-3 * scale)
          << std::get<std::string>(g.parameters.at("kind")) << " order " << k + 1 << " at t = " << t(i);
    }
  }
}

TEST(Synthetic, EveryKindHasConsistentExactDerivatives) {
  for (const char* kind : {"reach", "via", "sines", "recording", "fitts"}) {
    GenerateOptions o = options_for(kind);
    o.rate_hz = 500;
    for (const auto& g : generate(o)) {
      SCOPED_TRACE(kind);
      EXPECT_NO_THROW(g.trial.validate());
      expect_consistent_derivatives(g, 5);
    }
  }
  GenerateOptions macc = options_for("macc");
  macc.rate_hz = 500;
  for (const auto& g : generate(macc)) expect_consistent_derivatives(g, 3);  // jerk is piecewise constant
}

TEST(Synthetic, SameSeedSameData) {
  GenerateOptions o = options_for("recording");
  o.noise_sd = 0.001;
  const auto a = generate(o), b = generate(o);
  ASSERT_EQ(a.size(), b.size());
  for (size_t i = 0; i < a.size(); ++i) EXPECT_EQ(a[i].trial.positions, b[i].trial.positions);
  o.seed = 18;
  const Eigen::MatrixXd other = generate(o)[0].trial.positions;
  const bool same = other.rows() == a[0].trial.positions.rows() && other == a[0].trial.positions;
  EXPECT_FALSE(same);
}

TEST(Synthetic, NoiseHasTheRequestedSd) {
  GenerateOptions o = options_for("sines");
  o.noise_sd = 0.002;
  o.duration = 20;
  const auto g = generate(o).front();
  const Eigen::ArrayXXd noise = (g.trial.positions - g.truth[0]).array();
  const double sd = std::sqrt((noise - noise.mean()).square().mean());
  EXPECT_NEAR(sd, 0.002, 0.0001);
}

TEST(Synthetic, MaccTrialReachesItsPeakSpeed) {
  GenerateOptions o = options_for("macc");
  o.jerk_limit = 40;
  for (const auto& g : generate(o)) {
    const double peak = g.truth[1].rowwise().norm().maxCoeff();
    EXPECT_NEAR(peak, std::get<double>(g.parameters.at("vmax")), 2e-3 * peak);
    EXPECT_NEAR(std::get<double>(g.parameters.at("u_max")) * std::pow(std::get<double>(g.parameters.at("T")), 3) /
                    std::get<double>(g.parameters.at("L")),
                40.0, 1e-9);
  }
}

TEST(Synthetic, FittsBlocksFollowTheLawAndFillTheSheet) {
  GenerateOptions o = options_for("fitts");
  o.trials = 4;
  o.law = "shannon";
  const auto trials = generate(o);
  ASSERT_EQ(trials.size(), 2u * 2u * 3u * 4u);
  for (const auto& g : trials) {
    const double A = std::get<double>(g.sheet.at("amplitude")), W = std::get<double>(g.sheet.at("target_width"));
    // The law at the reach's own distance (the endpoints scatter around the targets), and at A.
    const double L = std::get<double>(g.parameters.at("distance"));
    EXPECT_NEAR(std::get<double>(g.parameters.at("T")), 0.2 + 0.15 * std::log2(L / W + 1), 1e-12);
    EXPECT_NEAR(std::get<double>(g.parameters.at("MT_law")), 0.2 + 0.15 * std::log2(A / W + 1), 1e-12);
    EXPECT_NEAR(L, A, A / 2);
    ASSERT_EQ(g.movements.size(), 1u);
  }
}

TEST(Synthetic, RecordingRestsBetweenMovements) {
  GenerateOptions o = options_for("recording");
  o.movements = 5;
  const auto g = generate(o).front();
  ASSERT_EQ(g.movements.size(), 5u);
  const Eigen::VectorXd speed = g.truth[1].rowwise().norm();
  for (Eigen::Index i = 0; i < g.trial.t.size(); ++i) {
    bool moving = false;
    for (const auto& m : g.movements) moving |= g.trial.t(i) > m.onset_t && g.trial.t(i) < m.offset_t;
    if (!moving) EXPECT_EQ(speed(i), 0.0) << "t = " << g.trial.t(i);
  }
}

TEST(Synthetic, OptionsNameTheBrokenField) {
  auto message = [](GenerateOptions o) {
    try {
      o.validate();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  GenerateOptions o;
  o.kind = "spiral";
  EXPECT_NE(message(o).find("kind = 'spiral'"), std::string::npos);
  o = {};
  o.jerk_limit = 20;
  EXPECT_NE(message(o).find("jerk-limit = 20: must be ≥ 24"), std::string::npos);
  o = {};
  o.rate_hz = -5;
  EXPECT_NE(message(o).find("rate = -5: must be > 0"), std::string::npos);
  o = {};
  o.dims = 4;
  EXPECT_NE(message(o).find("dims = 4"), std::string::npos);
}

TEST(Synthetic, TruthFileRoundTrip) {
  test::TempDir dir;
  GenerateOptions o = options_for("reach");
  const auto trials = generate(o);
  const auto path = dir / "reach.truth.h5";
  write_truth(path, trials, "motionkit generate reach", "{}");
  const ReadResult back = read_results(path, {});
  ASSERT_EQ(back.trials.size(), trials.size());
  EXPECT_EQ(back.trials[0].positions, trials[0].trial.positions);
  const ResultsContents contents = inspect_results(path);
  EXPECT_EQ(contents.format, "motionkit-truth");
  EXPECT_EQ(contents.trials[0].stages, std::vector<std::string>{"truth"});
}

}  // namespace
}  // namespace motionkit
