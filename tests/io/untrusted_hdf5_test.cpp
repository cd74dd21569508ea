// A results file given as input is checked before anything is read from it
// (docs/reliability.md, "Untrusted HDF5 input"): each case below is a valid file changed with
// the HDF5 C API in one way a mutation fuzzer found, and must be refused with
// "<file>: <object path>: <rule>".

#include <hdf5.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <thread>
#include <chrono>
#include <functional>
#include <set>
#include <string>

#include "motionkit/core/error.hpp"
#include "motionkit/io/reader.hpp"
#include "motionkit/io/results.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::TempDir;

Trial trial_of(const std::string& subject, const std::string& id, double offset) {
  Trial t;
  t.subject = subject;
  t.id = id;
  t.t = Eigen::VectorXd::LinSpaced(20, 0.0, 0.19);
  t.positions = Eigen::MatrixXd(20, 2);
  for (int i = 0; i < 20; ++i) t.positions.row(i) << offset + 0.01 * i, -0.5 * i;
  t.unit = "mm";
  t.source_file = "in.csv";
  t.source_columns = "t=time,x=X,y=Y";
  t.metadata["target_width"] = 0.02;
  t.metadata["condition"] = std::string("hard");
  return t;
}

std::vector<Trial> sample_trials() {
  return {trial_of("S1", "T1", 0), trial_of("S1", "T2", 1), trial_of("S2", "T1", 2)};
}

// A valid results file of sample_trials() at `path`.
void write_valid(const std::filesystem::path& path) {
  ResultsWriter w(path, {"motionkit", "motionkit import in.csv -o out.h5", "{}"});
  for (const auto& t : sample_trials()) w.write_trial(t);
  w.commit();
}

// A valid file at dir/name, then changed by `change` (given the file open read-write).
std::filesystem::path crafted(const TempDir& dir, const std::string& name, const std::function<void(hid_t)>& change) {
  const auto path = dir / name;
  write_valid(path);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  EXPECT_GE(file, 0);
  change(file);
  EXPECT_GE(H5Fclose(file), 0);
  return path;
}

