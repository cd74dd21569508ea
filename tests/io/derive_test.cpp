#include "motionkit/io/derive.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <fstream>
#include <random>

#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "support/c3d_writer.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

std::string option_error(const std::string& text) {
  try {
    parse_derive(text);
  } catch (const OptionError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DeriveParse, TheThreeOperations) {
  const DeriveSpec d = parse_derive(" aperture = distance( index , thumb ) ");
  EXPECT_EQ(d.name, "aperture");
  EXPECT_EQ(d.op, DeriveSpec::Op::distance);
  EXPECT_EQ(d.markers, (std::vector<std::string>{"index", "thumb"}));
  EXPECT_EQ(d.to_string(), "aperture=distance(index,thumb)");
  EXPECT_EQ(parse_derive(d.to_string()).to_string(), d.to_string());
  const DeriveSpec r = parse_derive("hand=relative(Subject:RFIN,Subject:RWRA)");
  EXPECT_EQ(r.op, DeriveSpec::Op::relative);
  EXPECT_EQ(r.markers, (std::vector<std::string>{"Subject:RFIN", "Subject:RWRA"}));
  const DeriveSpec c = parse_derive("pelvis=centroid(LASI,RASI,LPSI,R PSI)");
  EXPECT_EQ(c.op, DeriveSpec::Op::centroid);
  EXPECT_EQ(c.markers.size(), 4u);
  EXPECT_EQ(c.markers[3], "R PSI");
}

TEST(DeriveParse, EveryErrorNamesTheTextAndTheRule) {
  EXPECT_EQ(option_error("aperture"), "derive = 'aperture': expected NAME=OP(A,B,...), e.g. aperture=distance(index,thumb)");
  EXPECT_EQ(option_error("a=distance"), "derive = 'a=distance': expected OP(A,B,...) after '=', e.g. distance(index,thumb)");
  EXPECT_EQ(option_error("a=distance(i,t"), "derive = 'a=distance(i,t': expected OP(A,B,...) after '=', e.g. distance(index,thumb)");
  EXPECT_EQ(option_error("a=angle(i,t)"), "derive = 'a=angle(i,t)': operation 'angle' is not distance, relative or centroid");
  EXPECT_EQ(option_error("a=distance((i),t)"), "derive = 'a=distance((i),t)': a marker name may not hold '(' or ')'");
  EXPECT_EQ(option_error("=distance(i,t)"), "derive = '=distance(i,t)': name is empty; give NAME=OP(A,B,...)");
  EXPECT_EQ(option_error("a,b=distance(i,t)"), "derive = 'a,b=distance(i,t)': name 'a,b' holds one of = , ( ); a name may not");
  EXPECT_EQ(option_error("a=distance(i,)"), "derive = 'a=distance(i,)': marker 2 is empty");
  EXPECT_EQ(option_error("a=distance(i,i)"), "derive = 'a=distance(i,i)': marker 'i' is named twice");
  EXPECT_EQ(option_error("a=distance(i)"), "derive = 'a=distance(i)': distance takes exactly 2 markers (A,B), not 1");
  EXPECT_EQ(option_error("a=relative(i,t,w)"), "derive = 'a=relative(i,t,w)': relative takes exactly 2 markers (A,B), not 3");
  EXPECT_EQ(option_error("a=centroid(i)"), "derive = 'a=centroid(i)': centroid takes at least 2 markers, not 1");
  EXPECT_EQ(option_error("a=centroid()"), "derive = 'a=centroid()': centroid takes at least 2 markers, not 0");
  try {
    validate_derive_list({parse_derive("a=distance(i,t)"), parse_derive("a=centroid(i,t)")});
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "derive = 'a=centroid(i,t)': name 'a' is given twice");
  }
  ReadOptions o;
  o.derive_only = true;
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "derive-only: true needs at least one derive");
  }
}

// A marker trial as the readers make them: id "<recording>_<marker>", metadata "marker".
Trial marker(const std::string& name, const Eigen::VectorXd& t, const Eigen::MatrixXd& positions) {
  Trial trial;
  trial.subject = "P1";
  trial.id = "rec_" + name;
  trial.t = t;
  trial.positions = positions;
  trial.unit = "mm";
  trial.source_file = "rec.trc";
  trial.source_columns = "marker=" + name;
  trial.metadata["marker"] = name;
  trial.metadata["rate_hz"] = 100.0;
  return trial;
}

