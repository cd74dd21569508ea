#include "motionkit/report/plot.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

namespace motionkit::report {

namespace {

constexpr double kLeft = 64, kRight = 14, kTop = 30, kBottom = 44;  // margins, px

// `v` with one decimal, as "%.1f" writes it (std::to_chars: the same digits, without printf's
// parsing of a format; a report of 10,000 trials writes hundreds of millions of them).
std::string px(double v) {
  char buffer[32];
  const auto end = std::to_chars(buffer, buffer + sizeof buffer, v, std::chars_format::fixed, 1);
  return end.ec == std::errc() ? std::string(buffer, end.ptr) : std::string("0");
}

struct Scale {
  double lo = 0, hi = 1;  // in data units (log10 of them on a log axis)
  double from = 0, to = 1;  // pixels
  bool log = false;
  double transform(double v) const { return log ? (v > 0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN()) : v; }
  double operator()(double v) const { return from + (transform(v) - lo) / (hi - lo) * (to - from); }
};

void widen(double& lo, double& hi, double v) {
  if (!std::isfinite(v)) return;
  lo = std::min(lo, v);
  hi = std::max(hi, v);
}

// The data range of one axis (in transformed units), from the series that set it.
void axis_range(const Axis& axis, double& lo, double& hi, const std::vector<double>& values) {
  lo = std::numeric_limits<double>::infinity();
  hi = -lo;
  for (double v : values) widen(lo, hi, axis.log ? (v > 0 ? std::log10(v) : NAN) : v);
  if (!(lo <= hi)) {
    lo = 0;
    hi = 1;
  }
  if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
    const double pad = std::max(std::abs(hi) * 0.1, axis.log ? 0.5 : 1e-9);
    lo -= pad;
    hi += pad;
  } else {
    const double pad = 0.04 * (hi - lo);
    lo -= pad;
    hi += pad;
  }
  auto fixed = [&](double v) { return axis.log ? std::log10(v) : v; };
  if (axis.min && (!axis.log || *axis.min > 0)) lo = fixed(*axis.min);
  if (axis.max && (!axis.log || *axis.max > 0)) hi = fixed(*axis.max);
  if (!(hi > lo)) hi = lo + 1;
}

struct Point {
  double x, y;
};

// Appends an SVG path command ('M' or 'L') to the point.
void path_to(std::string& d, char command, const Point& p) {
  d += command;
  d += px(p.x);
  d += ' ';
  d += px(p.y);
}

// Runs of finite points in pixels, thinned to each pixel column's first, lowest, highest and
// last point when a run is much denser than the pixels.
std::vector<std::vector<Point>> pixel_runs(const Series& s, const Scale& X, const Scale& Y, double plot_width) {
  std::vector<std::vector<Point>> runs(1);
  const size_t n = std::min(s.x.size(), s.y.size());
  for (size_t i = 0; i < n; ++i) {
    const double x = X(s.x[i]), y = Y(s.y[i]);
    if (!std::isfinite(x) || !std::isfinite(y)) {
      if (!runs.back().empty()) runs.emplace_back();
      continue;
    }
    runs.back().push_back({x, y});
  }
  for (auto& run : runs) {
    if (static_cast<double>(run.size()) <= 4 * plot_width) continue;
    std::vector<Point> thin;
    size_t i = 0;
    while (i < run.size()) {
      const double column = std::floor(run[i].x);
      size_t j = i, lowest = i, highest = i;
      while (j < run.size() && std::floor(run[j].x) == column) {
        if (run[j].y > run[lowest].y) lowest = j;  // pixels grow downwards
        if (run[j].y < run[highest].y) highest = j;
        ++j;
      }
      std::vector<size_t> keep = {i, lowest, highest, j - 1};
      std::sort(keep.begin(), keep.end());
      keep.erase(std::unique(keep.begin(), keep.end()), keep.end());
      for (size_t k : keep) thin.push_back(run[k]);
      i = j;
    }
    run = std::move(thin);
  }
  return runs;
}

std::string stroke(const Series& s) {
  std::string out = " stroke=\"" + s.color + "\" stroke-width=\"" + px(s.width) + "\"";
  if (s.dashed) out += " stroke-dasharray=\"5 3\"";
  if (s.opacity < 1) out += " stroke-opacity=\"" + px(s.opacity) + "\"";
  return out;
}

}  // namespace

