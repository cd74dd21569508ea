// End-to-end tests of `--config FILE`: the INI grammar, and errors naming the file, the line
// and the rule for every kind of bad line or value.

#include <gtest/gtest.h>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;

TEST(ConfigFile, BadLinesAndValuesNameFileLineAndRule) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o a.csv", dir.path()).exit_code, 0);
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"# study\nthreads = -1\n", "error: c.ini:2: threads = '-1': must be a whole number ≥ 0"},
      {"[run]\npart-size = 99999999999999999999999\n",
       "error: c.ini:2: part-size = '99999999999999999999999': must be a whole number in [0, 18446744073709551615]"},
      {"rate = abc\n", "error: c.ini:1: rate = 'abc': must be a number"},
      {"rate =\n", "error: c.ini:1: rate = '': must be a number"},
      {"max-gap = 0.1\n\nthis is not ini\n", "error: c.ini:3: 'this is not ini' is not 'key = value', '[section]' or a # comment"},
      {"[run\nrate = 1\n", "error: c.ini:1: '[run' is not a section header '[name]'"},
      {"= 5\n", "error: c.ini:1: no key before '='"},
      {"threads = 1\nthreads = 2\n", "error: c.ini:2: threads is set twice (first on line 1)"},
      {"threads = 5000\n", "error: c.ini:1: --threads = 5000: must be at most 1024 (0 = all cores)"},
      {"[run]\nbogus = 1\n", "error: c.ini:2: [run] bogus: not an option of 'motionkit run'"},
      {"[nope]\nrate = 1\n", "error: c.ini:2: unknown section [nope]"},
      {std::string("rate = 1\0\n", 10), "error: c.ini:1: NUL byte; a config file is text"},
  };
  for (const auto& [content, message] : cases) {
    dir.write("c.ini", content);
    const auto r = run_motionkit("run a.csv -o o.h5 --config c.ini", dir.path());
    EXPECT_EQ(r.exit_code, 2) << content;
    EXPECT_EQ(last_line(r.err), message) << content;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "o.h5"));
  const auto r = run_motionkit("run a.csv -o o.h5 --config missing.ini", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: missing.ini: cannot open the config file");
}

TEST(ConfigFile, ByteOrderMarkCrlfCommentsAndSectionsAreRead) {
  TempDir dir;
  dir.write("data.txt", "ms\tX\tY\n0\t10\t20\n10\t11\t21\n20\t12\t22\n");
  dir.write("study.ini",
            "\xEF\xBB\xBF# a study\r\n\r\nsubject = P1   # inline comment\r\n[ import ]\r\ncolumns = t=ms,x=X,y=Y\r\n"
            "time-unit = ms\r\nunit = mm\r\n[generate]\r\nseed = -3\r\n");
  const auto r = run_motionkit("import data.txt --config study.ini -o out.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadResult back = read_results(dir / "out.h5", {});
  ASSERT_EQ(back.trials.size(), 1u);
  EXPECT_EQ(back.trials[0].subject, "P1");
  EXPECT_EQ(back.trials[0].unit, "mm");
  EXPECT_DOUBLE_EQ(back.trials[0].t(2), 0.02);  // time-unit = ms; [generate]'s seed = -3 is not import's
}

// Values that parse but that a command's own option checks refuse later (ReadOptions,
// SmoothingOptions, …) are named with their config line too; the command line's are not.
TEST(ConfigFile, LaterOptionChecksNameTheConfigLine) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o a.csv", dir.path()).exit_code, 0);
  dir.write("rate.ini", "# reader\nrate = nan\n");
  auto r = run_motionkit("import a.csv -o o.h5 --config rate.ini", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: rate.ini:2: rate = nan: must be a finite number ≥ 0 (0 = time column)");
  dir.write("stages.ini", "[denoise]\nlambda = -3\n");
  r = run_motionkit("run a.csv -o o.h5 --config stages.ini", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err).rfind("error: stages.ini:2: lambda = -3: must be a finite number > 0", 0), 0u) << r.err;
  r = run_motionkit("run a.csv -o o.h5 --config stages.ini --lambda -4", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err).rfind("error: lambda = -4: must be", 0), 0u) << r.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "o.h5"));
}

TEST(ConfigFile, TheCommandLineWinsOverABadFileValue) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o a.csv", dir.path()).exit_code, 0);
  dir.write("c.ini", "threads = 5000\n");
  const auto r = run_motionkit("denoise a.csv -o o.h5 --config c.ini --threads 1", dir.path());
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

}  // namespace
}  // namespace motionkit
