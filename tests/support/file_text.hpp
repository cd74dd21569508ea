#pragma once
// The whole contents of a file the tests wrote or a command produced ("" when unreadable).

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace motionkit::test {

inline std::string file_text(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace motionkit::test
