#include "motionkit/io/output.hpp"

#include <gtest/gtest.h>
#include <fcntl.h>
#include <sys/wait.h>
#include <sys/xattr.h>
#include <unistd.h>

#include <fstream>
#include <sstream>

#include "motionkit/core/error.hpp"
#include "motionkit/io/results.hpp"
#include "support/file_text.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

namespace fs = std::filesystem;
using test::TempDir;

std::vector<std::string> names_in(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

std::string message_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

void write_marked(const fs::path& path, const std::string& command, const std::string& text) {
  OutputFile file(path, command);
  file.stream() << text;
  file.commit();
}

TEST(OutputPath, InputsTheirFoldersAndParentsAreRefused) {
  TempDir dir;
  const auto input = dir.write("in.csv", "t,x\n0,1\n");
  EXPECT_NE(message_of([&] { check_output_path(input, {input}, true, "import"); }).find("also an input"),
            std::string::npos);
  EXPECT_NE(message_of([&] { check_output_path(dir / "sub/../in.csv", {input}, true, "import"); }).find("also an input"),
            std::string::npos);
  // A directory output never holds an input: its folder, any parent, the root, relative or absolute.
  for (const fs::path& out : {dir.path(), dir.path().parent_path(), fs::path("/"), dir / "."}) {
    const std::string m = message_of([&] { check_output_path(out, {input}, true, "report", OutputKind::directory); });
    EXPECT_NE(m.find("holds the input"), std::string::npos) << out << ": " << m;
  }
  const fs::path cwd = fs::current_path();
  fs::current_path(dir.path());
  const std::string relative = message_of([] { check_output_path(".", {"in.csv"}, true, "report", OutputKind::directory); });
  const std::string up = message_of([&] {
    check_output_path("..", {dir.path().filename() / "in.csv"}, true, "report", OutputKind::directory);
  });
  fs::current_path(cwd);
  EXPECT_NE(relative.find("holds the input"), std::string::npos) << relative;
  EXPECT_NE(up.find("holds the input"), std::string::npos) << up;
}

TEST(OutputPath, ExistingOutputsNeedForceAndTheSameCommandsMarker) {
  TempDir dir;
  const auto input = dir.write("in.csv", "t,x\n0,1\n");
  const auto foreign = dir.write("notes.csv", "mine");
  EXPECT_NE(message_of([&] { check_output_path(foreign, {input}, false, "export"); }).find("pass --force"),
            std::string::npos);
  const std::string m = message_of([&] { check_output_path(foreign, {input}, true, "export"); });
  EXPECT_NE(m.find("carries no motionkit marker"), std::string::npos) << m;
  EXPECT_NE(m.find("--force replaces only an earlier output of motionkit export"), std::string::npos) << m;

  const auto mine = dir / "table.csv";
  write_marked(mine, "export", "a,b\n");
  EXPECT_EQ(output_owner(mine), "export");
  EXPECT_NO_THROW(check_output_path(mine, {input}, true, "export"));
  EXPECT_NE(message_of([&] { check_output_path(mine, {input}, true, "generate"); }).find("written by motionkit export"),
            std::string::npos);
  EXPECT_NO_THROW(check_output_path(dir / "new.h5", {input}, false, "import"));
  EXPECT_NE(message_of([&] { check_output_path(dir / "missing/out.h5", {input}, false, "import"); }).find("does not exist"),
            std::string::npos);
  EXPECT_NE(message_of([&] { check_output_path(dir.path(), {input}, true, "import"); }).find("is a directory"),
            std::string::npos);
  fs::create_symlink(mine, dir / "link.csv");
  EXPECT_NE(message_of([&] { check_output_path(dir / "link.csv", {input}, true, "export"); }).find("symbolic link"),
            std::string::npos);
}

TEST(OutputPath, Hdf5ResultsAreRecognisedByTheirRootAttributes) {
  TempDir dir;
  const auto path = dir / "res.h5";
  {
    ResultsWriter w(path, {"motionkit", "motionkit denoise in.csv -o res.h5", "{}"});
    w.commit();
  }
  ::removexattr(path.c_str(), "user.motionkit.output");  // as after a plain `cp`
  EXPECT_EQ(output_owner(path), "denoise");
  EXPECT_NO_THROW(check_output_path(path, {}, true, "denoise"));
  EXPECT_THROW(check_output_path(path, {}, true, "run"), InputError);
}

TEST(OutputPath, DirectoriesAreReplacedOnlyWhenTheyHoldNothingButAnEarlierOutput) {
  TempDir dir;
  const auto input = dir.write("res.h5", "x");
  const fs::path out = dir / "report";
  fs::create_directory(out);
  EXPECT_NO_THROW(check_output_path(out, {input}, false, "report", OutputKind::directory));  // empty: nothing to lose
  {
    OutputDirectory d(out, "report");
    d.write_file("index.html", "<p>one</p>");
    d.commit();
  }
  EXPECT_EQ(output_owner(out), "report");
  EXPECT_NE(message_of([&] { check_output_path(out, {input}, false, "report", OutputKind::directory); }).find("--force"),
            std::string::npos);
  EXPECT_NO_THROW(check_output_path(out, {input}, true, "report", OutputKind::directory));
  std::ofstream(out / "my-notes.txt") << "keep me";
  const std::string m = message_of([&] { check_output_path(out, {input}, true, "report", OutputKind::directory); });
  EXPECT_NE(m.find("holds 'my-notes.txt'"), std::string::npos) << m;
  const fs::path home = dir / "home";
  fs::create_directory(home);
  std::ofstream(home / ".bashrc") << "x";
  EXPECT_NE(message_of([&] { check_output_path(home, {input}, true, "report", OutputKind::directory); })
                .find("carries no motionkit marker"),
            std::string::npos);
  EXPECT_NE(message_of([&] { check_output_path(input, {}, true, "report", OutputKind::directory); }).find("is a file"),
            std::string::npos);
}

TEST(OutputFile, CommitPutsTheWholeFileInPlaceAndAnAbortLeavesNothing) {
  TempDir dir;
  const auto path = dir.write("out.csv", "old");
  {
    OutputFile file(path, "export");
    file.stream() << "new contents\n";
    EXPECT_EQ(test::file_text(path), "old");  // nothing under the final name until commit
    EXPECT_EQ(file.temp_path().parent_path(), path.parent_path());
    EXPECT_NE(file.temp_path().filename().string().find("out.csv.tmp-" + std::to_string(::getpid()) + "-"),
              std::string::npos);
  }
  EXPECT_EQ(test::file_text(path), "old");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"out.csv"});
  std::string big(300000, 'x');
  write_marked(path, "export", big);
  EXPECT_EQ(test::file_text(path), big);
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"out.csv"});
  EXPECT_EQ(fs::status(path).permissions() & fs::perms::owner_read, fs::perms::owner_read);
}

