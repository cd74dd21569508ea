// motionkit run --shard K/N and motionkit merge (docs/scale-out.md): the merged file equals a
// single-process run bit for bit (a study with a failing trial, Fitts statistics and a trial
// sheet; shards given their inputs in different orders), the shares are balanced by samples,
// a shard computed again alone (or resumed after a kill) merges the same, and the merge
// refuses missing, repeated or foreign shards with a message naming them.

#include <gtest/gtest.h>

#include <cmath>
#include <csignal>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "motionkit/io/results.hpp"
#include "support/file_text.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;

// rec.csv (2 subjects × 2 recordings), fitts.csv (2 × 4 Fitts trials, its sheet), broken.csv
// (a trial too short to smooth).
void make_study(const TempDir& dir) {
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 2 --noise-sd 0.0003 --seed 3", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("generate fitts -o fitts.csv --subjects 2 --trials 4 --noise-sd 0.0003 --seed 4", dir.path()).exit_code, 0);
  dir.write("broken.csv", "subject,trial,t,x,y\nS01,broken,0,0,0\nS01,broken,0.005,0,0\n");
  dir.write("bad.csv", "subject,trial,t,x\nS01,bad,0,abc\n");  // not read: every shard meets it, the merge lists it once
}

// The study's options; the inputs are in path order, as shards read them.
const std::string kRun = "run bad.csv broken.csv fitts.csv rec.csv --trials fitts.trials.csv --threshold 0.05 --max-submovements 3 --part-size 4";

// "" when the files are equal to the last bit (tests/support/compare_results.py; with
// `same_output_name` false, not the root config attribute, which records the output's name),
// else the first difference.
std::string difference(const std::filesystem::path& a, const std::filesystem::path& b, bool same_output_name = false) {
  const std::filesystem::path report = b.string() + ".diff";
  const std::string command = "/usr/bin/python3 '" MOTIONKIT_TEST_SUPPORT "/compare_results.py' " +
                              std::string(same_output_name ? "" : "--exclude /@config ") + "'" + a.string() + "' '" +
                              b.string() + "' > '" + report.string() + "' 2>&1";
  if (std::system(command.c_str()) == 0) return "";
  const std::string text = test::file_text(report);
  return text.empty() ? "(compare_results.py failed)" : text;
}

TEST(ScaleOut, ShardsMergeToTheSingleRunBitForBit) {
  TempDir dir;
  make_study(dir);
  const auto single = run_motionkit(kRun + " -o single.h5", dir.path());
  ASSERT_EQ(single.exit_code, 2) << single.err;  // the broken trial
  // Shard 2 is given its inputs in another order: the shares and trial numbers are the same.
  const std::string reordered = "run rec.csv broken.csv bad.csv fitts.csv --trials fitts.trials.csv --threshold 0.05 --max-submovements 3 --part-size 4";
  size_t trials = 0;
  for (int k = 1; k <= 3; ++k) {
    const auto shard = run_motionkit((k == 2 ? reordered : kRun) + " --shard " + std::to_string(k) + "/3 -o s" + std::to_string(k) + ".h5",
                                     dir.path());
    ASSERT_TRUE(shard.exit_code == 0 || shard.exit_code == 2) << shard.err;
    EXPECT_NE(shard.out.find("shard " + std::to_string(k) + "/3 of run "), std::string::npos) << shard.out;
    const size_t mine = read_results(dir / ("s" + std::to_string(k) + ".h5"), {}).trials.size();
    trials += mine;
    // Its part files hold its own trials, 4 each (--part-size 4), not a slice of every part of the run.
    const size_t parts = (mine + 3) / 4;
    EXPECT_NE(shard.err.find("from " + std::to_string(parts) + " part" + (parts == 1 ? "" : "s")), std::string::npos) << shard.err;
  }
  EXPECT_EQ(trials, 53u);  // every trial in exactly one shard (the broken one too: it is written, then fails)
  // Merged under the single run's name (in m/), its config too is the single run's.
  std::filesystem::create_directory(dir / "m");
  const auto merged = run_motionkit("merge single.h5 ../s3.h5 ../s1.h5 ../s2.h5", dir / "m");
  ASSERT_EQ(merged.exit_code, 0) << merged.err;
  EXPECT_NE(merged.out.find("3 of 3 shards"), std::string::npos) << merged.out;
  EXPECT_EQ(difference(dir / "single.h5", dir / "m/single.h5", true), "");
  std::filesystem::rename(dir / "m/single.h5", dir / "merged.h5");
  const auto failures = read_table(dir / "merged.h5", "summary/failures");
  ASSERT_TRUE(failures && failures->rows() == 2);
  EXPECT_EQ(failures->strings("trial")[0], "broken");
  EXPECT_EQ(failures->strings("stage")[1], "import");
  EXPECT_NE(failures->strings("message")[1].find("bad.csv"), std::string::npos);
  EXPECT_TRUE(read_subject_table(dir / "merged.h5", "S01", "fitts").has_value());
}

