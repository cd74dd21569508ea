#include "motionkit/io/mat.hpp"

#include <hdf5.h>
#include <gtest/gtest.h>
#include <matio.h>

#include <zlib.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <tuple>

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

std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void put_u32(std::string& bytes, size_t offset, uint32_t value) { std::memcpy(bytes.data() + offset, &value, 4); }
uint32_t get_u32(const std::string& bytes, size_t offset) {
  uint32_t v;
  std::memcpy(&v, bytes.data() + offset, 4);
  return v;
}

// The message of the InputError that reading `path` throws, or of its first failed trial; ""
// when it reads.
std::string mat_error(const std::filesystem::path& path, const ReadOptions& options = {}) {
  try {
    ReadResult r = read_mat(path, options);
    return r.failures.empty() ? std::string() : r.failures.front().message;
  } catch (const InputError& e) {
    return e.what();
  }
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
  // Compressed v5 as MATLAB's -v7 writes it, and v7.3 (HDF5): cells and structs reach the
  // reader through matio's pointer arrays either way.
  for (auto [name, version, compression] : {std::tuple{"Angle", MAT_FT_MAT5, MAT_COMPRESSION_NONE},
                                            std::tuple{"AngleZ", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB},
                                            std::tuple{"Angle73", MAT_FT_MAT73, MAT_COMPRESSION_NONE}}) {
    const auto path = dir / (std::string(name) + ".mat");
    mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, version);
    ASSERT_NE(mat, nullptr);
    for (matvar_t* v : {lasa_demos(pos, t), matrix_var("dt", Eigen::MatrixXd::Constant(1, 1, 0.01))}) {
      Mat_VarWrite(mat, v, compression);
      Mat_VarFree(v);
    }
    Mat_Close(mat);
    ReadOptions o;
    o.unit = "mm";
    ReadResult r = read_mat(path, o);
    ASSERT_TRUE(r.failures.empty()) << name << ": " << r.failures.front().message;
    ASSERT_EQ(r.trials.size(), 3u) << name;
    for (int d = 0; d < 3; ++d) {
      EXPECT_EQ(r.trials[d].id, std::string(name) + "_demo" + std::to_string(d + 1));
      EXPECT_EQ(r.trials[d].unit, "mm");
      EXPECT_EQ(r.trials[d].samples(), 30 + d);
      EXPECT_EQ((r.trials[d].positions - pos[d].transpose()).cwiseAbs().maxCoeff(), 0.0) << name;
    }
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
  for (auto version : {MAT_FT_MAT5, MAT_FT_MAT73}) {
    const auto empty = dir / (version == MAT_FT_MAT5 ? "empty5.mat" : "empty73.mat");
    write_mat(empty, {}, version);
    EXPECT_NE(mat_error(empty).find(empty.filename().string() + ": holds no variable that matio can read"), std::string::npos)
        << mat_error(empty);
  }
}

// Samples in rows at 100 Hz: every column of a random matrix is a coordinate.
ReadOptions by_rate() {
  ReadOptions o;
  o.rate_hz = 100;
  o.mat_orientation = "rows";
  return o;
}

// Uncompressed MAT 5, one variable: the 128-byte header, the matrix tag (8 bytes), array flags
// (16), then the dimensions' tag and the rows at byte 160, the columns at 164.
constexpr size_t kRows = 160;

