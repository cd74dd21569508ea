#include "motionkit/fitting/submovements.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/models/macc.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/pipeline.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit {
namespace {

struct Recording {
  Eigen::VectorXd t;
  Eigen::MatrixXd x;   // observed positions, m
  Movement movement;   // onset and offset at 5% of the true peak speed
};

// Positions of the sum of `parts` sampled at `rate` from 0 to `stop` s, plus white noise of
// SD `noise` (m); the movement spans the parts' 5% speed crossings.
Recording record(const std::vector<MinimumJerkReach>& parts, double rate, double stop, double noise, unsigned seed) {
  Recording r;
  const auto n = static_cast<Eigen::Index>(std::floor(stop * rate)) + 1;
  r.t = Eigen::VectorXd::LinSpaced(n, 0, static_cast<double>(n - 1) / rate);
  const Eigen::Index d = parts.front().start.size();
  r.x = Eigen::MatrixXd::Zero(n, d);
  Eigen::MatrixXd v = Eigen::MatrixXd::Zero(n, d);
  for (const auto& p : parts) {
    r.x += evaluate(p, r.t, 0);
    v += evaluate(p, r.t, 1);
  }
  std::mt19937 rng(seed);
  std::normal_distribution<double> normal(0, 1);
  r.x = r.x.unaryExpr([&](double value) { return value + noise * normal(rng); });
  const Eigen::VectorXd speed = v.rowwise().norm();
  Eigen::Index peak = 0;
  speed.maxCoeff(&peak);
  Eigen::Index on = peak, off = peak;
  while (on > 0 && speed(on - 1) >= 0.05 * speed(peak)) --on;
  while (off < n - 1 && speed(off + 1) >= 0.05 * speed(peak)) ++off;
  r.movement.onset_t = r.t(on);
  r.movement.offset_t = r.t(off);
  r.movement.amplitude = (r.x.row(off) - r.x.row(on)).norm();
  for (Eigen::Index i = on; i < off; ++i) r.movement.path_length += (r.x.row(i + 1) - r.x.row(i)).norm();
  return r;
}

SubmovementFit fit(const Recording& r, double noise_sd, SubmovementOptions o = {}) {
  o.noise_sd = noise_sd;
  return fit_submovements(r.t, r.x, r.movement, {r.t(0), r.t(r.t.size() - 1)}, o, nullptr);
}

TEST(Submovements, NoiseFreeReachIsOneSubmovementWithItsParameters) {
  const MinimumJerkReach reach{Eigen::Vector2d(0.01, -0.02), Eigen::Vector2d(0.2, 0.1), 0.3, 0.6};
  const Recording r = record({reach}, 200, 1.2, 0.0, 1);
  // No noise SD given (estimated from the samples: zero, so the floor) and the smoother's
  // reported SD of an exact reach: both one submovement.
  for (const double noise_sd : {0.0, 1e-9}) {
    const SubmovementFit f = fit(r, noise_sd);
    ASSERT_EQ(f.parts.size(), 1u) << "stopped by " << f.stopped_by;
    EXPECT_NE(f.stopped_by, "max");
    EXPECT_NEAR(f.parts[0].t0, 0.3, 1e-6);
    EXPECT_NEAR(f.parts[0].T, 0.6, 1e-6);
    EXPECT_LT((f.parts[0].displacement - (reach.end - reach.start)).norm(), 1e-7);
    EXPECT_EQ(f.bic.size(), 2u);  // K = 2 was fitted and rejected
  }
  // The same with K up to 8 (the issue: K = 8 with --max-submovements 8).
  SubmovementOptions eight;
  eight.max_submovements = 8;
  EXPECT_EQ(fit(r, 0.0, eight).parts.size(), 1u);
}

TEST(Submovements, NoisyReachesAreOneSubmovement) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0, 1);
  int ones = 0, total = 0;
  for (const double rate : {200.0, 500.0}) {
    for (const double noise : {1e-4, 3e-4}) {
      for (int i = 0; i < 10; ++i) {
        const double L = 0.05 + 0.2 * unit(rng), T = 0.3 + 0.5 * unit(rng), angle = 2 * M_PI * unit(rng);
        const double t0 = 0.2 + unit(rng) / rate;  // onset anywhere between samples
        const MinimumJerkReach reach{Eigen::Vector2d(0, 0), L * Eigen::Vector2d(std::cos(angle), std::sin(angle)), t0, T};
        const Recording r = record({reach}, rate, t0 + T + 0.3, noise, static_cast<unsigned>(100 + total));
        const SubmovementFit f = fit(r, noise);
        ++total;
        ones += f.parts.size() == 1;
        EXPECT_EQ(f.parts.size(), 1u) << "rate " << rate << " noise " << noise << " L " << L << " T " << T;
        EXPECT_NEAR(f.noise_sd, noise, 1e-12);
        EXPECT_GT(f.reduced_chi2, 0.7);  // the given σ is the residual's scale
        EXPECT_LT(f.reduced_chi2, 1.3);
      }
    }
  }
  EXPECT_EQ(ones, total);
}

