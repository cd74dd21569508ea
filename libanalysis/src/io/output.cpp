#include "motionkit/io/output.hpp"

#include <fcntl.h>
#include <signal.h>
#include <stdio.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/xattr.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <streambuf>

#include "motionkit/core/error.hpp"
#include "motionkit/io/results.hpp"

namespace motionkit {
namespace fs = std::filesystem;

namespace {

constexpr const char* kMarkerAttribute = "user.motionkit.output";

// "<name>.tmp-<pid>-<6 random letters>" beside `path` (the pid lets run --resume tell a dead
// process's temporary from a live one's).
fs::path temporary_name(const fs::path& path) {
  static const char letters[] = "abcdefghijklmnopqrstuvwxyz0123456789";
  thread_local std::mt19937_64 random(std::random_device{}() ^
                                      static_cast<uint64_t>(std::chrono::steady_clock::now().time_since_epoch().count()));
  std::string suffix;
  for (int i = 0; i < 6; ++i) suffix += letters[random() % (sizeof letters - 1)];
  fs::path temp = path;
  temp += ".tmp-" + std::to_string(::getpid()) + "-" + suffix;
  return temp;
}

fs::path parent_of(const fs::path& path) { return path.has_parent_path() ? path.parent_path() : fs::path("."); }

// Syncs a directory's entries to disk (after a rename into it). File systems that cannot sync
// a directory (EINVAL) are left as they are.
void sync_directory(const fs::path& dir, const fs::path& shown) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw IoError(os_error_message(shown, "cannot open its folder " + dir.string() + " to sync it", errno));
  const int status = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (status != 0 && error != EINVAL) throw IoError(os_error_message(shown, "syncing its folder failed", error));
}

// Opens `file` and syncs its data to disk, marking it first when `command` is given.
void sync_file(const fs::path& file, const fs::path& shown, const std::string& command) {
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) throw IoError(os_error_message(shown, "cannot reopen " + file.string() + " to sync it", errno));
  if (!command.empty() && ::fsetxattr(fd, kMarkerAttribute, command.data(), command.size(), 0) != 0 &&
      errno != ENOTSUP && errno != EOPNOTSUPP) {
    const int error = errno;
    ::close(fd);
    throw IoError(os_error_message(shown, "cannot mark " + file.string() + " as motionkit's output", error));
  }
  const int status = ::fsync(fd);
  const int error = errno;
  ::close(fd);
  if (status != 0) throw IoError(os_error_message(shown, "syncing " + file.string() + " to disk failed", error));
}

bool write_all(int fd, const char* data, size_t size, int& error) {
  while (size > 0) {
    const ssize_t written = ::write(fd, data, size);
    if (written < 0) {
      if (errno == EINTR) continue;
      error = errno;
      return false;
    }
    if (written == 0) {
      error = EIO;
      return false;
    }
    data += written;
    size -= static_cast<size_t>(written);
  }
  return true;
}

// A write-only stream buffer on a file descriptor that keeps the errno of a failed write.
class DescriptorBuffer final : public std::streambuf {
 public:
  DescriptorBuffer() : data_(1 << 16) { setp(data_.data(), data_.data() + data_.size()); }
  void attach(int fd) { fd_ = fd; }
  int error() const { return error_; }

 protected:
  int_type overflow(int_type c) override {
    if (!drain()) return traits_type::eof();
    if (!traits_type::eq_int_type(c, traits_type::eof())) {
      *pptr() = traits_type::to_char_type(c);
      pbump(1);
    }
    return traits_type::not_eof(c);
  }
  int sync() override { return drain() ? 0 : -1; }

 private:
  bool drain() {
    if (error_) return false;
    const size_t pending = static_cast<size_t>(pptr() - pbase());
    if (pending && !write_all(fd_, pbase(), pending, error_)) return false;
    setp(data_.data(), data_.data() + data_.size());
    return true;
  }
  int fd_ = -1;
  int error_ = 0;
  std::vector<char> data_;
};

