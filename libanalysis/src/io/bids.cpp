#include "motionkit/io/bids.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <set>
#include <string_view>
#include <variant>

#include "motionkit/core/error.hpp"
#include "motionkit/core/json.hpp"
#include "text.hpp"

namespace motionkit {
namespace fs = std::filesystem;

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// The MISC channel holding Trial::invalid (0 or 1 per sample) in the recordings motionkit writes.
constexpr const char* kInvalidChannel = "motionkit_invalid";

std::string tsv_number(double v) { return std::isnan(v) ? "n/a" : format_number(v); }

// ---- JSON (the sidecars) ----

struct JsonValue {
  enum class Kind { null, boolean, number, string, array, object } kind = Kind::null;
  bool boolean = false;
  double number = 0.0;
  std::string string;
  std::vector<JsonValue> array;
  // An object's members, in file order: keys[i] → values[i] (two vectors, as a vector of
  // pairs of this incomplete type is not allowed).
  std::vector<std::string> keys;
  std::vector<JsonValue> values;
};

// RFC 8259 JSON; throws InputError "<label>:<line>: <rule>".
class JsonParser {
 public:
  JsonParser(std::string_view text, std::string label) : text_(text), label_(std::move(label)) {}
  JsonValue document() {
    JsonValue v = value(0);
    blanks();
    if (pos_ != text_.size()) fail("text after the JSON value");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& rule) const {
    const size_t line = 1 + static_cast<size_t>(std::count(text_.begin(), text_.begin() + static_cast<std::ptrdiff_t>(std::min(pos_, text_.size())), '\n'));
    throw InputError(label_ + ":" + std::to_string(line) + ": not valid JSON: " + rule);
  }
  void blanks() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' || text_[pos_] == '\n' || text_[pos_] == '\r')) ++pos_;
  }
  bool take(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }
  static void append_utf8(std::string& out, uint32_t c) {
    if (c < 0x80) {
      out += static_cast<char>(c);
    } else if (c < 0x800) {
      out += static_cast<char>(0xC0 | (c >> 6));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else if (c < 0x10000) {
      out += static_cast<char>(0xE0 | (c >> 12));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (c >> 18));
      out += static_cast<char>(0x80 | ((c >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((c >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (c & 0x3F));
    }
  }
  uint32_t hex4() {
    if (pos_ + 4 > text_.size()) fail("a \\u escape needs 4 hex digits");
    uint32_t c = 0;
    for (int i = 0; i < 4; ++i) {
      const char h = text_[pos_++];
      c <<= 4;
      if (h >= '0' && h <= '9') c |= static_cast<uint32_t>(h - '0');
      else if (h >= 'a' && h <= 'f') c |= static_cast<uint32_t>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F') c |= static_cast<uint32_t>(h - 'A' + 10);
      else fail("a \\u escape needs 4 hex digits");
    }
    return c;
  }
  std::string string() {
    ++pos_;  // the opening quote
    std::string out;
    while (true) {
      if (pos_ >= text_.size()) fail("a string has no closing quote");
      const char c = text_[pos_++];
      if (c == '"') return out;
      if (static_cast<unsigned char>(c) < 0x20) fail("a control character inside a string");
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) fail("a string has no closing quote");
      const char e = text_[pos_++];
      switch (e) {
        case '"': out += '"'; break;
        case '\\': out += '\\'; break;
        case '/': out += '/'; break;
        case 'b': out += '\b'; break;
        case 'f': out += '\f'; break;
        case 'n': out += '\n'; break;
        case 'r': out += '\r'; break;
        case 't': out += '\t'; break;
        case 'u': {
          uint32_t c1 = hex4();
          if (c1 >= 0xD800 && c1 < 0xDC00 && take("\\u")) {
            const uint32_t c2 = hex4();
            if (c2 >= 0xDC00 && c2 < 0xE000) c1 = 0x10000 + ((c1 - 0xD800) << 10) + (c2 - 0xDC00);
          }
          append_utf8(out, c1);
          break;
        }
        default: fail(std::string("unknown escape \\") + e);
      }
    }
  }
  JsonValue value(int depth) {
    if (depth > 64) fail("nested deeper than 64");
    blanks();
    if (pos_ >= text_.size()) fail("a value is missing");
    JsonValue v;
    const char c = text_[pos_];
    if (c == '{') {
      v.kind = JsonValue::Kind::object;
      ++pos_;
      blanks();
      if (take("}")) return v;
      while (true) {
        blanks();
        if (pos_ >= text_.size() || text_[pos_] != '"') fail("an object key must be a string");
        std::string key = string();
        blanks();
        if (!take(":")) fail("':' expected after the key \"" + key + "\"");
        JsonValue member = value(depth + 1);
        v.keys.push_back(std::move(key));
        v.values.push_back(std::move(member));
        blanks();
        if (take(",")) continue;
        if (take("}")) return v;
        fail("',' or '}' expected");
      }
    }
    if (c == '[') {
      v.kind = JsonValue::Kind::array;
      ++pos_;
      blanks();
      if (take("]")) return v;
      while (true) {
        v.array.push_back(value(depth + 1));
        blanks();
        if (take(",")) continue;
        if (take("]")) return v;
        fail("',' or ']' expected");
      }
    }
    if (c == '"') {
      v.kind = JsonValue::Kind::string;
      v.string = string();
      return v;
    }
    if (take("true")) {
      v.kind = JsonValue::Kind::boolean;
      v.boolean = true;
      return v;
    }
    if (take("false")) {
      v.kind = JsonValue::Kind::boolean;
      return v;
    }
    if (take("null")) return v;
    const size_t start = pos_;
    while (pos_ < text_.size() && std::string_view("+-0123456789.eE").find(text_[pos_]) != std::string_view::npos) ++pos_;
    if (start == pos_ || detail::parse_double(text_.substr(start, pos_ - start), v.number) != detail::ParseStatus::ok) {
      pos_ = start;
      fail("a value must be an object, array, string, number, true, false or null");
    }
    v.kind = JsonValue::Kind::number;
    return v;
  }

  std::string_view text_;
  std::string label_;
  size_t pos_ = 0;
};

JsonValue read_json(const fs::path& path) {
  const std::string bytes = detail::read_file(path);
  detail::require_text(bytes, path.string());
  std::string_view text = bytes;
  if (text.substr(0, 3) == "\xEF\xBB\xBF") text.remove_prefix(3);
  JsonValue v = JsonParser(text, path.string()).document();
  if (v.kind != JsonValue::Kind::object) throw InputError(path.string() + ":1: a BIDS sidecar must be a JSON object");
  return v;
}

// A JSON number for the writer: shortest round-trip digits; null for NaN/±inf (JSON has none).
std::string json_number(double value) { return std::isfinite(value) ? format_number(value) : "null"; }

// Pretty-printed JSON object from (key, JSON text) members.
std::string json_object(const std::vector<std::pair<std::string, std::string>>& members, const std::string& indent = "") {
  if (members.empty()) return "{}";
  std::string out = "{\n";
  for (size_t i = 0; i < members.size(); ++i) {
    out += indent + "  " + json_quote(members[i].first) + ": " + members[i].second + (i + 1 < members.size() ? ",\n" : "\n");
  }
  return out + indent + "}";
}

// ---- File names ----

struct Entity {
  std::string key, value;
};

// The entities and suffix of a BIDS file name ("sub-01_task-a_motion.tsv" → {sub 01, task a},
// "motion"); false when a part before the suffix is not key-value.
bool parse_name(const std::string& filename, const std::string& extension, std::vector<Entity>& entities, std::string& suffix) {
  if (filename.size() <= extension.size() || filename.compare(filename.size() - extension.size(), extension.size(), extension) != 0) return false;
  const std::string stem = filename.substr(0, filename.size() - extension.size());
  entities.clear();
  size_t start = 0;
  while (true) {
    const size_t underscore = stem.find('_', start);
    const std::string part = stem.substr(start, underscore == std::string::npos ? std::string::npos : underscore - start);
    if (underscore == std::string::npos) {
      suffix = part;
      return !suffix.empty() && suffix.find('-') == std::string::npos;
    }
    const size_t dash = part.find('-');
    if (dash == std::string::npos || dash == 0 || dash + 1 == part.size()) return false;
    entities.push_back({part.substr(0, dash), part.substr(dash + 1)});
    start = underscore + 1;
  }
}

std::string entity_value(const std::vector<Entity>& entities, const std::string& key) {
  for (const auto& e : entities) {
    if (e.key == key) return e.value;
  }
  return "";
}

bool entities_within(const std::vector<Entity>& part, const std::vector<Entity>& whole) {
  for (const auto& e : part) {
    if (entity_value(whole, e.key) != e.value) return false;
  }
  return true;
}

// The dataset root of a file: the nearest folder above it holding dataset_description.json,
// else the file's own folder.
fs::path dataset_root(const fs::path& file) {
  std::error_code ec;
  const fs::path start = fs::absolute(file, ec).parent_path();
  for (fs::path dir = start;; dir = dir.parent_path()) {
    if (fs::exists(dir / "dataset_description.json", ec)) return dir;
    if (dir == dir.parent_path() || dir.empty()) break;
  }
  return start;
}

// The sidecars with `suffix` and `extension` that apply to a recording with `entities` in
// `folder`, by the inheritance principle: from the root down to the folder, in each folder the
// applicable files with fewer entities first. The last is the nearest.
std::vector<fs::path> sidecars(const fs::path& folder, const fs::path& root, const std::vector<Entity>& entities,
                               const std::string& suffix, const std::string& extension) {
  std::vector<fs::path> chain;
  for (fs::path dir = folder;; dir = dir.parent_path()) {
    chain.push_back(dir);
    if (dir == root || dir == dir.parent_path() || dir.empty()) break;
  }
  std::reverse(chain.begin(), chain.end());
  std::vector<fs::path> found;
  for (const auto& dir : chain) {
    std::vector<std::pair<size_t, fs::path>> here;
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(dir, ec)) {
      if (!entry.is_regular_file(ec)) continue;
      std::vector<Entity> e;
      std::string s;
      if (!parse_name(entry.path().filename().string(), extension, e, s) || s != suffix) continue;
      if (entities_within(e, entities)) here.emplace_back(e.size(), entry.path());
    }
    std::sort(here.begin(), here.end());
    for (auto& h : here) found.push_back(h.second);
  }
  return found;
}

// ---- TSV ----

struct Tsv {
  std::string label;
  std::vector<std::string> header;
  std::vector<size_t> lines;  // 1-based line of each row
  std::vector<std::vector<std::string>> rows;
  // Column index of `name`, or -1.
  long column(const std::string& name) const {
    for (size_t c = 0; c < header.size(); ++c) {
      if (header[c] == name) return static_cast<long>(c);
    }
    return -1;
  }
};

// A BIDS table with a header row: tab-separated, each row with the header's field count.
Tsv read_tsv(const fs::path& path) {
  Tsv tsv;
  tsv.label = path.string();
  const std::string bytes = detail::read_file(path);
  detail::require_text(bytes, tsv.label);
  const auto lines = detail::split_lines(bytes);
  bool have_header = false;
  for (size_t i = 0; i < lines.size(); ++i) {
    if (detail::trim(lines[i]).empty()) continue;
    const auto fields = detail::split_fields(lines[i], '\t', detail::Blanks::trim);
    std::vector<std::string> row(fields.begin(), fields.end());
    if (!have_header) {
      tsv.header = std::move(row);
      have_header = true;
      continue;
    }
    if (row.size() != tsv.header.size()) {
      throw InputError(tsv.label + ":" + std::to_string(i + 1) + ": has " + std::to_string(row.size()) +
                       " tab-separated fields but the header has " + std::to_string(tsv.header.size()) +
                       " (BIDS tables: every row has the header's columns)");
    }
    tsv.rows.push_back(std::move(row));
    tsv.lines.push_back(i + 1);
  }
  if (!have_header) throw InputError(tsv.label + ": is empty; a BIDS table starts with a header row");
  return tsv;
}

long require_column(const Tsv& tsv, const std::string& name, const std::string& rule) {
  const long c = tsv.column(name);
  if (c < 0) throw InputError(tsv.label + ":1: no column '" + name + "' (" + rule + ")");
  return c;
}

// A metadata value from a TSV field: a number when it parses as one, else the text.
MetaValue meta_value(const std::string& field) {
  double v = 0;
  if (detail::parse_double(field, v) == detail::ParseStatus::ok && !std::isnan(v)) return v;
  return field;
}

struct ChannelRow {
  std::string name, component, type, tracked_point, units;
};

// ---- Reading ----

std::string lowercase(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

}  // namespace

bool is_bids_motion_file(const fs::path& path) {
  const std::string name = path.filename().string();
  const std::string end = "_motion.tsv";
  return name.size() > end.size() && name.compare(name.size() - end.size(), end.size(), end) == 0;
}

bool is_bids_directory(const fs::path& path) {
  std::error_code ec;
  if (fs::exists(path / "dataset_description.json", ec)) return true;
  fs::path normal = fs::absolute(path, ec).lexically_normal();
  if (normal.filename().empty()) normal = normal.parent_path();
  const std::string name = normal.filename().string();
  if (name.rfind("sub-", 0) == 0 || name.rfind("ses-", 0) == 0) return true;
  for (const auto& entry : fs::directory_iterator(path, ec)) {
    if (entry.is_regular_file(ec) && is_bids_motion_file(entry.path())) return true;
  }
  return false;
}

namespace {

// One recording as its files give it: channels (channels.tsv), sidecar (motion.json merged down
// the inheritance chain), times and columns (motion.tsv).
struct Recording {
  fs::path path;
  std::string label;
  std::vector<Entity> entities;
  fs::path folder, root;
  std::string channels_label;
  std::vector<ChannelRow> channels;
  long latency = -1;  // the LATENCY channel's column, or -1
  Eigen::VectorXd t;
  std::vector<std::vector<double>> columns;

};

// What motionkit wrote in a scans.tsv row for a recording: the original subject, trial and metadata.
struct ScansEntry {
  std::string subject, trial;
  std::optional<JsonValue> metadata;
};

// The rows of the channels.tsv that applies to the recording `label` (REQUIRED: one row per
// motion.tsv column); `channels_label` gets that file's name.
std::vector<ChannelRow> channel_rows(const std::string& label, const fs::path& folder, const fs::path& root,
                                     const std::vector<Entity>& entities, std::string& channels_label) {
  const auto channel_files = sidecars(folder, root, entities, "channels", ".tsv");
  if (channel_files.empty()) {
    throw InputError(label + ": no *_channels.tsv beside it (REQUIRED for motion: one row per column of the motion.tsv)");
  }
  const Tsv channels_tsv = read_tsv(channel_files.back());
  channels_label = channels_tsv.label;
  const std::string rule = "REQUIRED in a motion *_channels.tsv: name, component, type, tracked_point, units";
  const long c_name = require_column(channels_tsv, "name", rule);
  const long c_component = require_column(channels_tsv, "component", rule);
  const long c_type = require_column(channels_tsv, "type", rule);
  const long c_point = require_column(channels_tsv, "tracked_point", rule);
  const long c_units = require_column(channels_tsv, "units", rule);
  std::vector<ChannelRow> channels;
  std::set<std::string> names;
  for (size_t r = 0; r < channels_tsv.rows.size(); ++r) {
    const auto& row = channels_tsv.rows[r];
    ChannelRow ch{row[static_cast<size_t>(c_name)], lowercase(row[static_cast<size_t>(c_component)]),
                  row[static_cast<size_t>(c_type)], row[static_cast<size_t>(c_point)], row[static_cast<size_t>(c_units)]};
    const std::string where = channels_tsv.label + ":" + std::to_string(channels_tsv.lines[r]) + ": ";
    if (ch.name.empty() || ch.name == "n/a") throw InputError(where + "a channel needs a name");
    if (!names.insert(ch.name).second) throw InputError(where + "channel name '" + ch.name + "' appears twice (names are unique)");
    std::transform(ch.type.begin(), ch.type.end(), ch.type.begin(), [](unsigned char c) { return static_cast<char>(std::toupper(c)); });
    if (!std::all_of(ch.type.begin(), ch.type.end(), [](unsigned char c) { return c < 0x80 && (std::isalnum(c) || c == '_'); })) {
      throw InputError(where + "channel '" + ch.name + "': type '" + detail::printable(ch.type, 40) +
                       "' is not a BIDS channel type (letters and digits, e.g. POS, VEL, MISC)");
    }
    if (ch.type == "POS" && ch.component != "x" && ch.component != "y" && ch.component != "z") {
      throw InputError(where + "POS channel '" + ch.name + "' has component '" + ch.component + "'; POS components are x, y or z");
    }
    if (ch.units == "n/a") ch.units.clear();
    channels.push_back(std::move(ch));
  }
  if (channels.empty()) throw InputError(channels_tsv.label + ": lists no channels");
  return channels;
}

Recording load_recording(const fs::path& path) {
  Recording rec;
  rec.path = path;
  rec.label = path.string();
  const std::string& label = rec.label;
  std::string suffix;
  if (!parse_name(path.filename().string(), ".tsv", rec.entities, suffix) || suffix != "motion") {
    throw InputError(label + ": not a BIDS motion file name (sub-<label>_..._motion.tsv: key-value entities joined by '_')");
  }
  rec.folder = fs::absolute(path).parent_path();
  rec.root = dataset_root(path);
  const auto& entities = rec.entities;

  rec.channels = channel_rows(rec.label, rec.folder, rec.root, entities, rec.channels_label);
  const auto& channels = rec.channels;

  // motion.json: REQUIRED, SamplingFrequency and TaskName; merged down the inheritance chain.
  std::map<std::string, JsonValue> sidecar;
  const auto json_files = sidecars(rec.folder, rec.root, entities, "motion", ".json");
  for (const auto& file : json_files) {
    JsonValue json = read_json(file);
    for (size_t m = 0; m < json.keys.size(); ++m) sidecar[json.keys[m]] = std::move(json.values[m]);
  }
  if (json_files.empty()) {
    throw InputError(label + ": no *_motion.json beside it (REQUIRED for motion: SamplingFrequency, TaskName)");
  }
  const std::string json_label = json_files.back().string();
  for (size_t c = 0; c < channels.size(); ++c) {
    if (channels[c].type == "LATENCY") {
      if (rec.latency >= 0) throw InputError(rec.channels_label + ": more than one LATENCY channel");
      rec.latency = static_cast<long>(c);
    }
  }
  double rate = 0;
  {
    const auto it = sidecar.find("SamplingFrequency");
    if (it == sidecar.end()) {
      throw InputError(json_label + ": no SamplingFrequency (REQUIRED in *_motion.json: the nominal sampling frequency, Hz)");
    }
    if (it->second.kind == JsonValue::Kind::number) rate = it->second.number;
    if (rec.latency < 0 && !(rate > 0 && std::isfinite(rate))) {
      throw InputError(json_label + ": SamplingFrequency must be a positive number of Hz (the samples have no LATENCY channel)");
    }
  }

  // motion.tsv: no header, one column per channel.
  const std::string bytes = detail::read_file(path);
  detail::require_text(bytes, label);
  const auto lines = detail::split_lines(bytes);
  auto& columns = rec.columns;
  columns.resize(channels.size());
  for (size_t i = 0; i < lines.size(); ++i) {
    if (detail::trim(lines[i]).empty()) continue;
    const auto fields = detail::split_fields(lines[i], '\t', detail::Blanks::trim);
    if (fields.size() != channels.size()) {
      throw InputError(label + ":" + std::to_string(i + 1) + ": has " + std::to_string(fields.size()) + " tab-separated fields but " +
                       rec.channels_label + " lists " + std::to_string(channels.size()) +
                       " channels (the columns of *_motion.tsv match the rows of *_channels.tsv, in order)");
    }
    for (size_t c = 0; c < fields.size(); ++c) {
      double v = kNaN;
      if (fields[c] != "n/a") {
        const auto status = detail::parse_double(fields[c], v);
        if (status != detail::ParseStatus::ok) {
          throw InputError(label + ":" + std::to_string(i + 1) + ": column " + std::to_string(c + 1) + " (" + channels[c].name +
                           "): " + detail::parse_error(status, fields[c]) + " (motion.tsv fields are numbers or n/a)");
        }
      }
      columns[c].push_back(v);
    }
  }
  const size_t n = columns[0].size();
  if (n == 0) throw InputError(label + ": holds no samples");

  rec.t.resize(static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    rec.t(static_cast<Eigen::Index>(i)) = rec.latency >= 0 ? columns[static_cast<size_t>(rec.latency)][i] : static_cast<double>(i) / rate;
  }
  if (rec.latency >= 0) {
    for (size_t i = 0; i < n; ++i) {
      if (!std::isfinite(rec.t(static_cast<Eigen::Index>(i)))) {
        throw InputError(label + ":" + std::to_string(i + 1) + ": LATENCY channel '" + channels[static_cast<size_t>(rec.latency)].name +
                         "' is n/a or not finite; every sample needs its time");
      }
    }
  }
  return rec;
}

ScansEntry scans_entry(const Recording& rec) {
  ScansEntry entry;
  for (const auto& file : sidecars(rec.folder, rec.root, rec.entities, "scans", ".tsv")) {
    const Tsv scans = read_tsv(file);
    const long c_file = require_column(scans, "filename", "REQUIRED in *_scans.tsv");
    const std::string relative = fs::absolute(rec.path).lexically_normal().lexically_relative(fs::absolute(file).parent_path().lexically_normal()).generic_string();
    for (size_t r = 0; r < scans.rows.size(); ++r) {
      if (scans.rows[r][static_cast<size_t>(c_file)] != relative) continue;
      const auto field = [&scans, &scans_row = scans.rows[r]](const std::string& name) {
        const long c = scans.column(name);
        return c < 0 || scans_row[static_cast<size_t>(c)] == "n/a" ? std::string() : scans_row[static_cast<size_t>(c)];
      };
      entry.subject = field("motionkit_subject");
      entry.trial = field("motionkit_trial");
      const std::string meta = field("motionkit_metadata");
      if (!meta.empty()) {
        JsonValue v = JsonParser(meta, scans.label + ":" + std::to_string(scans.lines[r]) + ": motionkit_metadata").document();
        if (v.kind != JsonValue::Kind::object) {
          throw InputError(scans.label + ":" + std::to_string(scans.lines[r]) + ": motionkit_metadata must be a JSON object");
        }
        entry.metadata = std::move(v);
      }
    }
  }
  return entry;
}

// Whether two recordings' entities are equal but for tracksys (which differs): recordings of
// one acquisition by two tracking systems.
bool same_acquisition(const std::vector<Entity>& a, const std::vector<Entity>& b) {
  if (a.size() != b.size()) return false;
  bool other_system = false;
  for (const auto& e : a) {
    if (std::none_of(b.begin(), b.end(), [&e](const Entity& f) { return f.key == e.key; })) return false;
    const std::string v = entity_value(b, e.key);
    if (e.key == "tracksys") other_system = v != e.value;
    else if (v != e.value) return false;
  }
  return other_system;
}

bool has_positions(const std::vector<ChannelRow>& channels) {
  return std::any_of(channels.begin(), channels.end(), [](const ChannelRow& c) { return c.type == "POS"; });
}

// The recordings in `folder` of the acquisition `entities` by other tracking systems, those
// with POS channels or those without, as `with_positions` asks (from their channels.tsv).
std::vector<fs::path> companions(const fs::path& folder, const fs::path& root, const std::vector<Entity>& entities, bool with_positions) {
  std::vector<std::pair<std::string, fs::path>> paths;  // tracksys label, recording
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(folder, ec)) {
    if (!entry.is_regular_file(ec) || !is_bids_motion_file(entry.path())) continue;
    std::vector<Entity> e;
    std::string s;
    if (!parse_name(entry.path().filename().string(), ".tsv", e, s) || !same_acquisition(entities, e)) continue;
    std::string channels_label;
    if (has_positions(channel_rows(entry.path().string(), folder, root, e, channels_label)) == with_positions) {
      paths.emplace_back(entity_value(e, "tracksys"), entry.path());
    }
  }
  // Shorter labels first, then in character order: <K>analog, <K>analog2, ..., <K>analog10.
  std::sort(paths.begin(), paths.end(), [](const auto& a, const auto& b) {
    return a.first.size() != b.first.size() ? a.first.size() < b.first.size() : a.first < b.first;
  });
  std::vector<fs::path> out;
  for (auto& p : paths) out.push_back(std::move(p.second));
  return out;
}

// Whether `path` is a recording without positions beside one of the same acquisition with them
// (read as that one's channels, not as trials of its own).
bool is_companion(const fs::path& path) {
  std::vector<Entity> entities;
  std::string suffix;
  if (!parse_name(path.filename().string(), ".tsv", entities, suffix)) return false;
  const fs::path folder = fs::absolute(path).parent_path();
  const fs::path root = dataset_root(path);
  std::string channels_label;
  try {
    if (has_positions(channel_rows(path.string(), folder, root, entities, channels_label))) return false;
    return !companions(folder, root, entities, true).empty();
  } catch (const InputError&) {
    return false;  // read_bids says what is broken
  }
}

}  // namespace

std::vector<fs::path> bids_motion_files(const fs::path& directory) {
  std::vector<fs::path> files;
  std::error_code ec;
  fs::recursive_directory_iterator it(directory, fs::directory_options::none, ec), end;
  if (ec) throw InputError(directory.string() + ": cannot list the directory: " + ec.message());
  for (; it != end; it.increment(ec)) {
    if (ec) throw InputError(directory.string() + ": cannot list the directory: " + ec.message());
    const std::string name = it->path().filename().string();
    if (it->is_directory(ec)) {
      if (name == "derivatives" || name == "sourcedata" || name == "code" || (!name.empty() && name[0] == '.')) {
        it.disable_recursion_pending();
      }
      continue;
    }
    if (it->is_regular_file(ec) && is_bids_motion_file(it->path()) && !is_companion(it->path())) files.push_back(it->path());
  }
  std::sort(files.begin(), files.end());
  if (files.empty()) throw InputError(directory.string() + ": a BIDS folder without any *_motion.tsv recording");
  return files;
}

ReadResult read_bids(const fs::path& path, const ReadOptions& options) {
  const Recording rec = load_recording(path);
  const std::string& label = rec.label;
  const auto& entities = rec.entities;
  const auto& channels = rec.channels;
  const auto& columns = rec.columns;
  const auto& t = rec.t;
  const size_t n = columns[0].size();
  const fs::path& folder = rec.folder;
  const fs::path& root = rec.root;

  if (!has_positions(channels)) {
    const auto with_positions = companions(folder, root, entities, true);
    if (with_positions.empty()) {
      throw InputError(rec.channels_label + ": no POS channel; motionkit reads positions (type POS, components x, y, z), and no "
                       "recording of the same acquisition by another tracking system (the same entities but tracksys) has them");
    }
    throw InputError(label + ": no POS channel; its channels are read, at their own times, as channels of the trials of " +
                     with_positions.front().filename().string() + " (the same acquisition by another tracking system): read that");
  }

  // Events.
  std::vector<Event> events;
  {
    const auto event_files = sidecars(folder, root, entities, "events", ".tsv");
    if (!event_files.empty()) {
      const Tsv ev = read_tsv(event_files.back());
      const long c_onset = require_column(ev, "onset", "REQUIRED in *_events.tsv: onset, duration");
      const long c_duration = ev.column("duration");
      const long c_trial_type = ev.column("trial_type");
      const long c_value = ev.column("value");
      for (size_t r = 0; r < ev.rows.size(); ++r) {
        const auto& row = ev.rows[r];
        const std::string where = ev.label + ":" + std::to_string(ev.lines[r]) + ": ";
        Event e;
        const auto status = detail::parse_double(row[static_cast<size_t>(c_onset)], e.t);
        if (status != detail::ParseStatus::ok || std::isnan(e.t)) {
          throw InputError(where + "onset: " + (status == detail::ParseStatus::ok ? std::string("n/a") : detail::parse_error(status, row[static_cast<size_t>(c_onset)])) +
                           " (onset is a number of seconds)");
        }
        if (c_duration >= 0 && row[static_cast<size_t>(c_duration)] != "n/a") {
          const auto ds = detail::parse_double(row[static_cast<size_t>(c_duration)], e.duration);
          if (ds != detail::ParseStatus::ok || std::isnan(e.duration) || e.duration < 0) {
            throw InputError(where + "duration '" + detail::printable(row[static_cast<size_t>(c_duration)], 40) +
                             "' must be a number of seconds ≥ 0 or n/a");
          }
        }
        for (long c : {c_trial_type, c_value}) {
          if (e.label.empty() && c >= 0 && row[static_cast<size_t>(c)] != "n/a" && !row[static_cast<size_t>(c)].empty()) {
            e.label = row[static_cast<size_t>(c)];
          }
        }
        if (e.label.empty()) e.label = "event";
        events.push_back(e);
      }
    }
  }

  // Subject metadata from participants.tsv.
  const std::string sub = entity_value(entities, "sub");
  std::map<std::string, MetaValue> participant;
  {
    std::error_code ec;
    const fs::path file = root / "participants.tsv";
    if (!sub.empty() && fs::exists(file, ec)) {
      const Tsv p = read_tsv(file);
      const long c_id = require_column(p, "participant_id", "REQUIRED in participants.tsv");
      for (const auto& row : p.rows) {
        if (row[static_cast<size_t>(c_id)] != "sub-" + sub) continue;
        for (size_t c = 0; c < row.size(); ++c) {
          if (static_cast<long>(c) == c_id || row[c] == "n/a" || row[c].empty() || p.header[c] == "motionkit_subject") continue;
          participant[p.header[c]] = meta_value(row[c]);
        }
      }
    }
  }

  const ScansEntry original = scans_entry(rec);

  // Channels recorded by other tracking systems of the same acquisition (an analog system at
  // its own rate): every channel but their LATENCY, at their own times. A recording motionkit
  // wrote names its trial in scans.tsv; one naming another trial is not this one's.
  std::vector<std::pair<std::string, Channel>> companion_channels;  // tracksys label, channel
  for (const fs::path& companion : companions(folder, root, entities, false)) {
    const Recording other = load_recording(companion);
    const ScansEntry names = scans_entry(other);
    if (!original.trial.empty() && !names.trial.empty() && (names.trial != original.trial || names.subject != original.subject)) continue;
    for (size_t c = 0; c < other.channels.size(); ++c) {
      if (static_cast<long>(c) == other.latency) continue;
      Channel ch;
      ch.name = other.channels[c].name;
      ch.unit = other.channels[c].units;
      ch.type = other.channels[c].type;
      ch.t = other.t;
      ch.values = Eigen::Map<const Eigen::VectorXd>(other.columns[c].data(), other.t.size());
      companion_channels.emplace_back(entity_value(other.entities, "tracksys"), std::move(ch));
    }
  }

  // Tracked points with POS channels, in channel order.
  std::vector<std::string> points;
  for (const auto& ch : channels) {
    if (ch.type == "POS" && std::find(points.begin(), points.end(), ch.tracked_point) == points.end()) points.push_back(ch.tracked_point);
  }
  const std::set<std::string> position_points(points.begin(), points.end());
  std::string id_stem;
  for (const auto& e : entities) {
    if (e.key == "sub") continue;
    id_stem += (id_stem.empty() ? "" : "_") + e.key + "-" + e.value;
  }

  std::vector<Trial> trials;
  for (const size_t p : detail::choose_markers(points, options.markers, label)) {
    const std::string& point = points[p];
    Trial trial;
    trial.subject = sub.empty() ? options.subject : sub;
    trial.id = id_stem + "_" + point;
    trial.t = t;
    trial.source_file = label;
    std::vector<size_t> pos(3, channels.size());
    std::string unit;
    bool unit_set = false;
    for (size_t c = 0; c < channels.size(); ++c) {
      const auto& ch = channels[c];
      if (ch.type != "POS" || ch.tracked_point != point) continue;
      const size_t axis = static_cast<size_t>(ch.component[0] - 'x');
      if (pos[axis] != channels.size()) {
        throw InputError(rec.channels_label + ": tracked point '" + point + "' has two POS channels of component " + ch.component);
      }
      if (unit_set && ch.units != unit) {
        throw InputError(rec.channels_label + ": tracked point '" + point + "': POS channels in units '" + unit + "' and '" +
                         ch.units + "'; a tracked point's coordinates share one unit");
      }
      unit = ch.units;
      unit_set = true;
      pos[axis] = c;
    }
    std::vector<size_t> used;
    std::string columns_text;
    for (size_t axis = 0; axis < 3; ++axis) {
      if (pos[axis] == channels.size()) continue;
      used.push_back(pos[axis]);
      columns_text += (columns_text.empty() ? "" : ",") + std::string(1, static_cast<char>('x' + axis)) + "=" + channels[pos[axis]].name;
    }
    trial.source_columns = columns_text;
    trial.unit = !options.unit.empty() ? options.unit : unit.empty() ? "m" : unit;
    trial.positions.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(used.size()));
    for (size_t k = 0; k < used.size(); ++k) {
      for (size_t i = 0; i < n; ++i) trial.positions(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(k)) = columns[used[k]][i];
    }
    for (size_t c = 0; c < channels.size(); ++c) {
      const auto& ch = channels[c];
      if (ch.type == "POS" && ch.tracked_point == point) continue;
      if (static_cast<long>(c) == rec.latency) continue;
      if (ch.tracked_point != point && position_points.count(ch.tracked_point)) continue;
      if (ch.name == kInvalidChannel && ch.tracked_point == point) {
        // motionkit's per-sample flags (Trial::invalid): 0 or 1 in every row.
        trial.invalid.resize(n);
        for (size_t i = 0; i < n; ++i) {
          const double v = columns[c][i];
          if (v != 0.0 && v != 1.0) {
            throw InputError(label + ":" + std::to_string(i + 1) + ": column " + std::to_string(c + 1) + " (" + ch.name + "): " +
                             tsv_number(v) + "; the flags of motionkit_invalid are 0 or 1");
          }
          trial.invalid[i] = static_cast<std::uint8_t>(v);
        }
        continue;
      }
      Channel out;
      out.name = ch.name;
      out.unit = ch.units;
      out.type = ch.type;
      out.values = Eigen::Map<const Eigen::VectorXd>(columns[c].data(), static_cast<Eigen::Index>(n));
      trial.channels.push_back(std::move(out));
    }
    for (const auto& [system, ch] : companion_channels) {
      Channel copy = ch;
      while (trial.channel(copy.name)) copy.name = system + "_" + copy.name;  // unique: names grow
      trial.channels.push_back(std::move(copy));
    }
    trial.events = events;
    if (original.metadata) {
      for (size_t m = 0; m < original.metadata->keys.size(); ++m) {
        const std::string& key = original.metadata->keys[m];
        const JsonValue& v = original.metadata->values[m];
        if (v.kind == JsonValue::Kind::number) trial.metadata[key] = v.number;
        else if (v.kind == JsonValue::Kind::null) trial.metadata[key] = kNaN;
        else if (v.kind == JsonValue::Kind::string) trial.metadata[key] = v.string;
        else if (v.kind == JsonValue::Kind::boolean) trial.metadata[key] = v.boolean ? 1.0 : 0.0;
      }
    } else {
      trial.metadata = participant;
      for (const char* key : {"ses", "task", "acq", "run", "tracksys", "desc"}) {
        const std::string value = entity_value(entities, key);
        if (value.empty()) continue;
        const std::string name = std::string(key) == "ses" ? "session" : key;
        trial.metadata[name] = std::string(key) == "run" ? meta_value(value) : MetaValue(value);
      }
      trial.metadata["tracked_point"] = point;
    }
    if (points.size() == 1 && !original.trial.empty()) trial.id = original.trial;
    if (!original.subject.empty()) trial.subject = original.subject;
    trials.push_back(std::move(trial));
  }
  ReadResult result;
  detail::finish_trials(std::move(trials), options, result);
  return result;
}

