#include "motionkit/core/trial.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "motionkit/core/error.hpp"

namespace motionkit {
namespace {

Trial valid_trial(Eigen::Index n = 5, Eigen::Index d = 2) {
  Trial t;
  t.subject = "s1";
  t.id = "trial1";
  t.source_file = "file.csv";
  t.t = Eigen::VectorXd::LinSpaced(n, 0.0, 0.01 * static_cast<double>(n - 1));
  t.positions = Eigen::MatrixXd::Random(n, d);
  return t;
}

std::string validation_message(const Trial& t) {
  try {
    t.validate();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Trial, ValidTrialPasses) { EXPECT_NO_THROW(valid_trial().validate()); }

TEST(Trial, NanPositionsAreGapsCountedNotDropped) {
  Trial t = valid_trial(6, 3);
  t.positions(1, 0) = std::numeric_limits<double>::quiet_NaN();
  t.positions(4, 2) = std::numeric_limits<double>::quiet_NaN();
  t.positions(4, 1) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NO_THROW(t.validate());
  EXPECT_EQ(t.gap_samples(), 2);
  EXPECT_EQ(t.samples(), 6);
  EXPECT_TRUE(std::isnan(t.positions(1, 0)));
}

TEST(Trial, RulesAreNamedInMessages) {
  Trial t = valid_trial();
  t.t(3) = t.t(2);
  std::string m = validation_message(t);
  EXPECT_NE(m.find("file.csv: trial 'trial1' of subject 's1'"), std::string::npos) << m;
  EXPECT_NE(m.find("strictly increasing"), std::string::npos) << m;

  t = valid_trial();
  t.t(1) = std::numeric_limits<double>::infinity();
  EXPECT_NE(validation_message(t).find("times must be finite"), std::string::npos);

  t = valid_trial();
  t.positions(2, 1) = -std::numeric_limits<double>::infinity();
  EXPECT_NE(validation_message(t).find("finite or NaN"), std::string::npos);

  t = valid_trial(5, 4);
  EXPECT_NE(validation_message(t).find("must be 1, 2 or 3"), std::string::npos);

  t = valid_trial();
  t.positions.conservativeResize(4, 2);
  EXPECT_NE(validation_message(t).find("5 times but 4 position rows"), std::string::npos);

  t = valid_trial();
  t.id.clear();
  EXPECT_NE(validation_message(t).find("trial id is empty"), std::string::npos);

  t = valid_trial(0);
  EXPECT_NE(validation_message(t).find("no samples"), std::string::npos);
}

TEST(Trial, SamplingSummaryOfUnevenSteps) {
  Eigen::VectorXd t(5);
  t << 0.0, 0.01, 0.02, 0.04, 0.05;  // steps 10, 10, 20, 10 ms
  const SamplingSummary s = sampling_summary(t);
  EXPECT_NEAR(s.median_hz, 100.0, 1e-9);
  EXPECT_NEAR(s.min_hz, 50.0, 1e-9);
  EXPECT_NEAR(s.max_hz, 100.0, 1e-9);
  Eigen::VectorXd even(4);
  even << 0.0, 0.01, 0.03, 0.06;  // steps 10, 20, 30 ms: median step 20 ms
  EXPECT_NEAR(sampling_summary(even).median_hz, 50.0, 1e-9);
  EXPECT_EQ(sampling_summary(Eigen::VectorXd::Zero(1)).median_hz, 0.0);
}

TEST(Trial, DurationAndLabel) {
  Trial t = valid_trial(11);
  EXPECT_NEAR(t.duration(), 0.1, 1e-12);
  EXPECT_EQ(t.label(), "s1/trial1");
}

}  // namespace
}  // namespace motionkit
