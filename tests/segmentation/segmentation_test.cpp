#include "motionkit/segmentation/segmentation.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "motionkit/core/error.hpp"
#include "motionkit/datasets/synthetic.hpp"
#include "motionkit/models/minimum_jerk.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::movement_kinematics;

Kinematics exact(const GeneratedTrial& g) {
  Kinematics k;
  k.t = g.trial.t;
  for (size_t i = 0; i < 6; ++i) k.value[i] = g.truth[i];
  return k;
}

TEST(Segmentation, EveryReachOfHeldOutRecordingsIsFoundOnceWithNoneInvented) {
  int reaches = 0;
  for (const auto& g : generate(target_recordings(101, 6))) {
    const auto found = segment(movement_kinematics(g.trial), SegmentOptions{}).movements;
    ASSERT_EQ(found.size(), g.movements.size()) << g.trial.id;
    for (size_t i = 0; i < found.size(); ++i) {
      const auto& truth = g.movements[i];
      // Onset and offset at 5% of peak speed sit inside the true movement, near its ends.
      EXPECT_GT(found[i].onset_t, truth.onset_t - 0.02) << g.trial.id << " movement " << i;
      EXPECT_LT(found[i].onset_t, truth.onset_t + 0.15 * (truth.offset_t - truth.onset_t));
      EXPECT_LT(found[i].offset_t, truth.offset_t + 0.02);
      EXPECT_NEAR(found[i].amplitude, truth.amplitude, 0.01 * truth.amplitude + 0.001);
      EXPECT_GE(found[i].path_length, found[i].amplitude - 1e-12);
      EXPECT_EQ(found[i].index, static_cast<int>(i));
      EXPECT_FALSE(found[i].truncated);
      ++reaches;
    }
  }
  EXPECT_GE(reaches, 24);
}

TEST(Segmentation, ThresholdCrossingsOfAnExactMinimumJerkReach) {
  GenerateOptions o;
  o.kind = "reach";
  o.noise_sd = 0;
  const GeneratedTrial g = generate(o).front();
  const auto m = segment(exact(g), SegmentOptions{}).movements;
  ASSERT_EQ(m.size(), 1u);
  const double T = std::get<double>(g.parameters.at("T")), t0 = std::get<double>(g.parameters.at("t0"));
  // 30 τ²(1−τ)² / 1.875 = 0.05 at τ = 0.0593 (to the interpolation error at 200 Hz).
  EXPECT_NEAR((m[0].onset_t - t0) / T, 0.0593, 2e-3);
  EXPECT_NEAR((t0 + T - m[0].offset_t) / T, 0.0593, 2e-3);
  EXPECT_NEAR(m[0].peak_speed_t, t0 + T / 2, 0.5 / o.rate_hz);
  EXPECT_NEAR(m[0].peak_speed, 1.875 * std::get<double>(g.parameters.at("L")) / T, 1e-3);
}

TEST(Segmentation, FlatTrialHasNoMovements) {
  Kinematics k;
  k.t = Eigen::VectorXd::LinSpaced(400, 0, 1.995);
  for (auto& v : k.value) v = Eigen::MatrixXd::Zero(400, 2);
  k.value[1].col(0).setConstant(1e-4);  // slow drift, well below min_peak_speed
  const auto result = segment(k, SegmentOptions{});
  EXPECT_TRUE(result.movements.empty());
}

TEST(Segmentation, MovementCutByTheEndIsTruncated) {
  GenerateOptions o;
  o.kind = "reach";
  o.noise_sd = 0;
  GeneratedTrial g = generate(o).front();
  Kinematics k = exact(g);
  const Eigen::Index keep = k.t.size() * 55 / 100;  // ends just after the peak
  k.t.conservativeResize(keep);
  for (auto& v : k.value) v.conservativeResize(keep, Eigen::NoChange);
  const auto m = segment(k, SegmentOptions{}).movements;
  ASSERT_EQ(m.size(), 1u);
  EXPECT_TRUE(m[0].truncated);
  EXPECT_DOUBLE_EQ(m[0].offset_t, k.t(keep - 1));
}