const std::vector<std::string>& palette() {
  // Okabe–Ito, without yellow (too light on white).
  static const std::vector<std::string> colours = {"#0072B2", "#D55E00", "#009E73", "#CC79A7",
                                                   "#E69F00", "#56B4E9", "#000000"};
  return colours;
}

std::string escape_xml(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::vector<double> nice_ticks(double lo, double hi, int target) {
  std::vector<double> ticks;
  if (!(hi > lo) || !std::isfinite(lo) || !std::isfinite(hi) || target < 1) return ticks;
  const double rough = (hi - lo) / target;
  const double magnitude = std::pow(10.0, std::floor(std::log10(rough)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    step = m * magnitude;
    if (step >= rough) break;
  }
  for (double v = std::ceil(lo / step) * step; v <= hi + step * 1e-9; v += step) {
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0.0 : v);
  }
  return ticks;
}

std::string tick_label(double value, double step) {
  char buffer[32];
  const double a = std::abs(value);
  if (value != 0 && (a >= 1e5 || a < 1e-3)) {
    std::snprintf(buffer, sizeof buffer, "%.3g", value);
  } else {
    const int decimals = step > 0 ? std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9))) : 2;
    std::snprintf(buffer, sizeof buffer, "%.*f", std::min(decimals, 6), value);
  }
  std::string s = buffer;
  if (s.front() == '-' && s.find_first_not_of("-0.") == std::string::npos) s = s.substr(1);  // "-0.00" → "0.00"
  return s;
}

namespace {

// The legend's entries and box (px); `outside` (Plot::legend_outside with entries): drawn to
// the right of the plot area, which gives up its width.
struct LegendBox {
  std::vector<const Series*> entries;
  double w = 0, h = 0;
  bool outside = false;
};

LegendBox legend_box(const Plot& p) {
  LegendBox box;
  for (const Series& s : p.series) {
    if (!s.label.empty()) box.entries.push_back(&s);
  }
  size_t longest = 0;
  for (const auto* s : box.entries) longest = std::max(longest, s->label.size());
  box.w = 30 + 6.2 * static_cast<double>(longest);
  box.h = 6 + 15 * static_cast<double>(box.entries.size());
  box.outside = p.legend_outside && !box.entries.empty();
  return box;
}

// The plot area's width (px).
double plot_area_width(const Plot& p, const LegendBox& legend) {
  return p.width - kLeft - kRight - (legend.outside ? legend.w + 8 : 0.0);
}

// The scales of a plot (`plot_width` × `plot_height` px of plot area).
std::pair<Scale, Scale> scales(const Plot& p, double plot_width, double plot_height) {
  std::vector<double> xs, ys;
  for (const Series& s : p.series) {
    if (!s.sets_range) continue;
    switch (s.kind) {
      case Series::Kind::bars:
        xs.insert(xs.end(), s.x.begin(), s.x.end());
        ys.insert(ys.end(), s.y.begin(), s.y.end());
        if (!p.y.log) ys.push_back(0.0);
        break;
      case Series::Kind::vlines:
        xs.insert(xs.end(), s.x.begin(), s.x.end());
        break;
      case Series::Kind::band:
        xs.insert(xs.end(), s.x.begin(), s.x.end());
        ys.insert(ys.end(), s.y.begin(), s.y.end());
        ys.insert(ys.end(), s.y2.begin(), s.y2.end());
        break;
      default:
        xs.insert(xs.end(), s.x.begin(), s.x.end());
        ys.insert(ys.end(), s.y.begin(), s.y.end());
    }
  }
  Scale X, Y;
  X.log = p.x.log;
  Y.log = p.y.log;
  axis_range(p.x, X.lo, X.hi, xs);
  axis_range(p.y, Y.lo, Y.hi, ys);
  X.from = kLeft;
  X.to = kLeft + plot_width;
  Y.from = kTop + plot_height;  // y grows upwards
  Y.to = kTop;
  if (p.equal_aspect && !p.x.log && !p.y.log) {
    const double per_unit = std::min(plot_width / (X.hi - X.lo), plot_height / (Y.hi - Y.lo));
    const double cx = (X.lo + X.hi) / 2, cy = (Y.lo + Y.hi) / 2;
    X.lo = cx - plot_width / per_unit / 2;
    X.hi = cx + plot_width / per_unit / 2;
    Y.lo = cy - plot_height / per_unit / 2;
    Y.hi = cy + plot_height / per_unit / 2;
  }
  return {X, Y};
}

}  // namespace