TEST(Derive, ExactValuesOfTheThreeOperations) {
  const int n = 50;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 0.49);
  Eigen::MatrixXd a(n, 3), b(n, 3), c(n, 3);
  for (int i = 0; i < n; ++i) {
    // a on a circle of radius 30 about b, which moves along x; c fixed.
    const double phase = 2 * M_PI * t(i);
    b.row(i) << 100 * t(i), 5, -2;
    a.row(i) = b.row(i) + Eigen::RowVector3d(30 * std::cos(phase), 30 * std::sin(phase), 0);
    c.row(i) << 1, 2, 3;
  }
  const Trial ta = marker("a", t, a), tb = marker("b", t, b), tc = marker("c", t, c);
  const Trial dist = derive_trial(parse_derive("ap=distance(a,b)"), {&ta, &tb}, "rec_ap");
  ASSERT_EQ(dist.dims(), 1);
  EXPECT_EQ(dist.id, "rec_ap");
  EXPECT_EQ(dist.unit, "mm");
  EXPECT_EQ(dist.t, t);
  for (int i = 0; i < n; ++i) EXPECT_NEAR(dist.positions(i, 0), 30.0, 1e-12) << i;
  EXPECT_EQ(dist.source_columns, "ap=distance(a,b)");
  EXPECT_EQ(std::get<std::string>(dist.metadata.at("derived")), "ap=distance(a,b)");
  EXPECT_EQ(dist.metadata.count("marker"), 0u);
  EXPECT_EQ(std::get<double>(dist.metadata.at("rate_hz")), 100.0);
  EXPECT_NO_THROW(dist.validate());

  const Trial rel = derive_trial(parse_derive("r=relative(a,b)"), {&ta, &tb}, "rec_r");
  ASSERT_EQ(rel.dims(), 3);
  for (int i = 0; i < n; ++i) {
    EXPECT_NEAR(rel.positions(i, 0), 30 * std::cos(2 * M_PI * t(i)), 1e-12);
    EXPECT_NEAR(rel.positions(i, 1), 30 * std::sin(2 * M_PI * t(i)), 1e-12);
    EXPECT_EQ(rel.positions(i, 2), 0.0);
  }
  const Trial cen = derive_trial(parse_derive("m=centroid(a,b,c)"), {&ta, &tb, &tc}, "rec_m");
  ASSERT_EQ(cen.dims(), 3);
  for (int i = 0; i < n; ++i) {
    const Eigen::RowVector3d expected = (a.row(i) + b.row(i) + c.row(i)) / 3.0;
    EXPECT_NEAR((cen.positions.row(i) - expected).norm(), 0.0, 1e-12);
  }
}

TEST(Derive, GapsPropagateAndInvalidFlagsCombine) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.04);
  Eigen::MatrixXd a = Eigen::MatrixXd::Constant(5, 2, 1.0), b = Eigen::MatrixXd::Zero(5, 2);
  a(1, 1) = NAN;  // one coordinate of a
  b(3, 0) = NAN;  // one coordinate of b
  Trial ta = marker("a", t, a), tb = marker("b", t, b);
  ta.invalid = {0, 0, 1, 0, 0};
  tb.invalid = {1, 0, 0, 0, 0};
  for (const char* spec : {"d=distance(a,b)", "r=relative(a,b)", "c=centroid(a,b)"}) {
    const Trial out = derive_trial(parse_derive(spec), {&ta, &tb}, "rec_x");
    for (int i = 0; i < 5; ++i) {
      const bool gap = i == 1 || i == 3;
      for (Eigen::Index k = 0; k < out.dims(); ++k) EXPECT_EQ(std::isnan(out.positions(i, k)), gap) << spec << i;
    }
    EXPECT_EQ(out.invalid, (std::vector<std::uint8_t>{1, 0, 1, 0, 0})) << spec;
  }
  EXPECT_NEAR(derive_trial(parse_derive("d=distance(a,b)"), {&ta, &tb}, "x").positions(0, 0), std::sqrt(2.0), 1e-15);
  tb.invalid.clear();
  ta.invalid.clear();
  EXPECT_TRUE(derive_trial(parse_derive("d=distance(a,b)"), {&ta, &tb}, "x").invalid.empty());
}