// ---- Labels ----

std::string bids_label(const std::string& name) {
  std::string label;
  for (unsigned char c : name) {
    if (std::isalnum(c) && c < 0x80) label += static_cast<char>(c);
  }
  if (!label.empty()) return label;
  uint64_t h = 1469598103934665603ULL;  // FNV-1a
  for (unsigned char c : name) {
    h ^= c;
    h *= 1099511628211ULL;
  }
  static const char hex[] = "0123456789abcdef";
  label = "x";
  for (int i = 15; i >= 0; --i) label += hex[(h >> (4 * i)) & 0xF];
  return label;
}

std::vector<std::string> bids_labels(const std::vector<std::string>& names) {
  std::vector<std::string> labels;
  std::set<std::string> taken;
  for (const auto& name : names) {
    const std::string base = bids_label(name);
    std::string label = base;
    for (int k = 2; taken.count(label); ++k) label = base + "n" + std::to_string(k);
    taken.insert(label);
    labels.push_back(label);
  }
  return labels;
}

// ---- Writing ----

void BidsExportOptions::validate() const {
  if (name.empty()) throw OptionError("bids name = '': must be a non-empty dataset name");
  const auto alnum = [](const std::string& s) {
    return !s.empty() && std::all_of(s.begin(), s.end(), [](unsigned char c) { return c < 0x80 && std::isalnum(c); });
  };
  if (!alnum(task)) throw OptionError("bids task = '" + task + "': must be a BIDS label (letters and digits only)");
  if (!alnum(tracksys)) throw OptionError("bids tracksys = '" + tracksys + "': must be a BIDS label (letters and digits only)");
  if (tracked_point.empty() || tracked_point.find_first_of("\t\r\n") != std::string::npos) {
    throw OptionError("bids tracked-point = '" + tracked_point + "': must be non-empty, without tab or line end");
  }
}

