// The cascades (ja_banded_steps.hpp): (c F Fᵀ)⁻¹ as a causal and an anticausal recursion.
#include <algorithm>
#include <cmath>
#include <vector>

#include "ja_banded_steps.hpp"

namespace motionkit::detail::banded {

std::vector<Wide> impulse_response(const Cascade& s, Eigen::Index m) {
  std::vector<Wide> h;
  Wide x1 = 0.0, dd = 0.0, z = 0.0, peak = 0.0;
  for (Eigen::Index j = 0; j < m; ++j) {
    h.push_back(cascade_step<Wide>(j == 0 ? 1.0 : 0.0, x1, dd, z, s.p, s.r2, s.q));
    peak = std::max(peak, std::abs(z));
    const Wide tol = 1e-20 * peak;
    if (j >= 32 && std::abs(x1) < tol && std::abs(dd) < tol && std::abs(z) < tol) break;
  }
  return h;
}

}  // namespace motionkit::detail::banded
