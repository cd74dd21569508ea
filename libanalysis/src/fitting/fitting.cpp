#include "motionkit/fitting/fitting.hpp"

#include <cmath>
#include <cstdio>
#include <limits>

#include "motionkit/core/error.hpp"

namespace motionkit {

FitBounds fit_bounds(const Movement& m) {
  const double d = m.offset_t - m.onset_t;
  if (!(d > 0) || !std::isfinite(d)) {
    throw InputError("movement " + std::to_string(m.index) + ": offset_t " + format_number(m.offset_t) +
                     " s must be after onset_t " + format_number(m.onset_t) + " s");
  }
  FitBounds b;
  const bool window = m.method == "trial";
  b.t0_min = m.onset_t - d / 2;
  b.t0_max = window ? m.offset_t : m.onset_t + d / 2;
  b.T_min = window ? 0.0 : d / 2;
  b.T_max = 2 * d;
  const bool known = m.amplitude > 0 && std::isfinite(m.amplitude);
  b.L_min = known ? m.amplitude / 2 : 0.0;
  b.L_max = known ? 2 * m.amplitude : std::numeric_limits<double>::infinity();
  return b;
}

namespace {
std::string short_number(double v) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%.4g", v);
  return buffer;
}
}  // namespace

std::string fit_invalid_reason(const FitSummary& summary, const std::vector<BoundedValue>& values, double r2,
                               double min_r2) {
  if (!summary.converged) return "not converged: " + summary.message;
  for (const auto& v : values) {
    if (!std::isfinite(v.value)) return std::string(v.name) + " is not finite";
    const double range = v.upper - v.lower;
    const double tolerance = std::isfinite(range) ? 1e-6 * range : 0.0;
    if (v.value <= v.lower + tolerance || v.value >= v.upper - tolerance) {
      const bool low = v.value <= v.lower + tolerance;
      return std::string(v.name) + " = " + short_number(v.value) + " at or beyond its " + (low ? "lower" : "upper") +
             " bound " + short_number(low ? v.lower : v.upper);
    }
  }
  if (!(r2 >= min_r2)) return "r2 = " + short_number(r2) + " below " + short_number(min_r2);
  return "";
}

std::vector<FitWindow> fit_windows(const std::vector<Movement>& movements, double t_first, double t_last) {
  std::vector<FitWindow> windows;
  for (size_t i = 0; i < movements.size(); ++i) {
    FitWindow w{t_first, t_last};
    if (i > 0) w.start = std::min(movements[i - 1].offset_t, movements[i].onset_t);
    if (i + 1 < movements.size()) w.stop = std::max(movements[i + 1].onset_t, movements[i].offset_t);
    windows.push_back(w);
  }
  return windows;
}

}  // namespace motionkit
