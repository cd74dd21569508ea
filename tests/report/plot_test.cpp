// The report's SVG plots: tick placement and labels, escaping, thinning that keeps a line's
// extremes, log axes, clipping ids and legends.

#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <regex>

#include "motionkit/report/html.hpp"
#include "motionkit/report/plot.hpp"

namespace motionkit::report {
namespace {

TEST(NiceTicks, RoundStepsCoveringTheRange) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> centre(-1e3, 1e3), span(1e-6, 1e4);
  for (int k = 0; k < 500; ++k) {
    const double lo = centre(rng), hi = lo + span(rng);
    const auto ticks = nice_ticks(lo, hi);
    ASSERT_GE(ticks.size(), 2u) << lo << " " << hi;
    ASSERT_LE(ticks.size(), 11u);
    const double step = ticks[1] - ticks[0];
    const double mantissa = step / std::pow(10.0, std::floor(std::log10(step) + 1e-12));
    EXPECT_TRUE(std::abs(mantissa - 1) < 1e-6 || std::abs(mantissa - 2) < 1e-6 || std::abs(mantissa - 5) < 1e-6 ||
                std::abs(mantissa - 10) < 1e-6)
        << step;
    for (size_t i = 0; i < ticks.size(); ++i) {
      EXPECT_GE(ticks[i], lo - 1e-9 * step);
      EXPECT_LE(ticks[i], hi + 1e-9 * step);
      if (i) EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 1e-6 * step);
    }
  }
  EXPECT_TRUE(nice_ticks(1, 1).empty());
  EXPECT_TRUE(nice_ticks(NAN, 1).empty());
  EXPECT_EQ(nice_ticks(-1, 1), (std::vector<double>{-1, -0.5, 0, 0.5, 1}));
}

TEST(TickLabel, ShortAndWithoutNegativeZero) {
  EXPECT_EQ(tick_label(0.5, 0.5), "0.5");
  EXPECT_EQ(tick_label(2, 1), "2");
  EXPECT_EQ(tick_label(0.25, 0.05), "0.25");
  EXPECT_EQ(tick_label(-0.0, 0.1), "0.0");
  EXPECT_EQ(tick_label(250000, 50000), "2.5e+05");
  EXPECT_EQ(tick_label(0.0002, 0.0001), "0.0002");
}

TEST(EscapeXml, EveryMarkupCharacter) { EXPECT_EQ(escape_xml("a<b>&\"'"), "a&lt;b&gt;&amp;&quot;&#39;"); }

size_t count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t at = s.find(what); at != std::string::npos; at = s.find(what, at + 1)) ++n;
  return n;
}

TEST(Plot, LineIsThinnedButKeepsItsExtremes) {
  Plot p;
  p.y.min = -2;
  p.y.max = 2;
  Series s;
  for (int i = 0; i < 200000; ++i) {
    s.x.push_back(i * 1e-4);
    s.y.push_back(i == 123457 ? 1.9 : (i == 7 ? -1.9 : std::sin(i * 1e-3)));
  }
  p.series.push_back(s);
  const std::string svg = p.svg("f");
  EXPECT_LT(svg.size(), 60000u);  // a few points per pixel column, not 200000
  // The spikes survive: y pixel of 1.9 and −1.9 on the 280 px plot (plot area 30…236 px).
  const double top = 30 + (2 - 1.9) / 4 * 206, bottom = 30 + (2 + 1.9) / 4 * 206;
  char a[16], b[16];
  std::snprintf(a, sizeof a, " %.1f", top);
  std::snprintf(b, sizeof b, " %.1f", bottom);
  EXPECT_NE(svg.find(a), std::string::npos) << a;
  EXPECT_NE(svg.find(b), std::string::npos) << b;
}

TEST(Plot, NonFiniteValuesBreakTheLine) {
  Plot p;
  Series s;
  s.x = {0, 1, 2, 3, 4, 5};
  s.y = {0, 1, NAN, 3, 4, INFINITY};
  p.series.push_back(s);
  const std::string svg = p.svg("f");
  EXPECT_EQ(count(svg, "<path d="), 2u);  // [0, 1] and [3, 4]
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(Plot, LogAxisLeavesOutNonPositiveValuesAndLabelsDecades) {
  Plot p;
  p.x.log = p.y.log = true;
  Series s;
  s.x = {0, 1, 10, 100, 1000};
  s.y = {-1, 1, 100, 1e4, 1e6};
  p.series.push_back(s);
  const std::string svg = p.svg("f");
  EXPECT_NE(svg.find(">1000<"), std::string::npos);
  EXPECT_NE(svg.find(">1e+06<"), std::string::npos);
  EXPECT_EQ(svg.find("nan"), std::string::npos);
}

TEST(Plot, ClipPathIdLegendAndTitleAreEscaped) {
  Plot p;
  p.title = "jerk <x>";
  Series s;
  s.label = "A & B";
  s.x = {0, 1};
  s.y = {0, 1};
  p.series.push_back(s);
  const std::string svg = p.svg("t0-speed");
  EXPECT_NE(svg.find("<clipPath id=\"t0-speed-clip\">"), std::string::npos);
  EXPECT_NE(svg.find("clip-path=\"url(#t0-speed-clip)\""), std::string::npos);
  EXPECT_NE(svg.find("jerk &lt;x&gt;"), std::string::npos);
  EXPECT_NE(svg.find(">A &amp; B</text>"), std::string::npos);
  EXPECT_EQ(count(svg, "<svg"), 1u);
  EXPECT_EQ(count(svg, "</svg>"), 1u);
}

TEST(Plot, EqualAspectGivesBothAxesOneScale) {
  Plot p;
  p.equal_aspect = true;
  Series s;
  s.x = {0, 1};
  s.y = {0, 0.1};
  p.series.push_back(s);
  const std::string svg = p.svg("f");
  const std::regex path(R"re(d="M([\d.]+) ([\d.]+)L([\d.]+) ([\d.]+)")re");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(svg, m, path));
  const double dx = std::stod(m[3]) - std::stod(m[1]), dy = std::stod(m[2]) - std::stod(m[4]);
  EXPECT_NEAR(dy / dx, 0.1, 0.01);
}

