// End-to-end: the submovement count `motionkit fit` writes (issue 18: K was the maximum on
// noise-free single reaches) and the generator of overlapping submovements.

#include <gtest/gtest.h>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;
using test::trial_named;

TEST(CliSubmovements, NoiseFreeReachesAreOneSubmovementWhateverTheMaximum) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach --trials 5 --noise-sd 0 -o r.csv", dir.path()).exit_code, 0);
  for (const char* maximum : {"4", "8"}) {
    const auto r = run_motionkit(std::string("fit r.csv -o f") + maximum + ".h5 --model submovements --max-submovements " +
                                     maximum, dir.path());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    for (int i = 1; i <= 5; ++i) {
      const auto table = read_trial_table(dir / (std::string("f") + maximum + ".h5"),
                                          trial_named("S01", "reach00" + std::to_string(i)), "fits/submovements");
      ASSERT_TRUE(table.has_value());
      ASSERT_EQ(table->rows(), 1u) << "trial " << i << " with --max-submovements " << maximum;
      EXPECT_EQ(table->numbers("K")[0], 1);
      EXPECT_GT(table->numbers("noise_sd")[0], 0);
    }
  }
}

TEST(CliSubmovements, TwoGeneratedSubmovementsAreFoundAsTwo) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate submovements --submovements 2 --trials 3 --noise-sd 0.0001 --duration 0.3 "
                          "--duration-max 0.8 --amplitude 0.05 --amplitude-max 0.25 --seed 5 -o s.csv",
                          dir.path()).exit_code, 0);
  const auto r = run_motionkit("fit s.csv -o f.h5 --model submovements", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  for (int i = 1; i <= 3; ++i) {
    const Trial trial = trial_named("S01", "submovements00" + std::to_string(i));
    const auto truth = read_trial_table(dir / "s.truth.h5", trial, "truth/submovements");
    const auto found = read_trial_table(dir / "f.h5", trial, "fits/submovements");
    ASSERT_TRUE(truth && found);
    ASSERT_EQ(truth->rows(), 2u);
    ASSERT_EQ(found->rows(), 2u) << "trial " << i;
    for (size_t k = 0; k < 2; ++k) EXPECT_NEAR(found->numbers("t0")[k], truth->numbers("t0")[k], 0.01);
  }
}

TEST(CliSubmovements, BadOptionsAreNamed) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv", dir.path()).exit_code, 0);
  auto r = run_motionkit("fit r.csv -o f.h5 --min-submovement-fraction 1", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: min-submovement-fraction = 1: must be in [0, 1)");
  r = run_motionkit("generate submovements --submovements 9 -o s.csv", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: submovements = 9: must be in [1, 8]");
}

}  // namespace
}  // namespace motionkit
