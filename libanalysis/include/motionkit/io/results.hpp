#pragma once
// The motionkit HDF5 results file, format version 1 (docs/hdf5-schema.md). HDF5 stays behind
// this header: callers see trials, paths and Eigen matrices.

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/table.hpp"
#include "motionkit/core/trial.hpp"
#include "motionkit/io/read_options.hpp"

namespace motionkit {

inline constexpr int kResultsFormatVersion = 3;  // 3: channels/, events; 2: quality/, smooth/support and segments, /summary/trials, invalid (earlier files are read as well)

// Root attributes of a results file.
struct ResultsHeader {
  std::string format = "motionkit";  // "motionkit"; ground-truth companions use "motionkit-truth"
  std::string command_line;
  std::string config = "{}";         // JSON of every effective option
};

// What a results file holds, for `motionkit info`.
struct TrialContents {
  std::string subject;
  std::string trial;
  std::vector<std::string> stages;  // child links of the trial group other than t and raw
};
struct ResultsContents {
  std::string format;
  long format_version = 0;
  std::string software_version;
  std::string created;
  std::string command_line;
  std::vector<TrialContents> trials;
  bool has_summary = false;
};

namespace detail {
struct ResultsReaderAccess;
}

// A motionkit results file opened once (read-only) for many reads: what the free functions
// below each open the file for. Every InputError names the file (and the trial or subject
// where one is concerned); an IoError from HDF5 is prefixed with the file's name. A moved-from
// reader may only be destroyed or assigned to.
// Where a results file about to be read comes from.
enum class Origin {
  untrusted,                // checked as untrusted input before anything is read (docs/reliability.md)
  written_by_this_process,  // committed by a ResultsWriter of this process and not handed to
                            // anyone since (a run's own part files): read without the checks
};

class ResultsReader {
 public:
  // How much of the file's metadata HDF5 keeps cached: `standard` is HDF5's default (growing to
  // 32 MB); `small` is 1 MB, with HDF5's free lists collected when the reader closes, for a walk
  // over every trial of a large file that should leave little memory resident (≈ 4 KB per trial
  // with `standard`).
  enum class Cache { standard, small };

  // Throws InputError when `path` is not a readable HDF5 file or not a motionkit file.
  explicit ResultsReader(const std::filesystem::path& path, Cache cache = Cache::standard,
                         Origin origin = Origin::untrusted);
  ~ResultsReader();
  ResultsReader(ResultsReader&&) noexcept;
  ResultsReader& operator=(ResultsReader&&) noexcept;

  // The file's name, as every message gives it.
  const std::string& label() const;

  // How many trials the file holds.
  size_t trial_count() const;
  // Trials (t, raw, invalid, unit, metadata) [first, first + count) in file order (subjects,
  // then trials, by link name). A trial that breaks the schema becomes a failure naming it.
  ReadResult trials(const ReadOptions& options, size_t first = 0,
                    size_t count = std::numeric_limits<size_t>::max()) const;
  // The compound table at `relative` under the trial's group, or nullopt when the trial or
  // the table is absent. Throws InputError for a malformed table.
  std::optional<Table> trial_table(const Trial& trial, const std::string& relative) const;
  // The uint8 [N] dataset at `relative` under the trial's group, or nullopt when absent.
  std::optional<std::vector<std::uint8_t>> trial_flags(const Trial& trial, const std::string& relative) const;
  // The smoothed trajectory in group `group` of the trial (t from the group's `t` when
  // resampled, else the trial's), or nullopt when absent.
  std::optional<Kinematics> trial_kinematics(const Trial& trial, const std::string& group = "smooth") const;
  // The table at /subjects/<subject>/<relative>, or nullopt when absent.
  std::optional<Table> subject_table(const std::string& subject, const std::string& relative) const;
  // The table at the file path `path` ("summary/movements"), or nullopt when absent.
  std::optional<Table> table(const std::string& path) const;
  // Only the columns of it named in `columns`, in the table's order, in one read (names it
  // lacks are skipped): a few columns of a large table without the whole of it in memory.
  std::optional<Table> table(const std::string& path, const std::vector<std::string>& columns) const;
  // The bytes of the uint8 vector at the file path `path`, or nullopt when absent (a byte
  // record a command keeps for itself, e.g. run's summary rows in its part files).
  std::optional<std::vector<std::uint8_t>> bytes(const std::string& path) const;
  // The attribute `key` of the object (group or dataset) at the file path `path`: a number
  // when it holds one, else its text; nullopt when the object or the attribute is absent.
  std::optional<MetaValue> attribute(const std::string& path, const std::string& key) const;
  // The root attributes, the trials and their stages.
  ResultsContents contents() const;
  // Whether any trial has a child `stage` (smooth, movements, …); stops at the first.
  bool has_stage(const std::string& stage) const;
  // The root `command_line` attribute ("motionkit <command> …").
  std::string command_line() const;
  // The root `config` attribute: JSON of the writing command's effective options ("" when absent).
  std::string config() const;