TEST(OutputFile, AWriteErrorNamesTheFileAndTheOsErrorAndLeavesNothing) {
  TempDir dir;
  const auto path = dir / "out.csv";
  {
    OutputFile file(path, "export");
    // Fault injection: the temporary's descriptor is pointed at /dev/full, whose writes fail
    // with ENOSPC as a full disk's do.
    int fd = -1;
    for (const auto& e : fs::directory_iterator("/proc/self/fd")) {
      std::error_code ec;
      if (fs::read_symlink(e.path(), ec) == fs::absolute(file.temp_path())) fd = std::stoi(e.path().filename().string());
    }
    ASSERT_GE(fd, 0);
    const int full = ::open("/dev/full", O_WRONLY);
    ASSERT_GE(full, 0);
    ASSERT_EQ(::dup2(full, fd), fd);
    ::close(full);
    file.stream() << std::string(200000, 'x');
    const std::string m = message_of([&] { file.commit(); });
    EXPECT_EQ(m.rfind(path.string() + ": writing ", 0), 0u) << m;
    EXPECT_NE(m.find("No space left on device"), std::string::npos) << m;
  }
  EXPECT_TRUE(names_in(dir.path()).empty());
}

TEST(OutputDirectory, ReplacesAnEarlierOutputWholeAndKeepsFilesItDidNotWrite) {
  TempDir dir;
  const fs::path out = dir / "report";
  {
    OutputDirectory d(out, "report");
    d.write_file("index.html", "one");
    d.write_file("subject-a.html", "a");
    d.commit();
  }
  EXPECT_EQ(names_in(out), (std::vector<std::string>{".motionkit-output", "index.html", "subject-a.html"}));
  {
    OutputDirectory d(out, "report");
    d.write_file("index.html", "two");
    EXPECT_EQ(test::file_text(out / "index.html"), "one");  // the earlier report stands until commit
    d.commit();
  }
  EXPECT_EQ(names_in(out), (std::vector<std::string>{".motionkit-output", "index.html"}));
  EXPECT_EQ(test::file_text(out / "index.html"), "two");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"report"});
  {
    OutputDirectory d(out, "report");
    d.write_file("index.html", "never committed");
  }
  EXPECT_EQ(test::file_text(out / "index.html"), "two");
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"report"});
  // A file that appeared after the check: the replaced directory is kept aside, not emptied.
  std::ofstream(out / "late.txt") << "mine";
  {
    OutputDirectory d(out, "report");
    d.write_file("index.html", "three");
    d.commit();
  }
  EXPECT_EQ(test::file_text(out / "index.html"), "three");
  bool kept = false;
  for (const auto& e : fs::directory_iterator(dir.path())) {
    if (e.path() != out && fs::exists(e.path() / "late.txt")) kept = test::file_text(e.path() / "late.txt") == "mine";
  }
  EXPECT_TRUE(kept);
}

