#include "motionkit/io/mat.hpp"

#include <hdf5.h>
#include <matio.h>

#include <zlib.h>

#include <algorithm>
#include <bit>
#include <cstring>
#include <fstream>
#include <limits>
#include <cstdint>
#include <memory>
#include <mutex>
#include <set>

#include "motionkit/core/error.hpp"
#include "motionkit/core/units.hpp"
#include "hdf5_handle.hpp"
#include "hdf5_untrusted.hpp"
#include "text.hpp"

namespace motionkit {
namespace {

std::string g_matio_message;

// The last message matio logged, on one line. An HDF5 error (MAT 7.3) arrives as "HDF5 error
// #n in <function>" and indented lines "file :", "major:", "minor:"; its "minor:" text says what
// is wrong ("File has been truncated"), so that is kept.
void capture_matio_log(int, char* message) {
  if (!message) return;
  std::string m = message;
  const size_t minor = m.rfind("minor:");
  if (m.rfind("HDF5 error", 0) == 0 && minor != std::string::npos) m = "HDF5: " + m.substr(minor + 6);
  for (char& c : m) {
    if (c == '\n' || c == '\r' || c == '\t') c = ' ';
  }
  size_t b = 0, e = m.size();
  while (b < e && m[b] == ' ') ++b;
  while (e > b && m[e - 1] == ' ') --e;
  g_matio_message = m.substr(b, e - b);
  for (size_t i = g_matio_message.find("  "); i != std::string::npos; i = g_matio_message.find("  ", i)) {
    g_matio_message.erase(i, 1);
  }
}

// matio's logging is process-wide: Mat_LogInitFunc sets its one log function and, in builds
// with MAT 7.3 (HDF5) support such as Debian's, HDF5's automatic error handler of the default
// stack. For one read this scope holds a lock (so that concurrent reads share the captured
// message), routes matio's messages into g_matio_message, and on exit leaves matio silent as it
// starts (Mat_LogClose: no log function; matio offers no way to read a host's) and puts back
// the HDF5 error handler the host had.
class MatioLogScope {
 public:
  MatioLogScope() : lock_(mutex()) {
    H5Eget_auto2(H5E_DEFAULT, &hdf5_handler_, &hdf5_data_);
    Mat_LogInitFunc("motionkit", capture_matio_log);
    g_matio_message.clear();
  }
  ~MatioLogScope() {
    Mat_LogClose();
    H5Eset_auto2(H5E_DEFAULT, hdf5_handler_, hdf5_data_);
  }
  MatioLogScope(const MatioLogScope&) = delete;
  MatioLogScope& operator=(const MatioLogScope&) = delete;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  H5E_auto2_t hdf5_handler_ = nullptr;
  void* hdf5_data_ = nullptr;
};

struct MatCloser {
  void operator()(mat_t* m) const { Mat_Close(m); }
};
struct VarFreer {
  void operator()(matvar_t* v) const { Mat_VarFree(v); }
};
using MatPtr = std::unique_ptr<mat_t, MatCloser>;
using VarPtr = std::unique_ptr<matvar_t, VarFreer>;

// ---- The layout of MAT v4 and v5 files, checked before matio reads them ----
//
// matio reads as many elements as a variable's dimensions declare, whatever its data element
// holds: the values past the data come from the bytes that follow it, or stay as allocated when
// the file ends. So every element of a v4/v5 file is checked here first: each element lies
// inside its parent and the file, each numeric data element holds exactly the elements its
// dimensions declare, a cell holds its cells and a struct its fields. MAT 7.3 files are HDF5:
// Mat73Storage below checks them.

constexpr int kMaxDepth = 64;  // cells and structs nested deeper are refused (recursion)

class MatLayout {
 public:
  MatLayout(const std::string& label, const std::string& bytes)
      : label_(label), bytes_(reinterpret_cast<const unsigned char*>(bytes.data())), size_(bytes.size()) {}

  void check_v5() {
    if (size_ < 128) fail("truncated in the 128-byte header");
    if (bytes_[126] == 'I' && bytes_[127] == 'M') swap_ = std::endian::native == std::endian::big;
    else if (bytes_[126] == 'M' && bytes_[127] == 'I') swap_ = std::endian::native == std::endian::little;
    else fail("bytes 127–128 are not the byte-order mark IM or MI");
    size_t pos = 128;
    while (pos < size_) {
      if (size_ - pos < 8) fail("truncated: " + std::to_string(size_ - pos) + " bytes after the last variable, less than a tag");
      const uint32_t type = u32(bytes_ + pos);
      const size_t n = u32(bytes_ + pos + 4);
      const std::string where = "variable " + std::to_string(++variables_) + " (at byte " + std::to_string(pos) + ")";
      if (n > size_ - pos - 8) {
        fail("truncated: " + where + " declares " + std::to_string(n) + " bytes, the file holds " +
             std::to_string(size_ - pos - 8));
      }
      if (type == kMatrix) {
        check_matrix({bytes_ + pos + 8, n}, where, 0, true);
      } else if (type == kCompressed) {
        const std::string inflated = inflate({bytes_ + pos + 8, n}, where);
        const uint32_t inner = u32(reinterpret_cast<const unsigned char*>(inflated.data()));
        const size_t m = u32(reinterpret_cast<const unsigned char*>(inflated.data()) + 4);
        if (inner != kMatrix) fail(where + ": compressed element of type " + std::to_string(inner) + "; expected a matrix (14)");
        check_matrix({reinterpret_cast<const unsigned char*>(inflated.data()) + 8, m}, where, 0, true);
      } else {
        fail(where + ": element of type " + std::to_string(type) + " is not a variable (matrix 14 or compressed 15)");
      }
      pos += 8 + n;
    }
  }

