#include "motionkit/smoothing/comparison_fir.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "motionkit/core/error.hpp"

namespace motionkit {

FirOptions comparison_fir(double cutoff_hz, double rate_hz, Eigen::Index samples) {
  if (!std::isfinite(cutoff_hz) || !(cutoff_hz > 0)) {
    throw OptionError("cutoff_hz = " + format_number(cutoff_hz) + ": must be finite and > 0");
  }
  if (!std::isfinite(rate_hz) || !(rate_hz > 0)) {
    throw OptionError("rate_hz = " + format_number(rate_hz) + ": must be finite and > 0");
  }
  if (samples < 3) throw OptionError("samples = " + std::to_string(samples) + ": must be at least 3");
  FirOptions o;
  o.cutoff_hz = std::min(cutoff_hz, 0.4 * rate_hz);
  const int most = std::max(3, static_cast<int>(samples / 3) | 1);
  o.taps = std::clamp(static_cast<int>(std::round(rate_hz / o.cutoff_hz)) | 1, 3, most);
  return o;
}

}  // namespace motionkit
