// The refinement (ja_banded_steps.hpp): η to its last bit, with residuals Δ³(y + e) − λ̃⁶ G η
// formed from exact differences.
#include <algorithm>
#include <array>
#include <cmath>

#include "ja_banded.hpp"

namespace motionkit::detail {

using banded::g0;
using banded::g1;
using banded::g2;
using banded::third_difference;
using banded::third_difference_exact;

namespace {

// e_i = ∇³η_i for rows i ∈ [from, to) with η_{i−3} … η_i all inside (3 ≤ from, to ≤ m), as
// third_difference_exact of the high parts (+ third_difference of the low parts), into
// out[i − base]; each first difference and its rounding error is formed once, in chunks.
void interior_errors(const double* hi, const double* lo, bool with_lo, Eigen::Index from, Eigen::Index to, double* out,
                     Eigen::Index base) {
  constexpr Eigen::Index chunk = 1024;
  std::array<double, chunk + 2> f, err;  // f[k] + err[k] = η_i − η_{i−1} exactly, i = i0 − 2 + k
  for (Eigen::Index i0 = from; i0 < to; i0 += chunk) {
    const Eigen::Index count = std::min(to, i0 + chunk) - i0 + 2;
    for (Eigen::Index k = 0; k < count; ++k) {
      const double a = hi[i0 - 2 + k], b = hi[i0 - 3 + k], difference = a - b, part = difference - a;
      f[static_cast<size_t>(k)] = difference;
      err[static_cast<size_t>(k)] = (a - (difference - part)) - (b + part);
    }
    double* o = out + (i0 - base);  // o[k − 2] ↔ row i0 − 2 + k
    const double* l = lo + (i0 - 3);  // l[k] ↔ row i0 − 3 + k (k − 3 would wrap: k is unsigned)
    if (!with_lo) {
      for (size_t k = 2; k < static_cast<size_t>(count); ++k) {
        o[k - 2] = ((f[k] - f[k - 1]) - (f[k - 1] - f[k - 2])) + ((err[k] - err[k - 1]) - (err[k - 1] - err[k - 2]));
      }
    } else {
      for (size_t k = 2; k < static_cast<size_t>(count); ++k) {
        o[k - 2] = (((f[k] - f[k - 1]) - (f[k - 1] - f[k - 2])) + ((err[k] - err[k - 1]) - (err[k - 1] - err[k - 2]))) +
               third_difference(l[k - 2], l[k - 1], l[k], l[k + 1]);
      }
    }
  }
}

}  // namespace

void BandedJa::update_errors(Eigen::Index from, Eigen::Index to) {
  const Eigen::Index n = n_, m = m_;
  for (Eigen::Index c = 0; c < e_.cols(); ++c) {
    const double* hi = eta_.col(c).data();
    const double* lo = eta_lo_.col(c).data();
    double* e = e_.col(c).data();
    // ∇³η_i needs η_{i−3} … η_i, zero outside [0, m).
    auto at = [&](const double* v, Eigen::Index j) { return j >= 0 && j < m ? v[j] : 0.0; };
    auto edge = [&](Eigen::Index i) {
      double q = third_difference_exact(at(hi, i - 3), at(hi, i - 2), at(hi, i - 1), at(hi, i));
      if (!lo_zero_) q += third_difference(at(lo, i - 3), at(lo, i - 2), at(lo, i - 1), at(lo, i));
      e[i] = i == 0 || i == n - 1 ? 2 * q : q;
    };
    const Eigen::Index begin = std::max<Eigen::Index>(3, from), end = std::min(to, m);
    for (Eigen::Index i = from; i < std::min<Eigen::Index>(3, to); ++i) edge(i);
    interior_errors(hi, lo, !lo_zero_, begin, end, e, 0);
    for (Eigen::Index i = std::max(begin, end); i < to; ++i) edge(i);
  }
}

void BandedJa::accumulate(Eigen::Index rows) {
  const Eigen::Index d = eta_.cols();
  // In blocks that stay in cache, η += δ (η a pair of doubles: Knuth's two-sum of the high part
  // and low part + δ), then e on the same rows; e on the three rows after them last.
  constexpr Eigen::Index chunk = 2048;
  const bool fresh = lo_zero_;  // the low parts are not written yet: read them as 0
  if (fresh && rows < m_) eta_lo_.bottomRows(m_ - rows).setZero();
  lo_zero_ = false;
  for (Eigen::Index begin = 0; begin < rows; begin += chunk) {
    const Eigen::Index end = std::min(rows, begin + chunk);
    for (Eigen::Index c = 0; c < d; ++c) {
      double* hi = eta_.col(c).data();
      double* lo = eta_lo_.col(c).data();
      const double* delta = rho_.col(c).data();
      for (Eigen::Index j = begin; j < end; ++j) {
        const double a = hi[j], b = fresh ? delta[j] : lo[j] + delta[j], sum = a + b, b_part = sum - a;
        hi[j] = sum;
        lo[j] = (a - (sum - b_part)) + (b - b_part);
      }
    }
    update_errors(begin, end);
  }
  update_errors(rows, std::min(n_, rows + 3));
}

double BandedJa::residual(Eigen::MatrixXd& rho, Eigen::Index rows) {
  const Eigen::MatrixXd& y = *y_;
  // Near the ends (wide_rows_ ≥ 3 decay lengths ≥ 96 rows) in long double; in between in double,
  // where every row and its e_{j…j+3} are interior (no bounds).
  const Eigen::Index wide = std::min(rows, wide_rows_), tail = std::max(wide, std::min(rows, m_ - wide_rows_));
  double largest = 0.0;
  for (Eigen::Index c = 0; c < rho.cols(); ++c) {
    const double* hi = eta_.col(c).data();
    const double* lo = eta_lo_.col(c).data();
    const double* yc = y.col(c).data();
    double* out = rho.col(c).data();
    // e_j … e_{j+3} from η chunk by chunk (not from e_: one pass less over the trial). Δ³y and
    // Δ³e nearly cancel (their sum is Δ³r, ≈ 1e-6 of either at λΔt = 0.02): each is formed
    // exactly enough, then added (exact where they cancel). λ̃⁶ G η is ≈ Δ³r: η's low part
    // would change it by 1e-16 of that, far below the floor.
    constexpr Eigen::Index chunk = 2048;
    std::array<double, chunk + 3> e;
    for (Eigen::Index j0 = wide; j0 < tail; j0 += chunk) {
      const Eigen::Index j1 = std::min(tail, j0 + chunk);
      interior_errors(hi, lo, !lo_zero_, j0, j1 + 3, e.data(), j0);
      for (Eigen::Index j = j0; j < j1; ++j) {
        const size_t k = static_cast<size_t>(j - j0);
        const double b = third_difference(yc[j], yc[j + 1], yc[j + 2], yc[j + 3]);
        const double g_eta = g0 * hi[j] + g1 * (hi[j - 1] + hi[j + 1]) + g2 * (hi[j - 2] + hi[j + 2]);
        out[j] = (b + third_difference(e[k], e[k + 1], e[k + 2], e[k + 3])) - lambda6_ * g_eta;
      }
    }
    residual_wide(c, 0, wide, out);
    residual_wide(c, tail, rows, out);
    largest = std::max(largest, rho.col(c).head(rows).cwiseAbs().maxCoeff());
  }
  return largest;
}

void BandedJa::residual_wide(Eigen::Index c, Eigen::Index from, Eigen::Index to, double* out) {
  if (from >= to) return;
  const Eigen::Index n = n_, m = m_;
  const double* yc = y_->col(c).data();
  const double* hi = eta_.col(c).data();
  const double* lo = eta_lo_.col(c).data();
  const bool with_lo = !lo_zero_;  // (eta_lo_ is not written before the first accumulate)
  auto delta3 = [](Wide v0, Wide v1, Wide v2, Wide v3) { return ((v3 - v2) - (v2 - v1)) - ((v2 - v1) - (v1 - v0)); };
  // η on [from − 3, to + 2] and e = W̃⁻¹ ∇³η on [from, to + 3), each formed once.
  const Eigen::Index first = from - 3, count = to - from + 6;
  wide_eta_.resize(count);
  wide_e_.resize(to - from + 3);
  for (Eigen::Index k = 0; k < count; ++k) {
    const Eigen::Index j = first + k;
    wide_eta_[static_cast<size_t>(k)] = j >= 0 && j < m ? Wide(hi[j]) + (with_lo ? Wide(lo[j]) : Wide(0)) : Wide(0);
  }
  auto eta = [&](Eigen::Index j) { return wide_eta_[static_cast<size_t>(j - first)]; };
  for (Eigen::Index i = from; i < to + 3; ++i) {
    const Wide q = delta3(eta(i - 3), eta(i - 2), eta(i - 1), eta(i));
    wide_e_[static_cast<size_t>(i - from)] = i == 0 || i == n - 1 ? 2 * q : q;
  }
  for (Eigen::Index j = from; j < to; ++j) {
    const Wide* e = &wide_e_[static_cast<size_t>(j - from)];
    const Wide b = delta3(yc[j], yc[j + 1], yc[j + 2], yc[j + 3]);
    const Wide g_eta = g0 * eta(j) + g1 * (eta(j - 1) + eta(j + 1)) + g2 * (eta(j - 2) + eta(j + 2));
    out[j] = static_cast<double>((b + delta3(e[0], e[1], e[2], e[3])) - Wide(lambda6_) * g_eta);
  }
}


bool BandedJa::refine() {
  const Eigen::Index m = m_;
  // One refinement over the whole trial; then the first end, where the corners' correction
  // leaves a residual (measured: ×5e-4 per pass at λΔt = 0.02), on a leading block long enough
  // for a correction there to decay: 3 decay lengths of residual, one more of response.
  const double scale = rhs_scale_;
  const JaSolveThresholds& limits = ja_solve_thresholds;
  double last = residual(rho_, m);
  apply_inverse(rho_.data(), rho_, m);
  accumulate(m);
  const Eigen::Index window = std::min(m, 3 * decay_), block = std::min(m, 4 * decay_);
  for (int pass = 0;; ++pass) {
    rho_.middleRows(window, block - window).setZero();
    const double now = residual(rho_, window);
    // Converged, or stalled at the rounding floor; otherwise not converging
    // (JaSolveThresholds::banded_*).
    if (now <= limits.banded_converged * scale) break;
    if (!(now < limits.banded_shrink * last)) {
      if (now <= limits.banded_stalled * scale) break;
      return false;
    }
    if (pass == limits.banded_passes) return false;
    apply_inverse(rho_.data(), rho_, block);
    accumulate(block);
    last = now;
  }
  return true;
}

}  // namespace motionkit::detail
