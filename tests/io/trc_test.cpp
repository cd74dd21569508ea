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

}  // namespace
}  // namespace motionkit