namespace {

// A TSV field: tabs and line ends become blanks; empty → n/a.
std::string tsv_field(const std::string& text) {
  std::string out = text;
  for (char& c : out) {
    if (c == '\t' || c == '\n' || c == '\r') c = ' ';
  }
  return out.empty() ? "n/a" : out;
}


std::string meta_text(const std::map<std::string, MetaValue>& metadata, const std::string& key) {
  const auto it = metadata.find(key);
  if (it == metadata.end()) return "";
  return to_string(it->second);
}

// The sampling of times `t` as BIDS gives it: a frequency f with t(i) = i / f exactly, or 0
// (then a LATENCY channel holds t).
double exact_rate(const Eigen::VectorXd& t) {
  const Eigen::Index n = t.size();
  if (n == 0 || t(0) != 0.0) return 0.0;
  if (n == 1) return 1.0;
  const double f = static_cast<double>(n - 1) / t(n - 1);
  for (const double candidate : {std::round(f), f}) {
    if (!(candidate > 0) || !std::isfinite(candidate)) continue;
    bool exact = true;
    for (Eigen::Index i = 0; i < n && exact; ++i) exact = static_cast<double>(i) / candidate == t(i);
    if (exact) return candidate;
  }
  return 0.0;
}

struct Column {
  std::string name, component, type, tracked_point, units;
  const double* values = nullptr;  // n values, stride `stride`
  Eigen::Index stride = 1;
  std::string description;  // channels.tsv's optional description ("" = n/a)
};

// One recording's files: motion.tsv, channels.tsv, motion.json.
void write_recording(BidsFiles& out, const std::string& stem, const Eigen::VectorXd& t, const std::vector<Column>& data,
                     std::vector<std::pair<std::string, std::string>> json, const std::string& task_name) {
  const double f = exact_rate(t);
  std::vector<Column> columns;
  if (f == 0.0) columns.push_back({"latency", "n/a", "LATENCY", "n/a", "s", t.data(), 1, ""});
  columns.insert(columns.end(), data.begin(), data.end());
  std::string motion;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    for (size_t c = 0; c < columns.size(); ++c) {
      motion += (c ? "\t" : "") + tsv_number(columns[c].values[i * columns[c].stride]);
    }
    motion += "\n";
  }
  const bool described = std::any_of(columns.begin(), columns.end(), [](const Column& c) { return !c.description.empty(); });
  std::string channels = std::string("name\tcomponent\ttype\ttracked_point\tunits") + (described ? "\tdescription\n" : "\n");
  std::map<std::string, int> counts;
  std::set<std::string> points;
  for (const auto& c : columns) {
    channels += tsv_field(c.name) + "\t" + c.component + "\t" + c.type + "\t" + tsv_field(c.tracked_point) + "\t" + tsv_field(c.units) +
                (described ? "\t" + tsv_field(c.description) : "") + "\n";
    ++counts[c.type];
    if (c.type != "LATENCY" && c.tracked_point != "n/a") points.insert(c.tracked_point);
  }
  const SamplingSummary s = sampling_summary(t);
  const double nominal = std::abs(s.median_hz - std::round(s.median_hz)) <= 1e-9 * s.median_hz ? std::round(s.median_hz) : s.median_hz;
  std::vector<std::pair<std::string, std::string>> head = {
      {"TaskName", json_quote(task_name)},
      {"SamplingFrequency", json_number(f > 0 ? f : nominal > 0 ? nominal : 1.0)},
  };
  if (f == 0.0 && t.size() > 1) {
    head.emplace_back("SamplingFrequencyEffective", json_number(static_cast<double>(t.size() - 1) / (t(t.size() - 1) - t(0))));
  }
  head.emplace_back("MotionChannelCount", json_number(static_cast<double>(columns.size())));
  for (const auto& [type, count] : counts) head.emplace_back(type + "ChannelCount", json_number(count));
  head.emplace_back("TrackedPointsCount", json_number(static_cast<double>(points.size())));
  head.emplace_back("MissingValues", json_quote("n/a"));
  head.insert(head.end(), json.begin(), json.end());
  out.files.emplace_back(stem + "_motion.tsv", std::move(motion));
  out.files.emplace_back(stem + "_channels.tsv", std::move(channels));
  out.files.emplace_back(stem + "_motion.json", json_object(head) + "\n");
}

