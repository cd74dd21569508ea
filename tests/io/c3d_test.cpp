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

// The message of the InputError that reading `path` throws; "" when it reads.
std::string c3d_error_of(const std::filesystem::path& path, bool with_analog) {
  try {
    read_c3d_points(path, with_analog);
  } catch (const InputError& e) {
    return e.what();
  }
  return {};
}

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

// Two analog channels at 4 samples per frame, two EVENT events; every value exact in float.
C3dSpec analog_spec(C3dProcessor processor, bool float_storage) {
  std::mt19937 rng(9);
  C3dSpec spec = random_spec(rng, processor, float_storage);
  spec.analog_labels = {"FZ1", "EMG"};
  spec.analog_units = {"N", "V"};
  spec.analog_scale = {0.25, -1.5};
  spec.analog_offset = {2048, -3};
  spec.analog_gen_scale = 0.5;
  spec.analog_ratio = 4;
  spec.analog_raw.resize(40 * 4, 2);
  for (Eigen::Index j = 0; j < spec.analog_raw.rows(); ++j) spec.analog_raw.row(j) << 2048 + 7 * j, static_cast<double>(j % 13) - 6;
  spec.events = {{61.25, "Right", "Foot Off", "toe leaves the ground"}, {0.125, "Left", "Foot Strike", ""}};
  return spec;
}

class C3dEventsAnalog : public ::testing::TestWithParam<std::tuple<C3dProcessor, bool>> {};

TEST_P(C3dEventsAnalog, RoundTripWithScalingAndTimes) {
  const auto [processor, float_storage] = GetParam();
  const C3dSpec spec = analog_spec(processor, float_storage);
  TempDir dir;
  const auto path = dir.write("gait.c3d", test::make_c3d(spec));
  const C3dPoints points = read_c3d_points(path, true);
  ASSERT_EQ(points.events.size(), 2u);
  EXPECT_EQ(points.events[0].t, 0.125);  // in time order
  EXPECT_EQ(points.events[0].name(), "Left Foot Strike");
  EXPECT_EQ(points.events[1].t, 61.25);  // 1 min 1.25 s
  EXPECT_EQ(points.events[1].name(), "Right Foot Off");
  EXPECT_EQ(points.events[1].description, "toe leaves the ground");
  EXPECT_EQ(points.analog_rate_hz, 1000.0);
  EXPECT_EQ(points.analog_samples_per_frame, 4);
  ASSERT_EQ(points.analog.rows(), 160);
  ASSERT_EQ(points.analog.cols(), 2);
  for (Eigen::Index j = 0; j < 160; ++j) {
    // (raw − offset) × scale × gen_scale
    ASSERT_EQ(points.analog(j, 0), (7.0 * static_cast<double>(j)) * 0.25 * 0.5) << j;
    ASSERT_EQ(points.analog(j, 1), (static_cast<double>(j % 13) - 6 + 3) * -1.5 * 0.5) << j;
  }
  // The points are unchanged by the analog words between them.
  EXPECT_EQ(points.coordinates[1].row(0).hasNaN(), false);
  EXPECT_NEAR(points.coordinates[1](0, 0), spec.coordinates[1](0, 0), float_storage ? 1e-3 : 0.05);

  ReadOptions o;
  o.markers = {"HAND"};
  o.analog = {"EMG", "FZ1"};
  const ReadResult r = read_c3d(path, o);
  ASSERT_EQ(r.trials.size(), 1u);
  const Trial& trial = r.trials[0];
  ASSERT_EQ(trial.events.size(), 2u);
  EXPECT_EQ(trial.events[0].label, "Left Foot Strike");
  EXPECT_EQ(trial.events[0].t, 0.125);
  EXPECT_EQ(trial.events[0].duration, 0.0);
  ASSERT_EQ(trial.channels.size(), 2u);
  const Channel& emg = trial.channels[0];
  EXPECT_EQ(emg.name, "EMG");
  EXPECT_EQ(emg.unit, "V");
  ASSERT_EQ(emg.t.size(), 160);
  // The trial's clock: frame 7 (the first) is at 6 / 250 s, analog samples 1 ms apart.
  EXPECT_EQ(trial.t(0), 6.0 / 250.0);
  EXPECT_DOUBLE_EQ(emg.t(0), 6.0 / 250.0);
  EXPECT_DOUBLE_EQ(emg.t(5), 6.0 / 250.0 + 0.005);
  EXPECT_EQ(emg.values(5), points.analog(5, 1));
  EXPECT_EQ(trial.channels[1].unit, "N");
}

