#include "summary.hpp"

#include "motionkit/core/error.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>

namespace motionkit::cli {

namespace {
constexpr double kMissing = std::numeric_limits<double>::quiet_NaN();
}  // namespace

RowSet::Column& RowSet::column(const std::string& key) {
  const auto [it, inserted] = index_.try_emplace(key, columns_.size());
  if (inserted) {
    order_.push_back(key);
    columns_.emplace_back();
    columns_.back().numbers.assign(rows_, kMissing);
  }
  return columns_[it->second];
}

void RowSet::make_text(Column& c) {
  if (c.text) return;
  c.text = true;
  c.strings.clear();
  for (double v : c.numbers) c.strings.push_back(std::isnan(v) ? std::string() : format_number(v));
  c.numbers.clear();
}

void RowSet::add(const Row& row, const std::vector<std::string>& order) {
  for (const auto& key : order) column(key);
  for (const auto& [key, value] : row) column(key);
  for (size_t c = 0; c < columns_.size(); ++c) {
    Column& col = columns_[c];
    const auto it = row.find(order_[c]);
    if (it != row.end() && std::holds_alternative<std::string>(it->second)) make_text(col);
    if (col.text) {
      if (it == row.end()) col.strings.emplace_back();
      else if (const auto* s = std::get_if<std::string>(&it->second)) col.strings.push_back(*s);
      else col.strings.push_back(format_number(std::get<double>(it->second)));
    } else {
      col.numbers.push_back(it == row.end() ? kMissing : std::get<double>(it->second));
    }
  }
  ++rows_;
}

void RowSet::take(Row& row, std::vector<std::string>& order, const Table& table, size_t i, const std::string& prefix) {
  for (size_t c = 0; c < table.names.size(); ++c) {
    const std::string key = prefix + table.names[c];
    std::visit(
        [&](const auto& values) {
          using V = std::decay_t<decltype(values)>;
          if constexpr (std::is_same_v<V, std::vector<std::string>>) row[key] = values[i];
          else row[key] = static_cast<double>(values[i]);
        },
        table.columns[c]);
    order.push_back(key);
  }
}

Table RowSet::table(const std::vector<std::string>& required, const std::vector<std::string>& text_columns) const {
  std::vector<std::string> order = required;
  for (const auto& key : order_) {
    if (std::find(order.begin(), order.end(), key) == order.end()) order.push_back(key);
  }
  Table t;
  for (const auto& key : order) {
    const bool wanted_text = std::find(text_columns.begin(), text_columns.end(), key) != text_columns.end();
    const auto it = index_.find(key);
    if (it == index_.end()) {
      if (wanted_text) t.add(key, std::vector<std::string>(rows_));
      else t.add(key, std::vector<double>(rows_, kMissing));
      continue;
    }
    Column c = columns_[it->second];
    if (wanted_text) make_text(c);
    if (c.text) t.add(key, std::move(c.strings));
    else t.add(key, std::move(c.numbers));
  }
  return t;
}

namespace {

void put_varint(std::vector<std::uint8_t>& out, std::uint64_t v) {
  while (v >= 0x80) {
    out.push_back(static_cast<std::uint8_t>(v | 0x80));
    v >>= 7;
  }
  out.push_back(static_cast<std::uint8_t>(v));
}

constexpr std::uint8_t kRowLogMagic[] = {'M', 'K', 'R', 'L', 1};

// Reads what RowLog wrote; every read checks the bytes left.
class RowLogReader {
 public:
  RowLogReader(const std::vector<std::uint8_t>& bytes, const std::string& where) : bytes_(bytes), where_(where) {}
  bool done() const { return pos_ == bytes_.size(); }
  std::uint8_t byte() {
    need(1);
    return bytes_[pos_++];
  }
  std::uint64_t varint() {
    std::uint64_t v = 0;
    for (int shift = 0; shift < 64; shift += 7) {
      const std::uint8_t b = byte();
      v |= static_cast<std::uint64_t>(b & 0x7f) << shift;
      if (!(b & 0x80)) return v;
    }
    fail("a count longer than 64 bits");
  }
  std::string text() {
    const std::uint64_t n = varint();
    need(n);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), static_cast<size_t>(n));
    pos_ += static_cast<size_t>(n);
    return s;
  }
  double number() {
    need(8);
    std::uint64_t bits = 0;
    for (int i = 0; i < 8; ++i) bits |= static_cast<std::uint64_t>(bytes_[pos_ + static_cast<size_t>(i)]) << (8 * i);
    pos_ += 8;
    double v;
    std::memcpy(&v, &bits, sizeof v);
    return v;
  }
  const std::string& key() {
    const std::uint64_t id = varint();
    if (id == keys_.size()) keys_.push_back(text());
    else if (id > keys_.size()) fail("key " + std::to_string(id) + " before it was named");
    return keys_[static_cast<size_t>(id)];
  }
  [[noreturn]] void fail(const std::string& rule) const {
    throw InputError(where_ + ": not a motionkit row log at byte " + std::to_string(pos_) + ": " + rule);
  }

