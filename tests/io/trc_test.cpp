#include "motionkit/io/trc.hpp"

#include <gtest/gtest.h>

#include <cmath>

#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

const char* kSmallTrc =
    "PathFileType\t4\t(X/Y/Z)\tsmall.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "50.00\t50.00\t3\t2\tmm\t50.00\t1\t3\n"
    "Frame#\tTime\tWrist\t\t\t Elbow \t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\n"
    "\n"
    "1\t0.000\t1\t2\t3\t4\t5\t6\n"
    "2\t0.020\t1.5\t2.5\t3.5\t\t\t\n"
    "3\t0.040\t2\t3\t4\t7\t8\t9\n";

TEST(Trc, OneTrialPerMarkerWithGaps) {
  TempDir dir;
  ReadResult r = read_trc(dir.write("small.trc", kSmallTrc), {});
  ASSERT_TRUE(r.failures.empty());
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].id, "small_Wrist");
  EXPECT_EQ(r.trials[1].id, "small_Elbow") << "names are trimmed";
  EXPECT_EQ(r.trials[0].unit, "mm");
  EXPECT_DOUBLE_EQ(r.trials[0].t(2), 0.04);
  EXPECT_DOUBLE_EQ(r.trials[0].positions(1, 2), 3.5);
  EXPECT_TRUE(std::isnan(r.trials[1].positions(1, 0)));
  EXPECT_EQ(r.trials[1].gap_samples(), 1);
  EXPECT_EQ(std::get<std::string>(r.trials[1].metadata.at("marker")), "Elbow");
}

TEST(Trc, MarkerSelectionAndUnknownMarker) {
  TempDir dir;
  const auto path = dir.write("small.trc", kSmallTrc);
  ReadOptions o;
  o.markers = {"Elbow"};
  ReadResult r = read_trc(path, o);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].id, "small_Elbow");
  o.markers = {"Knee"};
  try {
    read_trc(path, o);
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("no marker 'Knee'; markers are: Wrist, Elbow"), std::string::npos) << e.what();
  }
}

TEST(Trc, ToUnitConverts) {
  TempDir dir;
  ReadOptions o;
  o.to_unit = "m";
  ReadResult r = read_trc(dir.write("small.trc", kSmallTrc), o);
  EXPECT_EQ(r.trials[0].unit, "m");
  EXPECT_DOUBLE_EQ(r.trials[0].positions(0, 0), 0.001);
}

TEST(Trc, NotATrcFile) {
  TempDir dir;
  EXPECT_THROW(read_trc(dir.write("x.trc", "hello\nworld\n"), {}), InputError);
}

TEST(Trc, SharedKneeSample) {
  MOTIONKIT_REQUIRE_DATASET(knee, "btkdata_c3d_trc_samples/TRCSamples/Knee.trc");
  ReadResult r = read_trc(knee, {});
  ASSERT_EQ(r.trials.size(), 71u);
  EXPECT_EQ(r.trials[0].samples(), 200);
  EXPECT_NEAR(sampling_summary(r.trials[0].t).median_hz, 200.0, 1e-9);
  EXPECT_EQ(r.trials[0].unit, "mm");
}

TEST(Trc, SharedBalletTimesComeFromDataRate) {
  MOTIONKIT_REQUIRE_DATASET(ballet, "btkdata_c3d_trc_samples/TRCSamples/MOTEK/ballet_reduced.trc");
  ReadResult r = read_trc(ballet, {});
  ASSERT_EQ(r.trials.size(), 41u);
  const SamplingSummary s = sampling_summary(r.trials[0].t);
  EXPECT_NEAR(s.min_hz, 30.0, 1e-6) << "the printed Time column is rounded to ms; frames are at DataRate";
  EXPECT_NEAR(s.max_hz, 30.0, 1e-6);
}

// kSmallTrc with line 3 (the header values) replaced.
std::string with_values(const std::string& values) {
  std::string s = kSmallTrc;
  const size_t b = s.find("50.00\t50.00\t3\t2\tmm"), e = s.find('\n', b);
  return s.replace(b, e - b, values);
}