TEST(Segmentation, ShortRestMergesAndShallowRestMerges) {
  // Two exact reaches, the second starting as the first ends: their 5% crossings leave a rest
  // of 0.06 s, which min_rest = 0.1 s merges.
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(401, 0, 2);
  MinimumJerkReach a{Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.1), 0.2, 0.5};
  MinimumJerkReach b{Eigen::VectorXd::Zero(1), Eigen::VectorXd::Constant(1, 0.1), 0.7, 0.5};
  Kinematics k;
  k.t = t;
  for (int order = 0; order < 6; ++order) k.value[static_cast<size_t>(order)] = evaluate(a, t, order) + evaluate(b, t, order);
  SegmentOptions o;
  o.min_rest = 0.1;
  EXPECT_EQ(segment(k, o).movements.size(), 1u);
  o.min_rest = 0.0;
  o.hysteresis = 0.0;
  EXPECT_EQ(segment(k, o).movements.size(), 2u);
}

TEST(Segmentation, MaccRuleGivesTwiceOnsetToPeak) {
  GenerateOptions o;
  o.kind = "macc";
  o.noise_sd = 0;
  const GeneratedTrial g = generate(o).front();
  SegmentOptions s;
  s.method = "macc";
  const auto m = segment(exact(g), s).movements;
  ASSERT_EQ(m.size(), 1u);
  const double T = std::get<double>(g.parameters.at("T")), t0 = std::get<double>(g.parameters.at("t0"));
  EXPECT_NEAR(m[0].onset_t, t0, 1.01 / o.rate_hz);  // the first sample moving with u t ≥ 0
  EXPECT_NEAR(m[0].duration(), T, 2.0 / o.rate_hz);
  EXPECT_NEAR(m[0].duration(), 2 * (m[0].peak_speed_t - m[0].onset_t), 1e-12);
  EXPECT_EQ(m[0].method, "macc");
}

TEST(Segmentation, TrialWindowFromOptions) {
  GenerateOptions o;
  o.kind = "reach";
  const GeneratedTrial g = generate(o).front();
  SegmentOptions s;
  s.method = "trial";
  EXPECT_EQ(segment(exact(g), s).movements.front().onset_t, g.trial.t(0));
  s.window_start = 0.2;
  s.window_stop = 0.9;
  const auto m = segment(exact(g), s).movements;
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].onset_t, 0.2);
  EXPECT_EQ(m[0].offset_t, 0.9);
  s.window_start = 50;
  s.window_stop = 60;
  EXPECT_THROW(segment(exact(g), s), InputError);
}

// Given windows are the movements, described from the trajectory as the other rules' are:
// amplitude between the positions at the window's ends, the peak speed inside it.
TEST(Segmentation, GivenWindowsAreTheMovements) {
  GenerateOptions o;
  o.kind = "recording";
  o.movements = 3;
  const GeneratedTrial g = generate(o).front();
  const Kinematics k = exact(g);
  SegmentOptions s;
  s.method = "windows";
  s.windows_label = "pen";
  for (auto it = g.movements.rbegin(); it != g.movements.rend(); ++it) s.windows.emplace_back(it->onset_t, it->offset_t);
  s.windows.emplace_back(k.t(k.t.size() - 1) + 1, k.t(k.t.size() - 1) + 2);  // after the recording
  const SegmentationResult r = segment(k, s);
  ASSERT_EQ(r.movements.size(), g.movements.size());
  EXPECT_EQ(r.rejected_unsupported, 1);
  for (size_t i = 0; i < g.movements.size(); ++i) {
    const Movement& m = r.movements[i];
    EXPECT_EQ(m.index, static_cast<int>(i));
    EXPECT_EQ(m.method, "pen");
    EXPECT_EQ(m.onset_t, g.movements[i].onset_t);
    EXPECT_EQ(m.offset_t, g.movements[i].offset_t);
    EXPECT_NEAR(m.amplitude, g.movements[i].amplitude, 1e-6 * g.movements[i].amplitude);
    EXPECT_FALSE(m.truncated);
  }
  // A window reaching beyond the recording is cut to it and marked truncated.
  s.windows = {{k.t(0) - 1, g.movements[0].offset_t}};
  const Movement cut = segment(k, s).movements.at(0);
  EXPECT_EQ(cut.onset_t, k.t(0));
  EXPECT_TRUE(cut.truncated);
  s.windows = {{0.5, 0.5}};
  EXPECT_THROW(
      {
        try {
          s.validate();
        } catch (const OptionError& e) {
          EXPECT_STREQ(e.what(), "windows[0] = [0.5, 0.5] s: onset and offset must be finite with onset < offset");
          throw;
        }
      },
      OptionError);
  s.method = "speed";
  s.windows = {{0.1, 0.5}};
  EXPECT_THROW(s.validate(), OptionError);
}

