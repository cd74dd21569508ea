#include "motionkit/io/c3d.hpp"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <map>

#include "motionkit/core/error.hpp"
#include "text.hpp"

namespace motionkit {
namespace {

constexpr size_t kBlock = 512;

// Decodes integers and floats in the byte order and float format of a processor type.
struct Decoder {
  C3dProcessor processor = C3dProcessor::intel;

  int16_t i16(const unsigned char* p) const {
    uint16_t v = processor == C3dProcessor::mips ? static_cast<uint16_t>((p[0] << 8) | p[1])
                                                 : static_cast<uint16_t>((p[1] << 8) | p[0]);
    return static_cast<int16_t>(v);
  }
  uint16_t u16(const unsigned char* p) const { return static_cast<uint16_t>(i16(p)); }

  float f32(const unsigned char* p) const {
    uint32_t bits;
    switch (processor) {
      case C3dProcessor::intel:
        bits = uint32_t(p[0]) | uint32_t(p[1]) << 8 | uint32_t(p[2]) << 16 | uint32_t(p[3]) << 24;
        return std::bit_cast<float>(bits);
      case C3dProcessor::mips:
        bits = uint32_t(p[3]) | uint32_t(p[2]) << 8 | uint32_t(p[1]) << 16 | uint32_t(p[0]) << 24;
        return std::bit_cast<float>(bits);
      case C3dProcessor::dec: {
        // VAX F-float: two little-endian 16-bit words, the high word (sign, exponent) first;
        // the same bit layout as IEEE with exponent bias 129 instead of 127, hence / 4.
        bits = uint32_t(p[2]) | uint32_t(p[3]) << 8 | uint32_t(p[0]) << 16 | uint32_t(p[1]) << 24;
        if ((bits & 0x7F800000u) == 0) return 0.0f;
        return std::bit_cast<float>(bits) / 4.0f;
      }
    }
    return 0.0f;
  }
};

// One parameter of the parameter section. `data` points at `elements` × |type| bytes inside
// the file, all of them within the parameter section (checked when it is read).
struct Parameter {
  std::string name;  // "GROUP:NAME" (or the bare name when its group is unknown), for messages
  int type = 0;      // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  size_t elements = 1;  // product of dims; 1 for a scalar (no dims)
  const unsigned char* data = nullptr;
};

std::string upper(std::string s) {
  for (char& c : s) c = static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string dims_text(const std::vector<int>& dims) {
  std::string s;
  for (int d : dims) s += (s.empty() ? "" : " × ") + std::to_string(d);
  return s;
}

class C3dParser {
 public:
  C3dParser(const std::filesystem::path& path) : label_(path.string()), bytes_(detail::read_file(path)) {}

  C3dPoints parse(bool with_analog) {
    if (bytes_.size() < kBlock) fail("shorter than the 512-byte header; not a C3D file");
    const auto* h = data(0);
    if (h[1] != 0x50) fail("byte 2 is " + std::to_string(h[1]) + ", not the C3D key 80; not a C3D file");
    const size_t param_block = h[0];
    if (param_block < 2) fail("parameter section pointer " + std::to_string(param_block) + " is before block 2");
    const size_t pstart = (param_block - 1) * kBlock;
    need(pstart + 4, "parameter section header");
    const auto* ph = data(pstart);
    const int proc = ph[3] - 83;
    C3dPoints out;
    switch (proc) {
      case 1: out.processor = C3dProcessor::intel; break;
      case 2: out.processor = C3dProcessor::dec; break;
      case 3: out.processor = C3dProcessor::mips; break;
      default: fail("processor type " + std::to_string(ph[3]) + " is not 84 (Intel), 85 (DEC) or 86 (MIPS)");
    }
    dec_.processor = out.processor;
    const size_t param_blocks = ph[2];
    if (param_blocks == 0) fail("parameter section has 0 blocks (byte 3 of block " + std::to_string(param_block) + ")");
    const size_t pend = pstart + param_blocks * kBlock;
    if (pend > bytes_.size()) {
      fail("truncated: the parameter section declares " + std::to_string(param_blocks) + " blocks (to byte " +
           std::to_string(pend) + ") but the file has " + std::to_string(bytes_.size()) + " bytes");
    }
    parse_parameters(pstart, pend);

    const int points = dec_.u16(h + 2);
    const int analog_per_frame = dec_.u16(h + 4);
    const int first_frame = dec_.u16(h + 6);
    const int last_frame = dec_.u16(h + 8);
    const float header_scale = dec_.f32(h + 12);
    size_t data_block = dec_.u16(h + 16);
    const float header_rate = dec_.f32(h + 20);

    out.first_frame = first_frame;
    // TRIAL:ACTUAL_START_FIELD: the first frame as two unsigned 16-bit words (low, high), for
    // recordings whose frame numbers pass the header word's 65535.
    if (const Parameter* p = find("TRIAL", "ACTUAL_START_FIELD"); p && p->type == 2 && p->elements >= 2) {
      const long long f = dec_.u16(p->data) + 65536LL * dec_.u16(p->data + 2);
      if (f < 1 || f > std::numeric_limits<int32_t>::max()) {
        fail("TRIAL:ACTUAL_START_FIELD = " + std::to_string(f) + "; the first frame must be 1…2147483647");
      }
      out.first_frame = static_cast<int>(f);
    }
    double scale = header_scale;
    if (const Parameter* p = find("POINT", "SCALE"); p && p->type == 4) scale = scalar(*p);
    if (!std::isfinite(scale) || scale == 0) {
      fail("POINT:SCALE is " + format_number(scale) +
           "; must be a nonzero finite number (negative: float storage, positive: integers × scale)");
    }
    out.float_storage = scale < 0;
    out.scale = std::abs(scale);
    out.rate_hz = header_rate;
    if (const Parameter* p = find("POINT", "RATE")) out.rate_hz = scalar(*p);
    if (!(out.rate_hz > 0) || !std::isfinite(out.rate_hz)) fail("POINT:RATE " + format_number(out.rate_hz) + " is not positive");
    if (const Parameter* p = find("POINT", "DATA_START"); p && p->type == 2) data_block = count(*p);
    if (const Parameter* p = find("POINT", "UNITS"); p && p->type == -1) out.units = text(*p, 0);
    if (out.units.empty()) out.units = "mm";

    // POINT:USED and POINT:FRAMES as int16 hold 0–65535 (values above 32767 look negative).
    size_t used = static_cast<size_t>(points);
    if (const Parameter* p = find("POINT", "USED"); p && p->type == 2) used = count(*p);
    if (used != static_cast<size_t>(points)) {
      fail("POINT:USED = " + std::to_string(used) + " but the header says " + std::to_string(points) + " points");
    }
    for (const char* name : {"LABELS", "LABELS2", "LABELS3", "LABELS4"}) {
      const Parameter* p = find("POINT", name);
      if (!p || p->type != -1 || p->dims.size() != 2) continue;
      for (int i = 0; i < p->dims[1]; ++i) out.labels.push_back(text(*p, static_cast<size_t>(i)));
    }
    out.labels.resize(static_cast<size_t>(points));
    for (size_t i = 0; i < out.labels.size(); ++i) {
      if (out.labels[i].empty()) out.labels[i] = "POINT" + std::to_string(i + 1);
    }

    long frames = static_cast<long>(last_frame) - first_frame + 1;
    if (const Parameter* p = find("POINT", "FRAMES")) {
      double f = p->type == 2 ? static_cast<double>(count(*p)) : scalar(*p);
      if (!(f >= 0) || f > static_cast<double>(std::numeric_limits<int32_t>::max()) || f != std::floor(f)) {
        fail("POINT:FRAMES is " + format_number(f) + "; must be a whole number of frames");
      }
      if (last_frame == 65535 || frames <= 0) frames = static_cast<long>(f);
    }
    if (frames <= 0) fail("no frames (first " + std::to_string(first_frame) + ", last " + std::to_string(last_frame) + ")");
    if (data_block < param_block + param_blocks) {
      fail("data section pointer " + std::to_string(data_block) + " is inside the header or parameter section (blocks 1–" +
           std::to_string(param_block + param_blocks - 1) + ")");
    }

    const size_t word = out.float_storage ? 4 : 2;
    const size_t dstart = (data_block - 1) * kBlock;
    auto frames_held = [&](size_t analog_words) {
      const size_t frame_bytes = (4 * static_cast<size_t>(points) + analog_words) * word;
      return bytes_.size() > dstart ? (bytes_.size() - dstart) / std::max<size_t>(frame_bytes, 1) : 0;
    };
    // Analog words per frame: header word 3 (channels × samples per frame), unless the ANALOG
    // group gives another whole number (ANALOG:USED > 0 × ANALOG:RATE / POINT:RATE) for which
    // the file holds every frame (some writers put the channel count in word 3).
    const AnalogLayout layout = analog_layout(out.rate_hz, header_h10(h));
    size_t analog_words = static_cast<size_t>(analog_per_frame);
    if (layout.channels > 0 && layout.problem.empty() && layout.words() != analog_words &&
        frames_held(layout.words()) >= static_cast<size_t>(frames)) {
      analog_words = layout.words();
    }
    const size_t frame_bytes = (4 * static_cast<size_t>(points) + analog_words) * word;
    const size_t available = frames_held(analog_words);
    if (available < static_cast<size_t>(frames)) {
      fail("truncated: " + std::to_string(frames) + " frames declared, data for " + std::to_string(available));
    }

    const double nan = std::numeric_limits<double>::quiet_NaN();
    out.coordinates.assign(static_cast<size_t>(points), Eigen::MatrixXd(frames, 3));
    for (long f = 0; f < frames; ++f) {
      const unsigned char* frame = data(dstart + static_cast<size_t>(f) * frame_bytes);
      for (int p = 0; p < points; ++p) {
        const unsigned char* q = frame + static_cast<size_t>(p) * 4 * word;
        double xyz[3];
        int16_t residual;
        if (out.float_storage) {
          for (int k = 0; k < 3; ++k) xyz[k] = dec_.f32(q + 4 * k);
          // The 4th word holds the 16-bit residual word as a float: −32768…65535 (a value above
          // 32767 is the word read as unsigned, negative as int16).
          const float r = dec_.f32(q + 12);
          if (!(r > -32769.0f && r < 65536.0f)) {
            fail("frame " + std::to_string(first_frame + f) + ", point " + out.labels[static_cast<size_t>(p)] +
                 ": residual word " + format_number(r) + " is not a 16-bit value (−32768…65535)");
          }
          residual = static_cast<int16_t>(static_cast<uint16_t>(static_cast<int32_t>(r)));
        } else {
          for (int k = 0; k < 3; ++k) xyz[k] = dec_.i16(q + 2 * k) * out.scale;
          residual = dec_.i16(q + 6);
        }
        auto row = out.coordinates[static_cast<size_t>(p)].row(f);
        if (residual < 0) row.setConstant(nan);
        else row << xyz[0], xyz[1], xyz[2];
      }
    }
    read_events(out, h);
    if (with_analog && layout.channels > 0) {
      if (!layout.problem.empty()) fail(layout.problem);
      if (layout.words() != analog_words) {
        fail("ANALOG:USED × ANALOG:RATE / POINT:RATE = " + std::to_string(layout.words()) +
             " analog words per frame, but the header says " + std::to_string(analog_per_frame) +
             " and the file holds the frames only with that");
      }
      read_analog(out, layout, frames, dstart + 4 * static_cast<size_t>(points) * word, frame_bytes);
    }
    return out;
  }

 private:
  [[noreturn]] void fail(const std::string& rule) const { throw InputError(label_ + ": " + rule); }

  // Header word 10: analog samples per frame.
  int header_h10(const unsigned char* h) const { return dec_.u16(h + 18); }

  struct AnalogLayout {
    size_t channels = 0;   // ANALOG:USED
    size_t per_frame = 0;  // samples of each channel per frame
    double rate_hz = 0.0;
    std::string problem;   // why the ANALOG group gives no layout; "" when it does
    size_t words() const { return channels * per_frame; }
  };

  // ANALOG:USED channels (else none) at ANALOG:RATE (else header word 10 × POINT:RATE), which
  // must be a whole multiple (1…65535) of POINT:RATE (C3D User Guide, ANALOG:RATE).
  AnalogLayout analog_layout(double point_rate, int header_per_frame) const {
    AnalogLayout a;
    const Parameter* used = find("ANALOG", "USED");
    if (!used || used->type != 2 || used->elements == 0) return a;
    a.channels = count(*used);
    if (a.channels == 0) return a;
    a.rate_hz = point_rate * header_per_frame;
    if (const Parameter* rate = find("ANALOG", "RATE"); rate && rate->type != -1 && rate->elements > 0) a.rate_hz = scalar(*rate);
    const double ratio = a.rate_hz / point_rate;
    if (!(ratio >= 1 && ratio <= 65535) || std::abs(ratio - std::round(ratio)) > 1e-6 * ratio) {
      a.problem = "ANALOG:RATE " + format_number(a.rate_hz) + " Hz is not a whole multiple (1…65535) of POINT:RATE " +
                  format_number(point_rate) + " Hz";
      return a;
    }
    a.per_frame = static_cast<size_t>(std::lround(ratio));
    a.rate_hz = point_rate * static_cast<double>(a.per_frame);
    return a;
  }

  // Element `i` (< p.elements) of a numeric parameter.
  double number(const Parameter& p, size_t i) const {
    switch (p.type) {
      case 1: return static_cast<int8_t>(p.data[i]);
      case 2: return dec_.i16(p.data + 2 * i);
      case 4: return dec_.f32(p.data + 4 * i);
      default: fail(p.name + " is a character parameter; expected numbers");
    }
  }

  // Elements 0…n−1 of GROUP:LABELS, LABELS2, ... (character parameters of dims[1] labels each),
  // "" past the labels given.
  std::vector<std::string> labels(const std::string& group, size_t n) const {
    std::vector<std::string> out;
    for (const char* name : {"LABELS", "LABELS2", "LABELS3", "LABELS4"}) {
      const Parameter* p = find(group, name);
      if (!p || p->type != -1 || p->dims.size() != 2) continue;
      for (int i = 0; i < p->dims[1] && out.size() < n; ++i) out.push_back(text(*p, static_cast<size_t>(i)));
    }
    out.resize(n);
    return out;
  }

  // EVENT:USED events from EVENT:TIMES, LABELS, CONTEXTS, DESCRIPTIONS (KINARM: group EVENTS);
  // when the file has none there, the header's event block (words 151–234).
  void read_events(C3dPoints& out, const unsigned char* h) const {
    std::string group = "EVENT";
    if (!find(group, "USED") && !find(group, "TIMES") && (find("EVENTS", "USED") || find("EVENTS", "TIMES"))) group = "EVENTS";
    const Parameter* used = find(group, "USED");
    const Parameter* times = find(group, "TIMES");
    size_t n = 0;
    if (used) {
      if (used->type != 2) fail(used->name + " has data type " + std::to_string(used->type) + "; must be 2 (integer)");
      n = count(*used);
    } else if (times && times->dims.size() == 2) {
      n = static_cast<size_t>(times->dims[1]);
    }
    if (n > 0) {
      const std::string g = group + ":";
      if (!times) fail(g + "TIMES is missing; " + g + "USED = " + std::to_string(n));
      if (times->type != 4 || times->dims.size() != 2 || times->dims[0] != 2 || static_cast<size_t>(times->dims[1]) < n) {
        fail(times->name + " (type " + std::to_string(times->type) + ", dimensions " + dims_text(times->dims) +
             ") must be a 2 × n REAL array (minutes, seconds) with n ≥ " + g + "USED = " + std::to_string(n));
      }
      auto characters = [&](const char* name) {
        const Parameter* p = find(group, name);
        if (p && (p->type != -1 || p->dims.size() > 2)) {
          fail(p->name + " (type " + std::to_string(p->type) + ", dimensions " + dims_text(p->dims) +
               ") must be characters, one label per column");
        }
        return p;
      };
      const Parameter* labels = characters("LABELS");
      const Parameter* contexts = characters("CONTEXTS");
      const Parameter* descriptions = characters("DESCRIPTIONS");
      for (size_t i = 0; i < n; ++i) {
        C3dEvent e;
        const double minutes = dec_.f32(times->data + 8 * i), seconds = dec_.f32(times->data + 8 * i + 4);
        e.t = minutes * 60.0 + seconds;
        if (!std::isfinite(e.t) || std::abs(e.t) > kMaxTime) {
          fail(times->name + ": event " + std::to_string(i + 1) + " at " + format_number(minutes) + " min " +
               format_number(seconds) + " s; must be finite");
        }
        if (labels) e.label = text(*labels, i);
        if (contexts) e.context = text(*contexts, i);
        if (descriptions) e.description = text(*descriptions, i);
        if (e.label.empty()) e.label = "EVENT" + std::to_string(i + 1);
        out.events.push_back(std::move(e));
      }
    } else {
      // Header words 151 (count, 0–18), 153–188 (times, s), 199–234 (labels, 4 characters).
      const int header_events = dec_.i16(h + 300);
      if (header_events < 0 || header_events > 18) {
        out.warnings.push_back(label_ + ": header event count " + std::to_string(header_events) +
                               " is not 0–18; the header's events are ignored");
      } else {
        for (int i = 0; i < header_events; ++i) {
          C3dEvent e;
          e.t = dec_.f32(h + 304 + 4 * i);
          if (!std::isfinite(e.t) || std::abs(e.t) > kMaxTime) {
            out.warnings.push_back(label_ + ": header event " + std::to_string(i + 1) + " at " + format_number(e.t) +
                                   " s is ignored; its time must be finite");
            continue;
          }
          std::string label(reinterpret_cast<const char*>(h + 396 + 4 * i), 4);
          for (char& c : label) {
            if (c == '\0') c = ' ';
          }
          e.label = detail::ascii_printable(label);
          while (!e.label.empty() && e.label.back() == ' ') e.label.pop_back();
          while (!e.label.empty() && e.label.front() == ' ') e.label.erase(0, 1);
          if (e.label.empty()) e.label = "EVENT" + std::to_string(i + 1);
          e.from_header = true;
          out.events.push_back(std::move(e));
        }
      }
    }
    std::stable_sort(out.events.begin(), out.events.end(), [](const C3dEvent& a, const C3dEvent& b) { return a.t < b.t; });
  }

  // The analog samples after the points of each frame (`first` = byte of frame 0's first analog
  // word; frames `frame_bytes` apart): per frame, samples_per_frame rows of ANALOG:USED words,
  // int16 (uint16 when ANALOG:FORMAT is UNSIGNED) or float as the points. Real value per the C3D
  // User Guide (ANALOG:SCALE): (raw − ANALOG:OFFSET) × ANALOG:SCALE × ANALOG:GEN_SCALE.
  void read_analog(C3dPoints& out, const AnalogLayout& layout, long frames, size_t first, size_t frame_bytes) const {
    const size_t n = layout.channels;
    const size_t word = out.float_storage ? 4 : 2;
    bool unsigned_words = false;
    if (const Parameter* p = find("ANALOG", "FORMAT"); p && p->type == -1) unsigned_words = upper(text(*p, 0)) == "UNSIGNED";
    auto per_channel = [&](const char* name, double fallback) {
      std::vector<double> v(n, fallback);
      const Parameter* p = find("ANALOG", name);
      if (!p) return v;
      if (p->type == -1) fail(p->name + " is a character parameter; expected numbers");
      if (p->elements < n) {
        fail(p->name + " has " + std::to_string(p->elements) + " values for " + std::to_string(n) + " channels (ANALOG:USED)");
      }
      for (size_t i = 0; i < n; ++i) {
        v[i] = unsigned_words && p->type == 2 ? dec_.u16(p->data + 2 * i) : number(*p, i);
        if (!std::isfinite(v[i])) fail(p->name + " value " + std::to_string(i + 1) + " is " + format_number(v[i]) + "; must be finite");
      }
      return v;
    };
    const std::vector<double> scale = per_channel("SCALE", 1.0);
    const std::vector<double> offset = per_channel("OFFSET", 0.0);
    out.analog_gen_scale = 1.0;
    if (const Parameter* p = find("ANALOG", "GEN_SCALE")) out.analog_gen_scale = scalar(*p);
    if (!std::isfinite(out.analog_gen_scale) || out.analog_gen_scale == 0) {
      fail("ANALOG:GEN_SCALE is " + format_number(out.analog_gen_scale) + "; must be a nonzero finite number");
    }
    const std::vector<std::string> names = labels("ANALOG", n);
    const Parameter* units = find("ANALOG", "UNITS");
    if (units && units->type != -1) units = nullptr;
    const size_t unit_count = units ? (units->dims.size() == 2 ? static_cast<size_t>(units->dims[1]) : 1) : 0;
    out.analog_channels.resize(n);
    for (size_t i = 0; i < n; ++i) {
      C3dAnalogChannel& c = out.analog_channels[i];
      c.label = names[i].empty() ? "ANALOG" + std::to_string(i + 1) : names[i];
      if (units) c.unit = text(*units, unit_count == 1 ? 0 : i);
      c.scale = scale[i];
      c.offset = offset[i];
    }
    out.analog_rate_hz = layout.rate_hz;
    out.analog_samples_per_frame = static_cast<int>(layout.per_frame);
    out.analog.resize(frames * static_cast<Eigen::Index>(layout.per_frame), static_cast<Eigen::Index>(n));
    for (long f = 0; f < frames; ++f) {
      const unsigned char* frame = data(first + static_cast<size_t>(f) * frame_bytes);
      for (size_t s = 0; s < layout.per_frame; ++s) {
        const Eigen::Index row = f * static_cast<Eigen::Index>(layout.per_frame) + static_cast<Eigen::Index>(s);
        for (size_t c = 0; c < n; ++c) {
          const unsigned char* q = frame + (s * n + c) * word;
          const double raw = out.float_storage ? dec_.f32(q) : unsigned_words ? dec_.u16(q) : dec_.i16(q);
          out.analog(row, static_cast<Eigen::Index>(c)) = (raw - offset[c]) * scale[c] * out.analog_gen_scale;
        }
      }
    }
  }
  void need(size_t end, const char* what) const {
    if (end > bytes_.size()) fail(std::string("truncated in the ") + what);
  }
  const unsigned char* data(size_t offset) const {
    return reinterpret_cast<const unsigned char*>(bytes_.data()) + offset;
  }

  // Reads the chain of groups and parameters in bytes [start + 4, end) (the declared section,
  // inside the file). Every name, dimension list and value must lie inside the section.
  void parse_parameters(size_t start, size_t end) {
    size_t pos = start + 4;
    auto inside = [&](size_t entry, size_t bytes, const std::string& what) {
      if (bytes > end - entry) {
        fail("parameter section: " + what + " at byte " + std::to_string(entry) + " runs past the section's end (byte " +
             std::to_string(end) + ")");
      }
    };
    std::map<int, std::string> group_names;
    struct Pending {
      int group;
      std::string name;
      Parameter p;
    };
    std::vector<Pending> pending;
    while (pos + 2 <= end) {
      const int name_len = std::abs(static_cast<int8_t>(*data(pos)));
      const int id = static_cast<int8_t>(*data(pos + 1));
      if (name_len == 0 || id == 0) break;
      inside(pos, 2 + static_cast<size_t>(name_len) + 2, "the entry");
      const std::string name = upper(std::string(reinterpret_cast<const char*>(data(pos + 2)), static_cast<size_t>(name_len)));
      const size_t offset_pos = pos + 2 + static_cast<size_t>(name_len);
      const int next = dec_.u16(data(offset_pos));
      const size_t body = offset_pos + 2;
      if (id < 0) {
        group_names[-id] = name;
      } else {
        const std::string what = "parameter " + detail::ascii_printable(name);
        inside(body, 2, what);
        Parameter p;
        p.name = detail::ascii_printable(name);
        p.type = static_cast<int8_t>(*data(body));
        if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4) {
          fail(what + " has data type " + std::to_string(p.type) + "; must be -1, 1, 2 or 4");
        }
        const size_t ndims = *data(body + 1);
        inside(body, 2 + ndims, what + "'s dimensions");
        for (size_t k = 0; k < ndims; ++k) p.dims.push_back(*data(body + 2 + k));
        // The value must fit in the rest of the section; checked after each factor (each at
        // most 255), the product fails before it could overflow.
        const size_t room = end - (body + 2 + ndims);
        const size_t width = static_cast<size_t>(std::abs(p.type));
        for (int d : p.dims) {
          p.elements *= static_cast<size_t>(d);
          if (p.elements * width > room) {
            fail(what + ": its value (dimensions " + dims_text(p.dims) + ", " + std::to_string(width) +
                 " bytes each) runs past the parameter section's end (byte " + std::to_string(end) + ")");
          }
        }
        p.data = data(body + 2 + ndims);
        pending.push_back({id, name, std::move(p)});
      }
      if (next == 0) break;
      pos = offset_pos + static_cast<size_t>(next);
      if (pos > end) {
        fail("parameter section: the entry " + detail::ascii_printable(name) + " points to byte " + std::to_string(pos) +
             ", past the section's end (byte " + std::to_string(end) + ")");
      }
    }
    for (auto& item : pending) {
      auto g = group_names.find(item.group);
      if (g == group_names.end()) continue;
      item.p.name = detail::ascii_printable(g->second) + ":" + item.p.name;
      params_[g->second + ":" + item.name] = std::move(item.p);
    }
  }

  const Parameter* find(const std::string& group, const std::string& name) const {
    auto it = params_.find(group + ":" + name);
    return it == params_.end() ? nullptr : &it->second;
  }

  // The first value of a numeric parameter.
  double scalar(const Parameter& p) const {
    if (p.elements == 0) fail(p.name + " has no value (a dimension is 0)");
    switch (p.type) {
      case 1: return static_cast<int8_t>(p.data[0]);
      case 2: return dec_.i16(p.data);
      case 4: return dec_.f32(p.data);
      default: fail(p.name + " is a character parameter; expected a number");
    }
  }

  // The first value of an int16 parameter holding a count (0–65535; C3D writers store counts
  // above 32767 in the same 16 bits).
  size_t count(const Parameter& p) const {
    if (p.elements == 0) fail(p.name + " has no value (a dimension is 0)");
    return dec_.u16(p.data);
  }

  // Element `index` of a character parameter (dims[0] characters each), trimmed; "" when the
  // parameter has fewer elements.
  std::string text(const Parameter& p, size_t index) const {
    const size_t width = p.dims.empty() ? 1 : static_cast<size_t>(p.dims[0]);
    if (width == 0 || width * (index + 1) > p.elements) return {};
    std::string s(reinterpret_cast<const char*>(p.data) + width * index, width);
    while (!s.empty() && (s.back() == ' ' || s.back() == '\0')) s.pop_back();
    size_t b = 0;
    while (b < s.size() && s[b] == ' ') ++b;
    return s.substr(b);
  }

  std::string label_;
  std::string bytes_;
  Decoder dec_;
  std::map<std::string, Parameter> params_;
};

}  // namespace

C3dPoints read_c3d_points(const std::filesystem::path& path, bool with_analog) { return C3dParser(path).parse(with_analog); }

namespace {

// The analog channels named in `wanted` ("all": every one), as Channels at their own times.
std::vector<Channel> analog_channels(const C3dPoints& points, const std::vector<std::string>& wanted,
                                     const std::string& label) {
  std::vector<std::string> names;
  for (const auto& c : points.analog_channels) names.push_back(c.label);
  std::vector<size_t> chosen;
  if (std::find(wanted.begin(), wanted.end(), "all") != wanted.end()) {
    for (size_t i = 0; i < names.size(); ++i) chosen.push_back(i);
  } else {
    for (const auto& name : wanted) {
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end()) {
        throw InputError(label + ": no analog channel '" + name + "'; analog channels are: " +
                         (names.empty() ? std::string("none") : detail::join(names)));
      }
      chosen.push_back(static_cast<size_t>(it - names.begin()));
    }
  }
  const Eigen::Index rows = points.analog.rows();
  Eigen::VectorXd t(rows);
  const double start = (points.first_frame - 1) / points.rate_hz;
  for (Eigen::Index j = 0; j < rows; ++j) t(j) = start + static_cast<double>(j) / points.analog_rate_hz;
  std::vector<Channel> out;
  for (size_t i : chosen) {
    for (size_t k : chosen) {
      if (k < i && names[k] == names[i]) throw InputError(label + ": analog channels " + std::to_string(k + 1) + " and " +
                                                          std::to_string(i + 1) + " are both labelled '" + names[i] + "'");
    }
    out.push_back({names[i], points.analog_channels[i].unit, t, points.analog.col(static_cast<Eigen::Index>(i)), ""});
  }
  return out;
}

}  // namespace