std::string trc_error(const TempDir& dir, const std::string& name, const std::string& content) {
  try {
    read_trc(dir.write(name, content), {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(TrcHostile, NumMarkersBeyondTheFileIsAnErrorNotAnAllocation) {
  TempDir dir;
  EXPECT_EQ(trc_error(dir, "many.trc", with_values("50.00\t50.00\t3\t99999999\tmm\t50.00\t1\t3")),
            (dir / "many.trc").string() +
                ":3: NumMarkers 99999999 is more than the file holds (line 4 names 2, the widest frame has fields for 2)");
  EXPECT_EQ(trc_error(dir, "huge.trc", with_values("50.00\t50.00\t3\t1e300\tmm\t50.00\t1\t3")),
            (dir / "huge.trc").string() + ":3: NumMarkers '1e300' is not a whole number >= 0");
  EXPECT_EQ(trc_error(dir, "frames.trc", with_values("50.00\t50.00\t-3\t2\tmm\t50.00\t1\t3")),
            (dir / "frames.trc").string() + ":3: NumFrames '-3' is not a whole number >= 0");
}

TEST(TrcHostile, UnnamedDeclaredMarkersWithDataAreRead) {
  TempDir dir;
  std::string content = with_values("50.00\t50.00\t3\t3\tmm\t50.00\t1\t3");
  const std::string first = "1\t0.000\t1\t2\t3\t4\t5\t6";
  content.replace(content.find(first), first.size(), first + "\t7\t8\t9");
  const ReadResult r = read_trc(dir.write("three.trc", content), {});
  ASSERT_EQ(r.trials.size(), 3u);
  EXPECT_EQ(r.trials[2].id, "three_marker3");
  EXPECT_DOUBLE_EQ(r.trials[2].positions(0, 2), 9.0);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], (dir / "three.trc").string() +
                               ": 2 frames have fewer fields than the 3 markers need (11); the missing coordinates are gaps");
}

TEST(TrcHostile, TruncatedOrInconsistentFramesAreCountedInWarnings) {
  TempDir dir;
  std::string content = with_values("50.00\t50.00\t5\t2\tmm\t50.00\t1\t5");
  const std::string last = "3\t0.040\t2\t3\t4\t7\t8\t9";
  content.replace(content.find(last), last.size(), last + "\t10\t11\t12");
  const ReadResult r = read_trc(dir.write("cut.trc", content), {});
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].samples(), 3);
  ASSERT_EQ(r.warnings.size(), 2u);
  EXPECT_EQ(r.warnings[0], (dir / "cut.trc").string() +
                               ": NumFrames is 5 but the file holds 3 frames (truncated?); the frames held are read");
  EXPECT_EQ(r.warnings[1], (dir / "cut.trc").string() +
                               ": 1 frame holds values past the 2 markers (fields after 8); they belong to no marker and "
                               "are not read");
  EXPECT_TRUE(read_trc(dir.write("ok.trc", kSmallTrc), {}).warnings.empty());
}

TEST(TrcHostile, ImpossibleFrameTimesNameTheLine) {
  TempDir dir;
  std::string m = trc_error(dir, "fast.trc", with_values("1e300\t50.00\t3\t2\tmm\t50.00\t1\t3"));
  EXPECT_NE(m.find("fast.trc:8: Frame# 2: time 1e-300 s at sample 1 is 1e-300 s after the previous (0 s); time steps "
                   "must be at least 1e-09 s"),
            std::string::npos)
      << m;
  std::string back = kSmallTrc;
  back.replace(back.find("3\t0.040"), 1, "1");
  m = trc_error(dir, "back.trc", back);
  EXPECT_NE(m.find("back.trc:9: Frame# 1: time 0 s at sample 2 does not increase (previous 0.02 s)"), std::string::npos)
      << m;
  std::string bad_time = kSmallTrc;
  bad_time.replace(bad_time.find("1\t0.000"), 7, "1\tsoon");
  m = trc_error(dir, "time.trc", bad_time);
  EXPECT_EQ(m, (dir / "time.trc").string() + ":7: Time 'soon' is not a number");
  std::string no_time = kSmallTrc;
  no_time.replace(no_time.find("1\t0.000"), 7, "5\t");
  no_time.replace(no_time.find("2\t0.020"), 7, "6\t0.100");
  no_time.replace(no_time.find("3\t0.040"), 7, "7\t0.120");
  const ReadResult r = read_trc(dir.write("notime.trc", no_time), {});
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_DOUBLE_EQ(r.trials[0].t(0), 0.08) << "an empty first Time is (Frame# - 1) / DataRate";
  EXPECT_DOUBLE_EQ(r.trials[0].t(2), 0.12);
}

}  // namespace
}  // namespace motionkit
