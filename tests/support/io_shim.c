/* A preloaded library (LD_PRELOAD) for the output tests: it records the calls that make an
 * output durable and injects the faults of a full disk, in any program and in every library
 * it uses (HDF5, libstdc++, our own writers).
 *
 *   MOTIONKIT_SHIM_LOG=FILE      appends one line per call: "fsync PATH", "fdatasync PATH",
 *                                "rename FROM TO" (rename, renameat, renameat2).
 *   MOTIONKIT_SHIM_DIR=DIR       the faults below apply to files under DIR only.
 *   MOTIONKIT_SHIM_ENOSPC=N      write, pwrite and writev to those files fail with ENOSPC
 *                                once N bytes have been written to them in all.
 *   MOTIONKIT_SHIM_FSYNC_EIO=1   fsync and fdatasync of those files fail with EIO.
 *   MOTIONKIT_SHIM_TRUNCATE_READ=K:N  the K-th read (read, pread, pread64; counted over those
 *                                files, from 1) truncates its file to N bytes first: a file
 *                                cut short while it is read (a recorder still writing it,
 *                                an interrupted copy).
 *
 * Paths are those of /proc/self/fd/N. The log is written with the raw system call, so it does
 * not go through the interposed write. */
#define _GNU_SOURCE
#include <dlfcn.h>
#include <errno.h>
#include <fcntl.h>
#include <stdarg.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/syscall.h>
#include <sys/uio.h>
#include <unistd.h>

static long long written_total = 0;

static void fd_path(int fd, char* out, size_t size) {
  char link[64];
  snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
  ssize_t n = readlink(link, out, size - 1);
  out[n < 0 ? 0 : n] = '\0';
}

static void log_line(const char* format, ...) {
  const char* file = getenv("MOTIONKIT_SHIM_LOG");
  if (!file) return;
  char line[8192];
  va_list args;
  va_start(args, format);
  int n = vsnprintf(line, sizeof line - 1, format, args);
  va_end(args);
  if (n < 0) return;
  if ((size_t)n > sizeof line - 2) n = (int)sizeof line - 2;
  line[n++] = '\n';
  int fd = (int)syscall(SYS_openat, AT_FDCWD, file, O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) return;
  syscall(SYS_write, fd, line, (size_t)n);
  syscall(SYS_close, fd);
}

static void absolute(const char* path, char* out, size_t size) {
  if (path[0] == '/') {
    snprintf(out, size, "%s", path);
    return;
  }
  char cwd[4096];
  if (!getcwd(cwd, sizeof cwd)) cwd[0] = '\0';
  snprintf(out, size, "%s/%s", cwd, path);
}

static int under_fault_dir(int fd) {
  const char* dir = getenv("MOTIONKIT_SHIM_DIR");
  if (!dir) return 0;
  char path[4096];
  fd_path(fd, path, sizeof path);
  return strncmp(path, dir, strlen(dir)) == 0;
}

/* Whether a write of `size` bytes to `fd` must fail; counts the bytes of those that do not. */
static int full(int fd, size_t size) {
  const char* limit = getenv("MOTIONKIT_SHIM_ENOSPC");
  if (!limit || !under_fault_dir(fd)) return 0;
  if (written_total + (long long)size > atoll(limit)) {
    errno = ENOSPC;
    return 1;
  }
  written_total += (long long)size;
  return 0;
}

ssize_t write(int fd, const void* data, size_t size) {
  static ssize_t (*next)(int, const void*, size_t);
  if (!next) next = (ssize_t(*)(int, const void*, size_t))dlsym(RTLD_NEXT, "write");
  if (full(fd, size)) return -1;
  return next(fd, data, size);
}

ssize_t pwrite(int fd, const void* data, size_t size, off_t offset) {
  static ssize_t (*next)(int, const void*, size_t, off_t);
  if (!next) next = (ssize_t(*)(int, const void*, size_t, off_t))dlsym(RTLD_NEXT, "pwrite");
  if (full(fd, size)) return -1;
  return next(fd, data, size, offset);
}

