#include "motionkit/io/results.hpp"

#include <algorithm>
#include <optional>
#include <set>
#include <type_traits>

#include "compound_table.hpp"
#include "hdf5_driver.hpp"
#include "hdf5_handle.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/io/metadata.hpp"
#include "motionkit/io/names.hpp"
#include "motionkit/io/output.hpp"
#include "results_file.hpp"

namespace motionkit {

using detail::append_compound;
using detail::chain_exists;
using detail::check;
using detail::Hdf5Handle;
using detail::open_or_create_chain;
using detail::open_or_create_group;
using detail::os_error_detail;
using detail::QuietHdf5;
using detail::read_string_attribute;
using detail::split_path;
using detail::write_attribute;
using detail::write_compound;
using detail::write_dataset;
using detail::write_flags;

struct ResultsWriter::Impl {
  std::filesystem::path final_path;
  std::filesystem::path temp_path;
  std::optional<OutputFile> output;  // the temporary, synced and renamed by commit()
  int write_error = 0;               // errno of the first failed write (hdf5_driver.hpp)
  Hdf5Handle access;                 // the file access list with that driver
  Hdf5Handle file;
  Hdf5Handle subjects;
  std::set<std::pair<std::string, std::string>> written;
  bool committed = false;

  // The file's root group.
  Hdf5Handle root() const { return Hdf5Handle(check(H5Gopen2(file.get(), "/", H5P_DEFAULT), "open /"), H5Gclose); }
  Hdf5Handle trial_group(const Trial& trial) {
    if (!written.count({trial.subject, trial.id})) {
      throw Error("internal: trial " + trial.label() + " written to before write_trial");
    }
    Hdf5Handle s(check(H5Gopen2(subjects.get(), escape_link_name(trial.subject).c_str(), H5P_DEFAULT), "open subject"),
                 H5Gclose);
    Hdf5Handle ts(check(H5Gopen2(s.get(), "trials", H5P_DEFAULT), "open trials"), H5Gclose);
    return Hdf5Handle(check(H5Gopen2(ts.get(), escape_link_name(trial.id).c_str(), H5P_DEFAULT), "open trial"),
                      H5Gclose);
  }

  // Throws Error while a reader() of the file is open: the handle given up here would not
  // close the file, which stays open (unflushed, with this writer's driver) under the reader.
  void require_no_reader() const {
    if (file.valid() && H5Iget_ref(file.get()) > 1) {
      throw Error("internal: " + final_path.string() + " closed while a ResultsReader of it is open");
    }
  }

  void check_writes() const {
    if (write_error) {
      throw IoError(os_error_message(final_path, "writing " + temp_path.string() + " failed", write_error));
    }
  }

