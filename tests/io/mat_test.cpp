#include "motionkit/io/mat.hpp"

#include <H5Epublic.h>
#include <gtest/gtest.h>
#include <matio.h>

#include <cmath>

#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

matvar_t* matrix_var(const char* name, const Eigen::MatrixXd& m) {
  size_t dims[2] = {static_cast<size_t>(m.rows()), static_cast<size_t>(m.cols())};
  return Mat_VarCreate(name, MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, const_cast<double*>(m.data()), 0);
}

void write_mat(const std::filesystem::path& path, const std::vector<matvar_t*>& vars, mat_ft version = MAT_FT_MAT5) {
  mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, version);
  ASSERT_NE(mat, nullptr);
  for (matvar_t* v : vars) {
    Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
    Mat_VarFree(v);
  }
  Mat_Close(mat);
}

// LASA layout: demos{i}.pos (2 × N), demos{i}.t (1 × N), demos{i}.dt.
matvar_t* lasa_demos(const std::vector<Eigen::MatrixXd>& positions, const std::vector<Eigen::RowVectorXd>& times) {
  size_t dims[2] = {1, positions.size()};
  matvar_t* cell = Mat_VarCreate("demos", MAT_C_CELL, MAT_T_CELL, 2, dims, nullptr, 0);
  const char* fields[] = {"pos", "t", "dt"};
  for (size_t i = 0; i < positions.size(); ++i) {
    size_t one[2] = {1, 1};
    matvar_t* demo = Mat_VarCreateStruct(nullptr, 2, one, fields, 3);
    Mat_VarSetStructFieldByName(demo, "pos", 0, matrix_var("pos", positions[i]));
    Mat_VarSetStructFieldByName(demo, "t", 0, matrix_var("t", times[i]));
    Mat_VarSetStructFieldByName(demo, "dt", 0, matrix_var("dt", Eigen::MatrixXd::Constant(1, 1, 0.01)));
    Mat_VarSetCell(cell, static_cast<int>(i), demo);
  }
  return cell;
}

TEST(Mat, NumericMatrixSamplesInRowsOrColumns) {
  TempDir dir;
  Eigen::MatrixXd m(50, 3);  // t, x, y per row
  for (int i = 0; i < 50; ++i) m.row(i) << 0.01 * i, std::sin(0.1 * i), std::cos(0.1 * i);
  for (auto version : {MAT_FT_MAT5, MAT_FT_MAT73}) {
    const auto path = dir / (version == MAT_FT_MAT5 ? "rows5.mat" : "rows73.mat");
    write_mat(path, {matrix_var("data", m)}, version);
    ReadResult r = read_mat(path, {});
    ASSERT_EQ(r.trials.size(), 1u) << path;
    EXPECT_EQ(r.trials[0].id, path.stem().string());
    EXPECT_EQ(r.trials[0].dims(), 2);
    EXPECT_EQ((r.trials[0].positions - m.rightCols(2)).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_EQ((r.trials[0].t - m.col(0)).cwiseAbs().maxCoeff(), 0.0);
  }
  const auto cols = dir / "cols.mat";
  write_mat(cols, {matrix_var("data", m.transpose())});
  ReadResult r = read_mat(cols, {});
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ((r.trials[0].positions - m.rightCols(2)).cwiseAbs().maxCoeff(), 0.0) << "3 × 50 read as samples in columns";
}

TEST(Mat, RateInsteadOfTimeColumn) {
  TempDir dir;
  const auto path = dir / "xyz.mat";
  write_mat(path, {matrix_var("xyz", Eigen::MatrixXd::Random(20, 3))});
  ReadOptions o;
  o.rate_hz = 50;
  o.mat_orientation = "rows";
  ReadResult r = read_mat(path, o);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].dims(), 3);
  EXPECT_DOUBLE_EQ(r.trials[0].t(19), 19.0 / 50.0);
}