ReadResult read_c3d(const std::filesystem::path& path, const ReadOptions& options) {
  const C3dPoints points = read_c3d_points(path, !options.analog.empty());
  const std::vector<size_t> chosen = detail::choose_markers(points.labels, options.markers, path.string());
  const std::vector<Channel> channels =
      options.analog.empty() ? std::vector<Channel>{} : analog_channels(points, options.analog, path.string());
  std::vector<Event> events;
  for (const C3dEvent& e : points.events) events.push_back({e.t, 0.0, e.name()});
  const Eigen::Index n = points.frames();
  Eigen::VectorXd t(n);
  for (Eigen::Index i = 0; i < n; ++i) t(i) = (points.first_frame - 1 + static_cast<double>(i)) / points.rate_hz;
  std::vector<Trial> trials;
  for (size_t m : chosen) {
    Trial trial;
    trial.subject = options.subject;
    trial.id = path.stem().string() + "_" + points.labels[m];
    trial.unit = options.unit.empty() ? points.units : options.unit;
    trial.source_file = path.string();
    trial.source_columns = "marker=" + points.labels[m];
    trial.metadata["marker"] = points.labels[m];
    trial.metadata["rate_hz"] = points.rate_hz;
    trial.t = t;
    trial.positions = points.coordinates[m];
    trial.channels = channels;
    trial.events = events;
    trials.push_back(std::move(trial));
  }
  ReadResult result;
  result.warnings = points.warnings;
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

}  // namespace motionkit
