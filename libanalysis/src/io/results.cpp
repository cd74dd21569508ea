#include "motionkit/io/results.hpp"

#include <hdf5.h>
#include <unistd.h>

#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>
#include <limits>
#include <set>

#include "../core/memory.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/metadata.hpp"
#include "motionkit/io/names.hpp"
#include "motionkit/io/output.hpp"
#include <algorithm>
#include <optional>
#include <type_traits>
#include "hdf5_driver.hpp"
#include "text.hpp"

namespace motionkit {
namespace {

// Owns one HDF5 identifier and closes it with the matching H5?close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Handle(Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Handle& operator=(Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = -1;
    }
    return *this;
  }
  ~Handle() { reset(); }
  void reset() {
    if (id_ >= 0 && closer_) closer_(id_);
    id_ = -1;
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Gives up ownership without closing.
  hid_t release() {
    const hid_t id = id_;
    id_ = -1;
    return id;
  }

 private:
  hid_t id_ = -1;
  Closer closer_ = nullptr;
};

// HDF5 prints its error stack on every failed call unless told not to; motionkit reports the
// failure itself. Each entry point of this file keeps HDF5 quiet while it runs and gives the
// calling thread its own setting back (the library is thread-safe, so the setting is per
// thread), so a host's HDF5 error printing is left as it was.
class QuietHdf5 {
 public:
  QuietHdf5() : saved_(H5Eget_auto2(H5E_DEFAULT, &function_, &data_) >= 0) {
    if (saved_) H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // a host's v1 handler cannot be saved: left alone
  }
  ~QuietHdf5() {
    if (saved_) H5Eset_auto2(H5E_DEFAULT, function_, data_);
  }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
  bool saved_;
};

// The OS error behind the HDF5 call that just failed, as ": <strerror>" (HDF5's file drivers
// record "errno = N" in the error stack), or "" when there is none.
std::string os_error_detail() {
  int error = 0;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_DOWNWARD,
      [](unsigned, const H5E_error2_t* entry, void* data) -> herr_t {
        const char* at = entry->desc ? std::strstr(entry->desc, "errno = ") : nullptr;
        if (!at) return 0;
        *static_cast<int*>(data) = std::atoi(at + 8);
        return 1;
      },
      &error);
  return error > 0 ? std::string(": ") + std::strerror(error) : std::string();
}

hid_t check(hid_t id, const std::string& what) {
  if (id < 0) throw IoError("HDF5: " + what + " failed" + os_error_detail());
  return id;
}
void check(herr_t status, const std::string& what, int) {
  if (status < 0) throw IoError("HDF5: " + what + " failed" + os_error_detail());
}