  void check_v4() {
    size_t pos = 0;
    while (pos < size_) {
      const std::string where = "variable " + std::to_string(++variables_) + " (at byte " + std::to_string(pos) + ")";
      if (size_ < 20) fail("not a MATLAB file: no v5 or v7.3 header, and shorter than a v4 matrix header (20 bytes)");
      if (size_ - pos < 20) fail("truncated: " + where + " has " + std::to_string(size_ - pos) + " bytes, less than its 20-byte header");
      // type = 1000·M + 100·O + 10·P + T; M 0 little-endian, 1 big-endian IEEE.
      uint32_t type = le32(bytes_ + pos);
      bool big = false;
      if (type > 9999) {
        type = be32(bytes_ + pos);
        big = true;
      }
      const uint32_t precision = type / 10 % 10;
      if (type > 1999 || type / 100 % 10 != 0 || precision > 5 || type % 10 > 2 || (type / 1000 == 1) != big) {
        if (pos == 0) fail("not a MATLAB file: no v5 or v7.3 header, and its first word is not a v4 matrix type");
        fail(where + ": type " + std::to_string(type) + " is not a v4 matrix type");
      }
      auto word = [&](size_t k) { return big ? be32(bytes_ + pos + 4 * k) : le32(bytes_ + pos + 4 * k); };
      const size_t rows = word(1), cols = word(2), imaginary = word(3), name_len = word(4);
      // matio reads the sizes as int32.
      if (rows > INT32_MAX || cols > INT32_MAX || name_len > INT32_MAX) {
        fail(where + ": " + std::to_string(static_cast<int32_t>(rows)) + " × " + std::to_string(static_cast<int32_t>(cols)) +
             " with a name of " + std::to_string(static_cast<int32_t>(name_len)) + " bytes: sizes must not be negative");
      }
      static constexpr size_t kSize[] = {8, 4, 4, 2, 2, 1};
      const size_t parts = imaginary ? 2 : 1;
      size_t left = size_ - pos - 20;
      if (name_len > left) fail("truncated: " + where + "'s name of " + std::to_string(name_len) + " bytes runs past the end of the file");
      left -= name_len;
      if (cols != 0 && rows > left / cols / kSize[precision] / parts) {
        fail("truncated: " + where + " declares " + std::to_string(rows) + " × " + std::to_string(cols) +
             (imaginary ? " complex" : "") + " elements of " + std::to_string(kSize[precision]) + " bytes, the file holds " +
             std::to_string(left) + " bytes");
      }
      pos += 20 + name_len + rows * cols * kSize[precision] * parts;
    }
  }

 private:
  static constexpr uint32_t kInt8 = 1, kInt32 = 5, kUint32 = 6, kMatrix = 14, kCompressed = 15;

  struct Span {
    const unsigned char* p;
    size_t n;
  };
  struct Element {
    uint32_t type;
    Span data;
  };

  [[noreturn]] void fail(const std::string& rule) const { throw InputError(label_ + ": " + rule); }

  static uint32_t le32(const unsigned char* p) { return uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24; }
  static uint32_t be32(const unsigned char* p) { return uint32_t(p[3]) | uint32_t(p[2]) << 8 | uint32_t(p[1]) << 16 | uint32_t(p[0]) << 24; }
  uint32_t u32(const unsigned char* p) const {
    const bool big = (std::endian::native == std::endian::big) != swap_;
    return big ? be32(p) : le32(p);
  }

  // The next element of `in` at `pos`, which moves past it (and its padding to 8 bytes).
  Element next(Span in, size_t& pos, const std::string& where, const char* what) const {
    if (in.n - pos < 8) fail(where + ": truncated before its " + what);
    const uint32_t first = u32(in.p + pos);
    Element e;
    if (first >> 16) {  // small element: size and type in the first word, data in the second
      e.type = first & 0xFFFF;
      e.data = {in.p + pos + 4, first >> 16};
      if (e.data.n > 4) fail(where + ": its " + what + " declares " + std::to_string(e.data.n) + " bytes in a 4-byte small element");
      pos += 8;
      return e;
    }
    e.type = first;
    e.data = {in.p + pos + 8, u32(in.p + pos + 4)};
    if (e.data.n > in.n - pos - 8) {
      fail(where + ": its " + what + " declares " + std::to_string(e.data.n) + " bytes, " + std::to_string(in.n - pos - 8) +
           " remain in the variable");
    }
    pos += 8 + std::min((e.data.n + 7) / 8 * 8, in.n - pos - 8);
    return e;
  }

  static size_t numeric_size(uint32_t type) {
    switch (type) {
      case 1: case 2: return 1;     // int8, uint8
      case 3: case 4: return 2;     // int16, uint16
      case 5: case 6: case 7: return 4;  // int32, uint32, single
      case 9: case 12: case 13: return 8;  // double, int64, uint64
      default: return 0;
    }
  }

