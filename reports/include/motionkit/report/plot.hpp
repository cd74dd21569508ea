#pragma once
// Figures as inline SVG for the HTML report: a plot is a value (axes, series), rendered by
// svg() into one self-contained <svg> element — no scripts, fonts or files to fetch, so a
// report opens offline in any browser. Units belong in the axis labels.

#include <optional>
#include <string>
#include <vector>

namespace motionkit::report {

struct Series {
  enum class Kind {
    line,    // (x[i], y[i]) joined; a non-finite value breaks the line
    points,  // (x[i], y[i]) as dots
    band,    // the area between y (lower) and y2 (upper) over x
    bars,    // histogram: x holds n + 1 bin edges, y the n heights
    vlines,  // a vertical line at each x (event markers)
  };
  Kind kind = Kind::line;
  std::string label;             // legend entry; "" = not in the legend
  std::string color = "#1f77b4";
  double width = 1.5;            // stroke width, px
  bool dashed = false;
  double opacity = 1.0;          // fill opacity of bands and bars, stroke opacity otherwise
  bool sets_range = true;        // false: drawn (clipped) but not used for the axis range
  std::vector<double> x, y, y2;
};

struct Axis {
  std::string label;             // with its unit, e.g. "time (s)"
  bool log = false;              // base-10 scale; values ≤ 0 are left out
  std::optional<double> min, max;  // fixed ends; otherwise from the data, padded 4%
  std::vector<std::string> categories;  // non-empty: the tick labels at 1, 2, …, n instead of numbers
};

// The ends of a plot's axes, in data units (not log10 of them).
struct PlotLimits {
  double x_lo = 0, x_hi = 1, y_lo = 0, y_hi = 1;
};

struct Plot {
  std::string title;
  Axis x, y;
  std::vector<Series> series;
  int width = 440;               // px
  int height = 280;              // px
  bool equal_aspect = false;     // one unit is as long on both axes (paths)
  bool legend_outside = false;   // the legend right of the plot area, which narrows by its width (bars fill corners)
  // The plot as an <svg> element. `id` must be unique in the page (it names the clip path).
  // The legend goes in the corner of the plot area that hides the fewest data points, or
  // right of it (legend_outside).
  // Lines longer than about four points per pixel are thinned to each pixel column's first,
  // lowest, highest and last point, which keeps their look and their extremes.
  std::string svg(const std::string& id) const;
  // The axes' ends svg() draws: from the series that set the range (padded 4%), the fixed
  // ends, and equal_aspect.
  PlotLimits limits() const;
};

// Round tick positions covering [lo, hi]: about `target` of them at 1, 2 or 5 × 10^k steps.
std::vector<double> nice_ticks(double lo, double hi, int target = 5);

// A tick label: short, no trailing zeros, exponent notation for very large or small values.
std::string tick_label(double value, double step);

// `text` with &, <, >, " and ' escaped for HTML and SVG.
std::string escape_xml(const std::string& text);

// The series colours, in order (colour-blind-safe).
const std::vector<std::string>& palette();

}  // namespace motionkit::report