TEST(MatHostile, DimensionsBeyondTheDataAreAnError) {
  TempDir dir;
  Eigen::MatrixXd m = Eigen::MatrixXd::Random(50, 3);
  const auto path = dir / "short.mat";
  write_mat(path, {matrix_var("data", m)});
  std::string bytes = file_bytes(path);
  ASSERT_EQ(get_u32(bytes, kRows), 50u);
  put_u32(bytes, kRows, 60);  // matio would read 30 values past the data
  EXPECT_NE(mat_error(dir.write("short.mat", bytes))
                .find("short.mat: variable 'data': declares 60 × 3 = 180 elements but its real part holds 150"),
            std::string::npos)
      << mat_error(path);
  put_u32(bytes, kRows, 40);  // and fewer elements than the data holds is inconsistent too
  EXPECT_NE(mat_error(dir.write("short.mat", bytes)).find("declares 40 × 3 = 120 elements but its real part holds 150"),
            std::string::npos);
  // The same matrix element, compressed as MATLAB's -v7 files store it.
  put_u32(bytes, kRows, 60);
  std::string element = bytes.substr(128);
  uLongf size = compressBound(static_cast<uLong>(element.size()));
  std::string packed(size, '\0');
  ASSERT_EQ(compress(reinterpret_cast<Bytef*>(packed.data()), &size, reinterpret_cast<const Bytef*>(element.data()),
                     static_cast<uLong>(element.size())),
            Z_OK);
  packed.resize(size);
  std::string compressed = bytes.substr(0, 128) + std::string(8, '\0') + packed;
  put_u32(compressed, 128, 15);
  put_u32(compressed, 132, static_cast<uint32_t>(packed.size()));
  EXPECT_NE(mat_error(dir.write("packed.mat", compressed))
                .find("packed.mat: variable 'data': declares 60 × 3 = 180 elements but its real part holds 150"),
            std::string::npos)
      << mat_error(dir / "packed.mat");
  put_u32(bytes, kRows, 50);
  element = bytes.substr(128);
  size = compressBound(static_cast<uLong>(element.size()));
  packed.assign(size, '\0');
  compress(reinterpret_cast<Bytef*>(packed.data()), &size, reinterpret_cast<const Bytef*>(element.data()), static_cast<uLong>(element.size()));
  packed.resize(size);
  compressed = bytes.substr(0, 128) + std::string(8, '\0') + packed;
  put_u32(compressed, 128, 15);
  put_u32(compressed, 132, static_cast<uint32_t>(packed.size()));
  ReadResult r = read_mat(dir.write("packed_ok.mat", compressed), by_rate());
  ASSERT_EQ(r.trials.size(), 1u) << "the hand-compressed element reads when it is consistent";
  EXPECT_EQ((r.trials[0].positions - m).cwiseAbs().maxCoeff(), 0.0);
}

TEST(MatHostile, TruncatedFilesAreAnErrorInEveryVersion) {
  TempDir dir;
  Eigen::MatrixXd m = Eigen::MatrixXd::Random(200, 3);
  struct Case {
    const char* name;
    mat_ft version;
    matio_compression compression;
    const char* message;
  };
  for (const Case& c : {Case{"v5.mat", MAT_FT_MAT5, MAT_COMPRESSION_NONE, "v5.mat: truncated: variable 1 (at byte 128) declares"},
                        Case{"v5z.mat", MAT_FT_MAT5, MAT_COMPRESSION_ZLIB, "v5z.mat: truncated"},
                        Case{"v4.mat", MAT_FT_MAT4, MAT_COMPRESSION_NONE, "v4.mat: truncated: variable 1 (at byte 0) declares 200 × 3"},
                        Case{"v73.mat", MAT_FT_MAT73, MAT_COMPRESSION_NONE, "v73.mat: HDF5: File has been truncated (opening the file)"}}) {
    const auto path = dir / c.name;
    mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, c.version);
    ASSERT_NE(mat, nullptr) << c.name;
    matvar_t* v = matrix_var("data", m);
    Mat_VarWrite(mat, v, c.compression);
    Mat_VarFree(v);
    Mat_Close(mat);
    const std::string bytes = file_bytes(path);
    ASSERT_EQ(read_mat(path, by_rate()).trials.size(), 1u) << c.name;
    for (size_t cut : {bytes.size() - 1, bytes.size() - 100, bytes.size() / 2}) {
      const std::string message = mat_error(dir.write(c.name, bytes.substr(0, cut)));
      EXPECT_NE(message.find(c.message), std::string::npos) << c.name << " cut at " << cut << ": " << message;
    }
  }
}