 private:
  friend struct detail::ResultsReaderAccess;
  struct Impl;
  explicit ResultsReader(std::unique_ptr<Impl> impl);
  std::unique_ptr<Impl> impl_;
};

// Writes a results file atomically through an OutputFile (motionkit/io/output.hpp): everything
// goes to a temporary beside `path`, which commit() syncs, marks as the output of the command
// `header.command_line` names and renames to `path`. A writer destroyed without commit()
// removes its temporary, so a partial output never stands under the final name. Every IoError
// names `path` and, where the OS gave one, its error ("No space left on device").
class ResultsWriter {
 public:
  // Throws IoError when the temporary file cannot be created.
  ResultsWriter(const std::filesystem::path& path, const ResultsHeader& header);
  ~ResultsWriter();
  ResultsWriter(const ResultsWriter&) = delete;
  ResultsWriter& operator=(const ResultsWriter&) = delete;

  // Writes /subjects/<s>/trials/<t>/{t, raw} (and invalid, uint8 [N], when the trial has
  // invalid samples) and the trial's attributes. Throws InputError for
  // a trial already written (same subject and id).
  void write_trial(const Trial& trial);
  // Writes a float64 dataset at `relative` (e.g. "truth/velocity") under a written trial's
  // group, creating intermediate groups, stored rows × cols (an N × 1 matrix — a 1-D trial's
  // positions — as [N, 1], as raw).
  void write_trial_dataset(const Trial& trial, const std::string& relative, const Eigen::MatrixXd& values);
  // The same for a series (e.g. "smooth/t", "invariant_series/G5"), stored as [N].
  void write_trial_vector(const Trial& trial, const std::string& relative, const Eigen::VectorXd& values);
  // A uint8 [N] dataset at `relative` (e.g. "smooth/support") under a written trial's group.
  void write_trial_flags(const Trial& trial, const std::string& relative, const std::vector<std::uint8_t>& values);
  // Sets an attribute on the group `relative` ("" = the trial group) of a written trial.
  void write_trial_attribute(const Trial& trial, const std::string& relative, const std::string& key,
                             const MetaValue& value);
  // A float64 [K] attribute (e.g. one λ per derivative order).
  void write_trial_attribute(const Trial& trial, const std::string& relative, const std::string& key,
                             const std::vector<double>& values);
  // Writes `table` as a compound dataset at `relative` (e.g. "movements", "fits/macc") under a
  // written trial's group: one row per entry, one field per column (docs/hdf5-schema.md).
  // `attributes` are set on the table's dataset.
  void write_trial_table(const Trial& trial, const std::string& relative, const Table& table,
                         const std::map<std::string, MetaValue>& attributes = {});
  // Creates /subjects/<subject> (with its `name` attribute) when absent: for the subject tables
  // of a subject without trials (motionkit fitts --table).
  void add_subject(const std::string& subject);
  // Writes `table` at /subjects/<subject>/<relative> (e.g. "fitts"), with `attributes` on it.
  // Throws InputError when the subject has no group (no trial written, no add_subject).
  void write_subject_table(const std::string& subject, const std::string& relative, const Table& table,
                           const std::map<std::string, MetaValue>& attributes = {});
  // Writes `table` at the file path `path` ("summary/movements"), creating the groups on the
  // way, with `attributes` on it.
  void write_table(const std::string& path, const Table& table, const std::map<std::string, MetaValue>& attributes = {});
  // Writes `bytes` as a uint8 vector at the file path `path`, creating the groups on the way,
  // with `attributes` on it.
  void write_bytes(const std::string& path, const std::vector<std::uint8_t>& bytes,
                   const std::map<std::string, MetaValue>& attributes = {});
  // Copies the object (group or dataset, with its attributes) at `relative` under the same
  // trial in the results file `source` to this file's trial; returns whether it was there.
  // Throws InputError when absent and `required`.
  bool copy_trial_object(const std::filesystem::path& source, const Trial& trial, const std::string& relative,
                         bool required = true);
  // Copies every trial group of the results file `source`, with all it holds, into this file
  // in file order; returns how many. Throws InputError for a trial this file already has.
  size_t copy_trials(const std::filesystem::path& source, Origin origin = Origin::untrusted);
  // Appends `piece` to the table at the file path `path` ("summary/movements"), creating it
  // with `layout`'s columns at the first call (an extendable dataset, so a large table is
  // written part by part). Columns of the layout that the piece lacks get NaN, 0 or "".
  void append_table(const std::string& path, const TableLayout& layout, const Table& piece);
  // A reader of this file as written so far (the open file itself: every write is visible to
  // it), for a command that reads back what it appended (run's per-subject medians). Messages
  // name the final path. Destroy it before close(), commit() or copy_trials(), which throw Error
  // while a reader is open.
  ResultsReader reader() const;
  // Closes the HDF5 file, leaving the temporary in place for commit() (so that a command
  // writing several files can finish them all before it places any). Only commit() may follow.
  void close();
  // Closes the file (unless close() did) and renames it into place. Throws IoError on failure.
  void commit();

