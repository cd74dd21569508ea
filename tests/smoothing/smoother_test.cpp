#include "motionkit/smoothing/smoother.hpp"

#include <gtest/gtest.h>

#include <functional>
#include <thread>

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
  o.lambda = Lambda::fixed(25);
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

TEST(Smoother, TypedOptionsRoundTripTheirNames) {
  for (const char* name : {"ja", "fir", "butterworth", "savgol"}) {
    EXPECT_STREQ(smoothing_method_name(parse_smoothing_method(name)), name);
  }
  for (const char* name : {"corrected", "free", "rest"}) EXPECT_STREQ(boundary_name(parse_boundary(name)), name);
  for (const char* name : {"auto", "gcv", "ml", "discrepancy", "25", "0.5", "1e+03"}) {
    EXPECT_EQ(parse_lambda(lambda_name(parse_lambda(name))), parse_lambda(name)) << name;
  }
  EXPECT_EQ(parse_lambda("auto"), Lambda::automatic(LambdaMode::per_order));
  EXPECT_EQ(parse_lambda("gcv"), Lambda::automatic(LambdaMode::gcv));
  EXPECT_EQ(parse_lambda("25"), Lambda::fixed(25));
  EXPECT_EQ(lambda_name(Lambda::fixed(25)), "25");
  EXPECT_EQ(lambda_name(Lambda{}), "auto");
  // The default: one automatic λ per derivative order, without strings.
  EXPECT_EQ(SmoothingOptions{}.lambda, Lambda::automatic());
  EXPECT_FALSE(SmoothingOptions{}.lambda.is_fixed());
}

