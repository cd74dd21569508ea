// SVC pen-tablet files (io/svc.hpp): both conventions (device units and ms; mm and s), the
// time-unit rule, --scale, every error naming the file, line and rule, and a results-file round
// trip that keeps every channel value.

#include "motionkit/io/svc.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

// Raw convention: device units, ms (as the tablet reports), a pen lift (pen_status 0) in the middle.
const char* kRaw =
    "5\n"
    "4034 7509 354642400 1 1190 720 10852\n"
    "4034 7510 354642408 1 1180 700 10997\n"
    "4150 7582 354642416 0 1170 690 0\n"
    "4241 7639 354642423 0 1150 670 0\n"
    "4300 7700 354642431 1 1140 660 9000\n";

// Converted convention: mm, s.
const char* kConverted =
    "3\r\n"
    "52.810000 81.310000 0.000000 1 510.000000 520.000000 0.000000\r\n"
    "52.830000\t81.310000 0.007000 1 510.000000 520.000000 0.011730\r\n"
    "  52.855000  81.310000 0.015000 0 510.000000 520.000000 0.022483 \r\n";

std::string error_of(const std::filesystem::path& path, const ReadOptions& options = {}) {
  try {
    read_svc(path, options);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

const Channel& channel(const Trial& t, const std::string& name) {
  const Channel* c = t.channel(name);
  if (!c) throw std::runtime_error("no channel " + name);
  return *c;
}

TEST(Svc, RawFileIsInDeviceUnitsAndMilliseconds) {
  TempDir dir;
  const auto path = dir.write("pen.svc", kRaw);
  const ReadResult r = read_svc(path, {});
  ASSERT_TRUE(r.failures.empty()) << r.failures.front().message;
  EXPECT_TRUE(r.warnings.empty());
  ASSERT_EQ(r.trials.size(), 1u);
  const Trial& t = r.trials[0];
  EXPECT_EQ(t.id, "pen");
  EXPECT_EQ(t.subject, "subject");
  EXPECT_EQ(t.unit, "device");
  ASSERT_EQ(t.samples(), 5);  // pen-up samples kept
  ASSERT_EQ(t.dims(), 2);
  const double ms[] = {354642400, 354642408, 354642416, 354642423, 354642431};
  for (int i = 0; i < 5; ++i) EXPECT_DOUBLE_EQ(t.t(i), ms[i] * 1e-3) << i;
  EXPECT_EQ(t.positions(2, 0), 4150);
  EXPECT_EQ(t.positions(1, 1), 7510);
  EXPECT_EQ(std::get<std::string>(t.metadata.at("svc_time_unit")), "ms");
  ASSERT_EQ(t.channels.size(), 4u);
  EXPECT_EQ(channel(t, "pen_status").values, (Eigen::VectorXd(5) << 1, 1, 0, 0, 1).finished());
  EXPECT_EQ(channel(t, "pen_status").unit, "");
  EXPECT_EQ(channel(t, "pressure").values, (Eigen::VectorXd(5) << 10852, 10997, 0, 0, 9000).finished());
  EXPECT_EQ(channel(t, "pressure").unit, "device");
  EXPECT_EQ(channel(t, "azimuth").values, (Eigen::VectorXd(5) << 1190, 1180, 1170, 1150, 1140).finished());
  EXPECT_EQ(channel(t, "altitude").values, (Eigen::VectorXd(5) << 720, 700, 690, 670, 660).finished());
  for (const Channel& c : t.channels) EXPECT_EQ(c.t.size(), 0) << c.name;  // at the trial's times
}

TEST(Svc, ConvertedFileIsInMillimetresAndSeconds) {
  TempDir dir;
  const ReadResult r = read_svc(dir.write("signal.svc", kConverted), {});
  ASSERT_EQ(r.trials.size(), 1u);
  const Trial& t = r.trials[0];
  EXPECT_EQ(t.unit, "mm");
  EXPECT_EQ(std::get<std::string>(t.metadata.at("svc_time_unit")), "s");
  EXPECT_EQ(t.t, (Eigen::VectorXd(3) << 0, 0.007, 0.015).finished());
  EXPECT_EQ(t.positions(2, 0), 52.855);
  EXPECT_EQ(channel(t, "pressure").values(2), 0.022483);
  EXPECT_EQ(channel(t, "pen_status").values(2), 0);
}

TEST(Svc, TimeUnitFromTheMedianStep) {
  EXPECT_EQ(svc_time_unit({0, 0.007, 0.015}), "s");
  EXPECT_EQ(svc_time_unit({354642400, 354642408, 354642416}), "ms");
  EXPECT_EQ(svc_time_unit({0, 0.1}), "ms");  // the boundary: a 0.1 s step would be 10 Hz
  EXPECT_EQ(svc_time_unit({0, 0.0999}), "s");
  // One long pen lift does not move the median.
  EXPECT_EQ(svc_time_unit({0, 0.007, 0.014, 2.7, 2.707}), "s");
  EXPECT_EQ(svc_time_unit({5}), "s");
}

TEST(Svc, GivenTimeUnitAndUnitOverrideTheDetection) {
  TempDir dir;
  ReadOptions o;
  o.time_unit = "ms";
  const Trial ms = read_svc(dir.write("a.svc", kConverted), o).trials.at(0);
  EXPECT_DOUBLE_EQ(ms.t(1), 0.007e-3);
  EXPECT_EQ(ms.unit, "device");  // the unit follows the time unit when not given
  o.unit = "cm";
  EXPECT_EQ(read_svc(dir / "a.svc", o).trials.at(0).unit, "cm");
  o = {};
  o.time_unit = "s";
  o.unit = "device";
  const Trial s = read_svc(dir.write("b.svc", "2\n0 0 1 1 0 0 0\n1 1 2 1 0 0 0\n"), o).trials.at(0);
  EXPECT_EQ(s.t, (Eigen::VectorXd(2) << 1, 2).finished());
  EXPECT_EQ(s.unit, "device");
}

TEST(Svc, ScaleConvertsDeviceUnitsToMillimetres) {
  TempDir dir;
  const auto path = dir.write("pen.svc", kRaw);
  ReadOptions o;
  o.scale = 200;  // device units per mm
  const Trial t = read_svc(path, o).trials.at(0);
  const Trial raw = read_svc(path, {}).trials.at(0);
  EXPECT_EQ(t.unit, "mm");
  EXPECT_EQ(t.positions, raw.positions / 200);
  EXPECT_EQ(t.t, raw.t);
  EXPECT_EQ(std::get<double>(t.metadata.at("device_units_per_mm")), 200);
  EXPECT_EQ(channel(t, "pressure").values, channel(raw, "pressure").values);  // channels are not scaled
  o.to_unit = "m";
  const Trial m = read_svc(path, o).trials.at(0);
  EXPECT_EQ(m.unit, "m");
  EXPECT_NEAR(m.positions(0, 0), 4034.0 / 200 / 1000, 1e-15);
  // Device units do not convert to a length without --scale: the trial fails, with the rule.
  ReadOptions unscaled;
  unscaled.to_unit = "mm";
  const ReadResult failed = read_svc(path, unscaled);
  EXPECT_TRUE(failed.trials.empty());
  ASSERT_EQ(failed.failures.size(), 1u);
  EXPECT_NE(failed.failures[0].message.find("only the lengths m, cm and mm convert"), std::string::npos)
      << failed.failures[0].message;
}

TEST(Svc, ScaleOnPositionsInMillimetresIsRefused) {
  TempDir dir;
  const auto path = dir.write("signal.svc", kConverted);
  ReadOptions o;
  o.scale = 200;
  EXPECT_EQ(error_of(path, o), path.string() +
                                   ": scale = 200 converts positions in device units, but these are in mm (times in s: a "
                                   "converted file); give unit device to read them as device units");
  o.unit = "cm";
  EXPECT_EQ(error_of(path, o), path.string() +
                                   ": scale = 200 converts positions in device units, but unit is cm; give unit device to "
                                   "read them as device units");
  o.unit = "device";
  EXPECT_EQ(read_svc(path, o).trials.at(0).unit, "mm");
  EXPECT_DOUBLE_EQ(read_svc(path, o).trials.at(0).positions(0, 0), 52.81 / 200);
}

TEST(Svc, OptionsRefuseABadScale) {
  for (double bad : {-1.0, std::nan(""), std::numeric_limits<double>::infinity()}) {
    ReadOptions o;
    o.scale = bad;
    EXPECT_THROW(o.validate(), OptionError) << bad;
  }
  ReadOptions o;
  o.scale = -2;
  try {
    o.validate();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "scale = -2: must be a finite number > 0 (device units per mm; 0 = not given)");
  }
}

TEST(Svc, SampleCountOtherThanTheRowsIsAWarningAndEveryRowIsRead) {
  TempDir dir;
  const auto more = dir.write("more.svc", std::string("4") + std::string(kRaw).substr(1));
  ReadResult r = read_svc(more, {});
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].samples(), 5);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], more.string() + ": line 1 declares 4 samples but the file holds 5; the 5 held are read");
  const auto fewer = dir.write("fewer.svc", std::string("9") + std::string(kRaw).substr(1));
  r = read_svc(fewer, {});
  EXPECT_EQ(r.trials.at(0).samples(), 5);
  ASSERT_EQ(r.warnings.size(), 1u);
  EXPECT_EQ(r.warnings[0], fewer.string() + ": line 1 declares 9 samples but the file holds 5 (truncated?); the 5 held are read");
}

