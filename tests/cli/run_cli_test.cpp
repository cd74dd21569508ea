// End-to-end tests of `motionkit run` and `motionkit export`: a study from a config file
// alone, one summary row per true movement, a broken trial in /summary/failures while the
// others are complete, thread-count independence, resuming an interrupted run, and CSV that
// pandas reads.

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <fstream>
#include <csignal>
#include <cstdlib>
#include <sstream>
#include <thread>

#include <sys/wait.h>
#include <unistd.h>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::spawn_motionkit;
using test::TempDir;

void make_study(const TempDir& dir) {
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 2 --noise-sd 0.0003 --seed 3", dir.path())
                .exit_code,
            0);
  ASSERT_EQ(run_motionkit("generate fitts -o fitts.csv --subjects 2 --trials 4 --noise-sd 0.0003 --seed 4", dir.path())
                .exit_code,
            0);
  dir.write("broken.csv", "subject,trial,t,x,y\nS01,broken,0,0,0\nS01,broken,0.005,0,0\n");
  dir.write("study.ini",
            "input = rec.csv\ninput = fitts.csv\ninput = broken.csv\noutput = results.h5\ntrials = fitts.trials.csv\n"
            "[segment]\nthreshold = 0.05\n[fit]\nmax-submovements = 3\n");
}

size_t true_movements(const std::filesystem::path& truth) {
  size_t n = 0;
  for (const Trial& t : read_results(truth, {}).trials) n += read_trial_table(truth, t, "truth/movements")->rows();
  return n;
}