TEST(Submovements, TwoOverlappingSubmovementsAreRecovered) {
  // A primary reach of 12 cm and a correction of 5 cm (30% of the amplitude) starting 0.3 s
  // later, while the first still moves; 0.1 mm noise at 200 Hz.
  const MinimumJerkReach a{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.12, 0.0), 0.2, 0.5};
  const MinimumJerkReach b{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.04, 0.03), 0.5, 0.4};
  const Recording r = record({a, b}, 200, 1.2, 1e-4, 2);
  const SubmovementFit f = fit(r, 1e-4);
  ASSERT_EQ(f.parts.size(), 2u) << "stopped by " << f.stopped_by;
  EXPECT_NEAR(f.parts[0].t0, 0.2, 0.005);
  EXPECT_NEAR(f.parts[0].T, 0.5, 0.005);
  EXPECT_NEAR(f.parts[1].t0, 0.5, 0.005);
  EXPECT_NEAR(f.parts[1].T, 0.4, 0.005);
  EXPECT_LT((f.parts[0].displacement - Eigen::Vector2d(0.12, 0)).norm(), 0.001);
  EXPECT_LT((f.parts[1].displacement - Eigen::Vector2d(0.04, 0.03)).norm(), 0.001);
  EXPECT_LT(f.bic[1], f.bic[0]);
  EXPECT_EQ(f.bic.size(), 3u);  // K = 3 fitted and rejected
  const Table t = submovements_table({f}, 2);
  EXPECT_EQ(t.rows(), 2u);
  EXPECT_EQ(t.numbers("K")[0], 2);
  EXPECT_EQ(t.numbers("noise_sd")[1], 1e-4);
  EXPECT_EQ(t.strings("stopped_by")[0], f.stopped_by);
}

TEST(Submovements, TheCriterionUsesTheGivenNoiseNotTheResidual) {
  const MinimumJerkReach a{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.12, 0.0), 0.2, 0.5};
  const MinimumJerkReach b{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.04, 0.03), 0.5, 0.4};
  const Recording r = record({a, b}, 200, 1.2, 1e-4, 2);
  // Claimed 2 cm noise: the second submovement does not stand out of it.
  const SubmovementFit f = fit(r, 0.02);
  EXPECT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.stopped_by, "criterion");
}

TEST(Submovements, SmallerSubmovementsThanTheMinimumAreNotCounted) {
  // A correction of 4% of the path, clear of 0.01 mm noise.
  const MinimumJerkReach a{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0.0), 0.2, 0.5};
  const MinimumJerkReach b{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.0, 0.004), 0.45, 0.3};
  const Recording r = record({a, b}, 200, 1.1, 1e-5, 3);
  SubmovementFit f = fit(r, 1e-5);
  EXPECT_EQ(f.parts.size(), 1u);
  EXPECT_EQ(f.stopped_by, "size");
  SubmovementOptions o;
  o.min_fraction = 0.02;
  f = fit(r, 1e-5, o);
  ASSERT_EQ(f.parts.size(), 2u);
  EXPECT_NEAR(f.parts[1].t0, 0.45, 0.01);
}

TEST(Submovements, MovementsOfAnotherShapeGetOnlyAdmissibleDecompositions) {
  // MACC reaches (u_norm 30–50: not minimum jerk) under 0.05 mm noise: more submovements
  // lower the BIC, but every decomposition kept has submovements of ≥ 5% of the path, a total
  // travel ≤ 1.5 × the path, no parameter at a bound, and says why it stopped.
  for (const double u_norm : {30.0, 40.0, 50.0}) {
    const double L = 0.15, T = 0.7;
    const MaccProfile profile = macc_profile(L, T, u_norm * L / (T * T * T));
    Recording r = record({{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0), 0.3, 0.5}}, 200, 1.3, 0.0, 4);
    const Eigen::VectorXd along = evaluate(profile, (r.t.array() - 0.3).matrix(), 0);
    std::mt19937 rng(static_cast<unsigned>(u_norm));
    std::normal_distribution<double> noise(0, 5e-5);
    for (Eigen::Index i = 0; i < r.t.size(); ++i) r.x.row(i) = Eigen::RowVector2d(0.6, 0.8) * along(i) + Eigen::RowVector2d(noise(rng), noise(rng));
    r.movement.onset_t = 0.3 + 0.03;
    r.movement.offset_t = 0.3 + T - 0.03;
    r.movement.path_length = L;
    SubmovementOptions o;
    o.max_submovements = 8;
    const SubmovementFit f = fit(r, 5e-5, o);
    ASSERT_FALSE(f.parts.empty());
    EXPECT_NE(f.stopped_by, "");
    double travel = 0;
    for (const auto& p : f.parts) {
      travel += p.displacement.norm();
      if (f.parts.size() > 1) {
        EXPECT_GE(p.displacement.norm(), 0.05 * L) << "u_norm " << u_norm;
        EXPECT_GT(p.T, o.min_duration * (1 + 1e-6));
      }
    }
    EXPECT_LE(travel, 1.5 * L + 1e-12);
    EXPECT_GE(f.reduced_chi2, 0.5);
  }
}