INSTANTIATE_TEST_SUITE_P(AllEncodings, C3dEventsAnalog,
                         ::testing::Combine(::testing::Values(C3dProcessor::intel, C3dProcessor::dec, C3dProcessor::mips),
                                            ::testing::Bool()));

TEST(C3d, AnalogChannelsOnRequestOnly) {
  C3dSpec spec = analog_spec(C3dProcessor::intel, false);
  TempDir dir;
  const auto path = dir.write("a.c3d", test::make_c3d(spec));
  ReadOptions o;
  o.markers = {"HAND"};
  EXPECT_TRUE(read_c3d(path, o).trials.at(0).channels.empty());
  o.analog = {"all"};
  EXPECT_EQ(read_c3d(path, o).trials.at(0).channels.size(), 2u);
  o.analog = {"FZ2"};
  try {
    read_c3d(path, o);
    ADD_FAILURE() << "unknown channel";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("a.c3d: no analog channel 'FZ2'; analog channels are: FZ1, EMG"), std::string::npos)
        << e.what();
  }
  // Broken scaling is an error when the channels are read, not otherwise.
  spec.extra_parameters = {{"ANALOG", "SCALE", test::c3d_parameter_body(4, {1}, test::c3d_float(C3dProcessor::intel, 1))}};
  const auto broken = dir.write("b.c3d", test::make_c3d(spec));
  EXPECT_EQ(read_c3d_points(broken).frames(), 40);
  EXPECT_NE(c3d_error_of(broken, true).find("b.c3d: ANALOG:SCALE has 1 values for 2 channels (ANALOG:USED)"), std::string::npos);
}

// ANALOG:FORMAT UNSIGNED: the words and ANALOG:OFFSET are 0–65535, not int16.
TEST(C3d, UnsignedAnalogWords) {
  C3dSpec spec = analog_spec(C3dProcessor::mips, false);
  spec.analog_offset = {32768, 0};
  spec.analog_raw.col(0).setConstant(40000);
  spec.extra_parameters = {{"ANALOG", "FORMAT", test::c3d_labels_body({"UNSIGNED"})}};
  TempDir dir;
  const C3dPoints points = read_c3d_points(dir.write("u.c3d", test::make_c3d(spec)), true);
  EXPECT_EQ(points.analog(0, 0), (40000.0 - 32768.0) * 0.25 * 0.5);
  spec.extra_parameters.clear();  // signed: 40000 is −25536, the offset −32768
  EXPECT_EQ(read_c3d_points(dir.write("s.c3d", test::make_c3d(spec)), true).analog(0, 0), (-25536.0 + 32768.0) * 0.25 * 0.5);
}

