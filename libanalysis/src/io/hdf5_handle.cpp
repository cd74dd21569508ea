#include "hdf5_handle.hpp"

#include <algorithm>
#include <cstdlib>
#include <cstring>

#include "../core/memory.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit::detail {

QuietHdf5::QuietHdf5() : saved_(H5Eget_auto2(H5E_DEFAULT, &function_, &data_) >= 0) {
  if (saved_) H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);  // a host's v1 handler cannot be saved: left alone
}

QuietHdf5::~QuietHdf5() {
  if (saved_) H5Eset_auto2(H5E_DEFAULT, function_, data_);
}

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

namespace {
void fix_cache_size(H5AC_cache_config_t& config, size_t bytes) {
  config.set_initial_size = 1;
  config.initial_size = config.min_size = config.max_size = bytes;
  config.incr_mode = H5C_incr__off;
  config.flash_incr_mode = H5C_flash_incr__off;
  config.decr_mode = H5C_decr__off;
}
}  // namespace

void set_fixed_metadata_cache(hid_t fapl, size_t bytes) {
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  check(H5Pget_mdc_config(fapl, &config), "metadata cache configuration", 0);
  fix_cache_size(config, bytes);
  check(H5Pset_mdc_config(fapl, &config), "metadata cache configuration", 0);
}

void set_fixed_metadata_cache_of_file(hid_t file, size_t bytes) {
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  check(H5Fget_mdc_config(file, &config), "metadata cache configuration", 0);
  fix_cache_size(config, bytes);
  check(H5Fset_mdc_config(file, &config), "metadata cache configuration", 0);
}

Hdf5Handle string_type() {
  Hdf5Handle type(check(H5Tcopy(H5T_C_S1), "string type"), H5Tclose);
  H5Tset_size(type.get(), H5T_VARIABLE);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  return type;
}

