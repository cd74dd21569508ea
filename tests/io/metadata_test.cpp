#include "motionkit/io/metadata.hpp"

#include <gtest/gtest.h>

#include "motionkit/core/error.hpp"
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

}  // namespace
}  // namespace motionkit
