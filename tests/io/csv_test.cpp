#include "motionkit/io/csv.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

std::vector<Trial> random_trials(std::mt19937& rng, int dims, int subjects, int per_subject) {
  std::uniform_real_distribution<double> value(-1e3, 1e3);
  std::uniform_real_distribution<double> step(1e-4, 0.05);
  std::uniform_int_distribution<int> length(1, 60);
  std::vector<Trial> trials;
  for (int s = 0; s < subjects; ++s) {
    for (int k = 0; k < per_subject; ++k) {
      Trial t;
      t.subject = "P" + std::to_string(s);
      t.id = "trial " + std::to_string(k);
      const int n = length(rng);
      t.t.resize(n);
      double now = value(rng);
      for (int i = 0; i < n; ++i) t.t(i) = now += step(rng);
      t.positions = Eigen::MatrixXd::NullaryExpr(n, dims, [&] { return value(rng); });
      if (n > 3) t.positions(2, 0) = std::numeric_limits<double>::quiet_NaN();
      trials.push_back(std::move(t));
    }
  }
  return trials;
}

double max_difference(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  EXPECT_EQ(a.rows(), b.rows());
  EXPECT_EQ(a.cols(), b.cols());
  double worst = 0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    const double x = a.data()[i], y = b.data()[i];
    if (std::isnan(x) || std::isnan(y)) {
      EXPECT_EQ(std::isnan(x), std::isnan(y)) << "NaN mismatch at " << i;
      continue;
    }
    worst = std::max(worst, std::abs(x - y));
  }
  return worst;
}

ReadResult read_text(const TempDir& dir, const std::string& name, const std::string& content,
                     const ReadOptions& options = {}) {
  return read_csv(dir.write(name, content), options);
}

std::string error_of(const TempDir& dir, const std::string& name, const std::string& content,
                     const ReadOptions& options = {}) {
  try {
    ReadResult r = read_text(dir, name, content, options);
    if (!r.failures.empty()) return r.failures.front().message;
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Csv, RoundTripOfRandomTrialsIsExact) {
  std::mt19937 rng(42);
  TempDir dir;
  for (int dims = 1; dims <= 3; ++dims) {
    const auto trials = random_trials(rng, dims, 3, 4);
    const auto path = dir / ("trials" + std::to_string(dims) + ".csv");
    write_csv(path, trials);
    const ReadResult back = read_csv(path, {});
    ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
    ASSERT_EQ(back.trials.size(), trials.size());
    for (size_t i = 0; i < trials.size(); ++i) {
      EXPECT_EQ(back.trials[i].subject, trials[i].subject);
      EXPECT_EQ(back.trials[i].id, trials[i].id);
      EXPECT_EQ(max_difference(back.trials[i].t, trials[i].t), 0.0);
      EXPECT_EQ(max_difference(back.trials[i].positions, trials[i].positions), 0.0);
      EXPECT_EQ(back.trials[i].gap_samples(), trials[i].gap_samples());
    }
  }
}

TEST(Csv, DelimitersAreDetected) {
  TempDir dir;
  for (const std::string sep : {",", "\t", ";", "  "}) {
    const std::string text = "t" + sep + "x" + sep + "y\n0" + sep + "1" + sep + "2\n0.5" + sep + "3" + sep + "4\n";
    ReadResult r = read_text(dir, "d.csv", text);
    ASSERT_EQ(r.trials.size(), 1u) << "separator '" << sep << "'";
    EXPECT_EQ(r.trials[0].dims(), 2);
    EXPECT_DOUBLE_EQ(r.trials[0].positions(1, 1), 4.0);
  }
}

TEST(Csv, ColumnMapTimeUnitAndUnitConversion) {
  TempDir dir;
  ReadOptions o;
  o.columns = parse_column_map("t=globalTime, x=ix, y=iy, z=iz, trial=trialN, subject=subjName");
  o.time_unit = "ms";
  o.unit = "mm";
  o.to_unit = "m";
  const std::string text =
      "subjName\ttrialN\tglobalTime\tix\tiy\tiz\textra\n"
      "cc\t0\t10\t100\t200\t300\tq\n"
      "cc\t0\t20\t110\t\t310\tq\n"
      "cc\t1\t5\t1\t2\t3\tq\n"
      "dd\t1\t7\t1\t2\tNaN\tq\n";
  ReadResult r = read_text(dir, "rtg.txt", text, o);
  ASSERT_TRUE(r.failures.empty());
  ASSERT_EQ(r.trials.size(), 3u);
  const Trial& a = r.trials[0];
  EXPECT_EQ(a.subject, "cc");
  EXPECT_EQ(a.id, "0");
  EXPECT_EQ(a.unit, "m");
  EXPECT_DOUBLE_EQ(a.t(1), 0.02);
  EXPECT_DOUBLE_EQ(a.positions(0, 2), 0.3);
  EXPECT_TRUE(std::isnan(a.positions(1, 1)));
  EXPECT_EQ(a.gap_samples(), 1);
  EXPECT_EQ(a.source_columns, "t=globalTime,x=ix,y=iy,z=iz,trial=trialN,subject=subjName");
  EXPECT_EQ(r.trials[2].subject, "dd");
  EXPECT_EQ(r.trials[2].gap_samples(), 1);
}

TEST(Csv, TrialDefaultsToStemAndSubjectToOption) {
  TempDir dir;
  ReadOptions o;
  o.subject = "P7";
  ReadResult r = read_text(dir, "reach_03.csv", "t,x\n0,1\n1,2\n", o);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].id, "reach_03");
  EXPECT_EQ(r.trials[0].subject, "P7");
  EXPECT_EQ(r.trials[0].unit, "m");
}