TEST(CliRun, StudyFromAConfigFileAlone) {
  TempDir dir;
  make_study(dir);
  const auto r = run_motionkit("run --config study.ini", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;  // the broken trial
  EXPECT_EQ(last_line(r.err), "processed 52 of 53 trials; 1 failed");
  const auto movements = read_table(dir / "results.h5", "summary/movements");
  ASSERT_TRUE(movements.has_value());
  EXPECT_EQ(movements->rows(), true_movements(dir / "rec.truth.h5") + true_movements(dir / "fitts.truth.h5"));
  const auto failures = read_table(dir / "results.h5", "summary/failures");
  ASSERT_TRUE(failures && failures->rows() == 1);
  EXPECT_EQ(failures->strings("trial")[0], "broken");
  EXPECT_EQ(failures->strings("stage")[0], "denoise");
  EXPECT_NE(failures->strings("message")[0].find("at least 3 samples"), std::string::npos);
  // Every other trial is complete.
  for (const Trial& t : read_results(dir / "results.h5", {}).trials) {
    if (t.id == "broken") continue;
    for (const char* stage : {"movements", "fits/minjerk", "fits/macc", "fits/submovements", "invariants"}) {
      EXPECT_TRUE(read_trial_table(dir / "results.h5", t, stage).has_value()) << t.label() << " " << stage;
    }
  }
  const auto subjects = read_table(dir / "results.h5", "summary/subjects");
  ASSERT_TRUE(subjects && subjects->rows() == 2);
  EXPECT_TRUE(subjects->has("fitts_shannon_b") && subjects->has("median_minjerk_T"));
  EXPECT_TRUE(read_subject_table(dir / "results.h5", "S01", "fitts").has_value());
}

TEST(CliRun, OutputDoesNotDependOnTheThreadCount) {
  TempDir dir;
  make_study(dir);
  ASSERT_EQ(run_motionkit("run --config study.ini --threads 1 -o one.h5", dir.path()).exit_code, 2);
  ASSERT_EQ(run_motionkit("run --config study.ini --threads 2 -o two.h5", dir.path()).exit_code, 2);
  const auto a = read_table(dir / "one.h5", "summary/movements"), b = read_table(dir / "two.h5", "summary/movements");
  ASSERT_TRUE(a && b);
  ASSERT_EQ(a->names, b->names);
  for (const auto& name : a->names) {
    if (std::holds_alternative<std::vector<std::string>>(a->columns[static_cast<size_t>(&name - a->names.data())])) {
      EXPECT_EQ(a->strings(name), b->strings(name)) << name;
      continue;
    }
    const auto x = a->numbers(name), y = b->numbers(name);
    for (size_t i = 0; i < x.size(); ++i) {
      EXPECT_TRUE(x[i] == y[i] || (std::isnan(x[i]) && std::isnan(y[i]))) << name << "[" << i << "]";
    }
  }
}

TEST(CliRun, TrialsWithoutMovementsStillGiveTypedSummaryTables) {
  TempDir dir;
  std::string flat = "trial,t,x,y\n";
  for (int i = 0; i < 400; ++i) flat += "flat," + std::to_string(i * 0.005) + ",0.1,0.2\n";
  dir.write("flat.csv", flat);
  const auto r = run_motionkit("run flat.csv -o flat.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto movements = read_table(dir / "flat.h5", "summary/movements");
  const auto failures = read_table(dir / "flat.h5", "summary/failures");
  ASSERT_TRUE(movements && failures);
  EXPECT_EQ(movements->rows(), 0u);
  EXPECT_TRUE(movements->strings("subject").empty());
  EXPECT_TRUE(failures->strings("message").empty());
  const auto subjects = read_table(dir / "flat.h5", "summary/subjects");
  ASSERT_TRUE(subjects && subjects->rows() == 1);
  EXPECT_EQ(subjects->numbers("movements")[0], 0);
}

// The exit code of a status (128 + signal when killed).
int exit_code(int status) { return WIFSIGNALED(status) ? 128 + WTERMSIG(status) : WEXITSTATUS(status); }

// Starts motionkit with `args` in `cwd`, waits until `wait_for` exists, then sends `signal`;
// returns the exit code, or -1 when the run ended before `wait_for` appeared.
int interrupt_motionkit(const std::string& args, const std::filesystem::path& cwd, const std::filesystem::path& wait_for,
                        int signal) {
  const pid_t pid = spawn_motionkit(args, cwd);
  int status = 0;
  for (int i = 0; i < 60000 && !std::filesystem::exists(wait_for); ++i) {
    if (waitpid(pid, &status, WNOHANG) == pid) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  kill(pid, signal);
  waitpid(pid, &status, 0);
  return exit_code(status);
}

bool same_results(const std::filesystem::path& a, const std::filesystem::path& b, std::string& difference) {
  const std::string command = "/usr/bin/python3 '" MOTIONKIT_TEST_SUPPORT "/compare_results.py' '" + a.string() + "' '" +
                              b.string() + "' > '" + b.string() + ".diff' 2>&1";
  const int code = std::system(command.c_str());
  std::ifstream in(b.string() + ".diff");
  std::getline(in, difference);
  return code == 0;
}

// An uninterrupted run in dir/a, and in dir/b the same run stopped by `signal` after two parts
// and completed with --resume: the files are equal and nothing partial is left under the
// output's name. A stopped run removes its output's temporary; a killed one cannot, and the
// resumed run removes it.
void check_resume(int signal, int expected_code) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  for (const char* sub : {"a", "b"}) {
    std::filesystem::create_directories(dir / sub);
    ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 8 --noise-sd 0.0003 --seed 11",
                            dir / sub)
                  .exit_code,
              0);
  }
  const std::string args = "run rec.csv -o out.h5 --threads 1 --part-size 2";
  const auto whole = run_motionkit(args, dir / "a");
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  const int code = interrupt_motionkit(args, dir / "b", dir / "b" / "out.h5.parts" / "part-000001.h5", signal);
  ASSERT_NE(code, -1) << "the run ended before it could be interrupted";
  EXPECT_EQ(code, expected_code);
  EXPECT_FALSE(std::filesystem::exists(dir / "b" / "out.h5"));
  auto temporaries = [&] {
    int count = 0;
    for (const auto& entry : std::filesystem::directory_iterator(dir / "b")) {
      count += entry.path().filename().string().find("out.h5.tmp") != std::string::npos;
    }
    return count;
  };
  if (signal != SIGKILL) EXPECT_EQ(temporaries(), 0);
  EXPECT_TRUE(std::filesystem::exists(dir / "b" / "out.h5.parts" / "part-000000.h5"));
  // What a killed run leaves: a temporary of a process that is gone.
  dir.write("b/out.h5.tmp-999999999-abc123", "half an HDF5 file");
  const auto resumed = run_motionkit(args + " --resume", dir / "b");
  ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_NE(resumed.err.find("resuming: "), std::string::npos) << resumed.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "b" / "out.h5.parts"));
  EXPECT_EQ(temporaries(), 0);
  std::string difference;
  EXPECT_TRUE(same_results(dir / "a" / "out.h5", dir / "b" / "out.h5", difference)) << difference;
}