Handle string_type() {
  Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

void write_attribute(hid_t object, const std::string& key, const std::string& value) {
  Handle type = string_type();
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  if (H5Aexists(object, key.c_str()) > 0) H5Adelete(object, key.c_str());
  Handle attr(check(H5Acreate2(object, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "attribute " + key),
              H5Aclose);
  const char* data = value.c_str();
  check(H5Awrite(attr.get(), type.get(), &data), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, double value) {
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  if (H5Aexists(object, key.c_str()) > 0) H5Adelete(object, key.c_str());
  Handle attr(check(H5Acreate2(object, key.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "attribute " + key),
              H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, long value) {
  Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  Handle attr(check(H5Acreate2(object, key.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "attribute " + key),
              H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_LONG, &value), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, const std::vector<std::string>& values) {
  Handle type = string_type();
  hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  Handle attr(check(H5Acreate2(object, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "attribute " + key),
              H5Aclose);
  std::vector<const char*> data;
  for (const auto& v : values) data.push_back(v.c_str());
  if (n) check(H5Awrite(attr.get(), type.get(), data.data()), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, const std::vector<double>& values) {
  hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  if (H5Aexists(object, key.c_str()) > 0) H5Adelete(object, key.c_str());
  Handle attr(check(H5Acreate2(object, key.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                    "attribute " + key),
              H5Aclose);
  if (n) check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, values.data()), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, const MetaValue& value) {
  if (const double* d = std::get_if<double>(&value)) write_attribute(object, key, *d);
  else write_attribute(object, key, std::get<std::string>(value));
}

// Opens the group at `path` under `parent`, creating it (and its name attribute) if missing.
Handle open_or_create_group(hid_t parent, const std::string& link, const std::string& original_name = "") {
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) > 0) {
    return Handle(check(H5Gopen2(parent, link.c_str(), H5P_DEFAULT), "open group " + link), H5Gclose);
  }
  Handle group(check(H5Gcreate2(parent, link.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + link),
               H5Gclose);
  if (!original_name.empty()) write_attribute(group.get(), "name", original_name);
  return group;
}

// Rows of a matrix moved between Eigen's column-major storage and HDF5's row-major [N, d] per
// block, so that a long trial needs no full row-major copy.
constexpr Eigen::Index kRowBlock = 1 << 16;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

void write_dataset(hid_t parent, const std::string& link, const Eigen::MatrixXd& values, bool as_vector) {
  hsize_t dims[2] = {static_cast<hsize_t>(values.rows()), static_cast<hsize_t>(values.cols())};
  Handle space(check(H5Screate_simple(as_vector ? 1 : 2, dims, nullptr), "dataspace"), H5Sclose);
  Handle set(check(H5Dcreate2(parent, link.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   "create dataset " + link),
             H5Dclose);
  if (!values.size()) return;
  if (as_vector || values.cols() == 1) {
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write dataset " + link, 0);
    return;
  }
  RowMajor block;
  for (Eigen::Index first = 0; first < values.rows(); first += kRowBlock) {
    const Eigen::Index rows = std::min(kRowBlock, values.rows() - first);
    block = values.middleRows(first, rows);
    hsize_t start[2] = {static_cast<hsize_t>(first), 0}, count[2] = {static_cast<hsize_t>(rows), dims[1]};
    Handle file_space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select rows", 0);
    Handle memory(check(H5Screate_simple(2, count, nullptr), "dataspace"), H5Sclose);
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT, block.data()),
          "write dataset " + link, 0);
  }
}

// A uint8 [N] dataset (flags per sample).
void write_flags(hid_t parent, const std::string& link, const std::vector<std::uint8_t>& values) {
  const hsize_t n = values.size();
  Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  Handle set(check(H5Dcreate2(parent, link.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   "create dataset " + link),
             H5Dclose);
  if (n) check(H5Dwrite(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write dataset " + link, 0);
}

std::string read_string_attribute(hid_t object, const std::string& key) {
  if (H5Aexists(object, key.c_str()) <= 0) return {};
  Handle attr(check(H5Aopen(object, key.c_str(), H5P_DEFAULT), "open attribute " + key), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return {};
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return {};
  if (H5Tis_variable_str(type.get()) > 0) {
    Handle mem = string_type();
    char* data = nullptr;
    check(H5Aread(attr.get(), mem.get(), &data), "read attribute " + key, 0);
    std::string out = data ? data : "";
    H5free_memory(data);
    return out;
  }
  size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size);
  check(H5Aread(attr.get(), mem.get(), out.data()), "read attribute " + key, 0);
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return out;
}

std::vector<std::string> read_string_list_attribute(hid_t object, const std::string& key) {
  std::vector<std::string> out;
  if (H5Aexists(object, key.c_str()) <= 0) return out;
  Handle attr(check(H5Aopen(object, key.c_str(), H5P_DEFAULT), "open attribute " + key), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0) return out;
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return out;
  std::vector<char*> data(static_cast<size_t>(n), nullptr);
  Handle mem = string_type();
  check(H5Aread(attr.get(), mem.get(), data.data()), "read attribute " + key, 0);
  for (char* s : data) {
    out.emplace_back(s ? s : "");
    H5free_memory(s);
  }
  return out;
}

bool read_number_attribute(hid_t object, const std::string& key, double& value) {
  if (H5Aexists(object, key.c_str()) <= 0) return false;
  Handle attr(check(H5Aopen(object, key.c_str(), H5P_DEFAULT), "open attribute " + key), H5Aclose);
  Handle type(H5Aget_type(attr.get()), H5Tclose);
  auto cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) return false;
  Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return false;
  return H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) >= 0;
}

// Reads a float64 dataset of rank 1 or 2 as rows × cols.
Eigen::MatrixXd read_matrix(hid_t parent, const std::string& link, const std::string& where) {
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) <= 0) throw InputError(where + ": no dataset '" + link + "'");
  Handle set(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw InputError(where + ": '" + link + "' is not a dataset");
  Handle space(H5Dget_space(set.get()), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 2) throw InputError(where + "/" + link + ": rank " + std::to_string(rank) + "; expected 1 or 2");
  hsize_t dims[2] = {1, 1};
  H5Sget_simple_extent_dims(space.get(), dims, nullptr);
  const auto rows = static_cast<Eigen::Index>(dims[0]), cols = static_cast<Eigen::Index>(rank == 2 ? dims[1] : 1);
  Eigen::MatrixXd out(rows, cols);
  detail::prefer_huge_pages(out);
  if (!out.size()) return out;
  auto fail = [&] { throw InputError(where + "/" + link + ": cannot be read as float64"); };
  if (cols == 1) {
    if (H5Dread(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) fail();
    return out;
  }
  RowMajor block;
  for (Eigen::Index first = 0; first < rows; first += kRowBlock) {
    const Eigen::Index n = std::min(kRowBlock, rows - first);
    block.resize(n, cols);
    hsize_t start[2] = {static_cast<hsize_t>(first), 0}, count[2] = {static_cast<hsize_t>(n), dims[1]};
    Handle file_space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select rows", 0);
    Handle memory(check(H5Screate_simple(2, count, nullptr), "dataspace"), H5Sclose);
    if (H5Dread(set.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT, block.data()) < 0) fail();
    out.middleRows(first, n) = block;
  }
  return out;
}

// A uint8 [N] dataset, or empty when `link` is absent. Throws InputError for another shape.
std::vector<std::uint8_t> read_flags(hid_t parent, const std::string& link, const std::string& where) {
  std::vector<std::uint8_t> out;
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) <= 0) return out;
  Handle set(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw InputError(where + ": '" + link + "' is not a dataset");
  Handle space(H5Dget_space(set.get()), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) throw InputError(where + "/" + link + ": expected a vector");
  out.resize(static_cast<size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!out.empty() && H5Dread(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw InputError(where + "/" + link + ": cannot be read as uint8");
  }
  return out;
}

std::vector<std::string> child_links(hid_t group) {
  std::vector<std::string> names;
  H5Literate(group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
              [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
                static_cast<std::vector<std::string>*>(out)->emplace_back(name);
                return 0;
              },
              &names);
  return names;
}

Handle open_file_for_reading(const std::filesystem::path& path, hid_t access = H5P_DEFAULT) {
  hid_t file = H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, access);
  if (file < 0) throw InputError(path.string() + ": not a readable HDF5 file");
  Handle handle(file, H5Fclose);
  if (read_string_attribute(file, "format").rfind("motionkit", 0) != 0) {
    throw InputError(path.string() + ": HDF5 file without format = \"motionkit\"; not a motionkit results file");
  }
  return handle;
}

// The HDF5 compound type of a table layout, with each member's offset in a packed row.
struct CompoundType {
  Handle type;
  std::vector<size_t> offsets;
  size_t row_size = 0;
};

CompoundType compound_type(const TableLayout& layout) {
  CompoundType out;
  std::vector<Handle> members;
  for (size_t c = 0; c < layout.names.size(); ++c) {
    size_t size = 8;
    if (layout.kinds[c] == TableLayout::Kind::text) {
      size = std::max<size_t>(1, layout.widths[c]);
      Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(type.get(), size);
      H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
      members.push_back(std::move(type));
    } else if (layout.kinds[c] == TableLayout::Kind::int64) {
      members.emplace_back(H5Tcopy(H5T_STD_I64LE), H5Tclose);
    } else {
      members.emplace_back(H5Tcopy(H5T_IEEE_F64LE), H5Tclose);
    }
    out.offsets.push_back(out.row_size);
    out.row_size += size;
  }
  out.type = Handle(check(H5Tcreate(H5T_COMPOUND, out.row_size), "compound type"), H5Tclose);
  for (size_t c = 0; c < layout.names.size(); ++c) {
    check(H5Tinsert(out.type.get(), layout.names[c].c_str(), out.offsets[c], members[c].get()),
          "insert column " + layout.names[c], 0);
  }
  return out;
}

// `table` (already in the layout of `type`) as packed rows. Throws Error for a string longer
// than its column.
std::vector<unsigned char> packed_rows(const Table& table, const CompoundType& type, const TableLayout& layout) {
  const size_t rows = table.rows();
  std::vector<unsigned char> buffer(std::max<size_t>(1, rows * type.row_size), 0);
  for (size_t c = 0; c < table.columns.size(); ++c) {
    std::visit(
        [&](const auto& values) {
          using V = std::decay_t<decltype(values)>;
          for (size_t r = 0; r < rows; ++r) {
            unsigned char* cell = buffer.data() + r * type.row_size + type.offsets[c];
            if constexpr (std::is_same_v<V, std::vector<std::string>>) {
              if (values[r].size() > std::max<size_t>(1, layout.widths[c])) {
                throw Error("internal: column '" + table.names[c] + "' holds a string longer than its layout");
              }
              std::memcpy(cell, values[r].data(), values[r].size());
            } else {
              std::memcpy(cell, &values[r], 8);  // little-endian host (x86_64, aarch64)
            }
          }
        },
        table.columns[c]);
  }
  return buffer;
}

// Writes `table` as a 1-D compound dataset: float64 → IEEE f64 LE, int64 → I64 LE, strings →
// fixed-length, null-padded, as long as the longest value (so h5py, pandas, R and MATLAB read
// them without variable-length handling).
void write_compound(hid_t parent, const std::string& link, const Table& table) {
  if (table.columns.empty()) throw Error("internal: table " + link + " has no columns");
  TableLayout layout;
  layout.add(table);
  const CompoundType type = compound_type(layout);
  const std::vector<unsigned char> buffer = packed_rows(table, type, layout);
  hsize_t dims[1] = {table.rows()};
  Handle space(check(H5Screate_simple(1, dims, nullptr), "dataspace"), H5Sclose);
  Handle set(check(H5Dcreate2(parent, link.c_str(), type.type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   "create table " + link),
             H5Dclose);
  if (dims[0]) check(H5Dwrite(set.get(), type.type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "write table " + link, 0);
}

// Appends `piece` (conformed to `layout`) to the extendable table `link` under `parent`,
// creating it (chunks of 1024 rows) at the first call.
void append_compound(hid_t parent, const std::string& link, const TableLayout& layout, const Table& piece) {
  if (layout.names.empty()) throw Error("internal: table " + link + " has no columns");
  const Table rows = layout.conform(piece);
  const CompoundType type = compound_type(layout);
  const std::vector<unsigned char> buffer = packed_rows(rows, type, layout);
  Handle set;
  hsize_t old_rows = 0;
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) > 0) {
    set = Handle(check(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), "open table " + link), H5Dclose);
    Handle space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
    H5Sget_simple_extent_dims(space.get(), &old_rows, nullptr);
  } else {
    hsize_t dims[1] = {0}, max_dims[1] = {H5S_UNLIMITED}, chunk[1] = {1024};
    Handle space(check(H5Screate_simple(1, dims, max_dims), "dataspace"), H5Sclose);
    Handle properties(check(H5Pcreate(H5P_DATASET_CREATE), "dataset properties"), H5Pclose);
    check(H5Pset_chunk(properties.get(), 1, chunk), "chunked layout", 0);
    set = Handle(check(H5Dcreate2(parent, link.c_str(), type.type.get(), space.get(), H5P_DEFAULT, properties.get(),
                                  H5P_DEFAULT),
                       "create table " + link),
                 H5Dclose);
  }
  const hsize_t added = rows.rows();
  if (added == 0) return;
  hsize_t new_rows[1] = {old_rows + added};
  check(H5Dset_extent(set.get(), new_rows), "extend table " + link, 0);
  Handle file_space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
  hsize_t start[1] = {old_rows}, count[1] = {added};
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select rows", 0);
  Handle memory_space(check(H5Screate_simple(1, count, nullptr), "dataspace"), H5Sclose);
  check(H5Dwrite(set.get(), type.type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, buffer.data()),
        "append to table " + link, 0);
}

// Reads a 1-D compound dataset into a Table, member by member (float → double, integer →
// int64, string → string); with `only`, just the members it names. Throws InputError naming
// `where` for anything else.
Table read_compound(hid_t parent, const std::string& link, const std::string& where,
                    const std::vector<std::string>* only = nullptr) {
  Handle set(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw InputError(where + ": '" + link + "' is not a dataset");
  Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_COMPOUND) throw InputError(where + "/" + link + ": not a compound table");
  Handle space(H5Dget_space(set.get()), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) throw InputError(where + "/" + link + ": a table must have rank 1");
  hsize_t rows = 0;
  H5Sget_simple_extent_dims(space.get(), &rows, nullptr);
  // One read of every wanted member into a packed native row (a read per member would
  // convert the whole table once per column).
  enum class Kind { number, integer, text };
  struct Member {
    std::string name;
    Kind kind;
    size_t offset, size;
  };
  std::vector<Member> wanted;
  std::vector<Handle> member_types;
  size_t row_size = 0;
  const int members = H5Tget_nmembers(type.get());
  for (int m = 0; m < members; ++m) {
    char* raw_name = H5Tget_member_name(type.get(), static_cast<unsigned>(m));
    const std::string name = raw_name ? raw_name : "";
    H5free_memory(raw_name);
    if (only && std::find(only->begin(), only->end(), name) == only->end()) continue;
    Handle member(H5Tget_member_type(type.get(), static_cast<unsigned>(m)), H5Tclose);
    const H5T_class_t cls = H5Tget_class(member.get());
    if (cls == H5T_FLOAT) {
      wanted.push_back({name, Kind::number, row_size, 8});
      member_types.emplace_back(H5Tcopy(H5T_NATIVE_DOUBLE), H5Tclose);
    } else if (cls == H5T_INTEGER) {
      wanted.push_back({name, Kind::integer, row_size, 8});
      member_types.emplace_back(H5Tcopy(H5T_NATIVE_INT64), H5Tclose);
    } else if (cls == H5T_STRING && H5Tis_variable_str(member.get()) <= 0) {
      const size_t size = H5Tget_size(member.get());
      wanted.push_back({name, Kind::text, row_size, size});
      Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
      H5Tset_size(mem.get(), size);
      H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
      member_types.push_back(std::move(mem));
    } else {
      throw InputError(where + "/" + link + ": column '" + name + "' is neither a number nor a fixed-length string");
    }
    row_size += wanted.back().size;
  }
  Table table;
  if (wanted.empty()) return table;
  Handle memory(check(H5Tcreate(H5T_COMPOUND, row_size), "compound type"), H5Tclose);
  for (size_t i = 0; i < wanted.size(); ++i) {
    check(H5Tinsert(memory.get(), wanted[i].name.c_str(), wanted[i].offset, member_types[i].get()), "member type", 0);
  }
  std::vector<unsigned char> buffer(std::max<size_t>(1, rows * row_size));
  // HDF5 zeroes a 1 MB conversion buffer (and as much background) per read unless told less:
  // a table of a few rows needs a few kilobytes.
  Handle transfer(check(H5Pcreate(H5P_DATASET_XFER), "transfer properties"), H5Pclose);
  const size_t file_row = H5Tget_size(type.get());
  check(H5Pset_buffer(transfer.get(), std::clamp<size_t>(rows * std::max(file_row, row_size), 4096, size_t{1} << 20),
                      nullptr, nullptr),
        "conversion buffer", 0);
  if (rows && H5Dread(set.get(), memory.get(), H5S_ALL, H5S_ALL, transfer.get(), buffer.data()) < 0) {
    throw InputError(where + "/" + link + ": the table cannot be read");
  }
  for (const Member& m : wanted) {
    if (m.kind == Kind::text) {
      std::vector<std::string> values;
      values.reserve(rows);
      for (size_t r = 0; r < rows; ++r) {
        const char* cell = reinterpret_cast<const char*>(buffer.data() + r * row_size + m.offset);
        values.emplace_back(cell, strnlen(cell, m.size));
      }
      table.add(m.name, std::move(values));
    } else if (m.kind == Kind::integer) {
      std::vector<int64_t> values(rows);
      for (size_t r = 0; r < rows; ++r) std::memcpy(&values[r], buffer.data() + r * row_size + m.offset, 8);
      table.add(m.name, std::move(values));
    } else {
      std::vector<double> values(rows);
      for (size_t r = 0; r < rows; ++r) std::memcpy(&values[r], buffer.data() + r * row_size + m.offset, 8);
      table.add(m.name, std::move(values));
    }
  }
  return table;
}

// Opens /subjects/<subject>/trials/<id> of `file`, or an invalid handle when it is absent.
Handle open_trial_group(hid_t file, const std::string& subject, const std::string& id) {
  const std::string path = "/subjects/" + escape_link_name(subject) + "/trials/" + escape_link_name(id);
  if (H5Lexists(file, "subjects", H5P_DEFAULT) <= 0) return Handle();
  Handle group(H5Gopen2(file, path.c_str(), H5P_DEFAULT), H5Gclose);
  return group;
}

// True when every link of the chain `relative` exists under `group`.
bool chain_exists(hid_t group, const std::string& relative) {
  size_t end = 0;
  while (end != std::string::npos) {
    end = relative.find('/', end + 1);
    if (H5Lexists(group, relative.substr(0, end).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

}  // namespace

namespace {

// Every trial group of a results file in file order: (subject link, trial link).
std::vector<std::pair<std::string, std::string>> trial_links(hid_t file) {
  std::vector<std::pair<std::string, std::string>> out;
  if (H5Lexists(file, "subjects", H5P_DEFAULT) <= 0) return out;
  Handle subjects(check(H5Gopen2(file, "subjects", H5P_DEFAULT), "open /subjects"), H5Gclose);
  for (const auto& subject_link : child_links(subjects.get())) {
    Handle subject(H5Gopen2(subjects.get(), subject_link.c_str(), H5P_DEFAULT), H5Gclose);
    if (!subject.valid() || H5Lexists(subject.get(), "trials", H5P_DEFAULT) <= 0) continue;
    Handle trial_groups(H5Gopen2(subject.get(), "trials", H5P_DEFAULT), H5Gclose);
    for (const auto& trial_link : child_links(trial_groups.get())) out.emplace_back(subject_link, trial_link);
  }
  return out;
}

}  // namespace

struct ResultsWriter::Impl {
  std::filesystem::path final_path;
  std::filesystem::path temp_path;
  std::optional<OutputFile> output;  // the temporary, synced and renamed by commit()
  int write_error = 0;               // errno of the first failed write (hdf5_driver.hpp)
  Handle access;                     // the file access list with that driver
  Handle file;
  Handle subjects;
  std::set<std::pair<std::string, std::string>> written;
  bool committed = false;

  Handle trial_group(const Trial& trial) {
    if (!written.count({trial.subject, trial.id})) {
      throw Error("internal: trial " + trial.label() + " written to before write_trial");
    }
    Handle s(check(H5Gopen2(subjects.get(), escape_link_name(trial.subject).c_str(), H5P_DEFAULT), "open subject"), H5Gclose);
    Handle ts(check(H5Gopen2(s.get(), "trials", H5P_DEFAULT), "open trials"), H5Gclose);
    return Handle(check(H5Gopen2(ts.get(), escape_link_name(trial.id).c_str(), H5P_DEFAULT), "open trial"), H5Gclose);
  }

  // Opens (creating) the group chain `relative` ("a/b") under `base`; "" returns base.
  Handle group_chain(Handle base, const std::string& relative) {
    size_t start = 0;
    while (start < relative.size()) {
      size_t end = relative.find('/', start);
      if (end == std::string::npos) end = relative.size();
      base = open_or_create_group(base.get(), relative.substr(start, end - start));
      start = end + 1;
    }
    return base;
  }

  void check_writes() const {
    if (write_error) {
      throw IoError(os_error_message(final_path, "writing " + temp_path.string() + " failed", write_error));
    }
  }

  // Runs `step`, then stops at a failed write; an IoError names this file.
  template <class Step>
  auto named(Step&& step) -> decltype(step()) {
    const QuietHdf5 quiet;
    check_writes();
    try {
      if constexpr (std::is_void_v<decltype(step())>) {
        step();
        check_writes();
      } else {
        auto result = step();
        check_writes();
        return result;
      }
    } catch (const IoError& e) {
      check_writes();
      throw IoError(final_path.string() + ": " + e.what());
    }
  }
};

ResultsWriter::ResultsWriter(const std::filesystem::path& path, const ResultsHeader& header)
    : impl_(std::make_unique<Impl>()) {
  const QuietHdf5 quiet;
  try {
    create(path, header);
  } catch (...) {
    impl_.reset();  // its HDF5 objects close while HDF5 is quiet
    throw;
  }
}

void ResultsWriter::create(const std::filesystem::path& path, const ResultsHeader& header) {
  impl_->final_path = path;
  impl_->output.emplace(path, command_of(header.command_line));
  impl_->temp_path = impl_->output->temp_path();
  impl_->named([&] {
    impl_->access = Handle(check(detail::failsafe_file_access(&impl_->write_error), "file access list"), H5Pclose);
    hid_t file = H5Fcreate(impl_->temp_path.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, impl_->access.get());
    if (file < 0) throw IoError("cannot create the HDF5 file " + impl_->temp_path.string() + os_error_detail());
    impl_->file = Handle(file, H5Fclose);
    write_attribute(file, "format", header.format);
    write_attribute(file, "format_version", static_cast<long>(kResultsFormatVersion));
    write_attribute(file, "software_version", std::string(MOTIONKIT_VERSION));
    write_attribute(file, "command_line", header.command_line);
    write_attribute(file, "created", utc_timestamp());
    write_attribute(file, "config", header.config);
    impl_->subjects = open_or_create_group(file, "subjects");
  });
}

// Uncommitted: the handles are closed (a failing close, e.g. on a full disk, is ignored) and
// the OutputFile removes the temporary.
ResultsWriter::~ResultsWriter() {
  const QuietHdf5 quiet;
  if (impl_ && !impl_->committed) {
    impl_->subjects.reset();
    impl_->file.reset();
  }
  impl_.reset();  // its HDF5 objects close while HDF5 is quiet
}

void ResultsWriter::write_trial(const Trial& trial) {
  return impl_->named([&] {
    trial.validate();
    if (!impl_->written.insert({trial.subject, trial.id}).second) throw InputError(duplicate_trial_message(trial));
    Handle subject = open_or_create_group(impl_->subjects.get(), escape_link_name(trial.subject), trial.subject);
    Handle trials = open_or_create_group(subject.get(), "trials");
    Handle group = open_or_create_group(trials.get(), escape_link_name(trial.id), trial.id);
    write_dataset(group.get(), "t", trial.t, true);
    write_dataset(group.get(), "raw", trial.positions, false);
    if (!trial.invalid.empty()) write_flags(group.get(), "invalid", trial.invalid);
    write_attribute(group.get(), "unit", trial.unit);
    write_attribute(group.get(), "source_file", trial.source_file);
    write_attribute(group.get(), "source_columns", trial.source_columns);
    const auto& reserved = reserved_metadata_keys();
    std::vector<std::string> keys;
    for (const auto& [key, value] : trial.metadata) {
      if (std::find(reserved.begin(), reserved.end(), key) != reserved.end()) {
        throw InputError(trial.label() + ": metadata key '" + key + "' is reserved");
      }
      write_attribute(group.get(), key, value);
      keys.push_back(key);
    }
    write_attribute(group.get(), "metadata_keys", keys);
  });
}

namespace {
// "a/b/c" → ("a/b", "c"); "c" → ("", "c").
std::pair<std::string, std::string> split_path(const std::string& relative) {
  const size_t slash = relative.rfind('/');
  if (slash == std::string::npos) return {"", relative};
  return {relative.substr(0, slash), relative.substr(slash + 1)};
}
}  // namespace

void ResultsWriter::write_trial_dataset(const Trial& trial, const std::string& relative, const Eigen::MatrixXd& values) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Handle group = impl_->group_chain(impl_->trial_group(trial), parent);
    write_dataset(group.get(), leaf, values, values.cols() == 1);
  });
}

void ResultsWriter::write_trial_flags(const Trial& trial, const std::string& relative,
                                      const std::vector<std::uint8_t>& values) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Handle group = impl_->group_chain(impl_->trial_group(trial), parent);
    write_flags(group.get(), leaf, values);
  });
}

void ResultsWriter::write_trial_attribute(const Trial& trial, const std::string& relative, const std::string& key,
                                          const MetaValue& value) {
  return impl_->named([&] {
    Handle group = impl_->group_chain(impl_->trial_group(trial), relative);
    write_attribute(group.get(), key, value);
  });
}

void ResultsWriter::write_trial_attribute(const Trial& trial, const std::string& relative, const std::string& key,
                                          const std::vector<double>& values) {
  return impl_->named([&] {
    Handle group = impl_->group_chain(impl_->trial_group(trial), relative);
    write_attribute(group.get(), key, values);
  });
}

void ResultsWriter::write_trial_table(const Trial& trial, const std::string& relative, const Table& table,
                                      const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Handle group = impl_->group_chain(impl_->trial_group(trial), parent);
    write_compound(group.get(), leaf, table);
    if (attributes.empty()) return;
    Handle set(check(H5Dopen2(group.get(), leaf.c_str(), H5P_DEFAULT), "open table " + relative), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

void ResultsWriter::add_subject(const std::string& subject) {
  return impl_->named([&] { open_or_create_group(impl_->subjects.get(), escape_link_name(subject), subject); });
}

void ResultsWriter::write_subject_table(const std::string& subject, const std::string& relative, const Table& table,
                                        const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const std::string link = escape_link_name(subject);
    if (H5Lexists(impl_->subjects.get(), link.c_str(), H5P_DEFAULT) <= 0) {
      throw InputError("subject '" + subject + "' has no trial in this file");
    }
    Handle group(check(H5Gopen2(impl_->subjects.get(), link.c_str(), H5P_DEFAULT), "open subject"), H5Gclose);
    write_compound(group.get(), relative, table);
    Handle set(check(H5Dopen2(group.get(), relative.c_str(), H5P_DEFAULT), "open table " + relative), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

void ResultsWriter::write_table(const std::string& path, const Table& table,
                                const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const size_t slash = path.rfind('/');
    const std::string parent = slash == std::string::npos ? "" : path.substr(0, slash);
    const std::string leaf = slash == std::string::npos ? path : path.substr(slash + 1);
    Handle root(check(H5Gopen2(impl_->file.get(), "/", H5P_DEFAULT), "open /"), H5Gclose);
    Handle group = impl_->group_chain(std::move(root), parent);
    write_compound(group.get(), leaf, table);
    Handle set(check(H5Dopen2(group.get(), leaf.c_str(), H5P_DEFAULT), "open table " + path), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

bool ResultsWriter::copy_trial_object(const std::filesystem::path& source, const Trial& trial,
                                      const std::string& relative, bool required) {
  return impl_->named([&] {
    Handle file = open_file_for_reading(source);
    Handle from = open_trial_group(file.get(), trial.subject, trial.id);
    if (!from.valid() || !chain_exists(from.get(), relative)) {
      if (!required) return false;
      throw InputError(source.string() + ": " + trial.label() + " has no '" + relative + "' to copy");
    }
    const auto [parent, leaf] = split_path(relative);
    Handle to = impl_->group_chain(impl_->trial_group(trial), parent);
    check(H5Ocopy(from.get(), relative.c_str(), to.get(), leaf.c_str(), H5P_DEFAULT, H5P_DEFAULT),
          "copy " + relative, 0);
    return true;
  });
}

size_t ResultsWriter::copy_trials(const std::filesystem::path& source) {
  const QuietHdf5 quiet;
  return impl_->named([&] {
    Handle file = open_file_for_reading(source);
    const auto links = trial_links(file.get());
    for (const auto& [subject_link, trial_link] : links) {
      Handle from_subject(check(H5Gopen2(file.get(), ("subjects/" + subject_link).c_str(), H5P_DEFAULT), "open subject"),
                          H5Gclose);
      const std::string subject = read_string_attribute(from_subject.get(), "name");
      Handle from_trials(check(H5Gopen2(from_subject.get(), "trials", H5P_DEFAULT), "open trials"), H5Gclose);
      Handle from_trial(check(H5Gopen2(from_trials.get(), trial_link.c_str(), H5P_DEFAULT), "open trial"), H5Gclose);
      const std::string id = read_string_attribute(from_trial.get(), "name");
      if (!impl_->written.insert({subject, id}).second) {
        throw InputError(source.string() + ": trial '" + id + "' of subject '" + subject + "' is already in " +
                         impl_->final_path.string());
      }
      Handle to_subject = open_or_create_group(impl_->subjects.get(), subject_link, subject);
      Handle to_trials = open_or_create_group(to_subject.get(), "trials");
      check(H5Ocopy(from_trials.get(), trial_link.c_str(), to_trials.get(), trial_link.c_str(), H5P_DEFAULT, H5P_DEFAULT),
            "copy trial " + subject + "/" + id, 0);
    }
    // HDF5 keeps per-object bookkeeping of an open file that the metadata cache's limit does not
    // bound (≈ 5 KB per copied trial, measured): closing and reopening the output after each
    // source keeps memory flat when a run copies its parts as it goes.
    impl_->subjects.reset();
    impl_->file.reset();
    impl_->check_writes();
    const hid_t reopened = H5Fopen(impl_->temp_path.string().c_str(), H5F_ACC_RDWR, impl_->access.get());
    if (reopened < 0) throw IoError("cannot reopen " + impl_->temp_path.string() + os_error_detail());
    impl_->file = Handle(reopened, H5Fclose);
    impl_->subjects = open_or_create_group(reopened, "subjects");
    return links.size();
  });
}

void ResultsWriter::append_table(const std::string& path, const TableLayout& layout, const Table& piece) {
  return impl_->named([&] {
    const size_t slash = path.rfind('/');
    const std::string parent = slash == std::string::npos ? "" : path.substr(0, slash);
    const std::string leaf = slash == std::string::npos ? path : path.substr(slash + 1);
    Handle root(check(H5Gopen2(impl_->file.get(), "/", H5P_DEFAULT), "open /"), H5Gclose);
    Handle group = impl_->group_chain(std::move(root), parent);
    append_compound(group.get(), leaf, layout, piece);
  });
}

Table::Column ResultsWriter::read_column(const std::string& path, const std::string& name) {
  Table t = read_columns(path, {name});
  if (t.columns.empty()) throw Error("internal: table " + path + " has no column '" + name + "'");
  return std::move(t.columns.front());
}

Table ResultsWriter::read_columns(const std::string& path, const std::vector<std::string>& names) {
  return impl_->named([&] {
    Handle root(check(H5Gopen2(impl_->file.get(), "/", H5P_DEFAULT), "open /"), H5Gclose);
    return read_compound(root.get(), path, impl_->final_path.string(), &names);
  });
}

void ResultsWriter::close() {
  const QuietHdf5 quiet;
  impl_->subjects.reset();
  // Closing flushes HDF5's caches, so a full disk often shows here first (in write_error: the
  // driver keeps the close itself from failing). The handle is given up before the close,
  // which is never retried.
  if (impl_->file.valid() && H5Fclose(impl_->file.release()) < 0) {
    throw IoError(impl_->final_path.string() + ": closing the HDF5 file " + impl_->temp_path.string() + " failed" +
                  os_error_detail());
  }
  impl_->check_writes();
}

void ResultsWriter::commit() {
  const QuietHdf5 quiet;
  close();
  impl_->output->commit();
  impl_->committed = true;
}

std::string duplicate_trial_message(const Trial& trial) {
  return (trial.source_file.empty() ? std::string() : trial.source_file + ": ") + "trial '" + trial.id +
         "' of subject '" + trial.subject + "' was already read from another input; trial ids must be unique per " +
         "subject (see --subject)";
}

bool is_hdf5_file(const std::filesystem::path& path) {
  const QuietHdf5 quiet;
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  static const char signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  for (std::streamoff offset = 0; offset <= 8192; offset = offset ? offset * 2 : 512) {
    char buf[8];
    in.seekg(offset);
    if (!in.read(buf, 8)) return false;
    if (std::memcmp(buf, signature, 8) == 0) return true;
  }
  return false;
}


size_t results_trial_count(const std::filesystem::path& path) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  return trial_links(file.get()).size();
}

ReadResult read_results(const std::filesystem::path& path, const ReadOptions& options) {
  return read_results(path, options, 0, std::numeric_limits<size_t>::max());
}

ReadResult read_results(const std::filesystem::path& path, const ReadOptions& options, size_t first, size_t count) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  const std::string label = path.string();
  ReadResult result;
  std::vector<Trial> trials;
  const auto links = trial_links(file.get());
  const size_t stop = first + std::min(count, links.size() - std::min(first, links.size()));
  for (size_t i = first; i < stop; ++i) {
    const auto& [subject_link, trial_link] = links[i];
    const std::string where = label + ": /subjects/" + subject_link + "/trials/" + trial_link;
    std::string subject_name = unescape_link_name(subject_link);
    try {
      Handle subject(check(H5Gopen2(file.get(), ("/subjects/" + subject_link).c_str(), H5P_DEFAULT), "open subject"),
                     H5Gclose);
      const std::string stored = read_string_attribute(subject.get(), "name");
      if (!stored.empty()) subject_name = stored;
      Handle group(H5Gopen2(subject.get(), ("trials/" + trial_link).c_str(), H5P_DEFAULT), H5Gclose);
      if (!group.valid()) throw InputError(where + ": not a group");
      Trial trial;
      trial.subject = subject_name;
      trial.id = read_string_attribute(group.get(), "name");
      if (trial.id.empty()) trial.id = unescape_link_name(trial_link);
      Eigen::MatrixXd t = read_matrix(group.get(), "t", where);
      trial.t = Eigen::Map<Eigen::VectorXd>(t.data(), t.size());
      trial.positions = read_matrix(group.get(), "raw", where);
      trial.invalid = read_flags(group.get(), "invalid", where);
      trial.unit = read_string_attribute(group.get(), "unit");
      if (trial.unit.empty()) trial.unit = "m";
      if (!options.unit.empty()) trial.unit = options.unit;
      trial.source_file = read_string_attribute(group.get(), "source_file");
      trial.source_columns = read_string_attribute(group.get(), "source_columns");
      for (const auto& key : read_string_list_attribute(group.get(), "metadata_keys")) {
        double number;
        if (read_number_attribute(group.get(), key, number)) trial.metadata[key] = number;
        else trial.metadata[key] = read_string_attribute(group.get(), key);
      }
      trials.push_back(std::move(trial));
    } catch (const Error& e) {
      result.failures.push_back({label, subject_name, unescape_link_name(trial_link), e.what()});
    }
  }
  // Trials keep the source_file they were imported from (provenance); failures name this file.
  ReadResult finished;
  detail::finish_trials(std::move(trials), options, finished);
  for (auto& failure : finished.failures) failure.message = label + ": " + failure.message;
  result.trials = std::move(finished.trials);
  result.failures.insert(result.failures.end(), finished.failures.begin(), finished.failures.end());
  return result;
}

std::optional<Table> read_trial_table(const std::filesystem::path& path, const Trial& trial,
                                      const std::string& relative) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  Handle group = open_trial_group(file.get(), trial.subject, trial.id);
  if (!group.valid() || !chain_exists(group.get(), relative)) return std::nullopt;
  return read_compound(group.get(), relative, path.string() + ": " + trial.label());
}

std::optional<std::vector<std::uint8_t>> read_trial_flags(const std::filesystem::path& path, const Trial& trial,
                                                           const std::string& relative) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  Handle group = open_trial_group(file.get(), trial.subject, trial.id);
  if (!group.valid() || !chain_exists(group.get(), relative)) return std::nullopt;
  return read_flags(group.get(), relative, path.string() + ": " + trial.label());
}

std::optional<Table> read_table(const std::filesystem::path& file, const std::string& path) {
  const QuietHdf5 quiet;
  Handle f = open_file_for_reading(file);
  if (!chain_exists(f.get(), path)) return std::nullopt;
  return read_compound(f.get(), path, file.string());
}

std::optional<Table> read_subject_table(const std::filesystem::path& path, const std::string& subject,
                                        const std::string& relative) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  const std::string link = "/subjects/" + escape_link_name(subject);
  if (H5Lexists(file.get(), "subjects", H5P_DEFAULT) <= 0 || H5Lexists(file.get(), link.c_str(), H5P_DEFAULT) <= 0) {
    return std::nullopt;
  }
  Handle group(check(H5Gopen2(file.get(), link.c_str(), H5P_DEFAULT), "open subject"), H5Gclose);
  if (!chain_exists(group.get(), relative)) return std::nullopt;
  return read_compound(group.get(), relative, path.string() + ": subject " + subject);
}

std::optional<Kinematics> read_trial_kinematics(const std::filesystem::path& path, const Trial& trial,
                                                const std::string& group_name) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  Handle group = open_trial_group(file.get(), trial.subject, trial.id);
  if (!group.valid() || H5Lexists(group.get(), group_name.c_str(), H5P_DEFAULT) <= 0) return std::nullopt;
  Handle stage(H5Gopen2(group.get(), group_name.c_str(), H5P_DEFAULT), H5Gclose);
  const std::string where = path.string() + ": " + trial.label() + "/" + group_name;
  if (!stage.valid()) throw InputError(where + ": not a group");
  Kinematics k;
  if (H5Lexists(stage.get(), "t", H5P_DEFAULT) > 0) {
    Eigen::MatrixXd t = read_matrix(stage.get(), "t", where);
    k.t = Eigen::Map<Eigen::VectorXd>(t.data(), t.size());
  } else {
    k.t = trial.t;
  }
  for (size_t order = 0; order < 6; ++order) {
    k.value[order] = read_matrix(stage.get(), kDerivativeNames[order], where);
    if (k.value[order].rows() != k.t.size()) {
      throw InputError(where + "/" + kDerivativeNames[order] + ": " + std::to_string(k.value[order].rows()) +
                       " rows for " + std::to_string(k.t.size()) + " times");
    }
    const std::string sd = std::string(kDerivativeNames[order]) + "_sd";
    if (H5Lexists(stage.get(), sd.c_str(), H5P_DEFAULT) > 0) k.sd[order] = read_matrix(stage.get(), sd, where);
  }
  return k;
}

bool results_have_stage(const std::filesystem::path& path, const std::string& stage) {
  const QuietHdf5 quiet;
  // A walk over every trial group: with HDF5's default metadata cache (growing to 32 MB) and
  // free lists, the memory it touched stayed resident (≈ 4 KB per trial of the input); a
  // 1 MB cache and a garbage collection afterwards keep it small.
  struct Collect {  // after the file is closed
    ~Collect() { H5garbage_collect(); }
  } collect;
  Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  H5Pget_mdc_config(access.get(), &config);
  config.set_initial_size = 1;
  config.initial_size = config.min_size = 1 << 19;
  config.max_size = 1 << 20;
  H5Pset_mdc_config(access.get(), &config);
  Handle file = open_file_for_reading(path, access.get());
  for (const auto& [subject_link, trial_link] : trial_links(file.get())) {
    const std::string link = "subjects/" + subject_link + "/trials/" + trial_link + "/" + stage;
    if (H5Lexists(file.get(), link.c_str(), H5P_DEFAULT) > 0) return true;
  }
  return false;
}

ResultsContents inspect_results(const std::filesystem::path& path) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  ResultsContents contents;
  contents.format = read_string_attribute(file.get(), "format");
  double version = 0;
  if (read_number_attribute(file.get(), "format_version", version)) contents.format_version = static_cast<long>(version);
  contents.software_version = read_string_attribute(file.get(), "software_version");
  contents.created = read_string_attribute(file.get(), "created");
  contents.command_line = read_string_attribute(file.get(), "command_line");
  contents.has_summary = H5Lexists(file.get(), "summary", H5P_DEFAULT) > 0;
  if (H5Lexists(file.get(), "subjects", H5P_DEFAULT) <= 0) return contents;
  Handle subjects(check(H5Gopen2(file.get(), "subjects", H5P_DEFAULT), "open /subjects"), H5Gclose);
  for (const auto& subject_link : child_links(subjects.get())) {
    Handle subject(H5Gopen2(subjects.get(), subject_link.c_str(), H5P_DEFAULT), H5Gclose);
    if (!subject.valid() || H5Lexists(subject.get(), "trials", H5P_DEFAULT) <= 0) continue;
    Handle trial_groups(H5Gopen2(subject.get(), "trials", H5P_DEFAULT), H5Gclose);
    for (const auto& trial_link : child_links(trial_groups.get())) {
      Handle group(H5Gopen2(trial_groups.get(), trial_link.c_str(), H5P_DEFAULT), H5Gclose);
      if (!group.valid()) continue;
      TrialContents entry{unescape_link_name(subject_link), unescape_link_name(trial_link), {}};
      for (const auto& child : child_links(group.get())) {
        if (child != "t" && child != "raw" && child != "invalid") entry.stages.push_back(child);
      }
      contents.trials.push_back(std::move(entry));
    }
  }
  return contents;
}

std::string results_command_line(const std::filesystem::path& path) {
  const QuietHdf5 quiet;
  Handle file = open_file_for_reading(path);
  return read_string_attribute(file.get(), "command_line");
}

std::string utc_timestamp() {
  std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace motionkit