TEST(ScaleOut, SharesAreBalancedBySamples) {
  TempDir dir;
  // 12 trials of 4 lengths: 3 shards get equal sample counts (LPT: 900+300+200+100 each).
  std::ostringstream csv;
  csv << "subject,trial,t,x\n";
  const int lengths[] = {900, 900, 900, 300, 300, 300, 200, 200, 200, 100, 100, 100};
  for (int i = 0; i < 12; ++i) {
    for (int s = 0; s < lengths[i]; ++s) csv << "S" << (i % 2) << ",t" << i << "," << s * 0.01 << "," << 0.1 * std::sin(s * 0.01) << "\n";
  }
  dir.write("long.csv", csv.str());
  for (int k = 1; k <= 3; ++k) {
    const auto r = run_motionkit("run long.csv --shard " + std::to_string(k) + "/3 -o s" + std::to_string(k) + ".h5", dir.path());
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << r.err;
    const auto owned = read_table(dir / ("s" + std::to_string(k) + ".h5"), "shard/trials");
    ASSERT_TRUE(owned.has_value());
    double samples = 0;
    for (const double n : owned->numbers("samples")) samples += n;
    EXPECT_EQ(samples, 1500) << "shard " << k;
    EXPECT_EQ(owned->rows(), 4u) << "shard " << k;
  }
}