TEST(Csv, MissingTimeColumnNamesColumnsAndTheFix) {
  TempDir dir;
  const std::string m = error_of(dir, "bad.txt", "trialN\tindexX\n0\t1\n");
  EXPECT_NE(m.find("bad.txt: no time column; columns are: trialN, indexX; map one with --columns t=NAME"),
            std::string::npos)
      << m;
}

TEST(Csv, MappedColumnMustExist) {
  TempDir dir;
  ReadOptions o;
  o.columns = {{"x", "nope"}};
  const std::string m = error_of(dir, "a.csv", "t,x\n0,1\n", o);
  EXPECT_NE(m.find("column 'nope' mapped to x by --columns is not in the header"), std::string::npos) << m;
}

TEST(Csv, BadCellSkipsOnlyItsTrialAndNamesTheLine) {
  TempDir dir;
  ReadResult r = read_text(dir, "m.csv", "trial,t,x\na,0,1\na,1,2\nb,0,1\nb,1,oops\nc,0,5\n");
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].id, "a");
  EXPECT_EQ(r.trials[1].id, "c");
  ASSERT_EQ(r.failures.size(), 1u);
  EXPECT_EQ(r.failures[0].trial, "b");
  EXPECT_NE(r.failures[0].message.find("m.csv:5: column x: 'oops' is not a number"), std::string::npos)
      << r.failures[0].message;
}

TEST(Csv, DecreasingOrRepeatedTimesFailTheTrial) {
  TempDir dir;
  EXPECT_NE(error_of(dir, "dec.csv", "t,x\n0,1\n2,2\n1,3\n").find("strictly increasing"), std::string::npos);
  EXPECT_NE(error_of(dir, "rep.csv", "t,x\n0,1\n1,2\n1,3\n").find("strictly increasing"), std::string::npos);
}

TEST(Csv, BrokenFilesGiveOneLineErrorsNamingTheFile) {
  TempDir dir;
  struct Case {
    const char* name;
    std::string content;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {"empty.csv", "", "file is empty"},
      {"blank.csv", "\n\n  \n", "file is empty"},
      {"header.csv", "t,x,y\n", "header only"},
      {"binary.csv", std::string("t,x\n\x00\x01\x02garbage", 14), "binary data"},
      {"pipes.csv", "t|x|y\n0|1|2\n", "no time column"},
      {"huge.csv", "t,x\n0,1e999\n", "out of the range"},
      {"inf.csv", "t,x\n0,inf\n", "not finite"},
      {"truncated.csv", "t,x,y\n0,1,2\n1,2", "has 2 fields but the header has 3"},
      {"notime.csv", "t,x\n,1\n", "time empty cell"},
  };
  for (const auto& c : cases) {
    const std::string m = error_of(dir, c.name, c.content);
    EXPECT_NE(m.find(c.name), std::string::npos) << c.name << ": " << m;
    EXPECT_NE(m.find(c.expect), std::string::npos) << c.name << ": " << m;
    EXPECT_EQ(m.find('\n'), std::string::npos) << c.name << ": message is not one line";
  }
}

