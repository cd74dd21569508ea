#include "fuzz_support.hpp"

#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <system_error>
#include <typeinfo>
#include <vector>

namespace motionkit::fuzz {
namespace {

std::filesystem::path make_directory() {
  std::vector<std::filesystem::path> bases;
  if (const char* own = std::getenv("MOTIONKIT_FUZZ_TMP"); own && *own) bases.emplace_back(own);
  bases.emplace_back("/dev/shm");
  std::error_code ec;
  bases.push_back(std::filesystem::temp_directory_path(ec));
  for (const auto& base : bases) {
    std::string pattern = (base / "motionkit-fuzz.XXXXXX").string();
    if (mkdtemp(pattern.data())) return pattern;
  }
  std::fprintf(stderr, "motionkit fuzz: cannot create a temporary directory\n");
  std::abort();
}

struct Directory {
  std::filesystem::path path = make_directory();
  ~Directory() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const std::string& name) {
  static const Directory directory;
  const std::filesystem::path path = directory.path / name;
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
  out.close();
  if (!out) finding("support", "cannot write " + path.string());
  return path;
}

std::uint64_t input_hash(const std::uint8_t* data, std::size_t size) {
  std::uint64_t h = 14695981039346656037ull;
  for (std::size_t i = 0; i < size; ++i) {
    h ^= data[i];
    h *= 1099511628211ull;
  }
  return h;
}

void note(const std::string& what) {
  static const bool verbose = std::getenv("MOTIONKIT_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "%s\n", what.c_str());
}

void finding(const char* target, const std::string& message) {
  std::fprintf(stderr, "motionkit fuzz %s: %s\n", target, message.c_str());
  std::fflush(stderr);
  std::abort();
}

void check_result(const char* target, const ReadResult& result) {
  for (const Trial& trial : result.trials) {
    try {
      trial.validate();
    } catch (const Error& e) {
      finding(target, std::string("the reader returned a trial that breaks the data model: ") + e.what());
    }
  }
  for (const TrialFailure& failure : result.failures) {
    if (failure.message.empty()) finding(target, "a trial failure without a message");
  }
  note("read " + std::to_string(result.trials.size()) + " trials, " + std::to_string(result.failures.size()) +
       " failures");
}

}  // namespace motionkit::fuzz