TEST(CliRun, ResumeAfterSigintEqualsAnUninterruptedRun) { check_resume(SIGINT, 130); }

TEST(CliRun, ResumeAfterAKillEqualsAnUninterruptedRun) { check_resume(SIGKILL, 128 + SIGKILL); }

// Ten runs killed (SIGKILL) at ten moments spread over an uninterrupted run's duration — while
// reading, between parts, inside a part, while assembling —, each completed with --resume (or
// run again when it was killed before it had a manifest): every output equals the
// uninterrupted one and nothing of the killed runs is left.
TEST(CliRun, KilledAtTenMomentsAndResumedEqualsAnUninterruptedRun) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  std::filesystem::create_directories(dir / "whole");
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 4 --noise-sd 0.0003 --seed 5",
                          dir / "whole")
                .exit_code,
            0);
  const std::string args = "run rec.csv -o out.h5 --threads 1 --part-size 1";
  const auto start = std::chrono::steady_clock::now();
  const auto whole = run_motionkit(args, dir / "whole");
  const std::chrono::duration<double> duration = std::chrono::steady_clock::now() - start;
  ASSERT_EQ(whole.exit_code, 0) << whole.err;
  int killed = 0;
  for (int k = 1; k <= 10; ++k) {
    const std::filesystem::path here = dir / ("kill" + std::to_string(k));
    std::filesystem::create_directories(here);
    std::filesystem::copy_file(dir / "whole" / "rec.csv", here / "rec.csv");
    const pid_t pid = spawn_motionkit(args, here);
    std::this_thread::sleep_for(std::chrono::duration<double>(duration.count() * k / 11.0));
    kill(pid, SIGKILL);
    int status = 0;
    waitpid(pid, &status, 0);
    if (exit_code(status) == 128 + SIGKILL) {
      ++killed;
      auto resumed = run_motionkit(args + " --resume", here);
      if (resumed.exit_code == 2 && resumed.err.find("no interrupted run to resume") != std::string::npos) {
        resumed = run_motionkit(args, here);  // killed before it had a manifest
      }
      const bool complete = resumed.exit_code == 2 && resumed.err.find("the run is complete, nothing to resume") !=
                                                          std::string::npos;  // killed after its last step
      ASSERT_TRUE(resumed.exit_code == 0 || complete) << "kill point " << k << ": " << resumed.err;
    }
    std::string difference;
    EXPECT_TRUE(same_results(dir / "whole" / "out.h5", here / "out.h5", difference)) << "kill point " << k << ": "
                                                                                     << difference;
    EXPECT_FALSE(std::filesystem::exists(here / "out.h5.parts")) << "kill point " << k;
    for (const auto& entry : std::filesystem::directory_iterator(here)) {
      EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos)
          << "kill point " << k << ": " << entry.path();
    }
  }
  EXPECT_GE(killed, 5) << "most kill points must land inside the run";
}

// While one run writes out.h5, a second (even with --force) and a report into it are refused
// naming the writer, and the first run completes untouched.
// A run killed after its output was in place but before it removed its parts leaves both;
// --resume then removes the parts and keeps the output. (The same state, made here: a
// complete output, and the parts of the same run with --force killed before it replaced it.)
// With the output and no parts there is nothing to resume.
TEST(CliRun, ResumeAfterTheOutputWasWrittenOnlyTidiesUp) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --trials 3 --seed 2", dir.path()).exit_code, 0);
  const std::string args = "run rec.csv -o out.h5 --threads 1 --part-size 1";
  ASSERT_EQ(run_motionkit(args, dir.path()).exit_code, 0);
  std::filesystem::copy_file(dir / "out.h5", dir / "whole.h5");
  ASSERT_EQ(interrupt_motionkit(args + " --force", dir.path(), dir / "out.h5.parts" / "part-000000.h5", SIGKILL),
            128 + SIGKILL);
  auto r = run_motionkit(args + " --resume", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("out.h5 is complete (its run was stopped after writing it); removed out.h5.parts"),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.h5.parts"));
  std::string difference;
  EXPECT_TRUE(same_results(dir / "whole.h5", dir / "out.h5", difference)) << difference;
  r = run_motionkit(args + " --resume", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: out.h5: exists and out.h5.parts does not: the run is complete, nothing to resume "
                              "(pass --force to run it again)");
}