// The lines of a directory's marker file: the owner first, then the files it lists.
std::vector<std::string> marker_lines(const fs::path& dir) {
  std::ifstream in(dir / kOutputMarkerFile);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

// Whether `name` is a relative path a directory output may list: components separated by '/',
// none empty, "." or "..".
bool is_listable_name(const std::string& name) {
  if (name.empty() || name.front() == '/' || name.back() == '/') return false;
  size_t start = 0;
  while (true) {
    const size_t slash = name.find('/', start);
    const std::string part = name.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (part.empty() || part == "." || part == "..") return false;
    if (slash == std::string::npos) return true;
    start = slash + 1;
  }
}

// The folders a list of files implies ("a/b/c.tsv" → "a", "a/b"), parents first.
std::vector<std::string> implied_directories(const std::vector<std::string>& files) {
  std::vector<std::string> dirs;
  std::set<std::string> seen;
  for (const auto& name : files) {
    for (size_t slash = name.find('/'); slash != std::string::npos; slash = name.find('/', slash + 1)) {
      const std::string dir = name.substr(0, slash);
      if (seen.insert(dir).second) dirs.push_back(dir);
    }
  }
  return dirs;
}

// The entries of `dir` that its marker does not list (the marker itself aside), at any depth:
// a folder is listed when a listed file lies in it; a symbolic link never is.
std::vector<std::string> unlisted_entries(const fs::path& dir) {
  const auto lines = marker_lines(dir);
  std::vector<std::string> files;
  for (size_t i = 1; i < lines.size(); ++i) {
    if (is_listable_name(lines[i])) files.push_back(lines[i]);
  }
  const std::set<std::string> listed(files.begin(), files.end());
  const auto folders = implied_directories(files);
  const std::set<std::string> listed_dirs(folders.begin(), folders.end());
  std::vector<std::string> unlisted;
  std::vector<std::string> pending = {""};
  while (!pending.empty()) {
    const std::string prefix = pending.back();
    pending.pop_back();
    std::error_code ec;
    for (const auto& entry : fs::directory_iterator(prefix.empty() ? dir : dir / prefix, ec)) {
      const std::string name = (prefix.empty() ? "" : prefix + "/") + entry.path().filename().string();
      if (prefix.empty() && name == kOutputMarkerFile) continue;
      const fs::file_status status = entry.symlink_status(ec);
      if (fs::is_directory(status) && listed_dirs.count(name)) pending.push_back(name);
      else if (!fs::is_regular_file(status) || !listed.count(name)) unlisted.push_back(name);
    }
  }
  std::sort(unlisted.begin(), unlisted.end());
  return unlisted;
}

bool directory_is_empty(const fs::path& dir) {
  std::error_code ec;
  return fs::directory_iterator(dir, ec) == fs::directory_iterator();
}

// Removes the files `dir`'s marker lists (never through a symbolic link), the folders they
// imply once empty, the marker and `dir` itself; true when `dir` is gone.
bool remove_listed(const fs::path& dir) {
  const auto lines = marker_lines(dir);
  std::error_code ec;
  std::vector<std::string> files;
  for (size_t i = 1; i < lines.size(); ++i) {
    if (!is_listable_name(lines[i])) continue;
    bool through_link = false;
    for (size_t slash = lines[i].find('/'); slash != std::string::npos; slash = lines[i].find('/', slash + 1)) {
      if (!fs::is_directory(fs::symlink_status(dir / lines[i].substr(0, slash), ec))) through_link = true;
    }
    if (through_link) continue;
    files.push_back(lines[i]);
    fs::remove(dir / lines[i], ec);
  }
  const auto folders = implied_directories(files);
  for (auto it = folders.rbegin(); it != folders.rend(); ++it) {
    if (fs::is_directory(fs::symlink_status(dir / *it, ec))) fs::remove(dir / *it, ec);
  }
  fs::remove(dir / kOutputMarkerFile, ec);
  return fs::remove(dir, ec) && !ec;
}

std::string describe_owner(const std::string& owner) {
  return owner.empty() ? "carries no motionkit marker" : "was written by motionkit " + owner;
}

}  // namespace