TEST(C3dHostile, MalformedEventAndAnalogParametersNameTheParameter) {
  TempDir dir;
  const C3dSpec base = analog_spec(C3dProcessor::intel, true);
  auto error_with = [&](const std::string& group, const std::string& name, const std::string& body) {
    C3dSpec spec = base;
    spec.extra_parameters = {{group, name, body}};
    return c3d_error_of(dir.write("bad.c3d", test::make_c3d(spec)), true);
  };
  const auto f = [](double v) { return test::c3d_float(C3dProcessor::intel, v); };
  EXPECT_NE(error_with("EVENT", "TIMES", test::c3d_parameter_body(4, {3, 2}, f(0) + f(1) + f(2) + f(0) + f(1) + f(2)))
                .find("bad.c3d: EVENT:TIMES (type 4, dimensions 3 × 2) must be a 2 × n REAL array (minutes, seconds) "
                      "with n ≥ EVENT:USED = 2"),
            std::string::npos);
  EXPECT_NE(error_with("EVENT", "TIMES", test::c3d_parameter_body(4, {2, 1}, f(0) + f(1))).find("EVENT:TIMES (type 4, dimensions 2 × 1)"),
            std::string::npos);
  EXPECT_NE(error_with("EVENT", "TIMES", test::c3d_parameter_body(2, {2, 2}, std::string(8, '\0'))).find("EVENT:TIMES (type 2"),
            std::string::npos);
  EXPECT_NE(error_with("EVENT", "TIMES", test::c3d_parameter_body(4, {2, 2}, f(0) + f(NAN) + f(0) + f(1)))
                .find("bad.c3d: EVENT:TIMES: event 1 at 0 min " + format_number(NAN) + " s; must be finite"),
            std::string::npos);
  EXPECT_NE(error_with("EVENT", "LABELS", test::c3d_parameter_body(2, {2}, std::string(4, '\0')))
                .find("bad.c3d: EVENT:LABELS (type 2, dimensions 2) must be characters"),
            std::string::npos);
  EXPECT_NE(error_with("EVENT", "USED", test::c3d_parameter_body(4, {}, f(2))).find("bad.c3d: EVENT:USED has data type 4"),
            std::string::npos);
  EXPECT_NE(error_with("EVENT", "USED", test::c3d_parameter_body(2, {0}, "")).find("bad.c3d: EVENT:USED has no value"),
            std::string::npos);
  EXPECT_NE(error_with("ANALOG", "GEN_SCALE", test::c3d_parameter_body(4, {}, f(0)))
                .find("bad.c3d: ANALOG:GEN_SCALE is 0; must be a nonzero finite number"),
            std::string::npos);
  EXPECT_NE(error_with("ANALOG", "SCALE", test::c3d_parameter_body(4, {2}, f(1) + f(INFINITY)))
                .find("bad.c3d: ANALOG:SCALE value 2 is " + format_number(INFINITY) + "; must be finite"),
            std::string::npos);
  EXPECT_NE(error_with("ANALOG", "OFFSET", test::c3d_parameter_body(-1, {2}, "ab"))
                .find("bad.c3d: ANALOG:OFFSET is a character parameter; expected numbers"),
            std::string::npos);
  EXPECT_NE(error_with("ANALOG", "RATE", test::c3d_parameter_body(4, {}, f(333)))
                .find("bad.c3d: ANALOG:RATE 333 Hz is not a whole multiple (1…65535) of POINT:RATE 250 Hz"),
            std::string::npos);
  // With ANALOG:USED 3 the frames would hold 12 analog words; the header's 8 fit the file.
  EXPECT_NE(error_with("ANALOG", "USED", test::c3d_parameter_body(2, {}, test::c3d_int16(C3dProcessor::intel, 3)))
                .find("bad.c3d: ANALOG:USED × ANALOG:RATE / POINT:RATE = 12 analog words per frame, but the header says 8"),
            std::string::npos);
  // Without --analog the ANALOG group only sizes the frames: a bad rate falls back to the header.
  C3dSpec spec = base;
  spec.extra_parameters = {{"ANALOG", "RATE", test::c3d_parameter_body(4, {}, f(333))}};
  EXPECT_EQ(read_c3d_points(dir.write("rate.c3d", test::make_c3d(spec))).frames(), 40);
}

TEST(C3d, HeaderEventsWhenNoEventGroup) {
  std::mt19937 rng(5);
  C3dSpec spec = random_spec(rng, C3dProcessor::mips, false);
  spec.header_events = {{5.4, "RHS"}, {2.72, "RIC"}, {7.32, ""}};
  TempDir dir;
  C3dPoints points = read_c3d_points(dir.write("h.c3d", test::make_c3d(spec)));
  ASSERT_EQ(points.events.size(), 3u);
  EXPECT_EQ(points.events[0].t, static_cast<double>(2.72f));
  EXPECT_EQ(points.events[0].label, "RIC");
  EXPECT_TRUE(points.events[0].from_header);
  EXPECT_EQ(points.events[2].label, "EVENT3");
  // The EVENT group, when present, replaces the header's events.
  spec.events = {{1.5, "", "Start", ""}};
  points = read_c3d_points(dir.write("both.c3d", test::make_c3d(spec)));
  ASSERT_EQ(points.events.size(), 1u);
  EXPECT_EQ(points.events[0].name(), "Start");
  EXPECT_FALSE(points.events[0].from_header);
  // A header event count outside 0–18 is warned about and the header's events ignored.
  spec.events.clear();
  std::string bytes = test::make_c3d(spec);
  patch(bytes, 300, test::c3d_int16(C3dProcessor::mips, 19));
  ReadResult r = read_c3d(dir.write("count.c3d", bytes), ReadOptions{});
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_NE(r.warnings[0].find("count.c3d: header event count 19 is not 0–18"), std::string::npos);
  EXPECT_TRUE(r.trials.at(0).events.empty());
}