  // The contents of one matrix element (after its tag): array flags, dimensions, name, data.
  void check_matrix(Span in, const std::string& where, int depth, bool top) {
    if (depth > kMaxDepth) fail(where + ": cells or structs nested deeper than " + std::to_string(kMaxDepth) + " levels");
    if (in.n == 0) return;  // an empty cell or field
    size_t pos = 0;
    const Element flags = next(in, pos, where, "array flags");
    if (flags.type != kUint32 || flags.data.n < 8) fail(where + ": array flags are not two uint32 words");
    const uint32_t cls = u32(flags.data.p) & 0xFF;
    const bool complex = (u32(flags.data.p) & 0x800) != 0;
    const Element dims = next(in, pos, where, "dimensions");
    if (dims.type != kInt32 || dims.data.n % 4 != 0 || dims.data.n < 8) fail(where + ": dimensions are not two or more int32");
    std::string shape;
    size_t elements = 1;
    bool overflow = false;
    for (size_t k = 0; k < dims.data.n / 4; ++k) {
      const auto d = static_cast<int32_t>(u32(dims.data.p + 4 * k));
      if (d < 0) fail(where + ": dimension " + std::to_string(k + 1) + " is " + std::to_string(d));
      shape += (k ? " × " : "") + std::to_string(d);
      if (d != 0 && elements > std::numeric_limits<size_t>::max() / static_cast<size_t>(d)) overflow = true;
      elements *= static_cast<size_t>(d);
    }
    if (overflow) fail(where + ": dimensions " + shape + " hold more elements than memory can");
    const Element name = next(in, pos, where, "name");
    if (name.type != kInt8) fail(where + ": its name is not int8 characters");
    std::string label = where;
    if (top && name.data.n > 0) {
      label = "variable '" + detail::ascii_printable(std::string(reinterpret_cast<const char*>(name.data.p), name.data.n)) + "'";
    }
    switch (cls) {
      case 1: {  // cell: `elements` matrices
        if (elements > (in.n - pos) / 8) fail(label + ": " + shape + " cells declared, room for " + std::to_string((in.n - pos) / 8));
        for (size_t i = 0; i < elements; ++i) {
          const std::string cell = label + "{" + std::to_string(i + 1) + "}";
          const Element e = next(in, pos, cell, "matrix");
          if (e.type != kMatrix) fail(cell + ": element of type " + std::to_string(e.type) + "; expected a matrix (14)");
          check_matrix(e.data, cell, depth + 1, false);
        }
        break;
      }
      case 2:  // struct
      case 3: {  // object: a class name, then as a struct
        if (cls == 3) next(in, pos, label, "class name");
        const Element length = next(in, pos, label, "field name length");
        if (length.type != kInt32 || length.data.n != 4) fail(label + ": field name length is not one int32");
        const size_t width = u32(length.data.p);
        const Element names = next(in, pos, label, "field names");
        if (names.type != kInt8 || (width == 0 ? names.data.n != 0 : names.data.n % width != 0)) {
          fail(label + ": field names (" + std::to_string(names.data.n) + " bytes) are not a whole number of " +
               std::to_string(width) + "-byte names");
        }
        const size_t fields = width == 0 ? 0 : names.data.n / width;
        if (fields != 0 && elements > (in.n - pos) / 8 / fields) {
          fail(label + ": " + shape + " structs of " + std::to_string(fields) + " fields declared, room for fewer");
        }
        for (size_t i = 0; i < elements * fields; ++i) {
          std::string field(reinterpret_cast<const char*>(names.data.p) + width * (i % fields), width);
          field = detail::ascii_printable(field.substr(0, field.find('\0')));
          const std::string at = label + (elements > 1 ? "(" + std::to_string(i / fields + 1) + ")" : "") + "." + field;
          const Element e = next(in, pos, at, "matrix");
          if (e.type != kMatrix) fail(at + ": element of type " + std::to_string(e.type) + "; expected a matrix (14)");
          check_matrix(e.data, at, depth + 1, false);
        }
        break;
      }
      case 6: case 7: case 8: case 9: case 10: case 11: case 12: case 13: case 14: case 15: {
        for (const char* part : {"real part", "imaginary part"}) {
          if (part[0] == 'i' && !complex) break;
          const Element e = next(in, pos, label, part);
          const size_t size = numeric_size(e.type);
          if (size == 0) fail(label + ": " + part + " has data type " + std::to_string(e.type) + ", not a number type");
          if (e.data.n % size != 0 || e.data.n / size != elements) {
            fail(label + ": declares " + shape + " = " + std::to_string(elements) + " elements but its " + part + " holds " +
                 std::to_string(e.data.n / size) + (e.data.n % size ? " and a part" : ""));
          }
        }
        break;
      }
      case 4: case 5: case 16: case 17:  // char, sparse, function, opaque: inside their element; not read here
        break;
      default:
        fail(label + ": array class " + std::to_string(cls) + " is not a MATLAB class (1–17)");
    }
  }

