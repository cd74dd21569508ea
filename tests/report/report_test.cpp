// motionkit report end to end: pages and figures from a run, atomic output, and the errors
// (a file without /summary, an existing directory, a --trial that names no trial), and a
// figure that cannot be drawn giving its reason on the page. That the figures are drawn is
// checked in Chromium by check_report.py; how they are built, in figures_test.cpp.

#include <gtest/gtest.h>
#include <zlib.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "figures.hpp"
#include "motionkit/core/error.hpp"
#include "motionkit/core/json.hpp"
#include "motionkit/io/results.hpp"
#include "motionkit/report/html.hpp"
#include "motionkit/report/report.hpp"
#include "report_data.hpp"
#include "support/test_support.hpp"
#include "trial_list.hpp"

namespace motionkit {
namespace {

using test::last_line;
using test::run_motionkit;
using test::TempDir;

std::string read(const std::filesystem::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(Report, PagesFiguresAndErrors) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 2 --noise-sd 0.0003 --seed 8", dir.path())
                .exit_code,
            0);
  ASSERT_EQ(run_motionkit("import rec.csv -o imported.h5", dir.path()).exit_code, 0);
  ASSERT_EQ(run_motionkit("run rec.csv -o results.h5", dir.path()).exit_code, 0);
  auto r = run_motionkit("report results.h5 -o report --max-trials 1", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("(3 pages, "), std::string::npos) << r.out;
  const std::string index = read(dir / "report" / "index.html");
  EXPECT_NE(index.find("href=\"subject-S01.html\""), std::string::npos);
  EXPECT_NE(index.find("data-figure=\"all-u-norm\""), std::string::npos);
  const std::string s01 = read(dir / "report" / "subject-S01.html");
  for (const char* id : {"order1", "order5", "lambda-jerk", "lambda-error", "t0-path", "t0-speed", "t0-fits", "t0-d3"}) {
    EXPECT_NE(s01.find("data-figure=\"" + std::string(id) + "\""), std::string::npos) << id;
  }
  EXPECT_NE(s01.find("2 trials; open one to see its figures (the first is open, motionkit report --max-trials N "
                     "sets how many; the others are drawn when opened, from the files subject-S01.trials-NNNN.js"),
            std::string::npos);
  // Offline: nothing is fetched; the only script file a page names is its own packed trials.
  EXPECT_EQ(index.find("<script"), std::string::npos);
  for (const std::string& page : {index, s01}) {
    EXPECT_EQ(page.find("src=\"http"), std::string::npos);
    EXPECT_EQ(page.find("<link"), std::string::npos);
    EXPECT_EQ(page.find("<script src"), std::string::npos);
    EXPECT_EQ(page.find("http://", page.find("<script")), std::string::npos);
  }
  EXPECT_TRUE(std::filesystem::exists(dir / "report" / "subject-S01.trials-0000.js"));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path())) {
    EXPECT_EQ(entry.path().filename().string().find(".tmp-"), std::string::npos) << entry.path();
  }

  r = run_motionkit("report results.h5 -o report", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: report: exists; pass --force to replace it");
  EXPECT_EQ(run_motionkit("report results.h5 -o report --force --max-trials 1", dir.path()).exit_code, 0);
  r = run_motionkit("report imported.h5 -o report2", dir.path());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(last_line(r.err), "error: imported.h5: no /summary tables (motionkit run) and no /benchmark tables "
                              "(motionkit benchmark-mg): nothing to report");
  EXPECT_FALSE(std::filesystem::exists(dir / "report2"));
  r = run_motionkit("report results.h5 -o report3 --trial S01/nope", dir.path());
  EXPECT_EQ(last_line(r.err), "error: trial = 'S01/nope': results.h5 has no such trial");
  r = run_motionkit("report results.h5 -o report3 --trial S01", dir.path());
  EXPECT_EQ(last_line(r.err), "error: trial = 'S01': must be SUBJECT/TRIAL");
  r = run_motionkit("report results.h5 -o report3 --max-trials 0", dir.path());
  EXPECT_EQ(last_line(r.err), "error: max_trials = 0: must be at least 1");
}

