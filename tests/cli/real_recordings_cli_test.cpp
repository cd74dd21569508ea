// Real recordings from ../shared/datasets through `motionkit run` (docs/data-quality.md): no
// smoothed value where the data give no support, peak speeds a low-pass filter of the observed
// stretches confirms, held values and invalid rows of the reach-to-grasp file taken out, and
// no movement of the event-driven mouse logs starting before the cursor reports a change.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "motionkit/io/results.hpp"
#include "motionkit/smoothing/baselines.hpp"
#include "motionkit/smoothing/smoother.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

namespace fs = std::filesystem;
using test::run_motionkit;
using test::TempDir;

// The largest speed of a 6 Hz, 4th-order Butterworth (zero-phase) over the observed stretches
// of at least 30 samples, central differences, 5 samples left out at each stretch's ends.
double butterworth_peak_speed(const Trial& trial) {
  double best = 0;
  Eigen::Index i = 0;
  const Eigen::Index n = trial.samples();
  while (i < n) {
    while (i < n && !trial.positions.row(i).allFinite()) ++i;
    Eigen::Index j = i;
    while (j < n && trial.positions.row(j).allFinite()) ++j;
    if (j - i >= 30) {
      ButterworthOptions o;
      o.cutoff_hz = 6;
      const Kinematics k = butterworth_smooth(trial.t.segment(i, j - i), trial.positions.middleRows(i, j - i), o);
      best = std::max(best, k.value[1].middleRows(5, j - i - 10).rowwise().norm().maxCoeff());
    }
    i = j;
  }
  return best;
}

// Every trial with a smooth/ in `results`: outputs NaN exactly where smooth/support is 0, and
// the smoothed peak speed within a factor 1.5 of the Butterworth estimate (the observed samples
// minus those the quality step removed).
void expect_supported_and_plausible(const fs::path& results, size_t& checked) {
  for (const Trial& trial : read_results(results, {}).trials) {
    const auto k = read_trial_kinematics(results, trial);
    if (!k) continue;  // a trial without data (every sample missing) fails; it is in /summary/failures
    const auto support = read_trial_flags(results, trial, "smooth/support");
    const auto flags = read_trial_flags(results, trial, "quality/flags");
    ASSERT_TRUE(support && flags) << trial.label();
    ASSERT_EQ(support->size(), static_cast<size_t>(trial.samples()));
    for (Eigen::Index i = 0; i < trial.samples(); ++i) {
      const bool supported = (*support)[static_cast<size_t>(i)] != kSupportNone;
      for (size_t order = 0; order < 6; ++order) {
        ASSERT_EQ(k->value[order].row(i).allFinite(), supported) << trial.label() << " order " << order << " sample " << i;
      }
      // Support only between observed samples.
      if ((*support)[static_cast<size_t>(i)] == kSupportObserved) {
        EXPECT_TRUE(trial.positions.row(i).allFinite() && (*flags)[static_cast<size_t>(i)] == 0) << trial.label() << " " << i;
      }
    }
    Trial kept = trial;
    for (Eigen::Index i = 0; i < trial.samples(); ++i) {
      if ((*flags)[static_cast<size_t>(i)]) kept.positions.row(i).setConstant(NAN);
    }
    const double reference = butterworth_peak_speed(kept);
    if (!(reference > 0)) continue;
    const double peak = k->value[1].rowwise().norm().array().isFinite().select(k->value[1].rowwise().norm().array(), 0).maxCoeff();
    EXPECT_LT(peak, 1.5 * reference) << trial.label();
    EXPECT_GT(peak, reference / 1.5) << trial.label();
    ++checked;
  }
}