PlotLimits Plot::limits() const {
  const std::pair<Scale, Scale> s = scales(*this, plot_area_width(*this, legend_box(*this)), height - kTop - kBottom);
  auto value = [](const Scale& scale, double v) { return scale.log ? std::pow(10.0, v) : v; };
  return {value(s.first, s.first.lo), value(s.first, s.first.hi), value(s.second, s.second.lo), value(s.second, s.second.hi)};
}

std::string Plot::svg(const std::string& id) const {
  const double w = width, h = height;
  const LegendBox legend = legend_box(*this);
  const std::vector<const Series*>& entries = legend.entries;
  const double box_w = legend.w, box_h = legend.h;
  const bool outside = legend.outside;
  const double plot_width = plot_area_width(*this, legend), plot_height = h - kTop - kBottom;
  const std::pair<Scale, Scale> scaled = scales(*this, plot_width, plot_height);
  const Scale &X = scaled.first, &Y = scaled.second;

  std::string out;
  out += "<svg xmlns=\"http://www.w3.org/2000/svg\" class=\"plot\" id=\"" + escape_xml(id) + "\" width=\"" + px(w) +
         "\" height=\"" + px(h) + "\" viewBox=\"0 0 " + px(w) + " " + px(h) + "\" role=\"img\" font-family=\"sans-serif\" "
         "font-size=\"11\">";
  out += "<title>" + escape_xml(title) + "</title>";
  out += "<rect class=\"plot-area\" x=\"" + px(kLeft) + "\" y=\"" + px(kTop) + "\" width=\"" + px(plot_width) +
         "\" height=\"" + px(plot_height) + "\" fill=\"#ffffff\" stroke=\"#9a9a9a\"/>";
  out += "<clipPath id=\"" + escape_xml(id) + "-clip\"><rect x=\"" + px(kLeft) + "\" y=\"" + px(kTop) + "\" width=\"" +
         px(plot_width) + "\" height=\"" + px(plot_height) + "\"/></clipPath>";

  // Ticks and grid.
  auto ticks_of = [](const Scale& s) {
    std::vector<double> ticks;
    if (!s.log) return nice_ticks(s.lo, s.hi);
    for (double k = std::ceil(s.lo); k <= s.hi; ++k) ticks.push_back(std::pow(10.0, k));
    if (ticks.size() < 2) {
      ticks.clear();
      for (double k = std::floor(s.lo); k <= std::ceil(s.hi); ++k) {
        for (double m : {1.0, 2.0, 5.0}) {
          const double v = m * std::pow(10.0, k);
          if (std::log10(v) >= s.lo && std::log10(v) <= s.hi) ticks.push_back(v);
        }
      }
    }
    if (ticks.size() < 2) {  // less than a factor of 2: round values in linear steps
      ticks.clear();
      for (double v : nice_ticks(std::pow(10.0, s.lo), std::pow(10.0, s.hi), 4)) {
        if (v > 0) ticks.push_back(v);
      }
    }
    return ticks;
  };
  auto label_of = [](const Scale& s, const std::vector<double>& ticks, double v, const Axis& axis) {
    if (!axis.categories.empty()) return axis.categories[static_cast<size_t>(v) - 1];
    if (s.log) {
      char buffer[32];
      std::snprintf(buffer, sizeof buffer, "%.4g", v);
      return std::string(buffer);
    }
    return tick_label(v, ticks.size() > 1 ? ticks[1] - ticks[0] : 0.0);
  };
  auto categorical = [](const Axis& axis, std::vector<double> ticks) {
    if (axis.categories.empty()) return ticks;
    ticks.clear();
    for (size_t i = 1; i <= axis.categories.size(); ++i) ticks.push_back(static_cast<double>(i));
    return ticks;
  };
  const auto xt = categorical(x, ticks_of(X)), yt = categorical(y, ticks_of(Y));
  out += "<g stroke=\"#e4e4e4\" stroke-width=\"1\">";
  for (double v : xt) out += "<line x1=\"" + px(X(v)) + "\" y1=\"" + px(kTop) + "\" x2=\"" + px(X(v)) + "\" y2=\"" + px(kTop + plot_height) + "\"/>";
  for (double v : yt) out += "<line x1=\"" + px(kLeft) + "\" y1=\"" + px(Y(v)) + "\" x2=\"" + px(kLeft + plot_width) + "\" y2=\"" + px(Y(v)) + "\"/>";
  out += "</g><g fill=\"#333333\">";
  for (double v : xt) {
    out += "<text x=\"" + px(X(v)) + "\" y=\"" + px(kTop + plot_height + 14) + "\" text-anchor=\"middle\">" +
           escape_xml(label_of(X, xt, v, x)) + "</text>";
  }
  for (double v : yt) {
    out += "<text x=\"" + px(kLeft - 5) + "\" y=\"" + px(Y(v) + 4) + "\" text-anchor=\"end\">" +
           escape_xml(label_of(Y, yt, v, y)) + "</text>";
  }
  out += "<text x=\"" + px(kLeft + plot_width / 2) + "\" y=\"" + px(h - 8) + "\" text-anchor=\"middle\">" +
         escape_xml(x.label) + "</text>";
  out += "<text transform=\"translate(14 " + px(kTop + plot_height / 2) + ") rotate(-90)\" text-anchor=\"middle\">" +
         escape_xml(y.label) + "</text>";
  out += "<text x=\"" + px(kLeft) + "\" y=\"18\" font-size=\"12\" font-weight=\"bold\">" + escape_xml(title) + "</text>";
  out += "</g>";

  // Data, clipped to the plot area.
  out += "<g clip-path=\"url(#" + escape_xml(id) + "-clip)\">";
  for (const Series& s : series) {
    switch (s.kind) {
      case Series::Kind::line: {
        for (const auto& run : pixel_runs(s, X, Y, plot_width)) {
          if (run.size() < 2) continue;
          std::string d;
          for (size_t i = 0; i < run.size(); ++i) path_to(d, i ? 'L' : 'M', run[i]);
          out += "<path d=\"" + d + "\" fill=\"none\"" + stroke(s) + " stroke-linejoin=\"round\"/>";
        }
        break;
      }
      case Series::Kind::points: {
        out += "<g fill=\"" + s.color + "\"" + (s.opacity < 1 ? " fill-opacity=\"" + px(s.opacity) + "\"" : "") + ">";
        for (size_t i = 0; i < std::min(s.x.size(), s.y.size()); ++i) {
          const double cx = X(s.x[i]), cy = Y(s.y[i]);
          if (std::isfinite(cx) && std::isfinite(cy)) {
            out += "<circle cx=\"" + px(cx) + "\" cy=\"" + px(cy) + "\" r=\"" + px(std::max(1.5, s.width + 1)) + "\"/>";
          }
        }
        out += "</g>";
        break;
      }
      case Series::Kind::band: {
        Series upper = s, lower = s;
        upper.y = s.y2;
        const auto top = pixel_runs(upper, X, Y, plot_width), bottom = pixel_runs(lower, X, Y, plot_width);
        for (size_t r = 0; r < std::min(top.size(), bottom.size()); ++r) {
          if (top[r].size() < 2 || bottom[r].size() < 2) continue;
          std::string d;
          for (size_t i = 0; i < top[r].size(); ++i) path_to(d, i ? 'L' : 'M', top[r][i]);
          for (size_t i = bottom[r].size(); i-- > 0;) path_to(d, 'L', bottom[r][i]);
          out += "<path d=\"" + d + "Z\" fill=\"" + s.color + "\" fill-opacity=\"" + px(s.opacity) + "\" stroke=\"none\"/>";
        }
        break;
      }
      case Series::Kind::bars: {
        for (size_t i = 0; i + 1 < s.x.size() && i < s.y.size(); ++i) {
          const double x0 = X(s.x[i]), x1 = X(s.x[i + 1]), top = Y(s.y[i]), base = y.log ? kTop + plot_height : Y(0.0);
          if (!std::isfinite(x0) || !std::isfinite(x1) || !std::isfinite(top) || s.y[i] <= 0) continue;
          out += "<rect x=\"" + px(x0) + "\" y=\"" + px(std::min(top, base)) + "\" width=\"" + px(std::max(0.5, x1 - x0 - 0.5)) +
                 "\" height=\"" + px(std::abs(base - top)) + "\" fill=\"" + s.color + "\" fill-opacity=\"" + px(s.opacity) + "\"/>";
        }
        break;
      }
      case Series::Kind::vlines: {
        for (double v : s.x) {
          const double cx = X(v);
          if (!std::isfinite(cx)) continue;
          out += "<line x1=\"" + px(cx) + "\" y1=\"" + px(kTop) + "\" x2=\"" + px(cx) + "\" y2=\"" + px(kTop + plot_height) +
                 "\"" + stroke(s) + "/>";
        }
        break;
      }
    }
  }
  out += "</g>";

  // Legend: to the right of the plot area (legend_outside), else inside it.
  if (!entries.empty()) {
    // Outside: beside the plot area's top; inside: the corner where the legend covers the
    // fewest data points (top right on a tie).
    double bx = outside ? kLeft + plot_width + 8 : kLeft + plot_width - box_w - 6, by = outside ? kTop : kTop + 6;
    size_t fewest = std::numeric_limits<size_t>::max();
    for (const auto& [cx, cy] : {std::pair<double, double>{kLeft + plot_width - box_w - 6, kTop + 6},
                                 {kLeft + 6, kTop + 6},
                                 {kLeft + plot_width - box_w - 6, kTop + plot_height - box_h - 6},
                                 {kLeft + 6, kTop + plot_height - box_h - 6}}) {
      if (outside) break;
      size_t covered = 0;
      for (const Series& s : series) {
        const size_t n = std::min(s.x.size(), std::max(s.y.size(), s.y2.size()));
        const size_t stride = std::max<size_t>(1, n / 2000);
        for (size_t i = 0; i < n; i += stride) {
          const double px_x = X(s.x[i]);
          for (const auto* ys : {&s.y, &s.y2}) {
            if (i >= ys->size() || s.kind == Series::Kind::vlines) continue;
            const double px_y = Y((*ys)[i]);
            covered += px_x >= cx - 4 && px_x <= cx + box_w + 4 && px_y >= cy - 4 && px_y <= cy + box_h + 4;
          }
        }
      }
      if (covered < fewest) {
        fewest = covered;
        bx = cx;
        by = cy;
      }
    }
    out += "<g class=\"legend\"><rect x=\"" + px(bx) + "\" y=\"" + px(by) + "\" width=\"" + px(box_w) + "\" height=\"" +
           px(box_h) + "\" fill=\"#ffffff\" fill-opacity=\"0.85\" stroke=\"#cccccc\"/>";
    for (size_t i = 0; i < entries.size(); ++i) {
      const Series& s = *entries[i];
      const double ly = by + 12 + 15 * static_cast<double>(i);
      if (s.kind == Series::Kind::points) {
        out += "<circle cx=\"" + px(bx + 13) + "\" cy=\"" + px(ly - 3) + "\" r=\"3\" fill=\"" + s.color + "\"/>";
      } else if (s.kind == Series::Kind::band || s.kind == Series::Kind::bars) {
        out += "<rect x=\"" + px(bx + 6) + "\" y=\"" + px(ly - 8) + "\" width=\"14\" height=\"9\" fill=\"" + s.color +
               "\" fill-opacity=\"" + px(std::max(0.3, s.opacity)) + "\"/>";
      } else {
        out += "<line x1=\"" + px(bx + 5) + "\" y1=\"" + px(ly - 3) + "\" x2=\"" + px(bx + 21) + "\" y2=\"" + px(ly - 3) +
               "\"" + stroke(s) + "/>";
      }
      out += "<text x=\"" + px(bx + 25) + "\" y=\"" + px(ly) + "\" fill=\"#333333\">" + escape_xml(s.label) + "</text>";
    }
    out += "</g>";
  }
  out += "</svg>";
  return out;
}

}  // namespace motionkit::report