// One time step of S01's first trial made uneven: the FIR (which needs even sampling) cannot be
// computed, and the page says so where the comparison would be; the JA panels are drawn.
TEST(Report, AFigureThatCannotBeDrawnSaysWhy) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 1 --trials 1 --noise-sd 0.0003 --seed 8", dir.path())
                .exit_code,
            0);
  std::string csv = read(dir / "rec.csv");
  const std::string second = "\nS01,recording001,0.005,";
  const size_t at = csv.find(second);
  ASSERT_NE(at, std::string::npos);
  csv.replace(at, second.size(), "\nS01,recording001,0.006,");
  std::ofstream(dir / "uneven.csv") << csv;
  ASSERT_EQ(run_motionkit("run uneven.csv -o results.h5", dir.path()).exit_code, 0);
  const auto r = run_motionkit("report results.h5 -o report", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = read(dir / "report" / "subject-S01.html");
  EXPECT_NE(page.find("<p class=\"note missing\" data-figure-missing=\"fir\">No FIR comparison: fir needs even "
                      "sampling; step 0.006 s at sample 1 differs from the mean step"),
            std::string::npos);
  for (const char* id : {"order1", "order5", "lambda-jerk", "lambda-error", "t0-path", "t0-d3"}) {
    EXPECT_NE(page.find("data-figure=\"" + std::string(id) + "\""), std::string::npos) << id;
  }
  EXPECT_EQ(page.find("windowed-sinc FIR ("), std::string::npos);  // no caption names a FIR drawn
}

// Where `text` has a decimal number of 7 or more significant digits ("0.016999408571428575"), or npos.
size_t long_number(const std::string& text) {
  auto digit = [&](size_t i) { return i < text.size() && std::isdigit(static_cast<unsigned char>(text[i])); };
  for (size_t i = 1; i + 1 < text.size(); ++i) {
    if (text[i] != '.' || !digit(i - 1)) continue;
    size_t begin = i;
    while (begin > 0 && digit(begin - 1)) --begin;
    size_t end = i + 1;
    while (digit(end)) ++end;
    // Significant digits: all of them after the leading zeros ("0.0001687" has 4).
    size_t significant = 0;
    bool leading = true;
    for (size_t k = begin; k < end; ++k) {
      if (k == i) continue;
      leading = leading && text[k] == '0';
      if (!leading) ++significant;
    }
    if (significant >= 7) return begin;
  }
  return std::string::npos;
}

// The 0.975 quantile of Student's t with `dof` degrees of freedom, by bisection on the CDF
// integrated from the density (Simpson, 20,000 intervals over [0, x]): independent of the
// report's Boost quantile.
double t_975(double dof) {
  const double c = std::exp(std::lgamma((dof + 1) / 2) - std::lgamma(dof / 2)) / std::sqrt(dof * M_PI);
  auto density = [&](double x) { return c * std::pow(1 + x * x / dof, -(dof + 1) / 2); };
  auto cdf = [&](double x) {
    const int n = 20000;
    const double h = x / n;
    double sum = density(0) + density(x);
    for (int i = 1; i < n; ++i) sum += (i % 2 ? 4 : 2) * density(i * h);
    return 0.5 + sum * h / 3;
  };
  double lo = 0, hi = 100;
  for (int i = 0; i < 60; ++i) {
    const double mid = (lo + hi) / 2;
    (cdf(mid) < 0.975 ? lo : hi) = mid;
  }
  return (lo + hi) / 2;
}

