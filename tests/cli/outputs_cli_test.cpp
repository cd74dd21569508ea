// What every command does with its outputs (docs/cli.md "Outputs"): nothing it did not write
// is ever deleted or replaced, with or without --force; outputs are synced around their
// renames; a full disk or an I/O error ends a command with exit 1 and one line naming the file
// and the OS error, leaving nothing half-written; inputs without trials, invalid Fitts widths
// and absurd numeric options are errors.

#include <gtest/gtest.h>
#include <sys/mount.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "motionkit/io/output.hpp"
#include "motionkit/io/results.hpp"
#include "support/c3d_writer.hpp"
#include "support/file_text.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

namespace fs = std::filesystem;
using test::last_line;
using test::run_motionkit;
using test::TempDir;

// Every file under `dir` with its contents, to show that a refused command changed nothing.
std::map<std::string, std::string> snapshot(const fs::path& dir) {
  std::map<std::string, std::string> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == ".stdout" || name == ".stderr") continue;
    files[fs::relative(e.path(), dir).string()] = e.is_regular_file() ? test::file_text(e.path()) : "(directory)";
  }
  return files;
}

std::vector<std::string> temporaries_under(const fs::path& dir) {
  std::vector<std::string> found;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.path().filename().string().find(".tmp-") != std::string::npos) found.push_back(e.path().string());
  }
  return found;
}

