#include "console.hpp"

#include <cstdio>
#include <iostream>
#include <streambuf>

namespace motionkit::cli {

namespace {

// Forwards to `out` byte by byte (unbuffered, so output through the filter and through `out`
// directly stays in order), escaping the control characters of console.hpp.
class EscapingBuffer : public std::streambuf {
 public:
  explicit EscapingBuffer(std::streambuf* out) : out_(out) {}

 protected:
  int overflow(int c) override {
    if (c == traits_type::eof()) return sync() == 0 ? traits_type::not_eof(c) : traits_type::eof();
    put(static_cast<unsigned char>(c));
    return c;
  }
  std::streamsize xsputn(const char* s, std::streamsize n) override {
    for (std::streamsize i = 0; i < n; ++i) put(static_cast<unsigned char>(s[i]));
    return n;
  }
  int sync() override {
    if (lead_) out_->sputc(static_cast<char>(0xC2));
    lead_ = false;
    return out_->pubsync();
  }

 private:
  void escape(const char* format, unsigned value) {
    char text[8];
    const int n = std::snprintf(text, sizeof text, format, value);
    out_->sputn(text, n);
  }
  void put(unsigned char c) {
    if (lead_) {  // 0xC2 0x80–0x9F: a C1 control in UTF-8
      lead_ = false;
      if (c >= 0x80 && c <= 0x9F) return escape("\\u%04x", c);
      out_->sputc(static_cast<char>(0xC2));
    }
    if (c == 0xC2) {
      lead_ = true;
    } else if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7F) {
      escape("\\x%02x", c);
    } else {
      out_->sputc(static_cast<char>(c));
    }
  }
  std::streambuf* out_;
  bool lead_ = false;  // a 0xC2 held back until the next byte tells what it starts
};

std::streambuf* original_stderr = nullptr;

}  // namespace

void install_console_filter() {
  if (original_stderr) return;
  // Never destroyed: the streams are flushed at exit (std::ios_base::Init's destructor) after
  // every static of this program is gone, and must still find their buffers.
  auto* out = new EscapingBuffer(std::cout.rdbuf());
  auto* err = new EscapingBuffer(std::cerr.rdbuf());
  original_stderr = std::cerr.rdbuf(err);
  std::cout.rdbuf(out);
}

std::ostream& raw_stderr() {
  static std::ostream raw(original_stderr ? original_stderr : std::cerr.rdbuf());
  return raw;
}

}  // namespace motionkit::cli
