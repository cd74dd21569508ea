// The library leaves process-wide logging to its host (issue 20): a program that initialises
// glog itself, before or after motionkit's Ceres fits, neither aborts ("InitGoogleLogging()
// twice") nor loses its own messages to a changed FLAGS_minloglevel.

#include <glog/logging.h>
#include <gtest/gtest.h>

#include "motionkit/fitting/minimum_jerk_fit.hpp"
#include "motionkit/models/minimum_jerk.hpp"

namespace motionkit {
namespace {

MinimumJerkFit robust_fit() {
  // A reach with one outlier, fitted under a Huber loss (the Ceres path, with its covariance).
  MinimumJerkReach truth{Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.2), 0.2, 0.6};
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(201, 0.0, 1.0);
  Eigen::MatrixXd x = evaluate(truth, t, 0);
  x(100, 0) += 0.05;
  Movement m;
  m.onset_t = 0.24;
  m.offset_t = 0.76;
  m.amplitude = 0.19;
  MinimumJerkFitOptions o;
  o.loss = "huber";
  return fit_minimum_jerk(t, x, m, {t(0), t(t.size() - 1)}, o);
}

TEST(HostLogging, GlogIsTheHosts) {
  const int level = FLAGS_minloglevel;
  EXPECT_TRUE(robust_fit().summary.converged);
  EXPECT_FALSE(google::IsGoogleLoggingInitialized());
  EXPECT_EQ(FLAGS_minloglevel, level);
  google::InitGoogleLogging("host");  // aborts if the library had initialised glog
  EXPECT_TRUE(robust_fit().summary.converged);
  EXPECT_EQ(FLAGS_minloglevel, level);
  google::ShutdownGoogleLogging();
}

}  // namespace
}  // namespace motionkit
