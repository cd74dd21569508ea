#pragma once
// A minimal JSON object writer for the `config` attribute of results files: insertion-ordered
// keys, values that are strings, numbers, booleans, string lists or nested objects.

#include <string>
#include <utility>
#include <vector>

namespace motionkit {

class JsonObject {
 public:
  JsonObject& set(const std::string& key, const std::string& value);
  JsonObject& set(const std::string& key, const char* value);
  JsonObject& set(const std::string& key, double value);
  JsonObject& set(const std::string& key, bool value);
  JsonObject& set(const std::string& key, const std::vector<std::string>& values);
  JsonObject& set(const std::string& key, const JsonObject& object);
  // `json`: the JSON text of the value, as members() gives it (not checked).
  JsonObject& set_json(const std::string& key, std::string json) { return set_raw(key, std::move(json)); }
  // The members in order: key, JSON text of the value.
  const std::vector<std::pair<std::string, std::string>>& members() const { return members_; }
  // The object as compact JSON text.
  std::string dump() const;
  bool empty() const { return members_.empty(); }

 private:
  JsonObject& set_raw(const std::string& key, std::string json);
  std::vector<std::pair<std::string, std::string>> members_;  // key, JSON text of the value
};

// `text` as a JSON string literal, quotes included.
std::string json_quote(const std::string& text);

}  // namespace motionkit