ssize_t pwrite64(int fd, const void* data, size_t size, off_t offset) {
  static ssize_t (*next)(int, const void*, size_t, off_t);
  if (!next) next = (ssize_t(*)(int, const void*, size_t, off_t))dlsym(RTLD_NEXT, "pwrite64");
  if (full(fd, size)) return -1;
  return next(fd, data, size, offset);
}

ssize_t writev(int fd, const struct iovec* iov, int count) {
  static ssize_t (*next)(int, const struct iovec*, int);
  if (!next) next = (ssize_t(*)(int, const struct iovec*, int))dlsym(RTLD_NEXT, "writev");
  size_t size = 0;
  for (int i = 0; i < count; ++i) size += iov[i].iov_len;
  if (full(fd, size)) return -1;
  return next(fd, iov, count);
}

/* Truncates the file of `fd` as MOTIONKIT_SHIM_TRUNCATE_READ says when this is the K-th read
 * of the fault directory's files. */
static void truncate_on_read(int fd) {
  const char* rule = getenv("MOTIONKIT_SHIM_TRUNCATE_READ");
  if (!rule || !under_fault_dir(fd)) return;
  static long long reads = 0;
  long long k = 0, size = 0;
  if (sscanf(rule, "%lld:%lld", &k, &size) != 2 || ++reads != k) return;
  char path[4096];
  fd_path(fd, path, sizeof path);
  log_line("truncate %s %lld", path, size);
  syscall(SYS_truncate, path, (off_t)size);
}

ssize_t read(int fd, void* data, size_t size) {
  static ssize_t (*next)(int, void*, size_t);
  if (!next) next = (ssize_t(*)(int, void*, size_t))dlsym(RTLD_NEXT, "read");
  truncate_on_read(fd);
  return next(fd, data, size);
}

ssize_t pread(int fd, void* data, size_t size, off_t offset) {
  static ssize_t (*next)(int, void*, size_t, off_t);
  if (!next) next = (ssize_t(*)(int, void*, size_t, off_t))dlsym(RTLD_NEXT, "pread");
  truncate_on_read(fd);
  return next(fd, data, size, offset);
}

ssize_t pread64(int fd, void* data, size_t size, off_t offset) {
  static ssize_t (*next)(int, void*, size_t, off_t);
  if (!next) next = (ssize_t(*)(int, void*, size_t, off_t))dlsym(RTLD_NEXT, "pread64");
  truncate_on_read(fd);
  return next(fd, data, size, offset);
}

static int sync_call(const char* name, int fd) {
  char path[4096];
  fd_path(fd, path, sizeof path);
  log_line("%s %s", name, path);
  if (getenv("MOTIONKIT_SHIM_FSYNC_EIO") && under_fault_dir(fd)) {
    errno = EIO;
    return -1;
  }
  int (*next)(int) = (int (*)(int))dlsym(RTLD_NEXT, name);
  return next(fd);
}

int fsync(int fd) { return sync_call("fsync", fd); }
int fdatasync(int fd) { return sync_call("fdatasync", fd); }

static void log_rename(const char* from, const char* to) {
  char a[4096], b[4096];
  absolute(from, a, sizeof a);
  absolute(to, b, sizeof b);
  log_line("rename %s %s", a, b);
}

int rename(const char* from, const char* to) {
  static int (*next)(const char*, const char*);
  if (!next) next = (int (*)(const char*, const char*))dlsym(RTLD_NEXT, "rename");
  log_rename(from, to);
  return next(from, to);
}

int renameat(int from_dir, const char* from, int to_dir, const char* to) {
  static int (*next)(int, const char*, int, const char*);
  if (!next) next = (int (*)(int, const char*, int, const char*))dlsym(RTLD_NEXT, "renameat");
  log_rename(from, to);
  return next(from_dir, from, to_dir, to);
}

int renameat2(int from_dir, const char* from, int to_dir, const char* to, unsigned flags) {
  static int (*next)(int, const char*, int, const char*, unsigned);
  if (!next) next = (int (*)(int, const char*, int, const char*, unsigned))dlsym(RTLD_NEXT, "renameat2");
  log_rename(from, to);
  return next(from_dir, from, to_dir, to, flags);
}