  // The start of a compressed element, inflated: enough for its matrix tag and contents.
  std::string inflate(Span in, const std::string& where) const {
    z_stream z{};
    if (inflateInit(&z) != Z_OK) fail(where + ": zlib cannot start");
    z.next_in = const_cast<Bytef*>(in.p);
    z.avail_in = static_cast<uInt>(in.n);
    std::string out;
    size_t want = 8;  // the tag, then 8 + its size
    int status = Z_OK;
    while (out.size() < want) {
      const size_t before = out.size();
      out.resize(before + std::min<size_t>(want - before, size_t(1) << 20));
      z.next_out = reinterpret_cast<Bytef*>(out.data() + before);
      z.avail_out = static_cast<uInt>(out.size() - before);
      status = ::inflate(&z, Z_NO_FLUSH);
      out.resize(out.size() - z.avail_out);
      if (want == 8 && out.size() >= 8) want = 8 + static_cast<size_t>(u32(reinterpret_cast<const unsigned char*>(out.data()) + 4));
      if (status == Z_STREAM_END) break;
      if (status != Z_OK) {
        const std::string message = z.msg ? z.msg : status == Z_BUF_ERROR ? "the compressed data ends early" : "zlib error " + std::to_string(status);
        inflateEnd(&z);
        fail("truncated or corrupt: " + where + ": " + message + " after " + std::to_string(out.size()) + " of " +
             std::to_string(want) + " bytes");
      }
    }
    inflateEnd(&z);
    if (out.size() < want) {
      fail("truncated: " + where + " inflates to " + std::to_string(out.size()) + " bytes, its tag declares " + std::to_string(want));
    }
    return out;
  }

  std::string label_;
  const unsigned char* bytes_;
  size_t size_;
  bool swap_ = false;
  size_t variables_ = 0;
};
// ---- MAT 7.3: what each HDF5 dataset declares against what it stores ----
//
// matio allocates a variable's elements × element size from its dataspace before HDF5 reads
// anything, and HDF5 reads a dataset whose storage was never written as fill values. So, before
// matio opens a v7.3 file, every dataset it could read (each one linked in the file, and each
// one an object reference in a cell or struct field names) must store its declared bytes:
// exactly, unfiltered; at most kMaxDeflateRatio times less, deflated. Chunks are bounded, and
// external raw data, virtual datasets and filters other than deflate, shuffle and Fletcher-32
// are refused (matio never writes them, and they read other files or code).

constexpr std::uint64_t kMaxDeflateRatio = 1032;  // deflate's largest expansion of its input
constexpr std::uint64_t kMaxMat73Chunk = std::uint64_t{64} << 20;  // bytes of one chunk
constexpr int kMaxMat73References = 1 << 20;  // object references followed per file

class Mat73Storage {
 public:
  Mat73Storage(const std::string& label, std::uint64_t file_size) : label_(label), file_size_(file_size) {}

  // Checks every link and dataset of the open file. Throws InputError "<label>: <object>: <rule>".
  void check(hid_t file) {
    hard_links_only(file);
    visit(file, "");
    if (!error_.empty()) throw InputError(error_);
  }

 private:
  [[noreturn]] void fail(const std::string& where, const std::string& rule) const {
    throw InputError(detail::printable(label_) + ": " + detail::printable(where) + ": " + rule);
  }

  // Visits every object below `group` (hard links; HDF5 visits each object once), checking the
  // datasets. An exception cannot cross HDF5's C iteration: the first message is kept instead.
  void visit(hid_t group, const std::string& prefix) {
    struct Context {
      Mat73Storage* self;
      const std::string* prefix;
    } context{this, &prefix};
    auto each = [](hid_t object, const char* name, const H5O_info_t* info, void* data) -> herr_t {
      auto& c = *static_cast<Context*>(data);
      if (info->type != H5O_TYPE_DATASET || std::string_view(name) == ".") return 0;
      try {
        detail::Hdf5Handle set(H5Dopen2(object, name, H5P_DEFAULT), H5Dclose);
        const std::string where = *c.prefix + "/" + name;
        if (!set.valid()) c.self->fail(where, "dataset cannot be opened (damaged object header)");
        if (!c.self->seen_.insert(info->addr).second) return 0;
        c.self->dataset(set.get(), where);
      } catch (const InputError& e) {
        c.self->error_ = e.what();
        return -1;
      }
      return 0;
    };
    if (H5Ovisit2(group, H5_INDEX_NAME, H5_ITER_NATIVE, each, &context, H5O_INFO_BASIC) < 0 && error_.empty()) {
      error_ = detail::printable(label_) + ": " + detail::printable(prefix.empty() ? "/" : prefix) +
               ": its objects cannot be listed (damaged)";
    }
    if (!error_.empty()) throw InputError(error_);
  }

  // MATLAB links its variables and #refs# by hard links only; HDF5 would follow a soft or
  // external link where matio opens a variable by name (an external one into another file).
  void hard_links_only(hid_t file) {
    auto each = [](hid_t, const char* name, const H5L_info_t* info, void* data) -> herr_t {
      if (info->type == H5L_TYPE_HARD) return 0;
      *static_cast<std::string*>(data) = std::string("/") + name;
      return 1;
    };
    std::string link;
    const herr_t status = H5Lvisit(file, H5_INDEX_NAME, H5_ITER_NATIVE, each, &link);
    if (!link.empty()) fail(link, "soft or external link; a MAT file's objects are linked by hard links only");
    if (status < 0) fail("/", "its links cannot be listed (damaged)");
  }

