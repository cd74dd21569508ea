#pragma once
// Internal: owned HDF5 identifiers and the small helpers the results file is built from
// (groups on a path, attributes, float64 and uint8 datasets, error scoping). HDF5 stays out
// of the public headers; only src/io includes this.

#include <hdf5.h>

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "motionkit/core/trial.hpp"

namespace motionkit::detail {

// Owns one HDF5 identifier (file, group, dataset, datatype, dataspace, attribute, property
// list) and closes it with the matching H5?close. An invalid handle holds -1.
class Hdf5Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Hdf5Handle() = default;
  Hdf5Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Hdf5Handle(Hdf5Handle&& other) noexcept : id_(other.id_), closer_(other.closer_) { other.id_ = -1; }
  Hdf5Handle& operator=(Hdf5Handle&& other) noexcept {
    if (this != &other) {
      reset();
      id_ = other.id_;
      closer_ = other.closer_;
      other.id_ = -1;
    }
    return *this;
  }
  Hdf5Handle(const Hdf5Handle&) = delete;
  Hdf5Handle& operator=(const Hdf5Handle&) = delete;
  ~Hdf5Handle() { reset(); }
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
// failure itself. Each entry point of the results file keeps HDF5 quiet while it runs and
// gives the calling thread its own setting back (the library is thread-safe, so the setting
// is per thread), so a host's HDF5 error printing is left as it was.
class QuietHdf5 {
 public:
  QuietHdf5();
  ~QuietHdf5();
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t function_ = nullptr;
  void* data_ = nullptr;
  bool saved_;
};

// Sets `fapl`'s metadata cache to a fixed `bytes` (no adaptive resizing). HDF5 1.10.8 spends
// more managing its default cache (2 MiB, adaptive) than the cache saves when each object is
// visited about once, as in a copy of every trial: H5Ocopy of trial groups measured 1.3–1.7×
// faster with 128 kB for the source and 256 kB for the output (bench/RESULTS.md, "Scale-out",
// second round). An object larger than the cache (a group's heap) is still held while in use.
void set_fixed_metadata_cache(hid_t fapl, size_t bytes);
// The same for a file already open.
void set_fixed_metadata_cache_of_file(hid_t file, size_t bytes);

// The OS error behind the HDF5 call that just failed, as ": <strerror>" (HDF5's file drivers
// record "errno = N" in the error stack), or "" when there is none.
std::string os_error_detail();

// Returns `id`; throws IoError "HDF5: <what> failed[: <OS error>]" when it is negative.
hid_t check(hid_t id, const std::string& what);
// The same for a status (the int only tells the overloads apart).
void check(herr_t status, const std::string& what, int);

// A variable-length UTF-8 string type.
Hdf5Handle string_type();

// Attributes on `object`: a scalar UTF-8 string, float64 or int64, or a vector of strings or
// float64. Strings, doubles and double vectors replace an attribute of the same name.
void write_attribute(hid_t object, const std::string& key, const std::string& value);
void write_attribute(hid_t object, const std::string& key, double value);
void write_attribute(hid_t object, const std::string& key, long value);
void write_attribute(hid_t object, const std::string& key, const std::vector<std::string>& values);
void write_attribute(hid_t object, const std::string& key, const std::vector<double>& values);
void write_attribute(hid_t object, const std::string& key, const MetaValue& value);

// The scalar string attribute `key` (variable or fixed length), or "" when it is absent or
// of another type.
std::string read_string_attribute(hid_t object, const std::string& key);
// The variable-length string vector attribute `key`, or empty when absent or of another type.
std::vector<std::string> read_string_list_attribute(hid_t object, const std::string& key);
// Reads the scalar numeric attribute `key` into `value`; false when absent or not numeric.
bool read_number_attribute(hid_t object, const std::string& key, double& value);

// Opens the group `link` under `parent`, creating it (with a `name` attribute holding
// `original_name`, when given) if missing.
Hdf5Handle open_or_create_group(hid_t parent, const std::string& link, const std::string& original_name = "");
// Opens (creating) the group chain `relative` ("a/b") under `base`; "" returns base.
Hdf5Handle open_or_create_chain(Hdf5Handle base, const std::string& relative);
// True when every link of the chain `relative` ("a/b/c") exists under `group`.
bool chain_exists(hid_t group, const std::string& relative);
// The child link names of `group`, by name.
std::vector<std::string> child_links(hid_t group);
// "a/b/c" → ("a/b", "c"); "c" → ("", "c").
std::pair<std::string, std::string> split_path(const std::string& relative);

// A float64 dataset `link` under `parent`: rank 1 ([N]) when `as_vector`, else rows × cols.
void write_dataset(hid_t parent, const std::string& link, const Eigen::MatrixXd& values, bool as_vector);
// A uint8 [N] dataset (flags per sample).
void write_flags(hid_t parent, const std::string& link, const std::vector<std::uint8_t>& values);
// Reads a float64 dataset of rank 1 or 2 as rows × cols. Throws InputError naming `where`
// when it is absent, not a dataset, of another rank or not readable as float64.
Eigen::MatrixXd read_matrix(hid_t parent, const std::string& link, const std::string& where);
// A uint8 [N] dataset, or empty when `link` is absent. Throws InputError for another shape.
std::vector<std::uint8_t> read_flags(hid_t parent, const std::string& link, const std::string& where);

}  // namespace motionkit::detail