TEST(Svc, ErrorsNameTheFileTheLineAndTheRule) {
  TempDir dir;
  struct Case {
    const char* text;
    std::string error;  // after "<path>"
  };
  const Case cases[] = {
      {"", ": empty file"},
      {"\n\n", ": empty file"},
      {"1 2 3 4 5 6 7\n", ":1: '1 2 3 4 5 6 7' is not a sample count; line 1 of an SVC file is the number of samples (a whole number ≥ 0)"},
      {"2.5\n0 0 0 1 0 0 0\n", ":1: '2.5' is not a sample count; line 1 of an SVC file is the number of samples (a whole number ≥ 0)"},
      {"-1\n0 0 0 1 0 0 0\n", ":1: '-1' is not a sample count; line 1 of an SVC file is the number of samples (a whole number ≥ 0)"},
      {"3\n", ": no samples after the sample count on line 1"},
      {"2\n0 0 0 1 0 0 0\n1 1 1 1 0 0\n", ":3: has 6 fields; an SVC sample has 7: x y time pen_status azimuth altitude pressure"},
      {"2\n0 0 0 1 0 0 0\n1 1 1 1 0 0 0 9\n", ":3: has 8 fields; an SVC sample has 7: x y time pen_status azimuth altitude pressure"},
      {"2\n0 0 0 1 0 0 0\n1 abc 1 1 0 0 0\n", ":3: y: 'abc' is not a number"},
      {"2\n0 0 0 1 0 0 0\n1 1 1 1 0 0 nan\n", ":3: pressure is NaN; SVC values must be finite numbers"},
      {"2\n0 0 0 1 0 0 0\n1 1 1 1 inf 0 0\n", ":3: azimuth: 'inf' is not finite"},
      {"3\n0 0 10 1 0 0 0\n1 1 18 1 0 0 0\n\n2 2 18 1 0 0 0\n", ":5: " + check_time(2, 18 * 1e-3, 18 * 1e-3)},
      {"2\n0 0 20 1 0 0 0\n1 1 10 1 0 0 0\n", ":3: " + check_time(1, 10, 20)},
  };
  for (const Case& c : cases) {
    const auto path = dir.write("bad.svc", c.text);
    std::string message = error_of(path);
    if (std::string(c.text).empty() || std::string(c.text) == "\n\n") {
      // require_text or the reader: either names the file.
      EXPECT_EQ(message.rfind(path.string() + ":", 0), 0u) << c.text << " → " << message;
      continue;
    }
    EXPECT_EQ(message, path.string() + c.error) << c.text;
  }
}