// A Fitts block of two subjects with a text sheet column `instruction` and --by instruction:
// the index and subject pages show per-condition tables whose numbers are the trials' main
// movements' means and t intervals, the Fitts figure per --by group, and no page holds a
// number printed to all its digits.
TEST(Report, ConditionsDistributionsAndReadableNumbers) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate fitts -o fitts.csv --subjects 2 --trials 4 --noise-sd 0.0005 --seed 2", dir.path())
                .exit_code,
            0);
  // The sheet with an instruction per trial: fast for odd trial numbers, accurate for even.
  std::istringstream sheet(read(dir / "fitts.trials.csv"));
  std::ofstream out(dir / "sheet.csv");
  std::string line;
  std::getline(sheet, line);
  out << line << ",instruction\n";
  size_t rows = 0;
  while (std::getline(sheet, line)) out << line << (rows++ % 2 ? ",accurate\n" : ",fast\n");
  out.close();
  auto r = run_motionkit("run fitts.csv --trials sheet.csv --by instruction -o results.h5", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = run_motionkit("report results.h5 -o report --max-trials 1", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string index = read(dir / "report" / "index.html");
  const std::string s01 = read(dir / "report" / "subject-S01.html");

  // The instruction table of the index, recomputed from /summary/movements.
  const Table m = *ResultsReader(dir / "results.h5").table("summary/movements");
  const auto subject = m.strings("subject"), trial = m.strings("trial"), instruction = m.strings("meta_instruction");
  const auto amplitude = m.numbers("amplitude"), duration = m.numbers("duration");
  std::map<std::string, size_t> main;  // trial → its row of largest amplitude
  for (size_t i = 0; i < m.rows(); ++i) {
    const std::string key = subject[i] + "/" + trial[i];
    if (!main.count(key) || amplitude[i] > amplitude[main[key]]) main[key] = i;
  }
  for (const std::string value : {"accurate", "fast"}) {
    std::vector<double> v;
    for (const auto& [key, row] : main) {
      if (instruction[row] == value) v.push_back(duration[row]);
    }
    ASSERT_GE(v.size(), 2u);
    double mean = 0, ss = 0;
    for (double x : v) mean += x / static_cast<double>(v.size());
    for (double x : v) ss += (x - mean) * (x - mean);
    const double n = static_cast<double>(v.size());
    const double half = t_975(n - 1) * std::sqrt(ss / (n - 1) / n);
    const std::string expected = "<tr><td>" + value + "</td><td class=\"n\">" + std::to_string(v.size()) +
                                 "</td><td class=\"n\">2</td><td>" + report::cell_ci(mean, mean - half, mean + half) +
                                 "</td>";
    EXPECT_NE(index.find(expected), std::string::npos) << expected;
  }
  EXPECT_NE(index.find("<h3>By instruction</h3>"), std::string::npos);
  EXPECT_NE(index.find("<h3>By condition</h3>"), std::string::npos);  // the generator's A × W names
  EXPECT_NE(s01.find("<h3>By instruction</h3>"), std::string::npos);
  // Units on the columns; the Fitts figure per group, a panel per subject on the index.
  EXPECT_NE(index.find("<th>median peak speed (m/s)</th>"), std::string::npos);
  EXPECT_NE(index.find("<th>peak speed (m/s)</th>"), std::string::npos);
  for (const char* id : {"fitts-all", "fitts-all-1", "all-peak-speed", "all-duration", "all-sparc", "all-ldlj",
                         "all-validity"}) {
    EXPECT_NE(index.find("data-figure=\"" + std::string(id) + "\""), std::string::npos) << id;
  }
  EXPECT_NE(s01.find(">accurate</text>"), std::string::npos);  // a legend entry per group
  // The figures of the study plot what the file holds: each subject's peak speeds binned, and
  // each condition's mean MT at its IDe.
  const ResultsReader file(dir / "results.h5");
  const report::StudyData study = report::read_study(file);
  EXPECT_EQ(study.unit, "m");
  const auto distributions = report::distribution_figures(study, study.subject_order, "all-");
  const auto peak = m.numbers("peak_speed");
  const std::vector<double> edges = report::bin_edges({peak}, std::numeric_limits<double>::infinity());
  bool found = false;
  for (const auto& row : distributions) {
    if (row.figures.empty() || row.figures[0].id != "all-peak-speed") continue;
    found = true;
    const report::Plot& p = *row.figures[0].plot;
    ASSERT_EQ(p.series.size(), 2u);
    for (size_t g = 0; g < 2; ++g) {
      std::vector<double> counts(edges.size() - 1, 0.0);
      for (size_t i = 0; i < m.rows(); ++i) {
        if (subject[i] != study.subject_order[g] || !std::isfinite(peak[i])) continue;
        const double at = (peak[i] - edges.front()) / (edges.back() - edges.front()) * static_cast<double>(counts.size());
        counts[static_cast<size_t>(std::clamp(static_cast<long>(std::floor(at)), 0L, static_cast<long>(counts.size()) - 1))] += 1;
      }
      std::vector<double> drawn;  // side by side: the bars at even places, gaps between
      for (size_t i = 0; i < p.series[g].y.size(); i += 2) drawn.push_back(p.series[g].y[i]);
      EXPECT_EQ(drawn, counts) << study.subject_order[g];
    }
  }
  EXPECT_TRUE(found);
  const Table c = *file.table("summary/fitts_conditions");
  const auto fitts = report::fitts_figures(study, study.subject_order, false, "fitts-all");
  ASSERT_EQ(fitts.figures.size(), 2u);
  const auto c_subject = c.strings("subject"), c_group = c.strings("group");
  const auto IDe = c.numbers("IDe"), MT = c.numbers("MT");
  for (size_t k = 0; k < 2; ++k) {
    const report::Plot& p = *fitts.figures[k].plot;
    for (const auto& series : p.series) {
      if (series.kind != report::Series::Kind::points) continue;
      std::vector<double> x, y;
      for (size_t r = 0; r < c.rows(); ++r) {
        if (c_subject[r] == study.subject_order[k] && c_group[r] == series.label) {
          x.push_back(IDe[r]);
          y.push_back(MT[r]);
        }
      }
      EXPECT_EQ(series.x, x) << series.label;
      EXPECT_EQ(series.y, y) << series.label;
      EXPECT_FALSE(x.empty());
    }
  }

  // No number printed to all its digits anywhere a reader sees one (tables, captions, notes,
  // axes); SVG path data (pixel coordinates, far outside the plot for clipped spikes) aside.
  for (const auto& entry : std::filesystem::directory_iterator(dir / "report")) {
    const std::string page = std::regex_replace(read(entry.path()), std::regex(" d=\"[^\"]*\""), " d=\"\"");
    const size_t at = long_number(page);
    EXPECT_EQ(at, std::string::npos) << entry.path().filename() << ": …" << page.substr(at < 80 ? 0 : at - 80, 160);
  }
}

// deflate_z85's text back to the deflated bytes (an independent decoder: the alphabet of
// ZeroMQ RFC 32, big-endian groups, the leading pad digit).
std::string z85_decode(const std::string& text) {
  const std::string alphabet = "0123456789abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ.-:+=^!/*?&<>()[]{}@%$#";
  EXPECT_FALSE(text.empty());
  EXPECT_EQ((text.size() - 1) % 5, 0u) << "not 1 + 5k characters";
  std::string out;
  for (size_t i = 1; i + 5 <= text.size(); i += 5) {
    unsigned long long v = 0;
    for (size_t k = 0; k < 5; ++k) {
      const size_t d = alphabet.find(text[i + k]);
      if (d == std::string::npos) ADD_FAILURE() << "not Z85: " << text[i + k];
      v = v * 85 + d;
    }
    EXPECT_LT(v, 1ull << 32);
    for (int shift = 24; shift >= 0; shift -= 8) out += static_cast<char>(v >> shift & 0xff);
  }
  const size_t pad = static_cast<size_t>(text[0] - '0');
  EXPECT_LE(pad, 3u);
  out.resize(out.size() - std::min(pad, out.size()));
  return out;
}

std::string inflate(const std::string& packed) {
  std::string out(16 << 20, '\0');
  uLongf size = out.size();
  EXPECT_EQ(uncompress(reinterpret_cast<Bytef*>(out.data()), &size, reinterpret_cast<const Bytef*>(packed.data()),
                       packed.size()),
            Z_OK);
  out.resize(size);
  return out;
}

// The figures' HTML a packed script holds (its JSON array, unescaped enough to search).
std::string unpacked(const std::filesystem::path& script) {
  const std::string text = read(script);
  const size_t at = text.find(",\"");
  EXPECT_NE(at, std::string::npos) << script;
  const std::string data = text.substr(at + 2, text.rfind('"') - at - 2);
  return std::regex_replace(inflate(z85_decode(data)), std::regex(R"(\\")"), "\"");
}

// Every trial of a study is in its subject's list with its key numbers, in file order; the
// first --max-trials have their figures inline, every other one's are packed in a script
// beside the page (the same figure ids), and names are escaped in the list.
TEST(Report, EveryTrialIsListedAndItsFiguresPacked) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate recording -o rec.csv --subjects 2 --trials 5 --noise-sd 0.0003 --seed 9", dir.path())
                .exit_code,
            0);
  std::string csv = read(dir / "rec.csv");
  const std::string name = "<script>alert(\"x&y\")";
  csv = std::regex_replace(csv, std::regex("\nS02,recording003,"), "\nS02,\"<script>alert(\"\"x&y\"\")\",");
  std::ofstream(dir / "named.csv") << csv;
  ASSERT_EQ(run_motionkit("run named.csv -o results.h5", dir.path()).exit_code, 0);
  const auto r = run_motionkit("report results.h5 -o report --max-trials 2", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("; 6 more trials' figures in 2 scripts, drawn when opened)"), std::string::npos) << r.out;
  for (const std::string subject : {"S01", "S02"}) {
    const std::string page = read(dir / "report" / ("subject-" + subject + ".html"));
    const std::regex details(R"re(<details class="trial" data-trial="(t\d+)"( data-chunk="([^"]+)" data-slot="(\d+)")?( open)?><summary><span>(\d+)</span><span title="([^"]*)">)re");
    std::vector<std::string> names;
    std::string packed_ids;
    for (auto m = std::sregex_iterator(page.begin(), page.end(), details); m != std::sregex_iterator(); ++m) {
      const size_t i = names.size();
      names.push_back((*m)[7]);
      EXPECT_EQ((*m)[1], "t" + std::to_string(i));
      EXPECT_EQ((*m)[6], std::to_string(i + 1));
      if (i < 2) {
        EXPECT_TRUE((*m)[5].matched) << subject << " trial " << i << " is not open";
        EXPECT_NE(page.find("data-figure=\"t" + std::to_string(i) + "-path\""), std::string::npos);
      } else {
        ASSERT_TRUE((*m)[2].matched) << subject << " trial " << i << " has no packed figures";
        EXPECT_EQ((*m)[3], "subject-" + subject + ".trials-0000.js");
        EXPECT_EQ((*m)[4], std::to_string(i - 2));
        EXPECT_EQ(page.find("data-figure=\"t" + std::to_string(i) + "-path\""), std::string::npos);
      }
    }
    const std::vector<std::string> expected =
        subject == "S01" ? std::vector<std::string>{"recording001", "recording002", "recording003", "recording004",
                                                    "recording005"}
                         : std::vector<std::string>{"&lt;script&gt;alert(&quot;x&amp;y&quot;)", "recording001",
                                                    "recording002", "recording004", "recording005"};  // file order
    EXPECT_EQ(names, expected) << subject;
    const std::string figures = unpacked(dir / "report" / ("subject-" + subject + ".trials-0000.js"));
    for (const char* id : {"t2-path", "t2-speed", "t2-fits", "t2-d3", "t4-path", "t4-d3"}) {
      EXPECT_NE(figures.find("data-figure=\"" + std::string(id) + "\""), std::string::npos) << subject << " " << id;
    }
    EXPECT_EQ(figures.find("t1-path"), std::string::npos);
    EXPECT_NE(page.find("5 trials; open one to see its figures (the first 2 are open"), std::string::npos);
  }
  const std::string s02 = read(dir / "report" / "subject-S02.html");
  EXPECT_EQ(s02.find(name), std::string::npos);
  // Key numbers: every trial has samples, a duration, movements, their median duration and peak speed.
  const std::regex row(R"re(</span><span>(\d+)</span><span>([0-9.]+)</span><span>([1-9]\d*)</span><span>([0-9.]+)</span><span>([0-9.]+)</span><span>–</span></summary>)re");
  EXPECT_EQ(std::distance(std::sregex_iterator(s02.begin(), s02.end(), row), std::sregex_iterator()), 5) << s02;
}