TEST(Mat, LasaDemosOneTrialEach) {
  TempDir dir;
  std::vector<Eigen::MatrixXd> pos;
  std::vector<Eigen::RowVectorXd> t;
  for (int d = 0; d < 3; ++d) {
    pos.push_back(Eigen::MatrixXd::Random(2, 30 + d));
    t.push_back(Eigen::RowVectorXd::LinSpaced(30 + d, 0.0, 0.01 * (29 + d)));
  }
  const auto path = dir / "Angle.mat";
  write_mat(path, {lasa_demos(pos, t), matrix_var("dt", Eigen::MatrixXd::Constant(1, 1, 0.01))});
  ReadOptions o;
  o.unit = "mm";
  ReadResult r = read_mat(path, o);
  ASSERT_TRUE(r.failures.empty()) << r.failures.front().message;
  ASSERT_EQ(r.trials.size(), 3u);
  for (int d = 0; d < 3; ++d) {
    EXPECT_EQ(r.trials[d].id, "Angle_demo" + std::to_string(d + 1));
    EXPECT_EQ(r.trials[d].unit, "mm");
    EXPECT_EQ(r.trials[d].samples(), 30 + d);
    EXPECT_EQ((r.trials[d].positions - pos[d].transpose()).cwiseAbs().maxCoeff(), 0.0);
  }
}

TEST(Mat, ErrorsNameFileAndChoice) {
  TempDir dir;
  const auto two = dir / "two.mat";
  write_mat(two, {matrix_var("a", Eigen::MatrixXd::Random(5, 2)), matrix_var("b", Eigen::MatrixXd::Random(5, 2))});
  try {
    read_mat(two, {});
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("two.mat: 2 numeric matrices; choose one with --mat-variable"), std::string::npos)
        << e.what();
  }
  ReadOptions o;
  o.mat_variable = "c";
  EXPECT_THROW(read_mat(two, o), InputError);
  const auto wide = dir / "wide.mat";
  write_mat(wide, {matrix_var("w", Eigen::MatrixXd::Random(10, 7))});
  EXPECT_THROW(read_mat(wide, {}), InputError);
  EXPECT_THROW(read_mat(dir.write("junk.mat", "MATLAB 5.0 MAT-file, but then garbage"), {}), InputError);
}

herr_t host_hdf5_handler(hid_t, void*) { return 0; }
int host_hdf5_data = 0;

// matio's log function and HDF5's automatic error handler are process-wide: reading a .mat
// file, good or broken, leaves the host's HDF5 handler in place and matio silent (its state
// at start; matio cannot report a host's log function, so none is kept).
TEST(Mat, ReadingLeavesTheHostsLoggingAlone) {
  TempDir dir;
  H5E_auto2_t before = nullptr;
  void* before_data = nullptr;
  H5Eget_auto2(H5E_DEFAULT, &before, &before_data);
  H5Eset_auto2(H5E_DEFAULT, host_hdf5_handler, &host_hdf5_data);
  const auto good = dir / "good.mat";
  write_mat(good, {matrix_var("a", Eigen::MatrixXd::Random(5, 3))});
  const auto v73 = dir / "good73.mat";
  write_mat(v73, {matrix_var("a", Eigen::MatrixXd::Random(5, 3))}, MAT_FT_MAT73);
  for (const auto& path : {good, v73, dir.write("junk.mat", "MATLAB 5.0 MAT-file, but then garbage")}) {
    try {
      read_mat(path, {});
    } catch (const InputError&) {
    }
    H5E_auto2_t handler = nullptr;
    void* data = nullptr;
    H5Eget_auto2(H5E_DEFAULT, &handler, &data);
    EXPECT_EQ(handler, &host_hdf5_handler) << path;
    EXPECT_EQ(data, &host_hdf5_data) << path;
    testing::internal::CaptureStderr();
    testing::internal::CaptureStdout();
    Mat_Critical("from the host");
    EXPECT_EQ(testing::internal::GetCapturedStdout() + testing::internal::GetCapturedStderr(), "") << path;
  }
  H5Eset_auto2(H5E_DEFAULT, before, before_data);
}

}  // namespace
}  // namespace motionkit