  void dataset(hid_t set, const std::string& where) {
    detail::Hdf5Handle type(H5Dget_type(set), H5Tclose);
    detail::Hdf5Handle space(H5Dget_space(set), H5Sclose);
    detail::Hdf5Handle create(H5Dget_create_plist(set), H5Pclose);
    if (!type.valid() || !space.valid() || !create.valid()) fail(where, "datatype, dataspace or properties cannot be read");
    const size_t element = H5Tget_size(type.get());
    const int rank = H5Sget_simple_extent_ndims(space.get());
    if (element == 0 || rank < 0) fail(where, "datatype or dataspace cannot be read");
    hsize_t dims[H5S_MAX_RANK] = {};
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    // Declared bytes, saturating at UINT64_MAX.
    constexpr std::uint64_t kMax = std::numeric_limits<std::uint64_t>::max();
    std::uint64_t bytes = element;
    std::string shape;
    for (int i = 0; i < rank; ++i) {
      shape += (i ? " × " : "") + std::to_string(dims[i]);
      bytes = dims[i] == 0 ? 0 : (bytes > kMax / dims[i] ? kMax : bytes * dims[i]);
    }
    const std::string declared = (rank ? shape : std::string("scalar")) + " elements of " + std::to_string(element) +
                                 " bytes";
    const int external = H5Pget_external_count(create.get());
    if (external < 0) fail(where, "its storage properties cannot be read");
    if (external != 0) fail(where, "raw data in external files; never read");
    const H5D_layout_t layout = H5Pget_layout(create.get());
    if (layout == H5D_VIRTUAL) fail(where, "virtual dataset (data from other datasets or files); never read");
    if (layout != H5D_CONTIGUOUS && layout != H5D_COMPACT && layout != H5D_CHUNKED) fail(where, "unknown storage layout");
    std::uint64_t ratio = 1;
    const int filters = H5Pget_nfilters(create.get());
    if (filters < 0) fail(where, "its filters cannot be read");
    for (int i = 0; i < filters; ++i) {
      unsigned flags = 0;
      size_t count = 0;
      char name[64] = {};
      const H5Z_filter_t id = H5Pget_filter2(create.get(), static_cast<unsigned>(i), &flags, &count, nullptr,
                                             sizeof name, name, nullptr);
      if (id == H5Z_FILTER_DEFLATE) ratio = kMaxDeflateRatio;
      else if (id != H5Z_FILTER_SHUFFLE && id != H5Z_FILTER_FLETCHER32) {
        fail(where, "filter '" + detail::printable(std::string(name, strnlen(name, sizeof name))) + "' (id " +
                        std::to_string(id) + "); MAT 7.3 data is read only unfiltered, deflated, shuffled or checksummed");
      }
    }
    if (layout == H5D_CHUNKED) {
      hsize_t chunk[H5S_MAX_RANK] = {};
      const int chunk_rank = H5Pget_chunk(create.get(), H5S_MAX_RANK, chunk);
      std::uint64_t chunk_bytes = element;
      for (int i = 0; i < chunk_rank; ++i) {
        chunk_bytes = chunk[i] == 0 || chunk_bytes > kMaxMat73Chunk / chunk[i] ? kMaxMat73Chunk + 1 : chunk_bytes * chunk[i];
      }
      if (chunk_rank != rank || chunk_bytes > kMaxMat73Chunk) {
        fail(where, "chunks of rank " + std::to_string(chunk_rank) + " or of more than " +
                        std::to_string(kMaxMat73Chunk >> 20) + " MiB");
      }
      // Every chunk the extent covers is stored (an unwritten chunk reads as fill values).
      std::uint64_t expected = 1;
      for (int i = 0; i < rank; ++i) {
        const std::uint64_t along = dims[i] / chunk[i] + (dims[i] % chunk[i] != 0);
        expected = along == 0 ? 0 : (expected > kMax / along ? kMax : expected * along);
      }
      hsize_t chunks = 0;
      if (H5Dget_num_chunks(set, space.get(), &chunks) < 0) fail(where, "its chunk index cannot be read");
      if (chunks != expected) {
        fail(where, "declares " + declared + " in " + std::to_string(expected) + " chunks but stores " +
                        std::to_string(chunks) + "; its data would be made up");
      }
    } else if (filters != 0) {
      fail(where, "filters on a dataset that is not chunked");
    }
    const std::uint64_t stored = H5Dget_storage_size(set);
    if (stored > file_size_) {
      fail(where, "stores " + std::to_string(stored) + " bytes, more than the file's " + std::to_string(file_size_));
    }
    const bool exact = layout != H5D_CHUNKED;  // contiguous and compact storage hold exactly the elements
    if (bytes != 0 && (exact ? stored != bytes : stored == 0 || bytes / ratio > stored)) {
      fail(where, "declares " + declared + " (" + std::to_string(bytes) + " bytes) but stores " + std::to_string(stored) +
                      " bytes" + (ratio > 1 ? " deflated" : "") + "; its data would be made up");
    }
    if (H5Tget_class(type.get()) == H5T_REFERENCE && bytes != 0) references(set, type.get(), bytes / element, where);
  }

