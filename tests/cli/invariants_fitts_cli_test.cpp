// End-to-end tests of `motionkit invariants` and `motionkit fitts`, and of the mouse-log
// converter in datasets/ on the real AIF-Pointing data.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;
using test::trial_named;

TEST(CliInvariants, WritesTheTableAndTheSeries) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv --trials 2 --noise-sd 0.0002", dir.path()).exit_code, 0);
  const auto r = run_motionkit("invariants r.csv -o inv.h5 --series", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(last_line(r.out), "invariants of 2 movements");
  const auto table = read_trial_table(dir / "inv.h5", trial_named("S01", "reach001"), "invariants");
  ASSERT_TRUE(table && table->rows() == 1);
  for (const char* c : {"index", "D3_mean", "D3_cv", "G5_cv", "G3_cv", "G1_cv", "A2", "A3", "T_measured", "T_eq18_jerk",
                        "T_eq18_r5", "T_eq19_A2", "T_eq19_A3", "T_eq23", "T_eq20", "power_law_exponent", "power_law_r2",
                        "sparc", "ldlj", "ldlj_jerk", "lambda"}) {
    EXPECT_TRUE(table->has(c)) << c;
  }
  EXPECT_NEAR(table->numbers("T_eq19_A2")[0] / table->numbers("T_measured")[0], 1.0, 0.03);
  EXPECT_LT(table->numbers("sparc")[0], 0);
  const auto stages = inspect_results(dir / "inv.h5").trials[0].stages;
  EXPECT_NE(std::find(stages.begin(), stages.end(), "invariant_series"), stages.end());
}

TEST(CliInvariants, MetricsSmoothingIsChosenAndChecked) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv --trials 1 --noise-sd 0.0002", dir.path()).exit_code, 0);
  // A 0.2 mm-noise minimum-jerk reach. SPARC hardly depends on the smoothing; LDLJ does: the
  // default (JA at the automatic velocity λ) gives the model's −ln(720 / 1.875²) = −5.32 as the
  // noise allows, a fixed 10 Hz cut-off lets the noise into d²v/dt² and lowers it.
  std::map<std::string, std::pair<double, double>> metrics;  // choice → (sparc, ldlj)
  for (const std::string choice : {"", "butterworth:10", "ja:10", "trial"}) {
    const std::string out = "m" + std::to_string(metrics.size()) + ".h5";
    const auto r = run_motionkit("invariants r.csv -o " + out + (choice.empty() ? "" : " --metrics-smoothing " + choice),
                                 dir.path());
    ASSERT_EQ(r.exit_code, 0) << choice << ": " << r.err;
    const auto table = read_trial_table(dir / out, trial_named("S01", "reach001"), "invariants");
    ASSERT_TRUE(table && table->rows() == 1);
    metrics[choice] = {table->numbers("sparc")[0], table->numbers("ldlj")[0]};
    EXPECT_LE(table->numbers("lambda")[0], 200.0) << choice;  // λ Δt ≤ 1 at 200 Hz
  }
  const double model = -std::log(720 / (1.875 * 1.875));
  EXPECT_NEAR(metrics[""].second, model, 0.1);
  EXPECT_LT(metrics["butterworth:10"].second, model - 0.3);
  EXPECT_LT(metrics["ja:10"].second, model - 0.3);
  for (const auto& [choice, m] : metrics) EXPECT_NEAR(m.first, metrics[""].first, 0.01) << choice;
  const auto bad = run_motionkit("invariants r.csv -o x.h5 --metrics-smoothing butterworth:0", dir.path());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(last_line(bad.err), "error: metrics-smoothing = 'butterworth:0': must be trial, ja:auto, ja:HZ or butterworth:HZ "
                                "(HZ the cutoff in Hz, a number > 0)");
  const auto ends = run_motionkit("invariants r.csv -o y.h5 --invariants-ends model", dir.path());
  EXPECT_EQ(last_line(ends.err), "error: invariants-ends = 'model': must be corrected or rest");
}

