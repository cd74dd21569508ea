#include "motionkit/pipeline.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <set>
#include <string>

#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::run_motionkit;
using test::CommandResult;
using test::TempDir;

// The message of the OptionError `f` throws ("no error" when it throws none).
std::string option_error(const std::function<void()>& f) {
  try {
    f();
  } catch (const OptionError& e) {
    return e.what();
  }
  return "no error";
}

TEST(Pipeline, DefaultsAreTheDocumentedValues) {
  const PipelineOptions o;
  // Movement analysis: the automatic λ capped at 12 Hz, free ends; the rest as SmoothingOptions.
  EXPECT_EQ(o.smoothing.max_cutoff_hz, 12.0);
  EXPECT_EQ(o.smoothing.boundary, JaBoundary::free);
  EXPECT_EQ(o.smoothing.method, SmoothingMethod::ja);
  EXPECT_EQ(o.smoothing.lambda, Lambda::automatic(LambdaMode::per_order));
  EXPECT_EQ(o.smoothing.max_gap, SmoothingOptions{}.max_gap);
  EXPECT_EQ(movement_smoothing().max_cutoff_hz, 12.0);
  // denoise's (SmoothingOptions{}) are the uncapped search with corrected ends.
  EXPECT_EQ(SmoothingOptions{}.max_cutoff_hz, 0.0);
  EXPECT_EQ(SmoothingOptions{}.boundary, JaBoundary::corrected);
  EXPECT_EQ(o.segmentation.method, SegmentOptions{}.method);
  EXPECT_EQ(o.segmentation.threshold, SegmentOptions{}.threshold);
  EXPECT_EQ(o.fits.models, FitOptions{}.models);
  EXPECT_EQ(o.invariants.metrics_smoothing, InvariantOptions{}.metrics_smoothing);
  EXPECT_EQ(o.quality.sampling, QualityOptions{}.sampling);
  EXPECT_FALSE(o.progress);
  EXPECT_NO_THROW(o.validate());
}

TEST(Pipeline, ValidationNamesTheField) {
  const auto message = [](const std::function<void(PipelineOptions&)>& change) {
    PipelineOptions o;
    change(o);
    return option_error([&] { o.validate(); });
  };
  EXPECT_EQ(message([](PipelineOptions& o) { o.quality.noise_factor = 0; }).rfind("noise-factor = 0", 0), 0u);
  EXPECT_EQ(message([](PipelineOptions& o) { o.smoothing.max_gap = -1; }).rfind("max-gap = -1", 0), 0u);
  EXPECT_EQ(message([](PipelineOptions& o) { o.smoothing.lambda = Lambda::fixed(-2); }).rfind("lambda = -2", 0), 0u);
  EXPECT_EQ(message([](PipelineOptions& o) { o.segmentation.threshold = 2; }).rfind("threshold = 2", 0), 0u);
  EXPECT_EQ(message([](PipelineOptions& o) { o.fits.models = {"spline"}; }).rfind("model = 'spline'", 0), 0u);
  EXPECT_EQ(message([](PipelineOptions& o) { o.invariants.lambda = "often"; }).rfind("invariants-lambda = 'often'", 0),
            0u);
  // analyse_trial checks before any stage runs.
  PipelineOptions bad;
  bad.segmentation.threshold = 0;
  EXPECT_THROW(analyse_trial(Trial{}, bad), OptionError);
}

// Equal, or both NaN (a fit that is not valid).
bool same(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

// The first trial of `path` (a trial sheet written by motionkit generate).
Trial first_trial(const std::filesystem::path& path) {
  const ReadResult read = read_input(path, ReadOptions{});
  EXPECT_FALSE(read.trials.empty());
  return read.trials.front();
}

TEST(Pipeline, AnalyseTrialIsWhatMotionkitRunComputes) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o reach.csv --trials 2 --noise-sd 0.0002 --seed 3", dir.path()).exit_code, 0);
  const CommandResult run = run_motionkit("run reach.csv -o reach.h5", dir.path());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const Trial trial = first_trial(dir / "reach.csv");
  const PipelineResult r = analyse_trial(trial, PipelineOptions{});
  ASSERT_TRUE(r.checked && r.smoothed && r.segmented);
  ASSERT_FALSE(r.movements.empty());
  const std::filesystem::path h5 = dir / "reach.h5";
  const auto movements = read_trial_table(h5, trial, "movements");
  const auto minjerk = read_trial_table(h5, trial, "fits/minjerk");
  const auto macc = read_trial_table(h5, trial, "fits/macc");
  const auto invariants = read_trial_table(h5, trial, "invariants");
  ASSERT_TRUE(movements && minjerk && macc && invariants);
  const std::vector<Movement> written = movements_from_table(*movements);
  ASSERT_EQ(written.size(), r.movements.size());
  ASSERT_EQ(r.fits.minjerk.size(), r.movements.size());
  ASSERT_EQ(r.invariants.size(), r.movements.size());
  const auto T = minjerk->numbers("T"), u = macc->numbers("u_max"), D3 = invariants->numbers("D3_mean"),
             sparc = invariants->numbers("sparc");
  for (size_t i = 0; i < written.size(); ++i) {
    EXPECT_EQ(written[i].onset_t, r.movements[i].onset_t);
    EXPECT_EQ(written[i].offset_t, r.movements[i].offset_t);
    EXPECT_EQ(written[i].duration(), r.movements[i].duration());
    EXPECT_EQ(written[i].peak_speed, r.movements[i].peak_speed);
    EXPECT_TRUE(same(T[i], r.fits.minjerk[i].T)) << i;
    EXPECT_TRUE(same(u[i], r.fits.macc[i].u_max)) << i;
    EXPECT_TRUE(same(D3[i], r.invariants[i].D3_mean)) << i;
    EXPECT_TRUE(same(sparc[i], r.invariants[i].sparc)) << i;
  }
}