std::string command_of(const std::string& command_line) {
  const std::string prefix = "motionkit ";
  if (command_line.rfind(prefix, 0) != 0) return "";
  const std::string rest = command_line.substr(prefix.size());
  return rest.substr(0, rest.find(' '));
}

std::string os_error_message(const fs::path& path, const std::string& what, int error) {
  return path.string() + ": " + what + ": " + std::strerror(error);
}

std::string output_owner(const fs::path& path) {
  std::error_code ec;
  const fs::file_status status = fs::symlink_status(path, ec);
  if (ec || !fs::exists(status)) return "";
  if (fs::is_directory(status)) {
    const auto lines = marker_lines(path);
    return lines.empty() ? "" : command_of(lines.front());
  }
  if (!fs::is_regular_file(status)) return "";
  char value[64];
  const ssize_t size = ::getxattr(path.c_str(), kMarkerAttribute, value, sizeof value);
  if (size > 0) return std::string(value, static_cast<size_t>(size));
  if (is_hdf5_file(path)) {
    try {
      return command_of(results_command_line(path));
    } catch (const Error&) {
      return "";
    }
  }
  return "";
}

void check_output_path(const fs::path& output, const std::vector<fs::path>& inputs, bool force,
                       const std::string& command, OutputKind kind) {
  if (output.empty()) throw InputError("the output path is empty; pass -o with a name");
  std::error_code ec;
  const fs::path target = fs::weakly_canonical(fs::absolute(output, ec), ec);
  const bool exists = fs::exists(fs::symlink_status(output, ec));
  for (const auto& input : inputs) {
    const fs::path source = fs::weakly_canonical(fs::absolute(input, ec), ec);
    if (target == source || (exists && fs::equivalent(output, input, ec))) {
      throw InputError(output.string() + ": the output is also an input; choose another -o");
    }
    if (kind == OutputKind::directory) {
      const fs::path inside = source.lexically_relative(target);
      if (!inside.empty() && *inside.begin() != "..") {
        throw InputError(output.string() + ": holds the input " + input.string() +
                         "; write the output to a directory of its own");
      }
    }
  }
  const std::string what = kind == OutputKind::directory ? "directory" : "file";
  if (exists) {
    const fs::file_status status = fs::symlink_status(output, ec);
    if (fs::is_symlink(status)) {
      throw InputError(output.string() + ": is a symbolic link; give the path it points to, or another name");
    }
    if (kind == OutputKind::file && fs::is_directory(status)) {
      throw InputError(output.string() + ": is a directory; -o takes a file name");
    }
    if (kind == OutputKind::file && !fs::is_regular_file(status)) {
      throw InputError(output.string() + ": exists and is not a regular file");
    }
    if (kind == OutputKind::directory && !fs::is_directory(status)) {
      throw InputError(output.string() + ": is a file; -o takes a directory");
    }
    const bool empty_directory = kind == OutputKind::directory && directory_is_empty(output);
    if (!empty_directory) {
      if (!force) throw InputError(output.string() + ": exists; pass --force to replace it");
      const std::string owner = output_owner(output);
      if (owner != command) {
        throw InputError(output.string() + ": exists and " + describe_owner(owner) +
                         "; --force replaces only an earlier output of motionkit " + command +
                         ": move it away or choose another -o");
      }
      if (kind == OutputKind::directory) {
        const auto unlisted = unlisted_entries(output);
        if (!unlisted.empty()) {
          throw InputError(output.string() + ": holds '" + unlisted.front() + "'" +
                           (unlisted.size() > 1 ? " and " + std::to_string(unlisted.size() - 1) + " more" : "") +
                           ", which motionkit " + command + " did not write; --force never replaces a " + what +
                           " holding other files: move them away or choose another -o");
        }
      }
    }
  }
  const fs::path parent = parent_of(output);
  if (!fs::is_directory(parent, ec)) {
    throw InputError(output.string() + ": folder " + parent.string() + " does not exist");
  }
}