// Above 100 trials the list is in groups of 100 (the first open), the packed figures in
// scripts of 64 trials, and the trials are read 64 per call: every trial is listed once, in
// order, in its group, and every packed one is in its script's slot.
TEST(Report, ManyTrialsAreGroupedAndPackedInChunks) {
  TempDir dir;
  ASSERT_EQ(run_motionkit("generate reach -o r.csv --trials 130 --rate 200 --rest 0.2 --duration 0.4 --noise-sd 0.0002",
                          dir.path())
                .exit_code,
            0);
  ASSERT_EQ(run_motionkit("run r.csv -o results.h5", dir.path()).exit_code, 0);
  const auto r = run_motionkit("report results.h5 -o report --max-trials 3", dir.path());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string page = read(dir / "report" / "subject-S01.html");
  const size_t second = page.find("<details class=\"trial-group\"><summary>Trials 101–130</summary>");
  ASSERT_NE(second, std::string::npos);
  EXPECT_NE(page.find("<details class=\"trial-group\" open><summary>Trials 1–100</summary>"), std::string::npos);
  const std::regex details(R"re(<details class="trial" data-trial="t(\d+)"(?: data-chunk="([^"]+)" data-slot="(\d+)")?)re");
  size_t n = 0;
  for (auto m = std::sregex_iterator(page.begin(), page.end(), details); m != std::sregex_iterator(); ++m, ++n) {
    EXPECT_EQ((*m)[1], std::to_string(n));
    EXPECT_EQ(static_cast<size_t>(m->position()) > second, n >= 100) << n;
    if (n < 3) {
      EXPECT_FALSE((*m)[2].matched);
      continue;
    }
    EXPECT_EQ((*m)[2], (n - 3) < 64 ? "subject-S01.trials-0000.js" : "subject-S01.trials-0001.js") << n;
    EXPECT_EQ((*m)[3], std::to_string((n - 3) % 64)) << n;
  }
  EXPECT_EQ(n, 130u);
  const std::string first = unpacked(dir / "report" / "subject-S01.trials-0000.js"),
                    last = unpacked(dir / "report" / "subject-S01.trials-0001.js");
  EXPECT_NE(first.find("data-figure=\"t66-d3\""), std::string::npos);
  EXPECT_NE(last.find("data-figure=\"t67-path\""), std::string::npos);
  EXPECT_NE(last.find("data-figure=\"t129-d3\""), std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(dir / "report" / "subject-S01.trials-0002.js"));
}

TEST(TrialList, CompactPathsKeepsTheShapeWithinTheTolerance) {
  using report::compact_paths;
  // Collinear points collapse to the ends; a 2 px bump stays; coordinates become relative, on
  // the half-pixel grid.
  EXPECT_EQ(compact_paths("<path d=\"M10.0 20.0L11.0 21.0L12.0 22.0L13.0 23.0\"/>"), "<path d=\"M10,20l3,3\"/>");
  EXPECT_EQ(compact_paths("<path d=\"M10.0,20.0L11.0,22.0L12.0,20.0\"/>"), "<path d=\"M10,20l1,2 1-2\"/>");
  EXPECT_EQ(compact_paths("<path d=\"M10.0,20.0L11.0,20.4L12.0,20.0\"/>"), "<path d=\"M10,20l2,0\"/>");
  EXPECT_EQ(compact_paths("<path d=\"M10.2,20.0L11.0,20.9L12.1,20.0\"/>"), "<path d=\"M10,20l1,1 1-1\"/>");
  EXPECT_EQ(compact_paths("<path d=\"M0.5,0.5L1.0,3.0L1.5,0.5Z\" fill=\"red\"/>"),
            "<path d=\"M.5,.5l.5,2.5 .5-2.5Z\" fill=\"red\"/>");
  // Any other form is left as it is.
  EXPECT_EQ(compact_paths("<path d=\"M1,1 C 2,2 3,3 4,4\"/><p d=\"x\">"), "<path d=\"M1,1 C 2,2 3,3 4,4\"/><p d=\"x\">");

  // A noisy line: every original point within 0.5 + 0.36 px of the simplified one, drawn from fewer points.
  std::string d = "M0.0 50.0";
  std::vector<std::pair<double, double>> original = {{0, 50}};
  for (int i = 1; i < 400; ++i) {
    const double x = i * 0.5, y = std::round(500 + 300 * std::sin(i / 40.0) + (i * 7919 % 7) - 3) / 10;
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, "L%.1f %.1f", x, y);
    d += buffer;
    original.emplace_back(x, y);
  }
  const std::string out = compact_paths("<path d=\"" + d + "\"/>");
  const std::regex number(R"(-?(\d+\.?\d*|\.\d+))");
  std::vector<double> values;
  const std::string body = out.substr(10, out.size() - 13);
  for (auto m = std::sregex_iterator(body.begin(), body.end(), number); m != std::sregex_iterator(); ++m) {
    values.push_back(std::stod(m->str()));
  }
  ASSERT_EQ(values.size() % 2, 0u);
  std::vector<std::pair<double, double>> kept = {{values[0], values[1]}};
  for (size_t i = 2; i < values.size(); i += 2) kept.emplace_back(kept.back().first + values[i], kept.back().second + values[i + 1]);
  EXPECT_LT(kept.size(), original.size() / 2);
  EXPECT_NEAR(kept.back().first, original.back().first, 0.25 + 1e-9);
  EXPECT_NEAR(kept.back().second, original.back().second, 0.25 + 1e-9);
  for (const auto& [x, y] : original) {
    double nearest = 1e9;
    for (size_t k = 0; k + 1 < kept.size(); ++k) {
      const auto [ax, ay] = kept[k];
      const auto [bx, by] = kept[k + 1];
      const double dx = bx - ax, dy = by - ay;
      const double t = std::clamp(((x - ax) * dx + (y - ay) * dy) / (dx * dx + dy * dy), 0.0, 1.0);
      nearest = std::min(nearest, std::hypot(x - (ax + t * dx), y - (ay + t * dy)));
    }
    EXPECT_LE(nearest, 0.5 + std::sqrt(0.5) / 2 + 1e-9) << "at x = " << x;
  }
}

