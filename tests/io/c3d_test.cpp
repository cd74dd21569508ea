#include "motionkit/io/c3d.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "motionkit/core/error.hpp"
#include "support/c3d_writer.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::C3dSpec;
using test::TempDir;

C3dSpec random_spec(std::mt19937& rng, C3dProcessor processor, bool float_storage) {
  C3dSpec spec;
  spec.processor = processor;
  spec.float_storage = float_storage;
  spec.scale = 0.05;
  spec.rate_hz = 250.0;
  spec.first_frame = 7;
  spec.labels = {"HAND", "ELBOW", "SHOULDER"};
  std::uniform_real_distribution<double> coordinate(-1500.0, 1500.0);
  for (size_t p = 0; p < spec.labels.size(); ++p) {
    Eigen::MatrixXd m = Eigen::MatrixXd::NullaryExpr(40, 3, [&] { return coordinate(rng); });
    m.row(static_cast<Eigen::Index>(3 + 5 * p)).setConstant(std::numeric_limits<double>::quiet_NaN());
    spec.coordinates.push_back(m);
  }
  return spec;
}

class C3dRoundTrip : public ::testing::TestWithParam<std::tuple<C3dProcessor, bool>> {};

TEST_P(C3dRoundTrip, CoordinatesMissingMarkersRateAndLabels) {
  const auto [processor, float_storage] = GetParam();
  std::mt19937 rng(7);
  const C3dSpec spec = random_spec(rng, processor, float_storage);
  TempDir dir;
  const auto path = dir.write("trial.c3d", test::make_c3d(spec));
  const C3dPoints points = read_c3d_points(path);
  EXPECT_EQ(points.processor, processor);
  EXPECT_EQ(points.float_storage, float_storage);
  EXPECT_EQ(points.labels, spec.labels);
  EXPECT_DOUBLE_EQ(points.rate_hz, 250.0);
  EXPECT_EQ(points.first_frame, 7);
  EXPECT_EQ(points.units, "mm");
  ASSERT_EQ(points.frames(), 40);
  // Float storage keeps single precision; integer storage rounds to the scale.
  const double tolerance = float_storage ? 1500.0 * 1.2e-7 : spec.scale / 2 + 1e-9;
  for (size_t p = 0; p < spec.labels.size(); ++p) {
    for (Eigen::Index f = 0; f < 40; ++f) {
      for (Eigen::Index k = 0; k < 3; ++k) {
        const double want = spec.coordinates[p](f, k), got = points.coordinates[p](f, k);
        if (std::isnan(want)) {
          EXPECT_TRUE(std::isnan(got)) << "frame " << f << " of " << spec.labels[p] << " should be missing";
        } else {
          EXPECT_NEAR(got, want, tolerance);
        }
      }
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, C3dRoundTrip,
                         ::testing::Combine(::testing::Values(C3dProcessor::intel, C3dProcessor::dec, C3dProcessor::mips),
                                            ::testing::Bool()));

TEST(C3d, TrialsPerMarkerWithTimesFromFirstFrame) {
  std::mt19937 rng(3);
  TempDir dir;
  const auto path = dir.write("walk.c3d", test::make_c3d(random_spec(rng, C3dProcessor::intel, true)));
  ReadOptions o;
  o.markers = {"ELBOW"};
  o.to_unit = "m";
  ReadResult r = read_c3d(path, o);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].id, "walk_ELBOW");
  EXPECT_EQ(r.trials[0].unit, "m");
  EXPECT_DOUBLE_EQ(r.trials[0].t(0), 6.0 / 250.0);
  EXPECT_EQ(r.trials[0].gap_samples(), 1);
}