TEST(Pipeline, StagesOneAtATimeGiveAnalyseTrial) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o reach.csv --trials 1 --noise-sd 0.0002 --seed 8", dir.path()).exit_code, 0);
  const Trial trial = first_trial(dir / "reach.csv");
  PipelineOptions o;
  o.fits.models = {"minjerk"};
  const PipelineResult whole = analyse_trial(trial, o);
  // A trajectory supplied instead of the smoothing stage's, then the later stages.
  PipelineResult r;
  r.given = smooth(check_recording(trial, o.quality).smoother_input(trial), o.smoothing).kinematics;
  segment_stage(trial, o, r);
  fit_stage(trial, o, r);
  invariants_stage(trial, o, r);
  ASSERT_EQ(r.movements.size(), whole.movements.size());
  for (size_t i = 0; i < r.movements.size(); ++i) {
    EXPECT_EQ(r.movements[i].onset_t, whole.movements[i].onset_t);
    EXPECT_EQ(r.fits.minjerk[i].T, whole.fits.minjerk[i].T);
    // The crackle λ chosen again on the samples: the trial's own automatic λ.
    EXPECT_NEAR(r.invariants[i].D3_mean, whole.invariants[i].D3_mean, 1e-9 * std::abs(whole.invariants[i].D3_mean));
  }
  // The invariants need the minimum-jerk fits.
  PipelineOptions macc_only = o;
  macc_only.fits.models = {"macc"};
  PipelineResult without = r;
  fit_stage(trial, macc_only, without);
  EXPECT_EQ(option_error([&] { invariants_stage(trial, macc_only, without); }).rfind("fits.models", 0), 0u);
}

TEST(Pipeline, AFailingStageKeepsTheEarlierOnes) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o reach.csv --trials 1 --seed 4", dir.path()).exit_code, 0);
  const Trial trial = first_trial(dir / "reach.csv");
  PipelineOptions o;
  o.segmentation.method = "trial";
  o.segmentation.window_start = trial.t(trial.t.size() - 1) + 10;  // after the recording
  o.segmentation.window_stop = trial.t(trial.t.size() - 1) + 20;
  PipelineResult r;
  EXPECT_THROW(analyse_trial(trial, o, r), InputError);
  ASSERT_TRUE(r.checked);
  ASSERT_TRUE(r.smoothed);
  EXPECT_EQ(r.checked->report.samples, trial.samples());
  EXPECT_EQ(r.kinematics().t.size(), trial.t.size());
  EXPECT_FALSE(r.segmented);
}

TEST(Pipeline, ProgressReportsEveryStage) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o reach.csv --trials 1 --seed 6", dir.path()).exit_code, 0);
  const Trial trial = first_trial(dir / "reach.csv");
  PipelineOptions o;
  o.fits.models = {"minjerk"};
  o.fits.threads = 2;
  std::set<std::string> stages;
  Eigen::Index invariants_done = 0;
  o.progress = [&](const std::string& stage, Eigen::Index done, Eigen::Index) {
    stages.insert(stage);
    if (stage == "invariants") invariants_done = done;
  };
  const PipelineResult r = analyse_trial(trial, o);
  EXPECT_TRUE(stages.count("data quality"));
  EXPECT_TRUE(stages.count("fits"));
  EXPECT_TRUE(stages.count("invariants"));
  EXPECT_EQ(invariants_done, static_cast<Eigen::Index>(r.movements.size()));
}

}  // namespace
}  // namespace motionkit