  // The objects the references of `set` (a cell's cells, a struct's fields) name: datasets are
  // checked, groups visited, each once.
  void references(hid_t set, hid_t type, std::uint64_t count, const std::string& where) {
    if (H5Tequal(type, H5T_STD_REF_OBJ) <= 0) fail(where, "references other than object references; never read");
    // Each level recurses (a cell of cells of …): as deep as the v4/v5 walk allows, no deeper.
    struct Depth {
      int& depth;
      explicit Depth(int& d) : depth(++d) {}
      ~Depth() { --depth; }
    } nested(depth_);
    if (depth_ > kMaxDepth) fail(where, "object references nested deeper than " + std::to_string(kMaxDepth));
    if (count > static_cast<std::uint64_t>(kMaxMat73References - references_)) {
      fail(where, "more than " + std::to_string(kMaxMat73References) + " object references in the file");
    }
    references_ += static_cast<int>(count);
    std::vector<hobj_ref_t> refs(count);
    if (H5Dread(set, H5T_STD_REF_OBJ, H5S_ALL, H5S_ALL, H5P_DEFAULT, refs.data()) < 0) {
      fail(where, "its object references cannot be read");
    }
    for (std::uint64_t i = 0; i < count; ++i) {
      const std::string item = where + "[" + std::to_string(i) + "]";
      detail::Hdf5Handle object(H5Rdereference2(set, H5P_DEFAULT, H5R_OBJECT, &refs[i]), H5Oclose);
      if (!object.valid()) fail(item, "object reference to nothing readable");
      H5O_info_t info;
      if (H5Oget_info2(object.get(), &info, H5O_INFO_BASIC) < 0) fail(item, "referenced object cannot be read");
      if (!seen_.insert(info.addr).second) continue;
      if (info.type == H5O_TYPE_DATASET) dataset(object.get(), item);
      else if (info.type == H5O_TYPE_GROUP) visit(object.get(), item);
    }
  }

