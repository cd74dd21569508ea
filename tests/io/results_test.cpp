#include "motionkit/io/results.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

Trial make_trial(std::mt19937& rng, const std::string& subject, const std::string& id, int dims) {
  std::uniform_real_distribution<double> v(-1, 1);
  Trial t;
  t.subject = subject;
  t.id = id;
  t.t = Eigen::VectorXd::LinSpaced(25, 0.0, 0.24);
  t.positions = Eigen::MatrixXd::NullaryExpr(25, dims, [&] { return v(rng); });
  t.positions(4, dims - 1) = std::numeric_limits<double>::quiet_NaN();
  t.unit = "mm";
  t.source_file = "in.csv";
  t.source_columns = "t=time,x=X";
  t.metadata["target_width"] = 0.02;
  t.metadata["condition"] = std::string("hard");
  return t;
}

TEST(Results, RoundTripKeepsSamplesNamesUnitsAndMetadata) {
  std::mt19937 rng(9);
  TempDir dir;
  const auto path = dir / "out.h5";
  std::vector<Trial> trials = {make_trial(rng, "S1", "t1", 2), make_trial(rng, "S1", "left/right", 3),
                               make_trial(rng, "50% group", ".", 1)};
  {
    ResultsWriter w(path, {"motionkit", "motionkit import in.csv -o out.h5", "{\"unit\":\"mm\"}"});
    for (const auto& t : trials) w.write_trial(t);
    w.commit();
  }
  ReadResult back = read_results(path, {});
  ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
  ASSERT_EQ(back.trials.size(), trials.size());
  for (const Trial& want : trials) {
    auto it = std::find_if(back.trials.begin(), back.trials.end(),
                           [&](const Trial& t) { return t.subject == want.subject && t.id == want.id; });
    ASSERT_NE(it, back.trials.end()) << want.label();
    EXPECT_EQ((it->t - want.t).cwiseAbs().maxCoeff(), 0.0);
    ASSERT_EQ(it->positions.cols(), want.positions.cols());
    EXPECT_TRUE(it->positions.array().isNaN().matrix() == want.positions.array().isNaN().matrix());
    EXPECT_EQ((it->positions.array().isNaN().select(0, it->positions.array() - want.positions.array())).abs().maxCoeff(),
              0.0);
    EXPECT_EQ(it->unit, "mm");
    EXPECT_EQ(it->source_columns, want.source_columns);
    EXPECT_EQ(it->source_file, "in.csv");
    EXPECT_EQ(it->metadata, want.metadata);
  }
  const ResultsContents contents = inspect_results(path);
  EXPECT_EQ(contents.format, "motionkit");
  EXPECT_EQ(contents.format_version, 1);
  EXPECT_EQ(contents.software_version, MOTIONKIT_VERSION);
  EXPECT_EQ(contents.command_line, "motionkit import in.csv -o out.h5");
  EXPECT_EQ(contents.created.size(), 20u);
  EXPECT_EQ(contents.created.back(), 'Z');
  EXPECT_EQ(contents.trials.size(), 3u);
}

TEST(Results, NothingStandsUnderTheFinalNameWithoutCommit) {
  std::mt19937 rng(2);
  TempDir dir;
  const auto path = dir / "partial.h5";
  {
    ResultsWriter w(path, {});
    w.write_trial(make_trial(rng, "S", "t", 2));
  }
  EXPECT_FALSE(std::filesystem::exists(path));
  EXPECT_TRUE(std::filesystem::is_empty(dir.path())) << "the temporary file is removed";
}

TEST(Results, DuplicateTrialIsRefused) {
  std::mt19937 rng(2);
  TempDir dir;
  ResultsWriter w(dir / "dup.h5", {});
  w.write_trial(make_trial(rng, "S", "t", 2));
  try {
    w.write_trial(make_trial(rng, "S", "t", 2));
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("trial 't' of subject 'S' was already read"), std::string::npos) << e.what();
  }
}

TEST(Results, StagesAndExtraDatasetsAreListed) {
  std::mt19937 rng(4);
  TempDir dir;
  const auto path = dir / "stages.h5";
  const Trial t = make_trial(rng, "S", "t", 2);
  {
    ResultsWriter w(path, {});
    w.write_trial(t);
    w.write_trial_dataset(t, "smooth/position", t.positions);
    w.write_trial_attribute(t, "smooth", "lambda", 25.0);
    w.commit();
  }
  const ResultsContents contents = inspect_results(path);
  ASSERT_EQ(contents.trials.size(), 1u);
  EXPECT_EQ(contents.trials[0].stages, std::vector<std::string>{"smooth"});
}

TEST(Results, ForeignHdf5AndNonHdf5AreRefused) {
  TempDir dir;
  EXPECT_THROW(read_results(dir.write("x.h5", "not hdf5 at all"), {}), InputError);
  EXPECT_FALSE(is_hdf5_file(dir / "x.h5"));
}

TEST(Results, OutputPathRules) {
  TempDir dir;
  const auto input = dir.write("in.csv", "t,x\n0,1\n");
  EXPECT_THROW(check_output_path(input, {input}, true), InputError);
  EXPECT_THROW(check_output_path(dir / "sub/../in.csv", {input}, true), InputError);
  const auto existing = dir.write("old.h5", "x");
  try {
    check_output_path(existing, {input}, false);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pass --force"), std::string::npos);
  }
  EXPECT_NO_THROW(check_output_path(existing, {input}, true));
  EXPECT_THROW(check_output_path(dir / "missing/out.h5", {input}, false), InputError);
  EXPECT_NO_THROW(check_output_path(dir / "new.h5", {input}, false));
}

}  // namespace
}  // namespace motionkit