TEST(Csv, CrlfAndByteOrderMarkAreAccepted) {
  TempDir dir;
  ReadResult r = read_text(dir, "win.csv", "\xEF\xBB\xBFt,x\r\n0,1\r\n1,2\r\n");
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_DOUBLE_EQ(r.trials[0].positions(1, 0), 2.0);
}

}  // namespace
}  // namespace motionkit

namespace motionkit {
namespace {

using test::TempDir;

std::string csv_error(const TempDir& dir, const std::string& name, const std::string& content,
                      const ReadOptions& options = {}) {
  try {
    ReadResult r = read_csv(dir.write(name, content), options);
    if (r.failures.empty()) return "";
    return r.failures.front().message;
  } catch (const InputError& e) {
    return e.what();
  }
}

TEST(CsvHostile, TinyAndDenormalTimeStepsFailTheTrialNamingFileAndLine) {
  TempDir dir;
  std::string m = csv_error(dir, "tiny.csv", "t,x\n0,1\n1e-300,2\n2e-300,3\n");
  EXPECT_NE(m.find("tiny.csv:3: trial 'tiny' of subject 'subject': time 1e-300 s at sample 1 is 1e-300 s after the "
                   "previous (0 s); time steps must be at least 1e-09 s"),
            std::string::npos)
      << m;
  m = csv_error(dir, "denormal.csv", "t,x\n0,1\n5e-324,2\n");
  EXPECT_NE(m.find("denormal.csv:3: "), std::string::npos) << m;
  EXPECT_NE(m.find("time steps must be at least 1e-09 s"), std::string::npos) << m;
  ReadOptions fast;
  fast.rate_hz = 1e300;
  m = csv_error(dir, "rate.csv", "x\n1\n2\n", fast);
  EXPECT_NE(m.find("rate.csv:3: "), std::string::npos) << m;
  EXPECT_NE(m.find("time steps must be at least 1e-09 s"), std::string::npos) << m;
  m = csv_error(dir, "epoch.csv", "t,x\n1700000000000,1\n1700000000001,2\n");
  EXPECT_NE(m.find("epoch.csv:2: trial 'epoch' of subject 'subject': time 1.7e+12 s at sample 0 is beyond ±1e+12 s"),
            std::string::npos)
      << m;
  ReadOptions ms;
  ms.time_unit = "ms";
  ReadResult r = read_csv(dir.write("epoch_ms.csv", "t,x\n1700000000000,1\n1700000000001,2\n"), ms);
  ASSERT_EQ(r.trials.size(), 1u) << "Unix milliseconds read as ms are seconds within the limit";
  EXPECT_NEAR(r.trials[0].t(1) - r.trials[0].t(0), 0.001, 1e-6);
}

TEST(CsvHostile, NonIncreasingTimeNamesTheLine) {
  TempDir dir;
  const std::string m = csv_error(dir, "dec.csv", "t,x\n0,1\n\n2,2\n1,3\n");
  EXPECT_NE(m.find("dec.csv:5: trial 'dec' of subject 'subject': time 1 s at sample 2 does not increase (previous 2 s)"),
            std::string::npos)
      << m;
}

TEST(CsvHostile, Rfc4180QuotedFields) {
  TempDir dir;
  // Quoted header names, a delimiter and "" inside quoted ids, a quoted line end, blanks
  // around a quoted number.
  const std::string content =
      "\"subject\",\"trial\",\"t\",\"x\",\"note\"\n"
      "\"Doe, J.\",\"say \"\"hi\"\"\",0,1,\"a, b\"\n"
      "\"Doe, J.\",\"say \"\"hi\"\"\",1, \"2\" ,\"two\nlines\"\n"
      "\"Doe, J.\",\"say \"\"hi\"\"\",2,3,plain \"inch\" mark\n";
  ReadResult r = read_csv(dir.write("quoted.csv", content), {});
  ASSERT_TRUE(r.failures.empty()) << r.failures.front().message;
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].subject, "Doe, J.");
  EXPECT_EQ(r.trials[0].id, "say \"hi\"");
  ASSERT_EQ(r.trials[0].samples(), 3);
  EXPECT_DOUBLE_EQ(r.trials[0].positions(1, 0), 2.0);
  EXPECT_DOUBLE_EQ(r.trials[0].t(2), 2.0);
  // Line numbers count physical lines: a record after a quoted line end starts a line later.
  const std::string m = csv_error(dir, "lines.csv", "t,x,note\n0,1,\"a\nb\"\n1,oops,c\n");
  EXPECT_NE(m.find("lines.csv:4: column x: 'oops' is not a number"), std::string::npos) << m;
}