std::string description_json(const std::string& name, bool derivative) {
  std::vector<std::pair<std::string, std::string>> members = {
      {"Name", json_quote(name)}, {"BIDSVersion", json_quote("1.9.0")}, {"DatasetType", json_quote(derivative ? "derivative" : "raw")}};
  const std::string generated = json_object({{"Name", json_quote("motionkit")},
                                             {"Version", json_quote(MOTIONKIT_VERSION)},
                                             {"Description", json_quote(derivative ? "motionkit denoise: smoothed positions and their derivatives"
                                                                                   : "motionkit export --bids: the raw samples")}},
                                            "    ");
  members.emplace_back("GeneratedBy", "[\n    " + generated + "\n  ]");
  if (derivative) {
    // BIDS URI of the raw dataset two folders up (DatasetLinks names it).
    members.emplace_back("DatasetLinks", json_object({{"raw", json_quote("../../")}}, "  "));
    members.emplace_back("SourceDatasets", "[\n    {\"URL\": \"bids:raw:\"}\n  ]");
  }
  return json_object(members) + "\n";
}

// BIDS motion's channel types for channels beside the positions (POS needs x/y/z components
// of a tracked point; LATENCY is the times).
constexpr std::string_view kChannelTypes[] = {"ACCEL", "ANGACCEL", "GYRO", "JNTANG", "MAGN", "MISC", "ORNT", "VEL"};

