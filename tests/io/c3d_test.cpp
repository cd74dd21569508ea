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

// The message of the InputError that reading `bytes` as bad.c3d throws; "" when it reads.
std::string c3d_error(const TempDir& dir, const std::string& bytes) {
  try {
    read_c3d_points(dir.write("bad.c3d", bytes));
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

void patch(std::string& bytes, size_t offset, const std::string& with) { bytes.replace(offset, with.size(), with); }

// The file made by make_c3d has the header in block 1, the parameters in block 2 and the
// frames from block 3 (byte 1024).
constexpr size_t kData = 1024;

TEST(C3dHostile, CharacterParameterWithoutValueIsEmpty) {
  std::mt19937 rng(5);
  C3dSpec spec = random_spec(rng, C3dProcessor::intel, false);
  TempDir dir;
  // UNITS of 8 × 0 characters: no value, so the default unit, not the 8 bytes that follow.
  spec.extra_point_parameters = {{"UNITS", test::c3d_parameter_body(-1, {8, 0}, "")},
                                 {"NOTE", test::c3d_parameter_body(-1, {4}, "abcd")}};
  EXPECT_EQ(read_c3d_points(dir.write("a.c3d", test::make_c3d(spec))).units, "mm");
  // A scalar character: one character.
  spec.extra_point_parameters = {{"UNITS", test::c3d_parameter_body(-1, {}, "m")}};
  EXPECT_EQ(read_c3d_points(dir.write("b.c3d", test::make_c3d(spec))).units, "m");
  // LABELS of 4 × 0 characters: no labels, so the points are named by number.
  spec.extra_point_parameters = {{"LABELS", test::c3d_parameter_body(-1, {4, 0}, "")}};
  EXPECT_EQ(read_c3d_points(dir.write("c.c3d", test::make_c3d(spec))).labels,
            (std::vector<std::string>{"POINT1", "POINT2", "POINT3"}));
}

TEST(C3dHostile, ParameterValuesStayInsideTheParameterSection) {
  std::mt19937 rng(5);
  C3dSpec spec = random_spec(rng, C3dProcessor::intel, false);
  TempDir dir;
  spec.extra_point_parameters = {{"UNITS", test::c3d_parameter_body(-1, {200, 3}, "mm")}};
  EXPECT_NE(c3d_error(dir, test::make_c3d(spec))
                .find("bad.c3d: parameter UNITS: its value (dimensions 200 × 3, 1 bytes each) runs past the "
                      "parameter section's end (byte 1024)"),
            std::string::npos);
  // Nine dimensions of 255: the product of the sizes overflows 64 bits.
  spec.extra_point_parameters = {{"HUGE", test::c3d_parameter_body(4, std::vector<int>(9, 255), "")}};
  EXPECT_NE(c3d_error(dir, test::make_c3d(spec)).find("parameter HUGE: its value (dimensions 255 × 255"),
            std::string::npos);
  spec.extra_point_parameters = {{"ODD", test::c3d_parameter_body(7, {}, "")}};
  EXPECT_NE(c3d_error(dir, test::make_c3d(spec)).find("parameter ODD has data type 7; must be -1, 1, 2 or 4"),
            std::string::npos);
}

TEST(C3dHostile, ParameterSectionMustFitItsBlocksAndTheFile) {
  std::mt19937 rng(5);
  TempDir dir;
  const std::string good = test::make_c3d(random_spec(rng, C3dProcessor::intel, false));
  std::string bytes = good;
  bytes[512 + 2] = 100;  // blocks in the parameter section
  EXPECT_NE(c3d_error(dir, bytes).find("bad.c3d: truncated: the parameter section declares 100 blocks (to byte 51712) but the file has"),
            std::string::npos);
  bytes[512 + 2] = 0;
  EXPECT_NE(c3d_error(dir, bytes).find("bad.c3d: parameter section has 0 blocks"), std::string::npos);
  bytes = good;
  const size_t used = test::c3d_parameter_offset(bytes, "USED");
  patch(bytes, used - 2, test::c3d_int16(C3dProcessor::intel, 0x6000));  // offset to the next entry
  EXPECT_NE(c3d_error(dir, bytes).find("parameter section: the entry USED points to byte"), std::string::npos);
}

TEST(C3dHostile, CountsAboveInt16AreUnsignedNotNegative) {
  std::mt19937 rng(5);
  TempDir dir;
  for (C3dProcessor processor : {C3dProcessor::intel, C3dProcessor::dec, C3dProcessor::mips}) {
    std::string bytes = test::make_c3d(random_spec(rng, processor, false));
    patch(bytes, test::c3d_parameter_offset(bytes, "USED") + 2, test::c3d_int16(processor, -5));
    EXPECT_NE(c3d_error(dir, bytes).find("bad.c3d: POINT:USED = 65531 but the header says 3 points"), std::string::npos);
  }
  C3dSpec spec = random_spec(rng, C3dProcessor::intel, false);
  spec.extra_point_parameters = {{"DATA_START", test::c3d_parameter_body(2, {}, test::c3d_int16(C3dProcessor::intel, -1))}};
  EXPECT_NE(c3d_error(dir, test::make_c3d(spec)).find("bad.c3d: truncated: 40 frames declared, data for 0"), std::string::npos);
  spec.extra_point_parameters = {{"DATA_START", test::c3d_parameter_body(2, {}, test::c3d_int16(C3dProcessor::intel, 2))}};
  EXPECT_NE(c3d_error(dir, test::make_c3d(spec))
                .find("bad.c3d: data section pointer 2 is inside the header or parameter section (blocks 1–2)"),
            std::string::npos);
}

TEST(C3dHostile, FramesParameterMustBeAWholeNumber) {
  std::mt19937 rng(5);
  TempDir dir;
  C3dSpec spec = random_spec(rng, C3dProcessor::intel, true);
  for (double frames : {std::numeric_limits<double>::quiet_NaN(), -3.0, 1e12, 2.5}) {
    spec.extra_point_parameters = {{"FRAMES", test::c3d_parameter_body(4, {}, test::c3d_float(C3dProcessor::intel, frames))}};
    std::string bytes = test::make_c3d(spec);
    patch(bytes, 8, test::c3d_int16(C3dProcessor::intel, 0xFFFF));  // last frame 65535: POINT:FRAMES counts
    EXPECT_NE(c3d_error(dir, bytes).find("bad.c3d: POINT:FRAMES is " + format_number(static_cast<float>(frames)) +
                                         "; must be a whole number of frames"),
              std::string::npos)
        << frames;
  }
  spec.extra_point_parameters = {{"FRAMES", test::c3d_parameter_body(4, {}, test::c3d_float(C3dProcessor::intel, 20))}};
  std::string bytes = test::make_c3d(spec);
  patch(bytes, 8, test::c3d_int16(C3dProcessor::intel, 0xFFFF));
  EXPECT_EQ(read_c3d_points(dir.write("twenty.c3d", bytes)).frames(), 20);
}

TEST(C3dHostile, ScaleMustBeNonzeroAndFinite) {
  std::mt19937 rng(5);
  TempDir dir;
  const std::string good = test::make_c3d(random_spec(rng, C3dProcessor::intel, false));
  const size_t scale = test::c3d_parameter_offset(good, "SCALE") + 2;
  for (double value : {0.0, std::numeric_limits<double>::quiet_NaN(), -std::numeric_limits<double>::infinity()}) {
    std::string bytes = good;
    patch(bytes, scale, test::c3d_float(C3dProcessor::intel, value));
    EXPECT_NE(c3d_error(dir, bytes).find("bad.c3d: POINT:SCALE is " + format_number(value) + "; must be a nonzero finite number"),
              std::string::npos)
        << value;
  }
}

TEST(C3dHostile, FloatResidualOutsideSixteenBitsIsAnError) {
  std::mt19937 rng(5);
  TempDir dir;
  const std::string good = test::make_c3d(random_spec(rng, C3dProcessor::intel, true));
  const size_t residual = kData + 12;  // frame 1, point 1 (HAND)
  for (double value : {1e10, -1e10, std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity(), 65536.0}) {
    std::string bytes = good;
    patch(bytes, residual, test::c3d_float(C3dProcessor::intel, value));
    EXPECT_NE(c3d_error(dir, bytes).find("bad.c3d: frame 7, point HAND: residual word " + format_number(static_cast<float>(value)) +
                                         " is not a 16-bit value"),
              std::string::npos)
        << value;
  }
  // Inside the range the word's sign bit (as int16) marks a missing point.
  for (auto [value, missing] : {std::pair{40000.0, true}, {-1.0, true}, {5.0, false}, {32767.0, false}}) {
    std::string bytes = good;
    patch(bytes, residual, test::c3d_float(C3dProcessor::intel, value));
    const C3dPoints points = read_c3d_points(dir.write("ok.c3d", bytes));
    EXPECT_EQ(std::isnan(points.coordinates[0](0, 0)), missing) << value;
  }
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
