#include "motionkit/io/results.hpp"

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <limits>
#include <map>
#include <optional>

#include "compound_table.hpp"
#include "hdf5_handle.hpp"
#include "hdf5_untrusted.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/metadata.hpp"
#include "motionkit/io/names.hpp"
#include "results_file.hpp"
#include "text.hpp"

namespace motionkit {

using detail::check;
using detail::Hdf5Handle;
using detail::QuietHdf5;

namespace detail {

Hdf5Handle open_results_file(const std::filesystem::path& path, hid_t access, bool written_here) {
  // An input file is checked (hdf5_untrusted.hpp) before HDF5 reads any data of it: its global
  // heaps before it is opened, the root's attributes before `format` is read, the rest after.
  const bool checked = written_here || passed_before(path);
  const GlobalHeapObjects heaps = checked ? GlobalHeapObjects() : check_heaps(path);
  hid_t file = H5Fopen(path.string().c_str(), H5F_ACC_RDONLY, access);
  if (file < 0) throw InputError(path.string() + ": not a readable HDF5 file");
  Hdf5Handle handle(file, H5Fclose);
  try {
    if (!checked) {
      std::error_code ec;
      const std::uintmax_t size = std::filesystem::file_size(path, ec);
      check_root_attributes(file, path.string(), ec ? 0 : size, heaps);
    }
    if (read_string_attribute(file, "format").rfind("motionkit", 0) != 0) {
      throw InputError(path.string() + ": HDF5 file without format = \"motionkit\"; not a motionkit results file");
    }
    if (!checked) check_untrusted_file(file, path, heaps);
  } catch (const DamagedHdf5&) {
    handle.release();  // closing it may crash HDF5 1.10.8 (DamagedHdf5)
    throw;
  }
  return handle;
}

std::vector<std::pair<std::string, std::string>> trial_links(hid_t file, const std::string& label) {
  std::vector<std::pair<std::string, std::string>> out;
  const std::string prefix = label.empty() ? std::string() : printable(label) + ": ";
  if (H5Lexists(file, "subjects", H5P_DEFAULT) <= 0) return out;
  Hdf5Handle subjects(H5Gopen2(file, "subjects", H5P_DEFAULT), H5Gclose);
  if (!subjects.valid()) throw InputError(prefix + "/subjects: not a group; the layout needs a group here");
  for (const auto& subject_link : child_links(subjects.get())) {
    const std::string where = prefix + "/subjects/" + printable(subject_link);
    Hdf5Handle subject(H5Gopen2(subjects.get(), subject_link.c_str(), H5P_DEFAULT), H5Gclose);
    if (!subject.valid()) throw InputError(where + ": not a group; the layout needs a group here");
    if (H5Lexists(subject.get(), "trials", H5P_DEFAULT) <= 0) continue;
    Hdf5Handle trial_groups(H5Gopen2(subject.get(), "trials", H5P_DEFAULT), H5Gclose);
    if (!trial_groups.valid()) throw InputError(where + "/trials: not a group; the layout needs a group here");
    for (const auto& trial_link : child_links(trial_groups.get())) out.emplace_back(subject_link, trial_link);
  }
  return out;
}

Hdf5Handle open_trial_group(hid_t file, const std::string& subject, const std::string& id) {
  const std::string path = "/subjects/" + escape_link_name(subject) + "/trials/" + escape_link_name(id);
  if (H5Lexists(file, "subjects", H5P_DEFAULT) <= 0) return Hdf5Handle();
  Hdf5Handle group(H5Gopen2(file, path.c_str(), H5P_DEFAULT), H5Gclose);
  return group;
}

}  // namespace detail

struct ResultsReader::Impl {
  std::string label;
  Hdf5Handle file;
  bool collect = false;  // Cache::small: HDF5's free lists are collected once the file is closed

  ~Impl() {
    const QuietHdf5 quiet;
    file.reset();
    if (collect) H5garbage_collect();
  }

