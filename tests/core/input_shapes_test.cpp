// Every public function that takes arrays checks their shapes and throws InputError naming the
// argument (issue 20): mismatched rows, unsupported coordinate counts, empty objects. One test
// per module; the JA smoother's own cases are in smoothing/ja_test.cpp (JaSmooth.ShapesAreCheckedAndNamed).

#include <gtest/gtest.h>

#include <string>

#include "motionkit/core/error.hpp"
#include "motionkit/fitting/macc_fit.hpp"
#include "motionkit/fitting/minimum_jerk_fit.hpp"
#include "motionkit/fitting/movement_fits.hpp"
#include "motionkit/fitting/submovements.hpp"
#include "motionkit/fitts/fitts.hpp"
#include "motionkit/generators/clfdm.hpp"
#include "motionkit/generators/dmp.hpp"
#include "motionkit/generators/gmm.hpp"
#include "motionkit/invariants/invariants.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "motionkit/quality/quality.hpp"
#include "motionkit/regeneration/closed_form.hpp"
#include "motionkit/regeneration/regenerate.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/filtering.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit {
namespace {

// The message of the InputError `call` throws, or "no error".
template <class Call>
std::string message(Call&& call) {
  try {
    call();
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

const Eigen::VectorXd kT = Eigen::VectorXd::LinSpaced(100, 0.0, 0.99);

Kinematics kinematics(Eigen::Index n, Eigen::Index d) {
  Kinematics k;
  k.t = Eigen::VectorXd::LinSpaced(n, 0.0, 0.01 * static_cast<double>(n - 1));
  for (auto& v : k.value) v = Eigen::MatrixXd::Zero(n, d);
  return k;
}

TEST(InputShapes, Filtering) {
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(1), b = Eigen::VectorXd::Constant(3, 1.0 / 3);
  EXPECT_EQ(message([&] { lfilter(Eigen::VectorXd(), one, kT); }), "lfilter: b has 0 entries; at least 1 needed");
  EXPECT_EQ(message([&] { lfilter(b, Eigen::VectorXd::Zero(1), kT); }), "lfilter: a[0] = 0: must be finite and non-zero");
  EXPECT_EQ(message([&] { lfilter(b, one, kT, Eigen::VectorXd::Zero(5)); }),
            "lfilter: zi has 5 entries (max(len(a), len(b)) − 1, or none); 2 expected");
  EXPECT_EQ(message([&] { lfilter_zi(b, Eigen::VectorXd()); }), "lfilter_zi: a has 0 entries; at least 1 needed");
  EXPECT_EQ(message([&] { filtfilt(Eigen::VectorXd(), one, Eigen::MatrixXd::Zero(100, 1)); }),
            "filtfilt: b has 0 entries; at least 1 needed");
  EXPECT_EQ(message([&] { gradient(Eigen::MatrixXd::Zero(50, 2), kT); }),
            "gradient: t has 100 times but x has 50 rows; one row per time");
}

TEST(InputShapes, Baselines) {
  FirOptions fir;
  EXPECT_EQ(message([&] { fir_smooth(kT, Eigen::MatrixXd::Zero(99, 1), fir); }),
            "fir: t has 100 times but y has 99 rows; one row per time");
  EXPECT_EQ(message([&] { butterworth_smooth(kT, Eigen::MatrixXd::Zero(100, 0), ButterworthOptions{}); }),
            "butterworth: y columns has 0 entries; at least 1 needed");
  EXPECT_EQ(message([&] { savitzky_golay(kT, Eigen::MatrixXd::Zero(1, 1), SavitzkyGolayOptions{}); }),
            "savgol: t has 100 times but y has 1 row; one row per time");
}

TEST(InputShapes, TrialArgumentsOfTheStages) {
  Trial trial;
  trial.id = "1";
  trial.t = kT;
  trial.positions = Eigen::MatrixXd::Zero(100, 4);
  EXPECT_EQ(message([&] { smooth(trial, SmoothingOptions{}); }),
            "smooth: trial.positions has 4 columns; 1 to 3 coordinates are supported");
  EXPECT_EQ(message([&] { check_recording(trial, QualityOptions{}); }),
            "check_recording: trial.positions has 4 columns; 1 to 3 coordinates are supported");
  trial.positions = Eigen::MatrixXd::Zero(100, 2);
  trial.invalid.assign(7, 0);
  EXPECT_EQ(message([&] { check_recording(trial, QualityOptions{}); }),
            "check_recording: trial.invalid has 7 entries (one per sample, or none); 100 expected");
  trial.invalid.clear();
  trial.t(3) = trial.t(2);
  EXPECT_EQ(message([&] { smooth(trial, SmoothingOptions{}); }),
            "smooth: trial.t[3] = 0.02: times must be finite and strictly increasing");
  trial.t = kT;
  EXPECT_EQ(message([&] { looks_event_driven(kT, Eigen::MatrixXd::Zero(10, 2)); }),
            "looks_event_driven: t has 100 times but x has 10 rows; one row per time");
  Kinematics k = kinematics(100, 2);
  k.value[1] = Eigen::MatrixXd::Zero(100, 3);
  Movement m;
  m.onset_t = 0.2;
  m.offset_t = 0.6;
  EXPECT_EQ(message([&] { fit_movements(trial, k, {m}, FitOptions{}); }),
            "fit_movements: k.value[1] has 3 columns but k.value[0] has 2; every order has the same coordinates");
  k = kinematics(100, 1);
  EXPECT_EQ(message([&] { fit_movements(trial, k, {m}, FitOptions{}); }),
            "fit_movements: k.value[0] has 1 columns (one per coordinate of trial); 2 expected");
  EXPECT_EQ(message([&] { fit_movements(trial, Kinematics{}, {m}, FitOptions{}); }),
            "fit_movements: k.value[0] has 0 columns; 1 to 3 coordinates are supported");
}

TEST(InputShapes, SegmentationAndFits) {
  Kinematics k = kinematics(100, 2);
  k.value[1].resize(0, 0);
  EXPECT_EQ(message([&] { segment(k, SegmentOptions{}); }),
            "segment: k.t has 100 times but k.value[1] has 0 rows; one row per time");
  EXPECT_EQ(message([&] { macc_onset(kinematics(100, 2), 100, 0.5); }),
            "macc_onset: peak_index = 100 is outside the 100 samples of k");
  EXPECT_EQ(message([&] { interpolate_row(Eigen::VectorXd(), Eigen::MatrixXd(), 0.0); }),
            "interpolate_row: times has 0 entries; at least 1 needed");
  Movement m;
  m.onset_t = 0.2;
  m.offset_t = 0.6;
  const FitWindow w{0.0, 0.99};
  EXPECT_EQ(message([&] { fit_minimum_jerk(kT, Eigen::MatrixXd::Zero(50, 2), m, w, MinimumJerkFitOptions{}); }),
            "fit_minimum_jerk: t has 100 times but x has 50 rows; one row per time");
  EXPECT_EQ(message([&] {
              fit_submovements(kT, Eigen::MatrixXd::Zero(100, 5), m, w, SubmovementOptions{}, nullptr);
            }),
            "fit_submovements: x has 5 columns; 1 to 3 coordinates are supported");
  EXPECT_EQ(message([&] { fit_macc(kinematics(100, 2), kT, Eigen::MatrixXd::Zero(3, 2), m, w, MaccFitOptions{}); }),
            "fit_macc: t_x has 100 times but x has 3 rows; one row per time");
  EXPECT_EQ(message([&] { linear_fit({1, 2, 3}, {1, 2}); }), "linear_fit: y has 2 entries (one per x); 3 expected");
}

TEST(InputShapes, Invariants) {
  Kinematics k = kinematics(100, 2);
  k.value[5].resize(0, 0);
  EXPECT_EQ(message([&] { invariant_series(k); }),
            "invariant_series: k.t has 100 times but k.value[5] has 0 rows; one row per time");
  EXPECT_EQ(message([&] { d3_time_average(k, 0.1, 0.5); }),
            "d3_time_average: k.t has 100 times but k.value[5] has 0 rows; one row per time");
  EXPECT_EQ(message([&] { derivative_at(kinematics(100, 2), 100, 0.0, 1); }),
            "derivative_at: anchor = 100 is outside the 100 samples of k");
  k = kinematics(100, 2);
  k.sd[0] = Eigen::MatrixXd::Zero(100, 1);
  EXPECT_EQ(message([&] { movement_invariants(k, 0.1, 0.5, InvariantOptions{}); }),
            "movement_invariants: k.sd[0] is 100 × 1 but the values are 100 × 2; bands have the values' shape");
  EXPECT_EQ(message([&] {
              rest_to_rest_kinematics(kT, Eigen::MatrixXd::Zero(100, 2), 0.1, 0.5, Eigen::VectorXd::Zero(3),
                                      Eigen::VectorXd::Zero(2), 100, 1);
            }),
            "rest_to_rest_kinematics: start has 3 coordinates (one per column of y); 2 expected");
  EXPECT_EQ(message([&] { movement_kinematics(kT, Eigen::MatrixXd::Zero(99, 2), 0.1, 0.5, 100, 1, nullptr); }),
            "movement_kinematics: t has 100 times but y has 99 rows; one row per time");
}

TEST(InputShapes, Models) {
  MinimumJerkReach reach{Eigen::VectorXd::Zero(2), Eigen::VectorXd::Ones(3)};
  EXPECT_EQ(message([&] { evaluate(reach, kT, 0); }), "evaluate: reach.end has 3 coordinates (as reach.start); 2 expected");
  EXPECT_EQ(message([&] { evaluate(PiecewiseQuintic{}, kT, 0); }),
            "evaluate: path.coefficients has 0 entries; at least 1 needed");
  PiecewiseQuintic path = minimum_jerk_through({0.0, 0.5, 1.0}, Eigen::MatrixXd::Zero(3, 2));
  path.knots.pop_back();
  EXPECT_EQ(message([&] { evaluate(path, kT, 0); }),
            "evaluate: path.knots has 2 entries (one more than segments); 3 expected");
  EXPECT_EQ(message([&] { ja_reach(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1), 1.0, 10.0); }),
            "ja_reach: target has 1 coordinates (as start); 2 expected");
  EXPECT_EQ(message([&] { regenerate(kT, Eigen::MatrixXd::Zero(10, 2), RegenerateOptions{}); }),
            "regenerate: t has 100 times but r0 has 10 rows; one row per time");
}

TEST(InputShapes, Generators) {
  DmpModel model;
  model.dims = 2;
  DmpGenerator dmp(model);
  EXPECT_EQ(message([&] { dmp.reset(Eigen::VectorXd::Zero(3), Eigen::VectorXd::Zero(2), 1.0, 0.01); }),
            "DmpGenerator::reset: start has 3 coordinates (as the model); 2 expected");
  EXPECT_EQ(message([&] { dmp.reset(Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(2), 0.0, 0.01); }),
            "DmpGenerator::reset: duration = 0 s: must be finite and > 0");
  EXPECT_EQ(message([&] {
              dmp.command(0.0, Eigen::VectorXd::Zero(2), Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(2));
            }),
            "DmpGenerator::command: velocity has 1 coordinates (as the model); 2 expected");
  EXPECT_EQ(message([&] { fit_gmm(Eigen::MatrixXd::Zero(10, 2), Eigen::VectorXd::Zero(9), GmmOptions{}); }),
            "fit_gmm: order has 9 entries (one per row of data); 10 expected");
  GaussianMixture mixture;
  mixture.priors = Eigen::VectorXd::Ones(1);
  EXPECT_EQ(message([&] { gmm_log_density(mixture, Eigen::MatrixXd::Zero(4, 2)); }),
            "gmm_log_density: mixture.means has 0 entries (one per prior); 1 expected");
  EXPECT_EQ(message([&] { learn_wsaqf(Eigen::MatrixXd::Zero(10, 2), Eigen::MatrixXd::Zero(10, 3), ClfdmOptions{}); }),
            "learn_wsaqf: velocity is 10 × 3 but xi is 10 × 2; one velocity per position");
}

}  // namespace
}  // namespace motionkit
