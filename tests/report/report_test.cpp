// motionkit report end to end: pages and figures from a run, atomic output, and the errors
// (a file without /summary, an existing directory, a --trial that names no trial), and a
// figure that cannot be drawn giving its reason on the page. That the figures are drawn is
// checked in Chromium by check_report.py; how they are built, in figures_test.cpp.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "motionkit/core/error.hpp"
#include "motionkit/report/report.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Report, PagesFiguresAndErrors) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 2 --noise-sd 0.0003 --seed 8", dir.path())
                .exit_code,
            0);
  ASSERT_EQ(run_motionkit("import rec.csv -o imported.h5", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("run rec.csv -o results.h5", dir.path()).exit_code, 0);
  auto r = run_motionkit("report results.h5 -o report --max-trials 1", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(3 pages, "), std::string::npos) << r.out;
  const std::string index = read(dir / "report" / "index.html");
  EXPECT_NE(index.find("href=\"subject-S01.html\""), std::string::npos);
  EXPECT_NE(index.find("data-figure=\"all-u-norm\""), std::string::npos);
  const std::string s01 = read(dir / "report" / "subject-S01.html");
  for (const char* id : {"order1", "order5", "lambda-jerk", "lambda-error", "t0-path", "t0-speed", "t0-fits", "t0-d3"}) {
    EXPECT_NE(s01.find("data-figure=\"" + std::string(id) + "\""), std::string::npos) << id;
  }
  EXPECT_NE(s01.find("The first 1 of 2 trials"), std::string::npos);
  // Offline: nothing is fetched.
  for (const std::string& page : {index, s01}) {
    EXPECT_EQ(page.find("src=\"http"), std::string::npos);
    EXPECT_EQ(page.find("<link"), std::string::npos);
    EXPECT_EQ(page.find("<script"), std::string::npos);
  }
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }

  r = run_motionkit("report results.h5 -o report", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: report: exists; pass --force to replace it");
  EXPECT_EQ(run_motionkit("report results.h5 -o report --force --max-trials 1", dir.path()).exit_code, 0);
  r = run_motionkit("report imported.h5 -o report2", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: imported.h5: no /summary tables (motionkit run) and no /benchmark tables "
                              "(motionkit benchmark-mg): nothing to report");
  EXPECT_FALSE(std::filesystem::exists(dir / "report2"));
  r = run_motionkit("report results.h5 -o report3 --trial S01/nope", dir.path());
  EXPECT_EQ(last_line(r.err), "error: trial = 'S01/nope': results.h5 has no such trial");
  r = run_motionkit("report results.h5 -o report3 --trial S01", dir.path());
  EXPECT_EQ(last_line(r.err), "error: trial = 'S01': must be SUBJECT/TRIAL");
  r = run_motionkit("report results.h5 -o report3 --max-trials 0", dir.path());
  EXPECT_EQ(last_line(r.err), "error: max_trials = 0: must be at least 1");
}

// One time step of S01's first trial made uneven: the FIR (which needs even sampling) cannot be
// computed, and the page says so where the comparison would be; the JA panels are drawn.
TEST(Report, AFigureThatCannotBeDrawnSaysWhy) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 1 --trials 1 --noise-sd 0.0003 --seed 8", dir.path())
                .exit_code,
            0);
  std::string csv = read(dir / "rec.csv");
  const std::string second = "\nS01,recording001,0.005,";
  const size_t at = csv.find(second);
  ASSERT_NE(at, std::string::npos);
  csv.replace(at, second.size(), "\nS01,recording001,0.006,");
  std::ofstream(dir / "uneven.csv") << csv;
  ASSERT_EQ(run_motionkit("run uneven.csv -o results.h5", dir.path()).exit_code, 0);
  const auto r = run_motionkit("report results.h5 -o report", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = read(dir / "report" / "subject-S01.html");
  EXPECT_NE(page.find("<p class=\"note missing\" data-figure-missing=\"fir\">No FIR comparison: fir needs even "
                      "sampling; step 0.006 s at sample 1 differs from the mean step"),
            std::string::npos);
  for (const char* id : {"order1", "order5", "lambda-jerk", "lambda-error", "t0-path", "t0-d3"}) {
    EXPECT_NE(page.find("data-figure=\"" + std::string(id) + "\""), std::string::npos) << id;
  }
  EXPECT_EQ(page.find("windowed-sinc FIR ("), std::string::npos);  // no caption names a FIR drawn
}

TEST(ReportOptions, ValidateNamesTheField) {
  report::ReportOptions o;
  o.lambda_points = 2;
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "lambda_points = 2: must be at least 3");
  }
}

}  // namespace
}  // namespace motionkit
