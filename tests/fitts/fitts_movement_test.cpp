#include "motionkit/fitts/fitts_movement.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

// A 1-D trial of 11 samples (0 … 1 s) with target_width 0.02 and a sheet's click time, and an
// analysis holding two movements — the second the larger — and a valid minimum-jerk fit of each.
struct AimedTrial {
  Trial trial;
  PipelineResult analysed;
  AimedTrial() {
    trial.subject = "S1";
    trial.id = "t1";
    trial.t = Eigen::VectorXd::LinSpaced(11, 0.0, 1.0);
    trial.positions = Eigen::MatrixXd::Zero(11, 1);
    trial.metadata = {{"target_width", 0.02}, {"amplitude", 0.3}, {"click_t", 0.9}, {"condition", std::string("c1")},
                      {"block", std::string("b2")}, {"hit", 1.0}};
    analysed.given.t = trial.t;
    analysed.given.value[0] = Eigen::VectorXd::LinSpaced(11, 0.0, 0.5);
    Movement small, large;
    small.index = 0, small.onset_t = 0.0, small.offset_t = 0.2, small.amplitude = 0.05;
    large.index = 1, large.onset_t = 0.3, large.offset_t = 0.8, large.amplitude = 0.25;
    analysed.movements = {small, large};
    for (const Movement& m : analysed.movements) {
      MinimumJerkFit f;
      f.index = m.index;
      f.t0 = m.onset_t - 0.01;
      f.T = m.duration() + 0.02;
      f.start = Eigen::VectorXd::Constant(1, 0.1 * m.index);
      f.end = Eigen::VectorXd::Constant(1, 0.1 * m.index + m.amplitude + 0.001);
      f.valid = true;
      analysed.fits.minjerk.push_back(f);
    }
  }
};

TEST(FittsMovement, TheLargestMovementWithEachMovementTime) {
  AimedTrial s;
  FittsMovementOptions o;
  auto m = fitts_movement(s.trial, s.analysed, o);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->trial, "S1/t1");
  EXPECT_DOUBLE_EQ(m->MT, 0.52);           // the fit's T of movement 1
  EXPECT_DOUBLE_EQ(m->A, 0.251);           // |end − start| of that fit
  EXPECT_DOUBLE_EQ(m->A_nominal, 0.3);
  EXPECT_DOUBLE_EQ(m->W, 0.02);
  EXPECT_EQ(m->condition, "c1");
  EXPECT_EQ(m->hit, 1);
  EXPECT_TRUE(m->target.empty() && m->endpoint.empty());
  o.mt = "threshold";
  EXPECT_DOUBLE_EQ(fitts_movement(s.trial, s.analysed, o)->MT, 0.5);  // offset − onset
  o.mt = "column:click_t";
  EXPECT_DOUBLE_EQ(fitts_movement(s.trial, s.analysed, o)->MT, 0.9 - 0.3);  // from the onset
  o.mt_from = "trial";
  EXPECT_DOUBLE_EQ(fitts_movement(s.trial, s.analysed, o)->MT, 0.9);
  o.by = {"block", "condition"};
  EXPECT_EQ(fitts_movement(s.trial, s.analysed, o)->group, "b2,c1");
}

TEST(FittsMovement, TaskSpaceFromTheMetadataOrTheFit) {
  AimedTrial s;
  s.trial.metadata["target_x"] = 0.35;
  auto m = fitts_movement(s.trial, s.analysed);
  ASSERT_TRUE(m);
  EXPECT_EQ(m->target, std::vector<double>{0.35});
  EXPECT_EQ(m->start, std::vector<double>{0.1});
  EXPECT_EQ(m->end, std::vector<double>{0.351});
  EXPECT_EQ(m->endpoint, "movement end");
  s.trial.metadata["end_x"] = 0.36;
  s.trial.metadata["start_x"] = 0.0;
  m = fitts_movement(s.trial, s.analysed);
  EXPECT_EQ(m->end, std::vector<double>{0.36});
  EXPECT_EQ(m->start, std::vector<double>{0.0});
  EXPECT_EQ(m->endpoint, "selection");
}

TEST(FittsMovement, WithoutAMovementOnlyWhenTheSheetGivesEverything) {
  AimedTrial s;
  s.analysed.movements.clear();
  s.analysed.fits.minjerk.clear();
  EXPECT_FALSE(fitts_movement(s.trial, s.analysed));
  FittsMovementOptions o;
  o.mt = "column:click_t";
  o.mt_from = "trial";
  EXPECT_FALSE(fitts_movement(s.trial, s.analysed, o));  // no start, target, end
  s.trial.metadata["start_x"] = 0.0;
  s.trial.metadata["target_x"] = 0.3;
  s.trial.metadata["end_x"] = 0.31;
  const auto m = fitts_movement(s.trial, s.analysed, o);
  ASSERT_TRUE(m);
  EXPECT_DOUBLE_EQ(m->MT, 0.9);
  EXPECT_TRUE(std::isnan(m->A));
  EXPECT_EQ(m->endpoint, "selection");
}

TEST(FittsMovement, ErrorsNameTheTrialAndTheRule) {
  const auto message = [](const Trial& trial, const PipelineResult& a, const FittsMovementOptions& o) {
    try {
      fitts_movement(trial, a, o);
    } catch (const Error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  AimedTrial s;
  FittsMovementOptions o;
  o.mt = "click";
  EXPECT_EQ(message(s.trial, s.analysed, o), "mt = 'click': must be fit, threshold or column:NAME");
  o.mt = "threshold";
  o.mt_from = "trial";
  EXPECT_EQ(message(s.trial, s.analysed, o),
            "mt-from = 'trial': applies to --mt column:NAME only (--mt threshold is a duration of the movement)");
  o = {};
  s.trial.metadata["target_width"] = 0.0;
  EXPECT_EQ(message(s.trial, s.analysed, o), "S1/t1: target_width = 0: must be a finite width > 0 (in m)");
  s.trial.metadata["target_width"] = 0.02;
  s.trial.metadata["hit"] = 2.0;
  EXPECT_EQ(message(s.trial, s.analysed, o), "S1/t1: metadata hit = 2: must be 1 or 0");
  s.trial.metadata.erase("hit");
  o.mt = "column:click_t";
  s.trial.metadata["click_t"] = 0.3;  // at the onset
  EXPECT_NE(message(s.trial, s.analysed, o).find("S1/t1: movement time 0 s (column:click_t - movement onset): must be > 0"),
            std::string::npos);
  o = {};
  s.analysed.fits.minjerk[1].valid = false;
  s.analysed.fits.minjerk[1].reason = "r² below min_r2";
  EXPECT_EQ(message(s.trial, s.analysed, o), "S1/t1: the minimum-jerk fit of the main movement is not valid: r² below min_r2");
  s.trial.metadata.erase("target_width");
  EXPECT_EQ(message(s.trial, s.analysed, o), "S1/t1: no metadata 'target_width' (see --trials)");
}

}  // namespace
}  // namespace motionkit