// A MAT 7.3 file (matio's, holding `data`: 50 × 3) with the dataset `name` added through
// HDF5: `dims` float64 elements, `chunk` rows per chunk (0: contiguous), of which the first
// `written_rows` rows are written.
std::filesystem::path mat73_with_dataset(const TempDir& dir, const char* file, const char* name, hsize_t rows,
                                         hsize_t cols, hsize_t chunk, hsize_t written_rows, bool external = false) {
  const auto path = dir / file;
  write_mat(path, {matrix_var("data", Eigen::MatrixXd::Random(50, 3))}, MAT_FT_MAT73);
  const hid_t f = H5Fopen(path.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(f, 0);
  const hsize_t dims[2] = {rows, cols};
  const hid_t space = H5Screate_simple(2, dims, nullptr);
  const hid_t create = H5Pcreate(H5P_DATASET_CREATE);
  if (chunk) {
    const hsize_t chunks[2] = {chunk, cols};
    H5Pset_chunk(create, 2, chunks);
  }
  if (external) H5Pset_external(create, "elsewhere.bin", 0, rows * cols * 8);
  const hid_t set = H5Dcreate2(f, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, create, H5P_DEFAULT);
  EXPECT_GE(set, 0);
  const hid_t text = H5Tcopy(H5T_C_S1);
  H5Tset_size(text, 6);
  const hid_t scalar = H5Screate(H5S_SCALAR);
  const hid_t attribute = H5Acreate2(set, "MATLAB_class", text, scalar, H5P_DEFAULT, H5P_DEFAULT);
  H5Awrite(attribute, text, "double");
  H5Aclose(attribute);
  H5Sclose(scalar);
  H5Tclose(text);
  if (written_rows) {
    const hsize_t start[2] = {0, 0};
    const hsize_t count[2] = {written_rows, cols};
    H5Sselect_hyperslab(space, H5S_SELECT_SET, start, nullptr, count, nullptr);
    const hid_t memory = H5Screate_simple(2, count, nullptr);
    std::vector<double> values(written_rows * cols, 1.0);
    EXPECT_GE(H5Dwrite(set, H5T_NATIVE_DOUBLE, memory, space, H5P_DEFAULT, values.data()), 0);
    H5Sclose(memory);
  }
  H5Dclose(set);
  H5Pclose(create);
  H5Sclose(space);
  H5Fclose(f);
  return path;
}

// matio allocates a v7.3 variable from its dataspace (the fuzzer's 2 GB and 32 GB mallocs,
// fuzz/regressions/mat/matio_*.mat) and HDF5 reads unwritten storage as fill values: the
// datasets' declared sizes are checked against what they store before matio opens the file.
TEST(MatHostile, Mat73DatasetsMustStoreWhatTheyDeclare) {
  TempDir dir;
  EXPECT_NE(mat_error(mat73_with_dataset(dir, "huge.mat", "huge", hsize_t{1} << 26, 4, 0, 0))
                .find("huge.mat: /huge: declares 67108864 × 4 elements of 8 bytes (2147483648 bytes) but stores 0 bytes; "
                      "its data would be made up"),
            std::string::npos)
      << mat_error(dir / "huge.mat");
  EXPECT_NE(mat_error(mat73_with_dataset(dir, "holes.mat", "holes", 100, 3, 10, 20))
                .find("holes.mat: /holes: declares 100 × 3 elements of 8 bytes in 10 chunks but stores 2; "
                      "its data would be made up"),
            std::string::npos)
      << mat_error(dir / "holes.mat");
  EXPECT_NE(mat_error(mat73_with_dataset(dir, "external.mat", "outside", 10, 3, 0, 0, true))
                .find("external.mat: /outside: raw data in external files; never read"),
            std::string::npos)
      << mat_error(dir / "external.mat");
  // Fully written, contiguous or chunked, the file reads (the added variable is chosen by name).
  for (hsize_t chunk : {hsize_t{0}, hsize_t{10}}) {
    const auto path = mat73_with_dataset(dir, "full.mat", "full", 100, 3, chunk, 100);
    ReadOptions options = by_rate();
    options.mat_variable = "data";
    EXPECT_EQ(mat_error(path, options), "") << "chunk " << chunk;
  }
}

// Links other than hard ones (HDF5 would follow them where matio opens a variable by name, an
// external one into another file) and references nested beyond the v4/v5 limit are refused.
TEST(MatHostile, Mat73SoftAndExternalLinksAndDeepReferencesAreRefused) {
  TempDir dir;
  for (const bool external : {false, true}) {
    const auto path = dir / (external ? "external.mat" : "soft.mat");
    write_mat(path, {matrix_var("data", Eigen::MatrixXd::Random(5, 3))}, MAT_FT_MAT73);
    const hid_t f = H5Fopen(path.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
    ASSERT_GE(f, 0);
    if (external) H5Lcreate_external("other.h5", "/data", f, "alias", H5P_DEFAULT, H5P_DEFAULT);
    else H5Lcreate_soft("/data", f, "alias", H5P_DEFAULT, H5P_DEFAULT);
    H5Fclose(f);
    EXPECT_NE(mat_error(path).find(path.filename().string() +
                                   ": /alias: soft or external link; a MAT file's objects are linked by hard links only"),
              std::string::npos)
        << mat_error(path);
  }
  // r0 → r1 → … → r69 → doubles, each a dataset of one object reference.
  const auto path = dir / "deep.mat";
  write_mat(path, {matrix_var("data", Eigen::MatrixXd::Random(5, 3))}, MAT_FT_MAT73);
  const hid_t f = H5Fopen(path.string().c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(f, 0);
  const hsize_t one = 1;
  const hid_t space = H5Screate_simple(1, &one, nullptr);
  const double value = 1.0;
  hid_t last = H5Dcreate2(f, "leaf", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  H5Dwrite(last, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &value);
  std::string target = "leaf";
  for (int i = 69; i >= 0; --i) {
    hobj_ref_t ref;
    ASSERT_GE(H5Rcreate(&ref, f, target.c_str(), H5R_OBJECT, -1), 0);
    target = "r" + std::to_string(i);
    const hid_t set = H5Dcreate2(f, target.c_str(), H5T_STD_REF_OBJ, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dwrite(set, H5T_STD_REF_OBJ, H5S_ALL, H5S_ALL, H5P_DEFAULT, &ref);
    H5Dclose(set);
  }
  H5Dclose(last);
  H5Sclose(space);
  H5Fclose(f);
  EXPECT_NE(mat_error(path).find("object references nested deeper than 64"), std::string::npos) << mat_error(path);
}

TEST(Mat, Mat73DeflatedVariablesRead) {
  TempDir dir;
  const auto path = dir / "zeros.mat";
  // 20,000 × 3 zeros deflate about 500-fold, within deflate's 1032-fold bound.
  mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, MAT_FT_MAT73);
  ASSERT_NE(mat, nullptr);
  const Eigen::MatrixXd zeros = Eigen::MatrixXd::Zero(20000, 3);
  matvar_t* v = matrix_var("data", zeros);
  ASSERT_EQ(Mat_VarWrite(mat, v, MAT_COMPRESSION_ZLIB), 0);
  Mat_VarFree(v);
  Mat_Close(mat);
  EXPECT_LT(std::filesystem::file_size(path), 20000u * 3 * 8 / 10) << "matio deflated it";
  ReadResult r = read_mat(path, by_rate());
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].positions.cwiseAbs().maxCoeff(), 0.0);
}

// matio tries every file without a v5/v7.3 header as v4 and allocates the name length its
// first header declares; the reader checks the header against the file first.
TEST(MatHostile, V4HeaderSizesAreCheckedBeforeMatioAllocates) {
  TempDir dir;
  const auto path = dir / "v4.mat";
  mat_t* mat = Mat_CreateVer(path.string().c_str(), nullptr, MAT_FT_MAT4);
  ASSERT_NE(mat, nullptr);
  matvar_t* v = matrix_var("data", Eigen::MatrixXd::Random(20, 3));
  Mat_VarWrite(mat, v, MAT_COMPRESSION_NONE);
  Mat_VarFree(v);
  Mat_Close(mat);
  std::string bytes = file_bytes(path);
  ASSERT_EQ(get_u32(bytes, 16), 5u);  // name length of "data" with its NUL
  put_u32(bytes, 16, 0x7B000005);
  EXPECT_NE(mat_error(dir.write("v4.mat", bytes))
                .find("v4.mat: truncated: variable 1 (at byte 0)'s name of 2063597573 bytes runs past the end of the file"),
            std::string::npos);
  put_u32(bytes, 16, 5);
  put_u32(bytes, 4, 0x10000000);  // rows
  EXPECT_NE(mat_error(dir.write("v4.mat", bytes)).find("v4.mat: truncated: variable 1 (at byte 0) declares 268435456 × 3"),
            std::string::npos);
  put_u32(bytes, 4, 0xFFFFFFFF);  // rows −1 as matio reads them (int32), with 0 columns
  put_u32(bytes, 8, 0);
  EXPECT_NE(mat_error(dir.write("v4.mat", bytes)).find("v4.mat: variable 1 (at byte 0): -1 × 0 with a name of 5 bytes: sizes must not be negative"),
            std::string::npos);
  EXPECT_NE(mat_error(dir.write("short.mat", "t,x\n0,1\n")).find("short.mat: not a MATLAB file: no v5 or v7.3 header, and shorter"),
            std::string::npos);
  EXPECT_NE(mat_error(dir.write("text.mat", "t,x\n0,1\n0.01,2\n0.02,3\n"))
                .find("text.mat: not a MATLAB file: no v5 or v7.3 header, and its first word is not a v4 matrix type"),
            std::string::npos);
}

// A LASA file with one demonstration whose fields are given.
std::filesystem::path lasa_with(const TempDir& dir, const char* name, matvar_t* pos, matvar_t* t, size_t structs = 1) {
  size_t one[2] = {1, 1};
  matvar_t* cell = Mat_VarCreate("demos", MAT_C_CELL, MAT_T_CELL, 2, one, nullptr, 0);
  const char* both[] = {"pos", "t"};
  const char* only_t[] = {"t"};
  size_t dims[2] = {1, structs};
  matvar_t* demo = Mat_VarCreateStruct(nullptr, 2, dims, pos ? both : only_t, pos ? 2 : 1);
  for (size_t i = 0; i < structs; ++i) {
    if (pos) Mat_VarSetStructFieldByName(demo, "pos", i, i == 0 ? pos : Mat_VarDuplicate(pos, 1));
    Mat_VarSetStructFieldByName(demo, "t", i, i == 0 ? t : Mat_VarDuplicate(t, 1));
  }
  Mat_VarSetCell(cell, 0, demo);
  const auto path = dir / name;
  write_mat(path, {cell});
  return path;
}

TEST(MatHostile, StructFieldsOfAnotherKindFailTheirTrial) {
  TempDir dir;
  const Eigen::MatrixXd pos = Eigen::MatrixXd::Random(2, 10);
  const Eigen::RowVectorXd t = Eigen::RowVectorXd::LinSpaced(10, 0.0, 0.9);
  size_t one[2] = {1, 1};
  matvar_t* inner_cell = Mat_VarCreate("pos", MAT_C_CELL, MAT_T_CELL, 2, one, nullptr, 0);
  Mat_VarSetCell(inner_cell, 0, matrix_var("x", pos));
  EXPECT_NE(mat_error(lasa_with(dir, "cell.mat", inner_cell, matrix_var("t", t)))
                .find("cell.mat: demos{1}.pos: is a cell array; expected a numeric matrix"),
            std::string::npos);
  const char* text = "abc";
  size_t three[2] = {1, 3};
  EXPECT_NE(mat_error(lasa_with(dir, "char.mat", Mat_VarCreate("pos", MAT_C_CHAR, MAT_T_UINT8, 2, three, const_cast<char*>(text), 0),
                                matrix_var("t", t)))
                .find("demos{1}.pos: is a character array; expected a numeric matrix"),
            std::string::npos);
  const char* inner[] = {"x"};
  matvar_t* inner_struct = Mat_VarCreateStruct("pos", 2, one, inner, 1);
  Mat_VarSetStructFieldByName(inner_struct, "x", 0, matrix_var("x", pos));
  EXPECT_NE(mat_error(lasa_with(dir, "struct.mat", inner_struct, matrix_var("t", t))).find("demos{1}.pos: is a struct; expected"),
            std::string::npos);
  EXPECT_NE(mat_error(lasa_with(dir, "nopos.mat", nullptr, matrix_var("t", t))).find("demos{1}: has no field 'pos'"),
            std::string::npos);
  EXPECT_NE(mat_error(lasa_with(dir, "array.mat", matrix_var("pos", pos), matrix_var("t", t), 2))
                .find("demos{1}: is a 1 × 2 struct array; expected one struct"),
            std::string::npos);
  // The field's element in the file is not a matrix (its tag's type byte changed).
  const auto good = lasa_with(dir, "good.mat", matrix_var("pos", pos), matrix_var("t", t));
  ASSERT_EQ(read_mat(good, {}).trials.size(), 1u);
  std::string bytes = file_bytes(good);
  const size_t names = bytes.find(std::string("pos\0t\0", 6));
  ASSERT_NE(names, std::string::npos);
  const size_t field = names + 8;  // two 4-byte names: the pos field's tag follows
  ASSERT_EQ(get_u32(bytes, field), 14u);
  put_u32(bytes, field, 9);
  EXPECT_NE(mat_error(dir.write("badtag.mat", bytes))
                .find("badtag.mat: variable 'demos'{1}.pos: element of type 9; expected a matrix (14)"),
            std::string::npos)
      << mat_error(dir / "badtag.mat");
}

TEST(MatHostile, VariablesOfAnotherKindNameTheRule) {
  TempDir dir;
  ReadOptions o;
  o.mat_variable = "v";
  Eigen::MatrixXd re = Eigen::MatrixXd::Random(10, 3), im = Eigen::MatrixXd::Random(10, 3);
  mat_complex_split_t split{re.data(), im.data()};
  size_t dims[2] = {10, 3};
  write_mat(dir / "complex.mat", {Mat_VarCreate("v", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, dims, &split, MAT_F_COMPLEX)});
  EXPECT_NE(mat_error(dir / "complex.mat", o).find("complex.mat: v: is complex; expected real numbers"), std::string::npos);
  std::vector<double> cube(2 * 3 * 4, 1.0);
  size_t dims3[3] = {2, 3, 4};
  write_mat(dir / "cube.mat", {Mat_VarCreate("v", MAT_C_DOUBLE, MAT_T_DOUBLE, 3, dims3, cube.data(), 0)});
  EXPECT_NE(mat_error(dir / "cube.mat", o).find("cube.mat: v: has 3 dimensions; expected a 2-D matrix"), std::string::npos);
  mat_uint32_t ir[2] = {0, 1}, jc[4] = {0, 1, 2, 2};
  double values[2] = {1, 2};
  mat_sparse_t sparse{};
  sparse.nzmax = 2;
  sparse.ir = ir;
  sparse.nir = 2;
  sparse.jc = jc;
  sparse.njc = 4;
  sparse.ndata = 2;
  sparse.data = values;
  write_mat(dir / "sparse.mat", {Mat_VarCreate("v", MAT_C_SPARSE, MAT_T_DOUBLE, 2, dims, &sparse, 0)});
  EXPECT_NE(mat_error(dir / "sparse.mat", o).find("sparse.mat: v: is a sparse matrix; expected a numeric matrix"), std::string::npos);
  size_t empty[2] = {0, 3};
  write_mat(dir / "empty.mat", {Mat_VarCreate("v", MAT_C_DOUBLE, MAT_T_DOUBLE, 2, empty, nullptr, 0)});
  EXPECT_NE(mat_error(dir / "empty.mat", o).find("empty.mat: v: is empty (0 × 3); expected samples"), std::string::npos)
      << mat_error(dir / "empty.mat", o);
  std::vector<int16_t> counts(30);
  for (size_t i = 0; i < counts.size(); ++i) counts[i] = static_cast<int16_t>(i);
  write_mat(dir / "int16.mat", {Mat_VarCreate("v", MAT_C_INT16, MAT_T_INT16, 2, dims, counts.data(), 0)});
  ReadResult r = read_mat(dir / "int16.mat", o);
  ASSERT_EQ(r.trials.size(), 1u);
  EXPECT_EQ(r.trials[0].positions(9, 1), 29.0);  // column-major: element (9, 2) of v is 29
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