TEST(C3d, BrokenFilesNameTheRule) {
  std::mt19937 rng(5);
  TempDir dir;
  const std::string good = test::make_c3d(random_spec(rng, C3dProcessor::intel, false));
  auto error_of = [&](const std::string& bytes) {
    try {
      read_c3d_points(dir.write("bad.c3d", bytes));
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_NE(error_of(good.substr(0, good.size() - 600)).find("bad.c3d: truncated"), std::string::npos);
  EXPECT_NE(error_of(good.substr(0, 100)).find("shorter than the 512-byte header"), std::string::npos);
  std::string bad_key = good;
  bad_key[1] = 0x10;
  EXPECT_NE(error_of(bad_key).find("not the C3D key"), std::string::npos);
  std::string bad_processor = good;
  bad_processor[512 + 3] = 99;
  EXPECT_NE(error_of(bad_processor).find("processor type 99"), std::string::npos);
  std::mt19937 noise(11);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(noise());
  garbage[1] = 0x50;
  EXPECT_THROW(read_c3d_points(dir.write("garbage.c3d", garbage)), InputError);
}

TEST(C3d, SharedEb015EncodingsAgree) {
  MOTIONKIT_REQUIRE_DATASET(folder, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample01");
  const C3dPoints reference = read_c3d_points(folder / "Eb015pr.c3d");
  EXPECT_EQ(reference.labels.size(), 26u);
  EXPECT_EQ(reference.frames(), 450);
  EXPECT_DOUBLE_EQ(reference.rate_hz, 50.0);
  for (const char* name : {"Eb015pi.c3d", "Eb015sr.c3d", "Eb015vr.c3d"}) {
    const C3dPoints other = read_c3d_points(folder / name);
    ASSERT_EQ(other.labels, reference.labels) << name;
    ASSERT_EQ(other.frames(), reference.frames()) << name;
    for (size_t p = 0; p < reference.labels.size(); ++p) {
      const Eigen::MatrixXd& a = reference.coordinates[p];
      const Eigen::MatrixXd& b = other.coordinates[p];
      const double span = a.array().isNaN().select(0.0, a.array().abs()).maxCoeff();
      for (Eigen::Index i = 0; i < a.size(); ++i) {
        ASSERT_EQ(std::isnan(a.data()[i]), std::isnan(b.data()[i])) << name << " " << reference.labels[p];
        if (!std::isnan(a.data()[i])) {
          // Integer storage rounds to POINT:SCALE; everything else agrees to 1e-3 relative.
          EXPECT_LE(std::abs(a.data()[i] - b.data()[i]), 1e-3 * span + other.scale) << name << " " << reference.labels[p];
        }
      }
    }
  }
  EXPECT_EQ(read_c3d_points(folder / "Eb015sr.c3d").processor, C3dProcessor::mips);
  EXPECT_EQ(read_c3d_points(folder / "Eb015vr.c3d").processor, C3dProcessor::dec);
  EXPECT_FALSE(read_c3d_points(folder / "Eb015pi.c3d").float_storage);
}

TEST(C3d, SharedKinarmRightHand) {
  MOTIONKIT_REQUIRE_DATASET(file, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample22/BKINtechnologies.c3d");
  ReadOptions o;
  o.markers = {"Right_Hand"};
  ReadResult r = read_c3d(file, o);
  ASSERT_EQ(r.trials.size(), 1u);
  const Trial& hand = r.trials[0];
  EXPECT_EQ(hand.samples(), 5065);
  EXPECT_NEAR(sampling_summary(hand.t).median_hz, 1000.0, 1e-6);
  EXPECT_EQ(hand.unit, "m");
  EXPECT_EQ(hand.gap_samples(), 0);
  // A planar robot in metres: x within about −0.05…0.6 m, y 0.39…0.78 m, z = 0 (SOURCE.txt).
  EXPECT_GE(hand.positions.col(0).minCoeff(), -0.05);
  EXPECT_LE(hand.positions.col(0).maxCoeff(), 0.6);
  EXPECT_GE(hand.positions.col(1).minCoeff(), 0.39);
  EXPECT_LE(hand.positions.col(1).maxCoeff(), 0.78);
  EXPECT_EQ(hand.positions.col(2).cwiseAbs().maxCoeff(), 0.0);
}

}  // namespace
}  // namespace motionkit