TEST(CsvHostile, IdsAndColumnNamesMustBeOneLine) {
  TempDir dir;
  EXPECT_EQ(csv_error(dir, "id.csv", "trial,t,x\n\"a\nb\",0,1\n"),
            (dir / "id.csv").string() + ":2: trial id 'a\\nb' holds a line end (a quoted field); trial ids must be one line");
  EXPECT_EQ(csv_error(dir, "name.csv", "t,x,\"y\r\nz\"\n0,1,2\n"),
            (dir / "name.csv").string() +
                ":1: column name 'y\\r\\nz' holds a line end (a quoted field); column names must be one line");
  const std::string m = csv_error(dir, "cell.csv", "t,x\n0,\"1\n2\"\n");
  EXPECT_EQ(m, (dir / "cell.csv").string() + ":2: column x: '1\\n2' is not a number (trial 'cell' skipped)");
}

TEST(CsvHostile, BrokenQuotingIsAnErrorNamingTheLine) {
  TempDir dir;
  std::string m = csv_error(dir, "open.csv", "t,x,note\n0,1,a\n1,2,\"never closed\n2,3,c\n");
  EXPECT_EQ(m, (dir / "open.csv").string() + ":3: quoted field never closes (no closing '\"' before the end of the file)");
  m = csv_error(dir, "after.csv", "t,x\n0,\"1\"2\n");
  EXPECT_EQ(m, (dir / "after.csv").string() +
                   ":2: text after the closing quote of field 2 (a quote inside a quoted field is written \"\")");
}

TEST(CsvHostile, DuplicateColumnReadIsAnError) {
  TempDir dir;
  const std::string m = csv_error(dir, "dup.csv", "t,x,y,x\n0,1,2,3\n");
  EXPECT_EQ(m, (dir / "dup.csv").string() +
                   ":1: column 'x' appears twice (columns 2 and 4); which one to read is ambiguous");
  ReadResult r = read_csv(dir.write("dup_unused.csv", "t,x,note,note\n0,1,a,b\n"), {});
  EXPECT_EQ(r.trials.size(), 1u) << "a duplicate column that is not read is harmless";
}

TEST(CsvHostile, NulBytesAnywhereAndUtf16AreErrors) {
  TempDir dir;
  std::string content = "t,x\n";
  for (int i = 0; i < 20000; ++i) content += std::to_string(i) + ",1\n";
  content += std::string("20000,\0", 7) + "\n";
  std::string m = csv_error(dir, "nul.csv", content);
  EXPECT_NE(m.find("nul.csv:20002: NUL byte at byte"), std::string::npos) << m;
  m = csv_error(dir, "utf16.csv", std::string("\xFF\xFEt\0,\0x\0", 8));
  EXPECT_NE(m.find("utf16.csv: is UTF-16 or UTF-32 text"), std::string::npos) << m;
}

TEST(CsvHostile, ClassicMacLineEndsAreLines) {
  TempDir dir;
  ReadResult r = read_csv(dir.write("mac.csv", "t,x\r0,1\r1,2\r2,3\r"), {});
  ASSERT_EQ(r.trials.size(), 1u);
  ASSERT_EQ(r.trials[0].samples(), 3);
  EXPECT_DOUBLE_EQ(r.trials[0].positions(2, 0), 3.0);
}

TEST(CsvHostile, QuotedFieldsInBlankSeparatedText) {
  TempDir dir;
  ReadResult r = read_csv(dir.write("blank.txt", "trial t x\n\"a b\" 0 1\n\"a b\"   1 2\n"), {});
  ASSERT_TRUE(r.failures.empty()) << r.failures.front().message;
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].id, "a b");
  EXPECT_EQ(r.trials[0].samples(), 2);
}

}  // namespace
}  // namespace motionkit
