// --derive on the command line and in --config files (issue 24).

#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;

const std::string kRtgColumns =
    " --columns t=globalTime,index.x=indexXraw,index.y=indexYraw,index.z=indexZraw,thumb.x=thumbXraw,"
    "thumb.y=thumbYraw,thumb.z=thumbZraw,trial=trialN,subject=subjName --time-unit ms --unit mm";

// Per trialN, |index − thumb| of each row, computed from the raw columns.
std::map<std::string, std::vector<double>> aperture_from_columns(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<std::string> header;
  std::stringstream hs(line);
  for (std::string name; std::getline(hs, name, '\t');) header.push_back(name);
  auto column = [&](const std::string& name) {
    return static_cast<size_t>(std::find(header.begin(), header.end(), name) - header.begin());
  };
  const size_t trial = column("trialN");
  const size_t index[] = {column("indexXraw"), column("indexYraw"), column("indexZraw")};
  const size_t thumb[] = {column("thumbXraw"), column("thumbYraw"), column("thumbZraw")};
  std::map<std::string, std::vector<double>> out;
  while (std::getline(in, line)) {
    std::vector<std::string> cells;
    std::stringstream ls(line);
    for (std::string cell; std::getline(ls, cell, '\t');) cells.push_back(cell);
    double sum = 0;
    for (int k = 0; k < 3; ++k) {
      const double d = std::stod(cells[index[k]]) - std::stod(cells[thumb[k]]);
      sum += d * d;
    }
    out[cells[trial]].push_back(std::sqrt(sum));
  }
  return out;
}

TEST(CliDerive, ReachToGraspApertureThroughEveryStage) {
  MOTIONKIT_REQUIRE_DATASET(rtg, "kinesis_reach_to_grasp/rtgData.txt");
  TempDir dir;
  const auto r = run_motionkit("run '" + rtg.string() + "'" + kRtgColumns +
                                   " --derive 'aperture=distance(index,thumb)' --derive-only -o rtg.h5 --threads 2",
                               dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ReadResult back = read_results(dir / "rtg.h5", {});
  ASSERT_EQ(back.trials.size(), 45u);
  const auto expected = aperture_from_columns(rtg);
  ASSERT_EQ(expected.size(), 45u);
  for (const Trial& trial : back.trials) {
    ASSERT_EQ(trial.id.substr(trial.id.size() - 9), "_aperture");
    EXPECT_EQ(trial.dims(), 1);
    EXPECT_EQ(trial.unit, "mm");
    EXPECT_EQ(trial.subject, "cc25");
    EXPECT_EQ(trial.source_columns, "aperture=distance(index,thumb)");
    const auto& values = expected.at(trial.id.substr(0, trial.id.size() - 9));
    ASSERT_EQ(static_cast<size_t>(trial.samples()), values.size()) << trial.id;
    for (Eigen::Index i = 0; i < trial.samples(); ++i) {
      EXPECT_NEAR(trial.positions(i, 0), values[static_cast<size_t>(i)], 1e-9 * values[static_cast<size_t>(i)])
          << trial.id << " sample " << i;
    }
    // Every stage ran on the 1-D trial.
    const auto smoothed = read_trial_kinematics(dir / "rtg.h5", trial);
    ASSERT_TRUE(smoothed.has_value()) << trial.id;
    EXPECT_EQ(smoothed->value[0].cols(), 1);
    EXPECT_TRUE(read_trial_table(dir / "rtg.h5", trial, "movements").has_value()) << trial.id;
  }
  for (const char* table : {"summary/trials", "summary/movements"}) {
    EXPECT_TRUE(read_table(dir / "rtg.h5", table).has_value()) << table;
  }
  const auto report = run_motionkit("report rtg.h5 -o report", dir.path());
  EXPECT_EQ(report.exit_code, 0) << report.err;
}

TEST(CliDerive, RepeatableInAConfigFileAndMarkersKept) {
  TempDir dir;
  dir.write("g.csv",
            "trial,t,ix,iy,tx,ty,wx,wy\n"
            "1,0,3,4,0,0,1,1\n"
            "1,0.01,6,8,0,0,1,1\n"
            "1,0.02,0,1,0,0,1,1\n");
  dir.write("study.ini",
            "[import]\n"
            "columns = t=t,trial=trial,index.x=ix,index.y=iy,thumb.x=tx,thumb.y=ty,wrist.x=wx,wrist.y=wy\n"
            "derive = aperture=distance(index,thumb)\n"
            "derive = hand=centroid(index, thumb, wrist)\n");
  auto r = run_motionkit("import g.csv --config study.ini -o g.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  ReadResult back = read_results(dir / "g.h5", {});
  std::map<std::string, const Trial*> by_id;
  for (const Trial& t : back.trials) by_id[t.id] = &t;
  ASSERT_EQ(by_id.size(), 5u);  // the markers kept beside the derived trials
  for (const char* id : {"1_index", "1_thumb", "1_wrist", "1_aperture", "1_hand"}) ASSERT_TRUE(by_id.count(id)) << id;
  EXPECT_EQ(by_id["1_aperture"]->positions(1, 0), 10.0);
  EXPECT_EQ(by_id["1_aperture"]->dims(), 1);
  EXPECT_DOUBLE_EQ(by_id["1_hand"]->positions(1, 1), 3.0);
  EXPECT_EQ(by_id["1_hand"]->source_columns, "hand=centroid(index,thumb,wrist)");

  r = run_motionkit("import g.csv --config study.ini --derive 'a=distance(index,toe)' -o h.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("g.csv: recording 'subject/1': derive a=distance(index,toe): no marker 'toe'; markers are: "
                       "index, thumb, wrist"),
            std::string::npos)
      << r.err;
  dir.write("bad.ini", "derive = aperture=distance(index)\n");
  r = run_motionkit("import g.csv --config bad.ini -o h.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err),
            "error: bad.ini:1: derive = 'aperture=distance(index)': distance takes exactly 2 markers (A,B), not 1")
      << r.err;
  r = run_motionkit("import g.csv --derive-only -o h.h5", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: derive-only: true needs at least one derive") << r.err;
}

}  // namespace
}  // namespace motionkit
