#include "motionkit/fitting/movement_fits.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "motionkit/datasets/synthetic.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::movement_kinematics;

TEST(MovementFits, ResultsDoNotDependOnTheThreadCount) {
  const GeneratedTrial g = generate(target_recordings(5, 1)).front();
  const Kinematics k = movement_kinematics(g.trial);
  const auto movements = segment(k, SegmentOptions{}).movements;
  ASSERT_GE(movements.size(), 4u);
  FitOptions one, two;
  one.threads = 1;
  two.threads = 2;
  const MovementFits a = fit_movements(g.trial, k, movements, one), b = fit_movements(g.trial, k, movements, two);
  ASSERT_EQ(a.minjerk.size(), movements.size());
  for (size_t i = 0; i < movements.size(); ++i) {
    EXPECT_EQ(a.minjerk[i].t0, b.minjerk[i].t0);
    EXPECT_EQ(a.minjerk[i].T_se, b.minjerk[i].T_se);
    EXPECT_EQ(a.macc[i].u_norm, b.macc[i].u_norm);
    ASSERT_EQ(a.submovements[i].parts.size(), b.submovements[i].parts.size());
    for (size_t p = 0; p < a.submovements[i].parts.size(); ++p) {
      EXPECT_EQ(a.submovements[i].parts[p].t0, b.submovements[i].parts[p].t0);
    }
  }
}

// The targets on held-out recordings (bench/fit_bench runs the larger suite).
TEST(MovementFits, HeldOutRecordingsMeetTheTimingAndModelChoiceTargets) {
  int reaches = 0, right = 0;
  std::vector<double> u_errors;
  for (const auto& g : generate(target_recordings(2024, 5))) {
    const Kinematics k = movement_kinematics(g.trial);
    const auto movements = segment(k, SegmentOptions{}).movements;
    ASSERT_EQ(movements.size(), g.movements.size()) << g.trial.id;
    const MovementFits fits = fit_movements(g.trial, k, movements, FitOptions{});
    for (size_t i = 0; i < movements.size(); ++i) {
      const auto& truth = g.movements[i];
      ++reaches;
      right += (fits.macc[i].better_model == "mjc") == (truth.model == "minjerk");
      if (truth.model == "minjerk") {
        EXPECT_LT(std::abs(fits.minjerk[i].t0 - truth.onset_t), 0.005) << g.trial.id << " " << i;
        EXPECT_LT(std::abs(fits.minjerk[i].T / (truth.offset_t - truth.onset_t) - 1), 0.02) << g.trial.id << " " << i;
      } else {
        u_errors.push_back(std::abs(fits.macc[i].u_norm / truth.u_norm - 1));
      }
    }
  }
  EXPECT_GE(right, 0.9 * reaches) << right << " of " << reaches;
  std::sort(u_errors.begin(), u_errors.end());
  EXPECT_LT(u_errors[u_errors.size() / 2], 0.05);
}

TEST(MovementFits, NoMovementsNoFits) {
  const GeneratedTrial g = generate(target_recordings(5, 1)).front();
  const MovementFits f = fit_movements(g.trial, movement_kinematics(g.trial), {}, FitOptions{});
  EXPECT_TRUE(f.minjerk.empty() && f.macc.empty() && f.submovements.empty());
}

}  // namespace
}  // namespace motionkit
