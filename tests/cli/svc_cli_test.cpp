// The two BDALab Wacom recordings (../shared/datasets/bdalab_wacom_svc_samples, SOURCE.txt)
// through the command line: `motionkit run` makes one movement per pen-down stroke by default,
// each from the stroke's first to its last pen-down sample; `import` keeps every column as a
// channel; --scale and --segment-method given win. The strokes are counted here from the
// files' pen_status column, independently of the reader.

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <fstream>
#include <sstream>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

namespace fs = std::filesystem;
using test::run_motionkit;
using test::TempDir;

// The rows of an SVC file (line 1, the count, skipped): x y time pen_status azimuth altitude pressure.
std::vector<std::array<double, 7>> rows_of(const fs::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::array<double, 7>> rows;
  while (std::getline(in, line)) {
    std::istringstream fields(line);
    std::array<double, 7> row{};
    if (!(fields >> row[0] >> row[1] >> row[2] >> row[3] >> row[4] >> row[5] >> row[6])) continue;
    rows.push_back(row);
  }
  return rows;
}

struct Stroke {
  double first_t, last_t;  // s
};

// Runs of pen_status > 0, times × `seconds` (the file's time unit per SOURCE.txt).
std::vector<Stroke> strokes_of(const std::vector<std::array<double, 7>>& rows, double seconds) {
  std::vector<Stroke> strokes;
  for (size_t i = 0; i < rows.size();) {
    if (rows[i][3] <= 0) {
      ++i;
      continue;
    }
    size_t j = i;
    while (j + 1 < rows.size() && rows[j + 1][3] > 0) ++j;
    strokes.push_back({rows[i][2] * seconds, rows[j][2] * seconds});
    i = j + 1;
  }
  return strokes;
}

struct RealFile {
  const char* name;
  double seconds;  // per time unit of the file: SOURCE.txt says ms for jack_*, s for signal.svc
  const char* unit;
  size_t rows;  // SOURCE.txt: 607 rows (606 declared), 1378 rows
};
const RealFile kFiles[] = {{"jack_18-07-2014_M_0006_Doe_12-10-2020.svc", 1e-3, "device", 607},
                           {"signal.svc", 1.0, "mm", 1378}};

TEST(SvcCli, RunMakesOneMovementPerPenDownStroke) {
  MOTIONKIT_REQUIRE_DATASET(folder, "bdalab_wacom_svc_samples");
  for (const RealFile& file : kFiles) {
    const fs::path path = folder / file.name;
    const auto rows = rows_of(path);
    ASSERT_EQ(rows.size(), file.rows) << file.name;
    const std::vector<Stroke> strokes = strokes_of(rows, file.seconds);
    ASSERT_GE(strokes.size(), 2u) << file.name;
    for (const Stroke& s : strokes) ASSERT_LT(s.first_t, s.last_t) << file.name;  // no one-sample stroke here
    TempDir dir;
    const auto r = run_motionkit("run '" + path.string() + "' -o out.h5", dir.path());
    ASSERT_EQ(r.exit_code, 0) << file.name << "\n" << r.err;
    const ReadResult back = read_results(dir / "out.h5", {});
    ASSERT_EQ(back.trials.size(), 1u) << file.name;
    const Trial& trial = back.trials[0];
    EXPECT_EQ(trial.unit, file.unit) << file.name;
    EXPECT_EQ(trial.samples(), static_cast<Eigen::Index>(rows.size())) << file.name;  // pen-up samples kept
    const auto movements = read_trial_table(dir / "out.h5", trial, "movements");
    ASSERT_TRUE(movements.has_value()) << file.name;
    ASSERT_EQ(movements->rows(), strokes.size()) << file.name;
    const auto onset = movements->numbers("onset_t"), offset = movements->numbers("offset_t");
    for (size_t i = 0; i < strokes.size(); ++i) {
      EXPECT_NEAR(onset[i], strokes[i].first_t, 1e-9) << file.name << " stroke " << i;
      EXPECT_NEAR(offset[i], strokes[i].last_t, 1e-9) << file.name << " stroke " << i;
      EXPECT_EQ(movements->strings("method")[i], "pen") << file.name << " stroke " << i;
    }
    // The summary has the same movements.
    const auto summary = read_table(dir / "out.h5", "summary/movements");
    ASSERT_TRUE(summary.has_value());
    EXPECT_EQ(summary->rows(), strokes.size()) << file.name;
  }
}

TEST(SvcCli, GivenSegmentMethodWinsOverThePenDefault) {
  MOTIONKIT_REQUIRE_DATASET(folder, "bdalab_wacom_svc_samples/signal.svc");
  TempDir dir;
  const auto r = run_motionkit("segment '" + folder.string() + "' --segment-method speed -o out.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Trial trial = read_results(dir / "out.h5", {}).trials.at(0);
  const auto movements = read_trial_table(dir / "out.h5", trial, "movements");
  ASSERT_TRUE(movements.has_value());
  ASSERT_GT(movements->rows(), 0u);
  for (const auto& method : movements->strings("method")) EXPECT_EQ(method, "speed");
}

TEST(SvcCli, ImportKeepsEveryColumnAndScaleFromAConfigFileGivesMillimetres) {
  MOTIONKIT_REQUIRE_DATASET(folder, "bdalab_wacom_svc_samples");
  const fs::path path = folder / kFiles[0].name;
  const auto rows = rows_of(path);
  TempDir dir;
  auto r = run_motionkit("import '" + path.string() + "' -o raw.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("declares 606 samples but the file holds 607"), std::string::npos) << r.err;
  const Trial raw = read_results(dir / "raw.h5", {}).trials.at(0);
  ASSERT_EQ(raw.samples(), static_cast<Eigen::Index>(rows.size()));
  const std::pair<const char*, size_t> columns[] = {{"pen_status", 3}, {"azimuth", 4}, {"altitude", 5}, {"pressure", 6}};
  for (const auto& column : columns) {
    const Channel* c = raw.channel(column.first);
    ASSERT_NE(c, nullptr) << column.first;
    ASSERT_EQ(c->values.size(), raw.samples());
    for (size_t i = 0; i < rows.size(); ++i) {
      ASSERT_EQ(c->values(static_cast<Eigen::Index>(i)), rows[i][column.second]) << column.first << " row " << i;
    }
  }
  for (size_t i = 0; i < rows.size(); ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    ASSERT_EQ(raw.positions(k, 0), rows[i][0]);
    ASSERT_EQ(raw.positions(k, 1), rows[i][1]);
    ASSERT_NEAR(raw.t(k), rows[i][2] * 1e-3, 1e-9);
  }
  dir.write("pen.ini", "[import]\nscale = 200\n");
  r = run_motionkit("import '" + path.string() + "' --config pen.ini -o mm.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const Trial mm = read_results(dir / "mm.h5", {}).trials.at(0);
  EXPECT_EQ(mm.unit, "mm");
  for (size_t i = 0; i < rows.size(); ++i) ASSERT_DOUBLE_EQ(mm.positions(static_cast<Eigen::Index>(i), 0), rows[i][0] / 200);
  r = run_motionkit("import '" + path.string() + "' --scale 0 -o zero.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--scale = 0: must be > 0 (device units per mm)"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace motionkit