TEST(ScaleOut, AShardComputedAgainOrResumedAloneMergesTheSame) {
  TempDir dir;
  make_study(dir);
  ASSERT_EQ(run_motionkit(kRun + " -o single.h5", dir.path()).exit_code, 2);
  for (int k = 1; k <= 2; ++k) {
    const auto r = run_motionkit(kRun + " --shard " + std::to_string(k) + "/2 -o s" + std::to_string(k) + ".h5", dir.path());
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << r.err;
  }
  // Shard 2 lost: computed again alone, killed once it has a complete part, then resumed.
  std::filesystem::remove(dir / "s2.h5");
  const pid_t pid = test::spawn_motionkit(kRun + " --shard 2/2 -o s2.h5", dir.path());
  bool killed = false;
  for (int i = 0; i < 30000; ++i) {
    int status = 0;
    if (waitpid(pid, &status, WNOHANG) == pid) break;
    std::error_code ec;
    if (std::filesystem::exists(dir / "s2.h5.parts/part-000001.h5", ec)) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      killed = true;
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  EXPECT_TRUE(killed) << "shard 2 ended before it had two parts: no kill, no resume tested";
  if (killed) {
    const auto resumed = run_motionkit(kRun + " --shard 2/2 -o s2.h5 --resume", dir.path());
    ASSERT_TRUE(resumed.exit_code == 0 || resumed.exit_code == 2) << resumed.err;
    EXPECT_NE(resumed.err.find("resuming:"), std::string::npos) << resumed.err;
  }
  ASSERT_TRUE(std::filesystem::exists(dir / "s2.h5"));
  ASSERT_EQ(run_motionkit("merge merged.h5 s1.h5 s2.h5", dir.path()).exit_code, 0);
  EXPECT_EQ(difference(dir / "single.h5", dir / "merged.h5"), "");
  // A resumed shard refuses other options, as a resumed run does.
  std::filesystem::remove(dir / "s2.h5");
  const auto other = run_motionkit(kRun + " --shard 1/2 -o s2.h5 --resume", dir.path());
  EXPECT_EQ(other.exit_code, 2) << other.err;
}

TEST(ScaleOut, MergeRefusesMissingRepeatedAndForeignShards) {
  TempDir dir;
  make_study(dir);
  for (int k = 1; k <= 3; ++k) {
    const auto r = run_motionkit(kRun + " --shard " + std::to_string(k) + "/3 -o s" + std::to_string(k) + ".h5", dir.path());
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 2) << r.err;
  }
  ASSERT_EQ(run_motionkit("run rec.csv --shard 1/3 -o other.h5", dir.path()).exit_code, 0);
  const auto missing = run_motionkit("merge m.h5 s1.h5 s3.h5", dir.path());
  EXPECT_EQ(missing.exit_code, 2);
  EXPECT_NE(last_line(missing.err).find("shard 2 of 3 of run "), std::string::npos) << missing.err;
  EXPECT_NE(last_line(missing.err).find("missing; give every shard, or --allow-partial"), std::string::npos) << missing.err;
  const auto twice = run_motionkit("merge m.h5 s1.h5 s2.h5 s3.h5 s2.h5", dir.path());
  EXPECT_EQ(twice.exit_code, 2);
  EXPECT_NE(twice.err.find("s2.h5 and s2.h5 are both shard 2/3"), std::string::npos) << twice.err;
  const auto foreign = run_motionkit("merge m.h5 s1.h5 s2.h5 other.h5", dir.path());
  EXPECT_EQ(foreign.exit_code, 2);
  EXPECT_NE(foreign.err.find("is not of the run of"), std::string::npos) << foreign.err;
  const auto not_shard = run_motionkit("merge m.h5 s1.h5 rec.truth.h5", dir.path());
  EXPECT_EQ(not_shard.exit_code, 2);
  EXPECT_NE(not_shard.err.find("rec.truth.h5: not a shard"), std::string::npos) << not_shard.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "m.h5"));
  const auto into_input = run_motionkit("merge s1.h5 s1.h5 s2.h5 s3.h5 --force", dir.path());
  EXPECT_EQ(into_input.exit_code, 2) << into_input.err;

  EXPECT_NE(run_motionkit("info s1.h5", dir.path()).out.find("shard: 1 of 3 of run "), std::string::npos);
  // A run whose inputs give no trial: its shards are written (empty), the merge refuses them.
  ASSERT_EQ(run_motionkit("run bad.csv --shard 1/2 -o e1.h5", dir.path()).exit_code, 2);
  ASSERT_EQ(run_motionkit("run bad.csv --shard 2/2 -o e2.h5", dir.path()).exit_code, 2);
  const auto empty = run_motionkit("merge e.h5 e1.h5 e2.h5", dir.path());
  EXPECT_EQ(empty.exit_code, 2) << empty.err;
  EXPECT_NE(last_line(empty.err).find(" hold no trial (bad.csv:2: "), std::string::npos) << empty.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "e.h5"));
  const auto partial = run_motionkit("merge m.h5 s1.h5 s3.h5 --allow-partial", dir.path());
  ASSERT_EQ(partial.exit_code, 0) << partial.err;
  EXPECT_NE(run_motionkit("info m.h5", dir.path()).out.find("merged without shards 2 (--allow-partial"), std::string::npos);
  EXPECT_NE(partial.err.find("warning: shard 2 missing (--allow-partial)"), std::string::npos) << partial.err;
  const ResultsReader reader(dir / "m.h5");
  const auto missing_shards = reader.attribute("merge/shards", "missing_shards");
  ASSERT_TRUE(missing_shards.has_value());
  EXPECT_EQ(std::get<std::string>(*missing_shards), "2");
  const auto in_shard2 = read_table(dir / "s2.h5", "shard/trials")->rows();
  EXPECT_EQ(std::get<double>(*reader.attribute("merge/shards", "missing_trials")), static_cast<double>(in_shard2));
  EXPECT_EQ(read_results(dir / "m.h5", {}).trials.size(), 53u - in_shard2);
}