  // Runs `step`, then stops at a failed write; an IoError names this file.
  template <class Step>
  auto named(Step&& step) -> decltype(step()) {
    const QuietHdf5 quiet;
    check_writes();
    try {
      if constexpr (std::is_void_v<decltype(step())>) {
        step();
        check_writes();
      } else {
        auto result = step();
        check_writes();
        return result;
      }
    } catch (const IoError& e) {
      check_writes();
      throw IoError(final_path.string() + ": " + e.what());
    }
  }
};

ResultsWriter::ResultsWriter(const std::filesystem::path& path, const ResultsHeader& header)
    : impl_(std::make_unique<Impl>()) {
  const QuietHdf5 quiet;
  try {
    create(path, header);
  } catch (...) {
    impl_.reset();  // its HDF5 objects close while HDF5 is quiet
    throw;
  }
}

void ResultsWriter::create(const std::filesystem::path& path, const ResultsHeader& header) {
  impl_->final_path = path;
  impl_->output.emplace(path, command_of(header.command_line));
  impl_->temp_path = impl_->output->temp_path();
  impl_->named([&] {
    impl_->access = Hdf5Handle(check(detail::failsafe_file_access(&impl_->write_error), "file access list"), H5Pclose);
    hid_t file = H5Fcreate(impl_->temp_path.string().c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, impl_->access.get());
    if (file < 0) throw IoError("cannot create the HDF5 file " + impl_->temp_path.string() + os_error_detail());
    impl_->file = Hdf5Handle(file, H5Fclose);
    write_attribute(file, "format", header.format);
    write_attribute(file, "format_version", static_cast<long>(kResultsFormatVersion));
    write_attribute(file, "software_version", std::string(MOTIONKIT_VERSION));
    write_attribute(file, "command_line", header.command_line);
    write_attribute(file, "created", utc_timestamp());
    write_attribute(file, "config", header.config);
    impl_->subjects = open_or_create_group(file, "subjects");
  });
}

// Uncommitted: the handles are closed (a failing close, e.g. on a full disk, is ignored) and
// the OutputFile removes the temporary.
ResultsWriter::~ResultsWriter() {
  const QuietHdf5 quiet;
  if (impl_ && !impl_->committed) {
    impl_->subjects.reset();
    impl_->file.reset();
  }
  impl_.reset();  // its HDF5 objects close while HDF5 is quiet
}

void ResultsWriter::write_trial(const Trial& trial) {
  return impl_->named([&] {
    trial.validate();
    if (!impl_->written.insert({trial.subject, trial.id}).second) throw InputError(duplicate_trial_message(trial));
    Hdf5Handle subject = open_or_create_group(impl_->subjects.get(), escape_link_name(trial.subject), trial.subject);
    Hdf5Handle trials = open_or_create_group(subject.get(), "trials");
    Hdf5Handle group = open_or_create_group(trials.get(), escape_link_name(trial.id), trial.id);
    write_dataset(group.get(), "t", trial.t, true);
    write_dataset(group.get(), "raw", trial.positions, false);
    if (!trial.invalid.empty()) write_flags(group.get(), "invalid", trial.invalid);
    write_attribute(group.get(), "unit", trial.unit);
    write_attribute(group.get(), "source_file", trial.source_file);
    write_attribute(group.get(), "source_columns", trial.source_columns);
    const auto& reserved = reserved_metadata_keys();
    std::vector<std::string> keys;
    for (const auto& [key, value] : trial.metadata) {
      if (std::find(reserved.begin(), reserved.end(), key) != reserved.end()) {
        throw InputError(trial.label() + ": metadata key '" + key + "' is reserved");
      }
      write_attribute(group.get(), key, value);
      keys.push_back(key);
    }
    write_attribute(group.get(), "metadata_keys", keys);
    if (!trial.channels.empty()) {
      Hdf5Handle channels = open_or_create_group(group.get(), "channels");
      for (const Channel& c : trial.channels) {
        Hdf5Handle g = open_or_create_group(channels.get(), escape_link_name(c.name), c.name);
        write_dataset(g.get(), "values", c.values, true);
        if (c.t.size() > 0) write_dataset(g.get(), "t", c.t, true);
        write_attribute(g.get(), "unit", c.unit);
        if (!c.type.empty()) write_attribute(g.get(), "type", c.type);
      }
    }
    if (!trial.events.empty()) write_compound(group.get(), "events", events_table(trial.events));
  });
}

void ResultsWriter::write_trial_dataset(const Trial& trial, const std::string& relative,
                                        const Eigen::MatrixXd& values) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Hdf5Handle group = open_or_create_chain(impl_->trial_group(trial), parent);
    write_dataset(group.get(), leaf, values, false);
  });
}

void ResultsWriter::write_trial_vector(const Trial& trial, const std::string& relative, const Eigen::VectorXd& values) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Hdf5Handle group = open_or_create_chain(impl_->trial_group(trial), parent);
    write_dataset(group.get(), leaf, values, true);
  });
}

void ResultsWriter::write_trial_flags(const Trial& trial, const std::string& relative,
                                      const std::vector<std::uint8_t>& values) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Hdf5Handle group = open_or_create_chain(impl_->trial_group(trial), parent);
    write_flags(group.get(), leaf, values);
  });
}

void ResultsWriter::write_trial_attribute(const Trial& trial, const std::string& relative, const std::string& key,
                                          const MetaValue& value) {
  return impl_->named([&] {
    Hdf5Handle group = open_or_create_chain(impl_->trial_group(trial), relative);
    write_attribute(group.get(), key, value);
  });
}

