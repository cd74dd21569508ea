// What motionkit writes for people and other programs to read is safe whatever names the
// inputs hold: the console shows control characters as escapes, the CSV export is RFC 4180
// and keeps spreadsheet formulas inert, the HTML report escapes every name.

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include <sys/wait.h>

#include "support/file_text.hpp"
#include "support/test_support.hpp"

namespace motionkit {
namespace {

using test::run_motionkit;
using test::TempDir;

// r.csv: two generated reaches whose subject is `subject`.
void reaches_of(const TempDir& dir, const std::string& subject, const std::string& name = "r.csv") {
  ASSERT_EQ(run_motionkit("generate reach --trials 2 -o g.csv", dir.path()).exit_code, 0);
  std::string text = test::file_text(dir / "g.csv"), out;
  std::istringstream lines(text);
  std::getline(lines, out);
  out += "\n";
  for (std::string line; std::getline(lines, line);) out += subject + line.substr(line.find(',')) + "\n";
  dir.write(name, out);
}

TEST(CliHygiene, ControlCharactersInNamesReachTheConsoleEscaped) {
  TempDir dir;
  // A file name that would retitle the terminal (OSC), clear the screen (CSI) and hold a C1 CSI.
  const std::string name = "r\x1b]0;owned\x07\xc2\x9b.csv";
  reaches_of(dir, "S01", name);
  const std::string output = "o\x1b[2J.h5";
  const auto r = run_motionkit("import '" + name + "' -o '" + output + "'", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("wrote o\\x1b[2J.h5: 2 imported trials"), std::string::npos) << r.out;
  const auto bad = run_motionkit("import '" + name + "x' -o x.h5", dir.path());
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_NE(bad.err.find("r\\x1b]0;owned\\x07\\u009b.csvx"), std::string::npos) << bad.err;
  for (const std::string& text : {r.out, r.err, bad.out, bad.err}) {
    EXPECT_EQ(text.find('\x1b'), std::string::npos);
    EXPECT_EQ(text.find('\x07'), std::string::npos);
    EXPECT_EQ(text.find("\xc2\x9b"), std::string::npos);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / output));  // the file itself keeps its name
}

TEST(CliHygiene, CsvExportKeepsFormulasInertAndIsRfc4180) {
  if (std::system("/usr/bin/python3 -c 'import pandas, h5py' >/dev/null 2>&1") != 0) GTEST_SKIP() << "no pandas";
  TempDir dir;
  reaches_of(dir, "=HYPERLINK(\"http://x\";\"y\")");
  ASSERT_EQ(run_motionkit("run r.csv -o r.h5", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export r.h5 -o m.csv", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("export r.h5 -o raw.csv --raw-text", dir.path()).exit_code, 0);
  const std::string safe = test::file_text(dir / "m.csv"), raw = test::file_text(dir / "raw.csv");
  // A quoted field (it holds quotes), its quotes doubled, a ' before the =.
  EXPECT_NE(safe.find("\n\"'=HYPERLINK(\"\"http://x\"\";\"\"y\"\")\",reach001,"), std::string::npos) << safe.substr(0, 400);
  EXPECT_NE(raw.find("\n\"=HYPERLINK(\"\"http://x\"\";\"\"y\"\")\",reach001,"), std::string::npos) << raw.substr(0, 400);
  // pandas reads both back to the stored names, the safe one with its ' in front.
  dir.write("check.py",
            "import h5py, pandas as pd\n"
            "name = h5py.File('r.h5')['summary/movements']['subject'][0].decode()\n"
            "safe, raw = pd.read_csv('m.csv'), pd.read_csv('raw.csv')\n"
            "assert (raw['subject'] == name).all(), raw['subject'][0]\n"
            "assert (safe['subject'] == \"'\" + name).all(), safe['subject'][0]\n"
            "assert len(safe) == len(raw) == h5py.File('r.h5')['summary/movements'].shape[0]\n");
  EXPECT_EQ(std::system(("cd '" + dir.path().string() + "' && /usr/bin/python3 check.py").c_str()), 0);
  // Numbers are numbers: a negative value keeps its sign.
  for (const char* lead : {"-", "+", "@"}) {
    TempDir d;
    reaches_of(d, std::string(lead) + "S1");
    ASSERT_EQ(run_motionkit("run r.csv -o r.h5", d.path()).exit_code, 0);
    ASSERT_EQ(run_motionkit("export r.h5 -o m.csv --table subjects", d.path()).exit_code, 0);
    EXPECT_NE(test::file_text(d / "m.csv").find("\n'" + std::string(lead) + "S1,"), std::string::npos) << lead;
  }
}

TEST(CliHygiene, TheReportEscapesEveryName) {
  TempDir dir;
  const std::string subject = "<img src=x onerror=alert(1)><script>alert(2)";
  reaches_of(dir, subject);
  ASSERT_EQ(run_motionkit("run r.csv -o r.h5", dir.path()).exit_code, 0);
  const auto r = run_motionkit("report r.h5 -o rep", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  size_t pages = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir / "rep")) {
    if (entry.path().extension() != ".html") continue;
    ++pages;
    const std::string html = test::file_text(entry.path());
    EXPECT_EQ(html.find("<img src=x"), std::string::npos) << entry.path();
    EXPECT_EQ(html.find("<script>alert"), std::string::npos) << entry.path();
    EXPECT_EQ(html.find("onerror=alert(1)>"), std::string::npos) << entry.path();
  }
  EXPECT_GE(pages, 2u);
  EXPECT_NE(test::file_text(dir / "rep" / "index.html").find("&lt;img src=x onerror=alert(1)&gt;&lt;script&gt;alert(2)"),
            std::string::npos);
}

// Boost.Program_options fills its messages' placeholders until none is left: a value holding
// one (`%value%`) once made every command hang. It ends with exit 2 and the value shown.
TEST(CliHygiene, AValueHoldingAMessagePlaceholderEndsWithAnError) {
  TempDir dir;
  dir.write("v.ini", "rate = %value%\n");
  for (const std::string& args : {std::string("--rate %value%"), std::string("--lambda-factor a%value%b"),
                                  std::string("--config v.ini")}) {
    const std::string command = "cd '" + dir.path().string() + "' && timeout 20 '" MOTIONKIT_BINARY
                                "' run x.csv -o y.h5 " + args + " >out.txt 2>err.txt";
    const int status = std::system(command.c_str());
    ASSERT_TRUE(WIFEXITED(status)) << args;
    EXPECT_EQ(WEXITSTATUS(status), 2) << args << " (124: it hung)";
    EXPECT_NE(test::file_text(dir / "err.txt").find("%value"), std::string::npos) << args << ": " << test::file_text(dir / "err.txt");
  }
}

}  // namespace
}  // namespace motionkit
