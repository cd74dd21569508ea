#include "motionkit/core/json.hpp"

#include <cmath>
#include <cstdio>

#include "motionkit/core/error.hpp"

namespace motionkit {

std::string json_quote(const std::string& text) {
  std::string out = "\"";
  for (unsigned char c : text) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof buf, "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

JsonObject& JsonObject::set_raw(const std::string& key, std::string json) {
  for (auto& member : members_) {
    if (member.first == key) {
      member.second = std::move(json);
      return *this;
    }
  }
  members_.emplace_back(key, std::move(json));
  return *this;
}

JsonObject& JsonObject::set(const std::string& key, const std::string& value) {
  return set_raw(key, json_quote(value));
}
JsonObject& JsonObject::set(const std::string& key, const char* value) {
  return set_raw(key, json_quote(value));
}
JsonObject& JsonObject::set(const std::string& key, double value) {
  return set_raw(key, std::isfinite(value) ? format_number(value) : "null");
}
JsonObject& JsonObject::set(const std::string& key, bool value) {
  return set_raw(key, value ? "true" : "false");
}
JsonObject& JsonObject::set(const std::string& key, const std::vector<std::string>& values) {
  std::string json = "[";
  for (size_t i = 0; i < values.size(); ++i) json += (i ? "," : "") + json_quote(values[i]);
  return set_raw(key, json + "]");
}
JsonObject& JsonObject::set(const std::string& key, const JsonObject& object) {
  return set_raw(key, object.dump());
}

std::string JsonObject::dump() const {
  std::string out = "{";
  for (size_t i = 0; i < members_.size(); ++i) {
    out += (i ? "," : "") + json_quote(members_[i].first) + ":" + members_[i].second;
  }
  return out + "}";
}

}  // namespace motionkit