TEST(CliInvariants, ReachToGraspSparcAgreesWithAnIndependentButterworthReference) {
  // Issue 18 item 5: outward reaches of rtgData.txt, the default metrics smoothing against
  // bench/sparc_reference.py (SciPy butter(4, 10 Hz) + filtfilt, central differences, the
  // authors' SPARC re-implemented in Python) on the same windows: medians within 0.3.
  MOTIONKIT_REQUIRE_DATASET(rtg, "kinesis_reach_to_grasp/rtgData.txt");
  TempDir dir;
  dir.write("study.ini", "[import]\ninvalid-when = fingersOccluded=1\n");
  const auto r = run_motionkit("invariants '" + rtg.string() +
                                   "' --columns t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,"
                                   "subject=subjName --time-unit ms --unit mm --config study.ini -o rtg.h5",
                               dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string script = std::string(MOTIONKIT_TEST_DATA) + "/../../bench/sparc_reference.py";
  const std::string check = "cd '" + dir.path().string() + "' && /usr/bin/python3 '" + script + "' '" + rtg.string() +
                            "' rtg.h5 --max-median-diff 0.3 > ref.log";
  EXPECT_EQ(std::system(check.c_str()), 0);
  std::ifstream log(dir / "ref.log");
  std::string line;
  std::getline(log, line);
  EXPECT_EQ(line, "outward reaches: 45");
}

TEST(CliFitts, SyntheticSquareRootBlocksRecoverTheLaw) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate fitts -o f.csv --subjects 3 --trials 4 --amplitudes 0.08,0.16,0.32 "
                          "--widths 0.005,0.01,0.02,0.04 --law sqrt --fitts-a 0.2 --fitts-b 0.1 --mt-noise 0.03 "
                          "--noise-sd 0.0002",
                          dir.path())
                .exit_code,
            0);
  const auto r = run_motionkit("fitts f.csv --trials f.trials.csv -o fitts.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* subject : {"S01", "S02", "S03"}) {
    const auto t = read_subject_table(dir / "fitts.h5", subject, "fitts");
    ASSERT_TRUE(t.has_value()) << subject;
    const auto& model = t->strings("model");
    const auto a = t->numbers("a"), b = t->numbers("b"), r2 = t->numbers("r2"), n = t->numbers("n");
    ASSERT_EQ(model[2], "sqrt");
    // The 3% MT noise alone moves a by up to ≈ 4 SE (S02: a = 0.221 regressing the drawn MTs
    // themselves; 0.224 from the fitted movements), so a is checked against its SE.
    EXPECT_NEAR(a[2], 0.2, 4 * t->numbers("a_se")[2]) << subject;
    EXPECT_NEAR(b[2], 0.1, 0.01) << subject;
    EXPECT_GT(r2[2], r2[0]) << subject;
    EXPECT_GT(r2[2], r2[1]) << subject;
    EXPECT_EQ(n[2], 48);
    EXPECT_EQ(t->numbers("theory")[3], 720);
    EXPECT_TRUE(read_subject_table(dir / "fitts.h5", subject, "fitts_conditions").has_value());
  }
}

TEST(CliFitts, TrialsWithoutATargetWidthAreNamed) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv --trials 3", dir.path()).exit_code, 0);
  const auto r = run_motionkit("fitts r.csv -o f.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("S01/reach001: no metadata 'target_width' (see --trials)"), std::string::npos) << r.err;
  const auto bad = run_motionkit("fitts r.csv -o g.h5 --mt click", dir.path());
  EXPECT_EQ(last_line(bad.err), "error: mt = 'click': must be fit, threshold or column:NAME");
}

TEST(CliFitts, RealMousePointingPerParticipant) {
  MOTIONKIT_REQUIRE_DATASET(logs, "aif_pointing_mouse_fitts/user_data");
  TempDir dir;
  const std::string converter = std::string(MOTIONKIT_TEST_DATA) + "/../../datasets/convert_aif_pointing.py";
  const std::string convert = "cd '" + dir.path().string() + "' && /usr/bin/python3 '" + converter + "' '" +
                              logs.string() + "' mouse.csv > convert.log";
  ASSERT_EQ(std::system(convert.c_str()), 0);
  std::ifstream log(dir / "convert.log");
  std::string summary;
  std::getline(log, summary);
  EXPECT_NE(summary.find("1080 trials from 6 logs"), std::string::npos) << summary;
  EXPECT_TRUE(std::filesystem::exists(dir / "mouse.dropped.csv"));
  const auto r = run_motionkit("fitts mouse.csv --trials mouse.trials.csv --unit px --mt column:hit_t -o m.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const char* p : {"P1", "P2", "P3", "P4", "P5", "P6"}) {
    const auto t = read_subject_table(dir / "m.h5", p, "fitts");
    ASSERT_TRUE(t.has_value()) << p;
    EXPECT_EQ(t->strings("model")[0], "shannon");
    EXPECT_GT(t->numbers("b")[0], 0) << p;
    EXPECT_GE(t->numbers("n")[0], 170) << p;
    EXPECT_NE(r.out.find(std::string(p) + ": MT = "), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace motionkit
