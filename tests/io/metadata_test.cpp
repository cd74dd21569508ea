#include "motionkit/io/metadata.hpp"

#include <gtest/gtest.h>

#include "motionkit/core/error.hpp"
#include "motionkit/io/fitts_table.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

Trial trial(const std::string& subject, const std::string& id) { return test::trial_named(subject, id); }

std::string error_of(const TempDir& dir, const std::string& content) {
  try {
    read_trial_sheet(dir.write("meta.csv", content));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrialSheet, ValuesReachMatchingTrialsAsNumbersOrStrings) {
  TempDir dir;
  const auto sheet = read_trial_sheet(dir.write(
      "meta.csv", "subject,trial,target_width,condition,block\nS1,t1,0.02,easy,3\nS1,t2,0.04,hard,\n,t9,0.01,any,1\n"));
  EXPECT_EQ(sheet.columns, (std::vector<std::string>{"target_width", "condition", "block"}));
  std::vector<Trial> trials = {trial("S1", "t1"), trial("S1", "t2"), trial("S2", "t9"), trial("S2", "t1")};
  const SheetMatch match = apply_trial_sheet(sheet, trials);
  EXPECT_DOUBLE_EQ(std::get<double>(trials[0].metadata.at("target_width")), 0.02);
  EXPECT_EQ(std::get<std::string>(trials[0].metadata.at("condition")), "easy");
  EXPECT_DOUBLE_EQ(std::get<double>(trials[0].metadata.at("block")), 3.0);
  EXPECT_EQ(trials[1].metadata.count("block"), 0u) << "an empty cell sets nothing";
  EXPECT_EQ(std::get<std::string>(trials[2].metadata.at("condition")), "any") << "a row without subject matches all";
  EXPECT_EQ(match.trials_without_row, std::vector<std::string>{"S2/t1"});
  EXPECT_TRUE(match.unused_rows.empty());
}

TEST(TrialSheet, UnusedRowsAreReportedByLine) {
  TempDir dir;
  const auto sheet = read_trial_sheet(dir.write("meta.csv", "trial,condition\nt1,a\nt2,b\n"));
  std::vector<Trial> trials = {trial("S", "t2")};
  EXPECT_EQ(apply_trial_sheet(sheet, trials).unused_rows, std::vector<size_t>{2});
}

TEST(TrialSheet, ErrorsNameFileLineAndRule) {
  TempDir dir;
  EXPECT_NE(error_of(dir, "subject,target_width\nS1,2\n").find("meta.csv: no trial column"), std::string::npos);
  EXPECT_NE(error_of(dir, "trial,target_width\nt1,wide\n").find("meta.csv:2: target_width: 'wide' is not a number"),
            std::string::npos);
  EXPECT_NE(error_of(dir, "trial,unit\nt1,mm\n").find("column name 'unit' is reserved"), std::string::npos);
  EXPECT_NE(error_of(dir, "subject,trial\nS,t1\nS,t1\n").find("meta.csv:3: trial 't1' of subject 'S' appears twice"),
            std::string::npos);
  EXPECT_NE(error_of(dir, "trial,a\nt1\n").find("meta.csv:2: has 1 fields but the header has 2"), std::string::npos);
}

TEST(TrialSheetHostile, QuotedNamesAndCellsFollowRfc4180) {
  TempDir dir;
  const auto sheet = read_trial_sheet(dir.write(
      "meta.csv", "\"trial\",\"condition, long\",note\n\"t,1\",\"a \"\"b\"\"\",\"two\nlines\"\nt2,c,d\n"));
  EXPECT_EQ(sheet.columns, (std::vector<std::string>{"condition, long", "note"}));
  ASSERT_EQ(sheet.rows.size(), 2u);
  EXPECT_EQ(sheet.rows[0].trial, "t,1");
  EXPECT_EQ(std::get<std::string>(sheet.rows[0].values.at("condition, long")), "a \"b\"");
  EXPECT_EQ(std::get<std::string>(sheet.rows[0].values.at("note")), "two\nlines");
  EXPECT_EQ(sheet.rows[1].line, 4u) << "the row after a quoted line end starts on line 4";
  EXPECT_EQ(error_of(dir, "trial,a\nt1,\"open\nt2,b\n"),
            (dir / "meta.csv").string() + ":2: quoted field never closes (no closing '\"' before the end of the file)");
}

TEST(TrialSheetHostile, DuplicateIdColumnsHeaderOnlyAndNulBytesAreErrors) {
  TempDir dir;
  EXPECT_EQ(error_of(dir, "trial,a,trial\nt1,1,t2\n"),
            (dir / "meta.csv").string() + ":1: column 'trial' appears twice (columns 1 and 3); which one to read is ambiguous");
  EXPECT_EQ(error_of(dir, "subject,trial\n\n"), (dir / "meta.csv").string() + ": header only; no trial rows");
  EXPECT_EQ(error_of(dir, std::string("trial,a\nt1,1\nt2,\0\n", 18)),
            (dir / "meta.csv").string() +
                ":3: NUL byte at byte 16; expected delimited text (binary data, or UTF-16?)");
}

TEST(FittsTableHostile, QuotedIdsDuplicateColumnsAndLines) {
  TempDir dir;
  const auto trials = read_fitts_table(
      dir.write("f.csv", "\"subject\",trial,A,W,MT,note\n\"Doe, J.\",\"a,b\",0.2,0.02,0.5,\"x\ny\"\nP2,c,0.1,0.01,0.4,z\n"), {});
  ASSERT_EQ(trials.size(), 2u);
  EXPECT_EQ(trials[0].subject, "Doe, J.");
  EXPECT_EQ(trials[0].movement.trial, "Doe, J./a,b (" + (dir / "f.csv").string() + ":2)");
  EXPECT_EQ(trials[1].line, 4u);
  EXPECT_NE(trials[1].movement.trial.find("f.csv:4)"), std::string::npos) << trials[1].movement.trial;
  try {
    read_fitts_table(dir.write("d.csv", "A,W,MT,W\n0.2,0.02,0.5,0.03\n"), {});
    FAIL() << "a duplicate W column was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir / "d.csv").string() + ":1: column 'W' appears twice (columns 2 and 4); which one to read is ambiguous");
  }
  try {
    read_fitts_table(dir.write("n.csv", "trial,A,W,MT\n\"a\nb\",0.2,0.02,0.5\n"), {});
    FAIL() << "a trial id with a line end was read";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), (dir / "n.csv").string() +
                                         ":2: trial id 'a\\nb' holds a line end (a quoted field); trial ids must be one line");
  }
}

}  // namespace
}  // namespace motionkit