// Method pen: one window per run of pen-down samples of the trial's pen_status channel, from
// the run's first sample to its last; a one-sample run has no duration and is counted short.
TEST(Segmentation, PenStrokesAreTheRunsOfPenDownSamples) {
  GenerateOptions o;
  o.kind = "recording";
  o.movements = 3;
  const GeneratedTrial g = generate(o).front();
  Trial trial = g.trial;
  const Eigen::Index n = trial.samples();
  ASSERT_GT(n, 100);
  // Down over samples [10, 40] (sample 25 with status 2, which counts as down), [43, 43] (a
  // tap) and [60, n − 1] (to the end); up elsewhere.
  Eigen::VectorXd pen = Eigen::VectorXd::Zero(n);
  pen.segment(10, 31).setOnes();
  pen(25) = 2;
  pen(43) = 1;
  pen.segment(60, n - 60).setOnes();
  trial.channels = {{"pressure", "device", {}, Eigen::VectorXd::Zero(n)}, {"pen_status", "", {}, pen}};
  EXPECT_EQ(default_segment_method(trial), "pen");
  SegmentOptions s;
  s.method = "pen";
  const SegmentOptions got = segmentation_for_trial(s, trial);
  EXPECT_EQ(got.method, "windows");
  EXPECT_EQ(got.windows_label, "pen");
  ASSERT_EQ(got.windows.size(), 2u);
  EXPECT_EQ(got.windows[0], std::make_pair(trial.t(10), trial.t(40)));
  EXPECT_EQ(got.windows[1], std::make_pair(trial.t(60), trial.t(n - 1)));
  EXPECT_EQ(got.single_sample_strokes, 1);
  const SegmentationResult r = segment(exact(g), got);
  ASSERT_EQ(r.movements.size(), 2u);
  EXPECT_EQ(r.rejected_short, 1);
  EXPECT_EQ(r.movements[0].onset_t, trial.t(10));
  EXPECT_EQ(r.movements[0].offset_t, trial.t(40));
  EXPECT_EQ(r.movements[1].offset_t, trial.t(n - 1));
  for (const Movement& m : r.movements) EXPECT_EQ(m.method, "pen");
  // The pen channel at its own times: the windows are at those times.
  Trial own = trial;
  own.channels[1].t = (trial.t.array() + 0.25).matrix();
  EXPECT_EQ(segmentation_for_trial(s, own).windows[0].first, trial.t(10) + 0.25);
  // segment() itself takes the windows, not the method.
  EXPECT_THROW(segment(exact(g), s), OptionError);
}

TEST(Segmentation, PenWithoutAPenStatusChannelNamesTheTrial) {
  GenerateOptions o;
  o.kind = "reach";
  Trial trial = generate(o).front().trial;
  trial.subject = "S1";
  trial.id = "reach";
  EXPECT_EQ(default_segment_method(trial), "speed");
  SegmentOptions s;
  s.method = "pen";
  try {
    segmentation_for_trial(s, trial);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "S1/reach: segment method pen needs a pen_status channel (an SVC recording); the trial has no channels");
  }
  trial.channels = {{"pressure", "device", {}, Eigen::VectorXd::Zero(trial.samples())}};
  try {
    segmentation_for_trial(s, trial);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "S1/reach: segment method pen needs a pen_status channel (an SVC recording); the trial has channels pressure");
  }
}