// The InputError message read_input gives for `path`, or "" when it reads.
std::string input_error(const std::filesystem::path& path) {
  try {
    read_input(path, {});
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

// How `motionkit info <path>` ended in a child process: "exit N", "signal N" or "hang" (still
// running after `timeout`, then killed). Sanitizers let signals through; no core file.
std::string run_info(const std::filesystem::path& path, std::chrono::seconds timeout) {
  const pid_t pid = fork();
  if (pid == 0) {
    const rlimit no_core{0, 0};
    setrlimit(RLIMIT_CORE, &no_core);
    setenv("ASAN_OPTIONS", "handle_segv=0:handle_sigbus=0:handle_abort=0:detect_leaks=0", 1);
    if (!freopen("/dev/null", "w", stdout) || !freopen("/dev/null", "w", stderr)) _exit(126);
    execl(MOTIONKIT_BINARY, MOTIONKIT_BINARY, "info", path.c_str(), static_cast<char*>(nullptr));
    _exit(127);
  }
  if (pid < 0) return "fork failed";
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  int status = 0;
  while (waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      kill(pid, SIGKILL);
      waitpid(pid, &status, 0);
      return "hang";
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  if (WIFSIGNALED(status)) return "signal " + std::to_string(WTERMSIG(status));
  return "exit " + std::to_string(WEXITSTATUS(status));
}

hid_t open_group(hid_t file, const char* path) { return H5Gopen2(file, path, H5P_DEFAULT); }

void write_doubles(hid_t parent, const char* name, int rank, const hsize_t* dims) {
  const hid_t space = H5Screate_simple(rank, dims, nullptr);
  const hid_t set = H5Dcreate2(parent, name, H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
  ASSERT_GE(set, 0);
  H5Dclose(set);
  H5Sclose(space);
}

TEST(UntrustedHdf5, AValidFileReadsAsWritten) {
  TempDir dir;
  const auto path = dir / "valid.h5";
  write_valid(path);
  const ReadResult back = read_input(path, {});
  ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
  const auto want = sample_trials();
  ASSERT_EQ(back.trials.size(), want.size());
  for (size_t i = 0; i < want.size(); ++i) {
    EXPECT_EQ(back.trials[i].subject, want[i].subject);
    EXPECT_EQ(back.trials[i].id, want[i].id);
    EXPECT_EQ(back.trials[i].t, want[i].t);
    EXPECT_EQ(back.trials[i].positions, want[i].positions);
    EXPECT_EQ(back.trials[i].unit, want[i].unit);
    EXPECT_EQ(back.trials[i].metadata, want[i].metadata);
  }
  EXPECT_EQ(inspect_results(path).trials.size(), 3u);
}

TEST(UntrustedHdf5, AFileChangedAfterItPassedIsCheckedAgain) {
  // A file that passed is not walked again in the process, unless it changed since.
  TempDir dir;
  const auto path = dir / "changed.h5";
  write_valid(path);
  EXPECT_EQ(read_input(path, {}).trials.size(), 3u);
  EXPECT_EQ(read_input(path, {}).trials.size(), 3u);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  ASSERT_GE(file, 0);
  H5Lcreate_external("other.h5", "/x", file, "/subjects/S1/trials/T3", H5P_DEFAULT, H5P_DEFAULT);
  H5Fclose(file);
  EXPECT_EQ(input_error(path), path.string() +
                                   ": /subjects/S1/trials/T3: external link to 'other.h5:/x'; links to other files "
                                   "are never followed");
}

TEST(UntrustedHdf5, ASoftLinkLeavingItsGroupIsRefused) {
  TempDir dir;
  const auto absolute = crafted(dir, "absolute.h5", [](hid_t file) {
    H5Lcreate_soft("/subjects/S2/trials/T1", file, "/subjects/S1/trials/T9", H5P_DEFAULT, H5P_DEFAULT);
  });
  EXPECT_EQ(input_error(absolute), absolute.string() +
                                       ": /subjects/S1/trials/T9: soft link to '/subjects/S2/trials/T1' leaves its "
                                       "group; soft links are never followed out of it");
  const auto up = crafted(dir, "up.h5", [](hid_t file) {
    H5Lcreate_soft("../../S2/trials/T1", file, "/subjects/S1/trials/T9", H5P_DEFAULT, H5P_DEFAULT);
  });
  EXPECT_EQ(input_error(up), up.string() +
                                 ": /subjects/S1/trials/T9: soft link to '../../S2/trials/T1' leaves its group; "
                                 "soft links are never followed out of it");
  const auto dangling = crafted(dir, "dangling.h5", [](hid_t file) {
    H5Lcreate_soft("T7", file, "/subjects/S1/trials/T9", H5P_DEFAULT, H5P_DEFAULT);
  });
  EXPECT_EQ(input_error(dangling), dangling.string() + ": /subjects/S1/trials/T9: soft link to 'T7' does not resolve");
}

TEST(UntrustedHdf5, ASoftLinkInsideItsGroupIsRead) {
  TempDir dir;
  const auto path = crafted(dir, "inside.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    H5Lmove(trial, "t", trial, "times", H5P_DEFAULT, H5P_DEFAULT);
    H5Lcreate_soft("times", trial, "t", H5P_DEFAULT, H5P_DEFAULT);
    H5Gclose(trial);
  });
  const ReadResult back = read_input(path, {});
  ASSERT_TRUE(back.failures.empty()) << back.failures.front().message;
  ASSERT_EQ(back.trials.size(), 3u);
  EXPECT_EQ(back.trials[0].t, sample_trials()[0].t);
}

TEST(UntrustedHdf5, AnExternalLinkIsRefusedAndNotFollowed) {
  TempDir dir;
  write_valid(dir / "other.h5");
  const auto path = crafted(dir, "external.h5", [](hid_t file) {
    H5Lcreate_external("other.h5", "/subjects/S1/trials/T1", file, "/subjects/S1/trials/T3", H5P_DEFAULT, H5P_DEFAULT);
  });
  EXPECT_EQ(input_error(path), path.string() +
                                   ": /subjects/S1/trials/T3: external link to 'other.h5:/subjects/S1/trials/T1'; "
                                   "links to other files are never followed");
}

TEST(UntrustedHdf5, TrialsAsADatasetIsAnErrorNotZeroTrials) {
  TempDir dir;
  const auto path = crafted(dir, "trials.h5", [](hid_t file) {
    const hid_t subject = open_group(file, "/subjects/S2");
    H5Ldelete(subject, "trials", H5P_DEFAULT);
    const hsize_t n = 3;
    write_doubles(subject, "trials", 1, &n);
    H5Gclose(subject);
  });
  const std::string want = path.string() + ": /subjects/S2/trials: is a dataset; the layout needs a group here";
  EXPECT_EQ(input_error(path), want);
  try {
    inspect_results(path);
    ADD_FAILURE() << "inspect_results read the file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.what(), want);
  }
}

TEST(UntrustedHdf5, SubjectsAsADatasetIsRefused) {
  TempDir dir;
  const auto path = crafted(dir, "subjects.h5", [](hid_t file) {
    H5Ldelete(file, "subjects", H5P_DEFAULT);
    const hsize_t n = 2;
    write_doubles(file, "subjects", 1, &n);
  });
  EXPECT_EQ(input_error(path), path.string() + ": /subjects: is a dataset; the layout needs a group here");
}

TEST(UntrustedHdf5, DimensionsLargerThanTheFileAreRefusedBeforeAllocating) {
  TempDir dir;
  const auto path = crafted(dir, "huge.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T2");
    H5Ldelete(trial, "raw", H5P_DEFAULT);
    const hsize_t dims[2] = {hsize_t{1} << 40, 3};
    write_doubles(trial, "raw", 2, dims);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(path), path.string() +
                                   ": /subjects/S1/trials/T2/raw: dimensions 1099511627776 x 3 of 8-byte elements "
                                   "need more than the file's " +
                                   std::to_string(std::filesystem::file_size(path)) + " bytes");
}

TEST(UntrustedHdf5, VariableLengthDataWhereAFixedTypeIsExpectedIsRefused) {
  TempDir dir;
  const auto string = crafted(dir, "vlstring.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    H5Ldelete(trial, "t", H5P_DEFAULT);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hsize_t n = 2;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t set = H5Dcreate2(trial, "t", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    const char* values[2] = {"0.0", "0.1"};
    H5Dwrite(set, type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
    H5Dclose(set);
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(string), string.string() +
                                     ": /subjects/S1/trials/T1/t: variable-length string; motionkit datasets hold "
                                     "fixed-length strings");
  const auto sequence = crafted(dir, "vlseq.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    H5Ldelete(trial, "raw", H5P_DEFAULT);
    const hid_t type = H5Tvlen_create(H5T_IEEE_F64LE);
    const hsize_t n = 20;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t set = H5Dcreate2(trial, "raw", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    H5Dclose(set);
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(sequence), sequence.string() +
                                       ": /subjects/S1/trials/T1/raw: variable-length sequence type; datasets are "
                                       "numbers, fixed-length strings or tables");
  const auto attribute = crafted(dir, "vlattr.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S2/trials/T1");
    H5Adelete(trial, "unit");
    const hid_t type = H5Tvlen_create(H5T_NATIVE_INT);
    const hid_t space = H5Screate(H5S_SCALAR);
    H5Aclose(H5Acreate2(trial, "unit", type, space, H5P_DEFAULT, H5P_DEFAULT));
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(attribute), attribute.string() +
                                        ": /subjects/S2/trials/T1: attribute 'unit': variable-length sequence type; "
                                        "attributes are numbers or strings");
}

TEST(UntrustedHdf5, TypesTheReaderDoesNotConvertAreRefused) {
  TempDir dir;
  const auto opaque = crafted(dir, "opaque.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    const hid_t type = H5Tcreate(H5T_OPAQUE, 4);
    const hsize_t n = 2;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    H5Dclose(H5Dcreate2(trial, "blob", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(opaque), opaque.string() +
                                     ": /subjects/S1/trials/T1/blob: opaque type; datasets are numbers, fixed-length "
                                     "strings or tables");
  const auto column = crafted(dir, "column.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    const hid_t text = H5Tcopy(H5T_C_S1);
    H5Tset_size(text, H5T_VARIABLE);
    const hid_t type = H5Tcreate(H5T_COMPOUND, 8 + sizeof(char*));
    H5Tinsert(type, "onset_t", 0, H5T_IEEE_F64LE);
    H5Tinsert(type, "method", 8, text);
    const hsize_t n = 0;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    H5Dclose(H5Dcreate2(trial, "movements", type, space, H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT));
    H5Sclose(space);
    H5Tclose(type);
    H5Tclose(text);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(column), column.string() +
                                     ": /subjects/S1/trials/T1/movements: column 'method': variable-length string; "
                                     "table columns hold fixed-length strings");
  const auto filtered = crafted(dir, "deflate.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    const hsize_t n = 20;
    const hid_t create = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_chunk(create, 1, &n);
    H5Pset_deflate(create, 6);
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    H5Dclose(H5Dcreate2(trial, "extra", H5T_IEEE_F64LE, space, H5P_DEFAULT, create, H5P_DEFAULT));
    H5Sclose(space);
    H5Pclose(create);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(filtered), filtered.string() +
                                       ": /subjects/S1/trials/T1/extra: filter 'deflate' (id 1); motionkit datasets "
                                       "are stored without filters");
}

TEST(UntrustedHdf5, GlobalHeapObjectSizesAreCheckedBeforeHdf5ReadsThem) {
  // HDF5 1.10.8 decodes a global heap collection trusting each object's size: one too large
  // sends it past the collection (a segfault at `format`, the first string read).
  TempDir dir;
  const auto path = dir / "heap.h5";
  write_valid(path);
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  const size_t collection = bytes.find(std::string("GCOL\x01\0\0\0", 8));
  ASSERT_NE(collection, std::string::npos);
  const size_t object = collection + 16;
  const unsigned index = static_cast<unsigned char>(bytes[object]) | static_cast<unsigned char>(bytes[object + 1]) << 8;
  bytes[object + 13] = '\x01';  // size += 2^40
  std::uint64_t size = 0;
  for (int i = 7; i >= 0; --i) size = size << 8 | static_cast<unsigned char>(bytes[object + 8 + i]);
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  EXPECT_EQ(input_error(path), path.string() + ": global heap collection at byte " + std::to_string(collection) +
                                   ": object " + std::to_string(index) + " at byte " + std::to_string(object) + " of " +
                                   std::to_string(size) + " bytes overruns the collection");
}

// The file at `path` as bytes, and back.
std::string file_bytes(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}
void write_bytes(const std::filesystem::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

void put_u64(std::string& bytes, size_t at, std::uint64_t value) {
  for (int i = 0; i < 8; ++i) bytes[at + i] = static_cast<char>(value >> (8 * i));
}

TEST(UntrustedHdf5, ALocalHeapsDataSegmentMustLieInsideTheFile) {
  // A group's local heap whose data segment is stored apart from its prefix: HDF5 1.10.8's
  // metadata cache allocates the declared size before reading it (0xffffffffffffff58 bytes in
  // the fuzz finding fuzz/regressions/mat/crash-938b866b…). The root group's heap (named by the
  // superblock and the root's symbol table message) and the last group's (named by its symbol
  // table message only); with reserved bytes HDF5 does not read made non-zero.
  for (const bool root : {true, false}) {
    TempDir dir;
    const auto path = dir / "heap.h5";
    write_valid(path);
    std::string bytes = file_bytes(path);
    const std::string signature("HEAP\0\0\0\0", 8);
    const size_t heap = root ? bytes.find(signature) : bytes.rfind(signature);
    ASSERT_NE(heap, std::string::npos);
    ASSERT_NE(bytes.find(signature), bytes.rfind(signature)) << "one group only";
    bytes[heap + 5] = '\x01';                        // reserved
    put_u64(bytes, heap + 8, 0xffffffffffffff58ULL);  // data segment size
    put_u64(bytes, heap + 24, 96);                    // data segment address, apart from the prefix
    write_bytes(path, bytes);
    EXPECT_EQ(input_error(path), path.string() + ": local heap at byte " + std::to_string(heap) +
                                     ": data segment of 18446744073709551448 bytes at 96 runs past the end of the "
                                     "file (" + std::to_string(bytes.size()) + " bytes)")
        << (root ? "root group" : "last group");
  }
}

// A valid file whose root local heap declares a data segment of ≈ 2^64 bytes stored apart.
std::filesystem::path with_huge_local_heap(const TempDir& dir, const std::string& name) {
  const auto path = dir / name;
  write_valid(path);
  std::string bytes = file_bytes(path);
  const size_t heap = bytes.find(std::string("HEAP\0\0\0\0", 8));
  put_u64(bytes, heap + 8, 0xffffffffffffff58ULL);
  put_u64(bytes, heap + 24, 96);
  write_bytes(path, bytes);
  return path;
}

// The InputError message of opening `path` with a ResultsReader in this process.
std::string reader_error(const std::filesystem::path& path) {
  try {
    ResultsReader reader(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(UntrustedHdf5, FilesCheckedInChildProcessesFailWithTheFirstFailingFilesMessage) {
  TempDir dir;
  const auto good = dir / "good.h5";
  write_valid(good);
  const auto bad1 = with_huge_local_heap(dir, "bad1.h5");
  const auto bad2 = dir / "bad2.h5";
  {
    std::ofstream out(bad2);
    out << "not HDF5\n";
  }
  for (unsigned processes : {1u, 2u, 8u}) {
    try {
      check_results_files({good, bad2, bad1}, processes);
      ADD_FAILURE() << "no error with " << processes << " processes";
    } catch (const InputError& e) {
      EXPECT_EQ(std::string(e.what()), reader_error(bad2)) << processes << " processes";
    }
  }
  try {
    check_results_files({good, bad1}, 2);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_EQ(std::string(e.what()), reader_error(bad1));
    EXPECT_NE(std::string(e.what()).find("local heap at byte"), std::string::npos) << e.what();
  }
}

TEST(UntrustedHdf5, AFileThatPassedInAChildIsNotCheckedAgainUntilItChanges) {
  TempDir dir;
  const auto path = dir / "checked.h5";
  write_valid(path);
  const auto written = std::filesystem::last_write_time(path);
  check_results_files({path}, 2);
  // Changed after the check to something the check refuses but HDF5 reads (a trial's link name
  // with a control character), with the same size and modification time: this process goes by
  // the child's verdict and reads it unchecked.
  std::string bytes = file_bytes(path);
  const size_t name = bytes.find(std::string("T1\0\0\0\0\0\0T2\0", 11));  // S1's trials group's heap
  ASSERT_NE(name, std::string::npos);
  bytes[name + 9] = '\x01';
  write_bytes(path, bytes);
  std::filesystem::last_write_time(path, written);
  EXPECT_EQ(input_error(path), "");
  // Its modification time changed: checked again, and refused (the renamed link is out of its
  // B-tree's order, so the check stops at the object it can no longer look up).
  std::filesystem::last_write_time(path, written + std::chrono::seconds(2));
  EXPECT_EQ(input_error(path), path.string() + ": /subjects/S1/trials/T1: object cannot be read (damaged object header)");
}

TEST(UntrustedHdf5, ALocalHeapsFreeListMustEndInsideItsSegment) {
  // HDF5 1.10.8 follows a local heap's free list allocating a node per block: a block that
  // points back at itself never ends (out of memory; the fuzz finding fuzz/regressions/mat/oom-4e193f0e…).
  TempDir dir;
  const auto path = dir / "heap.h5";
  write_valid(path);
  std::string bytes = file_bytes(path);
  const size_t heap = bytes.find(std::string("HEAP\0\0\0\0", 8));
  ASSERT_NE(heap, std::string::npos);
  auto u64_at = [&](size_t at) {
    std::uint64_t v = 0;
    for (int i = 7; i >= 0; --i) v = v << 8 | static_cast<unsigned char>(bytes[at + i]);
    return v;
  };
  const std::uint64_t free_block = u64_at(heap + 16);
  ASSERT_NE(free_block, 1u) << "the written root heap has no free block to change";
  ASSERT_EQ(u64_at(heap + 24), heap + 32) << "the root heap's data follow its prefix";
  put_u64(bytes, heap + 32 + free_block, free_block);  // next: the block itself
  write_bytes(path, bytes);
  EXPECT_EQ(input_error(path), path.string() + ": local heap at byte " + std::to_string(heap) +
                                   ": free list comes back to the block at offset " + std::to_string(free_block) +
                                   " (a cycle)");
}

TEST(UntrustedHdf5, DataThatSpellALocalHeapAreNotTakenForOne) {
  // A channel whose values are the bytes of a local heap prefix with a data segment of 2^62
  // bytes: no symbol table names it, so the file reads.
  TempDir dir;
  const auto path = dir / "data.h5";
  Trial t = trial_of("S1", "T1", 0);
  Channel c;
  c.name = "bytes";
  c.values = Eigen::VectorXd::Zero(20);
  const std::uint64_t words[] = {0x0000000050414548ULL, std::uint64_t{1} << 62, 1, 4096};  // "HEAP", v0
  for (int i = 0; i < 4; ++i) std::memcpy(&c.values[i], &words[i], 8);
  t.channels.push_back(c);
  {
    ResultsWriter w(path, {"motionkit", "motionkit import in.csv -o out.h5", "{}"});
    w.write_trial(t);
    w.commit();
  }
  ASSERT_NE(file_bytes(path).find(std::string("HEAP\0\0\0\0", 8) + std::string("\0\0\0\0\0\0\0\x40", 8)),
            std::string::npos);
  EXPECT_EQ(input_error(path), "");
  const ReadResult read = read_input(path, {});
  ASSERT_EQ(read.trials.size(), 1u);
  ASSERT_EQ(read.trials[0].channels.size(), 1u);
  EXPECT_EQ(std::memcmp(read.trials[0].channels[0].values.data(), c.values.data(), 20 * sizeof(double)), 0);
}

TEST(UntrustedHdf5, ADamagedAttributeNoReaderReadsIsNotDecoded) {
  // An attribute message of a dataset whose datatype size runs past the message: HDF5 1.10.8
  // fails to decode it and then segfaults in H5A__close when the file is closed. No reader
  // reads a dataset's attributes, so the checks leave them undecoded and the file reads.
  TempDir dir;
  const auto path = crafted(dir, "attribute.h5", [](hid_t file) {
    const hid_t set = H5Dopen2(file, "/subjects/S1/trials/T1/t", H5P_DEFAULT);
    const hid_t space = H5Screate(H5S_SCALAR);
    const hid_t attr = H5Acreate2(set, "rejected_small", H5T_IEEE_F64LE, space, H5P_DEFAULT, H5P_DEFAULT);
    const double zero = 0;
    H5Awrite(attr, H5T_NATIVE_DOUBLE, &zero);
    H5Aclose(attr);
    H5Sclose(space);
    H5Dclose(set);
  });
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    bytes.assign(std::istreambuf_iterator<char>(in), {});
  }
  // Version 1 attribute message: version, reserved, name size (2), datatype size (2), ..., name.
  const size_t name = bytes.find("rejected_small");
  ASSERT_NE(name, std::string::npos);
  ASSERT_EQ(bytes[name - 8], '\x01');
  bytes[name - 3] = '\x40';  // datatype size += 0x4000
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out << bytes;
  }
  const ReadResult back = read_input(path, {});
  EXPECT_TRUE(back.failures.empty());
  EXPECT_EQ(back.trials.size(), 3u);
  EXPECT_EQ(run_info(path, std::chrono::seconds(60)), "exit 0");
}


// Where the value of each version 1 attribute message named `name` starts (name, datatype and
// dataspace padded to 8 bytes after the 8-byte message head).
std::vector<size_t> attribute_values(const std::string& bytes, const std::string& name) {
  std::vector<size_t> out;
  for (size_t at = bytes.find(name + '\0'); at != std::string::npos; at = bytes.find(name + '\0', at + 1)) {
    const size_t head = at - 8;
    if (bytes[head] != '\x01') continue;
    auto u16 = [&](size_t i) { return static_cast<unsigned char>(bytes[i]) | static_cast<unsigned char>(bytes[i + 1]) << 8; };
    auto pad = [](size_t n) { return (n + 7) / 8 * 8; };
    out.push_back(head + 8 + pad(u16(head + 2)) + pad(u16(head + 4)) + pad(u16(head + 6)));
  }
  return out;
}

TEST(UntrustedHdf5, AVariableLengthValueMustFitItsGlobalHeapObject) {
  // HDF5 1.10.8 allocates and clears the length a variable-length value claims before it reads
  // the heap object (0xfffffffe: about 4 GiB, tens of seconds), and indexes a collection's
  // objects unchecked.
  TempDir dir;
  const auto length = dir / "length.h5";
  write_valid(length);
  std::string bytes = file_bytes(length);
  const auto units = attribute_values(bytes, "unit");
  ASSERT_EQ(units.size(), 3u);
  for (size_t at : units) bytes.replace(at, 4, "\xfe\xff\xff\xff");
  write_bytes(length, bytes);
  EXPECT_EQ(input_error(length), length.string() +
                                     ": /subjects/S1/trials/T1: attribute 'unit': variable-length value of length "
                                     "4294967294 (1-byte elements) in a global heap object of 2 bytes");
  const auto index = dir / "index.h5";
  write_valid(index);
  bytes = file_bytes(index);
  std::uint64_t collection = 0;
  for (size_t at : attribute_values(bytes, "unit")) {
    bytes.replace(at + 12, 4, "\xe7\x03\0\0", 4);  // object 999
    for (int i = 7; i >= 0; --i) collection = collection << 8 | static_cast<unsigned char>(bytes[at + 4 + i]);
  }
  write_bytes(index, bytes);
  EXPECT_EQ(input_error(index), index.string() +
                                    ": /subjects/S1/trials/T1: attribute 'unit': variable-length value points to no "
                                    "global heap object (collection at byte " +
                                    std::to_string(collection) + ", object 999)");
}

TEST(UntrustedHdf5, AVariableLengthBaseTypeMustFitItsGlobalHeapObject) {
  // A string attribute whose character type claims 2^24 bytes: HDF5 1.10.8 allocates and
  // clears length × that before it reads the heap object.
  TempDir dir;
  const auto path = dir / "base.h5";
  write_valid(path);
  std::string bytes = file_bytes(path);
  for (size_t at = bytes.find(std::string("unit\0", 5)); at != std::string::npos;
       at = bytes.find(std::string("unit\0", 5), at + 1)) {
    if (bytes[at - 8] != '\x01') continue;
    bytes[at + 8 + 12 + 3] = '\x01';  // name "unit" padded to 8, the base type's size (u32 at 12): += 2^24
  }
  write_bytes(path, bytes);
  EXPECT_EQ(input_error(path), path.string() +
                                   ": /subjects/S1/trials/T1: attribute 'unit': variable-length value of length 2 "
                                   "(16777217-byte elements) in a global heap object of 2 bytes");
}

TEST(UntrustedHdf5, CompactStorageMustHoldTheElements) {
  // HDF5 1.10.8 copies elements × size out of a compact dataset's buffer of the size its layout
  // message gives.
  TempDir dir;
  const auto path = crafted(dir, "compact.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T1");
    const hsize_t n = 4;
    const hid_t create = H5Pcreate(H5P_DATASET_CREATE);
    H5Pset_layout(create, H5D_COMPACT);
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t set = H5Dcreate2(trial, "extra", H5T_IEEE_F64LE, space, H5P_DEFAULT, create, H5P_DEFAULT);
    const double values[4] = {1.125, 2.125, 3.125, 4.125};
    H5Dwrite(set, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, values);
    H5Dclose(set);
    H5Sclose(space);
    H5Pclose(create);
    H5Gclose(trial);
  });
  std::string bytes = file_bytes(path);
  const double first = 1.125;
  const size_t data = bytes.find(std::string(reinterpret_cast<const char*>(&first), sizeof first));
  ASSERT_NE(data, std::string::npos);
  ASSERT_EQ(bytes.substr(data - 2, 2), std::string("\x20\0", 2));  // the layout message's compact size, 32
  bytes[data - 2] = '\x08';
  write_bytes(path, bytes);
  EXPECT_EQ(input_error(path),
            path.string() + ": /subjects/S1/trials/T1/extra: compact storage of 8 bytes for 32 bytes of elements");
}

TEST(UntrustedHdf5, ASecondHardLinkToAnObjectIsRefused) {
  TempDir dir;
  const auto path = crafted(dir, "cycle.h5", [](hid_t file) {
    H5Lcreate_hard(file, "/subjects", file, "/subjects/S1/trials/T1/loop", H5P_DEFAULT, H5P_DEFAULT);
  });
  EXPECT_EQ(input_error(path),
            path.string() + ": /subjects/S1/trials/T1/loop: a second hard link to an object linked elsewhere in the file");
}

TEST(UntrustedHdf5, AReservedMetadataKeyIsRefused) {
  TempDir dir;
  const auto path = crafted(dir, "reserved.h5", [](hid_t file) {
    const hid_t trial = open_group(file, "/subjects/S1/trials/T2");
    H5Adelete(trial, "metadata_keys");
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    const hsize_t n = 2;
    const hid_t space = H5Screate_simple(1, &n, nullptr);
    const hid_t attr = H5Acreate2(trial, "metadata_keys", type, space, H5P_DEFAULT, H5P_DEFAULT);
    const char* keys[2] = {"condition", "unit"};
    H5Awrite(attr, type, keys);
    H5Aclose(attr);
    H5Sclose(space);
    H5Tclose(type);
    H5Gclose(trial);
  });
  EXPECT_EQ(input_error(path), path.string() +
                                   ": /subjects/S1/trials/T2: attribute 'metadata_keys': key 'unit' is reserved "
                                   "(name, unit, source_file, source_columns, metadata_keys, subject, trial)");
}

TEST(UntrustedHdf5, AControlCharacterInANameIsRefusedAndEscapedInTheMessage) {
  TempDir dir;
  const auto path = crafted(dir, "escape.h5", [](hid_t file) {
    H5Lmove(file, "/subjects/S1/trials/T2", file, "/subjects/S1/trials/T2\x1b]0;owned\x07", H5P_DEFAULT, H5P_DEFAULT);
  });
  const std::string want =
      path.string() + ": /subjects/S1/trials/T2\\x1b]0;owned\\x07: link name holds a control character (motionkit "
                      "writes them as %XX)";
  EXPECT_EQ(input_error(path), want);
  const test::CommandResult info = test::run_motionkit("info " + path.string(), dir.path());
  EXPECT_EQ(info.exit_code, 2);
  EXPECT_EQ(info.err.find('\x1b'), std::string::npos) << info.err;
  EXPECT_NE(info.err.find("T2\\x1b]0;owned\\x07: link name holds a control character"), std::string::npos) << info.err;
}

// Inputs that crash or hang libhdf5 itself despite the checks (docs/reliability.md, "Known
// crashes"). This passes while each still does, and fails once one no longer does (a newer
// HDF5, or a check that now catches it): that input then belongs with the regressions above.
TEST(UntrustedHdf5KnownCrashes, EachStillCrashesOrHangsHdf5) {
#if defined(__SANITIZE_ADDRESS__)
  GTEST_SKIP() << "known crashes are checked in a build without sanitizers: the sanitizer's allocator changes how "
                  "libhdf5's out-of-bounds accesses end";
#endif
  const std::filesystem::path folder = std::filesystem::path(MOTIONKIT_TEST_DATA) / "hdf5_known_crashes";
  std::ifstream list(folder / "known_crashes.tsv");
  ASSERT_TRUE(list) << folder / "known_crashes.tsv";
  std::string line;
  std::getline(list, line);  // header
  std::set<std::string> listed;
  while (std::getline(list, line)) {
    if (line.empty()) continue;
    std::istringstream fields(line);
    std::string file, expect;
    std::getline(fields, file, '\t');
    std::getline(fields, expect, '\t');
    listed.insert(file);
    ASSERT_TRUE(expect == "crash" || expect == "hang") << file << ": expect '" << expect << "'";
    const std::string outcome = run_info(folder / file, std::chrono::seconds(expect == "hang" ? 10 : 60));
    const bool still = expect == "hang" ? outcome == "hang" : outcome.rfind("signal ", 0) == 0;
    EXPECT_TRUE(still) << file << ": no longer crashes: move it to the regression corpus (motionkit info: " << outcome
                       << "; expected a " << expect << ")";
  }
  for (const auto& entry : std::filesystem::directory_iterator(folder)) {
    if (entry.path().extension() == ".h5") {
      EXPECT_TRUE(listed.count(entry.path().filename().string())) << entry.path() << " is not in known_crashes.tsv";
    }
  }
  if (listed.empty()) GTEST_SKIP() << "no known crash listed in " << folder / "known_crashes.tsv";
}

}  // namespace
}  // namespace motionkit
