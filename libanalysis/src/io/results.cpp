#include "motionkit/io/results.hpp"

#include <chrono>
#include <cstring>
#include <ctime>
#include <fstream>

namespace motionkit {

std::string duplicate_trial_message(const Trial& trial) {
  return (trial.source_file.empty() ? std::string() : trial.source_file + ": ") + "trial '" + trial.id +
         "' of subject '" + trial.subject + "' was already read from another input; trial ids must be unique per " +
         "subject (see --subject)";
}

bool is_hdf5_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return false;
  static const char signature[8] = {'\x89', 'H', 'D', 'F', '\r', '\n', '\x1a', '\n'};
  for (std::streamoff offset = 0; offset <= 8192; offset = offset ? offset * 2 : 512) {
    char buf[8];
    in.seekg(offset);
    if (!in.read(buf, 8)) return false;
    if (std::memcmp(buf, signature, 8) == 0) return true;
  }
  return false;
}

size_t results_trial_count(const std::filesystem::path& path) { return ResultsReader(path).trial_count(); }

ReadResult read_results(const std::filesystem::path& path, const ReadOptions& options) {
  return ResultsReader(path).trials(options);
}

ReadResult read_results(const std::filesystem::path& path, const ReadOptions& options, size_t first, size_t count) {
  return ResultsReader(path).trials(options, first, count);
}

std::optional<Table> read_trial_table(const std::filesystem::path& path, const Trial& trial,
                                      const std::string& relative) {
  return ResultsReader(path).trial_table(trial, relative);
}

std::optional<std::vector<std::uint8_t>> read_trial_flags(const std::filesystem::path& path, const Trial& trial,
                                                           const std::string& relative) {
  return ResultsReader(path).trial_flags(trial, relative);
}

std::optional<Table> read_table(const std::filesystem::path& file, const std::string& path) {
  return ResultsReader(file).table(path);
}

std::optional<Table> read_subject_table(const std::filesystem::path& path, const std::string& subject,
                                        const std::string& relative) {
  return ResultsReader(path).subject_table(subject, relative);
}

std::optional<Kinematics> read_trial_kinematics(const std::filesystem::path& path, const Trial& trial,
                                                const std::string& group) {
  return ResultsReader(path).trial_kinematics(trial, group);
}

bool results_have_stage(const std::filesystem::path& path, const std::string& stage) {
  return ResultsReader(path, ResultsReader::Cache::small).has_stage(stage);
}

ResultsContents inspect_results(const std::filesystem::path& path) { return ResultsReader(path).contents(); }

std::string results_command_line(const std::filesystem::path& path) { return ResultsReader(path).command_line(); }

std::string utc_timestamp() {
  std::time_t now = std::chrono::system_clock::to_time_t(std::chrono::system_clock::now());
  std::tm tm{};
  gmtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &tm);
  return buf;
}

}  // namespace motionkit