TEST(Smoother, TypedOptionErrorsNameTheValue) {
  const auto message = [](const std::function<void()>& f) {
    try {
      f();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(message([] { parse_smoothing_method("spline"); }),
            "method = 'spline': must be ja, fir, butterworth or savgol");
  EXPECT_EQ(message([] { parse_boundary("given"); }), "boundary = 'given': must be corrected, free or rest");
  EXPECT_EQ(message([] { parse_lambda("often"); }),
            "lambda = 'often': must be auto, gcv, ml, discrepancy or a number (s⁻¹)");
  EXPECT_EQ(message([] { parse_lambda("-3"); }),
            "lambda = -3: must be a finite number > 0 (s⁻¹), or auto, gcv, ml, discrepancy");
  EXPECT_EQ(message([] { parse_lambda("fixed"); }),
            "lambda = 'fixed': must be auto, gcv, ml, discrepancy or a number (s⁻¹)");
  SmoothingOptions o;
  o.lambda = Lambda::fixed(0);
  EXPECT_EQ(message([&] { o.validate(); }), "lambda = 0: must be a finite number > 0 (s⁻¹), or auto, gcv, ml, discrepancy");
  o = {};
  o.boundary = JaBoundary::given;
  EXPECT_EQ(message([&] { o.validate(); }), "boundary = given: must be corrected, free or rest");
}

TEST(Smoother, OptionsAndTrialErrorsAreNamed) {
  SmoothingOptions o;
  o.lambda = Lambda::fixed(-3);
  EXPECT_THROW(o.validate(), OptionError);
  o.lambda = Lambda::fixed(0);
  EXPECT_THROW(o.validate(), OptionError);
  o.lambda = Lambda::automatic(LambdaMode::discrepancy);
  EXPECT_THROW(o.validate(), OptionError);
  try {
    parse_boundary("sticky");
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

// A 2-D reach recording with exact truth (recording kind: rests and reaches).
GeneratedTrial recording(double rate, uint64_t seed, double noise = 0.0003) {
  GenerateOptions o;
  o.kind = "recording";
  o.rate_hz = rate;
  o.noise_sd = noise;
  o.seed = seed;
  return generate(o).front();
}

TEST(Smoother, NothingIsExtrapolatedBeforeTheFirstOrAfterTheLastObservedSample) {
  Trial trial = recording(100, 1).trial;
  const Eigen::Index n = trial.samples();
  for (Eigen::Index i = 0; i < 40; ++i) trial.positions.row(i).setConstant(NAN);
  for (Eigen::Index i = n - 25; i < n; ++i) trial.positions.row(i).setConstant(NAN);
  for (const char* lambda : {"auto", "25"}) {
    SmoothingOptions o;
    o.lambda = parse_lambda(lambda);
    o.bands = true;
    const SmoothingResult r = smooth(trial, o);
    ASSERT_EQ(r.segments.size(), 1u);
    EXPECT_EQ(r.segments[0].first, 40);
    EXPECT_EQ(r.segments[0].last, n - 26);
    EXPECT_EQ(r.summary.unsupported, 65);
    EXPECT_EQ(r.summary.gaps, 0);
    for (Eigen::Index i = 0; i < n; ++i) {
      const bool inside = i >= 40 && i <= n - 26;
      EXPECT_EQ(r.support[static_cast<size_t>(i)], inside ? kSupportObserved : kSupportNone) << i;
      for (size_t k = 0; k < 6; ++k) {
        EXPECT_EQ(std::isfinite(r.kinematics.value[k](i, 0)), inside) << "order " << k << " sample " << i;
        EXPECT_EQ(std::isfinite(r.kinematics.sd[k](i, 0)), inside) << "band " << k << " sample " << i;
      }
    }
    // The supported stretch is the fit of that stretch alone.
    Trial inner = trial;
    inner.t = trial.t.segment(40, n - 65);
    inner.positions = trial.positions.middleRows(40, n - 65);
    const SmoothingResult alone = smooth(inner, o);
    EXPECT_EQ(r.summary.lambda, alone.summary.lambda);
    EXPECT_EQ(Eigen::MatrixXd(r.kinematics.value[3].middleRows(40, n - 65)), alone.kinematics.value[3]);
  }
}

TEST(Smoother, ShortGapsAreBridgedAndLongOnesSplitTheTrial) {
  const GeneratedTrial g = recording(200, 2);
  Trial trial = g.trial;
  const Eigen::Index n = trial.samples();
  // A 0.1 s gap (bridged) and a 0.5 s gap (a split) with the default max_gap of 0.2 s.
  const Eigen::Index a = n / 4, b = (3 * n) / 5;
  for (Eigen::Index i = a; i < a + 20; ++i) trial.positions.row(i).setConstant(NAN);
  for (Eigen::Index i = b; i < b + 100; ++i) trial.positions.row(i).setConstant(NAN);
  SmoothingOptions o;
  o.lambda = Lambda::fixed(40);
  const SmoothingResult r = smooth(trial, o);
  ASSERT_EQ(r.segments.size(), 2u);
  EXPECT_EQ(r.segments[0].first, 0);
  EXPECT_EQ(r.segments[0].last, b - 1);
  EXPECT_EQ(r.segments[1].first, b + 100);
  EXPECT_EQ(r.summary.gaps, 20);
  EXPECT_EQ(r.summary.unsupported, 100);
  for (Eigen::Index i = a; i < a + 20; ++i) {
    EXPECT_EQ(r.support[static_cast<size_t>(i)], kSupportBridged);
    EXPECT_LT((r.kinematics.value[0].row(i) - g.truth[0].row(i)).norm(), 0.001) << i;  // within 1 mm of the truth
  }
  for (Eigen::Index i = b; i < b + 100; ++i) EXPECT_TRUE(std::isnan(r.kinematics.value[1](i, 0)));
  // The second segment is the fit of its samples alone; with max_gap = inf one fit bridges both.
  Trial tail = trial;
  tail.t = trial.t.tail(n - b - 100);
  tail.positions = trial.positions.bottomRows(n - b - 100);
  EXPECT_EQ(Eigen::MatrixXd(r.kinematics.value[2].bottomRows(n - b - 100)), smooth(tail, o).kinematics.value[2]);
  o.max_gap = std::numeric_limits<double>::infinity();
  const SmoothingResult bridged = smooth(trial, o);
  EXPECT_EQ(bridged.segments.size(), 1u);
  EXPECT_EQ(bridged.summary.gaps, 120);
  // A break splits too, wherever it is.
  o.max_gap = 0.2;
  const SmoothingResult broken = smooth(trial, o, {n / 8});
  ASSERT_EQ(broken.segments.size(), 3u);
  EXPECT_EQ(broken.segments[1].first, n / 8);
}

// Equal entries, NaN where the other has NaN.
bool same(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return a.rows() == b.rows() && a.cols() == b.cols() &&
         (a.array() == b.array() || (a.array().isNaN() && b.array().isNaN())).all();
}

void expect_same(const SmoothingResult& a, const SmoothingResult& b, const std::string& name) {
  EXPECT_EQ(a.summary.lambda, b.summary.lambda) << name;
  EXPECT_EQ(a.summary.dof, b.summary.dof) << name;
  EXPECT_EQ(a.summary.noise_sd, b.summary.noise_sd) << name;
  EXPECT_EQ(a.support, b.support) << name;
  EXPECT_TRUE(same(a.kinematics.t, b.kinematics.t)) << name;
  for (size_t k = 0; k < 6; ++k) {
    EXPECT_TRUE(same(a.kinematics.value[k], b.kinematics.value[k])) << name << ", order " << k;
    EXPECT_TRUE(same(a.kinematics.sd[k], b.kinematics.sd[k])) << name << ", band of order " << k;
  }
}

// smooth() keeps its buffers on the thread from one call to the next: a call after other
// trials (other lengths, dimensions, gaps, boundaries, bands, resampling, pieces, a refused
// trial) gives the result of the same call on a fresh thread, bit for bit.
TEST(Smoother, ACallAfterOtherTrialsOnTheThreadGivesTheFreshThreadsResult) {
  struct Case {
    std::string name;
    Trial trial;
    SmoothingOptions options;
  };
  std::vector<Case> cases;
  GenerateOptions g;
  g.kind = "via";
  g.rate_hz = 100;
  g.noise_sd = 0.0005;
  cases.push_back({"via, auto", generate(g).front().trial, {}});
  g.dims = 3;
  g.seed = 2;
  cases.push_back({"3-D, bands, free ends", generate(g).front().trial, {}});
  cases.back().options.bands = true;
  cases.back().options.boundary = JaBoundary::free;
  g.dims = 1;
  g.rate_hz = 250;
  cases.push_back({"1-D, fixed λ, resampled", generate(g).front().trial, {}});
  cases.back().options.lambda = Lambda::fixed(30);
  cases.back().options.resample_hz = 180;
  g.kind = "recording";
  g.dims = 2;
  g.rate_hz = 200;
  g.movements = 12;
  Trial gaps = generate(g).front().trial;
  for (Eigen::Index i = 300; i < 330; ++i) gaps.positions.row(i).setConstant(std::nan(""));
  for (Eigen::Index i = 900; i < 1100; ++i) gaps.positions.row(i).setConstant(std::nan(""));
  cases.push_back({"gaps bridged and split, bands", gaps, {}});
  cases.back().options.bands = true;
  cases.push_back({"in pieces", generate(g).front().trial, {}});
  cases.back().options.selection_samples = 1200;
  cases.back().options.piece_samples = 500;
  Trial refused = cases.front().trial;
  refused.positions.setConstant(std::nan(""));

  std::vector<SmoothingResult> fresh(cases.size());
  for (size_t i = 0; i < cases.size(); ++i) {
    std::thread([&, i] { fresh[i] = smooth(cases[i].trial, cases[i].options); }).join();
  }
  std::thread([&] {
    for (int round = 0; round < 2; ++round) {
      for (size_t j = 0; j < cases.size(); ++j) {
        const size_t i = round == 0 ? j : cases.size() - 1 - j;
        expect_same(smooth(cases[i].trial, cases[i].options), fresh[i], cases[i].name);
        EXPECT_THROW(smooth(refused, {}), InputError);
      }
    }
  }).join();
}

TEST(Smoother, LongTrialsAreFittedInPiecesThatJoinToRounding) {
  // A trial of 6,000 samples fitted in pieces of 1,500 (λ chosen on the middle 3,000) against
  // the one fit of it all at the same λ.
  GenerateOptions g;
  g.kind = "recording";
  g.rate_hz = 200;
  g.noise_sd = 0.0003;
  g.movements = 24;
  const Trial trial = generate(g).front().trial;
  ASSERT_GT(trial.samples(), 6000);
  SmoothingOptions pieces;
  pieces.selection_samples = 3000;
  pieces.piece_samples = 1500;
  pieces.bands = true;
  Eigen::Index calls = 0;
  pieces.progress = [&](const std::string& stage, Eigen::Index done, Eigen::Index total) {
    EXPECT_EQ(stage, "smoothing");
    EXPECT_LE(done, total);
    ++calls;
  };
  const SmoothingResult r = smooth(trial, pieces);
  EXPECT_EQ(calls, (trial.samples() + 1499) / 1500);
  SmoothingOptions whole;
  whole.lambda = Lambda::automatic();
  whole.bands = true;
  // The λ of the middle 3,000 samples.
  Trial middle = trial;
  const Eigen::Index first = (trial.samples() - 3000) / 2;
  middle.t = trial.t.segment(first, 3000);
  middle.positions = trial.positions.middleRows(first, 3000);
  const SmoothingResult selected = smooth(middle, whole);
  EXPECT_EQ(r.summary.lambda, selected.summary.lambda);
  // Each order against the fit of the whole trial at its λ.
  for (size_t k = 0; k < 6; ++k) {
    JaOptions o;
    o.boundary = JaBoundary::corrected;
    o.lambda = r.summary.lambda[k];
    const Kinematics all = ja_smooth(trial.t, trial.positions, o).kinematics;
    const double scale = all.value[k].cwiseAbs().maxCoeff();
    Eigen::Index row = 0, col = 0;
    const double worst = (r.kinematics.value[k] - all.value[k]).cwiseAbs().maxCoeff(&row, &col);
    EXPECT_LT(worst, 1e-9 * scale) << "order " << k << " at sample " << row << " of " << trial.samples();
  }
  EXPECT_EQ(std::count(r.support.begin(), r.support.end(), kSupportObserved), trial.samples());
}

}  // namespace
}  // namespace motionkit