struct OutputFile::Impl {
  fs::path path, temp;
  std::string command;
  int fd = -1;
  DescriptorBuffer buffer;
  std::ostream stream{&buffer};
  bool streamed = false, committed = false;

  void close_descriptor() {
    if (fd >= 0) ::close(fd);
    fd = -1;
  }
};

OutputFile::OutputFile(const fs::path& path, const std::string& command) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->command = command;
  for (int attempt = 0;; ++attempt) {
    impl_->temp = temporary_name(path);
    impl_->fd = ::open(impl_->temp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (impl_->fd >= 0) break;
    if (errno != EEXIST || attempt == 16) {
      throw IoError(os_error_message(path, "cannot create the temporary file " + impl_->temp.string(), errno));
    }
  }
  impl_->buffer.attach(impl_->fd);
}

OutputFile::~OutputFile() {
  if (!impl_ || impl_->committed) return;
  impl_->close_descriptor();
  ::unlink(impl_->temp.c_str());
}

const fs::path& OutputFile::path() const { return impl_->path; }
const fs::path& OutputFile::temp_path() const { return impl_->temp; }

std::ostream& OutputFile::stream() {
  impl_->streamed = true;
  return impl_->stream;
}

void OutputFile::commit() {
  Impl& f = *impl_;
  if (f.committed) throw Error("internal: " + f.path.string() + " committed twice");
  if (f.streamed) {
    f.stream.flush();
    if (f.buffer.error()) throw IoError(os_error_message(f.path, "writing " + f.temp.string() + " failed", f.buffer.error()));
    if (!f.stream) throw IoError(f.path.string() + ": writing " + f.temp.string() + " failed");
  }
  const int status = ::close(f.fd);
  const int error = errno;
  f.fd = -1;
  if (status != 0) throw IoError(os_error_message(f.path, "closing " + f.temp.string() + " failed", error));
  sync_file(f.temp, f.path, f.command);
  if (::rename(f.temp.c_str(), f.path.c_str()) != 0) {
    throw IoError(os_error_message(f.path, "cannot rename " + f.temp.string() + " into place", errno));
  }
  f.committed = true;
  sync_directory(parent_of(f.path), f.path);
}

struct OutputDirectory::Impl {
  fs::path path, temp;
  std::string command;
  std::vector<std::string> files;
  std::vector<std::string> directories;  // created under temp, parents first
  bool committed = false;
};

OutputDirectory::OutputDirectory(const fs::path& path, const std::string& command) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->command = command;
  for (int attempt = 0;; ++attempt) {
    impl_->temp = temporary_name(path);
    if (::mkdir(impl_->temp.c_str(), 0777) == 0) break;
    if (errno != EEXIST || attempt == 16) {
      throw IoError(os_error_message(path, "cannot create the temporary directory " + impl_->temp.string(), errno));
    }
  }
}

OutputDirectory::~OutputDirectory() {
  if (!impl_ || impl_->committed) return;
  std::error_code ec;
  for (const auto& name : impl_->files) fs::remove(impl_->temp / name, ec);
  for (auto it = impl_->directories.rbegin(); it != impl_->directories.rend(); ++it) fs::remove(impl_->temp / *it, ec);
  fs::remove(impl_->temp / kOutputMarkerFile, ec);
  fs::remove(impl_->temp, ec);
}

const fs::path& OutputDirectory::path() const { return impl_->path; }