TEST(Derive, MarkersMustShareTimesCoordinatesAndUnit) {
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(5, 0.0, 0.04);
  const Trial ta = marker("a", t, Eigen::MatrixXd::Zero(5, 3));
  Trial tb = marker("b", t.array() + 0.001, Eigen::MatrixXd::Zero(5, 3));
  const DeriveSpec spec = parse_derive("d=distance(a,b)");
  try {
    derive_trial(spec, {&ta, &tb}, "rec_d");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "rec.trc: derive d=distance(a,b): markers 'a' (trial 'rec_a') and 'b' (trial 'rec_b') have different "
                 "times (sample 0: 0 s and 0.001 s); markers of one recording must share their time base");
  }
  tb = marker("b", Eigen::VectorXd::LinSpaced(4, 0.0, 0.03), Eigen::MatrixXd::Zero(4, 3));
  try {
    derive_trial(spec, {&ta, &tb}, "rec_d");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("have 5 and 4 samples; markers of one"), std::string::npos) << e.what();
  }
  tb = marker("b", t, Eigen::MatrixXd::Zero(5, 2));
  EXPECT_THROW(derive_trial(spec, {&ta, &tb}, "rec_d"), InputError);
  tb = marker("b", t, Eigen::MatrixXd::Zero(5, 3));
  tb.unit = "m";
  try {
    derive_trial(spec, {&ta, &tb}, "rec_d");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("have the units mm and m"), std::string::npos) << e.what();
  }
}

Eigen::Matrix3d random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> normal;
  Eigen::Quaterniond q(normal(rng), normal(rng), normal(rng), normal(rng));
  return q.normalized().toRotationMatrix();
}

TEST(Derive, DistanceIsInvariantAndCentroidEquivariantUnderARigidMotion) {
  std::mt19937 rng(24);
  std::normal_distribution<double> normal(0.0, 50.0);
  const int n = 200;
  const Eigen::VectorXd t = Eigen::VectorXd::LinSpaced(n, 0.0, 1.99);
  for (int repeat = 0; repeat < 20; ++repeat) {
    Eigen::MatrixXd a(n, 3), b(n, 3), c(n, 3);
    for (int i = 0; i < n; ++i) {
      a.row(i) << normal(rng), normal(rng), normal(rng);
      b.row(i) << normal(rng), normal(rng), normal(rng);
      c.row(i) << normal(rng), normal(rng), normal(rng);
    }
    const Eigen::Matrix3d R = random_rotation(rng);
    const Eigen::RowVector3d shift(normal(rng) * 10, normal(rng) * 10, normal(rng) * 10);
    auto moved = [&](const Eigen::MatrixXd& p) -> Eigen::MatrixXd {
      return (p * R.transpose()).rowwise() + shift;
    };
    const Trial ta = marker("a", t, a), tb = marker("b", t, b), tc = marker("c", t, c);
    const Trial ma = marker("a", t, moved(a)), mb = marker("b", t, moved(b)), mc = marker("c", t, moved(c));
    const DeriveSpec dist = parse_derive("d=distance(a,b)"), cen = parse_derive("m=centroid(a,b,c)"),
                     rel = parse_derive("r=relative(a,b)");
    const Eigen::MatrixXd d0 = derive_trial(dist, {&ta, &tb}, "x").positions;
    const Eigen::MatrixXd d1 = derive_trial(dist, {&ma, &mb}, "x").positions;
    EXPECT_LT((d0 - d1).cwiseAbs().maxCoeff(), 1e-9 * d0.maxCoeff()) << repeat;
    const Eigen::MatrixXd c0 = derive_trial(cen, {&ta, &tb, &tc}, "x").positions;
    const Eigen::MatrixXd c1 = derive_trial(cen, {&ma, &mb, &mc}, "x").positions;
    EXPECT_LT((moved(c0) - c1).cwiseAbs().maxCoeff(), 1e-9) << repeat;
    // relative: rotated, not shifted.
    const Eigen::MatrixXd r0 = derive_trial(rel, {&ta, &tb}, "x").positions;
    const Eigen::MatrixXd r1 = derive_trial(rel, {&ma, &mb}, "x").positions;
    EXPECT_LT((r0 * R.transpose() - r1).cwiseAbs().maxCoeff(), 1e-9) << repeat;
  }
}

const char* kTrc =
    "PathFileType\t4\t(X/Y/Z)\trec.trc\n"
    "DataRate\tCameraRate\tNumFrames\tNumMarkers\tUnits\tOrigDataRate\tOrigDataStartFrame\tOrigNumFrames\n"
    "50.00\t50.00\t3\t3\tmm\t50.00\t1\t3\n"
    "Frame#\tTime\tindex\t\t\tthumb\t\t\twrist\t\t\n"
    "\t\tX1\tY1\tZ1\tX2\tY2\tZ2\tX3\tY3\tZ3\n"
    "\n"
    "1\t0.000\t3\t4\t0\t0\t0\t0\t1\t1\t1\n"
    "2\t0.020\t6\t8\t0\t0\t0\t0\t1\t1\t1\n"
    "3\t0.040\t0\t0\t0\t0\t0\t0\t1\t1\t1\n";