void write_attribute(hid_t object, const std::string& key, const std::string& value) {
  Hdf5Handle type = string_type();
  Hdf5Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  if (H5Aexists(object, key.c_str()) > 0) H5Adelete(object, key.c_str());
  Hdf5Handle attr(
      check(H5Acreate2(object, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + key),
      H5Aclose);
  const char* data = value.c_str();
  check(H5Awrite(attr.get(), type.get(), &data), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, double value) {
  Hdf5Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  if (H5Aexists(object, key.c_str()) > 0) H5Adelete(object, key.c_str());
  Hdf5Handle attr(
      check(H5Acreate2(object, key.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + key),
      H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, &value), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, long value) {
  Hdf5Handle space(check(H5Screate(H5S_SCALAR), "dataspace"), H5Sclose);
  Hdf5Handle attr(
      check(H5Acreate2(object, key.c_str(), H5T_STD_I64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + key),
      H5Aclose);
  check(H5Awrite(attr.get(), H5T_NATIVE_LONG, &value), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, const std::vector<std::string>& values) {
  Hdf5Handle type = string_type();
  hsize_t n = values.size();
  Hdf5Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  Hdf5Handle attr(
      check(H5Acreate2(object, key.c_str(), type.get(), space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + key),
      H5Aclose);
  std::vector<const char*> data;
  for (const auto& v : values) data.push_back(v.c_str());
  if (n) check(H5Awrite(attr.get(), type.get(), data.data()), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, const std::vector<double>& values) {
  hsize_t n = values.size();
  Hdf5Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  if (H5Aexists(object, key.c_str()) > 0) H5Adelete(object, key.c_str());
  Hdf5Handle attr(
      check(H5Acreate2(object, key.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT), "attribute " + key),
      H5Aclose);
  if (n) check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, values.data()), "write attribute " + key, 0);
}

void write_attribute(hid_t object, const std::string& key, const MetaValue& value) {
  if (const double* d = std::get_if<double>(&value))
    write_attribute(object, key, *d);
  else
    write_attribute(object, key, std::get<std::string>(value));
}

Hdf5Handle open_or_create_group(hid_t parent, const std::string& link, const std::string& original_name) {
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) > 0) {
    return Hdf5Handle(check(H5Gopen2(parent, link.c_str(), H5P_DEFAULT), "open group " + link), H5Gclose);
  }
  Hdf5Handle group(
      check(H5Gcreate2(parent, link.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), "create group " + link), H5Gclose);
  if (!original_name.empty()) write_attribute(group.get(), "name", original_name);
  return group;
}

namespace {
// Rows of a matrix moved between Eigen's column-major storage and HDF5's row-major [N, d] per
// block, so that a long trial needs no full row-major copy.
constexpr Eigen::Index kRowBlock = 1 << 16;
using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
}  // namespace

void write_dataset(hid_t parent, const std::string& link, const Eigen::MatrixXd& values, bool as_vector) {
  hsize_t dims[2] = {static_cast<hsize_t>(values.rows()), static_cast<hsize_t>(values.cols())};
  Hdf5Handle space(check(H5Screate_simple(as_vector ? 1 : 2, dims, nullptr), "dataspace"), H5Sclose);
  Hdf5Handle set(
      check(H5Dcreate2(parent, link.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            "create dataset " + link),
      H5Dclose);
  if (!values.size()) return;
  if (as_vector || values.cols() == 1) {
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write dataset " + link,
          0);
    return;
  }
  RowMajor block;
  for (Eigen::Index first = 0; first < values.rows(); first += kRowBlock) {
    const Eigen::Index rows = std::min(kRowBlock, values.rows() - first);
    block = values.middleRows(first, rows);
    hsize_t start[2] = {static_cast<hsize_t>(first), 0}, count[2] = {static_cast<hsize_t>(rows), dims[1]};
    Hdf5Handle file_space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select rows", 0);
    Hdf5Handle memory(check(H5Screate_simple(2, count, nullptr), "dataspace"), H5Sclose);
    check(H5Dwrite(set.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT, block.data()),
          "write dataset " + link, 0);
  }
}

void write_flags(hid_t parent, const std::string& link, const std::vector<std::uint8_t>& values) {
  const hsize_t n = values.size();
  Hdf5Handle space(check(H5Screate_simple(1, &n, nullptr), "dataspace"), H5Sclose);
  Hdf5Handle set(
      check(H5Dcreate2(parent, link.c_str(), H5T_STD_U8LE, space.get(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
            "create dataset " + link),
      H5Dclose);
  if (n)
    check(H5Dwrite(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()), "write dataset " + link,
          0);
}

std::string read_string_attribute(hid_t object, const std::string& key) {
  if (H5Aexists(object, key.c_str()) <= 0) return {};
  Hdf5Handle attr(check(H5Aopen(object, key.c_str(), H5P_DEFAULT), "open attribute " + key), H5Aclose);
  Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING) return {};
  Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return {};
  if (H5Tis_variable_str(type.get()) > 0) {
    Hdf5Handle mem = string_type();
    char* data = nullptr;
    check(H5Aread(attr.get(), mem.get(), &data), "read attribute " + key, 0);
    std::string out = data ? data : "";
    H5free_memory(data);
    return out;
  }
  size_t size = H5Tget_size(type.get());
  std::string out(size, '\0');
  Hdf5Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(mem.get(), size);
  check(H5Aread(attr.get(), mem.get(), out.data()), "read attribute " + key, 0);
  while (!out.empty() && out.back() == '\0') out.pop_back();
  return out;
}

std::vector<std::string> read_string_list_attribute(hid_t object, const std::string& key) {
  std::vector<std::string> out;
  if (H5Aexists(object, key.c_str()) <= 0) return out;
  Hdf5Handle attr(check(H5Aopen(object, key.c_str(), H5P_DEFAULT), "open attribute " + key), H5Aclose);
  Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0) return out;
  Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
  hssize_t n = H5Sget_simple_extent_npoints(space.get());
  if (n <= 0) return out;
  std::vector<char*> data(static_cast<size_t>(n), nullptr);
  Hdf5Handle mem = string_type();
  check(H5Aread(attr.get(), mem.get(), data.data()), "read attribute " + key, 0);
  for (char* s : data) {
    out.emplace_back(s ? s : "");
    H5free_memory(s);
  }
  return out;
}

bool read_number_attribute(hid_t object, const std::string& key, double& value) {
  if (H5Aexists(object, key.c_str()) <= 0) return false;
  Hdf5Handle attr(check(H5Aopen(object, key.c_str(), H5P_DEFAULT), "open attribute " + key), H5Aclose);
  Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
  auto cls = H5Tget_class(type.get());
  if (cls != H5T_FLOAT && cls != H5T_INTEGER) return false;
  Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
  if (H5Sget_simple_extent_npoints(space.get()) != 1) return false;
  return H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &value) >= 0;
}

Eigen::MatrixXd read_matrix(hid_t parent, const std::string& link, const std::string& where) {
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) <= 0) throw InputError(where + ": no dataset '" + link + "'");
  Hdf5Handle set(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw InputError(where + ": '" + link + "' is not a dataset");
  Hdf5Handle space(H5Dget_space(set.get()), H5Sclose);
  int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 1 || rank > 2)
    throw InputError(where + "/" + link + ": rank " + std::to_string(rank) + "; expected 1 or 2");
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
    Hdf5Handle file_space(check(H5Dget_space(set.get()), "dataspace"), H5Sclose);
    check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select rows", 0);
    Hdf5Handle memory(check(H5Screate_simple(2, count, nullptr), "dataspace"), H5Sclose);
    if (H5Dread(set.get(), H5T_NATIVE_DOUBLE, memory.get(), file_space.get(), H5P_DEFAULT, block.data()) < 0) fail();
    out.middleRows(first, n) = block;
  }
  return out;
}