// events:START,END: each START event to the next END event after it are one window; starts
// replaced by a later start, ends without a start and a start left open are counted.
TEST(Segmentation, EventPairsAreTheWindows) {
  GenerateOptions o;
  o.kind = "recording";
  o.movements = 3;
  const GeneratedTrial g = generate(o).front();
  const Kinematics k = exact(g);
  Trial trial = g.trial;
  const auto& mv = g.movements;
  trial.events = {{mv[2].onset_t, 0, "Left Go"},   {mv[0].onset_t, 0, "Left Go"}, {mv[0].offset_t, 0, "Left Stop"},
                  {mv[1].onset_t - 0.01, 0, "Left Go"}, {mv[1].onset_t, 0, "Left Go"}, {mv[1].offset_t, 0, "Left Stop"},
                  {mv[1].offset_t + 0.01, 0, "Left Stop"}, {mv[2].offset_t, 0, "Left Stop"}, {k.t(0) - 1, 0, "Right Go"}};
  SegmentOptions s;
  s.set_method("events: Left Go , Left Stop");
  EXPECT_EQ(s.method, "events");
  EXPECT_EQ(s.event_start, "Left Go");
  EXPECT_EQ(s.event_end, "Left Stop");
  EXPECT_EQ(s.method_spelling(), "events:Left Go,Left Stop");
  EXPECT_THROW(segment(k, s), OptionError);  // the windows come from a trial
  const SegmentOptions made = segmentation_for_trial(s, trial);
  EXPECT_EQ(made.method, "windows");
  EXPECT_EQ(made.windows_label, "events");
  // The start 0.01 s before movement 1's is replaced; the second stop after it has no start.
  EXPECT_EQ(made.unpaired_events, 2);
  const SegmentationResult r = segment(k, made);
  ASSERT_EQ(r.movements.size(), 3u);
  EXPECT_EQ(r.rejected_unsupported, 2);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(r.movements[i].method, "events");
    EXPECT_EQ(r.movements[i].onset_t, mv[i].onset_t);
    EXPECT_EQ(r.movements[i].offset_t, mv[i].offset_t);
  }
  // One label for both ends: consecutive events (foot strike to foot strike), none unpaired.
  s.set_method("events:Left Go,Left Go");
  const SegmentOptions cycles = segmentation_for_trial(s, trial);
  EXPECT_EQ(cycles.windows.size(), 3u);
  EXPECT_EQ(cycles.unpaired_events, 0);
  s.set_method("events:Right Go,Right Stop");
  try {
    segmentation_for_trial(s, trial);
    ADD_FAILURE() << "no pair";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), trial.label() + ": no event 'Right Go' followed by an event 'Right Stop'; its events are "
                                                     "'Right Go', 'Left Go', 'Left Stop'");
  }
  trial.events.clear();
  EXPECT_THROW(segmentation_for_trial(s, trial), InputError);
  EXPECT_THROW(s.set_method("events:Left Go"), OptionError);
  EXPECT_THROW(s.set_method("events:A,B,C"), OptionError);
}

TEST(Segmentation, OptionsNameTheFieldAndRule) {
  auto message = [](SegmentOptions o) {
    try {
      o.validate();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  SegmentOptions o;
  o.threshold = 1.5;
  EXPECT_EQ(message(o), "threshold = 1.5: must be in (0, 1)");
  o = SegmentOptions{};
  o.method = "peaks";
  EXPECT_EQ(message(o), "method = 'peaks': must be speed, macc, trial, windows, pen or events:START,END");
  o = SegmentOptions{};
  o.min_rest = -1;
  EXPECT_EQ(message(o), "min-rest = -1: must be ≥ 0 s");
}

TEST(Segmentation, TableRoundTrip) {
  std::vector<Movement> m = {{0, 0.1, 0.6, 0.35, 1.2, 0.3, 0.31, "speed", false},
                             {1, 1.0, 1.4, 1.2, 0.8, 0.2, 0.2, "speed", true}};
  const Table table = movements_table(m);
  // The duration column is offset − onset, and reading derives it again from them.
  EXPECT_EQ(table.numbers("duration"), (std::vector<double>{0.6 - 0.1, 1.4 - 1.0}));
  const auto back = movements_from_table(table);
  ASSERT_EQ(back.size(), 2u);
  EXPECT_EQ(back[0].duration(), 0.6 - 0.1);
  EXPECT_EQ(back[1].offset_t, 1.4);
  EXPECT_EQ(back[1].method, "speed");
  EXPECT_TRUE(back[1].truncated);
}

}  // namespace
}  // namespace motionkit
