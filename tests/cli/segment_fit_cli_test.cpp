// End-to-end tests of `motionkit segment` and `motionkit fit`: tables, reuse of a results
// file's stages, flat and bad trials, thread-count independence and the real reach-to-grasp
// recording.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>

#include "motionkit/io/results.hpp"
#include "motionkit/segmentation/segmentation.hpp"
#include "support/c3d_writer.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;
using test::trial_named;

const char* kRecording =
    "generate recording -o rec.csv --trials 2 --noise-sd 0.0003 --movements 4 --movements-max 8 --duration 0.3 "
    "--duration-max 0.8 --amplitude 0.05 --amplitude-max 0.25 --rest 0.25 --rest-max 0.8 --models mixed "
    "--jerk-limit 34 --jerk-limit-max 60 --seed 77";

bool have_h5py() { return std::system("/usr/bin/python3 -c 'import h5py, pandas' >/dev/null 2>&1") == 0; }

// A C3D file of two 150 mm reaches (minimum jerk, 200 Hz) with EVENT pairs around them and
// one more stop event: --segment-method events:... gives the two reaches and counts the stop.
TEST(CliSegment, C3dEventPairsAreTheMovements) {
  test::C3dSpec spec;
  spec.float_storage = true;
  spec.rate_hz = 200;
  spec.labels = {"HAND"};
  Eigen::MatrixXd xyz = Eigen::MatrixXd::Zero(600, 3);
  const double reaches[2][2] = {{0.5, 1.1}, {1.8, 2.4}};
  for (Eigen::Index i = 0; i < 600; ++i) {
    const double t = i / 200.0;
    double x = 0;
    for (const auto& r : reaches) {
      const double u = std::clamp((t - r[0]) / (r[1] - r[0]), 0.0, 1.0);
      x += 150 * (10 * std::pow(u, 3) - 15 * std::pow(u, 4) + 6 * std::pow(u, 5));
    }
    xyz.row(i) << x, 200, 0;
  }
  spec.coordinates = {xyz};
  spec.analog_labels = {"FZ1"};
  spec.analog_units = {"N"};
  spec.analog_scale = {0.5};
  spec.analog_offset = {0};
  spec.analog_ratio = 2;
  spec.analog_raw = Eigen::MatrixXd::Constant(1200, 1, 40);
  spec.events = {{0.5, "Left", "Go", ""}, {1.1, "Left", "Stop", ""}, {1.8, "Left", "Go", ""},
                 {2.4, "Left", "Stop", ""}, {2.8, "Left", "Stop", ""}};
  TempDir dir;
  dir.write("reach.c3d", test::make_c3d(spec));
  const auto r = run_motionkit("run reach.c3d --analog FZ1 --segment-method 'events:Left Go,Left Stop' -o out.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Trial trial = trial_named("subject", "reach_HAND");
  const auto movements = read_trial_table(dir / "out.h5", trial, "movements");
  ASSERT_TRUE(movements.has_value());
  ASSERT_EQ(movements->rows(), 2u);
  for (size_t i = 0; i < 2; ++i) {
    EXPECT_EQ(movements->strings("method")[i], "events");
    EXPECT_NEAR(movements->numbers("onset_t")[i], reaches[i][0], 1e-6);
    EXPECT_NEAR(movements->numbers("offset_t")[i], reaches[i][1], 1e-6);
    EXPECT_NEAR(movements->numbers("amplitude")[i], 150.0, 0.5);  // mm, of the smoothed trajectory
  }
  const auto read = read_results(dir / "out.h5", {}).trials;
  ASSERT_EQ(read.size(), 1u);
  ASSERT_EQ(read[0].channels.size(), 1u);
  EXPECT_EQ(read[0].channels[0].values(0), 20.0);  // 40 × 0.5 N
  EXPECT_EQ(read[0].events.size(), 5u);
  if (!have_h5py()) GTEST_SKIP() << "python3-h5py not installed: rejected_unsupported not checked";
  dir.write("check.py",
            "import h5py\n"
            "m = h5py.File('out.h5')['subjects/subject/trials/reach_HAND/movements']\n"
            "assert m.attrs['rejected_unsupported'] == 1, m.attrs['rejected_unsupported']\n");
  EXPECT_EQ(std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 check.py").c_str()), 0);
}

TEST(CliSegment, WritesTheMovementsTableAndFitReusesIt) {
  TempDir dir;
  ASSERT_EQ(run_motionkit(kRecording, dir.path()).exit_code, 0);
  auto r = run_motionkit("segment rec.csv -o seg.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto truth = read_trial_table(dir / "rec.truth.h5", trial_named("S01", "recording001"), "truth/movements");
  const auto found = read_trial_table(dir / "seg.h5", trial_named("S01", "recording001"), "movements");
  ASSERT_TRUE(truth && found);
  EXPECT_EQ(found->rows(), truth->rows());
  EXPECT_EQ(inspect_results(dir / "seg.h5").trials[0].stages, (std::vector<std::string>{"movements", "quality", "smooth"}));
  // fit on the segmented file: smooth/ and movements are taken from it, not recomputed.
  r = run_motionkit("fit seg.h5 -o fit.h5 --threshold 0.2", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reused = read_trial_table(dir / "fit.h5", trial_named("S01", "recording001"), "movements");
  ASSERT_TRUE(reused.has_value());
  EXPECT_EQ(reused->numbers("onset_t"), found->numbers("onset_t"));
  for (const char* table : {"fits/minjerk", "fits/macc", "fits/submovements"}) {
    EXPECT_TRUE(read_trial_table(dir / "fit.h5", trial_named("S01", "recording001"), table).has_value()) << table;
  }
  // --resegment applies the new threshold.
  r = run_motionkit("fit seg.h5 -o fit2.h5 --threshold 0.2 --resegment --model minjerk", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto again = read_trial_table(dir / "fit2.h5", trial_named("S01", "recording001"), "movements");
  EXPECT_GT(again->numbers("onset_t")[0], found->numbers("onset_t")[0]);
  EXPECT_FALSE(read_trial_table(dir / "fit2.h5", trial_named("S01", "recording001"), "fits/macc").has_value());
}

TEST(CliFit, OutputIsIdenticalWhateverTheThreadCount) {
  TempDir dir;
  ASSERT_EQ(run_motionkit(kRecording, dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("fit rec.csv -o one.h5 --threads 1", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("fit rec.csv -o two.h5 --threads 2", dir.path()).exit_code, 0);
  for (const char* id : {"recording001", "recording002"}) {
    for (const char* table : {"movements", "fits/minjerk", "fits/macc", "fits/submovements"}) {
      const auto a = read_trial_table(dir / "one.h5", trial_named("S01", id), table);
      const auto b = read_trial_table(dir / "two.h5", trial_named("S01", id), table);
      ASSERT_TRUE(a && b) << table;
      for (const auto& name : a->names) {
        if (name == "method" || name == "better_model" || name == "message" || name == "reason" ||
            name == "stopped_by") {
          EXPECT_EQ(a->strings(name), b->strings(name)) << table << "." << name;
        } else {
          const auto x = a->numbers(name), y = b->numbers(name);
          ASSERT_EQ(x.size(), y.size());
          for (size_t i = 0; i < x.size(); ++i) {
            EXPECT_TRUE(x[i] == y[i] || (std::isnan(x[i]) && std::isnan(y[i]))) << table << "." << name << "[" << i << "]";
          }
        }
      }
    }
  }
}

TEST(CliFit, FlatTrialHasZeroMovementsAndBadTrialsAreNamed) {
  TempDir dir;
  std::string flat = "trial,t,x,y\n";
  for (int i = 0; i < 400; ++i) flat += "flat," + std::to_string(i * 0.005) + ",0.1,0.2\n";
  flat += "short,0,0,0\nshort,0.005,0,0\n";
  dir.write("flat.csv", flat);
  auto r = run_motionkit("fit flat.csv -o f.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("trial 'short'"), std::string::npos) << r.err;
  EXPECT_EQ(last_line(r.err), "processed 1 of 2 trials; 1 failed");
  const auto movements = read_trial_table(dir / "f.h5", trial_named("subject", "flat"), "movements");
  ASSERT_TRUE(movements.has_value());
  EXPECT_EQ(movements->rows(), 0u);
  const auto minjerk = read_trial_table(dir / "f.h5", trial_named("subject", "flat"), "fits/minjerk");
  ASSERT_TRUE(minjerk.has_value());
  EXPECT_EQ(minjerk->rows(), 0u);
}

TEST(CliFit, BadOptionsFailBeforeAnythingIsWritten) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv", dir.path()).exit_code, 0);
  auto r = run_motionkit("fit r.csv -o f.h5 --model minjerk,spline", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: model = 'spline': must be minjerk, macc or submovements");
  r = run_motionkit("segment r.csv -o s.h5 --threshold 0", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: threshold = 0: must be in (0, 1)");
  EXPECT_FALSE(std::filesystem::exists(dir / "f.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir / "s.h5"));
}

TEST(CliFit, TruncatedMovementIsFlagged) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv --noise-sd 0.0002", dir.path()).exit_code, 0);
  // Keep the rest and about the first 40% of the reach (onset at 0.3 s, T ≈ 0.8 s): columns
  // subject, trial, t, x, y.
  std::string cut;
  {
    std::ifstream in(dir / "r.csv");
    std::string line;
    std::getline(in, line);
    cut = line + "\n";
    while (std::getline(in, line)) {
      const auto second = line.find(',', line.find(',') + 1);
      const double t = std::stod(line.substr(second + 1));
      if (t <= 0.6) cut += line + "\n";
    }
  }
  dir.write("cut.csv", cut);
  auto r = run_motionkit("segment cut.csv -o s.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto m = read_trial_table(dir / "s.h5", trial_named("S01", "reach001"), "movements");
  ASSERT_TRUE(m && m->rows() == 1);
  EXPECT_EQ(m->numbers("truncated")[0], 1);
}

TEST(CliFit, PandasReadsTheFitTables) {
  if (!have_h5py()) GTEST_SKIP() << "python3-h5py or python3-pandas not installed";
  TempDir dir;
  ASSERT_EQ(run_motionkit(kRecording, dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("fit rec.csv -o fit.h5", dir.path()).exit_code, 0);
  dir.write("check.py",
            "import h5py, pandas\n"
            "g = h5py.File('fit.h5')['subjects/S01/trials/recording001']\n"
            "m = pandas.DataFrame(g['movements'][()])\n"
            "mj = pandas.DataFrame(g['fits/minjerk'][()])\n"
            "mc = pandas.DataFrame(g['fits/macc'][()])\n"
            "sb = pandas.DataFrame(g['fits/submovements'][()])\n"
            "assert list(m.columns[:9]) == ['index','onset_t','offset_t','peak_speed_t','peak_speed','amplitude',"
            "'path_length','duration','method'], list(m.columns)\n"
            "assert len(mj) == len(m) == len(mc) and (mj['converged'] == 1).all()\n"
            "assert set(mc['better_model'].str.decode('ascii')) <= {'macc', 'mjc'}\n"
            "assert ((mc['u_norm'] > 24) & (mc['T'] > 0)).all()\n"
            "assert sb.groupby('movement')['K'].first().between(1, 4).all()\n"
            "print('ok')\n");
  EXPECT_EQ(std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 check.py").c_str()), 0);
}

TEST(CliFit, ReachToGraspOutwardReachesAreFoundAndFitted) {
  MOTIONKIT_REQUIRE_DATASET(rtg, "kinesis_reach_to_grasp/rtgData.txt");
  TempDir dir;
  const auto r = run_motionkit("fit '" + rtg.string() +
                                   "' --columns t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,"
                                   "subject=subjName --time-unit ms --unit mm -o rtg.h5 --model minjerk",
                               dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadResult trials = read_results(dir / "rtg.h5", {});
  ASSERT_EQ(trials.trials.size(), 45u);
  int good = 0;
  for (const Trial& trial : trials.trials) {
    const auto m = movements_from_table(*read_trial_table(dir / "rtg.h5", trial, "movements"));
    const auto fits = *read_trial_table(dir / "rtg.h5", trial, "fits/minjerk");
    // The outward reach (~40 cm) as one movement, the return as at most one more; smaller
    // movements during the hold (grasp adjustments) are allowed.
    std::vector<size_t> large;
    for (size_t i = 0; i < m.size(); ++i) {
      if (m[i].amplitude > 250) large.push_back(i);
    }
    if (!large.empty() && large.size() <= 2 && fits.numbers("converged")[large[0]] == 1) ++good;
  }
  EXPECT_GE(good, 40);
}

}  // namespace
}  // namespace motionkit