  std::string label_;
  std::uint64_t file_size_;
  std::set<haddr_t> seen_;  // object header addresses checked
  int references_ = 0;
  int depth_ = 0;  // references() levels open
  std::string error_;
};

// Checks a MAT 7.3 file's datasets (Mat73Storage) and, from its bytes first, its heaps. A file
// HDF5 cannot open is left to matio, which reports why.
void check_mat73(const std::filesystem::path& path, const std::string& label) {
  const detail::GlobalHeapObjects heaps = detail::check_heaps(path);
  std::error_code ec;
  const std::uint64_t size = std::filesystem::file_size(path, ec);
  if (ec) return;
  const detail::QuietHdf5 quiet;
  detail::Hdf5Handle file(H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) return;
  Mat73Storage(label, size).check(file.get());
  detail::check_object_headers(file.get(), label, size, heaps);
}

// The version a file's first 128 bytes declare, as matio decides it: v5 or v7.3 by the version
// word (bytes 125–126) and the byte-order mark IM/MI (127–128), anything else v4.
mat_ft header_version(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  unsigned char h[128] = {};
  if (!in.read(reinterpret_cast<char*>(h), sizeof h)) return MAT_FT_MAT4;
  int version;
  if (h[126] == 'I' && h[127] == 'M') version = h[124] | h[125] << 8;
  else if (h[126] == 'M' && h[127] == 'I') version = h[124] << 8 | h[125];
  else return MAT_FT_MAT4;
  if (version == 0x0100) return MAT_FT_MAT5;
  if (version == 0x0200) return MAT_FT_MAT73;
  return MAT_FT_MAT4;
}

const char* version_name(mat_ft version) {
  switch (version) {
    case MAT_FT_MAT4: return "4";
    case MAT_FT_MAT5: return "5";
    case MAT_FT_MAT73: return "7.3";
    default: return "unknown";
  }
}

// ---- matio's variables, checked before their data is touched ----

const char* class_name(matio_classes c) {
  switch (c) {
    case MAT_C_EMPTY: return "an empty array";
    case MAT_C_CELL: return "a cell array";
    case MAT_C_STRUCT: return "a struct";
    case MAT_C_OBJECT: return "an object";
    case MAT_C_CHAR: return "a character array";
    case MAT_C_SPARSE: return "a sparse matrix";
    case MAT_C_FUNCTION: return "a function handle";
    case MAT_C_OPAQUE: return "an opaque object";
    default: return "a numeric array";
  }
}

// Bytes per element of a numeric class; 0 for the other classes.
size_t numeric_class_size(matio_classes c) {
  switch (c) {
    case MAT_C_DOUBLE: case MAT_C_INT64: case MAT_C_UINT64: return 8;
    case MAT_C_SINGLE: case MAT_C_INT32: case MAT_C_UINT32: return 4;
    case MAT_C_INT16: case MAT_C_UINT16: return 2;
    case MAT_C_INT8: case MAT_C_UINT8: return 1;
    default: return 0;
  }
}

bool is_numeric(const matvar_t* var) { return numeric_class_size(var->class_type) != 0; }

std::string shape(const matvar_t* var) {
  std::string s;
  for (int k = 0; k < var->rank; ++k) s += (k ? " × " : "") + std::to_string(var->dims[k]);
  return s;
}

// The product of a variable's dimensions; throws when it overflows.
size_t element_count(const matvar_t* var, const std::string& where) {
  if (var->rank < 0 || (var->rank > 0 && !var->dims)) throw InputError(where + ": has no dimensions");
  size_t n = 1;
  for (int k = 0; k < var->rank; ++k) {
    const size_t d = var->dims[k];
    if (d != 0 && n > std::numeric_limits<size_t>::max() / d) throw InputError(where + ": dimensions " + shape(var) + " overflow");
    n *= d;
  }
  return n;
}

// The `count` pointers of a cell array or struct, after checking that matio holds that many.
matvar_t* const* children(const matvar_t* var, size_t count, const std::string& where) {
  if (count == 0) return nullptr;
  if (!var->data || var->nbytes / sizeof(matvar_t*) < count) {
    throw InputError(where + ": " + std::to_string(count) + " elements declared, " +
                     std::to_string(var->data ? var->nbytes / sizeof(matvar_t*) : 0) + " read");
  }
  return static_cast<matvar_t* const*>(var->data);
}

// Field `name` of a 1 × 1 struct; throws naming the rule when the variable is not one or the
// field is absent.
const matvar_t* struct_field(const matvar_t* var, const char* name, const std::string& where) {
  if (element_count(var, where) != 1) throw InputError(where + ": is a " + shape(var) + " struct array; expected one struct");
  const unsigned fields = Mat_VarGetNumberOfFields(const_cast<matvar_t*>(var));
  char* const* names = Mat_VarGetStructFieldnames(var);
  matvar_t* const* values = children(var, fields, where);
  for (unsigned k = 0; k < fields; ++k) {
    if (names && names[k] && std::strcmp(names[k], name) == 0) {
      if (!values[k]) throw InputError(where + "." + name + ": is empty or unreadable");
      return values[k];
    }
  }
  throw InputError(where + ": has no field '" + name + "'");
}

template <typename T>
void copy_as_double(const void* data, size_t n, double* out) {
  const T* p = static_cast<const T*>(data);
  for (size_t i = 0; i < n; ++i) out[i] = static_cast<double>(p[i]);
}

// The variable as a rows × cols double matrix (column-major, as MATLAB stores it).
Eigen::MatrixXd to_matrix(const matvar_t* var, const std::string& where) {
  if (!var) throw InputError(where + ": missing");
  const size_t size = numeric_class_size(var->class_type);
  if (size == 0) throw InputError(where + ": is " + class_name(var->class_type) + "; expected a numeric matrix");
  if (var->rank != 2) throw InputError(where + ": has " + std::to_string(var->rank) + " dimensions; expected a 2-D matrix");
  if (var->isComplex) throw InputError(where + ": is complex; expected real numbers");
  const size_t n = element_count(var, where);
  // An empty matrix holds no sample; its other dimension may be anything (0 × 2⁶² is a valid
  // header), which Eigen would loop over.
  if (n == 0) throw InputError(where + ": is empty (" + shape(var) + "); expected samples");
  const auto too_big = static_cast<size_t>(std::numeric_limits<Eigen::Index>::max());
  if (var->dims[0] > too_big || var->dims[1] > too_big) throw InputError(where + ": dimensions " + shape(var) + " are too large");
  if (n > 0 && (!var->data || static_cast<size_t>(var->data_size) != size || var->nbytes / size < n)) {
    throw InputError(where + ": declares " + shape(var) + " elements but " +
                     std::to_string(var->data && var->data_size > 0 ? var->nbytes / static_cast<size_t>(var->data_size) : 0) +
                     " were read");
  }
  Eigen::MatrixXd m(static_cast<Eigen::Index>(var->dims[0]), static_cast<Eigen::Index>(var->dims[1]));
  switch (var->class_type) {
    case MAT_C_DOUBLE: copy_as_double<double>(var->data, n, m.data()); break;
    case MAT_C_SINGLE: copy_as_double<float>(var->data, n, m.data()); break;
    case MAT_C_INT8: copy_as_double<int8_t>(var->data, n, m.data()); break;
    case MAT_C_UINT8: copy_as_double<uint8_t>(var->data, n, m.data()); break;
    case MAT_C_INT16: copy_as_double<int16_t>(var->data, n, m.data()); break;
    case MAT_C_UINT16: copy_as_double<uint16_t>(var->data, n, m.data()); break;
    case MAT_C_INT32: copy_as_double<int32_t>(var->data, n, m.data()); break;
    case MAT_C_UINT32: copy_as_double<uint32_t>(var->data, n, m.data()); break;
    case MAT_C_INT64: copy_as_double<int64_t>(var->data, n, m.data()); break;
    case MAT_C_UINT64: copy_as_double<uint64_t>(var->data, n, m.data()); break;
    default: break;
  }
  return m;
}

// One trial from a time vector and a d × N (or N × d) position matrix.
Trial make_trial(const Eigen::VectorXd& t, const Eigen::MatrixXd& samples_by_coords) {
  Trial trial;
  trial.t = t;
  trial.positions = samples_by_coords;
  return trial;
}

}  // namespace

ReadResult read_mat(const std::filesystem::path& path, const ReadOptions& options) {
  const std::string label = path.string();
  // matio takes a file for v5 or v7.3 by its header and tries anything else as v4, allocating
  // what the first v4 header declares, and allocates a variable's data from what it declares;
  // so the layout is checked before matio opens the file.
  const mat_ft version = header_version(path);
  if (version == MAT_FT_MAT73) {
    check_mat73(path, label);
  } else {
    const std::string bytes = detail::read_file(path);
    if (version == MAT_FT_MAT5) MatLayout(label, bytes).check_v5();
    else MatLayout(label, bytes).check_v4();
  }
  const MatioLogScope logging;
  MatPtr mat(Mat_Open(label.c_str(), MAT_ACC_RDONLY));
  if (!mat) {
    throw InputError(label + ": not a readable MATLAB file" +
                     (g_matio_message.empty() ? std::string() : " (" + g_matio_message + ")"));
  }
  // matio reports what it cannot read through its log (and HDF5's errors for MAT 7.3); any
  // such message makes the file unreadable rather than partly read.
  auto check_log = [&](const char* when) {
    if (!g_matio_message.empty()) throw InputError(label + ": " + g_matio_message + " (" + when + ")");
  };
  check_log("opening the file");
  if (Mat_GetVersion(mat.get()) != version) {
    throw InputError(label + ": matio reads it as version " + version_name(Mat_GetVersion(mat.get())) +
                     " but its header says " + version_name(version));
  }
  std::vector<std::string> names;
  std::vector<std::string> numeric_names;
  while (matvar_t* info = Mat_VarReadNextInfo(mat.get())) {
    VarPtr owned(info);
    if (info->name) {
      names.emplace_back(info->name);
      if (is_numeric(info) && info->rank == 2) numeric_names.emplace_back(info->name);
    }
  }
  check_log("listing its variables");
  // A v7.3 file whose HDF5 groups are damaged lists nothing without a message.
  if (names.empty()) throw InputError(label + ": holds no variable that matio can read (empty or damaged)");
  std::string name = options.mat_variable;
  if (name.empty()) {
    if (std::find(names.begin(), names.end(), "demos") != names.end()) name = "demos";
    else if (numeric_names.size() == 1) name = numeric_names.front();
    else {
      throw InputError(label + ": " + std::to_string(numeric_names.size()) +
                       " numeric matrices; choose one with --mat-variable (variables: " + detail::join(names) + ")");
    }
  }
  if (std::find(names.begin(), names.end(), name) == names.end()) {
    throw InputError(label + ": no variable '" + name + "' (variables: " + detail::join(names) + ")");
  }
  VarPtr var(Mat_VarRead(mat.get(), name.c_str()));
  check_log(("reading " + name).c_str());
  if (!var) throw InputError(label + ": variable '" + name + "' cannot be read");
  const std::string unit = options.unit.empty() ? "m" : options.unit;
  const double time_scale = seconds_per_time_unit(options.time_unit.empty() ? "s" : options.time_unit);
  const std::string stem = path.stem().string();
  std::vector<Trial> trials;
  ReadResult result;

  if (var->class_type == MAT_C_CELL) {
    const size_t cells = element_count(var.get(), label + ": " + name);
    matvar_t* const* cell_vars = children(var.get(), cells, label + ": " + name);
    for (size_t i = 0; i < cells; ++i) {
      const std::string id = stem + "_demo" + std::to_string(i + 1);
      const std::string where = label + ": " + name + "{" + std::to_string(i + 1) + "}";
      try {
        const matvar_t* cell = cell_vars[i];
        if (!cell || cell->class_type != MAT_C_STRUCT) throw InputError(where + ": is not a struct with fields pos and t");
        Eigen::MatrixXd pos = to_matrix(struct_field(cell, "pos", where), where + ".pos");
        Eigen::MatrixXd tm = to_matrix(struct_field(cell, "t", where), where + ".t");
        if (std::min(tm.rows(), tm.cols()) != 1) throw InputError(where + ".t: is not a vector");
        Eigen::VectorXd t = Eigen::Map<Eigen::VectorXd>(tm.data(), tm.size()) * time_scale;
        if (pos.cols() != t.size()) {
          throw InputError(where + ".pos: has " + std::to_string(pos.cols()) + " columns but t has " +
                           std::to_string(t.size()) + " samples; pos must be d × N");
        }
        Trial trial = make_trial(t, pos.transpose());
        trial.id = id;
        trial.subject = options.subject;
        trial.unit = unit;
        trial.source_file = label;
        trial.source_columns = name + "{" + std::to_string(i + 1) + "}.pos,t";
        trial.metadata["demonstration"] = static_cast<double>(i + 1);
        trials.push_back(std::move(trial));
      } catch (const InputError& e) {
        result.failures.push_back({label, options.subject, id, e.what()});
      }
    }
  } else {
    Eigen::MatrixXd m = to_matrix(var.get(), label + ": " + name);
    const bool by_rows = options.mat_orientation == "rows" ||
                         (options.mat_orientation == "auto" && !(m.rows() <= 4 && m.cols() > m.rows()));
    Eigen::MatrixXd samples = by_rows ? m : Eigen::MatrixXd(m.transpose());
    const Eigen::Index time_cols = options.rate_hz > 0 ? 0 : 1;
    const Eigen::Index d = samples.cols() - time_cols;
    if (d < 1 || d > 3) {
      throw InputError(label + ": " + name + " is " + std::to_string(m.rows()) + " × " + std::to_string(m.cols()) +
                       "; with samples in " + (by_rows ? "rows" : "columns") + " that gives " + std::to_string(d) +
                       " coordinates" + (time_cols ? " after the time column" : "") +
                       "; must be 1–3 (see --mat-orientation, --rate)");
    }
    Eigen::VectorXd t(samples.rows());
    if (time_cols) t = samples.col(0) * time_scale;
    else for (Eigen::Index i = 0; i < t.size(); ++i) t(i) = options.start_time + static_cast<double>(i) / options.rate_hz;
    Trial trial = make_trial(t, samples.rightCols(d));
    trial.id = stem;
    trial.subject = options.subject;
    trial.unit = unit;
    trial.source_file = label;
    trial.source_columns = name + (by_rows ? " (rows)" : " (columns)");
    trials.push_back(std::move(trial));
  }
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

}  // namespace motionkit
