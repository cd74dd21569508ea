#include "motionkit/smoothing/smoother.hpp"

#include <gtest/gtest.h>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/smoothing/ja.hpp"

namespace motionkit {
namespace {

Trial via_trial() {
  GenerateOptions o;
  o.kind = "via";
  o.rate_hz = 100;
  o.noise_sd = 0.0005;
  return generate(o).front().trial;
}

// The default is --lambda auto with corrected ends.
TEST(Smoother, EachOrderComesFromTheFitWithItsLambda) {
  const Trial trial = via_trial();
  const SmoothingResult r = smooth(trial, {});
  EXPECT_EQ(r.summary.lambda_mode, "auto");
  EXPECT_EQ(std::get<std::string>(r.summary.parameters.at("boundary")), "corrected");
  EXPECT_TRUE(r.summary.per_order());
  for (int k = 0; k < 6; ++k) {
    JaOptions o;
    o.boundary = JaBoundary::corrected;
    o.lambda = r.summary.lambda[static_cast<size_t>(k)];
    const JaResult fit = ja_smooth(trial.t, trial.positions, o);
    EXPECT_EQ(r.kinematics.value[static_cast<size_t>(k)], fit.kinematics.value[static_cast<size_t>(k)]) << "order " << k;
    EXPECT_NEAR(r.summary.cutoff_hz[static_cast<size_t>(k)], o.lambda / (2 * M_PI), 1e-12);
  }
}

TEST(Smoother, FixedLambdaResampleAndBands) {
  const Trial trial = via_trial();
  SmoothingOptions o;
  o.lambda = "25";
  o.resample_hz = 250;
  const SmoothingResult r = smooth(trial, o);
  EXPECT_FALSE(r.summary.per_order());
  EXPECT_DOUBLE_EQ(r.summary.lambda[0], 25.0);
  EXPECT_NEAR(1.0 / (r.kinematics.t(1) - r.kinematics.t(0)), 250.0, 1e-6);
  EXPECT_EQ(r.kinematics.value[3].rows(), r.kinematics.t.size());
  o.resample_hz = 0;
  o.bands = true;
  EXPECT_TRUE(smooth(trial, o).kinematics.has_bands());
}

TEST(Smoother, OptionsAndTrialErrorsAreNamed) {
  SmoothingOptions o;
  o.lambda = "-3";
  EXPECT_THROW(o.validate(), OptionError);
  o.lambda = "0";
  EXPECT_THROW(o.validate(), OptionError);
  o.lambda = "discrepancy";
  EXPECT_THROW(o.validate(), OptionError);
  o = {};
  o.boundary = "sticky";
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "boundary = 'sticky': must be corrected, free or rest");
  }
  Trial tiny = via_trial();
  tiny.t.conservativeResize(2);
  tiny.positions.conservativeResize(2, 2);
  try {
    smooth(tiny, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 'via001'"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("at least 3 samples"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace motionkit
