#include "motionkit/io/names.hpp"

#include <cstdio>

#include "motionkit/core/error.hpp"

namespace motionkit {

std::string escape_link_name(const std::string& name) {
  if (name.empty()) return "%";
  if (name == ".") return "%2E";
  std::string out;
  out.reserve(name.size());
  for (unsigned char c : name) {
    if (c == '%' || c == '/' || c < 0x20 || c == 0x7F) {
      char buf[4];
      std::snprintf(buf, sizeof buf, "%%%02X", c);
      out += buf;
    } else {
      out += static_cast<char>(c);
    }
  }
  return out;
}

std::string unescape_link_name(const std::string& link) {
  if (link == "%") return "";
  std::string out;
  for (size_t i = 0; i < link.size(); ++i) {
    if (link[i] != '%') {
      out += link[i];
      continue;
    }
    auto hex = [&](size_t j) -> int {
      if (j >= link.size()) return -1;
      char c = link[j];
      if (c >= '0' && c <= '9') return c - '0';
      if (c >= 'A' && c <= 'F') return c - 'A' + 10;
      if (c >= 'a' && c <= 'f') return c - 'a' + 10;
      return -1;
    };
    int hi = hex(i + 1), lo = hex(i + 2);
    if (hi < 0 || lo < 0) throw InputError("link name '" + link + "': malformed escape at position " + std::to_string(i));
    out += static_cast<char>(hi * 16 + lo);
    i += 2;
  }
  return out;
}

}  // namespace motionkit