void ResultsWriter::write_trial_attribute(const Trial& trial, const std::string& relative, const std::string& key,
                                          const std::vector<double>& values) {
  return impl_->named([&] {
    Hdf5Handle group = open_or_create_chain(impl_->trial_group(trial), relative);
    write_attribute(group.get(), key, values);
  });
}

void ResultsWriter::write_trial_table(const Trial& trial, const std::string& relative, const Table& table,
                                      const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(relative);
    Hdf5Handle group = open_or_create_chain(impl_->trial_group(trial), parent);
    write_compound(group.get(), leaf, table);
    if (attributes.empty()) return;
    Hdf5Handle set(check(H5Dopen2(group.get(), leaf.c_str(), H5P_DEFAULT), "open table " + relative), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

void ResultsWriter::add_subject(const std::string& subject) {
  return impl_->named([&] { open_or_create_group(impl_->subjects.get(), escape_link_name(subject), subject); });
}

void ResultsWriter::write_subject_table(const std::string& subject, const std::string& relative, const Table& table,
                                        const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const std::string link = escape_link_name(subject);
    if (H5Lexists(impl_->subjects.get(), link.c_str(), H5P_DEFAULT) <= 0) {
      throw InputError("subject '" + subject + "' has no trial in this file");
    }
    Hdf5Handle group(check(H5Gopen2(impl_->subjects.get(), link.c_str(), H5P_DEFAULT), "open subject"), H5Gclose);
    write_compound(group.get(), relative, table);
    Hdf5Handle set(check(H5Dopen2(group.get(), relative.c_str(), H5P_DEFAULT), "open table " + relative), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

void ResultsWriter::write_table(const std::string& path, const Table& table,
                                const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(path);
    Hdf5Handle group = open_or_create_chain(impl_->root(), parent);
    write_compound(group.get(), leaf, table);
    Hdf5Handle set(check(H5Dopen2(group.get(), leaf.c_str(), H5P_DEFAULT), "open table " + path), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

void ResultsWriter::write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                                const std::map<std::string, MetaValue>& attributes) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(path);
    Hdf5Handle group = open_or_create_chain(impl_->root(), parent);
    write_flags(group.get(), leaf, bytes);
    Hdf5Handle set(check(H5Dopen2(group.get(), leaf.c_str(), H5P_DEFAULT), "open dataset " + path), H5Dclose);
    for (const auto& [key, value] : attributes) write_attribute(set.get(), key, value);
  });
}

bool ResultsWriter::copy_trial_object(const std::filesystem::path& source, const Trial& trial,
                                      const std::string& relative, bool required) {
  return impl_->named([&] {
    Hdf5Handle file = detail::open_results_file(source);
    Hdf5Handle from = detail::open_trial_group(file.get(), trial.subject, trial.id);
    if (!from.valid() || !chain_exists(from.get(), relative)) {
      if (!required) return false;
      throw InputError(source.string() + ": " + trial.label() + " has no '" + relative + "' to copy");
    }
    const auto [parent, leaf] = split_path(relative);
    Hdf5Handle to = open_or_create_chain(impl_->trial_group(trial), parent);
    check(H5Ocopy(from.get(), relative.c_str(), to.get(), leaf.c_str(), H5P_DEFAULT, H5P_DEFAULT), "copy " + relative,
          0);
    return true;
  });
}

namespace {
constexpr size_t kCopySourceCache = size_t{128} << 10;  // bytes of metadata cache
constexpr size_t kCopyOutputCache = size_t{256} << 10;
}  // namespace

size_t ResultsWriter::copy_trials(const std::filesystem::path& source, Origin origin) {
  const QuietHdf5 quiet;
  return impl_->named([&] {
    // Each object is visited once: small fixed caches (set_fixed_metadata_cache); the output's
    // is the default again when it is reopened below.
    Hdf5Handle access(check(H5Pcreate(H5P_FILE_ACCESS), "file access list"), H5Pclose);
    detail::set_fixed_metadata_cache(access.get(), kCopySourceCache);
    check(H5Pset_evict_on_close(access.get(), 1), "evict on close", 0);
    Hdf5Handle file = detail::open_results_file(source, access.get(), origin == Origin::written_by_this_process);
    impl_->require_no_reader();
    H5AC_cache_config_t usual;
    usual.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    check(H5Fget_mdc_config(impl_->file.get(), &usual), "metadata cache configuration", 0);
    detail::set_fixed_metadata_cache_of_file(impl_->file.get(), kCopyOutputCache);
    // A copy that fails leaves the output with its usual cache (the writer may go on).
    struct Restore {
      hid_t file;
      H5AC_cache_config_t* config;
      ~Restore() {
        if (config) H5Fset_mdc_config(file, config);
      }
    } restore{impl_->file.get(), &usual};
    const auto links = detail::trial_links(file.get());
    for (const auto& [subject_link, trial_link] : links) {
      Hdf5Handle from_subject(
          check(H5Gopen2(file.get(), ("subjects/" + subject_link).c_str(), H5P_DEFAULT), "open subject"), H5Gclose);
      const std::string subject = read_string_attribute(from_subject.get(), "name");
      Hdf5Handle from_trials(check(H5Gopen2(from_subject.get(), "trials", H5P_DEFAULT), "open trials"), H5Gclose);
      Hdf5Handle from_trial(check(H5Gopen2(from_trials.get(), trial_link.c_str(), H5P_DEFAULT), "open trial"),
                            H5Gclose);
      const std::string id = read_string_attribute(from_trial.get(), "name");
      if (!impl_->written.insert({subject, id}).second) {
        throw InputError(source.string() + ": trial '" + id + "' of subject '" + subject + "' is already in " +
                         impl_->final_path.string());
      }
      Hdf5Handle to_subject = open_or_create_group(impl_->subjects.get(), subject_link, subject);
      Hdf5Handle to_trials = open_or_create_group(to_subject.get(), "trials");
      check(
          H5Ocopy(from_trials.get(), trial_link.c_str(), to_trials.get(), trial_link.c_str(), H5P_DEFAULT, H5P_DEFAULT),
          "copy trial " + subject + "/" + id, 0);
    }
    // HDF5 keeps per-object bookkeeping of an open file that the metadata cache's limit does not
    // bound (≈ 5 KB per copied trial, measured): closing and reopening the output after each
    // source keeps memory flat when a run copies its parts as it goes.
    restore.config = nullptr;  // the reopened file has the usual cache
    impl_->subjects.reset();
    impl_->file.reset();
    impl_->check_writes();
    const hid_t reopened = H5Fopen(impl_->temp_path.string().c_str(), H5F_ACC_RDWR, impl_->access.get());
    if (reopened < 0) throw IoError("cannot reopen " + impl_->temp_path.string() + os_error_detail());
    impl_->file = Hdf5Handle(reopened, H5Fclose);
    impl_->subjects = open_or_create_group(reopened, "subjects");
    return links.size();
  });
}

void ResultsWriter::append_table(const std::string& path, const TableLayout& layout, const Table& piece) {
  return impl_->named([&] {
    const auto [parent, leaf] = split_path(path);
    Hdf5Handle group = open_or_create_chain(impl_->root(), parent);
    append_compound(group.get(), leaf, layout, piece);
  });
}

ResultsReader ResultsWriter::reader() const {
  return impl_->named(
      [&] { return detail::ResultsReaderAccess::of_open_file(impl_->file.get(), impl_->final_path.string()); });
}

void ResultsWriter::close() {
  const QuietHdf5 quiet;
  impl_->require_no_reader();
  impl_->subjects.reset();
  // Closing flushes HDF5's caches, so a full disk often shows here first (in write_error: the
  // driver keeps the close itself from failing). The handle is given up before the close,
  // which is never retried.
  if (impl_->file.valid() && H5Fclose(impl_->file.release()) < 0) {
    throw IoError(impl_->final_path.string() + ": closing the HDF5 file " + impl_->temp_path.string() + " failed" +
                  os_error_detail());
  }
  impl_->check_writes();
}

void ResultsWriter::commit() {
  const QuietHdf5 quiet;
  close();
  impl_->output->commit();
  impl_->committed = true;
}

}  // namespace motionkit