// limits() is what svg() draws: the series that set the range, padded 4%; a series with
// sets_range = false (a spike) and fixed ends change nothing but what they say; a log axis in
// data units.
TEST(Plot, LimitsComeFromTheSeriesThatSetTheRange) {
  Plot p;
  Series s;
  s.x = {0, 10};
  s.y = {0, 1};
  Series spike = s;
  spike.y = {0, 1000};
  spike.sets_range = false;
  p.series = {s, spike};
  PlotLimits l = p.limits();
  EXPECT_NEAR(l.x_lo, -0.4, 1e-12);
  EXPECT_NEAR(l.x_hi, 10.4, 1e-12);
  EXPECT_NEAR(l.y_lo, -0.04, 1e-12);
  EXPECT_NEAR(l.y_hi, 1.04, 1e-12);
  p.y.min = 0.0;
  EXPECT_EQ(p.limits().y_lo, 0.0);
  p.series[1].sets_range = true;
  EXPECT_NEAR(p.limits().y_hi, 1040.0, 1e-9);
  Plot log;
  log.y.log = true;
  s.y = {1, 100};
  log.series = {s};
  l = log.limits();
  EXPECT_NEAR(l.y_lo, std::pow(10.0, -0.08), 1e-12);
  EXPECT_NEAR(l.y_hi, std::pow(10.0, 2.08), 1e-9);
}

// A legend beside the plot area (legend_outside) starts right of it, and the area narrows;
// a categorical axis labels its ticks 1 … n with the names.
TEST(Plot, LegendOutsideAndCategoricalTicks) {
  Plot p;
  p.x.categories = {"minimum jerk", "MACC"};
  p.x.min = 0.5;
  p.x.max = 2.5;
  Series bars;
  bars.kind = Series::Kind::bars;
  bars.label = "S01";
  bars.x = {0.6, 1.4, 1.6, 2.4};
  bars.y = {100, 0, 100};
  p.series = {bars};
  auto number = [](const std::string& svg, const std::string& pattern) {
    std::smatch m;
    EXPECT_TRUE(std::regex_search(svg, m, std::regex(pattern))) << pattern;
    return m.empty() ? NAN : std::stod(m[1]);
  };
  const std::string inside = p.svg("a");
  p.legend_outside = true;
  const std::string outside = p.svg("b");
  const double area_in = number(inside, "class=\"plot-area\" x=\"[0-9.]+\" y=\"[0-9.]+\" width=\"([0-9.]+)\"");
  const double area_x = number(outside, "class=\"plot-area\" x=\"([0-9.]+)\""),
               area_w = number(outside, "class=\"plot-area\" x=\"[0-9.]+\" y=\"[0-9.]+\" width=\"([0-9.]+)\"");
  const double legend_x = number(outside, "<g class=\"legend\"><rect x=\"([0-9.]+)\"");
  EXPECT_LT(area_w, area_in);
  EXPECT_GE(legend_x, area_x + area_w);
  EXPECT_LT(number(inside, "<g class=\"legend\"><rect x=\"([0-9.]+)\""), area_x + area_in);
  for (const std::string& svg : {inside, outside}) {
    EXPECT_NE(svg.find(">minimum jerk</text>"), std::string::npos);
    EXPECT_NE(svg.find(">MACC</text>"), std::string::npos);
    EXPECT_EQ(svg.find(">1.5</text>"), std::string::npos);  // no numeric ticks
  }
}

TEST(Html, SubjectPageNamesAreSafeAndDistinct) {
  EXPECT_EQ(subject_page_name("S01"), "subject-S01.html");
  EXPECT_EQ(subject_page_name("a b/c"), "subject-a~20b~2Fc.html");
  EXPECT_NE(subject_page_name("a b"), subject_page_name("a_b"));
  EXPECT_EQ(cell(NAN), "–");
  EXPECT_EQ(cell(0.123456), "0.1235");
}

}  // namespace
}  // namespace motionkit::report