void OutputDirectory::write_file(const std::string& name, std::string_view bytes) {
  Impl& d = *impl_;
  if (!is_listable_name(name) || name == kOutputMarkerFile) {
    throw Error("internal: '" + name + "' is not a file name for " + d.path.string());
  }
  for (size_t slash = name.find('/'); slash != std::string::npos; slash = name.find('/', slash + 1)) {
    const std::string dir = name.substr(0, slash);
    if (std::find(d.directories.begin(), d.directories.end(), dir) != d.directories.end()) continue;
    const fs::path folder = d.temp / dir;
    if (::mkdir(folder.c_str(), 0777) != 0) {
      throw IoError(os_error_message(d.path, "cannot create the folder " + folder.string(), errno));
    }
    d.directories.push_back(dir);
  }
  const fs::path file = d.temp / name;
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
  if (fd < 0) throw IoError(os_error_message(d.path, "cannot create " + file.string(), errno));
  d.files.push_back(name);
  int error = 0;
  const bool written = write_all(fd, bytes.data(), bytes.size(), error);
  if (written && ::fsync(fd) != 0) error = errno;
  if (::close(fd) != 0 && !error) error = errno;
  if (error) throw IoError(os_error_message(d.path, "writing " + file.string() + " failed", error));
}

void OutputDirectory::commit() {
  Impl& d = *impl_;
  if (d.committed) throw Error("internal: " + d.path.string() + " committed twice");
  std::string marker = "motionkit " + d.command + "\n";
  for (const auto& name : d.files) marker += name + "\n";
  {
    const fs::path file = d.temp / kOutputMarkerFile;
    const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0) throw IoError(os_error_message(d.path, "cannot create " + file.string(), errno));
    int error = 0;
    const bool written = write_all(fd, marker.data(), marker.size(), error);
    if (written && ::fsync(fd) != 0) error = errno;
    if (::close(fd) != 0 && !error) error = errno;
    if (error) throw IoError(os_error_message(d.path, "writing " + file.string() + " failed", error));
  }
  for (auto it = d.directories.rbegin(); it != d.directories.rend(); ++it) sync_directory(d.temp / *it, d.path);
  sync_directory(d.temp, d.path);
  std::error_code ec;
  const bool replacing = fs::exists(fs::symlink_status(d.path, ec)) && !directory_is_empty(d.path);
  fs::path old;  // where the replaced directory went
  if (!replacing) {
    if (::rename(d.temp.c_str(), d.path.c_str()) != 0) {
      throw IoError(os_error_message(d.path, "cannot rename " + d.temp.string() + " into place", errno));
    }
  } else if (::renameat2(AT_FDCWD, d.temp.c_str(), AT_FDCWD, d.path.c_str(), RENAME_EXCHANGE) == 0) {
    old = d.temp;
  } else {
    if (errno != EINVAL && errno != ENOSYS && errno != ENOTSUP) {
      throw IoError(os_error_message(d.path, "cannot exchange " + d.temp.string() + " with it", errno));
    }
    old = temporary_name(d.path);
    if (::rename(d.path.c_str(), old.c_str()) != 0) {
      throw IoError(os_error_message(d.path, "cannot rename it aside to " + old.string(), errno));
    }
    if (::rename(d.temp.c_str(), d.path.c_str()) != 0) {
      const int error = errno;
      ::rename(old.c_str(), d.path.c_str());
      throw IoError(os_error_message(d.path, "cannot rename " + d.temp.string() + " into place", error));
    }
  }
  d.committed = true;
  sync_directory(parent_of(d.path), d.path);
  if (old.empty()) return;
  // The replaced directory: check_output_path found only listed files in it; whatever came
  // since stays, under the temporary name.
  if (output_owner(old) != d.command || !unlisted_entries(old).empty() || !remove_listed(old)) {
    std::cerr << "warning: " << d.path.string() << ": the replaced output holds files motionkit " << d.command
              << " did not write; it is kept as " << old.string() << "\n";
  }
}