TEST(Svc, TheReaderDispatchTakesSvcFiles) {
  TempDir dir;
  const auto upper = dir.write("PEN.SVC", kRaw);
  EXPECT_EQ(detect_format(upper), InputFormat::svc);
  EXPECT_STREQ(format_name(InputFormat::svc), "svc");
  const ReadResult r = read_input(upper, {});
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].unit, "device");
  const auto listed = expand_inputs({dir.path().string()});
  ASSERT_EQ(listed.size(), 1u);
  EXPECT_EQ(listed[0], upper);
}

TEST(Svc, ResultsFileKeepsEveryChannelValue) {
  TempDir dir;
  for (const char* text : {kRaw, kConverted}) {
    const auto path = dir.write("pen.svc", text);
    const Trial want = read_svc(path, {}).trials.at(0);
    const auto out = dir / "out.h5";
    std::filesystem::remove(out);
    {
      ResultsWriter w(out, {"motionkit", "motionkit import pen.svc -o out.h5", "{}"});
      w.write_trial(want);
      w.commit();
    }
    const ReadResult back = read_results(out, {});
    ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
    ASSERT_EQ(back.trials.size(), 1u);
    const Trial& got = back.trials[0];
    EXPECT_EQ(got.unit, want.unit);
    EXPECT_EQ(got.t, want.t);
    EXPECT_EQ(got.positions, want.positions);
    ASSERT_EQ(got.channels.size(), want.channels.size());
    for (const Channel& c : want.channels) {
      const Channel* g = got.channel(c.name);
      ASSERT_NE(g, nullptr) << c.name;
      EXPECT_EQ(g->unit, c.unit) << c.name;
      EXPECT_EQ(g->values, c.values) << c.name;
      EXPECT_EQ(g->t.size(), 0) << c.name;
    }
  }
}

}  // namespace
}  // namespace motionkit
