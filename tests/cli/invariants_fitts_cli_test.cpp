// End-to-end tests of `motionkit invariants` and `motionkit fitts`, and of the mouse-log
// converter in datasets/ on the real AIF-Pointing data.

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;
using test::trial_named;
namespace fs = std::filesystem;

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
  const auto r = run_motionkit("fitts f.csv --trials f.trials.csv -o fitts.h5 --id nominal --fit-on trials", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::vector<double> ratio;
  for (const char* subject : {"S01", "S02", "S03"}) {
    const auto t = read_subject_table(dir / "fitts.h5", subject, "fitts");
    ASSERT_TRUE(t.has_value()) << subject;
    const auto& model = t->strings("model");
    const auto a = t->numbers("a"), b = t->numbers("b"), r2 = t->numbers("r2"), n = t->numbers("n");
    ASSERT_EQ(model[2], "sqrt");
    EXPECT_EQ(t->strings("id")[2], "nominal");
    EXPECT_EQ(t->strings("on")[2], "trials");
    // The 3% MT noise alone moves a by up to ≈ 4 SE (S02: a = 0.221 regressing the drawn MTs
    // themselves; 0.224 from the fitted movements), so a is checked against its SE.
    EXPECT_NEAR(a[2], 0.2, 4 * t->numbers("a_se")[2]) << subject;
    EXPECT_NEAR(b[2], 0.1, 0.01) << subject;
    EXPECT_GT(r2[2], r2[0]) << subject;
    EXPECT_GT(r2[2], r2[1]) << subject;
    EXPECT_EQ(n[2], 48);
    EXPECT_EQ(t->numbers("theory")[3], 720);
    const auto c = read_subject_table(dir / "fitts.h5", subject, "fitts_conditions");
    ASSERT_TRUE(c.has_value());
    EXPECT_EQ(c->strings("endpoint")[0], "movement end");
    for (size_t i = 0; i < c->rows(); ++i) ratio.push_back(c->numbers("We")[i] / c->numbers("W")[i]);
  }
  // The generator scatters the endpoints with SD W / 4.133 along the task axis, so We / W is
  // s / σ of 4 trials (the movement's end against the sheet's target_x): mean 0.921 (c4), SD
  // 0.39 per condition, ± 0.065 over the 36.
  double mean = 0;
  for (double x : ratio) mean += x / static_cast<double>(ratio.size());
  EXPECT_NEAR(mean, 0.921, 0.2);
  // /summary/fitts: every subject's rows with the MT definition.
  const auto summary = read_table(dir / "fitts.h5", "summary/fitts");
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(summary->rows(), 3u * 7);
  EXPECT_EQ(summary->strings("mt")[0], "fit: minimum-jerk T");
  ASSERT_EQ(run_motionkit("export fitts.h5 --table fitts_conditions -o c.csv", dir.path()).exit_code, 0);
  std::ifstream csv(dir / "c.csv");
  std::string header;
  std::getline(csv, header);
  EXPECT_EQ(header, "subject,group,condition,A,W,ID,Ae,We,IDe,MT,MT_sd,throughput,n,misses,error_rate,endpoint");
}

TEST(CliFitts, TableOneRulesOnGeneratedSquareRootLawBlocks) {
  // MT = sqrt(L/W) exactly (a = 0, b = 1, L the reach's own distance), 0.1 mm position noise:
  // the four Table 1 slopes within 10% of 720, 120/7, 3600 and 42 (bench/RESULTS.md: within 0.3%).
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate fitts -o f.csv --subjects 1 --trials 4 --amplitudes 0.08,0.16,0.32 "
                          "--widths 0.005,0.01,0.02,0.04 --law sqrt --fitts-a 0 --fitts-b 1 --noise-sd 0.0001",
                          dir.path())
                .exit_code,
            0);
  ASSERT_EQ(run_motionkit("fitts f.csv --trials f.trials.csv -o f.h5", dir.path()).exit_code, 0);
  const auto t = read_subject_table(dir / "f.h5", "S01", "fitts");
  ASSERT_TRUE(t.has_value());
  int rules = 0;
  for (size_t i = 0; i < t->rows(); ++i) {
    const double theory = t->numbers("theory")[i];
    if (!std::isfinite(theory)) continue;
    ++rules;
    EXPECT_NEAR(t->numbers("b")[i] / theory, 1.0, 0.10) << t->strings("model")[i];
    EXPECT_GT(t->numbers("r2")[i], 0.95) << t->strings("model")[i];
  }
  EXPECT_EQ(rules, 4);
}

