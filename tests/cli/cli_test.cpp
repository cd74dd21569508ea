// End-to-end tests of the motionkit binary: exit codes, one-line errors, batches that survive
// bad files, and the import → HDF5 round trip.

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "motionkit/io/csv.hpp"
#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;

TEST(Cli, HelpVersionAndUnknownCommand) {
  TempDir dir;
  auto r = run_motionkit("--help", dir.path());
  EXPECT_EQ(r.exit_code, 0);
  for (const char* c : {"import", "info", "generate"}) EXPECT_NE(r.out.find(c), std::string::npos) << c;
  r = run_motionkit("--version", dir.path());
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.out, std::string("motionkit ") + MOTIONKIT_VERSION + "\n");
  r = run_motionkit("import --help", dir.path());
  EXPECT_EQ(r.exit_code, 0);
  for (const char* flag : {"--columns", "--time-unit", "--unit", "--to-unit", "--subject", "--marker", "--trials",
                           "--force", "--config", "--output"}) {
    EXPECT_NE(r.out.find(flag), std::string::npos) << flag;
  }
  r = run_motionkit("frobnicate", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown command 'frobnicate'"), std::string::npos);
  r = run_motionkit("import in.csv -o out.h5 --bogus", dir.path());
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, GenerateThenImportRoundTripsTo1e9) {
  TempDir dir;
  auto r = run_motionkit("generate reach -o reach.csv --trials 3 --subjects 2 --dims 3 --noise-sd 0.001 --seed 5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "reach.truth.h5"));
  r = run_motionkit("import reach.csv -o out.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(last_line(r.err), "processed 6 of 6 trials; 0 failed");
  const ReadResult csv = read_csv(dir / "reach.csv", {});
  const ReadResult h5 = read_results(dir / "out.h5", {});
  ASSERT_EQ(h5.trials.size(), 6u);
  for (size_t i = 0; i < csv.trials.size(); ++i) {
    const Trial& a = csv.trials[i];
    auto it = std::find_if(h5.trials.begin(), h5.trials.end(), [&](const Trial& t) { return t.label() == a.label(); });
    ASSERT_NE(it, h5.trials.end());
    EXPECT_LE((it->t - a.t).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE((it->positions - a.positions).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_EQ(it->dims(), 3);
  }
  const ResultsContents contents = inspect_results(dir / "out.h5");
  EXPECT_EQ(contents.command_line, "motionkit import reach.csv -o out.h5");
}

TEST(Cli, EveryGeneratorKindRuns) {
  TempDir dir;
  for (const char* kind : {"reach", "macc", "via", "sines", "recording", "fitts"}) {
    auto r = run_motionkit(std::string("generate ") + kind + " -o " + kind + ".csv --noise-sd 0.0005", dir.path());
    EXPECT_EQ(r.exit_code, 0) << kind << ": " << r.err;
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "fitts.trials.csv"));
  auto r = run_motionkit("import fitts.csv --trials fitts.trials.csv -o fitts.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadResult back = read_results(dir / "fitts.h5", {});
  ASSERT_FALSE(back.trials.empty());
  EXPECT_GT(std::get<double>(back.trials[0].metadata.at("target_width")), 0.0);
  r = run_motionkit("generate spiral -o s.csv", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("kind = 'spiral'"), std::string::npos);
}

TEST(Cli, OutputRules) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o a.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("import a.csv -o a.h5", dir.path()).exit_code, 0);
  auto r = run_motionkit("import a.csv -o a.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("a.h5: exists; pass --force"), std::string::npos);
  EXPECT_EQ(run_motionkit("import a.csv -o a.h5 --force", dir.path()).exit_code, 0);
  r = run_motionkit("import a.csv -o a.csv --force", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("the output is also an input"), std::string::npos);
  r = run_motionkit("import a.csv", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("-o"), std::string::npos);
}

TEST(Cli, BrokenInputsExit2WithOneLineNamingTheFileAndGoodFilesStillWritten) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o good.csv --trials 2", dir.path()).exit_code, 0);
  std::string garbage(3000, '\0');
  for (size_t i = 0; i < garbage.size(); ++i) garbage[i] = static_cast<char>((i * 7919 + 13) % 256);
  const std::vector<std::pair<std::string, std::string>> broken = {
      {"empty.csv", ""},
      {"header_only.csv", "t,x,y\n"},
      {"not_numbers.csv", "t,x\n0,abc\n1,2\n"},
      {"decreasing.csv", "t,x\n0,1\n2,2\n1,3\n"},
      {"repeated.csv", "t,x\n0,1\n1,2\n1,3\n"},
      {"truncated.csv", "t,x,y\n0,1,2\n1,2"},
      {"pipes.csv", "t|x|y\n0|1|2\n"},
      {"huge.csv", "t,x\n0,1e400\n"},
      {"garbage.csv", garbage},
      {"garbage.c3d", garbage},
      {"garbage.mat", garbage},
      {"garbage.trc", garbage},
      {"garbage.h5", garbage},
      {"truncated.c3d", std::string("\x02\x50", 2) + std::string(100, '\0')},
  };
  for (const auto& [name, content] : broken) {
    dir.write(name, content);
    auto r = run_motionkit("import " + name + " -o out_" + name + ".h5", dir.path());
    EXPECT_EQ(r.exit_code, 2) << name << ": " << r.err;
    EXPECT_FALSE(std::filesystem::exists(dir / ("out_" + name + ".h5"))) << name;
    const std::string first = r.err.substr(0, r.err.find('\n'));
    EXPECT_EQ(first.rfind("error: ", 0), 0u) << name << ": " << r.err;
    EXPECT_NE(first.find(name), std::string::npos) << name << ": " << r.err;
    EXPECT_EQ(last_line(r.err), "processed 0 of 1 trials; 1 failed") << name;

    r = run_motionkit("import good.csv " + name + " -o mixed_" + name + ".h5", dir.path());
    EXPECT_EQ(r.exit_code, 2) << name;
    EXPECT_EQ(last_line(r.err), "processed 2 of 3 trials; 1 failed") << name << ": " << r.err;
    const ReadResult written = read_results(dir / ("mixed_" + name + ".h5"), {});
    EXPECT_EQ(written.trials.size(), 2u) << name;
  }
  // Nothing but the outputs was written into the directory.
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    const std::string n = entry.path().filename().string();
    EXPECT_EQ(n.find(".tmp"), std::string::npos) << n;
  }
}

TEST(Cli, ConfigFileSetsOptionsAndFlagsWin) {
  TempDir dir;
  dir.write("data.txt", "ms\tX\tY\n0\t10\t20\n10\t11\t21\n20\t12\t22\n");
  dir.write("study.ini", "subject = P1\n[import]\ncolumns = t=ms,x=X,y=Y\ntime-unit = ms\nunit = mm\n[generate]\nseed = 3\n");
  auto r = run_motionkit("import data.txt --config study.ini --subject P2 -o out.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadResult back = read_results(dir / "out.h5", {});
  ASSERT_EQ(back.trials.size(), 1u);
  EXPECT_EQ(back.trials[0].subject, "P2");
  EXPECT_EQ(back.trials[0].unit, "mm");
  EXPECT_DOUBLE_EQ(back.trials[0].t(2), 0.02);
  dir.write("bad.ini", "colums = t=ms\n");
  r = run_motionkit("import data.txt --config bad.ini -o out2.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.ini:1: colums: not an option"), std::string::npos) << r.err;
}

TEST(Cli, InfoDescribesRecordingsAndResults) {
  TempDir dir;
  dir.write("gappy.csv", "t,x,y\n0,1,2\n0.01,,2\n0.02,1,2\n0.04,1,2\n");
  auto r = run_motionkit("info gappy.csv", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("gaps: 1 samples with NaN in 1 trials"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sample rate (Hz): median 100.00, min 50.00, max 100.00"), std::string::npos) << r.out;
  ASSERT_EQ(run_motionkit("import gappy.csv -o g.h5", dir.path()).exit_code, 0);
  r = run_motionkit("info g.h5 --per-trial", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("format: motionkit version 3"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("stages: raw only"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("subject\tgappy\t4\t0.0400"), std::string::npos) << r.out;
  r = run_motionkit("info missing.csv", dir.path());
  EXPECT_EQ(r.exit_code, 2);
}

TEST(Cli, ReachToGraspRecording) {
  MOTIONKIT_REQUIRE_DATASET(rtg, "kinesis_reach_to_grasp/rtgData.txt");
  TempDir dir;
  auto r = run_motionkit("import '" + rtg.string() +
                             "' --columns t=globalTime,x=indexXraw,y=indexYraw,z=indexZraw,trial=trialN,subject=subjName"
                             " --time-unit ms --unit mm -o rtg.h5",
                         dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadResult back = read_results(dir / "rtg.h5", {});
  ASSERT_EQ(back.trials.size(), 45u);
  for (const Trial& t : back.trials) {
    EXPECT_EQ(t.dims(), 3);
    EXPECT_EQ(t.unit, "mm");
    EXPECT_EQ(t.subject, "cc25");
  }
}

TEST(Cli, ReachToGraspBadFileIsRefused) {
  MOTIONKIT_REQUIRE_DATASET(bad, "kinesis_reach_to_grasp/rtgData_bad.txt");
  TempDir dir;
  auto r = run_motionkit("import '" + bad.string() + "' -o bad.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("rtgData_bad.txt: no time column; columns are: trialN"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("map one with --columns t=NAME"), std::string::npos) << r.err;
}

TEST(Cli, H5pyReadsTheResultsFile) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3-h5py not installed";
  }
  TempDir dir;
  dir.write("a.csv", "subject,trial,t,x,y\nP/1,t.1,0,1,2\nP/1,t.1,0.5,3,4\n");
  ASSERT_EQ(run_motionkit("import a.csv --unit mm -o a.h5", dir.path()).exit_code, 0);
  dir.write("check.py",
            "import h5py, json\n"
            "f = h5py.File('a.h5', 'r')\n"
            "assert f.attrs['format'] == 'motionkit', f.attrs['format']\n"
            "assert int(f.attrs['format_version']) == 3\n"
            "json.loads(f.attrs['config'])\n"
            "g = f['subjects/P%2F1/trials/t.1']\n"
            "assert g.attrs['name'] == 't.1' and f['subjects/P%2F1'].attrs['name'] == 'P/1'\n"
            "assert g['raw'].shape == (2, 2) and g['t'].shape == (2,)\n"
            "assert g['raw'][1, 1] == 4.0 and g.attrs['unit'] == 'mm'\n"
            "print('ok')\n");
  const std::string command = "cd '" + dir.path().string() + "' && /usr/bin/python3 check.py";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

// A 1-D trial's derivatives are [M, 1] like its raw positions (hdf5-schema.md: [M, d]), the
// series beside them [M].
TEST(Cli, OneDimensionalTrialsKeepTheirColumnInEveryMatrix) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) {
    GTEST_SKIP() << "python3-h5py not installed";
  }
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv --dims 1 --rate 100 --noise-sd 0.0002", dir.path()).exit_code, 0);
  const auto r = run_motionkit("run r.csv -o r.h5 --resample 50 --series", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  dir.write("check.py",
            "import h5py\n"
            "f = h5py.File('r.h5', 'r')\n"
            "s = f['subjects']\n"
            "g = s[list(s)[0]]['trials']\n"
            "g = g[list(g)[0]]\n"
            "n, m = g['t'].shape[0], g['smooth/t'].shape[0]\n"
            "assert g['raw'].shape == (n, 1), g['raw'].shape\n"
            "for k in ('position', 'velocity', 'acceleration', 'jerk', 'snap', 'crackle'):\n"
            "    assert g['smooth/' + k].shape == (m, 1), (k, g['smooth/' + k].shape)\n"
            "assert g['smooth/t'].shape == (m,) and m != n\n"
            "assert g['invariant_series/G5'].shape == (m,), g['invariant_series/G5'].shape\n"
            "print('ok')\n");
  const std::string command = "cd '" + dir.path().string() + "' && /usr/bin/python3 check.py";
  EXPECT_EQ(std::system(command.c_str()), 0);
}

}  // namespace
}  // namespace motionkit

namespace motionkit {
namespace {

TEST(CliDenoise, WritesSmoothGroupWithParameters) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate via -o via.csv --trials 2 --rate 100 --noise-sd 0.0005", dir.path()).exit_code, 0);
  auto r = run_motionkit("denoise via.csv -o fixed.h5 --lambda 25 --bands", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(last_line(r.err), "processed 2 of 2 trials; 0 failed");
  const ResultsContents contents = inspect_results(dir / "fixed.h5");
  ASSERT_EQ(contents.trials.size(), 2u);
  EXPECT_EQ(contents.trials[0].stages, (std::vector<std::string>{"quality", "smooth"}));
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "python3-h5py not installed";
  auto python = [&](const std::string& script) {
    dir.write("check.py", script);
    return std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 check.py").c_str());
  };
  EXPECT_EQ(python("import h5py, math\n"
                   "g = h5py.File('fixed.h5')['subjects/S01/trials/via001']\n"
                   "s = g['smooth']\n"
                   "n, d = g['raw'].shape\n"
                   "for name in ['position','velocity','acceleration','jerk','snap','crackle']:\n"
                   "    assert s[name].shape == (n, d), name\n"
                   "    assert s[name + '_sd'].shape == (n, d), name\n"
                   "assert s.attrs['method'] == 'ja' and s.attrs['lambda'] == 25.0\n"
                   "assert abs(s.attrs['cutoff_hz'] - 25 / (2 * math.pi)) < 1e-12\n"
                   "assert 3 < s.attrs['dof'] < n and 0 < s.attrs['noise_sd'] < 0.001\n"
                   "assert s.attrs['boundary'] == 'corrected'\n"),
            0);
  // Resampled; and with --boundary free, the natural fit, whose jerk at the ends differs from
  // the corrected one's where the smoothing is heavy enough for the end bias to stand out.
  for (const char* command : {"denoise via.csv -o resampled.h5 --lambda gcv --resample 250",
                              "denoise via.csv -o natural.h5 --lambda 8 --boundary free",
                              "denoise via.csv -o heavy.h5 --lambda 8"}) {
    r = run_motionkit(command, dir.path());
    ASSERT_EQ(r.exit_code, 0) << command << ": " << r.err;
  }
  EXPECT_EQ(python("import h5py\n"
                   "s = h5py.File('resampled.h5')['subjects/S01/trials/via001/smooth']\n"
                   "t = s['t'][()]\n"
                   "assert abs((t[1] - t[0]) - 0.004) < 1e-12 and s['jerk'].shape[0] == t.size\n"
                   "assert s.attrs['lambda_mode'] == 'gcv'\n"
                   "s = h5py.File('natural.h5')['subjects/S01/trials/via001/smooth']\n"
                   "c = h5py.File('heavy.h5')['subjects/S01/trials/via001/smooth']\n"
                   "assert s.attrs['boundary'] == 'free'\n"
                   "assert (s['jerk'][0] != c['jerk'][0]).all()\n"),
            0);
  r = run_motionkit("denoise via.csv -o x.h5 --boundary loose", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: boundary = 'loose': must be corrected, free or rest");
}

TEST(CliDenoise, BadTrialsAreReportedAndTheOthersWritten) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o good.csv --trials 2", dir.path()).exit_code, 0);
  dir.write("bad.csv", "trial,t,x\ntwo,0,1\ntwo,1,2\nnan,0,\nnan,1,\nnan,2,\nnan,3,\nuns,0,1\nuns,2,2\nuns,1,3\n");
  auto r = run_motionkit("denoise good.csv bad.csv -o out.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("trial 'two'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at least 3 samples"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("at least 3 observed samples"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("trial 'uns' of subject 'subject': time 1 s at sample 2 does not increase"), std::string::npos)
      << r.err;
  EXPECT_EQ(last_line(r.err), "processed 2 of 5 trials; 3 failed");
  EXPECT_EQ(read_results(dir / "out.h5", {}).trials.size(), 2u);
  r = run_motionkit("denoise good.csv -o l0.h5 --lambda 0", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("lambda = 0: must be a finite number > 0"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "l0.h5"));
}

}  // namespace
}  // namespace motionkit

namespace motionkit {
namespace {

TEST(CliDenoise, BaselineMethodsAndCompare) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate sines -o s.csv --rate 100 --noise-sd 0.001", dir.path()).exit_code, 0);
  auto r = run_motionkit("denoise s.csv -o c.h5 --lambda 25 --compare fir,butterworth,savgol --cutoff 3", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ResultsContents contents = inspect_results(dir / "c.h5");
  ASSERT_EQ(contents.trials.size(), 1u);
  EXPECT_EQ(contents.trials[0].stages,
            (std::vector<std::string>{"quality", "smooth", "smooth_butterworth", "smooth_fir", "smooth_savgol"}));
  r = run_motionkit("denoise s.csv -o f.h5 --method fir --taps 24", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("taps = 24: must be odd"), std::string::npos) << r.err;
  dir.write("uneven.csv", "t,x\n0,0\n0.01,1\n0.025,2\n0.03,3\n0.04,4\n0.05,5\n");
  r = run_motionkit("denoise uneven.csv -o u.h5 --method savgol --window-samples 3 --poly 1", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("savgol needs even sampling"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace motionkit