// The trial's channels with their own times, grouped by equal times (in order of first appearance).
std::vector<std::vector<size_t>> own_time_groups(const Trial& trial) {
  std::vector<std::vector<size_t>> groups;
  for (size_t c = 0; c < trial.channels.size(); ++c) {
    const Eigen::VectorXd& t = trial.channels[c].t;
    if (t.size() == 0) continue;
    auto it = std::find_if(groups.begin(), groups.end(), [&](const std::vector<size_t>& g) {
      const Eigen::VectorXd& other = trial.channels[g.front()].t;
      return other.size() == t.size() && other == t;
    });
    if (it == groups.end()) groups.push_back({c});
    else it->push_back(c);
  }
  return groups;
}

}  // namespace

BidsFiles bids_dataset(const std::vector<BidsTrialData>& trials, const BidsExportOptions& options) {
  options.validate();
  BidsFiles out;
  BidsFiles derived;
  // Subjects in order of first appearance.
  std::vector<std::string> subjects;
  for (const auto& d : trials) {
    if (std::find(subjects.begin(), subjects.end(), d.trial.subject) == subjects.end()) subjects.push_back(d.trial.subject);
  }
  const auto labels = bids_labels(subjects);
  std::map<std::string, std::string> label_of;
  for (size_t s = 0; s < subjects.size(); ++s) label_of[subjects[s]] = labels[s];

  std::map<std::string, int> runs;  // "sub/ses/task" → last run
  std::map<std::string, std::string> scans, derived_scans;  // scans.tsv path → its text
  bool any_smooth = false;
  for (const auto& d : trials) {
    const Trial& trial = d.trial;
    const std::string sub = label_of[trial.subject];
    const std::string session = meta_text(trial.metadata, "session");
    const std::string ses = session.empty() ? "" : bids_label(session);
    const std::string task_name = meta_text(trial.metadata, "task").empty() ? options.task : meta_text(trial.metadata, "task");
    const std::string task = bids_label(task_name);
    const int run = ++runs[sub + "/" + ses + "/" + task + "/" + (meta_text(trial.metadata, "tracksys").empty() ? options.tracksys : bids_label(meta_text(trial.metadata, "tracksys")))];
    std::string point = meta_text(trial.metadata, "tracked_point");
    if (point.empty()) point = meta_text(trial.metadata, "marker");
    if (point.empty()) point = options.tracked_point;
    point = tsv_field(point);
    const std::string folder = "sub-" + sub + "/" + (ses.empty() ? "" : "ses-" + ses + "/") + "motion/";
    const std::string tracksys_name = meta_text(trial.metadata, "tracksys");
    const std::string tracksys = tracksys_name.empty() ? options.tracksys : bids_label(tracksys_name);
    const std::string entities = "sub-" + sub + (ses.empty() ? "" : "_ses-" + ses) + "_task-" + task + "_tracksys-" + tracksys +
                                 "_run-" + std::to_string(run);
    // The recording of the g-th time base of the trial's own-time channels.
    const auto companion_entities = [&](size_t g) {
      return "sub-" + sub + (ses.empty() ? "" : "_ses-" + ses) + "_task-" + task + "_tracksys-" + tracksys + "analog" +
             (g ? std::to_string(g + 1) : "") + "_run-" + std::to_string(run);
    };

    const std::vector<std::pair<std::string, std::string>> original = {
        {"TrackingSystemName", json_quote(tracksys_name.empty() ? options.tracksys : tracksys_name)}};
    {
      JsonObject meta;
      for (const auto& [key, value] : trial.metadata) {
        if (const double* v = std::get_if<double>(&value)) meta.set(key, *v);
        else meta.set(key, std::get<std::string>(value));
      }
      const std::string scans_folder = "sub-" + sub + "/" + (ses.empty() ? "" : "ses-" + ses + "/");
      const std::string scans_file = scans_folder + "sub-" + sub + (ses.empty() ? "" : "_ses-" + ses) + "_scans.tsv";
      const std::string header = "filename\tmotionkit_subject\tmotionkit_trial\tmotionkit_metadata\n";
      const std::string names = "\t" + tsv_field(trial.subject) + "\t" + tsv_field(trial.id) + "\t" + meta.dump() + "\n";
      std::string& table = scans[scans_file];
      if (table.empty()) table = header;
      table += "motion/" + entities + "_motion.tsv" + names;
      for (size_t g = 0; g < own_time_groups(trial).size(); ++g) table += "motion/" + companion_entities(g) + "_motion.tsv" + names;
      if (d.smooth) {
        std::string& derived_table = derived_scans[scans_file];
        if (derived_table.empty()) derived_table = header;
        derived_table += "motion/" + entities + "_motion.tsv" + names;
      }
    }

    const char* axes[] = {"x", "y", "z"};
    std::vector<Column> data;
    std::set<std::string> used;
    for (Eigen::Index k = 0; k < trial.dims(); ++k) {
      data.push_back({point + "_" + axes[k], axes[k], "POS", point, trial.unit, trial.positions.data() + k * trial.positions.rows(), 1, ""});
      used.insert(data.back().name);
    }
    used.insert("latency");
    // A column for channel `ch`: its name made unique, its type if BIDS motion has it (else MISC).
    const auto channel_column = [&](const Channel& ch, const std::string& tracked_point) {
      std::string name = tsv_field(ch.name);
      while (used.count(name)) {
        out.warnings.push_back(trial.label() + ": channel '" + ch.name + "' is named like another column: written as 'channel_" + name + "'");
        name = "channel_" + name;
      }
      used.insert(name);
      std::string type = ch.type.empty() ? "MISC" : ch.type;
      if (std::find(std::begin(kChannelTypes), std::end(kChannelTypes), type) == std::end(kChannelTypes)) {
        out.warnings.push_back(trial.label() + ": channel '" + ch.name + "' of type '" + ch.type +
                               "' is written as MISC (BIDS motion channel types: ACCEL ANGACCEL GYRO JNTANG MAGN MISC ORNT VEL)");
        type = "MISC";
      }
      return Column{name, "n/a", type, tracked_point, ch.unit, ch.values.data(), 1, ""};
    };
    for (const auto& ch : trial.channels) {
      if (ch.t.size() == 0) data.push_back(channel_column(ch, point));
    }
    std::vector<double> flags;
    if (!trial.invalid.empty()) {
      flags.assign(trial.invalid.begin(), trial.invalid.end());
      std::string name = kInvalidChannel;
      while (used.count(name)) name = "channel_" + name;
      used.insert(name);
      data.push_back({name, "n/a", "MISC", point, "n/a", flags.data(), 1,
                      "motionkit's per-sample flags: 1 where the source marks the sample unreliable though it holds a position"});
    }
    write_recording(out, folder + entities, trial.t, data, original, task_name);
    // Channels with their own times: one recording per time base, by tracking system
    // <K>analog[2, 3, ...] of the same run, its own sampling (or LATENCY).
    const auto groups = own_time_groups(trial);
    for (size_t g = 0; g < groups.size(); ++g) {
      std::vector<Column> own;
      for (const size_t c : groups[g]) own.push_back(channel_column(trial.channels[c], "n/a"));
      write_recording(out, folder + companion_entities(g), trial.channels[groups[g].front()].t, own,
                      {{"TrackingSystemName", json_quote((tracksys_name.empty() ? options.tracksys : tracksys_name) + " analog")}}, task_name);
    }

    if (!trial.events.empty()) {
      std::string events = "onset\tduration\ttrial_type\n";
      for (const auto& e : trial.events) events += format_number(e.t) + "\t" + format_number(e.duration) + "\t" + tsv_field(e.label) + "\n";
      out.files.emplace_back(folder + entities + "_events.tsv", std::move(events));
    }

    if (d.smooth) {
      any_smooth = true;
      const Kinematics& k = *d.smooth;
      std::vector<Column> smooth;
      const char* types[] = {"POS", "VEL", "ACCEL"};
      const std::string units[] = {trial.unit, trial.unit + "/s", trial.unit + "/s^2"};
      const char* names[] = {"", "_vel", "_acc"};
      for (int order = 0; order < 3; ++order) {
        const Eigen::MatrixXd& m = k.value[static_cast<size_t>(order)];
        if (m.rows() != k.t.size()) continue;
        for (Eigen::Index c = 0; c < m.cols() && c < 3; ++c) {
          smooth.push_back({point + names[order] + "_" + axes[c], axes[c], types[order], point, units[order], m.data() + c * m.rows(), 1, ""});
        }
      }
      write_recording(derived, folder + entities, k.t, smooth, original, task_name);
    }
  }

  // participants.tsv: the label, the original name, and the metadata every trial of the subject shares.
  std::vector<std::string> keys;
  std::map<std::string, std::map<std::string, MetaValue>> shared;
  for (const auto& subject : subjects) {
    bool first = true;
    std::map<std::string, MetaValue> common;
    for (const auto& d : trials) {
      if (d.trial.subject != subject) continue;
      if (first) {
        common = d.trial.metadata;
        first = false;
        continue;
      }
      for (auto it = common.begin(); it != common.end();) {
        const auto other = d.trial.metadata.find(it->first);
        if (other == d.trial.metadata.end() || !(other->second == it->second)) it = common.erase(it);
        else ++it;
      }
    }
    for (const auto& entry : common) {
      if (entry.first == "participant_id" || entry.first == "motionkit_subject") continue;
      if (std::find(keys.begin(), keys.end(), entry.first) == keys.end()) keys.push_back(entry.first);
    }
    shared[subject] = std::move(common);
  }
  std::sort(keys.begin(), keys.end());
  std::string participants = "participant_id\tmotionkit_subject";
  for (const auto& key : keys) participants += "\t" + tsv_field(key);
  participants += "\n";
  for (const auto& subject : subjects) {
    participants += "sub-" + label_of[subject] + "\t" + tsv_field(subject);
    for (const auto& key : keys) {
      const auto it = shared[subject].find(key);
      participants += "\t" + (it == shared[subject].end() ? std::string("n/a") : tsv_field(to_string(it->second)));
    }
    participants += "\n";
  }
  std::vector<std::pair<std::string, std::string>> columns = {
      {"participant_id", json_object({{"Description", json_quote("BIDS label: the motionkit subject's letters and digits (made unique)")}}, "  ")},
      {"motionkit_subject", json_object({{"Description", json_quote("the subject's name in motionkit")}}, "  ")}};
  for (const auto& key : keys) {
    columns.emplace_back(key, json_object({{"Description", json_quote("trial metadata '" + key + "', shared by all the subject's trials")}}, "  "));
  }

  std::vector<std::pair<std::string, std::string>> head = {
      {"dataset_description.json", description_json(options.name, false)},
      {"README", "Motion recordings exported by motionkit (motionkit export --bids).\n\n"
                 "Each sub-*/motion/*_tracksys-<K>_run-<R>_motion.tsv holds one motionkit trial: its positions (POS\n"
                 "channels), the signals recorded beside them at its samples (their BIDS type, else MISC), the column\n"
                 "motionkit_invalid (1 = a sample the source marks unreliable) when the trial has such flags and, when\n"
                 "the times are not i / SamplingFrequency, a LATENCY channel with the times in seconds. Signals at\n"
                 "their own times (C3D analog channels) are in the recording of tracking system <K>analog of the same\n"
                 "run. Each subject's scans.tsv keeps motionkit's subject, trial name and metadata for every recording\n"
                 "(motionkit_subject, motionkit_trial, motionkit_metadata; scans.json describes them).\n"},
      {"participants.tsv", participants},
      {"participants.json", json_object(columns) + "\n"},
  };
  head.emplace_back("scans.json", json_object({
      {"filename", json_object({{"Description", json_quote("the recording, relative to the subject's (or session's) folder")}}, "  ")},
      {"motionkit_subject", json_object({{"Description", json_quote("the trial's subject in motionkit")}}, "  ")},
      {"motionkit_trial", json_object({{"Description", json_quote("the trial's id in motionkit")}}, "  ")},
      {"motionkit_metadata", json_object({{"Description", json_quote("the trial's metadata in motionkit, as a JSON object")}}, "  ")}}) + "\n");
  out.files.insert(out.files.begin(), head.begin(), head.end());
  for (auto& [file, text] : scans) out.files.emplace_back(file, std::move(text));
  if (any_smooth) {
    out.files.emplace_back("derivatives/motionkit/dataset_description.json", description_json(options.name + " (smoothed)", true));
    out.files.emplace_back("derivatives/motionkit/README",
                           "Smoothed recordings of the dataset two folders up, by motionkit denoise (motionkit export --bids).\n\n"
                           "Each *_motion.tsv holds the smoothed position (POS), velocity (VEL) and acceleration (ACCEL) of the\n"
                           "raw dataset's recording of the same name, n/a where the smoother had no data support.\n");
    std::string scans_json;
    for (const auto& f : out.files) {
      if (f.first == "scans.json") scans_json = f.second;
    }
    out.files.emplace_back("derivatives/motionkit/scans.json", std::move(scans_json));
    for (auto& f : derived.files) out.files.emplace_back("derivatives/motionkit/" + f.first, std::move(f.second));
    for (auto& [file, text] : derived_scans) out.files.emplace_back("derivatives/motionkit/" + file, std::move(text));
  }
  return out;
}

}  // namespace motionkit