TEST(DeriveRead, TrcMarkersKeptBesideTheDerivedTrial) {
  TempDir dir;
  const auto path = dir.write("rec.trc", kTrc);
  ReadOptions o;
  o.derive = {parse_derive("aperture=distance(index,thumb)"), parse_derive("hand=centroid(index,thumb,wrist)")};
  ReadResult r = read_input(path, o);
  ASSERT_TRUE(r.failures.empty());
  ASSERT_EQ(r.trials.size(), 5u);
  EXPECT_EQ(r.trials[3].id, "rec_aperture");
  EXPECT_EQ(r.trials[4].id, "rec_hand");
  EXPECT_EQ(r.trials[3].positions(0, 0), 5.0);
  EXPECT_EQ(r.trials[3].positions(1, 0), 10.0);
  EXPECT_EQ(r.trials[3].positions(2, 0), 0.0);
  EXPECT_DOUBLE_EQ(r.trials[4].positions(1, 0), 7.0 / 3);
  o.derive_only = true;
  r = read_input(path, o);
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].id, "rec_aperture");
  // With a marker choice, the markers derived from are read and dropped unless chosen.
  o.derive_only = false;
  o.markers = {"wrist"};
  r = read_input(path, o);
  ASSERT_EQ(r.trials.size(), 3u);
  EXPECT_EQ(r.trials[0].id, "rec_wrist");
  EXPECT_EQ(r.trials[1].id, "rec_aperture");
}

TEST(DeriveRead, C3dMarkersWithGaps) {
  TempDir dir;
  test::C3dSpec spec;
  spec.float_storage = true;
  spec.labels = {"LASI", "RASI", "SACR"};
  Eigen::MatrixXd l(4, 3), r(4, 3), s(4, 3);
  l << 0, 0, 0, 1, 0, 0, 2, 0, 0, 3, 0, 0;
  r = l.rowwise() + Eigen::RowVector3d(0, 200, 0);
  s = l.rowwise() + Eigen::RowVector3d(-100, 100, 0);
  r.row(2).setConstant(NAN);  // RASI missing in frame 3
  spec.coordinates = {l, r, s};
  std::ofstream(dir / "walk.c3d", std::ios::binary) << test::make_c3d(spec);
  ReadOptions o;
  o.derive = {parse_derive("pelvis=centroid(LASI,RASI,SACR)"), parse_derive("width=distance(LASI,RASI)")};
  o.derive_only = true;
  const ReadResult result = read_input(dir / "walk.c3d", o);
  ASSERT_EQ(result.trials.size(), 2u);
  const Trial& pelvis = result.trials[0];
  EXPECT_EQ(pelvis.id, "walk_pelvis");
  EXPECT_EQ(pelvis.unit, "mm");
  EXPECT_NEAR(pelvis.positions(1, 0), 1 - 100.0 / 3, 1e-4);
  EXPECT_NEAR(pelvis.positions(1, 1), 100.0, 1e-4);
  EXPECT_TRUE(std::isnan(pelvis.positions(2, 0)));
  EXPECT_EQ(pelvis.gap_samples(), 1);
  EXPECT_EQ(result.trials[1].id, "walk_width");
  EXPECT_NEAR(result.trials[1].positions(3, 0), 200.0, 1e-4);
}