 private:
  void need(std::uint64_t n) const {
    if (n > bytes_.size() - pos_) fail("ends inside a record");
  }
  const std::vector<std::uint8_t>& bytes_;
  const std::string& where_;
  size_t pos_ = 0;
  std::vector<std::string> keys_;
};

}  // namespace

RowLog::RowLog() : bytes_(std::begin(kRowLogMagic), std::end(kRowLogMagic)) {}

void RowLog::key(const std::string& name) {
  const auto [it, inserted] = keys_.try_emplace(name, keys_.size());
  put_varint(bytes_, it->second);
  if (inserted) {
    put_varint(bytes_, name.size());
    bytes_.insert(bytes_.end(), name.begin(), name.end());
  }
}

void RowLog::add(SummaryTable table, std::uint64_t sequence, const RowSet::Row& row, const std::vector<std::string>& order) {
  bytes_.push_back(static_cast<std::uint8_t>(table));
  put_varint(bytes_, sequence);
  put_varint(bytes_, order.size());
  for (const auto& name : order) key(name);
  put_varint(bytes_, row.size());
  for (const auto& [name, value] : row) {
    key(name);
    if (const auto* v = std::get_if<double>(&value)) {
      bytes_.push_back(0);
      std::uint64_t bits;
      std::memcpy(&bits, v, sizeof bits);
      for (int i = 0; i < 8; ++i) bytes_.push_back(static_cast<std::uint8_t>(bits >> (8 * i)));
    } else {
      const std::string& text = std::get<std::string>(value);
      bytes_.push_back(1);
      put_varint(bytes_, text.size());
      bytes_.insert(bytes_.end(), text.begin(), text.end());
    }
  }
}

std::vector<RowLog::Record> RowLog::parse(const std::vector<std::uint8_t>& bytes, const std::string& where) {
  RowLogReader in(bytes, where);
  for (const std::uint8_t m : kRowLogMagic) {
    if (in.done() || in.byte() != m) in.fail("no 'MKRL' version 1 header");
  }
  std::vector<Record> records;
  while (!in.done()) {
    Record r;
    const std::uint8_t table = in.byte();
    if (table > static_cast<std::uint8_t>(SummaryTable::fitts)) in.fail("table " + std::to_string(table) + " is none of 0-3");
    r.table = static_cast<SummaryTable>(table);
    r.sequence = in.varint();
    const std::uint64_t keys = in.varint();
    for (std::uint64_t k = 0; k < keys; ++k) r.order.push_back(in.key());
    const std::uint64_t cells = in.varint();
    for (std::uint64_t c = 0; c < cells; ++c) {
      const std::string name = in.key();
      const std::uint8_t kind = in.byte();
      if (kind == 0) r.row[name] = in.number();
      else if (kind == 1) r.row[name] = in.text();
      else in.fail("cell kind " + std::to_string(kind) + " is neither 0 (number) nor 1 (text)");
    }
    records.push_back(std::move(r));
  }
  return records;
}

}  // namespace motionkit::cli