TEST(CliRun, ASecondWriterOfTheSameOutputIsRefused) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 6 --seed 7", dir.path()).exit_code, 0);
  const pid_t first = spawn_motionkit("run rec.csv -o out.h5 --threads 1 --part-size 1", dir.path());
  for (int i = 0; i < 30000 && !std::filesystem::exists(dir / "out.h5.parts" / "part-000000.h5"); ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  const auto second = run_motionkit("run rec.csv -o out.h5 --force", dir.path());
  const auto report = run_motionkit("report rec.csv -o out.h5", dir.path());
  int status = 0;
  waitpid(first, &status, 0);
  ASSERT_EQ(exit_code(status), 0);
  EXPECT_EQ(second.exit_code, 2);
  EXPECT_NE(last_line(second.err).find("error: out.h5: another motionkit process (pid " + std::to_string(first) +
                                       ") is writing it; wait for it to finish or choose another output"),
            std::string::npos)
      << second.err;
  EXPECT_EQ(report.exit_code, 2) << report.err;
  EXPECT_TRUE(std::filesystem::exists(dir / "out.h5"));
  EXPECT_FALSE(std::filesystem::exists(dir / ".out.h5.lock"));  // removed by its owner at exit
  // A lock left by a killed process holds nothing: the next run takes it.
  dir.write(".out.h5.lock", "999999999\n");
  EXPECT_EQ(run_motionkit("run rec.csv -o out.h5 --force", dir.path()).exit_code, 0);
  // A file of that name that is no lock is the user's: refused, kept as it was.
  dir.write(".out.h5.lock", "my notes\n");
  const auto mine = run_motionkit("run rec.csv -o out.h5 --force", dir.path());
  EXPECT_EQ(mine.exit_code, 2);
  EXPECT_NE(last_line(mine.err).find(".out.h5.lock: exists and is not a motionkit lock file"), std::string::npos)
      << mine.err;
  std::ifstream kept(dir / ".out.h5.lock");
  std::string line;
  std::getline(kept, line);
  EXPECT_EQ(line, "my notes");
}

// A run killed before its manifest was in place leaves at most the manifest's temporary; the
// next run removes it and starts. A parts directory holding a file of the user's is refused.
TEST(CliRun, APartsDirectoryWithoutAManifestIsAKilledRunsStart) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --trials 2 --seed 2", dir.path()).exit_code, 0);
  std::filesystem::create_directories(dir / "out.h5.parts");
  dir.write("out.h5.parts/run.manifest.tmp-999999999-abc123", "config");
  auto r = run_motionkit("run rec.csv -o out.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "out.h5.parts"));
  std::filesystem::create_directories(dir / "o2.h5.parts");
  dir.write("o2.h5.parts/notes.txt", "mine");
  r = run_motionkit("run rec.csv -o o2.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: o2.h5.parts exists and is not a motionkit run's parts directory; move it away");
  EXPECT_TRUE(std::filesystem::exists(dir / "o2.h5.parts" / "notes.txt"));
  // Parts without a manifest are no killed run's (a run writes its manifest first): kept.
  std::filesystem::create_directories(dir / "o3.h5.parts");
  dir.write("o3.h5.parts/part-000000.h5", "someone's file");
  r = run_motionkit("run rec.csv -o o3.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_TRUE(std::filesystem::exists(dir / "o3.h5.parts" / "part-000000.h5"));
}

// --resume refuses a trial sheet that changed since the interrupted run, even when its size
// and modification time are the same.
TEST(CliRun, ResumeRefusesAChangedTrialSheet) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate fitts -o f.csv --trials 4 --seed 3", dir.path()).exit_code, 0);
  const std::filesystem::path sheet = dir / "f.trials.csv";
  const int code = interrupt_motionkit("run f.csv --trials f.trials.csv -o out.h5 --threads 1 --part-size 1", dir.path(),
                                       dir / "out.h5.parts" / "part-000000.h5", SIGKILL);
  ASSERT_NE(code, -1) << "the run ended before it could be interrupted";
  const auto time = std::filesystem::last_write_time(sheet);
  std::string text;
  {
    std::ifstream in(sheet);
    std::stringstream all;
    all << in.rdbuf();
    text = all.str();
  }
  const size_t at = text.find(",0.01,");
  ASSERT_NE(at, std::string::npos) << text;
  text.replace(at, 6, ",0.02,");  // one width changed, the same size
  dir.write("f.trials.csv", text);
  std::filesystem::last_write_time(sheet, time);
  const auto r = run_motionkit("run f.csv --trials f.trials.csv -o out.h5 --threads 1 --part-size 1 --resume", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("the interrupted run had other options or inputs (was 'sheet f.trials.csv"),
            std::string::npos)
      << r.err;
}