TEST(RealRecordings, EveryMarkerOfTheGaitTrcIsSmoothedOnlyWhereObserved) {
  MOTIONKIT_REQUIRE_DATASET(gait, "btkdata_c3d_trc_samples/TRCSamples/Gait.trc");
  TempDir dir;
  const auto r = run_motionkit("run '" + gait.string() + "' -o gait.h5 --threads 2", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;  // the markers without a sample fail; the others are written
  size_t checked = 0;
  expect_supported_and_plausible(dir / "gait.h5", checked);
  EXPECT_EQ(checked, 33u);
  // R.Wrist is missing for the first 1.59 s: nothing there, and no movement there.
  for (const Trial& t : read_results(dir / "gait.h5", {}).trials) {
    if (t.id != "Gait_R.Wrist") continue;
    const auto movements = read_trial_table(dir / "gait.h5", t, "movements");
    ASSERT_TRUE(movements.has_value());
    for (double onset : movements->numbers("onset_t")) EXPECT_GE(onset, 1.59 - 1e-9);
  }
}

TEST(RealRecordings, EveryMarkerOfTheType1C3dIsSmoothedOnlyWhereObserved) {
  MOTIONKIT_REQUIRE_DATASET(c3d, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample28/type1.C3D");
  TempDir dir;
  const auto r = run_motionkit("run '" + c3d.string() + "' -o c3d.h5 --threads 2", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  size_t checked = 0;
  expect_supported_and_plausible(dir / "c3d.h5", checked);
  EXPECT_EQ(checked, 28u);
}

// The KINARM file's events STAY_CENTRE (0 s) and TARGET_ON (1.614 s) make the one movement of
// --segment-method events:...; the analog channels asked for are kept in the results file.
TEST(RealRecordings, KinarmEventsDriveSegmentationAndAnalogChannelsAreKept) {
  MOTIONKIT_REQUIRE_DATASET(c3d, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample22/BKINtechnologies.c3d");
  TempDir dir;
  const auto r = run_motionkit("run '" + c3d.string() +
                                   "' --marker Right_Hand --analog 'Right_L1Ang, Right_M1TorCMD' "
                                   "--segment-method 'events:STAY_CENTRE,TARGET_ON' -o out.h5 --threads 1",
                               dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto trials = read_results(dir / "out.h5", {}).trials;
  ASSERT_EQ(trials.size(), 1u);
  const Trial& hand = trials[0];
  ASSERT_EQ(hand.channels.size(), 2u);
  EXPECT_EQ(hand.channels[1].name, "Right_M1TorCMD");
  EXPECT_EQ(hand.channels[1].unit, "Nm");
  EXPECT_EQ(hand.channels[0].values.size(), 5065);
  ASSERT_EQ(hand.events.size(), 2u);
  const auto movements = read_trial_table(dir / "out.h5", hand, "movements");
  ASSERT_TRUE(movements.has_value());
  ASSERT_EQ(movements->rows(), 1u);
  EXPECT_EQ(movements->strings("method")[0], "events");
  EXPECT_EQ(movements->numbers("onset_t")[0], 0.0);
  EXPECT_NEAR(movements->numbers("offset_t")[0], 1.614, 1e-6);

  const auto unknown = run_motionkit("import '" + c3d.string() + "' --marker Right_Hand --analog Right_L9Ang -o bad.h5", dir.path());
  EXPECT_NE(unknown.exit_code, 0);
  EXPECT_NE(unknown.err.find("no analog channel 'Right_L9Ang'; analog channels are: Right_L1Acc, Right_L1Ang"), std::string::npos)
      << unknown.err;
  const auto unpaired = run_motionkit("run '" + c3d.string() + "' --marker Right_Hand --segment-method 'events:TARGET_ON,STAY_CENTRE' -o none.h5",
                                      dir.path());
  EXPECT_NE(unpaired.exit_code, 0);
  EXPECT_NE(unpaired.err.find("no event 'TARGET_ON' followed by an event 'STAY_CENTRE'; its events are 'STAY_CENTRE', 'TARGET_ON'"),
            std::string::npos)
      << unpaired.err;
}

TEST(RealRecordings, ReachToGraspHeldValuesAndOcclusionsNeverBecomeMovements) {
  MOTIONKIT_REQUIRE_DATASET(rtg, "kinesis_reach_to_grasp/rtgData.txt");
  TempDir dir;
  const std::string columns =
      " --columns t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,subject=subjName --time-unit ms --unit mm";
  dir.write("study.ini", "[import]\ninvalid-when = fingersOccluded=1\n");
  for (const std::string& validity : {std::string(), std::string(" --config study.ini")}) {
    const auto r = run_motionkit("run '" + rtg.string() + "'" + columns + validity + " -o out.h5 --force", dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto movements = read_table(dir / "out.h5", "summary/movements");
    const auto trials = read_table(dir / "out.h5", "summary/trials");
    ASSERT_TRUE(movements && trials);
    double fastest = 0, shortest = INFINITY;
    for (double v : movements->numbers("peak_speed")) fastest = std::max(fastest, v);
    for (double v : movements->numbers("minjerk_T")) shortest = std::min(shortest, v);
    EXPECT_LT(fastest, 2000.0) << validity;  // mm/s: a hand reaching, not a marker jumping
    EXPECT_GT(shortest, 0.1) << validity;
    double held = 0, invalid = 0;
    for (double v : trials->numbers("held")) held += v;
    for (double v : trials->numbers("invalid")) invalid += v;
    if (validity.empty()) {
      EXPECT_EQ(invalid, 0);
      EXPECT_GE(held, 700);  // of the 775 occluded rows, each run of which starts with the last real sample
    } else {
      EXPECT_EQ(invalid, 775);
    }
    // Most trials are one reach and one return.
    std::map<std::string, int> per_trial;
    for (const auto& id : movements->strings("trial")) ++per_trial[id];
    int two = 0;
    for (const auto& [id, count] : per_trial) two += count == 2;
    EXPECT_GE(two, 33) << validity;
    // Fits stay on their movement (issue 18): a valid fit's T within 2 × the segment's
    // duration and t0 within the segment ± half its duration; an invalid one leaves no estimate
    // in the summary, no better model, and is counted per subject.
    const auto duration = movements->numbers("duration"), onset = movements->numbers("onset_t"),
               offset = movements->numbers("offset_t");
    const auto better = movements->strings("macc_better_model");
    double invalid_minjerk = 0, invalid_macc = 0;
    for (const char* model : {"minjerk", "macc"}) {
      const std::string p = std::string(model) + "_";
      const auto valid = movements->numbers(p + "valid"), T = movements->numbers(p + "T"), t0 = movements->numbers(p + "t0");
      for (size_t i = 0; i < valid.size(); ++i) {
        if (valid[i] == 1) {
          EXPECT_LE(T[i], 2 * duration[i]) << model << " row " << i;
          EXPECT_GE(t0[i], onset[i] - duration[i] / 2) << model << " row " << i;
          EXPECT_LE(t0[i], offset[i] + duration[i] / 2) << model << " row " << i;
        } else {
          EXPECT_TRUE(std::isnan(T[i]) && std::isnan(t0[i])) << model << " row " << i;
          if (std::string(model) == "macc") EXPECT_EQ(better[i], "none") << "row " << i;
          (std::string(model) == "macc" ? invalid_macc : invalid_minjerk) += 1;
        }
      }
    }
    const auto subjects = read_table(dir / "out.h5", "summary/subjects");
    ASSERT_TRUE(subjects);
    EXPECT_EQ(subjects->numbers("invalid_minjerk_fits")[0], invalid_minjerk);
    EXPECT_EQ(subjects->numbers("invalid_macc_fits")[0], invalid_macc);
    EXPECT_FALSE(subjects->has("median_minjerk_valid"));
  }
  const auto info = run_motionkit("info '" + rtg.string() + "'" + columns + " --invalid-when fingersOccluded=1", dir.path());
  EXPECT_NE(info.out.find("775 invalid"), std::string::npos) << info.out;
}

TEST(RealRecordings, MouseLogsAreEventDrivenAndNoOnsetPrecedesTheFirstCursorEvent) {
  MOTIONKIT_REQUIRE_DATASET(logs, "aif_pointing_mouse_fitts/user_data");
  TempDir dir;
  // One participant's log keeps the test short; the converter reads a folder of logs.
  fs::create_directories(dir / "logs");
  for (const auto& e : fs::directory_iterator(logs)) {
    if (e.path().filename().string().rfind("P1_", 0) == 0) fs::copy_file(e.path(), dir / "logs" / e.path().filename());
  }
  ASSERT_EQ(std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 '" MOTIONKIT_SOURCE_DIR
                         "/datasets/convert_aif_pointing.py' logs mouse.csv > /dev/null")
                            .c_str()),
            0);
  const auto r = run_motionkit("run mouse.csv --trials mouse.trials.csv --unit px --mt column:hit_t -o mouse.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t trials = 0, with_movements = 0;
  for (const Trial& t : read_results(dir / "mouse.h5", {}).trials) {
    ++trials;
    const auto k = read_trial_kinematics(dir / "mouse.h5", t);
    ASSERT_TRUE(k.has_value());
    // The sample-and-hold grid at the browser's ≈ 60 Hz (1 / the trial's median step).
    const double rate = 1.0 / (k->t(1) - k->t(0));
    EXPECT_GT(rate, 55) << t.label();
    EXPECT_LT(rate, 65) << t.label();
    EXPECT_NEAR(k->t(k->t.size() - 1) - k->t(k->t.size() - 2), 1.0 / rate, 1e-9);
    const auto movements = read_trial_table(dir / "mouse.h5", t, "movements");
    if (!movements || movements->rows() == 0) continue;
    ++with_movements;
    for (double onset : movements->numbers("onset_t")) EXPECT_GE(onset, t.t(1) - 1e-9) << t.label();
  }
  EXPECT_EQ(trials, 180u);
  EXPECT_GE(with_movements, 178u);
  const auto summary = read_table(dir / "mouse.h5", "summary/trials");
  ASSERT_TRUE(summary.has_value());
  for (double e : summary->numbers("events")) EXPECT_EQ(e, 1.0);
}

TEST(RealRecordings, ACsvWithoutTimesTakesTheRate) {
  TempDir dir;
  std::string csv = "x,y\n";
  for (int i = 0; i < 300; ++i) {
    const double s = std::clamp((i - 50) / 200.0, 0.0, 1.0);
    csv += std::to_string(0.1 * (10 * std::pow(s, 3) - 15 * std::pow(s, 4) + 6 * std::pow(s, 5))) + ",0\n";
  }
  dir.write("notime.csv", csv);
  auto r = run_motionkit("import notime.csv -o a.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("no time column"), std::string::npos);
  EXPECT_NE(r.err.find("--rate HZ"), std::string::npos);
  r = run_motionkit("import notime.csv -o a.h5 --rate 200 --start-time 1.5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Trial t = read_results(dir / "a.h5", {}).trials.front();
  EXPECT_DOUBLE_EQ(t.t(0), 1.5);
  EXPECT_DOUBLE_EQ(t.t(299), 1.5 + 299 / 200.0);
  r = run_motionkit("run notime.csv -o b.h5 --rate 200", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto movements = read_table(dir / "b.h5", "summary/movements");
  ASSERT_TRUE(movements.has_value());
  EXPECT_EQ(movements->rows(), 1u);
}

}  // namespace
}  // namespace motionkit