// A study with a results file of `motionkit run` in dir/d, beside the user's own notes.
void make_results(const TempDir& dir) {
  fs::create_directories(dir / "d");
  ASSERT_EQ(run_motionkit("generate recording -o d/rec.csv --trials 2 --noise-sd 0.0003 --seed 5", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("run d/rec.csv -o d/res.h5", dir.path()).exit_code, 0);
  dir.write("d/notes.txt", "the user's own notes");
}

TEST(CliOutputs, ReportForceNeverDeletesAFolderOrAnInput) {
  TempDir dir;
  make_results(dir);
  fs::create_directories(dir / "home");
  dir.write("home/.bashrc", "mine");
  const auto before = snapshot(dir.path());
  const std::string home = "HOME='" + (dir / "home").string() + "'";
  struct Case {
    std::string arguments, message;
  };
  const std::vector<Case> cases = {
      {"report d/res.h5 -o d --force", "d: holds the input d/res.h5"},
      {"report d/res.h5 -o d/res.h5 --force", "the output is also an input"},
      {"report d/res.h5 -o . --force", "holds the input"},
      {"report d/res.h5 -o .. --force", "holds the input"},
      {"report d/res.h5 -o '" + dir.path().string() + "' --force", "holds the input"},
      {"report d/res.h5 -o / --force", "/: holds the input"},
      {"report d/res.h5 -o ~ --force", "carries no motionkit marker"},
      {"report d/res.h5 -o d/notes.txt --force", "is a file; -o takes a directory"},
  };
  for (const auto& c : cases) {
    const auto r = run_motionkit(c.arguments, dir.path(), home);
    EXPECT_EQ(r.exit_code, 2) << c.arguments << "\n" << r.err;
    EXPECT_NE(last_line(r.err).find(c.message), std::string::npos) << c.arguments << "\n" << r.err;
    EXPECT_EQ(snapshot(dir.path()), before) << c.arguments;
  }
}

TEST(CliOutputs, ForceReplacesOnlyAnEarlierOutputOfTheSameCommand) {
  TempDir dir;
  make_results(dir);
  // A report directory: replaced whole by a later report, refused once it holds the user's file.
  ASSERT_EQ(run_motionkit("report d/res.h5 -o rep", dir.path()).exit_code, 0);
  EXPECT_EQ(output_owner(dir / "rep"), "report");
  auto r = run_motionkit("report d/res.h5 -o rep", dir.path());
  EXPECT_EQ(last_line(r.err), "error: rep: exists; pass --force to replace it");
  r = run_motionkit("report d/res.h5 -o rep --force", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(temporaries_under(dir.path()).empty());
  dir.write("rep/my-figure.svg", "<svg/>");
  r = run_motionkit("report d/res.h5 -o rep --force", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("holds 'my-figure.svg', which motionkit report did not write"), std::string::npos)
      << r.err;
  EXPECT_EQ(test::file_text(dir / "rep/my-figure.svg"), "<svg/>");
  EXPECT_TRUE(fs::exists(dir / "rep/index.html"));
  // An empty folder the user made is taken without --force.
  fs::create_directories(dir / "empty");
  EXPECT_EQ(run_motionkit("report d/res.h5 -o empty", dir.path()).exit_code, 0);

  // Files: each command replaces its own outputs only.
  dir.write("mine.csv", "subject,trial\nmy,own\n");
  dir.write("mine.h5", "not even HDF5");
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"export d/res.h5 -o mine.csv --force", "mine.csv: exists and carries no motionkit marker"},
      {"generate reach -o mine.csv --force", "mine.csv: exists and carries no motionkit marker"},
      {"import d/rec.csv -o mine.h5 --force", "mine.h5: exists and carries no motionkit marker"},
      {"run d/res.h5 -o d/res.h5 --force", "the output is also an input"},
  };
  for (const auto& [arguments, message] : refused) {
    r = run_motionkit(arguments, dir.path());
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_NE(last_line(r.err).find(message), std::string::npos) << arguments << "\n" << r.err;
  }
  EXPECT_EQ(test::file_text(dir / "mine.csv"), "subject,trial\nmy,own\n");
  EXPECT_EQ(test::file_text(dir / "mine.h5"), "not even HDF5");
  ASSERT_EQ(run_motionkit("import d/rec.csv -o imported.h5", dir.path()).exit_code, 0);
  r = run_motionkit("denoise d/rec.csv -o imported.h5 --force", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("imported.h5: exists and was written by motionkit import; --force replaces only an "
                                  "earlier output of motionkit denoise"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(run_motionkit("import d/rec.csv -o imported.h5 --force", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export d/res.h5 -o m.csv", dir.path()).exit_code, 0);
  EXPECT_EQ(run_motionkit("export d/res.h5 -o m.csv --force", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("generate reach -o g.csv", dir.path()).exit_code, 0);
  EXPECT_EQ(run_motionkit("generate reach -o g.csv --force --seed 2", dir.path()).exit_code, 0);
  EXPECT_TRUE(temporaries_under(dir.path()).empty());
}

TEST(CliOutputs, AnInterruptedRunsPartsAreDiscardedOnlyWithForce) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --trials 2 --seed 2", dir.path()).exit_code, 0);
  fs::create_directories(dir / "out.h5.parts");
  dir.write("out.h5.parts/run.manifest", "config {}\n");
  dir.write("out.h5.parts/part-000000.h5", "a part");
  auto r = run_motionkit("run rec.csv -o out.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: out.h5.parts: holds an interrupted run (1 complete parts); pass --resume to "
                              "finish it, or --force to discard it and start over");
  EXPECT_EQ(test::file_text(dir / "out.h5.parts/part-000000.h5"), "a part");
  dir.write("out.h5.parts/keep.txt", "mine");
  r = run_motionkit("run rec.csv -o out.h5 --force", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(last_line(r.err).find("holds 'keep.txt', which motionkit run did not write"), std::string::npos) << r.err;
  EXPECT_EQ(test::file_text(dir / "out.h5.parts/keep.txt"), "mine");
  fs::remove(dir / "out.h5.parts/keep.txt");
  r = run_motionkit("run rec.csv -o out.h5 --force", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_FALSE(fs::exists(dir / "out.h5.parts"));
  EXPECT_TRUE(fs::exists(dir / "out.h5"));
}

// The calls the preloaded shim (tests/support/io_shim.c) saw, one per line.
std::vector<std::string> shim_log(const fs::path& log) {
  std::vector<std::string> lines;
  std::ifstream in(log);
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::string shim_environment(const fs::path& log, const std::string& more = "") {
  // The sanitizer runtime would refuse to come after a preloaded library without the option.
  const char* asan = std::getenv("ASAN_OPTIONS");
  return "LD_PRELOAD='" MOTIONKIT_IO_SHIM "' MOTIONKIT_SHIM_LOG='" + log.string() + "' ASAN_OPTIONS='" +
         (asan ? std::string(asan) + ":" : std::string()) + "verify_asan_link_order=0' " + more;
}

// The index of the first line of `log` from `from` on that matches `pattern`, or -1.
long find_line(const std::vector<std::string>& log, const std::string& pattern, size_t from = 0) {
  const std::regex re(pattern);
  for (size_t i = from; i < log.size(); ++i) {
    if (std::regex_match(log[i], re)) return static_cast<long>(i);
  }
  return -1;
}

std::string quoted(const fs::path& p) { return std::regex_replace(p.string(), std::regex(R"([.^$|()\[\]{}*+?\\])"), R"(\$&)"); }

// The output `name` under `dir` was synced as a temporary, renamed into place, then its folder synced.
void expect_durable(const std::vector<std::string>& log, const fs::path& dir, const std::string& name) {
  const std::string temp = quoted(dir / name) + R"(\.tmp-\d+-\w{6})";
  const long synced = find_line(log, "fsync " + temp);
  ASSERT_GE(synced, 0) << name << ": no fsync of its temporary";
  const long renamed = find_line(log, "rename " + temp + " " + quoted(dir / name), static_cast<size_t>(synced));
  ASSERT_GE(renamed, 0) << name << ": no rename of the synced temporary into place";
  EXPECT_GE(find_line(log, "fsync " + quoted(dir), static_cast<size_t>(renamed)), 0)
      << name << ": its folder is not synced after the rename";
}

TEST(CliOutputs, EveryOutputIsSyncedBeforeItsRenameAndItsFolderAfter) {
  TempDir dir;
  const fs::path log = dir / "calls.log";
  const fs::path here = fs::canonical(dir.path());
  auto run = [&](const std::string& arguments) {
    fs::remove(log);
    const auto r = run_motionkit(arguments, dir.path(), shim_environment(log));
    EXPECT_EQ(r.exit_code, 0) << arguments << "\n" << r.err;
    return shim_log(log);
  };
  auto lines = run("generate fitts -o g.csv --trials 1 --seed 3");
  for (const char* name : {"g.csv", "g.truth.h5", "g.trials.csv"}) expect_durable(lines, here, name);
  expect_durable(run("import g.csv -o i.h5"), here, "i.h5");
  // One trial per condition: no effective width, so the nominal ID.
  lines = run("run g.csv --trials g.trials.csv -o r.h5 --part-size 4 --id nominal");
  expect_durable(lines, here / "r.h5.parts", "run.manifest");
  expect_durable(lines, here / "r.h5.parts", "part-000000.h5");
  expect_durable(lines, here, "r.h5");
  expect_durable(run("export r.h5 -o m.csv"), here, "m.csv");
  expect_durable(run("generate lasa -o l.mat"), here, "l.mat");
  // The report: each page synced in the temporary directory, the directory synced, renamed
  // into place, then the folder synced.
  lines = run("report r.h5 -o rep");
  const std::string temp = quoted(here / "rep") + R"(\.tmp-\d+-\w{6})";
  const long page = find_line(lines, "fsync " + temp + "/index\\.html");
  ASSERT_GE(page, 0);
  const long directory = find_line(lines, "fsync " + temp, static_cast<size_t>(page));
  ASSERT_GE(directory, 0);
  const long renamed = find_line(lines, "rename " + temp + " " + quoted(here / "rep"), static_cast<size_t>(directory));
  ASSERT_GE(renamed, 0);
  EXPECT_GE(find_line(lines, "fsync " + quoted(here), static_cast<size_t>(renamed)), 0);
}

// One failing command: exit 1, its last line naming `output` and the OS error, nothing in
// dir/out but the filler of a full disk and a run's complete parts (which the message names),
// and no temporary left anywhere in `dir`.
void expect_clean_failure(const test::CommandResult& r, const std::string& arguments, const fs::path& dir,
                          const std::string& output, const std::string& os_error) {
  EXPECT_EQ(r.exit_code, 1) << arguments << "\n" << r.err;
  const std::string line = last_line(r.err);
  EXPECT_EQ(line.rfind("error: ", 0), 0u) << arguments << "\n" << r.err;
  EXPECT_NE(line.find(output), std::string::npos) << arguments << "\n" << r.err;
  EXPECT_NE(line.find(os_error), std::string::npos) << arguments << "\n" << r.err;
  for (const auto& e : fs::directory_iterator(dir / "out")) {
    const std::string name = e.path().filename().string();
    const bool kept_parts = name == "r.h5.parts" && line.find("complete parts are kept in out/r.h5.parts") != std::string::npos;
    EXPECT_TRUE(name == "filler" || kept_parts) << arguments << ": left " << name << "\n" << r.err;
  }
  const auto temporaries = temporaries_under(dir);
  EXPECT_TRUE(temporaries.empty()) << arguments << ": " << (temporaries.empty() ? "" : temporaries.front());
}

// Bytes of a file, or of the files in a directory.
uintmax_t bytes_of(const fs::path& path) {
  if (!fs::is_directory(path)) return fs::file_size(path);
  uintmax_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(path)) total += e.is_regular_file() ? e.file_size() : 0;
  return total;
}

struct Writer {
  std::string arguments, output;  // output under out/
  std::string named = output;     // what the error names (generate: the first of its files that fails)
  uintmax_t size = 0;             // bytes of a complete output
};

// Every writer with its output under dir/out/, run once as it is to learn the output's size
// (the outputs are removed again).
std::vector<Writer> measured_writers(const TempDir& dir) {
  EXPECT_EQ(run_motionkit("generate reach --trials 40 --noise-sd 0.0003 -o big.csv", dir.path()).exit_code, 0);
  EXPECT_EQ(run_motionkit("generate recording --trials 2 --noise-sd 0.0003 -o rec.csv", dir.path()).exit_code, 0);
  EXPECT_EQ(run_motionkit("run rec.csv -o res.h5", dir.path()).exit_code, 0);
  std::vector<Writer> writers = {
      {"import big.csv -o out/i.h5", "out/i.h5"},
      {"denoise big.csv -o out/d.h5 --lambda 25", "out/d.h5"},
      {"run big.csv -o out/r.h5 --part-size 8", "out/r.h5"},
      {"export res.h5 -o out/m.csv", "out/m.csv"},
      {"report res.h5 -o out/rep", "out/rep"},
      {"generate reach --trials 40 -o out/g.csv", "out/g.csv", "out/g."},
      {"generate lasa --trials 40 -o out/l.mat", "out/l.mat"},
  };
  fs::create_directories(dir / "out");
  for (Writer& w : writers) {
    const auto r = run_motionkit(w.arguments, dir.path());
    EXPECT_EQ(r.exit_code, 0) << w.arguments << "\n" << r.err;
    w.size = bytes_of(dir / w.output);
    if (w.output == "out/g.csv") w.size += bytes_of(dir / "out/g.truth.h5");
  }
  fs::remove_all(dir / "out");
  fs::create_directories(dir / "out");
  return writers;
}

// Whatever a failed writer kept for --resume (run's complete parts) goes before the next case.
void clear_outputs(const TempDir& dir) {
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir / "out", ec)) {
    if (e.path().filename() != "filler") fs::remove_all(e.path(), ec);
  }
}

// Fills the file system of `dir` but for about `free` bytes (whole pages).
void fill_leaving(const fs::path& dir, uintmax_t free) {
  const fs::path filler = dir / "filler";
  {
    std::ofstream out(filler, std::ios::binary | std::ios::trunc);
    const std::string block(1 << 16, 'x');
    while (out.write(block.data(), static_cast<std::streamsize>(block.size()))) {
    }
  }
  const uintmax_t full = fs::file_size(filler);
  fs::resize_file(filler, full > free ? full - free : 0);
}

TEST(CliOutputs, AFullDiskEndsEveryWriterCleanly) {
  TempDir dir;
  const auto writers = measured_writers(dir);
  const fs::path out = dir / "out";
  if (::mount("tmpfs", out.c_str(), "tmpfs", 0, "size=8m") != 0) {
    GTEST_SKIP() << "cannot mount a small tmpfs here (" << std::strerror(errno)
                 << "); InjectedWriteAndSyncFaultsEndEveryWriterCleanly covers the same faults";
  }
  for (const Writer& w : writers) {
    for (const uintmax_t free : {uintmax_t{0}, w.size / 2}) {
      fill_leaving(out, free);
      const auto r = run_motionkit(w.arguments, dir.path());
      expect_clean_failure(r, w.arguments + " [" + std::to_string(free) + " bytes free]", dir.path(), w.named,
                           "No space left on device");
      clear_outputs(dir);
    }
  }
  ::umount2(out.c_str(), MNT_DETACH);
}

// A read-only output folder (a read-only tmpfs: root ignores permission bits): every writer
// fails before computing anything, exit 1, naming the folder's lock file and the OS error.
TEST(CliOutputs, AReadOnlyFolderEndsEveryWriterCleanly) {
  TempDir dir;
  const auto writers = measured_writers(dir);
  const fs::path out = dir / "out";
  if (::mount("tmpfs", out.c_str(), "tmpfs", MS_RDONLY, "size=1m") != 0) {
    GTEST_SKIP() << "cannot mount a read-only tmpfs here (" << std::strerror(errno) << ")";
  }
  for (const Writer& w : writers) {
    const auto r = run_motionkit(w.arguments, dir.path());
    expect_clean_failure(r, w.arguments, dir.path(), "out/.", "Read-only file system");
    EXPECT_NE(last_line(r.err).find("cannot create the output's lock file"), std::string::npos) << r.err;
  }
  ::umount2(out.c_str(), MNT_DETACH);
}

TEST(CliOutputs, InjectedWriteAndSyncFaultsEndEveryWriterCleanly) {
  TempDir dir;
  const auto writers = measured_writers(dir);
  const std::string fault_dir = "MOTIONKIT_SHIM_DIR='" + fs::canonical(dir / "out").string() + "'";
  for (const Writer& w : writers) {
    if (w.output == "out/l.mat") continue;  // matio writes through stdio, which the shim cannot reach
    // Writes failing from the first byte, a third of the way and two thirds of the way in;
    // then a failing fsync.
    std::vector<std::string> faults;
    for (const uintmax_t at : {uintmax_t{0}, w.size / 3, 2 * w.size / 3}) faults.push_back("MOTIONKIT_SHIM_ENOSPC=" + std::to_string(at));
    faults.push_back("MOTIONKIT_SHIM_FSYNC_EIO=1");
    for (const auto& fault : faults) {
      const auto r = run_motionkit(w.arguments, dir.path(), shim_environment(dir / "calls.log", fault_dir + " " + fault));
      expect_clean_failure(r, w.arguments + " [" + fault + "]", dir.path(), w.named,
                           fault.find("EIO") != std::string::npos ? "Input/output error" : "No space left on device");
      clear_outputs(dir);
    }
  }
}

// Inputs cut short while a reader reads them (MOTIONKIT_SHIM_TRUNCATE_READ: at its first,
// second, third or fourth read, to nothing, a third, or all but a byte): the import either
// ends with exit 2 and one line naming the file, or — the cut came before the reader took the
// file's size — equals the import of the file as it ended up. Never a crash, never samples
// made up for the part that went missing.
TEST(CliOutputs, AnInputTruncatedWhileReadIsAnErrorOrReadAsItEnds) {
  if (std::system("/usr/bin/python3 -c 'import h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no h5py";
  TempDir dir;
  fs::create_directories(dir / "in");
  ASSERT_EQ(run_motionkit("generate reach --trials 3 --noise-sd 0.0003 -o in/r.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("run in/r.csv -o in/r.h5", dir.path()).exit_code, 0);
  const std::string fault = "MOTIONKIT_SHIM_DIR='" + fs::canonical(dir / "in").string() + "' ";
  int errors = 0;
  for (const char* input : {"in/r.csv", "in/r.h5"}) {
    const fs::path original = dir / "in" / "original";
    fs::copy_file(dir / input, original, fs::copy_options::overwrite_existing);
    const uintmax_t size = fs::file_size(original);
    for (int k = 1; k <= 4; ++k) {
      for (const uintmax_t keep : {uintmax_t{0}, size / 3, size - 1}) {
        const std::string label = std::string(input) + " cut to " + std::to_string(keep) + " bytes at read " +
                                  std::to_string(k);
        fs::copy_file(original, dir / input, fs::copy_options::overwrite_existing);
        fs::remove(dir / "out.h5");
        fs::remove(dir / "ended.h5");
        const auto r = run_motionkit(std::string("import ") + input + " -o out.h5", dir.path(),
                                     shim_environment(dir / "calls.log", fault + "MOTIONKIT_SHIM_TRUNCATE_READ=" +
                                                                            std::to_string(k) + ":" + std::to_string(keep)));
        if (r.exit_code != 0) {
          ++errors;
          EXPECT_EQ(r.exit_code, 2) << label << "\n" << r.err;
          EXPECT_NE(r.err.find(input), std::string::npos) << label << "\n" << r.err;
          EXPECT_FALSE(fs::exists(dir / "out.h5")) << label;
          continue;
        }
        fs::rename(dir / "out.h5", dir / "ended.h5");  // the same command line next: the same config attribute
        const auto ended = run_motionkit(std::string("import ") + input + " -o out.h5", dir.path());
        ASSERT_EQ(ended.exit_code, 0) << label << ": the import succeeded, but the file as it ended is refused:\n"
                                      << ended.err;
        const std::string command = "/usr/bin/python3 '" MOTIONKIT_TEST_SUPPORT "/compare_results.py' '" +
                                    (dir / "out.h5").string() + "' '" + (dir / "ended.h5").string() + "' >/dev/null 2>&1";
        EXPECT_EQ(std::system(command.c_str()), 0) << label << ": the import differs from the file as it ended";
      }
    }
    fs::copy_file(original, dir / input, fs::copy_options::overwrite_existing);
  }
  EXPECT_GT(errors, 0) << "no cut landed while a reader was reading";
}

TEST(CliOutputs, InputsWithoutTrialsAreErrorsNamingTheFile) {
  TempDir dir;
  {
    ResultsWriter w(dir / "empty.h5", {"motionkit", "motionkit import x -o empty.h5", "{}"});
    w.commit();
  }
  test::C3dSpec analog_only;  // POINT:USED = 0: 50 frames of analog data only
  analog_only.frames = 50;
  dir.write("nopoints.c3d", test::make_c3d(analog_only));
  for (const char* input : {"empty.h5", "nopoints.c3d"}) {
    for (const char* command : {"import", "run"}) {
      const auto r = run_motionkit(std::string(command) + " " + input + " -o out.h5", dir.path());
      EXPECT_EQ(r.exit_code, 2) << command << " " << input << "\n" << r.err;
      EXPECT_NE(r.err.find(std::string("error: ") + input + ": holds no trials"), std::string::npos) << r.err;
      EXPECT_FALSE(fs::exists(dir / "out.h5"));
    }
  }
}

TEST(CliOutputs, InvalidFittsWidthsAreErrorsNamingTheTrialAndCounted) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate fitts -o f.csv --trials 2 --noise-sd 0.0003 --seed 4", dir.path()).exit_code, 0);
  // Three rows of the generator's sheet get a width of 0, −0.01 and NaN.
  std::stringstream sheet(test::file_text(dir / "f.trials.csv"));
  std::string header, line, edited;
  std::getline(sheet, header);
  edited = header + "\n";
  const auto columns = std::count(header.begin(), header.begin() + static_cast<long>(header.find("target_width")), ',');
  std::vector<std::string> bad_trials;
  const char* widths[] = {"0", "-0.01", "nan"};
  for (int row = 0; std::getline(sheet, line); ++row) {
    if (row < 3) {
      std::vector<std::string> cells;
      std::stringstream fields(line);
      for (std::string cell; std::getline(fields, cell, ',');) cells.push_back(cell);
      cells[static_cast<size_t>(columns)] = widths[row];
      bad_trials.push_back(cells[0] + "/" + cells[1]);
      line.clear();
      for (size_t i = 0; i < cells.size(); ++i) line += (i ? "," : "") + cells[i];
    }
    edited += line + "\n";
  }
  dir.write("bad.trials.csv", edited);
  auto r = run_motionkit("run f.csv --trials bad.trials.csv -o out.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  for (const auto& trial : bad_trials) {
    EXPECT_NE(r.err.find(trial + ": fitts: "), std::string::npos) << trial << "\n" << r.err;
  }
  EXPECT_NE(r.err.find("target_width = 0: must be a finite width > 0 (in m)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("target_width = nan: must be a finite width > 0"), std::string::npos) << r.err;
  const auto failures = read_table(dir / "out.h5", "summary/failures");
  ASSERT_TRUE(failures.has_value());
  EXPECT_EQ(std::count(failures->strings("stage").begin(), failures->strings("stage").end(), "fitts"), 3);
  // The other trials still give their subject's Fitts statistics.
  const auto subjects = read_table(dir / "out.h5", "summary/subjects");
  ASSERT_TRUE(subjects.has_value());
  for (double b : subjects->numbers("fitts_shannon_b")) EXPECT_GT(b, 0.0);
}

TEST(CliOutputs, IdsKeepTheirSpacesAndLongNamesGetShortPageNames) {
  TempDir dir;
  const std::string long_name(300, 'n');
  std::string csv = "subject,trial,t,x,y\n";
  for (int i = 0; i < 200; ++i) {
    const double t = i * 0.01, x = 0.1 * (t > 0.5 ? 1.0 : t / 0.5);
    csv += " P 1 ,\" trial a \"," + std::to_string(t) + "," + std::to_string(x) + ",0\n";
    csv += long_name + ",b," + std::to_string(t) + "," + std::to_string(x) + ",0\n";
  }
  dir.write("ids.csv", csv);
  ASSERT_EQ(run_motionkit("run ids.csv -o res.h5", dir.path()).exit_code, 0);
  std::set<std::pair<std::string, std::string>> ids;
  for (const Trial& t : read_results(dir / "res.h5", {}).trials) ids.insert({t.subject, t.id});
  EXPECT_EQ(ids, (std::set<std::pair<std::string, std::string>>{{" P 1 ", " trial a "}, {long_name, "b"}}));
  const auto r = run_motionkit("report res.h5 -o rep", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (const auto& e : fs::directory_iterator(dir / "rep")) EXPECT_LE(e.path().filename().string().size(), 255u);
  EXPECT_NE(test::file_text(dir / "rep/index.html").find(long_name), std::string::npos);
}

TEST(CliOutputs, NegativeAndAbsurdNumbersAreRefusedNamingTheOption) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o a.csv", dir.path()).exit_code, 0);
  dir.write("bad.ini", "threads = -1\n");
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"denoise a.csv -o o.h5 --threads -1", "error: --threads = '-1': must be a whole number ≥ 0"},
      {"run a.csv -o o.h5 --threads 100000", "error: --threads = 100000: must be at most 1024 (0 = all cores)"},
      {"denoise a.csv -o o.h5 --config bad.ini", "error: bad.ini:1: threads = '-1': must be a whole number ≥ 0"},
      {"run a.csv -o o.h5 --part-size -5", "error: --part-size = '-5': must be a whole number ≥ 0"},
      {"generate reach -o b.csv --seed -3", "error: --seed = '-3': must be a whole number ≥ 0"},
  };
  for (const auto& [arguments, message] : cases) {
    const auto r = run_motionkit(arguments, dir.path());
    EXPECT_EQ(r.exit_code, 2) << arguments;
    EXPECT_EQ(last_line(r.err), message) << arguments;
  }
  EXPECT_FALSE(fs::exists(dir / "o.h5"));
}

}  // namespace
}  // namespace motionkit