TEST(OutputDirectory, NestedFilesAreListedCheckedAndReplacedWhole) {
  TempDir dir;
  const fs::path out = dir / "bids";
  {
    OutputDirectory d(out, "export");
    d.write_file("dataset_description.json", "{}");
    d.write_file("sub-a/motion/x.tsv", "1");
    d.write_file("sub-a/motion/y.tsv", "2");
    d.write_file("sub-b/z.tsv", "3");
    EXPECT_THROW(d.write_file("sub-a/../up.tsv", ""), Error);
    EXPECT_THROW(d.write_file("sub-a//x.tsv", ""), Error);
    EXPECT_THROW(d.write_file("/abs.tsv", ""), Error);
    d.commit();
  }
  EXPECT_EQ(test::file_text(out / "sub-a/motion/y.tsv"), "2");
  EXPECT_NO_THROW(check_output_path(out, {}, true, "export", OutputKind::directory));
  // A file of the user's inside a written folder: --force refuses, naming it.
  std::ofstream(out / "sub-a/motion/notes.txt") << "mine";
  try {
    check_output_path(out, {}, true, "export", OutputKind::directory);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("'sub-a/motion/notes.txt'"), std::string::npos) << e.what();
  }
  fs::remove(out / "sub-a/motion/notes.txt");
  {
    OutputDirectory d(out, "export");
    d.write_file("sub-c/w.tsv", "4");
    d.write_file("dataset_description.json", "{\"n\": 2}");
  }  // not committed: nothing changes, no temporary is left
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"bids"});
  {
    OutputDirectory d(out, "export");
    d.write_file("sub-c/w.tsv", "4");
    d.commit();
  }
  EXPECT_EQ(names_in(out), (std::vector<std::string>{".motionkit-output", "sub-c"}));
  EXPECT_EQ(names_in(dir.path()), std::vector<std::string>{"bids"});
}

TEST(OutputFile, StaleTemporariesOfDeadProcessesAreRemovedAndLiveOnesKept) {
  TempDir dir;
  const auto path = dir / "res.h5";
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ::waitpid(child, nullptr, 0);
  const auto dead = dir.write("res.h5.tmp-" + std::to_string(child) + "-abc123", "x");
  const auto live = dir.write("res.h5.tmp-" + std::to_string(::getpid()) + "-abc123", "x");
  const auto other = dir.write("other.h5.tmp-" + std::to_string(child) + "-abc123", "x");
  const auto unlike = dir.write("res.h5.tmp-notes", "x");
  EXPECT_EQ(remove_stale_temporaries(path), 1u);
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live) && fs::exists(other) && fs::exists(unlike));
}

TEST(OutputFile, BoundedFileNamesAreStableAndShort) {
  EXPECT_EQ(bounded_file_name("short"), "short");
  const std::string long_name(300, 'a');
  const std::string bounded = bounded_file_name(long_name);
  EXPECT_EQ(bounded.size(), 200u);
  EXPECT_EQ(bounded, bounded_file_name(long_name));
  EXPECT_NE(bounded, bounded_file_name(long_name + "b"));
  std::string utf8;
  for (int i = 0; i < 150; ++i) utf8 += "é";  // 2 bytes each
  const std::string cut = bounded_file_name(utf8);
  EXPECT_LE(cut.size(), 200u);
  EXPECT_EQ((static_cast<unsigned char>(cut[cut.size() - 18]) & 0xC0) == 0x80, true);  // ends on a whole character
  EXPECT_EQ(cut.substr(0, 2), "é");
}

}  // namespace
}  // namespace motionkit
