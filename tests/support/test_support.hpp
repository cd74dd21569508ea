#pragma once
// Shared helpers for the tests: a temporary directory per test, the shared real datasets
// (tests skip with a message when they are absent), and running the motionkit binary.

#include <gtest/gtest.h>

#include <sys/types.h>

#include <filesystem>
#include <string>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/trial.hpp"

namespace motionkit::test {

// A fresh directory removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  // Writes `content` to a file in the directory and returns its path.
  std::filesystem::path write(const std::string& name, const std::string& content) const;

 private:
  std::filesystem::path path_;
};

// ../shared/datasets/<relative>, or an empty path when it does not exist.
std::filesystem::path shared_dataset(const std::string& relative);

// Skips the current test with a message naming the missing dataset.
#define MOTIONKIT_REQUIRE_DATASET(var, relative)                                              \
  const std::filesystem::path var = ::motionkit::test::shared_dataset(relative);              \
  if (var.empty()) GTEST_SKIP() << "shared dataset not found: ../shared/datasets/" << relative

struct CommandResult {
  int exit_code = -1;
  std::string out;
  std::string err;
};

// Runs `motionkit <arguments>` (arguments are passed to /bin/sh as written) in `cwd`, with
// `environment` ("NAME=value ...", as /bin/sh reads it) set for the command.
CommandResult run_motionkit(const std::string& arguments, const std::filesystem::path& cwd,
                            const std::string& environment = "");

// Starts motionkit with `args` (split at spaces) in `cwd`, its stdout and stderr going to
// cwd/interrupted.out and cwd/interrupted.err, without waiting; returns its pid.
pid_t spawn_motionkit(const std::string& args, const std::filesystem::path& cwd);

// A trial with only its subject and id set (to address a trial in a results file).
Trial trial_named(const std::string& subject, const std::string& id);

// The smoothed trajectory segment and fit use by default (movement_smoothing(), pipeline.hpp).
Kinematics movement_kinematics(const Trial& trial);

// The last non-empty line of `text`.
std::string last_line(const std::string& text);

}  // namespace motionkit::test