std::vector<std::uint8_t> read_flags(hid_t parent, const std::string& link, const std::string& where) {
  std::vector<std::uint8_t> out;
  if (H5Lexists(parent, link.c_str(), H5P_DEFAULT) <= 0) return out;
  Hdf5Handle set(H5Dopen2(parent, link.c_str(), H5P_DEFAULT), H5Dclose);
  if (!set.valid()) throw InputError(where + ": '" + link + "' is not a dataset");
  Hdf5Handle space(H5Dget_space(set.get()), H5Sclose);
  if (H5Sget_simple_extent_ndims(space.get()) != 1) throw InputError(where + "/" + link + ": expected a vector");
  out.resize(static_cast<size_t>(H5Sget_simple_extent_npoints(space.get())));
  if (!out.empty() && H5Dread(set.get(), H5T_NATIVE_UINT8, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
    throw InputError(where + "/" + link + ": cannot be read as uint8");
  }
  return out;
}

std::vector<std::string> child_links(hid_t group) {
  std::vector<std::string> names;
  H5Literate(
      group, H5_INDEX_NAME, H5_ITER_INC, nullptr,
      [](hid_t, const char* name, const H5L_info_t*, void* out) -> herr_t {
        static_cast<std::vector<std::string>*>(out)->emplace_back(name);
        return 0;
      },
      &names);
  return names;
}

bool chain_exists(hid_t group, const std::string& relative) {
  size_t end = 0;
  while (end != std::string::npos) {
    end = relative.find('/', end + 1);
    if (H5Lexists(group, relative.substr(0, end).c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

Hdf5Handle open_or_create_chain(Hdf5Handle base, const std::string& relative) {
  size_t start = 0;
  while (start < relative.size()) {
    size_t end = relative.find('/', start);
    if (end == std::string::npos) end = relative.size();
    base = open_or_create_group(base.get(), relative.substr(start, end - start));
    start = end + 1;
  }
  return base;
}

std::pair<std::string, std::string> split_path(const std::string& relative) {
  const size_t slash = relative.rfind('/');
  if (slash == std::string::npos) return {"", relative};
  return {relative.substr(0, slash), relative.substr(slash + 1)};
}

}  // namespace motionkit::detail
