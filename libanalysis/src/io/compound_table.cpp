#include "compound_table.hpp"

#include <algorithm>
#include <cstring>
#include <type_traits>

#include "hdf5_handle.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit::detail {
namespace {

// The HDF5 compound type of a table layout, with each member's offset in a packed row.
struct CompoundType {
  Hdf5Handle type;
  std::vector<size_t> offsets;
  size_t row_size = 0;
};

CompoundType compound_type(const TableLayout& layout) {
  CompoundType out;
  std::vector<Hdf5Handle> members;
  for (size_t c = 0; c < layout.names.size(); ++c) {
    size_t size = 8;
    if (layout.kinds[c] == TableLayout::Kind::text) {
      size = std::max<size_t>(1, layout.widths[c]);
      Hdf5Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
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
  out.type = Hdf5Handle(check(H5Tcreate(H5T_COMPOUND, out.row_size), "compound type"), H5Tclose);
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

}  // namespace

void write_compound(hid_t parent, const std::string& link, const Table& table) {
  if (table.columns.empty()) throw Error("internal: table " + link + " has no columns");
  TableLayout layout;
  layout.add(table);
  const CompoundType type = compound_type(layout);
  const std::vector<unsigned char> buffer = packed_rows(table, type, layout);
  hsize_t dims[1] = {table.rows()};
  Hdf5Handle space(check(H5Screate_simple(1, dims, nullptr), "dataspace"), H5Sclose);
  Hdf5Handle set(
      check(H5Dcreate2(parent, link.c_str(), type.type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            "create table " + link),
      H5Dclose);
  if (dims[0])
    check(H5Dwrite(set.get(), type.type.get(), H5S_ALL, H5S_ALL, H5P_DEFAULT, buffer.data()), "write table " + link, 0);
}

void append_compound(hid_t parent, const std::string& link, const TableLayout& layout, const Table& piece) {
  if (layout.names.empty()) throw Error("internal: table " + link + " has no columns");
  const Table rows = layout.conform(piece);
  const CompoundType type = compound_type(layout);
  const std::vector<unsigned char> buffer = packed_rows(rows, type, layout);
  Hdf5Handle set;
  hsize_t old_rows = 0;
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) > 0) {
    set = Hdf5Handle(check(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), "open table " + link), H5Dclose);
    Hdf5Handle space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
    H5Sget_simple_extent_dims(space.get(), &old_rows, nullptr);
  } else {
    hsize_t dims[1] = {0}, max_dims[1] = {H5S_UNLIMITED}, chunk[1] = {1024};
    Hdf5Handle space(check(H5Screate_simple(1, dims, max_dims), "dataspace"), H5Sclose);
    Hdf5Handle properties(check(H5Pcreate(H5P_DATASET_CREATE), "dataset properties"), H5Pclose);
    check(H5Pset_chunk(properties.get(), 1, chunk), "chunked layout", 0);
    set = Hdf5Handle(check(H5Dcreate2(parent, link.c_str(), type.type.get(), space.get(), H5P_DEFAULT, properties.get(),
                                      H5P_DEFAULT),
                           "create table " + link),
                     H5Dclose);
  }
  const hsize_t added = rows.rows();
  if (added == 0) return;
  hsize_t new_rows[1] = {old_rows + added};
  check(H5Dset_extent(set.get(), new_rows), "extend table " + link, 0);
  Hdf5Handle file_space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
  hsize_t start[1] = {old_rows}, count[1] = {added};
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select rows", 0);
  Hdf5Handle memory_space(check(H5Screate_simple(1, count, nullptr), "dataspace"), H5Sclose);
  check(H5Dwrite(set.get(), type.type.get(), memory_space.get(), file_space.get(), H5P_DEFAULT, buffer.data()),
        "append to table " + link, 0);
}

namespace {

// Reads the compound dataset; with `only`, just the members it names.
Table read_members(hid_t parent, const std::string& link, const std::string& where,
                   const std::vector<std::string>* only) {
  Hdf5Handle set(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw InputError(where + ": '" + link + "' is not a dataset");
  Hdf5Handle type(H5Dget_type(set.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_COMPOUND) throw InputError(where + "/" + link + ": not a compound table");
  Hdf5Handle space(H5Dget_space(set.get()), H5Sclose);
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
  std::vector<Hdf5Handle> member_types;
  size_t row_size = 0;
  const int members = H5Tget_nmembers(type.get());
  for (int m = 0; m < members; ++m) {
    char* raw_name = H5Tget_member_name(type.get(), static_cast<unsigned>(m));
    const std::string name = raw_name ? raw_name : "";
    H5free_memory(raw_name);
    if (only && std::find(only->begin(), only->end(), name) == only->end()) continue;
    Hdf5Handle member(H5Tget_member_type(type.get(), static_cast<unsigned>(m)), H5Tclose);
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
      Hdf5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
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
  Hdf5Handle memory(check(H5Tcreate(H5T_COMPOUND, row_size), "compound type"), H5Tclose);
  for (size_t i = 0; i < wanted.size(); ++i) {
    check(H5Tinsert(memory.get(), wanted[i].name.c_str(), wanted[i].offset, member_types[i].get()), "member type", 0);
  }
  std::vector<unsigned char> buffer(std::max<size_t>(1, rows * row_size));
  // HDF5 zeroes a 1 MB conversion buffer (and as much background) per read unless told less:
  // a table of a few rows needs a few kilobytes.
  Hdf5Handle transfer(check(H5Pcreate(H5P_DATASET_XFER), "transfer properties"), H5Pclose);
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

}  // namespace

Table read_compound(hid_t parent, const std::string& link, const std::string& where) {
  return read_members(parent, link, where, nullptr);
}

Table read_compound(hid_t parent, const std::string& link, const std::string& where,
                    const std::vector<std::string>& columns) {
  return read_members(parent, link, where, &columns);
}

}  // namespace motionkit::detail