// Writes a trial-level table: 2 subjects × 2 instructions × 3 A × 2 W × 4 trials, 1-D
// coordinates, one miss per cell of subject S2's "fast" trials.
std::string trial_level_table() {
  std::string csv = "participant\tinstruction\tD\tW\tMT\tstart_x\ttarget_x\tend_x\thit\n";
  std::mt19937 rng(5);
  std::normal_distribution<double> n01(0, 1);
  for (const std::string subject : {"S1", "S2"}) {
    for (const std::string instruction : {"fast", "accurate"}) {
      for (double D : {100.0, 200.0, 400.0}) {
        for (double W : {10.0, 30.0}) {
          for (int r = 0; r < 4; ++r) {
            const double sign = r % 2 ? -1.0 : 1.0;
            const double start = 500 - sign * D / 2, target = 500 + sign * D / 2;
            const double spread = instruction == "fast" ? W / 3 : W / 5;
            double dx = spread * n01(rng);
            if (subject == "S2" && instruction == "fast" && r == 3) dx = W;  // a miss
            const double id = std::log2(D / W + 1);
            const double mt = (instruction == "fast" ? 0.2 : 0.35) + 0.15 * id + 0.03 * n01(rng);
            char line[256];
            std::snprintf(line, sizeof line, "%s\t%s\t%g\t%g\t%.6f\t%g\t%g\t%.4f\t%d\n", subject.c_str(),
                          instruction.c_str(), D, W, mt, start, target, target + sign * dx, std::abs(dx) <= W / 2);
            csv += line;
          }
        }
      }
    }
  }
  return csv;
}

