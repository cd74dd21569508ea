#pragma once
// Writing outputs without destroying anything (docs/cli.md "Outputs"). Every file motionkit
// writes is created under a temporary name beside its final one, synced to disk, marked as
// the output of the command that wrote it, renamed into place and its directory synced; a
// directory output (the report) is built the same way and swapped in whole. check_output_path
// decides, before anything is computed, whether an output may be written: never over an
// input or a directory holding one, and over an existing output only with `force` and only
// when its marker says the same command wrote it.
//
// Markers: the extended attribute `user.motionkit.output` = "<command>" on files (on a file
// system that keeps no extended attributes the file carries none, and --force refuses to
// replace it); motionkit HDF5 files are also recognised by their root attributes (`format`
// "motionkit…" and `command_line` "motionkit <command> …"); a directory carries the file
// `.motionkit-output` (its first line "motionkit <command>", then one written file per line,
// by its path relative to the directory).

#include <filesystem>
#include <memory>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

namespace motionkit {

enum class OutputKind { file, directory };

// The name of a directory output's marker file.
inline constexpr const char* kOutputMarkerFile = ".motionkit-output";

// The command whose output `path` is, by its marker ("import", "run", "report", ...); "" when
// `path` does not exist or carries no motionkit marker.
std::string output_owner(const std::filesystem::path& path);

// Refuses (InputError naming `output` and the rule) an output that:
// - is one of `inputs`, or (a directory output) holds one of them at any depth;
// - is a directory where a file is wanted, or a file where a directory is wanted;
// - lies in a folder that does not exist;
// - exists without `force` (an empty directory counts as absent);
// - exists, with `force`, but its marker does not name `command`, or (a directory) it holds
//   anything its marker does not list.
void check_output_path(const std::filesystem::path& output, const std::vector<std::filesystem::path>& inputs,
                       bool force, const std::string& command, OutputKind kind = OutputKind::file);

// The command of a command line "motionkit <command> …" ("" for any other text).
std::string command_of(const std::string& command_line);

// An IoError message for a failed system call: "<path>: <what>: <strerror(error)>".
std::string os_error_message(const std::filesystem::path& path, const std::string& what, int error);

// One output file in the making. The constructor creates "<name>.tmp-<pid>-XXXXXX" beside
// `path` exclusively; text goes through stream(), or a library (HDF5, matio) opens
// temp_path() itself. commit() syncs the temporary to disk, marks it as `command`'s output,
// renames it over `path` and syncs the directory, so after a crash `path` holds either what
// it held before or the whole new file. Destroyed without commit(), it removes the temporary.
// Every failure throws IoError naming `path` and the OS error.
class OutputFile {
 public:
  OutputFile(const std::filesystem::path& path, const std::string& command);
  ~OutputFile();
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  const std::filesystem::path& path() const;
  const std::filesystem::path& temp_path() const;
  // A buffered stream onto the temporary. A failed write puts the stream in a bad state and
  // keeps its errno for commit() to report.
  std::ostream& stream();
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// A directory output in the making: files are written into "<name>.tmp-<pid>-XXXXXX" beside
// `path`; commit() writes the marker, syncs every file and the directory, and puts the
// directory in place: renamed over an absent or empty `path`, or exchanged atomically with an
// earlier output of the same command (renameat2 RENAME_EXCHANGE; where the file system cannot,
// the earlier one is renamed aside first), whose listed files are then removed. An earlier
// directory that has gained files its marker does not list is kept (renamed aside, with a
// warning on stderr), never emptied. Destroyed without commit(), it removes what it wrote.
class OutputDirectory {
 public:
  OutputDirectory(const std::filesystem::path& path, const std::string& command);
  ~OutputDirectory();
  OutputDirectory(const OutputDirectory&) = delete;
  OutputDirectory& operator=(const OutputDirectory&) = delete;

  const std::filesystem::path& path() const;
  // Writes the file `name` into the directory: a file name, or a relative path whose folders
  // ("sub-01/motion/x.tsv") are created as needed (components non-empty, not "." or "..").
  // The marker lists every file by its relative path; --force's check and the removal of a
  // replaced output go into the folders the listed files imply, and never through a symbolic
  // link. Throws IoError.
  void write_file(const std::string& name, std::string_view bytes);
  void commit();

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// An exclusive claim on an output while one process writes it: an advisory lock (flock) on
// ".<name>.lock" beside `path`, holding the owner's pid, taken without waiting. Two commands
// writing one output — two runs, or a run and a report's --force — cannot interleave: the
// second is refused before it computes or removes anything. The kernel drops the lock when
// the process ends, however it ends; the destructor also removes the file. Throws InputError
// "<path>: another motionkit process (pid N) is writing it; …" when the output is claimed, and
// IoError when the lock file cannot be created (e.g. a read-only folder). A file of that name
// that is not a lock (empty, or a pid) is never written or removed: InputError. On a file system
// without flock the claim is not enforced.
class OutputLock {
 public:
  explicit OutputLock(const std::filesystem::path& path);
  ~OutputLock();
  OutputLock(const OutputLock&) = delete;
  OutputLock& operator=(const OutputLock&) = delete;
  const std::filesystem::path& lock_path() const { return lock_path_; }

 private:
  std::filesystem::path lock_path_;
  int fd_ = -1;
};

// Removes the temporaries of `path` ("<path>.tmp-<pid>-XXXXXX" beside it) whose process is
// gone, as a killed run leaves them; returns how many.
size_t remove_stale_temporaries(const std::filesystem::path& path);

// A file name for `name` that every file system takes: `name` itself when it has at most
// `max_bytes` bytes, else its first bytes (cut on a UTF-8 boundary) + "-" + 16 hex digits of
// a stable hash of the whole name, `max_bytes` in all (≥ 24).
std::string bounded_file_name(const std::string& name, size_t max_bytes = 200);

}  // namespace motionkit
