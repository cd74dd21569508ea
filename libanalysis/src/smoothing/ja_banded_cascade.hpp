#pragma once
// Internal: the cascades of the banded JA solve (ja_banded_steps.hpp). Defined here with internal
// linkage so that they inline into their one caller in each file (BandedJa::apply_inverse): an
// out-of-line copy ran 1.7× the instructions (callgrind, 10⁶ × 2 samples).

#include <Eigen/Core>
#include <algorithm>

#include "ja_banded_steps.hpp"

namespace motionkit::detail::banded {

// The causal and anticausal passes for D coordinates at once (their recursions interleave, which
// hides the latency of each): column c of `in` and `out` starts at c * stride; m rows; out may
// be in. With warm > 0 (and m ≥ 4 warm) each pass also
// runs in two halves at once, twice the recursions in flight: the second half starts `warm` rows
// early from a zero state, writing nothing until its own rows, and the response to what it
// missed has decayed to 1e-20 of its peak by then (warm = the decay length of F⁻¹'s impulse
// response).
template <int D>
static void passes(const double* in, double* out, Eigen::Index stride, Eigen::Index m, double p, double r2, double q,
                   double scale, Eigen::Index warm) {
  auto input = [&](int c, Eigen::Index j) { return in[c * stride + j]; };
  if (warm <= 0 || m < 4 * warm) {
    double x1[D] = {}, dd[D] = {}, z[D] = {};
    for (Eigen::Index j = 0; j < m; ++j) {
#pragma GCC unroll 3
      for (int c = 0; c < D; ++c) out[c * stride + j] = cascade_step(input(c, j), x1[c], dd[c], z[c], p, r2, q);
    }
#pragma GCC unroll 3
    for (int c = 0; c < D; ++c) x1[c] = dd[c] = z[c] = 0.0;
    for (Eigen::Index j = m - 1; j >= 0; --j) {
#pragma GCC unroll 3
      for (int c = 0; c < D; ++c) {
        double& v = out[c * stride + j];
        v = cascade_step(v, x1[c], dd[c], z[c], p, r2, q) * scale;
      }
    }
    return;
  }
  // Lanes 0 … D−1: the first half of each coordinate, D … 2D−1: the second.
  double x1[2 * D] = {}, dd[2 * D] = {}, z[2 * D] = {};
  // Causal: the first half writes rows [0, h); the second runs from h − warm and writes [h, m).
  // (In place, the second half reads each row before the first half overwrites it.)
  {
    const Eigen::Index h = (m + warm) / 2, late = h - warm;
    for (Eigen::Index k = 0; k < warm; ++k) {
#pragma GCC unroll 3
      for (int c = 0; c < D; ++c) {
        out[c * stride + k] = cascade_step(input(c, k), x1[c], dd[c], z[c], p, r2, q);
        cascade_step(input(c, late + k), x1[D + c], dd[D + c], z[D + c], p, r2, q);
      }
    }
    const Eigen::Index both = std::min(h - warm, m - h);
    for (Eigen::Index k = 0; k < both; ++k) {
#pragma GCC unroll 3
      for (int c = 0; c < D; ++c) {
        out[c * stride + warm + k] = cascade_step(input(c, warm + k), x1[c], dd[c], z[c], p, r2, q);
        out[c * stride + h + k] = cascade_step(input(c, h + k), x1[D + c], dd[D + c], z[D + c], p, r2, q);
      }
    }
    for (int c = 0; c < D; ++c) {
      for (Eigen::Index j = warm + both; j < h; ++j) out[c * stride + j] = cascade_step(input(c, j), x1[c], dd[c], z[c], p, r2, q);
      for (Eigen::Index j = h + both; j < m; ++j) {
        out[c * stride + j] = cascade_step(input(c, j), x1[D + c], dd[D + c], z[D + c], p, r2, q);
      }
    }
  }
  for (int c = 0; c < 2 * D; ++c) x1[c] = dd[c] = z[c] = 0.0;
  // Anticausal: the second half writes rows [g, m) from m − 1 down; the first runs from
  // g + warm − 1 and writes [0, g) (it reads rows [g, g + warm) before the second half writes them).
  {
    const Eigen::Index g = (m - warm) / 2;
    for (Eigen::Index k = 0; k < warm; ++k) {
#pragma GCC unroll 3
      for (int c = 0; c < D; ++c) {
        double& v = out[c * stride + m - 1 - k];
        v = cascade_step(v, x1[D + c], dd[D + c], z[D + c], p, r2, q) * scale;
        cascade_step(out[c * stride + g + warm - 1 - k], x1[c], dd[c], z[c], p, r2, q);
      }
    }
    const Eigen::Index both = std::min(m - g - warm, g);
    for (Eigen::Index k = 0; k < both; ++k) {
#pragma GCC unroll 3
      for (int c = 0; c < D; ++c) {
        double& late = out[c * stride + m - 1 - warm - k];
        late = cascade_step(late, x1[D + c], dd[D + c], z[D + c], p, r2, q) * scale;
        double& early = out[c * stride + g - 1 - k];
        early = cascade_step(early, x1[c], dd[c], z[c], p, r2, q) * scale;
      }
    }
    for (int c = 0; c < D; ++c) {
      for (Eigen::Index j = m - 1 - warm - both; j >= g; --j) {
        double& v = out[c * stride + j];
        v = cascade_step(v, x1[D + c], dd[D + c], z[D + c], p, r2, q) * scale;
      }
      for (Eigen::Index j = g - 1 - both; j >= 0; --j) {
        double& v = out[c * stride + j];
        v = cascade_step(v, x1[c], dd[c], z[c], p, r2, q) * scale;
      }
    }
  }
}

// out = scale · F⁻ᵀ F⁻¹ in on rows [0, rows) of d columns (column c at c · stride), the causal
// pass then the anticausal one; out may be in. With warm > 0 and rows ≥ 4 warm each pass runs
// in two halves at once (twice the recursions in flight): the second half starts `warm` rows
// early from a zero state, and the response to what it missed has decayed to 1e-20 of its
// peak by its own rows when warm is the decay length of F⁻¹.
static void apply_cascades(const Cascade& s, const double* in, double* out, Eigen::Index stride, Eigen::Index rows,
                           Eigen::Index d, double scale, Eigen::Index warm) {
  for (Eigen::Index c = 0; c < d; c += 3) {
    const auto block = std::min<Eigen::Index>(3, d - c);
    const double* i = in + c * stride;
    double* o = out + c * stride;
    if (block == 3) passes<3>(i, o, stride, rows, s.p, s.r2, s.q, scale, warm);
    else if (block == 2) passes<2>(i, o, stride, rows, s.p, s.r2, s.q, scale, warm);
    else passes<1>(i, o, stride, rows, s.p, s.r2, s.q, scale, warm);
  }
}

}  // namespace motionkit::detail::banded
