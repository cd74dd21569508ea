#include "hdf5_untrusted.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cstring>
#include <fstream>
#include <mutex>
#include <set>
#include <string_view>
#include <tuple>
#include <unordered_set>
#include <vector>

#include "hdf5_handle.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/metadata.hpp"

namespace motionkit::detail {

namespace {

// Limits (docs/reliability.md, "Untrusted HDF5 input").
constexpr int kMaxDepth = 32;                             // groups below the root
constexpr int kMaxRank = 2;                               // motionkit writes rank 0 (attributes), 1 and 2
constexpr size_t kMaxStringBytes = size_t{1} << 20;       // one fixed-length string (a cell, an attribute)
constexpr int kMaxMembers = 4096;                         // columns of a table
constexpr std::uint64_t kMaxChunkBytes = std::uint64_t{64} << 20;  // one chunk of a chunked dataset
constexpr size_t kMaxSoftTarget = 4096;                   // bytes of a soft link's target path

// The little-endian u64 at `p` (HDF5's byte order for addresses and lengths).
std::uint64_t u64le(const unsigned char* p) {
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = v << 8 | p[i];
  return v;
}

bool has_control(std::string_view text) {
  return std::any_of(text.begin(), text.end(), [](char c) {
    const auto u = static_cast<unsigned char>(c);
    return u < 0x20 || u == 0x7f;
  });
}

// Where an object is stored, to tell two links to one object apart from two objects.
struct ObjectKey {
  std::string bytes;
  bool operator<(const ObjectKey& other) const { return bytes < other.bytes; }
};

struct ObjectFacts {
  H5O_type_t type = H5O_TYPE_UNKNOWN;
  ObjectKey key;
};

// Facts of the object `name` under `group` (following a link the caller has checked).
bool object_facts(hid_t group, const char* name, ObjectFacts& facts) {
#if H5_VERSION_GE(1, 12, 0)
  H5O_info2_t info;
  if (H5Oget_info_by_name3(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return false;
  facts.key.bytes.assign(reinterpret_cast<const char*>(&info.token), sizeof info.token);
#else
  H5O_info_t info;
  if (H5Oget_info_by_name2(group, name, &info, H5O_INFO_BASIC, H5P_DEFAULT) < 0) return false;
  facts.key.bytes.assign(reinterpret_cast<const char*>(&info.addr), sizeof info.addr);
#endif
  facts.type = info.type;
  return true;
}

// What the layout (docs/hdf5-schema.md) puts at a place: the roles the walk checks.
// channel_data: a channel's values or t (float64 vectors).
enum class Role { root, subjects, subject, trials, trial, t, raw, invalid, channels, channel, channel_data, summary, other };

struct Link {
  std::string name;
  H5L_type_t type;
};

class Walker {
 public:
  Walker(hid_t file, std::string label, std::uint64_t file_size)
      : file_(file), label_(std::move(label)), file_size_(file_size), budget_(file_size / 8 + 4096) {}

  [[noreturn]] void fail(const std::string& where, const std::string& rule) const {
    throw InputError(printable(label_) + ": " + printable(where) + ": " + rule);
  }
  // For a call HDF5 failed on: the file's metadata is damaged.
  [[noreturn]] void damaged(const std::string& where, const std::string& rule) const {
    throw DamagedHdf5(printable(label_) + ": " + printable(where) + ": " + rule);
  }

  // Checks the attributes `names` of `object` that it has, by name. Attributes are never
  // listed: H5Aiterate2 builds a table of every attribute message, and when one does not decode
  // HDF5 1.10.8 leaves it half-built and segfaults in H5A__close when the file is closed.
  void attributes(hid_t object, const std::string& where, const std::vector<std::string>& names) {
    for (const auto& name : names) {
      const htri_t exists = H5Aexists(object, name.c_str());
      if (exists < 0) damaged(where + ": attribute '" + name + "'", "cannot be looked up (damaged object header)");
      if (exists > 0) attribute(object, where, name);
    }
  }

  // The attributes the readers read, by the role of the group.
  static const std::vector<std::string>& read_attributes(Role role) {
    static const std::vector<std::string> root = {"format", "format_version", "software_version", "created",
                                                  "command_line", "config"};
    static const std::vector<std::string> named = {"name"};
    static const std::vector<std::string> trial = {"name", "unit", "source_file", "source_columns", "metadata_keys"};
    static const std::vector<std::string> channel = {"name", "unit"};
    static const std::vector<std::string> none;
    return role == Role::root      ? root
           : role == Role::subject ? named
           : role == Role::trial   ? trial
           : role == Role::channel ? channel
                                   : none;
  }

  // Opens the file's bytes for the structures read from them, with the global heap objects
  // check_heaps found (nullptr: not known, variable-length values are not compared with them).
  void prepare(const GlobalHeapObjects* heaps) {
    Hdf5Handle create(H5Fget_create_plist(file_), H5Pclose);
    hsize_t userblock = 0;
    if (create.valid()) H5Pget_userblock(create.get(), &userblock);
    base_ = userblock;
    heaps_ = heaps;
    bytes_.open(label_, std::ios::binary);
  }

  void walk_root() {
    Hdf5Handle root(H5Gopen2(file_, "/", H5P_DEFAULT), H5Gclose);
    if (!root.valid()) damaged("/", "the root group cannot be opened");
    ObjectFacts facts;
    if (!object_facts(file_, "/", facts)) damaged("/", "the root group cannot be read");
    seen_.insert(facts.key);
    header_messages(facts, "/", true);
    group(root.get(), "", Role::root, 0);
  }

  // The header messages (header_messages, attributes included) of every object of the file,
  // found by H5Ovisit (each object once, through hard links: the caller has refused others).
  void every_header() {
    std::vector<std::pair<std::string, ObjectFacts>> objects;
#if H5_VERSION_GE(1, 12, 0)
    const herr_t status = H5Ovisit3(
        file_, H5_INDEX_NAME, H5_ITER_INC,
        [](hid_t, const char* name, const H5O_info2_t* info, void* out) -> herr_t {
          ObjectFacts facts;
          facts.type = info->type;
          facts.key.bytes.assign(reinterpret_cast<const char*>(&info->token), sizeof info->token);
          static_cast<std::vector<std::pair<std::string, ObjectFacts>>*>(out)->emplace_back(name, facts);
          return 0;
        },
        &objects, H5O_INFO_BASIC);
#else
    const herr_t status = H5Ovisit2(
        file_, H5_INDEX_NAME, H5_ITER_INC,
        [](hid_t, const char* name, const H5O_info_t* info, void* out) -> herr_t {
          ObjectFacts facts;
          facts.type = info->type;
          facts.key.bytes.assign(reinterpret_cast<const char*>(&info->addr), sizeof info->addr);
          static_cast<std::vector<std::pair<std::string, ObjectFacts>>*>(out)->emplace_back(name, facts);
          return 0;
        },
        &objects, H5O_INFO_BASIC);
#endif
    if (status < 0) damaged("/", "its objects cannot be listed (damaged group)");
    for (const auto& [name, facts] : objects) header_messages(facts, std::string(name == "." ? "/" : "/" + name), true);
  }

  // The root group's attributes `names`, with the variable-length values in its header.
  void root_attributes(const std::vector<std::string>& names) {
    Hdf5Handle root(H5Gopen2(file_, "/", H5P_DEFAULT), H5Gclose);
    if (!root.valid()) damaged("/", "the root group cannot be opened");
    ObjectFacts facts;
    if (!object_facts(file_, "/", facts)) damaged("/", "the root group cannot be read");
    header_messages(facts, "/", true);
    attributes(root.get(), "/", names);
  }

 private:
  // Messages of a group's version 1 object header (the layout motionkit writes), read from the
  // file's bytes; headers of version 2 ("OHDR") are left to HDF5.
  // - The symbol table message's B-tree and local heap addresses must lie inside the file:
  //   HDF5 1.10.8 reads a local heap at an address near 2^64 through its metadata accumulator
  //   with a wrapped bound (a wild memcpy).
  // - With `attributes`, each variable-length value of an attribute message (length u32, heap
  //   collection address u64, object index u32) must name a global heap object check_heaps
  //   found, of at least that many bytes: HDF5 1.10.8 allocates and clears the length given
  //   before it reads the object (0xfffffffe: about 4 GiB) and indexes the collection's objects
  //   unchecked.
  void header_messages(const ObjectFacts& facts, const std::string& where, bool attributes) {
    std::uint64_t address = 0;
    std::memcpy(&address, facts.key.bytes.data(), std::min(sizeof address, facts.key.bytes.size()));
    unsigned char prefix[16];
    if (!read_at(base_ + address, prefix, sizeof prefix) || prefix[0] != 1) return;
    const unsigned messages = prefix[2] | prefix[3] << 8;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> chunks = {{base_ + address + 16, u32(prefix + 8)}};
    unsigned seen = 0;
    for (size_t c = 0; c < chunks.size() && c < 64 && seen < messages; ++c) {
      const auto [start, length] = chunks[c];
      if (length > file_size_) return;
      std::vector<unsigned char> chunk(static_cast<size_t>(length));
      if (!read_at(start, chunk.data(), chunk.size())) return;
      for (size_t at = 0; at + 8 <= chunk.size() && seen < messages; ++seen) {
        const unsigned type = chunk[at] | chunk[at + 1] << 8, size = chunk[at + 2] | chunk[at + 3] << 8;
        if (size > chunk.size() - at - 8) return;
        const unsigned char* data = chunk.data() + at + 8;
        if (type == 0x10 && size >= 16) chunks.emplace_back(base_ + u64(data), u64(data + 8));
        if (type == 0x11 && size >= 16) {
          const std::uint64_t btree = u64(data), heap = u64(data + 8);
          if (btree >= file_size_ || heap >= file_size_ || file_size_ - heap < 32 + base_) {
            fail(where, "symbol table message points past the end of the file (B-tree at " + std::to_string(btree) +
                            ", local heap at " + std::to_string(heap) + "; the file has " + std::to_string(file_size_) +
                            " bytes)");
          }
        }
        if (type == 0x0C && attributes && heaps_) attribute_values(data, size, where);
        at += 8 + size;
      }
    }
  }

  // The variable-length values of the attribute message `data` (`size` bytes); see
  // header_messages. A message that does not parse is left to HDF5, which refuses it.
  void attribute_values(const unsigned char* data, size_t size, const std::string& where) const {
    if (size < 8) return;
    const unsigned version = data[0], flags = data[1];
    const size_t name_size = data[2] | data[3] << 8, type_size = data[4] | data[5] << 8, space_size = data[6] | data[7] << 8;
    auto pad = [&](size_t n) { return version == 1 ? (n + 7) / 8 * 8 : n; };
    // HDF5 1.10.8 copies the name with strdup: its NUL must lie inside the name's bytes.
    const size_t name_start = version == 3 ? 9 : 8;
    if (name_size == 0 || name_start + name_size > size || !std::memchr(data + name_start, 0, name_size)) {
      fail(where, "an attribute message's name is not NUL-terminated within its " + std::to_string(name_size) +
                      " bytes");
    }
    if (version < 1 || version > 3 || (version > 1 && (flags & 3))) return;  // shared datatype or dataspace
    size_t off = version == 3 ? 9 : 8;
    const size_t name_at = off;
    off += pad(name_size);
    const size_t type_at = off;
    off += pad(type_size);
    const size_t space_at = off;
    off += pad(space_size);
    const std::string name(reinterpret_cast<const char*>(data + name_at), strnlen(reinterpret_cast<const char*>(data + name_at), name_size));
    const std::string at = where + ": attribute '" + printable(name) + "'";
    // HDF5 1.10.8 steps over the datatype and dataspace by their declared sizes and copies the
    // value from there, unchecked against the message's end.
    if (off > size) {
      fail(at, "its name, datatype and dataspace take " + std::to_string(off) + " bytes of a message of " +
                   std::to_string(size));
    }
    if (type_size < 8 || space_size < 4) return;
    const unsigned char* space = data + space_at;
    const unsigned space_version = space[0], rank = space[1];
    std::uint64_t count = 1;
    if (space_version == 2 && space[3] == 2) count = 0;  // null dataspace
    const size_t dims_at = space_version == 1 ? 8 : 4;
    if (rank > 32 || dims_at + 8 * size_t{rank} > space_size) return;
    for (unsigned r = 0; r < rank; ++r) {
      const std::uint64_t dim = u64(space + dims_at + 8 * r);
      if (dim && count > (size - off) / dim) {
        fail(at, "its dataspace declares more elements than its message's " + std::to_string(size - off) +
                     " bytes of value hold");
      }
      count *= dim;
    }
    const std::uint64_t element_bytes = u32(data + type_at + 4);  // the datatype's size in the file
    if (element_bytes > 0 && count > (size - off) / element_bytes) {
      fail(at, "its value of " + std::to_string(count) + " elements of " + std::to_string(element_bytes) +
                   " bytes exceeds the message's " + std::to_string(size - off) + " bytes after its dataspace");
    }
    if ((data[type_at] & 0x0f) != 9) return;  // not variable-length
    // The base type's size (a string's character, a sequence's element) follows the
    // variable-length type's 8-byte head; HDF5 allocates length × that size.
    const std::uint64_t element = type_size >= 16 ? u32(data + type_at + 12) : 0;
    if (count > (size - off) / 16) return;
    for (std::uint64_t k = 0; k < count; ++k) {
      const unsigned char* value = data + off + 16 * k;
      const std::uint32_t length = u32(value), index = u32(value + 12);
      const std::uint64_t collection = u64(value + 4);
      if (length == 0) continue;
      const auto found = heaps_->find({base_ + collection, index});
      if (found == heaps_->end()) {
        fail(at, "variable-length value points to no global heap object (collection at byte " +
                     std::to_string(base_ + collection) + ", object " + std::to_string(index) + ")");
      }
      if (element == 0 || length > found->second / element) {
        fail(at, "variable-length value of length " + std::to_string(length) + " (" + std::to_string(element) +
                     "-byte elements) in a global heap object of " + std::to_string(found->second) + " bytes");
      }
    }
  }

  static std::uint64_t u64(const unsigned char* p) {
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = v << 8 | p[i];
    return v;
  }
  static std::uint32_t u32(const unsigned char* p) { return p[0] | p[1] << 8 | p[2] << 16 | std::uint32_t{p[3]} << 24; }

  bool read_at(std::uint64_t at, unsigned char* out, size_t size) {
    if (!bytes_ || at > file_size_ || size > file_size_ - at) {
      bytes_.clear();
      return false;
    }
    bytes_.seekg(static_cast<std::streamoff>(at));
    if (!bytes_.read(reinterpret_cast<char*>(out), static_cast<std::streamsize>(size))) {
      bytes_.clear();
      return false;
    }
    return true;
  }

  // Checks one attribute: a name without control characters; a number (IEEE float, standard
  // integer) or a string (fixed length up to kMaxStringBytes, or variable length); scalar or
  // rank 1; no more elements than the file could store.
  void attribute(hid_t object, const std::string& where, const std::string& name) {
    const std::string at = where + ": attribute '" + name + "'";
    if (has_control(name)) fail(at, "name holds a control character");
    Hdf5Handle attr(H5Aopen(object, name.c_str(), H5P_DEFAULT), H5Aclose);
    if (!attr.valid()) damaged(at, "cannot be opened (damaged attribute message)");
    Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
    if (!type.valid()) damaged(at, "its datatype cannot be read");
    const H5T_class_t cls = H5Tget_class(type.get());
    if (cls == H5T_STRING) {
      if (H5Tis_variable_str(type.get()) <= 0) string_size(type.get(), at);
    } else if (cls == H5T_FLOAT || cls == H5T_INTEGER) {
      number(type.get(), at);
    } else {
      fail(at, class_name(cls) + "; attributes are numbers or strings");
    }
    Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
    extent(space.get(), at, 1, H5Tget_size(type.get()));
  }

  static std::string class_name(H5T_class_t cls) {
    switch (cls) {
      case H5T_INTEGER: return "integer type";
      case H5T_FLOAT: return "float type";
      case H5T_TIME: return "time type";
      case H5T_STRING: return "string type";
      case H5T_BITFIELD: return "bitfield type";
      case H5T_OPAQUE: return "opaque type";
      case H5T_COMPOUND: return "compound type";
      case H5T_REFERENCE: return "reference type";
      case H5T_ENUM: return "enum type";
      case H5T_VLEN: return "variable-length sequence type";
      case H5T_ARRAY: return "array type";
      default: return "unreadable datatype";
    }
  }

  // IEEE float of 4 or 8 bytes, or a standard integer of 1, 2, 4 or 8 bytes (either order).
  void number(hid_t type, const std::string& at) const {
    static const hid_t floats[] = {H5T_IEEE_F32LE, H5T_IEEE_F32BE, H5T_IEEE_F64LE, H5T_IEEE_F64BE};
    static const hid_t integers[] = {H5T_STD_I8LE,  H5T_STD_I8BE,  H5T_STD_U8LE,  H5T_STD_U8BE,
                                     H5T_STD_I16LE, H5T_STD_I16BE, H5T_STD_U16LE, H5T_STD_U16BE,
                                     H5T_STD_I32LE, H5T_STD_I32BE, H5T_STD_U32LE, H5T_STD_U32BE,
                                     H5T_STD_I64LE, H5T_STD_I64BE, H5T_STD_U64LE, H5T_STD_U64BE};
    if (H5Tget_class(type) == H5T_FLOAT) {
      for (hid_t known : floats)
        if (H5Tequal(type, known) > 0) return;
      fail(at, "float type of " + std::to_string(H5Tget_size(type)) + " bytes that is not IEEE binary32 or binary64");
    }
    for (hid_t known : integers)
      if (H5Tequal(type, known) > 0) return;
    fail(at, "integer type of " + std::to_string(H5Tget_size(type)) + " bytes that is not a standard 8-64 bit integer");
  }

  void string_size(hid_t type, const std::string& at) const {
    const size_t size = H5Tget_size(type);
    if (size == 0 || size > kMaxStringBytes) {
      fail(at, "fixed-length string of " + std::to_string(size) + " bytes; at most " +
                   std::to_string(kMaxStringBytes));
    }
  }

  // Checks a dataspace: simple (rank ≤ max_rank), scalar or null; elements × element_size
  // within the file's size. Returns the rank (0 for scalar and null).
  int extent(hid_t space, const std::string& at, int max_rank, size_t element_size) const {
    if (space < 0) damaged(at, "its dataspace cannot be read");
    const H5S_class_t cls = H5Sget_simple_extent_type(space);
    if (cls == H5S_NULL || cls == H5S_SCALAR) return 0;
    if (cls != H5S_SIMPLE) fail(at, "dataspace of unknown kind");
    const int rank = H5Sget_simple_extent_ndims(space);
    if (rank < 0 || rank > max_rank) {
      fail(at, "rank " + std::to_string(rank) + "; at most " + std::to_string(max_rank));
    }
    hsize_t dims[H5S_MAX_RANK];
    H5Sget_simple_extent_dims(space, dims, nullptr);
    std::uint64_t bytes = element_size;
    std::string shape;
    for (int i = 0; i < rank; ++i) {
      shape += (i ? " x " : "") + std::to_string(dims[i]);
      if (dims[i] && bytes > file_size_ / dims[i]) bytes = file_size_ + 1;
      else bytes *= dims[i];
    }
    if (bytes > file_size_) {
      fail(at, "dimensions " + shape + " of " + std::to_string(element_size) + "-byte elements need more than the file's " +
                   std::to_string(file_size_) + " bytes");
    }
    return rank;
  }

  // Checks a dataset's datatype: a number, a fixed-length string, or (rank 1) a compound of
  // numbers and fixed-length strings with printable member names.
  void dataset_type(hid_t type, const std::string& at) const {
    const H5T_class_t cls = H5Tget_class(type);
    if (cls == H5T_FLOAT || cls == H5T_INTEGER) return number(type, at);
    if (cls == H5T_STRING) {
      if (H5Tis_variable_str(type) > 0) fail(at, "variable-length string; motionkit datasets hold fixed-length strings");
      return string_size(type, at);
    }
    if (cls != H5T_COMPOUND) fail(at, class_name(cls) + "; datasets are numbers, fixed-length strings or tables");
    const int members = H5Tget_nmembers(type);
    if (members < 1 || members > kMaxMembers) {
      fail(at, "table of " + std::to_string(members) + " columns; 1 to " + std::to_string(kMaxMembers));
    }
    for (int i = 0; i < members; ++i) {
      char* raw = H5Tget_member_name(type, static_cast<unsigned>(i));
      const std::string name = raw ? raw : "";
      H5free_memory(raw);
      const std::string column = at + ": column '" + name + "'";
      if (name.empty()) fail(at + ": column " + std::to_string(i), "has no name");
      if (has_control(name)) fail(column, "name holds a control character");
      Hdf5Handle member(H5Tget_member_type(type, static_cast<unsigned>(i)), H5Tclose);
      if (!member.valid()) damaged(column, "its datatype cannot be read");
      const H5T_class_t member_class = H5Tget_class(member.get());
      if (member_class == H5T_FLOAT || member_class == H5T_INTEGER) {
        number(member.get(), column);
      } else if (member_class == H5T_STRING) {
        if (H5Tis_variable_str(member.get()) > 0) {
          fail(column, "variable-length string; table columns hold fixed-length strings");
        }
        string_size(member.get(), column);
      } else {
        fail(column, class_name(member_class) + "; table columns are numbers or fixed-length strings");
      }
    }
  }

  // Checks a dataset and returns its rank and datatype class.
  std::pair<int, H5T_class_t> dataset(hid_t group, const std::string& link, const std::string& where) {
    Hdf5Handle set(H5Dopen2(group, link.c_str(), H5P_DEFAULT), H5Dclose);
    if (!set.valid()) damaged(where, "dataset cannot be opened (damaged object header)");
    Hdf5Handle type(H5Dget_type(set.get()), H5Tclose);
    if (!type.valid()) damaged(where, "its datatype cannot be read");
    dataset_type(type.get(), where);
    const H5T_class_t cls = H5Tget_class(type.get());
    const size_t element = H5Tget_size(type.get());
    Hdf5Handle space(H5Dget_space(set.get()), H5Sclose);
    const int rank = extent(space.get(), where, cls == H5T_COMPOUND ? 1 : kMaxRank, element);
    Hdf5Handle create(H5Dget_create_plist(set.get()), H5Pclose);
    if (!create.valid()) damaged(where, "its creation properties cannot be read");
    const int filters = H5Pget_nfilters(create.get());
    if (filters != 0) {
      std::string name = "unreadable";
      if (filters > 0) {
        unsigned flags = 0;
        size_t count = 0;
        char text[64] = {};
        const H5Z_filter_t id = H5Pget_filter2(create.get(), 0, &flags, &count, nullptr, sizeof text, text, nullptr);
        name = "'" + std::string(text, strnlen(text, sizeof text)) + "' (id " + std::to_string(id) + ")";
      }
      fail(where, "filter " + printable(name) + "; motionkit datasets are stored without filters");
    }
    if (H5Pget_external_count(create.get()) != 0) fail(where, "raw data in external files; never read");
    const H5D_layout_t layout = H5Pget_layout(create.get());
    if (layout == H5D_CHUNKED) {
      hsize_t chunk[H5S_MAX_RANK];
      const int chunk_rank = H5Pget_chunk(create.get(), H5S_MAX_RANK, chunk);
      if (chunk_rank != std::max(rank, 1)) fail(where, "chunks of rank " + std::to_string(chunk_rank));
      std::uint64_t bytes = element;
      for (int i = 0; i < chunk_rank; ++i) {
        if (chunk[i] == 0 || bytes > kMaxChunkBytes / chunk[i]) bytes = kMaxChunkBytes + 1;
        else bytes *= chunk[i];
      }
      if (bytes > kMaxChunkBytes) {
        fail(where, "chunks of more than " + std::to_string(kMaxChunkBytes >> 20) + " MiB");
      }
    } else if (layout == H5D_CONTIGUOUS || layout == H5D_COMPACT) {
      // The storage holds exactly the elements (HDF5 1.10.8 copies elements × size out of a
      // compact dataset's smaller buffer), inside the file; contiguous data may be unallocated.
      const hssize_t points = H5Sget_simple_extent_npoints(space.get());
      const std::uint64_t bytes = points > 0 ? static_cast<std::uint64_t>(points) * element : 0;
      const std::uint64_t stored = H5Dget_storage_size(set.get());
      const haddr_t offset = layout == H5D_CONTIGUOUS ? H5Dget_offset(set.get()) : HADDR_UNDEF;
      const bool allocated = layout == H5D_COMPACT || offset != HADDR_UNDEF;
      if (bytes && allocated && stored != bytes) {
        fail(where, std::string(layout == H5D_COMPACT ? "compact" : "contiguous") + " storage of " +
                        std::to_string(stored) + " bytes for " + std::to_string(bytes) + " bytes of elements");
      }
      if (offset != HADDR_UNDEF && bytes && (offset > file_size_ || bytes > file_size_ - offset)) {
        fail(where, "data at byte " + std::to_string(offset) + " of " + std::to_string(bytes) +
                        " bytes runs past the end of the file (" + std::to_string(file_size_) + " bytes)");
      }
    } else {
      fail(where, layout == H5D_VIRTUAL ? "virtual dataset (data from other datasets or files); never read"
                                        : "unknown storage layout");
    }
    return {rank, cls};
  }

  // The soft link `link` in `group` (at `where`): its target must be a relative path of hard
  // links below the group, naming an existing object.
  void soft_link(hid_t group, const std::string& link, const std::string& where, size_t size) {
    if (size == 0 || size > kMaxSoftTarget) fail(where, "soft link with a target of " + std::to_string(size) + " bytes");
    std::string target(size, '\0');
    if (H5Lget_val(group, link.c_str(), target.data(), size, H5P_DEFAULT) < 0) damaged(where, "soft link cannot be read");
    target.resize(strnlen(target.c_str(), size));
    const std::string shown = "soft link to '" + printable(target) + "'";
    if (target.empty() || target.front() == '/') fail(where, shown + " leaves its group; soft links are never followed out of it");
    std::string prefix;
    size_t start = 0;
    while (start <= target.size()) {
      size_t end = target.find('/', start);
      if (end == std::string::npos) end = target.size();
      const std::string part = target.substr(start, end - start);
      if (part.empty() || part == "." || part == "..") {
        fail(where, shown + " leaves its group; soft links are never followed out of it");
      }
      prefix += (prefix.empty() ? "" : "/") + part;
      if (H5Lexists(group, prefix.c_str(), H5P_DEFAULT) <= 0) fail(where, shown + " does not resolve");
      H5L_info_t info;
      if (H5Lget_info(group, prefix.c_str(), &info, H5P_DEFAULT) < 0 || info.type != H5L_TYPE_HARD) {
        fail(where, shown + " passes through '" + printable(prefix) + "', which is not a hard link");
      }
      start = end + 1;
    }
  }

  void expect_kind(const std::string& where, H5O_type_t type, Role role) const {
    const bool wants_group = role == Role::subjects || role == Role::subject || role == Role::trials ||
                             role == Role::trial || role == Role::channels || role == Role::channel ||
                             role == Role::summary;
    const bool wants_dataset = role == Role::t || role == Role::raw || role == Role::invalid || role == Role::channel_data;
    if (wants_group && type != H5O_TYPE_GROUP) fail(where, "is a " + kind(type) + "; the layout needs a group here");
    if (wants_dataset && type != H5O_TYPE_DATASET) fail(where, "is a " + kind(type) + "; the layout needs a dataset here");
    if (type != H5O_TYPE_GROUP && type != H5O_TYPE_DATASET) fail(where, "is a " + kind(type) + "; only groups and datasets are read");
  }

  static std::string kind(H5O_type_t type) {
    switch (type) {
      case H5O_TYPE_GROUP: return "group";
      case H5O_TYPE_DATASET: return "dataset";
      case H5O_TYPE_NAMED_DATATYPE: return "named datatype";
      default: return "object of unknown kind";
    }
  }

  static Role child_role(Role parent, const std::string& name) {
    switch (parent) {
      case Role::root: return name == "subjects" ? Role::subjects : name == "summary" ? Role::summary : Role::other;
      case Role::subjects: return Role::subject;
      case Role::subject: return name == "trials" ? Role::trials : Role::other;
      case Role::trials: return Role::trial;
      case Role::trial:
        return name == "t"          ? Role::t
               : name == "raw"      ? Role::raw
               : name == "invalid"  ? Role::invalid
               : name == "channels" ? Role::channels
                                    : Role::other;
      case Role::channels: return Role::channel;
      case Role::channel: return name == "values" || name == "t" ? Role::channel_data : Role::other;
      default: return Role::other;
    }
  }

  // The metadata of a trial group: metadata_keys lists distinct, non-reserved names without
  // control characters, each of a scalar number or string attribute.
  void metadata(hid_t trial, const std::string& where) {
    if (H5Aexists(trial, "metadata_keys") <= 0) return;
    const std::string at = where + ": attribute 'metadata_keys'";
    {
      Hdf5Handle attr(H5Aopen(trial, "metadata_keys", H5P_DEFAULT), H5Aclose);
      Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
      Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
      if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0 ||
          H5Sget_simple_extent_ndims(space.get()) != 1) {
        fail(at, "not a vector of variable-length strings");
      }
    }
    const auto& reserved = reserved_metadata_keys();
    std::set<std::string> keys;
    for (const auto& key : read_string_list_attribute(trial, "metadata_keys")) {
      if (key.empty()) fail(at, "an empty key");
      if (has_control(key)) fail(at, "key '" + printable(key) + "' holds a control character");
      if (std::find(reserved.begin(), reserved.end(), key) != reserved.end()) {
        fail(at, "key '" + key + "' is reserved (" + [&] {
          std::string list;
          for (const auto& r : reserved) list += (list.empty() ? "" : ", ") + r;
          return list;
        }() + ")");
      }
      if (!keys.insert(key).second) fail(at, "key '" + key + "' appears twice");
      if (H5Aexists(trial, key.c_str()) <= 0) fail(at, "key '" + key + "' has no attribute");
      attribute(trial, where, key);
      Hdf5Handle attr(H5Aopen(trial, key.c_str(), H5P_DEFAULT), H5Aclose);
      Hdf5Handle type(H5Aget_type(attr.get()), H5Tclose);
      Hdf5Handle space(H5Aget_space(attr.get()), H5Sclose);
      const H5T_class_t cls = H5Tget_class(type.get());
      if (H5Sget_simple_extent_type(space.get()) != H5S_SCALAR || (cls != H5T_FLOAT && cls != H5T_INTEGER && cls != H5T_STRING)) {
        fail(where + ": attribute '" + key + "'", "metadata is a scalar number or string");
      }
    }
  }

  void group(hid_t handle, const std::string& where, Role role, int depth) {
    if (depth > kMaxDepth) fail(where, "groups nested deeper than " + std::to_string(kMaxDepth));
    // Only the attributes the readers read are decoded (docs/reliability.md, "Known crashes").
    attributes(handle, where.empty() ? "/" : where, read_attributes(role));
    if (role == Role::trial) metadata(handle, where);
    std::vector<Link> links;
    hsize_t index = 0;
    const herr_t status = H5Literate(
        handle, H5_INDEX_NAME, H5_ITER_INC, &index,
        [](hid_t, const char* name, const H5L_info_t* info, void* out) -> herr_t {
          static_cast<std::vector<Link>*>(out)->push_back({name, info->type});
          return 0;
        },
        &links);
    if (status < 0) damaged(where.empty() ? "/" : where, "its links cannot be listed (damaged group)");
    for (const auto& link : links) {
      const std::string at = where + "/" + link.name;
      if (budget_-- == 0) fail(at, "more objects than the file's size allows");
      if (has_control(link.name)) fail(at, "link name holds a control character (motionkit writes them as %XX)");
      if (link.name == "." || link.name == "..") fail(at, "link named '" + link.name + "'");
      if (link.type == H5L_TYPE_EXTERNAL) {
        std::string shown;
        H5L_info_t info;
        if (H5Lget_info(handle, link.name.c_str(), &info, H5P_DEFAULT) >= 0 && info.u.val_size <= kMaxSoftTarget) {
          std::vector<char> value(info.u.val_size + 1, '\0');
          const char* file = nullptr;
          const char* object = nullptr;
          unsigned flags = 0;
          if (H5Lget_val(handle, link.name.c_str(), value.data(), info.u.val_size, H5P_DEFAULT) >= 0 &&
              H5Lunpack_elink_val(value.data(), info.u.val_size, &flags, &file, &object) >= 0 && file && object) {
            shown = " to '" + printable(file) + ":" + printable(object) + "'";
          }
        }
        fail(at, "external link" + shown + "; links to other files are never followed");
      }
      if (link.type == H5L_TYPE_SOFT) {
        H5L_info_t info;
        if (H5Lget_info(handle, link.name.c_str(), &info, H5P_DEFAULT) < 0) damaged(at, "link cannot be read");
        soft_link(handle, link.name, at, info.u.val_size);
      } else if (link.type != H5L_TYPE_HARD) {
        fail(at, "user-defined link (type " + std::to_string(static_cast<int>(link.type)) + "); never followed");
      }
      ObjectFacts facts;
      if (!object_facts(handle, link.name.c_str(), facts)) damaged(at, "object cannot be read (damaged object header)");
      const Role role_here = child_role(role, link.name);
      expect_kind(at, facts.type, role_here);
      if (link.type == H5L_TYPE_SOFT) {
        // Its target, below this group through hard links, is walked where those lead.
        if (facts.type == H5O_TYPE_DATASET && role_here != Role::other) dataset(handle, link.name, at);
        continue;
      }
      if (!seen_.insert(facts.key).second) fail(at, "a second hard link to an object linked elsewhere in the file");
      if (facts.type == H5O_TYPE_GROUP) {
        header_messages(facts, at, !read_attributes(role_here).empty());
        Hdf5Handle child(H5Gopen2(handle, link.name.c_str(), H5P_DEFAULT), H5Gclose);
        if (!child.valid()) damaged(at, "group cannot be opened (damaged object header)");
        group(child.get(), at, role_here, depth + 1);
        continue;
      }
      const auto [rank, cls] = dataset(handle, link.name, at);
      if ((role_here == Role::t || role_here == Role::raw || role_here == Role::channel_data) && cls != H5T_FLOAT) {
        fail(at, class_name(cls) + "; " + link.name + " is float64");
      }
      if (role_here == Role::invalid && cls != H5T_INTEGER) fail(at, class_name(cls) + "; invalid is uint8");
      if ((role_here == Role::t || role_here == Role::invalid || role_here == Role::channel_data) && rank != 1) {
        fail(at, "rank " + std::to_string(rank) + "; " + link.name + " is a vector");
      }
      if (role_here == Role::raw && rank < 1) fail(at, "rank 0; raw is N x d");
    }
  }

  hid_t file_;
  std::string label_;
  std::uint64_t file_size_;
  std::uint64_t budget_;  // links the walk may still visit: bounded by the file's size
  std::uint64_t base_ = 0;  // where HDF5's addresses count from (the user block's size)
  std::ifstream bytes_;     // the file, for the structures HDF5 does not bound itself
  const GlobalHeapObjects* heaps_ = nullptr;
  std::set<ObjectKey> seen_;
};

// Files that passed, by (device, inode, size, modification time in ns).
using FileIdentity = std::tuple<std::uint64_t, std::uint64_t, std::uint64_t, std::int64_t>;
std::mutex checked_mutex;
std::set<FileIdentity> checked;

bool identity_of(const std::filesystem::path& path, FileIdentity& identity) {
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) return false;
  identity = {static_cast<std::uint64_t>(st.st_dev), static_cast<std::uint64_t>(st.st_ino),
              static_cast<std::uint64_t>(st.st_size),
              static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1000000000 + st.st_mtim.tv_nsec};
  return true;
}

// Checks the global heap collection whose signature is at byte `at` of `in` (a file of
// `file_size` bytes), as HDF5 1.10 decodes it (H5HG__cache_heap_deserialize, which trusts the
// sizes): version 1, a size that fits the file, and objects (index u16, references u16, 4
// reserved bytes, size u64, data padded to 8 bytes; index 0 is the free space, its size counting
// its header) that tile the collection exactly, each index once.
void check_collection(std::ifstream& in, std::uint64_t at, std::uint64_t file_size, const std::string& label,
                      GlobalHeapObjects& objects) {
  const std::string where = "global heap collection at byte " + std::to_string(at);
  auto fail = [&](const std::string& rule) { throw InputError(printable(label) + ": " + where + ": " + rule); };
  const auto u64 = u64le;
  unsigned char head[16];
  in.clear();
  in.seekg(static_cast<std::streamoff>(at));
  if (!in.read(reinterpret_cast<char*>(head), sizeof head)) fail("truncated");
  if (head[4] != 1) fail("version " + std::to_string(head[4]) + "; HDF5 reads version 1");
  const std::uint64_t size = u64(head + 8);
  if (size < 16 || size > file_size - at) {
    fail("size " + std::to_string(size) + " runs past the end of the file (" + std::to_string(file_size) + " bytes)");
  }
  std::vector<unsigned char> bytes(static_cast<size_t>(size));
  in.seekg(static_cast<std::streamoff>(at));
  if (!in.read(reinterpret_cast<char*>(bytes.data()), static_cast<std::streamsize>(size))) fail("truncated");
  std::set<unsigned> indices;
  std::uint64_t p = 16;
  while (p < size) {
    if (size - p < 16) break;  // a tail too small for an object header is free space
    const unsigned index = bytes[p] | bytes[p + 1] << 8;
    const std::uint64_t object = u64(bytes.data() + p + 8);
    const std::string rule = "object " + std::to_string(index) + " at byte " + std::to_string(at + p);
    std::uint64_t need = object;
    if (index != 0) {
      if (object > size - p - 16) fail(rule + " of " + std::to_string(object) + " bytes overruns the collection");
      need = 16 + (object + 7) / 8 * 8;
    }
    if (need < 16 || need > size - p) fail(rule + ": " + std::to_string(need) + " bytes overrun the collection");
    if (!indices.insert(index).second) fail(rule + ": index used twice");
    if (index != 0) objects[{at, index}] = object;
    p += need;
  }
}

// Checks the local heap (link names of a group) whose signature is at byte `at`. HDF5 1.10.8
// trusts its data segment size: stored after the 32-byte prefix (as HDF5 writes it), prefix and
// data are read in one piece of 32 + size bytes, and a size near 2^64 wraps that sum into a heap
// overflow; stored elsewhere, the metadata cache allocates `size` bytes before it reads them (an
// allocation of ≈ 2^64 bytes). The second rule applies to the heaps a version 1 symbol table
// message or the superblock points at (`referenced`, addresses relative to `base`), so that data
// which happen to hold the bytes "HEAP" are not taken for one; or, in a file with version 2
// object headers or superblock (`every_heap`), whose messages are not scanned, to every heap.
void check_local_heap(std::ifstream& in, std::uint64_t at, std::uint64_t base, std::uint64_t file_size,
                      const std::unordered_set<std::uint64_t>& referenced, bool every_heap,
                      const std::string& label) {
  unsigned char head[32];
  in.clear();
  in.seekg(static_cast<std::streamoff>(at));
  if (!in.read(reinterpret_cast<char*>(head), sizeof head)) return;  // too short to be one HDF5 reads
  const std::uint64_t size = u64le(head + 8), free_list = u64le(head + 16), data = u64le(head + 24);
  if (at < base) return;
  const bool contiguous = data == at - base + 32;
  if (!contiguous && !every_heap && !referenced.count(at - base)) return;
  const std::string where = "local heap at byte " + std::to_string(at);
  const std::uint64_t data_at = contiguous ? at + 32 : data;  // file offset, `base` still to add
  if (data_at > file_size || size > file_size - data_at || (!contiguous && base > file_size - data_at - size)) {
    throw InputError(printable(label) + ": " + where + ": data segment of " + std::to_string(size) + " bytes at " +
                     std::to_string(data_at + (contiguous ? 0 : base)) + " runs past the end of the file (" +
                     std::to_string(file_size) + " bytes)");
  }
  // The free list: blocks (next offset u64, size u64) chained from `free_list` to 1 (none), each
  // inside the segment. HDF5 1.10.8 follows the chain allocating a node per block, so a chain
  // that comes back to a block never ends (out of memory).
  std::vector<unsigned char> segment;
  std::set<std::uint64_t> visited;
  for (std::uint64_t block = free_list; block != 1;) {
    if (block > size || size - block < 16) {
      throw InputError(printable(label) + ": " + where + ": free list block at offset " + std::to_string(block) +
                       " outside its data segment of " + std::to_string(size) + " bytes");
    }
    if (!visited.insert(block).second) {
      throw InputError(printable(label) + ": " + where + ": free list comes back to the block at offset " +
                       std::to_string(block) + " (a cycle)");
    }
    if (segment.empty()) {
      segment.resize(static_cast<size_t>(size));
      in.clear();
      in.seekg(static_cast<std::streamoff>(data_at + (contiguous ? 0 : base)));
      if (!in.read(reinterpret_cast<char*>(segment.data()), static_cast<std::streamsize>(size))) return;
    }
    const std::uint64_t next = u64le(segment.data() + block), length = u64le(segment.data() + block + 8);
    if (length > size - block) {
      throw InputError(printable(label) + ": " + where + ": free list block at offset " + std::to_string(block) + " of " +
                       std::to_string(length) + " bytes overruns its data segment of " + std::to_string(size) + " bytes");
    }
    block = next;
  }
}

}  // namespace

GlobalHeapObjects check_heaps(const std::filesystem::path& path) {
  GlobalHeapObjects objects;
  std::ifstream in(path, std::ios::binary);
  if (!in) return objects;  // H5Fopen reports it
  std::error_code ec;
  const std::uint64_t file_size = std::filesystem::file_size(path, ec);
  if (ec) return objects;
  static const char global[8] = {'G', 'C', 'O', 'L', 1, 0, 0, 0};
  // A local heap: "HEAP", version 0 (HDF5 does not look at the 3 reserved bytes after it).
  static const char local[5] = {'H', 'E', 'A', 'P', 0};
  static const char superblock[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  // A symbol table message in a version 1 object header: type 0x0011, a size that is a multiple
  // of 8, flags and 3 reserved bytes (HDF5 reads neither), then the B-tree address and the local
  // heap address. HDF5 decodes the two addresses whatever the size.
  static const char symbol_table[2] = {'\x11', 0};
  // A version 2 object header, whose messages this scan does not parse.
  static const char header_v2[4] = {'O', 'H', 'D', 'R'};
  const std::string_view signatures[5] = {{global, 8}, {local, 5}, {superblock, 8}, {symbol_table, 2}, {header_v2, 4}};
  constexpr size_t kBlock = size_t{4} << 20;
  constexpr size_t kKept = 31;  // bytes re-scanned with the next block: a symbol table message's 24 + 7
  std::vector<char> block(kBlock + kKept);
  std::vector<std::uint64_t> found[3];
  std::unordered_set<std::uint64_t> referenced;  // local heap addresses symbol table messages name
  bool every_heap = false;  // version 2 object headers or superblock: check every heap found
  std::uint64_t offset = 0;                      // file offset of block[0]
  size_t kept = 0;                               // bytes carried over from the previous block
  while (true) {
    in.read(block.data() + kept, static_cast<std::streamsize>(kBlock));
    const size_t got = static_cast<size_t>(in.gcount()), have = kept + got;
    const bool last = got < kBlock;
    // A match starting at or after `limit` is found again in the next block.
    const size_t limit = last ? have : have - std::min(have, kKept);
    const std::string_view view(block.data(), have);
    const auto* bytes = reinterpret_cast<const unsigned char*>(view.data());
    for (int k = 0; k < 5; ++k) {
      for (size_t at = view.find(signatures[k]); at < limit; at = view.find(signatures[k], at + 1)) {
        if (k < 3) {
          found[k].push_back(offset + at);
        } else if (k == 3) {
          if (at + 24 <= have && (bytes[at + 2] & 7) == 0) referenced.insert(u64le(bytes + at + 16));
        } else {
          every_heap = true;
        }
      }
    }
    if (last || !in) break;
    kept = std::min(have, kKept);
    std::memmove(block.data(), block.data() + have - kept, kept);
    offset += have - kept;
  }
  // HDF5 addresses count from the superblock: the first signature at 0, 512, 1024, 2048, ...
  std::uint64_t base = 0;
  for (std::uint64_t at : found[2]) {
    if (at == 0 || (at >= 512 && (at & (at - 1)) == 0)) {
      base = at;
      break;
    }
  }
  // A version 0 or 1 superblock (8-byte addresses) caches the root group's local heap address
  // in its root symbol table entry's scratch pad.
  unsigned char sb[100];
  in.clear();
  in.seekg(static_cast<std::streamoff>(base));
  if (in.read(reinterpret_cast<char*>(sb), sizeof sb) && sb[8] <= 1 && sb[13] == 8 && sb[14] == 8) {
    const size_t entry = sb[8] == 0 ? 56 : 60;
    if (sb[entry + 16] == 1) referenced.insert(u64le(sb + entry + 32));
  } else {
    every_heap = true;
  }
  for (std::uint64_t at : found[0]) check_collection(in, at, file_size, path.string(), objects);
  for (std::uint64_t at : found[1]) check_local_heap(in, at, base, file_size, referenced, every_heap, path.string());
  return objects;
}

std::string printable(const std::string& text) {
  static const char hex[] = "0123456789abcdef";
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else if (c == '\\') {
      out += "\\\\";
    } else {
      out += c;
    }
  }
  return out;
}

void check_root_attributes(hid_t file, const std::string& label, std::uint64_t file_size,
                           const GlobalHeapObjects& heaps) {
  Walker walker(file, label, file_size);
  walker.prepare(&heaps);
  walker.root_attributes({"format"});
}

void check_object_headers(hid_t file, const std::string& label, std::uint64_t file_size,
                          const GlobalHeapObjects& heaps) {
  Walker walker(file, label, file_size);
  walker.prepare(&heaps);
  walker.every_header();
}

bool passed_before(const std::filesystem::path& path) {
  FileIdentity identity;
  if (!identity_of(path, identity)) return false;
  const std::lock_guard lock(checked_mutex);
  return checked.count(identity) > 0;
}

std::optional<FileIdentity> file_identity(const std::filesystem::path& path) {
  FileIdentity identity;
  if (!identity_of(path, identity)) return std::nullopt;
  return identity;
}

void remember_passed(const FileIdentity& identity) {
  const std::lock_guard lock(checked_mutex);
  checked.insert(identity);
}

void check_untrusted_file(hid_t file, const std::filesystem::path& path, const GlobalHeapObjects& heaps) {
  FileIdentity identity;
  const bool known = identity_of(path, identity);
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  Walker walker(file, path.string(), ec ? 0 : size);
  walker.prepare(&heaps);
  walker.walk_root();
  if (known) {
    const std::lock_guard lock(checked_mutex);
    checked.insert(identity);
  }
}

}  // namespace motionkit::detail
