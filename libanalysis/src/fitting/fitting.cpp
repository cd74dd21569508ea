#include "motionkit/fitting/fitting.hpp"

namespace motionkit {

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