OutputLock::OutputLock(const fs::path& path)
    : lock_path_(parent_of(path) / ("." + bounded_file_name(path.filename().string() + ".lock"))) {
  // A file unlinked by its previous owner between our open and our flock is not the lock any
  // more: retry until the locked file is the one at lock_path_.
  for (int attempt = 0; attempt < 100; ++attempt) {
    const int fd = ::open(lock_path_.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
    if (fd < 0) throw IoError(os_error_message(lock_path_, "cannot create the output's lock file", errno));
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int error = errno;
      if (error != EWOULDBLOCK) {  // no flock here (ENOLCK, EOPNOTSUPP): not enforced
        ::close(fd);
        return;
      }
      char pid[32] = {};
      const ssize_t n = ::pread(fd, pid, sizeof pid - 1, 0);
      ::close(fd);
      std::string owner = n > 0 ? std::string(pid, static_cast<size_t>(n)) : "";
      while (!owner.empty() && (owner.back() == '\n' || owner.back() == ' ')) owner.pop_back();
      throw InputError(path.string() + ": another motionkit process" + (owner.empty() ? "" : " (pid " + owner + ")") +
                       " is writing it; wait for it to finish or choose another output");
    }
    // Only a lock file is reused: empty, or a pid and a line feed. Anything else is the user's.
    char held_text[32] = {};
    const ssize_t n = ::pread(fd, held_text, sizeof held_text - 1, 0);
    const std::string text = n > 0 ? std::string(held_text, static_cast<size_t>(n)) : "";
    if (n < 0 || n == sizeof held_text - 1 || text.find_first_not_of("0123456789\n") != std::string::npos) {
      ::close(fd);
      throw InputError(lock_path_.string() + ": exists and is not a motionkit lock file; move it away to write " +
                       path.string());
    }
    struct stat held {}, named {};
    if (::fstat(fd, &held) == 0 && ::stat(lock_path_.c_str(), &named) == 0 && held.st_ino == named.st_ino &&
        held.st_dev == named.st_dev) {
      const std::string pid = std::to_string(::getpid()) + "\n";
      // The pid is only for a refused process's message: a failed write changes nothing else.
      const bool written = ::ftruncate(fd, 0) == 0 && ::pwrite(fd, pid.data(), pid.size(), 0) > 0;
      (void)written;
      fd_ = fd;
      return;
    }
    ::close(fd);
  }
  throw IoError(lock_path_.string() + ": the output's lock file keeps being replaced");
}

OutputLock::~OutputLock() {
  if (fd_ < 0) return;
  ::unlink(lock_path_.c_str());  // while still held: a process waiting on it sees it replaced
  ::close(fd_);
}

size_t remove_stale_temporaries(const fs::path& path) {
  const std::string prefix = path.filename().string() + ".tmp-";
  size_t removed = 0;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(parent_of(path), ec)) {
    const std::string name = entry.path().filename().string();
    if (name.rfind(prefix, 0) != 0) continue;
    const std::string rest = name.substr(prefix.size());  // "<pid>-XXXXXX"
    const size_t dash = rest.find('-');
    if (dash == 0 || dash == std::string::npos || rest.size() != dash + 7 ||
        rest.find_first_not_of("0123456789") != dash) {
      continue;
    }
    const long pid = std::stol(rest.substr(0, dash));
    if (pid <= 0 || ::kill(static_cast<pid_t>(pid), 0) == 0 || errno != ESRCH) continue;
    if (fs::is_regular_file(fs::symlink_status(entry.path(), ec)) && fs::remove(entry.path(), ec)) ++removed;
  }
  return removed;
}

std::string bounded_file_name(const std::string& name, size_t max_bytes) {
  if (max_bytes < 24) throw Error("internal: bounded_file_name needs at least 24 bytes");
  if (name.size() <= max_bytes) return name;
  uint64_t hash = 1469598103934665603ull;  // 64-bit FNV-1a
  for (unsigned char c : name) hash = (hash ^ c) * 1099511628211ull;
  char digits[17];
  std::snprintf(digits, sizeof digits, "%016llx", static_cast<unsigned long long>(hash));
  size_t keep = max_bytes - 17;
  while (keep > 0 && (static_cast<unsigned char>(name[keep]) & 0xC0) == 0x80) --keep;  // not inside a UTF-8 character
  return name.substr(0, keep) + "-" + digits;
}

}  // namespace motionkit
