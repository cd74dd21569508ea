#pragma once
// Internal: the checks an input HDF5 file passes before motionkit reads anything from it
// (docs/reliability.md, "Untrusted HDF5 input"). They read the heaps and the groups' object
// headers from the file's bytes where HDF5 1.10.8 trusts sizes and addresses it finds there, and
// otherwise use only calls that read links, object headers, datatypes and dataspaces (of
// attribute data only the metadata_keys list, once its values are checked), never a dataset's
// data or a link's target in another file: what the readers then do cannot follow a link out of
// the file, allocate more than the file could hold, or meet a datatype they do not convert.

#include <hdf5.h>

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <tuple>

#include "motionkit/core/error.hpp"

namespace motionkit::detail {

// The InputError for a file whose metadata HDF5 failed to decode. HDF5 1.10.8 can keep a
// half-decoded attribute message of such a file in its metadata cache and crash when the file
// is closed (docs/reliability.md, "Untrusted HDF5 input"): the opener leaves it open.
class DamagedHdf5 : public InputError {
 public:
  using InputError::InputError;
};

// The objects of the global heap collections of a file: (byte offset of the collection, object
// index) → the object's size in bytes.
using GlobalHeapObjects = std::map<std::pair<std::uint64_t, std::uint32_t>, std::uint64_t>;

// `text` with every byte < 0x20 and 0x7f written as \xNN and backslashes as \\, so that a
// name from a file cannot reach a terminal as an escape sequence.
std::string printable(const std::string& text);

// Whether `path` (the same device, inode, size and modification time) passed
// check_untrusted_file earlier in this process: the checks below are then skipped.
bool passed_before(const std::filesystem::path& path);

// The identity passed_before compares (device, inode, size, modification time in ns), or
// nullopt when `path` cannot be stat'ed.
std::optional<std::tuple<std::uint64_t, std::uint64_t, std::uint64_t, std::int64_t>> file_identity(
    const std::filesystem::path& path);
// Records that the file of `identity` passed the checks (in another process: check_results_files).
void remember_passed(const std::tuple<std::uint64_t, std::uint64_t, std::uint64_t, std::int64_t>& identity);

// Checks, from the bytes of `path` and before HDF5 opens it, the heaps HDF5 1.10.8 decodes
// trusting their sizes: every global heap collection (where variable-length strings live;
// wherever the signature "GCOL", version 1, occurs) must fit the file with its objects tiling it
// exactly, and every local heap ("HEAP", version 0: a group's link names) stored with its data
// must fit the file. Throws InputError "<path>: global heap collection at byte N: <rule>" (or
// "local heap at byte N"). Reads the whole file once. Returns the global heap objects found, for
// the checks below.
GlobalHeapObjects check_heaps(const std::filesystem::path& path);

// Checks the attributes of the root group of the open file `file` (of `file_size` bytes), the
// only part read to tell a motionkit file from another HDF5 file. Throws InputError
// "<label>: /: <attribute>: <rule>".
// Each variable-length value of a checked attribute must name one of `heaps`, of at least its
// length (the header bytes are read for that; docs/reliability.md).
void check_root_attributes(hid_t file, const std::string& label, std::uint64_t file_size,
                           const GlobalHeapObjects& heaps);

// Checks, from the file's bytes, the object header of every object of the open file `file`
// (`file_size` bytes) as check_untrusted_file checks those it walks: symbol table addresses
// inside the file, attribute names NUL-terminated within their message, variable-length
// attribute values naming one of `heaps`. For a file whose attributes another library opens
// by name (matio reading MAT 7.3). Precondition: the file has hard links only. Throws
// InputError "<label>: <object path>: <rule>".
void check_object_headers(hid_t file, const std::string& label, std::uint64_t file_size,
                          const GlobalHeapObjects& heaps);

// Checks the whole open file `file`, read from `path`: every link (hard links only, or soft
// links that stay inside their group through hard links; no external or user-defined link, no
// object reached by two hard links), the object kind at each place of the layout
// (docs/hdf5-schema.md), every dataset's datatype, dataspace, storage and filters, the
// datatype, dataspace and variable-length values (against `heaps`) of each attribute the readers
// read (by name: attributes are never listed), the trial metadata keys, and that no link,
// metadata key or table column name holds a control character. Throws InputError
// "<path>: <object path>: <rule>" for the first rule broken. A file that passed is remembered
// (passed_before).
void check_untrusted_file(hid_t file, const std::filesystem::path& path, const GlobalHeapObjects& heaps);

}  // namespace motionkit::detail