TEST(ScaleOut, ShardOptionsAreChecked) {
  TempDir dir;
  make_study(dir);
  for (const char* bad : {"0/3", "4/3", "1/0", "a/3", "3", "-1/2"}) {
    const auto r = run_motionkit(std::string("run rec.csv -o x.h5 --shard ") + bad, dir.path());
    EXPECT_EQ(r.exit_code, 2) << bad;
    EXPECT_NE(last_line(r.err).find(std::string("--shard ") + bad + ":"), std::string::npos) << r.err;
  }
  // auto outside Slurm and MPI: the rule.
  const auto none = run_motionkit("run rec.csv -o x.h5 --shard auto", dir.path());
  EXPECT_EQ(none.exit_code, 2);
  EXPECT_NE(none.err.find("pass --shard K/N"), std::string::npos) << none.err;
  // auto in a Slurm array task: SLURM_ARRAY_TASK_ID 7 of 3..11 step 4 is the 2nd of 3.
  const auto array = run_motionkit("run rec.csv -o a.h5 --shard auto", dir.path(),
                                   "SLURM_ARRAY_TASK_ID=7 SLURM_ARRAY_TASK_MIN=3 SLURM_ARRAY_TASK_STEP=4 SLURM_ARRAY_TASK_COUNT=3");
  ASSERT_EQ(array.exit_code, 0) << array.err;
  EXPECT_NE(array.out.find("shard 2/3 of run"), std::string::npos) << array.out;
  EXPECT_FALSE(std::filesystem::exists(dir / "x.h5"));
}

// mpirun -n 3 motionkit run ... -o OUT.h5: three ranks, one file equal to the single run; the
// shards beside it are gone. Run as root, mpirun needs --allow-run-as-root. Under the
// sanitizers, OpenMPI's own allocations at exit are not leaks of motionkit's (detect_leaks=0
// for the ranks).
TEST(ScaleOut, MpirunShardsByRankAndRankZeroMerges) {
  if (std::system("command -v mpirun >/dev/null 2>&1") != 0) {
    FAIL() << "mpirun is not installed (Debian openmpi-bin; scripts/lib.sh installs it with libopenmpi-dev)";
  }
  TempDir dir;
  make_study(dir);
  // Both runs in a folder of their own beside the inputs, so that their files name the inputs
  // alike (../rec.csv), and under one name: the files are equal, config included.
  std::filesystem::create_directory(dir / "m");
  std::filesystem::create_directory(dir / "s");
  std::string options = kRun.substr(4);  // without "run "
  for (const char* input : {"bad.csv", "broken.csv", "fitts.csv", "rec.csv", "fitts.trials.csv"}) {
    const std::string name = input;
    options.replace(options.find(name), name.size(), "../" + name);
  }
  ASSERT_EQ(run_motionkit("run " + options + " -o single.h5", dir / "s").exit_code, 2);
  const std::string command = "cd '" + (dir / "m").string() + "' && ASAN_OPTIONS=detect_leaks=0 mpirun " +
                              (geteuid() == 0 ? "--allow-run-as-root " : "") + "--oversubscribe -x ASAN_OPTIONS -n 3 '" +
                              MOTIONKIT_BINARY + "' run " + options + " -o single.h5 > mpirun.out 2> mpirun.err";
  const int status = std::system(command.c_str());
  const std::string err = test::file_text(dir / "m/mpirun.err");
  ASSERT_TRUE(WIFEXITED(status)) << err;
  EXPECT_EQ(WEXITSTATUS(status), 2) << err;  // the broken trial, as in one process
  EXPECT_EQ(err.find("built without MPI"), std::string::npos) << err;
  EXPECT_NE(test::file_text(dir / "m/mpirun.out").find("3 of 3 shards"), std::string::npos) << test::file_text(dir / "m/mpirun.out") << err;
  EXPECT_EQ(difference(dir / "s/single.h5", dir / "m/single.h5", true), "");
  for (int k = 1; k <= 3; ++k) {
    EXPECT_FALSE(std::filesystem::exists(dir / ("m/single.h5.shard-" + std::to_string(k) + "-of-3.h5"))) << k;
  }
}

}  // namespace
}  // namespace motionkit