  // Runs `step` with HDF5 quiet; an IoError names this file.
  template <class Step>
  auto named(Step&& step) const -> decltype(step()) {
    const QuietHdf5 quiet;
    try {
      return step();
    } catch (const IoError& e) {
      throw IoError(label + ": " + e.what());
    }
  }
};

ResultsReader detail::ResultsReaderAccess::of_open_file(hid_t file, const std::string& label) {
  const QuietHdf5 quiet;
  auto impl = std::make_unique<ResultsReader::Impl>();
  impl->label = label;
  check(H5Iinc_ref(file), "reference " + label, 0);
  impl->file = Hdf5Handle(file, H5Fclose);
  return ResultsReader(std::move(impl));
}

ResultsReader::ResultsReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

ResultsReader::ResultsReader(const std::filesystem::path& path, Cache cache, Origin origin)
    : impl_(std::make_unique<Impl>()) {
  const QuietHdf5 quiet;
  impl_->label = path.string();
  const bool written_here = origin == Origin::written_by_this_process;
  if (cache == Cache::standard) {
    impl_->file = detail::open_results_file(path, H5P_DEFAULT, written_here);
    return;
  }
  impl_->collect = true;
  Hdf5Handle access(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
  H5AC_cache_config_t config;
  config.version = H5AC__CURR_CACHE_CONFIG_VERSION;
  H5Pget_mdc_config(access.get(), &config);
  config.set_initial_size = 1;
  config.initial_size = config.min_size = 1 << 19;
  config.max_size = 1 << 20;
  H5Pset_mdc_config(access.get(), &config);
  impl_->file = detail::open_results_file(path, access.get(), written_here);
}

ResultsReader::~ResultsReader() = default;
ResultsReader::ResultsReader(ResultsReader&&) noexcept = default;
ResultsReader& ResultsReader::operator=(ResultsReader&&) noexcept = default;

const std::string& ResultsReader::label() const { return impl_->label; }

size_t ResultsReader::trial_count() const {
  return impl_->named([&] { return detail::trial_links(impl_->file.get(), impl_->label).size(); });
}

ReadResult ResultsReader::trials(const ReadOptions& options, size_t first, size_t count) const {
  return impl_->named([&] {
    const hid_t file = impl_->file.get();
    const std::string& label = impl_->label;
    ReadResult result;
    std::vector<Trial> trials;
    const auto links = detail::trial_links(file, label);
    const size_t stop = first + std::min(count, links.size() - std::min(first, links.size()));
    for (size_t i = first; i < stop; ++i) {
      const auto& [subject_link, trial_link] = links[i];
      const std::string where = label + ": /subjects/" + subject_link + "/trials/" + trial_link;
      std::string subject_name = unescape_link_name(subject_link);
      try {
        Hdf5Handle subject(check(H5Gopen2(file, ("/subjects/" + subject_link).c_str(), H5P_DEFAULT), "open subject"),
                           H5Gclose);
        const std::string stored = detail::read_string_attribute(subject.get(), "name");
        if (!stored.empty()) subject_name = stored;
        Hdf5Handle group(H5Gopen2(subject.get(), ("trials/" + trial_link).c_str(), H5P_DEFAULT), H5Gclose);
        if (!group.valid()) throw InputError(where + ": not a group");
        Trial trial;
        trial.subject = subject_name;
        trial.id = detail::read_string_attribute(group.get(), "name");
        if (trial.id.empty()) trial.id = unescape_link_name(trial_link);
        Eigen::MatrixXd t = detail::read_matrix(group.get(), "t", where);
        trial.t = Eigen::Map<Eigen::VectorXd>(t.data(), t.size());
        trial.positions = detail::read_matrix(group.get(), "raw", where);
        trial.invalid = detail::read_flags(group.get(), "invalid", where);
        trial.unit = detail::read_string_attribute(group.get(), "unit");
        if (trial.unit.empty()) trial.unit = "m";
        if (!options.unit.empty()) trial.unit = options.unit;
        trial.source_file = detail::read_string_attribute(group.get(), "source_file");
        trial.source_columns = detail::read_string_attribute(group.get(), "source_columns");
        for (const auto& key : detail::read_string_list_attribute(group.get(), "metadata_keys")) {
          double number;
          if (detail::read_number_attribute(group.get(), key, number))
            trial.metadata[key] = number;
          else
            trial.metadata[key] = detail::read_string_attribute(group.get(), key);
        }
        if (H5Lexists(group.get(), "channels", H5P_DEFAULT) > 0) {
          Hdf5Handle channels(H5Gopen2(group.get(), "channels", H5P_DEFAULT), H5Gclose);
          if (!channels.valid()) throw InputError(where + "/channels: not a group");
          for (const std::string& link : detail::child_links(channels.get())) {
            const std::string at = where + "/channels/" + link;
            Hdf5Handle g(H5Gopen2(channels.get(), link.c_str(), H5P_DEFAULT), H5Gclose);
            if (!g.valid()) throw InputError(at + ": not a group");
            Channel c;
            c.name = detail::read_string_attribute(g.get(), "name");
            if (c.name.empty()) c.name = unescape_link_name(link);
            c.unit = detail::read_string_attribute(g.get(), "unit");
            c.type = detail::read_string_attribute(g.get(), "type");
            const Eigen::MatrixXd values = detail::read_matrix(g.get(), "values", at);
            if (values.cols() != 1) throw InputError(at + "/values: must be one column");
            c.values = values.col(0);
            if (H5Lexists(g.get(), "t", H5P_DEFAULT) > 0) {
              const Eigen::MatrixXd ct = detail::read_matrix(g.get(), "t", at);
              if (ct.cols() != 1) throw InputError(at + "/t: must be one column");
              c.t = ct.col(0);
            }
            trial.channels.push_back(std::move(c));
          }
        }
        if (H5Lexists(group.get(), "events", H5P_DEFAULT) > 0) {
          trial.events = events_from_table(detail::read_compound(group.get(), "events", where + "/events"));
        }
        trials.push_back(std::move(trial));
      } catch (const Error& e) {
        result.failures.push_back({label, subject_name, unescape_link_name(trial_link), e.what()});
      }
    }
    // Trials keep the source_file they were imported from (provenance); failures name this file.
    ReadResult finished;
    detail::finish_trials(std::move(trials), options, finished);
    for (auto& failure : finished.failures) failure.message = label + ": " + failure.message;
    result.trials = std::move(finished.trials);
    result.failures.insert(result.failures.end(), finished.failures.begin(), finished.failures.end());
    return result;
  });
}

std::optional<Table> ResultsReader::trial_table(const Trial& trial, const std::string& relative) const {
  return impl_->named([&]() -> std::optional<Table> {
    Hdf5Handle group = detail::open_trial_group(impl_->file.get(), trial.subject, trial.id);
    if (!group.valid() || !detail::chain_exists(group.get(), relative)) return std::nullopt;
    return detail::read_compound(group.get(), relative, impl_->label + ": " + trial.label());
  });
}

std::optional<std::vector<std::uint8_t>> ResultsReader::trial_flags(const Trial& trial,
                                                                    const std::string& relative) const {
  return impl_->named([&]() -> std::optional<std::vector<std::uint8_t>> {
    Hdf5Handle group = detail::open_trial_group(impl_->file.get(), trial.subject, trial.id);
    if (!group.valid() || !detail::chain_exists(group.get(), relative)) return std::nullopt;
    return detail::read_flags(group.get(), relative, impl_->label + ": " + trial.label());
  });
}

std::optional<Kinematics> ResultsReader::trial_kinematics(const Trial& trial, const std::string& group_name) const {
  return impl_->named([&]() -> std::optional<Kinematics> {
    Hdf5Handle group = detail::open_trial_group(impl_->file.get(), trial.subject, trial.id);
    if (!group.valid() || H5Lexists(group.get(), group_name.c_str(), H5P_DEFAULT) <= 0) return std::nullopt;
    Hdf5Handle stage(H5Gopen2(group.get(), group_name.c_str(), H5P_DEFAULT), H5Gclose);
    const std::string where = impl_->label + ": " + trial.label() + "/" + group_name;
    if (!stage.valid()) throw InputError(where + ": not a group");
    Kinematics k;
    if (H5Lexists(stage.get(), "t", H5P_DEFAULT) > 0) {
      Eigen::MatrixXd t = detail::read_matrix(stage.get(), "t", where);
      k.t = Eigen::Map<Eigen::VectorXd>(t.data(), t.size());
    } else {
      k.t = trial.t;
    }
    for (size_t order = 0; order < 6; ++order) {
      k.value[order] = detail::read_matrix(stage.get(), kDerivativeNames[order], where);
      if (k.value[order].rows() != k.t.size()) {
        throw InputError(where + "/" + kDerivativeNames[order] + ": " + std::to_string(k.value[order].rows()) +
                         " rows for " + std::to_string(k.t.size()) + " times");
      }
      const std::string sd = std::string(kDerivativeNames[order]) + "_sd";
      if (H5Lexists(stage.get(), sd.c_str(), H5P_DEFAULT) > 0)
        k.sd[order] = detail::read_matrix(stage.get(), sd, where);
    }
    return k;
  });
}

std::optional<Table> ResultsReader::subject_table(const std::string& subject, const std::string& relative) const {
  return impl_->named([&]() -> std::optional<Table> {
    const hid_t file = impl_->file.get();
    const std::string link = "/subjects/" + escape_link_name(subject);
    if (H5Lexists(file, "subjects", H5P_DEFAULT) <= 0 || H5Lexists(file, link.c_str(), H5P_DEFAULT) <= 0) {
      return std::nullopt;
    }
    Hdf5Handle group(check(H5Gopen2(file, link.c_str(), H5P_DEFAULT), "open subject"), H5Gclose);
    if (!detail::chain_exists(group.get(), relative)) return std::nullopt;
    return detail::read_compound(group.get(), relative, impl_->label + ": subject " + subject);
  });
}

std::optional<Table> ResultsReader::table(const std::string& path) const {
  return impl_->named([&]() -> std::optional<Table> {
    if (!detail::chain_exists(impl_->file.get(), path)) return std::nullopt;
    return detail::read_compound(impl_->file.get(), path, impl_->label);
  });
}

std::optional<Table> ResultsReader::table(const std::string& path, const std::vector<std::string>& columns) const {
  return impl_->named([&]() -> std::optional<Table> {
    if (!detail::chain_exists(impl_->file.get(), path)) return std::nullopt;
    return detail::read_compound(impl_->file.get(), path, impl_->label, columns);
  });
}

std::optional<std::vector<std::uint8_t>> ResultsReader::bytes(const std::string& path) const {
  return impl_->named([&]() -> std::optional<std::vector<std::uint8_t>> {
    if (!detail::chain_exists(impl_->file.get(), path)) return std::nullopt;
    const size_t slash = path.rfind('/');
    const std::string parent = slash == std::string::npos ? "/" : "/" + path.substr(0, slash);
    Hdf5Handle group(H5Oopen(impl_->file.get(), parent.c_str(), H5P_DEFAULT), H5Oclose);
    if (!group.valid()) throw InputError(impl_->label + ": cannot open " + parent);
    return detail::read_flags(group.get(), slash == std::string::npos ? path : path.substr(slash + 1), impl_->label + parent);
  });
}

std::optional<MetaValue> ResultsReader::attribute(const std::string& path, const std::string& key) const {
  return impl_->named([&]() -> std::optional<MetaValue> {
    if (!path.empty() && path != "/" && !detail::chain_exists(impl_->file.get(), path)) return std::nullopt;
    Hdf5Handle object(H5Oopen(impl_->file.get(), path.empty() ? "/" : path.c_str(), H5P_DEFAULT), H5Oclose);
    if (!object.valid() || H5Aexists(object.get(), key.c_str()) <= 0) return std::nullopt;
    double number = 0;
    if (detail::read_number_attribute(object.get(), key, number)) return MetaValue(number);
    return MetaValue(detail::read_string_attribute(object.get(), key));
  });
}

ResultsContents ResultsReader::contents() const {
  return impl_->named([&] {
    const hid_t file = impl_->file.get();
    ResultsContents contents;
    contents.format = detail::read_string_attribute(file, "format");
    double version = 0;
    if (detail::read_number_attribute(file, "format_version", version)) {
      contents.format_version = static_cast<long>(version);
    }
    contents.software_version = detail::read_string_attribute(file, "software_version");
    contents.created = detail::read_string_attribute(file, "created");
    contents.command_line = detail::read_string_attribute(file, "command_line");
    contents.has_summary = H5Lexists(file, "summary", H5P_DEFAULT) > 0;
    if (H5Lexists(file, "subjects", H5P_DEFAULT) <= 0) return contents;
    for (const auto& [subject_link, trial_link] : detail::trial_links(file, impl_->label)) {
      const std::string path = "/subjects/" + subject_link + "/trials/" + trial_link;
      Hdf5Handle group(H5Gopen2(file, path.c_str(), H5P_DEFAULT), H5Gclose);
      if (!group.valid()) {
        throw InputError(detail::printable(impl_->label + ": " + path) + ": not a group; the layout needs a group here");
      }
      TrialContents entry{unescape_link_name(subject_link), unescape_link_name(trial_link), {}};
      for (const auto& child : detail::child_links(group.get())) {
        if (child != "t" && child != "raw" && child != "invalid" && child != "channels" && child != "events") {
          entry.stages.push_back(child);
        }
      }
      contents.trials.push_back(std::move(entry));
    }
    return contents;
  });
}

bool ResultsReader::has_stage(const std::string& stage) const {
  return impl_->named([&] {
    const hid_t file = impl_->file.get();
    for (const auto& [subject_link, trial_link] : detail::trial_links(file, impl_->label)) {
      const std::string link = "subjects/" + subject_link + "/trials/" + trial_link + "/" + stage;
      if (H5Lexists(file, link.c_str(), H5P_DEFAULT) > 0) return true;
    }
    return false;
  });
}

std::string ResultsReader::command_line() const {
  return impl_->named([&] { return detail::read_string_attribute(impl_->file.get(), "command_line"); });
}

std::string ResultsReader::config() const {
  return impl_->named([&] { return detail::read_string_attribute(impl_->file.get(), "config"); });
}

void check_results_files(const std::vector<std::filesystem::path>& paths, unsigned processes) {
  if (processes <= 1) {
    for (const auto& path : paths) {
      const QuietHdf5 quiet;
      detail::open_results_file(path);
    }
    return;
  }
  struct Child {
    pid_t pid = -1;
    int pipe = -1;  // read end: the child's verdict
    std::optional<std::tuple<std::uint64_t, std::uint64_t, std::uint64_t, std::int64_t>> identity;
  };
  // Per path: "" (passed or not checked), else the kind ('I' input, 'E' other) and message.
  std::vector<std::pair<char, std::string>> errors(paths.size());
  std::map<size_t, Child> running;
  // Waits for the child of paths[i]. Its verdict is what it wrote: 'P' (passed), or 'I'/'E' and
  // the message; nothing means it died first. A passed file is remembered if it is still the
  // one checked.
  auto finish = [&](size_t i) {
    Child& c = running.at(i);
    std::string verdict;
    char buffer[4096];
    for (ssize_t n; (n = ::read(c.pipe, buffer, sizeof buffer)) != 0;) {
      if (n < 0 && errno == EINTR) continue;
      if (n < 0) break;
      verdict.append(buffer, static_cast<size_t>(n));
    }
    ::close(c.pipe);
    int status = -1;
    while (::waitpid(c.pid, &status, 0) < 0 && errno == EINTR) {
    }
    if (verdict == "P") {
      if (c.identity && detail::file_identity(paths[i]) == c.identity) detail::remember_passed(*c.identity);
    } else if (!verdict.empty() && (verdict[0] == 'I' || verdict[0] == 'E')) {
      errors[i] = {verdict[0], verdict.substr(1)};
    } else if (status != -1 && WIFSIGNALED(status)) {
      errors[i] = {'I', paths[i].string() + ": HDF5 crashed checking it (signal " + std::to_string(WTERMSIG(status)) +
                            "); the file is damaged"};
    } else {
      errors[i] = {'E', paths[i].string() + ": its check in a child process ended without a verdict"};
    }
    running.erase(i);
  };
  auto finish_all = [&] {
    while (!running.empty()) finish(running.begin()->first);
  };
  for (size_t i = 0; i < paths.size(); ++i) {
    if (detail::passed_before(paths[i])) continue;
    while (running.size() >= processes) finish(running.begin()->first);
    int fds[2];
    if (::pipe(fds) != 0) {
      const int e = errno;
      finish_all();
      throw IoError(std::string("cannot create a pipe: ") + std::strerror(e));
    }
    Child c;
    c.identity = detail::file_identity(paths[i]);
    c.pipe = fds[0];
    c.pid = ::fork();
    if (c.pid < 0) {
      const int e = errno;
      ::close(fds[0]);
      ::close(fds[1]);
      finish_all();
      throw IoError(std::string("cannot start a process: ") + std::strerror(e));
    }
    if (c.pid == 0) {
      // The child: the check only, then _exit (HDF5's exit handlers would close from here the
      // files the parent has open).
      ::close(fds[0]);
      std::string verdict = "P";
      try {
        const QuietHdf5 quiet;
        detail::open_results_file(paths[i]);
      } catch (const InputError& e) {
        verdict = std::string("I") + e.what();
      } catch (const std::exception& e) {
        verdict = std::string("E") + e.what();
      } catch (...) {
        verdict = "E" + paths[i].string() + ": its check failed";
      }
      for (size_t at = 0; at < verdict.size();) {
        const ssize_t n = ::write(fds[1], verdict.data() + at, verdict.size() - at);
        if (n < 0 && errno == EINTR) continue;
        if (n <= 0) break;
        at += static_cast<size_t>(n);
      }
      ::_exit(0);
    }
    ::close(fds[1]);
    running.emplace(i, c);
  }
  finish_all();
  for (const auto& [kind, message] : errors) {
    if (kind == 'I') throw InputError(message);
    if (kind == 'E') throw IoError(message);
  }
}

}  // namespace motionkit