TEST(CliFitts, TrialLevelTableRegressionsEqualNumpyLeastSquares) {
  TempDir dir;
  dir.write("trials.tsv", trial_level_table());
  const std::string columns = " --columns subject=participant,A=D --by instruction";
  for (const std::string mode : {"--id effective --fit-on means", "--id nominal --fit-on trials"}) {
    const auto r = run_motionkit("fitts --table trials.tsv -o f.h5 --force " + mode + columns, dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(run_motionkit("export f.h5 --table fitts -o fits.csv --force", dir.path()).exit_code, 0);
    // The same statistics from the table by numpy (ISO 9241-9 per condition; np.linalg.lstsq).
    const std::string script =
        "import numpy as np, pandas as pd, sys\n"
        "t = pd.read_csv('trials.tsv', sep='\\t')\n"
        "mode = sys.argv[1]\n"
        "fits = pd.read_csv('fits.csv')\n"
        "worst = 0\n"
        "for (s, g), d in list(t.groupby(['participant', 'instruction'])) + "
        "[((s, 'all'), d) for s, d in t.groupby('participant')]:\n"
        "  rows = []\n"
        "  for (D, W, i), c in d.groupby(['D', 'W', 'instruction']):\n"
        "    sign = np.sign(c.target_x - c.start_x)\n"
        "    dx = (c.end_x - c.target_x) * sign\n"
        "    ae = (abs(c.target_x - c.start_x) + dx).mean(); we = 4.133 * dx.std(ddof=1)\n"
        "    rows.append((np.log2(ae / we + 1), c.MT.mean(), c))\n"
        "  if mode == 'means':\n"
        "    x = np.array([r[0] for r in rows]); y = np.array([r[1] for r in rows])\n"
        "  else:\n"
        "    x = np.log2(d.D / d.W + 1).to_numpy(); y = d.MT.to_numpy()\n"
        "  X = np.column_stack([np.ones_like(x), x])\n"
        "  (a, b), rss, _, _ = np.linalg.lstsq(X, y, rcond=None)\n"
        "  r2 = 1 - rss[0] / ((y - y.mean())**2).sum()\n"
        "  row = fits[(fits.subject == s) & (fits.group == g) & (fits.model == 'shannon')]\n"
        "  assert len(row) == 1, (s, g)\n"
        "  assert int(row.n.iloc[0]) == len(x), (s, g)\n"
        "  worst = max(worst, abs(row.a.iloc[0] - a), abs(row.b.iloc[0] - b), abs(row.r2.iloc[0] - r2))\n"
        "print(worst)\n"
        "assert worst < 1e-9, worst\n";
    dir.write("check.py", script);
    const std::string command = "cd '" + dir.path().string() + "' && /usr/bin/python3 check.py " +
                                (mode.find("means") != std::string::npos ? "means" : "trials") + " > check.log 2>&1";
    const int status = std::system(command.c_str());
    std::ifstream check(dir / "check.log");
    EXPECT_EQ(status, 0) << std::string(std::istreambuf_iterator<char>(check), {});
  }
  // Misses: S2's fast trials have one per condition (2 of them inside W/2 by chance are not).
  const auto c = read_subject_table(dir / "f.h5", "S2", "fitts_conditions");
  ASSERT_TRUE(c.has_value());
  for (size_t i = 0; i < c->rows(); ++i) {
    if (c->strings("group")[i] != "fast") continue;
    EXPECT_GE(c->numbers("misses")[i], 1) << c->strings("condition")[i];
    EXPECT_NEAR(c->numbers("error_rate")[i], c->numbers("misses")[i] / 4, 1e-12);
  }
  const auto summary = read_table(dir / "f.h5", "summary/fitts_conditions");
  ASSERT_TRUE(summary.has_value());
  EXPECT_EQ(summary->rows(), 2u * 2 * 6);
}

TEST(CliFitts, RunAndFittsGroupTheSameWay) {
  // A sheet column `instruction` (the first two repetitions of a condition "a", the others "b"):
  // --by gives per subject one fit per instruction and one pooled, identical from run and fitts.
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate fitts -o f.csv --trials 4 --noise-sd 0.0003 --seed 6", dir.path()).exit_code, 0);
  std::ifstream in(dir / "f.trials.csv");
  std::string line, sheet;
  std::getline(in, line);
  sheet = line + ",instruction\n";
  for (int i = 0; std::getline(in, line); ++i) sheet += line + (i % 4 < 2 ? ",a\n" : ",b\n");
  dir.write("g.trials.csv", sheet);
  const std::string flags = " --trials g.trials.csv --by instruction";
  ASSERT_EQ(run_motionkit("fitts f.csv -o f.h5" + flags, dir.path()).exit_code, 0);
  const auto r = run_motionkit("run f.csv -o r.h5" + flags, dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto from_fitts = read_table(dir / "f.h5", "summary/fitts");
  const auto from_run = read_table(dir / "r.h5", "summary/fitts");
  ASSERT_TRUE(from_fitts && from_run);
  ASSERT_EQ(from_fitts->rows(), from_run->rows());
  std::map<std::string, double> n;
  for (size_t i = 0; i < from_fitts->rows(); ++i) {
    EXPECT_EQ(from_fitts->strings("group")[i], from_run->strings("group")[i]);
    const double b = from_fitts->numbers("b")[i], b_run = from_run->numbers("b")[i];
    if (std::isfinite(b)) EXPECT_DOUBLE_EQ(b, b_run) << from_fitts->strings("model")[i];
    if (from_fitts->strings("model")[i] == "shannon") n[from_fitts->strings("group")[i]] = from_fitts->numbers("n")[i];
  }
  EXPECT_EQ(n, (std::map<std::string, double>{{"a", 6}, {"b", 6}, {"all", 12}}));
  const auto conditions = read_table(dir / "r.h5", "summary/fitts_conditions");
  ASSERT_TRUE(conditions.has_value());
  EXPECT_EQ(conditions->rows(), 12u);
  // The choices are attributes of each subject's table (read as h5py would).
  dir.write("attrs.py",
            "import h5py\n"
            "a = h5py.File('r.h5')['subjects/S01/fitts'].attrs\n"
            "got = {k: (a[k].decode() if isinstance(a[k], bytes) else str(a[k])) for k in "
            "('by', 'id', 'fit_on', 'deviation', 'mt')}\n"
            "assert got == {'by': 'instruction', 'id': 'effective', 'fit_on': 'means', 'deviation': 'univariate', "
            "'mt': 'fit: minimum-jerk T'}, got\n");
  EXPECT_EQ(std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 attrs.py").c_str()), 0);
}

TEST(CliFitts, TheReportDrawsATableOnlyFileWithTheIdItsRegressionsUsed) {
  // Six subjects (the table's two, four copies): one panel per subject; the axis names the ID.
  TempDir dir;
  std::string table = trial_level_table();
  std::string more;
  std::stringstream lines(table);
  std::string line;
  std::getline(lines, line);
  while (std::getline(lines, line)) {
    for (const char* copy : {"c", "d"}) more += line.substr(0, 2) + copy + line.substr(2) + "\n";
  }
  dir.write("trials.tsv", table + more);
  ASSERT_EQ(run_motionkit("fitts --table trials.tsv -o f.h5 --columns subject=participant,A=D", dir.path()).exit_code, 0);
  auto r = run_motionkit("report f.h5 -o report", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::ifstream in(dir / "report" / "index.html");
  const std::string html((std::istreambuf_iterator<char>(in)), {});
  size_t panels = 0;
  const std::string figure = "data-figure=\"fitts-all";
  for (size_t at = html.find(figure); at != std::string::npos; at = html.find(figure, at + 1)) ++panels;
  EXPECT_EQ(panels, 6u);
  EXPECT_NE(html.find("effective IDe = log2(Ae/We + 1) (bits)"), std::string::npos);
  EXPECT_NE(html.find("one panel per subject"), std::string::npos);
  EXPECT_EQ(html.find("nominal ID = log2(A/W + 1) (bits)"), std::string::npos);
  ASSERT_EQ(run_motionkit("fitts --table trials.tsv -o g.h5 --id nominal --columns subject=participant,A=D", dir.path())
                .exit_code,
            0);
  ASSERT_EQ(run_motionkit("report g.h5 -o report2", dir.path()).exit_code, 0);
  std::ifstream in2(dir / "report2" / "index.html");
  const std::string nominal((std::istreambuf_iterator<char>(in2)), {});
  EXPECT_NE(nominal.find("nominal ID = log2(A/W + 1) (bits)"), std::string::npos);
}

TEST(CliFitts, TrialLevelTableErrorsNameTheFileLineAndRule) {
  TempDir dir;
  dir.write("a.csv", "subject,A,W,time\nS1,100,10,0.5\n");
  auto r = run_motionkit("fitts --table a.csv -o f.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("a.csv: no MT column (name it MT or mt, or map it with --columns MT=NAME); columns "
                                  "are: subject, A, W, time"),
            std::string::npos)
      << r.err;
  dir.write("b.csv", "subject,A,W,MT,hit\nS1,100,10,0.5,1\nS1,100,-10,0.5,1\n");
  r = run_motionkit("fitts --table b.csv -o f.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("b.csv:3: W = -10: W must be a finite number > 0"), std::string::npos) << r.err;
  dir.write("c.csv", "subject,A,W,MT,hit\nS1,100,10,0.5,2\n");
  r = run_motionkit("fitts --table c.csv -o f.h5", dir.path());
  EXPECT_NE(last_line(r.err).find("c.csv:2: hit = 2: hit must be 1 (hit) or 0 (miss)"), std::string::npos) << r.err;
  r = run_motionkit("fitts --table c.csv -o f.h5 --columns size=W", dir.path());
  EXPECT_NE(last_line(r.err).find("columns: role 'size': must be one of subject, trial, A, W, MT"), std::string::npos)
      << r.err;
  r = run_motionkit("fitts --table c.csv -o f.h5 --by block", dir.path());
  EXPECT_NE(last_line(r.err).find("no column 'block' (--by)"), std::string::npos) << r.err;
  r = run_motionkit("fitts --table c.csv -o f.h5 --id iso", dir.path());
  EXPECT_EQ(last_line(r.err), "error: id = 'iso': must be nominal or effective");
  // Only A, W and MT: the effective measures need endpoints.
  dir.write("d.csv", "A,W,MT\n100,10,0.5\n200,10,0.6\n400,10,0.7\n");
  r = run_motionkit("fitts --table d.csv -o f.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("pass --id nominal"), std::string::npos) << r.err;
  r = run_motionkit("fitts --table d.csv -o f.h5 --id nominal", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  const auto bad = run_motionkit("fitts d.csv -o g.h5 --mt threshold --mt-from trial", dir.path());
  EXPECT_NE(last_line(bad.err).find("mt-from = 'trial': applies to --mt column:NAME only"), std::string::npos) << bad.err;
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

// The independent ISO 9241-9 computation from the raw logs (bench/aif_fitts_iso.py): per
// participant, We and throughput.
std::map<std::string, std::pair<double, double>> iso_reference(const test::TempDir& dir, const fs::path& logs) {
  const std::string command = "cd '" + dir.path().string() + "' && /usr/bin/python3 '" MOTIONKIT_SOURCE_DIR
                              "/bench/aif_fitts_iso.py' '" + logs.string() + "' --csv > reference.csv";
  EXPECT_EQ(std::system(command.c_str()), 0);
  std::map<std::string, std::pair<double, double>> out;
  std::ifstream in(dir / "reference.csv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string subject, we, tp;
    std::getline(fields, subject, ',');
    std::getline(fields, we, ',');
    std::getline(fields, tp, ',');
    out[subject] = {std::stod(we), std::stod(tp)};
  }
  return out;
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
  // ISO 9241-9: the click endpoints (end_x) projected on the task axis, MT from the target's
  // appearance (the trial's t = 0) to the click.
  const auto r = run_motionkit(
      "fitts mouse.csv --trials mouse.trials.csv --unit px --mt column:hit_t --mt-from trial -o m.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto reference = iso_reference(dir, logs);
  ASSERT_EQ(reference.size(), 6u);
  for (const char* p : {"P1", "P2", "P3", "P4", "P5", "P6"}) {
    const auto t = read_subject_table(dir / "m.h5", p, "fitts");
    ASSERT_TRUE(t.has_value()) << p;
    EXPECT_EQ(t->strings("model")[0], "shannon");
    EXPECT_EQ(t->strings("id")[0], "effective");
    EXPECT_GT(t->numbers("b")[0], 0) << p;
    EXPECT_EQ(t->numbers("n")[0], 9) << p;  // the 9 condition means
    const auto c = read_subject_table(dir / "m.h5", p, "fitts_conditions");
    ASSERT_TRUE(c.has_value());
    double we = 0, tp = 0, n = 0;
    for (size_t i = 0; i < c->rows(); ++i) {
      we += c->numbers("We")[i] / 9;
      tp += c->numbers("throughput")[i] / 9;
      n += c->numbers("n")[i];
      EXPECT_EQ(c->strings("endpoint")[i], "selection");
    }
    EXPECT_EQ(n, 180) << p;  // a trial without a movement counts: MT and click come from the sheet
    EXPECT_NEAR(we, reference.at(p).first, 3.0) << p;
    EXPECT_NEAR(tp, reference.at(p).second, 0.1) << p;
    EXPECT_GT(tp, 2.0) << p;
    EXPECT_LT(tp, 5.0) << p;
    EXPECT_NE(r.out.find(std::string(p) + ": MT = "), std::string::npos) << r.out;
  }
}

}  // namespace
}  // namespace motionkit