std::string read_error(const std::filesystem::path& path, const ReadOptions& o) {
  try {
    read_input(path, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

TEST(DeriveRead, UnknownMarkerAndNameClashesAreNamed) {
  TempDir dir;
  const auto path = dir.write("rec.trc", kTrc);
  ReadOptions o;
  o.derive = {parse_derive("aperture=distance(index,thumbtip)")};
  EXPECT_EQ(read_error(path, o), path.string() +
                                     ": recording 'subject/rec': derive aperture=distance(index,thumbtip): no marker "
                                     "'thumbtip'; markers are: index, thumb, wrist");
  o.derive = {parse_derive("wrist=distance(index,thumb)")};
  EXPECT_EQ(read_error(path, o), path.string() +
                                     ": recording 'subject/rec': derive wrist=distance(index,thumb): has a marker named "
                                     "'wrist'; give the derived signal another name");
  o.markers = {"wrist"};
  o.derive = {parse_derive("aperture=distance(index,thumbtip)")};
  EXPECT_EQ(read_error(path, o), path.string() + ": no marker 'thumbtip'; markers are: index, thumb, wrist");
  const auto csv = dir.write("plain.csv", "t,x,y\n0,1,2\n0.01,1,2\n");
  o.markers.clear();
  EXPECT_EQ(read_error(csv, o), csv.string() +
                                    ": derive aperture=distance(index,thumbtip): no trial has markers (TRC/C3D markers, "
                                    "or CSV marker columns --columns NAME.x=COLUMN,...)");
}

TEST(DeriveRead, CsvMarkerColumnGroups) {
  TempDir dir;
  const auto path = dir.write("grasp.tsv",
                              "subj\ttrialN\ttime\tix\tiy\ttx\tty\toccluded\n"
                              "s1\t0\t0\t3\t4\t0\t0\t0\n"
                              "s1\t0\t10\t6\t8\t0\t0\t1\n"
                              "s1\t0\t20\t\t8\t0\t0\t0\n"
                              "s1\t1\t0\t1\t0\t0\t0\t0\n"
                              "s1\t1\t10\t2\t0\t0\t0\t0\n");
  ReadOptions o;
  o.columns = parse_column_map("t=time,subject=subj,trial=trialN,index.x=ix,index.y=iy,thumb.x=tx,thumb.y=ty");
  o.time_unit = "ms";
  o.unit = "mm";
  o.invalid_when = {parse_validity("occluded=1")};
  o.validate();
  ReadResult r = read_input(path, o);
  ASSERT_TRUE(r.failures.empty());
  ASSERT_EQ(r.trials.size(), 4u);
  EXPECT_EQ(r.trials[0].id, "0_index");
  EXPECT_EQ(r.trials[1].id, "0_thumb");
  EXPECT_EQ(r.trials[2].id, "1_index");
  EXPECT_EQ(r.trials[0].source_columns, "t=time,x=ix,y=iy,trial=trialN,subject=subj,invalid=occluded==1,marker=index");
  EXPECT_EQ(std::get<std::string>(r.trials[1].metadata.at("marker")), "thumb");
  EXPECT_EQ(r.trials[1].dims(), 2);
  EXPECT_EQ(r.trials[1].positions(1, 0), 0.0);
  o.derive = {parse_derive("aperture=distance(index,thumb)")};
  o.derive_only = true;
  r = read_input(path, o);
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].id, "0_aperture");
  EXPECT_EQ(r.trials[0].subject, "s1");
  EXPECT_EQ(r.trials[0].positions(0, 0), 5.0);
  EXPECT_EQ(r.trials[0].positions(1, 0), 10.0);
  EXPECT_TRUE(std::isnan(r.trials[0].positions(2, 0)));
  EXPECT_EQ(r.trials[0].invalid, (std::vector<std::uint8_t>{0, 1, 0}));
  EXPECT_EQ(r.trials[1].id, "1_aperture");
  EXPECT_EQ(r.trials[1].positions(1, 0), 2.0);
  o.markers = {"thumb"};
  o.derive.clear();
  o.derive_only = false;
  r = read_input(path, o);
  ASSERT_EQ(r.trials.size(), 2u);
  EXPECT_EQ(r.trials[0].id, "0_thumb");
}

TEST(DeriveRead, MarkerColumnRolesAreChecked) {
  auto error = [](const std::string& map) {
    ReadOptions o;
    o.columns = parse_column_map(map);
    try {
      o.validate();
    } catch (const OptionError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error("t=time,index.x=a,x=b"),
            "columns: x, y, z and marker columns (index.x, ...) are both mapped; give one or the other");
  EXPECT_EQ(error("t=time,index.y=a"), "columns: marker 'index' has no index.x column");
  EXPECT_EQ(error("t=time,index.x=a,index.z=b"), "columns: index.z is mapped but index.y is not");
  EXPECT_EQ(error("t=time,index.w=a"),
            "columns: unknown role 'index.w'; roles are t, x, y, z, trial, subject, or MARKER.x, MARKER.y, MARKER.z for "
            "marker columns");
  EXPECT_EQ(error("t=time,index.x=a,thumb.x=b"), "no error");
}

}  // namespace
}  // namespace motionkit