TEST(TrialList, PackingRoundTrips) {
  const std::string html = "<figure data-figure=\"t1-path\">\\ \"quoted\" \n\t é</figure>";
  EXPECT_EQ(json_quote(html), "\"<figure data-figure=\\\"t1-path\\\">\\\\ \\\"quoted\\\" \\n\\t é</figure>\"");
  std::string large;
  for (int i = 0; i < 5000; ++i) large += html;
  EXPECT_EQ(inflate(z85_decode(report::deflate_z85(large))), large);
  EXPECT_EQ(inflate(z85_decode(report::deflate_z85("a"))), "a");
  // Every padding (the deflated lengths vary with the input); never a quote or a backslash.
  std::set<char> pads;
  for (int n = 0; n < 64; ++n) {
    const std::string input = std::string(static_cast<size_t>(n), 'x') + std::to_string(n * 7919) + html.substr(0, n % 17);
    const std::string packed = report::deflate_z85(input);
    pads.insert(packed[0]);
    EXPECT_EQ(packed.find_first_of("\"\\"), std::string::npos);
    EXPECT_EQ(inflate(z85_decode(packed)), input) << n;
  }
  EXPECT_EQ(pads, (std::set<char>{'0', '1', '2', '3'}));
  EXPECT_EQ(report::chunk_file_name("subject-S~2F1.html", 12), "subject-S~2F1.trials-0012.js");
}

TEST(ReportOptions, ValidateNamesTheField) {
  report::ReportOptions o;
  o.lambda_points = 2;
  try {
    o.validate();
    FAIL();
  } catch (const OptionError& e) {
    EXPECT_STREQ(e.what(), "lambda_points = 2: must be at least 3");
  }
}

}  // namespace
}  // namespace motionkit