TEST(Submovements, TheChoiceDoesNotDependOnThePositionUnitOrOrigin) {
  // Borderline and clear cases: one reach, and corrections of 30%, 8% and 5% of the amplitude
  // whose detection depends on the noise.
  std::vector<std::vector<MinimumJerkReach>> cases = {
      {{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.15, 0.05), 0.2, 0.6}},
      {{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0.0), 0.2, 0.5}, {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.03, 0.0), 0.35, 0.4}},
      {{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0.0), 0.2, 0.5}, {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.0, 0.008), 0.5, 0.3}},
      {{Eigen::Vector2d(0, 0), Eigen::Vector2d(0.1, 0.0), 0.2, 0.5}, {Eigen::Vector2d(0, 0), Eigen::Vector2d(0.005, 0.0), 0.4, 0.3}},
  };
  int seed = 10;
  for (const auto& parts : cases) {
    for (const double noise : {0.0, 1e-4, 3e-4}) {
      const Recording m = record(parts, 200, 1.2, noise, static_cast<unsigned>(++seed));
      Recording mm = m;
      mm.x = 1000 * m.x;
      mm.x.rowwise() += Eigen::RowVector2d(250, -40);
      mm.movement.amplitude *= 1000;
      mm.movement.path_length *= 1000;
      for (const double given : {0.0, noise}) {
        const SubmovementFit a = fit(m, given), b = fit(mm, 1000 * given);
        ASSERT_EQ(a.parts.size(), b.parts.size()) << "noise " << noise << " case " << seed;
        EXPECT_EQ(a.stopped_by, b.stopped_by);
        for (size_t k = 0; k < a.parts.size(); ++k) {
          EXPECT_NEAR(a.parts[k].t0, b.parts[k].t0, 1e-6);
          EXPECT_NEAR(a.parts[k].T, b.parts[k].T, 1e-6);
          EXPECT_LT((1000 * a.parts[k].displacement - b.parts[k].displacement).norm(), 1e-6 * 1000 * m.movement.path_length);
        }
        EXPECT_NEAR(a.bic[0], b.bic[0], 1e-6 * std::abs(a.bic[0]));
      }
    }
  }
}

TEST(Submovements, GeneratedSubmovementsAreOneMovementWithTheirTruth) {
  GenerateOptions o;
  o.kind = "submovements";
  o.trials = 6;
  o.noise_sd = 1e-4;
  o.duration = 0.3;
  o.duration_max = 0.8;
  o.amplitude = 0.05;
  o.amplitude_max = 0.25;
  for (const int K : {2, 3}) {
    o.submovements = K;
    for (const GeneratedTrial& g : generate(o)) {
      ASSERT_EQ(g.submovements.size(), static_cast<size_t>(K));
      Eigen::VectorXd sum = Eigen::VectorXd::Zero(2);
      for (size_t k = 0; k < g.submovements.size(); ++k) {
        sum += g.submovements[k].displacement;
        if (k > 0) {
          EXPECT_GE(g.submovements[k].t0 - g.submovements[k - 1].t0, 0.1 - 1e-12);
          EXPECT_LT(g.submovements[k].t0, g.submovements[k - 1].t0 + g.submovements[k - 1].T);  // overlapping
        }
      }
      for (const auto& p : g.submovements) EXPECT_GE(p.displacement.norm(), std::min(0.3, 0.8 / K) * sum.norm() - 1e-12);
      EXPECT_NEAR(sum.norm(), g.movements[0].amplitude, 1e-12);
      // The truth is the model: its end minus its start is the sum of the displacements.
      const Eigen::VectorXd moved = (g.truth[0].row(g.truth[0].rows() - 1) - g.truth[0].row(0)).transpose();
      EXPECT_LT((moved - sum).norm(), 1e-12);
      // Segmentation sees one movement.
      const CheckedRecording checked = check_recording(g.trial, QualityOptions{});
      const SmoothingOptions s = movement_smoothing();
      const SmoothingResult smoothed = smooth(checked.smoother_input(g.trial), s, checked.breaks);
      EXPECT_EQ(segment(smoothed.kinematics, SegmentOptions{}, checked.holds).movements.size(), 1u);
    }
  }
}

TEST(Submovements, OptionErrorsNameTheField) {
  auto message = [](SubmovementOptions o) {
    try {
      o.validate();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  SubmovementOptions o;
  o.max_submovements = 9;
  EXPECT_EQ(message(o), "max-submovements = 9: must be in [1, 8]");
  o = {};
  o.min_fraction = 1.5;
  EXPECT_EQ(message(o), "min-submovement-fraction = 1.5: must be in [0, 1)");
  o = {};
  o.noise_sd = -1;
  EXPECT_EQ(message(o), "submovement noise-sd = -1: must be ≥ 0 (0 = estimate)");
  GenerateOptions g;
  g.kind = "submovements";
  g.submovements = 0;
  EXPECT_THROW(g.validate(), OptionError);
}

}  // namespace
}  // namespace motionkit
