#pragma once
// What every harness shares: the input written to a file (the readers take paths), the
// options picked from the input's bytes, and the rule that motionkit::Error is the only
// acceptable failure.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <string>
#include <string_view>
#include <typeinfo>

#include "motionkit/core/error.hpp"
#include "motionkit/io/read_options.hpp"

namespace motionkit::fuzz {

// Writes `data` to the file `name` (e.g. "input.csv") in this process's private directory and
// returns its path; every call overwrites it. The directory is made once under
// $MOTIONKIT_FUZZ_TMP, else /dev/shm, else the system's temporary directory, and removed at
// a normal exit (a crash leaves it: scripts/fuzz gives each run a directory of its own).
std::filesystem::path write_input(const std::uint8_t* data, std::size_t size, const std::string& name);

// A number fixed by the input's bytes (FNV-1a of them), for choosing options: the same input
// always reads with the same options, and a file in a corpus is the file the reader saw.
std::uint64_t input_hash(const std::uint8_t* data, std::size_t size);

// Picks `choices[h % n]` and divides h by n, so successive picks use other digits of the hash.
template <class T, std::size_t N>
const T& pick(std::uint64_t& h, const T (&choices)[N]) {
  const T& chosen = choices[h % N];
  h /= N;
  return chosen;
}

// With MOTIONKIT_FUZZ_VERBOSE set (replaying a finding): prints "<what>" to stderr.
void note(const std::string& what);

// A finding: prints "motionkit fuzz <target>: <message>" to stderr and aborts, which libFuzzer
// and the replay driver report as a crash.
[[noreturn]] void finding(const char* target, const std::string& message);

// The reader's contract on what it returns: every trial passes Trial::validate() (it
// throws InputError otherwise) and every failure has a message. A broken rule is a finding.
void check_result(const char* target, const ReadResult& result);

// Runs `body`; motionkit::Error is the expected outcome for bad input, any other exception
// escaping is a finding (std::bad_alloc included: inputs are at most a few kB, so a reader
// that asks for gigabytes has trusted a size field).
template <class Body>
void expect_errors_only(const char* target, Body&& body) {
  try {
    body();
  } catch (const motionkit::Error& e) {
    note(std::string("motionkit::Error: ") + e.what());
  } catch (const std::exception& e) {
    finding(target, std::string("exception other than motionkit::Error escaped: ") + typeid(e).name() + ": " +
                        e.what());
  } catch (...) {
    finding(target, "a non-std::exception escaped");
  }
}

}  // namespace motionkit::fuzz
