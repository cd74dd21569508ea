// The Table ⇄ HDF5 compound dataset codec on its own (src/io/compound_table.hpp), in a bare
// HDF5 file: no results file layout around it.
#include "io/compound_table.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <limits>

#include "io/hdf5_handle.hpp"
#include "motionkit/core/error.hpp"
#include "support/test_support.hpp"

namespace motionkit::detail {
namespace {

using test::TempDir;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

class CompoundTable : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = Hdf5Handle(H5Fcreate((dir_ / "t.h5").string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(file_.valid());
  }
  hid_t file() const { return file_.get(); }

  // The member names and HDF5 classes of the dataset `link`, as stored.
  std::vector<std::pair<std::string, H5T_class_t>> members(const std::string& link) const {
    Hdf5Handle set(H5Dopen2(file(), link.c_str(), H5P_DEFAULT), H5Dclose);
    Hdf5Handle type(H5Dget_type(set.get()), H5Tclose);
    std::vector<std::pair<std::string, H5T_class_t>> out;
    for (int m = 0; m < H5Tget_nmembers(type.get()); ++m) {
      char* name = H5Tget_member_name(type.get(), static_cast<unsigned>(m));
      out.emplace_back(name, H5Tget_member_class(type.get(), static_cast<unsigned>(m)));
      H5free_memory(name);
    }
    return out;
  }

 private:
  TempDir dir_;
  Hdf5Handle file_;
};

// Bitwise equal doubles (NaN equal to NaN, -0 different from 0).
void expect_same_numbers(const std::vector<double>& got, const std::vector<double>& want) {
  ASSERT_EQ(got.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(std::memcmp(&got[i], &want[i], sizeof(double)), 0) << "row " << i << ": " << got[i] << " vs " << want[i];
  }
}

TEST_F(CompoundTable, EveryColumnTypeRoundTrips) {
  const std::vector<double> numbers = {0.25, -0.0, kNaN, kInf, -kInf, std::numeric_limits<double>::denorm_min(), 1e308};
  const std::vector<int64_t> integers = {
      0, -1, std::numeric_limits<int64_t>::min(), std::numeric_limits<int64_t>::max(), 42, 7, -7};
  const std::vector<std::string> text = {
      "speed", "", "Bewegung Größe", "時間 ⟶ 速度", "a", std::string(5000, 'x'), "trailing space "};
  Table table;
  table.add("onset_t", numbers);
  table.add("index", integers);
  table.add("method", text);
  write_compound(file(), "t", table);

  EXPECT_EQ(members("t"), (std::vector<std::pair<std::string, H5T_class_t>>{
                              {"onset_t", H5T_FLOAT}, {"index", H5T_INTEGER}, {"method", H5T_STRING}}));
  const Table back = read_compound(file(), "t", "here");
  EXPECT_EQ(back.names, table.names);
  expect_same_numbers(std::get<std::vector<double>>(back.columns[0]), numbers);
  EXPECT_EQ(std::get<std::vector<int64_t>>(back.columns[1]), integers);
  EXPECT_EQ(std::get<std::vector<std::string>>(back.columns[2]), text);
}

TEST_F(CompoundTable, StringsAreFixedLengthAsLongAsTheLongestUtf8Value) {
  Table table;
  table.add("name", std::vector<std::string>{"ä", "日本語"});  // 2 and 9 bytes
  table.add("blank", std::vector<std::string>{"", ""});
  write_compound(file(), "t", table);
  Hdf5Handle set(H5Dopen2(file(), "t", H5P_DEFAULT), H5Dclose);
  Hdf5Handle type(H5Dget_type(set.get()), H5Tclose);
  Hdf5Handle name(H5Tget_member_type(type.get(), 0), H5Tclose);
  EXPECT_EQ(H5Tis_variable_str(name.get()), 0);
  EXPECT_EQ(H5Tget_size(name.get()), 9u);
  Hdf5Handle blank(H5Tget_member_type(type.get(), 1), H5Tclose);
  EXPECT_EQ(H5Tget_size(blank.get()), 1u);
  const Table back = read_compound(file(), "t", "here");
  EXPECT_EQ(back.strings("name"), table.strings("name"));
  EXPECT_EQ(back.strings("blank"), table.strings("blank"));
}

TEST_F(CompoundTable, EmptyTableKeepsItsColumns) {
  Table table;
  table.add("index", std::vector<int64_t>{});
  table.add("t", std::vector<double>{});
  table.add("name", std::vector<std::string>{});
  write_compound(file(), "empty", table);
  const Table back = read_compound(file(), "empty", "here");
  EXPECT_EQ(back.names, table.names);
  EXPECT_EQ(back.rows(), 0u);
  EXPECT_TRUE(std::holds_alternative<std::vector<int64_t>>(back.columns[0]));
  EXPECT_TRUE(std::holds_alternative<std::vector<double>>(back.columns[1]));
  EXPECT_TRUE(std::holds_alternative<std::vector<std::string>>(back.columns[2]));
}

TEST_F(CompoundTable, TableWithoutColumnsIsRefused) {
  EXPECT_THROW(write_compound(file(), "none", Table()), Error);
  EXPECT_THROW(append_compound(file(), "none", TableLayout(), Table()), Error);
}

TEST_F(CompoundTable, AppendedPiecesFollowTheLayout) {
  Table first, second, third;
  first.add("subject", std::vector<std::string>{"S1", "S1"});
  first.add("MT", std::vector<double>{0.5, kNaN});
  second.add("subject", std::vector<std::string>{"participant 2"});
  second.add("peak", std::vector<int64_t>{3});
  third.add("MT", std::vector<double>{});  // an empty piece adds nothing
  TableLayout layout;
  for (const Table* piece : {&first, &second, &third}) layout.add(*piece);
  for (const Table* piece : {&first, &second, &third}) append_compound(file(), "summary", layout, *piece);

  const Table back = read_compound(file(), "summary", "here");
  EXPECT_EQ(back.names, (std::vector<std::string>{"subject", "MT", "peak"}));
  EXPECT_EQ(back.strings("subject"), (std::vector<std::string>{"S1", "S1", "participant 2"}));
  expect_same_numbers(std::get<std::vector<double>>(back.columns[1]), {0.5, kNaN, kNaN});
  EXPECT_EQ(std::get<std::vector<int64_t>>(back.columns[2]), (std::vector<int64_t>{0, 0, 3}));

  Hdf5Handle set(H5Dopen2(file(), "summary", H5P_DEFAULT), H5Dclose);
  Hdf5Handle space(H5Dget_space(set.get()), H5Sclose);
  hsize_t dims = 0, max_dims = 0;
  H5Sget_simple_extent_dims(space.get(), &dims, &max_dims);
  EXPECT_EQ(dims, 3u);
  EXPECT_EQ(max_dims, H5S_UNLIMITED);
}

TEST_F(CompoundTable, ManyAppendsSpanChunks) {
  Table piece;
  std::vector<double> values(700);
  for (size_t i = 0; i < values.size(); ++i) values[i] = static_cast<double>(i);
  piece.add("v", values);
  TableLayout layout;
  layout.add(piece);
  for (int k = 0; k < 4; ++k) append_compound(file(), "long", layout, piece);
  const std::vector<double> back = read_compound(file(), "long", "here").numbers("v");
  ASSERT_EQ(back.size(), 2800u);
  for (size_t i = 0; i < back.size(); ++i) ASSERT_EQ(back[i], static_cast<double>(i % 700)) << i;
}

TEST_F(CompoundTable, AStringLongerThanTheLayoutIsRefused) {
  Table short_piece, long_piece;
  short_piece.add("name", std::vector<std::string>{"ab"});
  long_piece.add("name", std::vector<std::string>{"abc"});
  TableLayout layout;
  layout.add(short_piece);
  append_compound(file(), "names", layout, short_piece);
  EXPECT_THROW(append_compound(file(), "names", layout, long_piece), Error);
  EXPECT_EQ(read_compound(file(), "names", "here").strings("name"), std::vector<std::string>{"ab"});
}

TEST_F(CompoundTable, ColumnSubsetIsReadInTheTablesOrder) {
  Table table;
  table.add("a", std::vector<double>{1, 2});
  table.add("b", std::vector<int64_t>{3, 4});
  table.add("c", std::vector<std::string>{"x", "yz"});
  table.add("d", std::vector<double>{5, 6});
  write_compound(file(), "t", table);
  const Table subset = read_compound(file(), "t", "here", {"d", "c", "missing"});
  EXPECT_EQ(subset.names, (std::vector<std::string>{"c", "d"}));
  EXPECT_EQ(subset.strings("c"), (std::vector<std::string>{"x", "yz"}));
  EXPECT_EQ(subset.numbers("d"), (std::vector<double>{5, 6}));
  const Table none = read_compound(file(), "t", "here", {"missing"});
  EXPECT_TRUE(none.names.empty());
}

TEST_F(CompoundTable, WhatIsNotACompoundTableIsRefusedNamingWhere) {
  write_dataset(file(), "matrix", Eigen::MatrixXd::Ones(3, 2), false);
  Hdf5Handle group(H5Gcreate2(file(), "group", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  const QuietHdf5 quiet;
  for (const char* link : {"matrix", "group", "absent"}) {
    try {
      read_compound(file(), link, "f.h5: trial S/t");
      ADD_FAILURE() << link;
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()).rfind("f.h5: trial S/t", 0), 0u) << e.what();
    }
  }
}

}  // namespace
}  // namespace motionkit::detail