TEST(C3d, KinarmEventsGroupAndActualStartField) {
  std::mt19937 rng(5);
  C3dSpec spec = random_spec(rng, C3dProcessor::intel, true);
  const auto f = [](double v) { return test::c3d_float(C3dProcessor::intel, v); };
  spec.extra_parameters = {
      {"EVENTS", "USED", test::c3d_parameter_body(2, {1}, test::c3d_int16(C3dProcessor::intel, 2))},
      {"EVENTS", "TIMES", test::c3d_parameter_body(4, {2, 2}, f(0) + f(0) + f(0) + f(1.5))},
      {"EVENTS", "LABELS", test::c3d_labels_body({"STAY_CENTRE", "TARGET_ON"})},
      // First frame 70,000 = 4464 + 1 × 65536 (low word, high word).
      {"TRIAL", "ACTUAL_START_FIELD",
       test::c3d_parameter_body(2, {2}, test::c3d_int16(C3dProcessor::intel, 4464) + test::c3d_int16(C3dProcessor::intel, 1))}};
  TempDir dir;
  const auto path = dir.write("kinarm.c3d", test::make_c3d(spec));
  const C3dPoints points = read_c3d_points(path);
  EXPECT_EQ(points.first_frame, 70000);
  ASSERT_EQ(points.events.size(), 2u);
  EXPECT_EQ(points.events[1].name(), "TARGET_ON");
  EXPECT_EQ(points.events[1].t, 1.5);
  const ReadResult r = read_c3d(path, ReadOptions{});
  EXPECT_DOUBLE_EQ(r.trials.at(0).t(0), 69999.0 / 250.0);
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

// Expected values below were read independently with a Python struct script over the
// parameter section and the frames ((raw − ANALOG:OFFSET) × ANALOG:SCALE × ANALOG:GEN_SCALE).
TEST(C3d, SharedKinarmAnalogChannelsAndEvents) {
  MOTIONKIT_REQUIRE_DATASET(file, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample22/BKINtechnologies.c3d");
  ReadOptions o;
  o.markers = {"Right_Hand"};
  o.analog = {"all"};
  const ReadResult r = read_c3d(file, o);
  ASSERT_EQ(r.trials.size(), 1u);
  const Trial& hand = r.trials[0];
  // ANALOG:USED 20 at ANALOG:RATE 1000 Hz = POINT:RATE: one sample per frame.
  ASSERT_EQ(hand.channels.size(), 20u);
  const Channel& angle = hand.channels[1];
  EXPECT_EQ(angle.name, "Right_L1Ang");
  EXPECT_EQ(angle.unit, "Rad");
  ASSERT_EQ(angle.values.size(), 5065);
  EXPECT_NEAR(sampling_summary(angle.t).median_hz, 1000.0, 1e-6);
  EXPECT_EQ(angle.t(0), hand.t(0));
  EXPECT_DOUBLE_EQ(angle.values(0), 0.5400795340538025);
  EXPECT_DOUBLE_EQ(angle.values(100), 0.5451134443283081);
  EXPECT_NEAR(hand.channels[0].values.mean(), -0.03129174848252809, 1e-12);
  EXPECT_EQ(hand.channels[16].name, "a1_M1TorMSRD");
  EXPECT_EQ(hand.channels[16].unit, "V");
  // KINARM's EVENTS group: STAY_CENTRE at 0 s, TARGET_ON at 0 min 1.614 s.
  ASSERT_EQ(hand.events.size(), 2u);
  EXPECT_EQ(hand.events[0].label, "STAY_CENTRE");
  EXPECT_EQ(hand.events[0].t, 0.0);
  EXPECT_EQ(hand.events[1].label, "TARGET_ON");
  EXPECT_EQ(hand.events[1].t, static_cast<double>(1.614f));
}

TEST(C3d, SharedEb015HeaderEventsAndForcePlatesAgreeAcrossEncodings) {
  MOTIONKIT_REQUIRE_DATASET(folder, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample01");
  const C3dPoints reference = read_c3d_points(folder / "Eb015pi.c3d", true);
  // No EVENT group; the header's event block holds three events.
  ASSERT_EQ(reference.events.size(), 3u);
  EXPECT_EQ(reference.events[0].label, "RIC");
  EXPECT_EQ(reference.events[0].t, static_cast<double>(2.72f));
  EXPECT_EQ(reference.events[1].label, "RHS");
  EXPECT_EQ(reference.events[1].t, static_cast<double>(5.40f));
  EXPECT_EQ(reference.events[2].label, "RTO");
  EXPECT_EQ(reference.events[2].t, static_cast<double>(7.32f));
  // ANALOG:USED 16 of the 32 labels, 200 Hz: 4 samples per 50 Hz frame, offset 2048.
  ASSERT_EQ(reference.analog_channels.size(), 16u);
  EXPECT_EQ(reference.analog_rate_hz, 200.0);
  EXPECT_EQ(reference.analog_samples_per_frame, 4);
  ASSERT_EQ(reference.analog.rows(), 1800);
  EXPECT_EQ(reference.analog_channels[2].label, "FZ1");
  EXPECT_EQ(reference.analog_channels[2].unit, "nt");
  EXPECT_EQ(reference.analog_channels[15].label, "CH16");
  EXPECT_NEAR(reference.analog.col(2).minCoeff(), -838.4880198836327, 1e-9);
  EXPECT_NEAR(reference.analog.col(0).mean(), -26.340605993701352, 1e-9);
  for (const char* name : {"Eb015pr.c3d", "Eb015sr.c3d", "Eb015vr.c3d"}) {
    const C3dPoints other = read_c3d_points(folder / name, true);
    ASSERT_EQ(other.events.size(), 3u) << name;
    for (size_t i = 0; i < 3; ++i) {
      EXPECT_EQ(other.events[i].label, reference.events[i].label) << name;
      EXPECT_NEAR(other.events[i].t, reference.events[i].t, 1e-6) << name;
    }
    ASSERT_EQ(other.analog.rows(), reference.analog.rows()) << name;
    ASSERT_EQ(other.analog.cols(), reference.analog.cols()) << name;
    EXPECT_LE((other.analog - reference.analog).cwiseAbs().maxCoeff(), 1e-3) << name;
  }
}

// Header word 3 says 16 analog words per frame, but ANALOG:USED 16 × (980 / 140 Hz) = 112 fit
// the file exactly; the points of frame 840 (values from the Python script) show the frames
// are read at their true size.
TEST(C3d, SharedMotionMonitorFramesSizedByTheAnalogGroup) {
  MOTIONKIT_REQUIRE_DATASET(file, "btkdata_c3d_trc_samples/C3DSamples/c3d.org/sample24/MotionMonitorC3D.c3d");
  const C3dPoints points = read_c3d_points(file, true);
  ASSERT_EQ(points.frames(), 840);
  EXPECT_DOUBLE_EQ(points.coordinates[0](839, 0), -0.058950383216142654);
  EXPECT_DOUBLE_EQ(points.coordinates[0](839, 1), 1.476584553718567);
  EXPECT_DOUBLE_EQ(points.coordinates[0](839, 2), 0.07185450196266174);
  ASSERT_EQ(points.analog_channels.size(), 16u);
  EXPECT_EQ(points.analog_rate_hz, 980.0);
  EXPECT_EQ(points.analog.rows(), 5880);
  EXPECT_EQ(points.analog_channels[0].label, "A1");
  EXPECT_EQ(points.analog_channels[8].label, "ANALOG9");  // an empty label
  EXPECT_EQ(points.analog_channels[5].unit, "V");         // ANALOG:UNITS holds one unit for all
  EXPECT_DOUBLE_EQ(points.analog(0, 0), -0.005371093830035534);
  EXPECT_TRUE(points.events.empty());
}

}  // namespace
}  // namespace motionkit
