#include "support/test_support.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "motionkit/pipeline.hpp"
#include "motionkit/smoothing/smoother.hpp"

namespace motionkit::test {

TempDir::TempDir() {
  static std::atomic<int> counter{0};
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  std::string name = info ? std::string(info->test_suite_name()) + "." + info->name() : "motionkit";
  for (char& c : name) {
    if (c == '/') c = '_';
  }
  path_ = std::filesystem::temp_directory_path() /
          ("motionkit-test-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" + name);
  std::filesystem::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

std::filesystem::path TempDir::write(const std::string& name, const std::string& content) const {
  const auto p = path_ / name;
  std::ofstream out(p, std::ios::binary);
  out << content;
  return p;
}

std::filesystem::path shared_dataset(const std::string& relative) {
  const std::filesystem::path p = std::filesystem::path(MOTIONKIT_SHARED_DATASETS) / relative;
  std::error_code ec;
  return std::filesystem::exists(p, ec) ? p : std::filesystem::path();
}

static std::string slurp(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

pid_t spawn_motionkit(const std::string& args, const std::filesystem::path& cwd) {
  std::vector<std::string> words = {MOTIONKIT_BINARY};
  std::istringstream in(args);
  for (std::string w; in >> w;) words.push_back(w);
  const pid_t pid = fork();
  if (pid == 0) {
    if (chdir(cwd.c_str()) != 0) _exit(126);
    std::freopen("interrupted.err", "w", stderr);
    std::freopen("interrupted.out", "w", stdout);
    std::vector<char*> argv;
    for (auto& w : words) argv.push_back(w.data());
    argv.push_back(nullptr);
    execv(argv[0], argv.data());
    _exit(127);
  }
  return pid;
}

CommandResult run_motionkit(const std::string& arguments, const std::filesystem::path& cwd,
                            const std::string& environment) {
  const auto out = cwd / ".stdout";
  const auto err = cwd / ".stderr";
  const std::string command = "cd '" + cwd.string() + "' && " + (environment.empty() ? "" : "env " + environment + " ") +
                              "'" + MOTIONKIT_BINARY + "' " + arguments + " </dev/null >'" + out.string() + "' 2>'" +
                              err.string() + "'";
  const int status = std::system(command.c_str());
  CommandResult result;
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  result.out = slurp(out);
  result.err = slurp(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return result;
}

Trial trial_named(const std::string& subject, const std::string& id) {
  Trial t;
  t.subject = subject;
  t.id = id;
  return t;
}

Kinematics movement_kinematics(const Trial& trial) {
  return smooth(trial, movement_smoothing()).kinematics;
}

std::string last_line(const std::string& text) {
  size_t end = text.find_last_not_of("\n");
  if (end == std::string::npos) return "";
  size_t start = text.rfind('\n', end);
  return text.substr(start == std::string::npos ? 0 : start + 1, end - (start == std::string::npos ? 0 : start + 1) + 1);
}

}  // namespace motionkit::test