TEST(CliRun, ResumeRefusesADifferentRunOrNoRun) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --trials 2 --seed 2", dir.path()).exit_code, 0);
  auto r = run_motionkit("run rec.csv -o out.h5 --resume", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: out.h5.parts: no interrupted run to resume (run without --resume)");
  std::filesystem::create_directories(dir / "out.h5.parts");
  dir.write("out.h5.parts/run.manifest", "config {}\n");
  r = run_motionkit("run rec.csv -o out.h5 --resume", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("the interrupted run had other options or inputs"), std::string::npos) << r.err;
  r = run_motionkit("run rec.csv -o out.h5 --part-size 0", dir.path());
  EXPECT_EQ(last_line(r.err), "error: --part-size = 0: must be at least 1");
}

TEST(CliExport, TidyCsvThatPandasReads) {
  TempDir dir;
  make_study(dir);
  ASSERT_EQ(run_motionkit("run --config study.ini", dir.path()).exit_code, 2);
  auto r = run_motionkit("export results.h5 --table movements -o movements.csv", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ASSERT_EQ(run_motionkit("export results.h5 --table subjects -o subjects.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export results.h5 --table failures -o failures.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export results.h5 --table fitts -o fitts_table.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export results.h5 --table fitts_conditions -o conditions.csv", dir.path()).exit_code, 0);
  r = run_motionkit("export results.h5 --table fits -o x.csv", dir.path());
  EXPECT_EQ(last_line(r.err), "error: table = 'fits': must be movements, subjects, trials, failures, fitts or fitts_conditions");
  r = run_motionkit("export results.h5 --table movements -o results.h5 --force", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  if (std::system("/usr/bin/python3 -c 'import pandas, h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no pandas";
  dir.write("check.py",
            "import pandas, h5py\n"
            "m = pandas.read_csv('movements.csv')\n"
            "h = pandas.DataFrame(h5py.File('results.h5')['summary/movements'][()])\n"
            "assert m.shape == h.shape, (m.shape, h.shape)\n"
            "assert list(m.columns[:3]) == ['subject', 'trial', 'movement']\n"
            "assert (m['minjerk_T'] > 0).all() and m['meta_target_width'].notna().sum() == 48\n"
            "f = pandas.read_csv('failures.csv')\n"
            "assert list(f['stage']) == ['denoise'] and 'at least 3 samples' in f['message'][0]\n"
            "s = pandas.read_csv('subjects.csv')\n"
            "assert list(s['subject']) == ['S01', 'S02'] and (s['fitts_shannon_b'] > 0).all()\n"
            "t = pandas.read_csv('fitts_table.csv')\n"
            "assert sorted(set(t['subject'])) == ['S01', 'S02'] and len(t) == 14, t\n"
            "sh = t[t['model'] == 'shannon']\n"
            "assert list(sh['id']) == ['effective'] * 2 and list(sh['on']) == ['means'] * 2\n"
            "assert (sh['b'].to_numpy() == s['fitts_shannon_b'].to_numpy()).all()\n"
            "assert list(t['mt'].unique()) == ['fit: minimum-jerk T']\n"
            "c = pandas.read_csv('conditions.csv')\n"
            "assert len(c) > 0 and (c['We'] > 0).all() and set(c['endpoint']) == {'movement end'}, c\n"
            "print('ok')\n");
  EXPECT_EQ(std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 check.py").c_str()), 0);
}

}  // namespace
}  // namespace motionkit