 private:
  struct Impl;
  void create(const std::filesystem::path& path, const ResultsHeader& header);  // the constructor's work
  std::unique_ptr<Impl> impl_;
};

// The error for a trial whose (subject, id) was already written from another input.
std::string duplicate_trial_message(const Trial& trial);

// True when the file starts with the HDF5 signature (at offset 0, 512, 1024, ...).
bool is_hdf5_file(const std::filesystem::path& path);

// Checks each of `paths` as untrusted input (docs/reliability.md, "Untrusted HDF5 input"), up
// to `processes` at once, each in a child process: the ResultsReader and copy_trials calls
// that follow in this process then skip the checks for each file while it is unchanged. A file
// that crashes HDF5 ends only its child. Throws the error of the first of `paths` that fails
// (InputError "<file>: <object>: <rule>", or "<file>: HDF5 crashed checking it (signal N)").
// With `processes` ≤ 1 the checks run in this process, one after the other.
// Precondition for `processes` > 1: no other thread of this process uses HDF5, and forking is
// safe (not after MPI_Init: an MPI library's registered memory is not copied into a child).
void check_results_files(const std::vector<std::filesystem::path>& paths, unsigned processes);

// Trials (t, raw, unit, metadata) of a motionkit results file. Throws InputError when the file
// is not a motionkit file or its layout breaks the schema.
ReadResult read_results(const std::filesystem::path& path, const ReadOptions& options);
// Trials [first, first + count) in file order (subjects, then trials, by link name), for
// reading a large file in parts; results_trial_count gives how many there are.
ReadResult read_results(const std::filesystem::path& path, const ReadOptions& options, size_t first, size_t count);
size_t results_trial_count(const std::filesystem::path& path);

// The compound table at `relative` under the trial's group in a results file, or nullopt when
// the trial or the table is absent. Throws InputError for a malformed table.
std::optional<Table> read_trial_table(const std::filesystem::path& path, const Trial& trial, const std::string& relative);

// The uint8 [N] dataset at `relative` under the trial's group ("smooth/support",
// "quality/flags"), or nullopt when the trial or the dataset is absent.
std::optional<std::vector<std::uint8_t>> read_trial_flags(const std::filesystem::path& path, const Trial& trial,
                                                           const std::string& relative);

// The table at `path` in a results file ("summary/movements"), or nullopt when absent.
std::optional<Table> read_table(const std::filesystem::path& file, const std::string& path);

// The table at /subjects/<subject>/<relative> (e.g. "fitts"), or nullopt when absent.
std::optional<Table> read_subject_table(const std::filesystem::path& path, const std::string& subject,
                                        const std::string& relative);

// The smoothed trajectory in group `group` ("smooth") of the trial (t from the group's `t`
// when resampled, else the trial's), or nullopt when absent.
std::optional<Kinematics> read_trial_kinematics(const std::filesystem::path& path, const Trial& trial,
                                                const std::string& group = "smooth");

// What a results file holds (ResultsReader::contents).
ResultsContents inspect_results(const std::filesystem::path& path);
// Whether any trial of a motionkit results file has a child `stage` (smooth, movements, …);
// stops at the first. Cheaper than inspect_results: no stage lists, and a small metadata cache.
bool results_have_stage(const std::filesystem::path& path, const std::string& stage);

// The root `command_line` attribute of a motionkit HDF5 file ("motionkit <command> …").
// Throws InputError when `path` is not a motionkit file.
std::string results_command_line(const std::filesystem::path& path);

// The current UTC time as ISO 8601, e.g. "2026-12-13T08:30:00Z".
std::string utc_timestamp();

}  // namespace motionkit
