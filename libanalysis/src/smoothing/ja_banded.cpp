#include "ja_banded.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "../core/memory.hpp"
#include "ja_system.hpp"

namespace motionkit::detail {
namespace {

// G_jk = ∫ B_j B_k for |j − k| = 0, 1, 2 (cardinal quadratic B-splines: the quintic B-spline
// at the integers).
constexpr double g0 = 66.0 / 120, g1 = 26.0 / 120, g2 = 1.0 / 120;

// Δ³ of (v₀, v₁, v₂, v₃) = v₃ − 3v₂ + 3v₁ − v₀ as three rounds of first differences: on a
// finely sampled smooth sequence neighbours are within a factor 2, so each round is exact
// (Sterbenz) and only the rare round near a zero crossing rounds, by an ulp of a small value.
// (Grouped as (v₃ − v₀) + 3(v₁ − v₂) the product by 3 rounds at the size of a first difference.)
inline double third_difference(double v0, double v1, double v2, double v3) {
  const double f0 = v1 - v0, f1 = v2 - v1, f2 = v3 - v2;
  return (f2 - f1) - (f1 - f0);
}

// The same with the first differences exact (Knuth's two-sum: a − b = s + err): where the
// sequence changes sign its neighbours are not within a factor 2, and a first difference of η
// rounds at the size of η's change per step (1e-17 at λΔt = 0.025 against e ≈ 5e-4, which
// stalled the refinement at 1e-14 of the right-hand side); later rounds round at the size of
// a second or third difference, far smaller.
inline double third_difference_exact(double v0, double v1, double v2, double v3) {
  auto two_difference = [](double a, double b, double& err) {
    const double s = a - b, bb = s - a;
    err = (a - (s - bb)) - (b + bb);
    return s;
  };
  double e0, e1, e2;
  const double f0 = two_difference(v1, v0, e0), f1 = two_difference(v2, v1, e1), f2 = two_difference(v3, v2, e2);
  return ((f2 - f1) - (f1 - f0)) + ((e2 - e1) - (e1 - e0));
}

// Central second difference v₋ − 2v₀ + v₊ as a difference of first differences.
inline double second_difference(double before, double at, double after) { return (after - at) - (at - before); }

// One step of the cascade 1 / ((1 − p z⁻¹)(1 − p₂ z⁻¹)(1 − p₃ z⁻¹)): section 1 x, section 2 in
// delta form (d, z); returns the output z.
template <class T>
T cascade_step(T in, T& x1, T& dd, T& z, double p, double r2, double q) {
  x1 = in + p * x1;
  dd = x1 + r2 * dd - q * z;
  z += dd;
  return z;
}

// The causal and anticausal passes for D coordinates at once (their recursions interleave, which
// hides the latency of each): column c of `in` and `out` starts at c * stride; m rows; out may
// be in. With warm > 0 (and m ≥ 4 warm) each pass also
// runs in two halves at once, twice the recursions in flight: the second half starts `warm` rows
// early from a zero state, writing nothing until its own rows, and the response to what it
// missed has decayed to 1e-20 of its peak by then (warm = the decay length of F⁻¹'s impulse
// response).
template <int D>
void passes(const double* in, double* out, Eigen::Index stride, Eigen::Index m, double p, double r2, double q,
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
    const double* l = lo + (i0 - 2);
    if (!with_lo) {
      for (size_t k = 2; k < static_cast<size_t>(count); ++k) {
        o[k - 2] = ((f[k] - f[k - 1]) - (f[k - 1] - f[k - 2])) + ((err[k] - err[k - 1]) - (err[k - 1] - err[k - 2]));
      }
    } else {
      for (size_t k = 2; k < static_cast<size_t>(count); ++k) {
        o[k - 2] = (((f[k] - f[k - 1]) - (f[k - 1] - f[k - 2])) + ((err[k] - err[k - 1]) - (err[k - 1] - err[k - 2]))) +
               third_difference(l[k - 3], l[k - 2], l[k - 1], l[k]);
      }
    }
  }
}

}  // namespace

using Wide = BandedJa::Wide;
using Wide4 = BandedJa::Wide4;
using WideVector = BandedJa::WideVector;

std::optional<BandedJa::Cascade> BandedJa::factor_symbol(double lambda6) {
  // z³ a(z) = h(z) − μ (z − 1)⁶ with h(z) = z³ g(z) = (z + 26 z² + 66 z³ + 26 z⁴ + z⁵) / 120.
  // With z = 1 + u and u = λ̃ v (μ λ̃⁶ = 1): v⁶ = Σ_k h_k λ̃ᵏ vᵏ, h(1 + u) = Σ_k h_k uᵏ; for small λ̃
  // the roots are v ≈ the sixth roots of unity, so the monic polynomial is well scaled.
  const double lt = std::pow(lambda6, 1.0 / 6);
  const double a[6] = {0, 1, 26, 66, 26, 1};
  double hk[6] = {};
  for (int power = 1; power <= 5; ++power) {
    double binomial = 1.0;
    for (int k = 0; k <= power; ++k) {
      hk[k] += a[power] * binomial / 120;
      binomial = binomial * (power - k) / (k + 1);
    }
  }
  double coeff[6];  // of vᵏ on the right-hand side
  for (int k = 0; k < 6; ++k) coeff[k] = hk[k] * std::pow(lt, k);
  Eigen::Matrix<double, 6, 6> companion = Eigen::Matrix<double, 6, 6>::Zero();
  for (int k = 0; k < 5; ++k) companion(k + 1, k) = 1.0;
  for (int k = 0; k < 6; ++k) companion(k, 5) = coeff[k];
  const Eigen::EigenSolver<Eigen::Matrix<double, 6, 6>> eigen(companion, false);
  using Complex = std::complex<double>;
  std::vector<Complex> inside;
  for (int r = 0; r < 6; ++r) {
    Complex v = eigen.eigenvalues()(r);
    for (int iteration = 0; iteration < 4; ++iteration) {  // Newton on F(v) = v⁶ − Σ coeff_k vᵏ
      Complex f = v * v * v * v * v * v, df = 6.0 * v * v * v * v * v;
      Complex power = 1.0;
      for (int k = 0; k < 6; ++k) {
        f -= coeff[k] * power;
        if (k < 5) df -= static_cast<double>(k + 1) * coeff[k + 1] * power;
        power *= v;
      }
      const Complex step = f / df;
      if (!std::isfinite(step.real()) || !std::isfinite(step.imag())) break;
      v -= step;
    }
    const Complex u = lt * v;
    if (std::abs(1.0 + u) < 1.0) inside.push_back(u);
  }
  // The symbol is positive on the unit circle and its roots come in pairs (z, 1/z): three inside
  // (anything else would be a failed eigenvalue solve; the state-space form then solves).
  if (inside.size() != 3) return std::nullopt;
  // Section 1 takes the root nearest the real axis (one of a conjugate-closed triple is real).
  std::sort(inside.begin(), inside.end(), [](Complex x, Complex y) { return std::abs(x.imag()) < std::abs(y.imag()); });
  Cascade out;
  out.p = 1.0 + inside[0].real();
  out.one_minus_p = -inside[0].real();
  out.r2 = ((1.0 + inside[1]) * (1.0 + inside[2])).real();
  out.q = (inside[1] * inside[2]).real();
  for (int k = 0; k < 3; ++k) out.roots[static_cast<size_t>(k)] = 1.0 + (k == 0 ? Complex(inside[0].real(), 0.0) : inside[static_cast<size_t>(k)]);
  return out;
}

void BandedJa::apply_inverse(const double* rhs, Eigen::MatrixXd& out, Eigen::Index rows) const {
  const Eigen::Index m = m_, d = out.cols();
  const double scale = mu_ / c_;
  const Cascade& s = cascade_;
  for (Eigen::Index c = 0; c < d; c += 3) {
    const auto block = std::min<Eigen::Index>(3, d - c);
    const double* in = rhs + c * m;
    double* o = out.data() + c * m;
    if (block == 3) passes<3>(in, o, m, rows, s.p, s.r2, s.q, scale, decay_);
    else if (block == 2) passes<2>(in, o, m, rows, s.p, s.r2, s.q, scale, decay_);
    else passes<1>(in, o, m, rows, s.p, s.r2, s.q, scale, decay_);
  }
  // Woodbury: (c F Fᵀ + U C Uᵀ)⁻¹ = M⁻¹ − V S⁻¹ C Uᵀ M⁻¹, S = I + C Uᵀ V, V = M⁻¹ U. On a
  // leading block of rows (rows < m) the last row's term is left out: it has decayed there.
  const int corners = rows == m ? 4 : 3;
  Eigen::Matrix<Wide, 4, Eigen::Dynamic> ut_g = Eigen::Matrix<Wide, 4, Eigen::Dynamic>::Zero(4, d);
  for (int a = 0; a < corners; ++a) ut_g.row(a) = out.row(rows_[static_cast<size_t>(a)]).cast<Wide>();
  const Eigen::Matrix<Wide, 4, Eigen::Dynamic> beta = s_inv_c_ * ut_g;
  for (int k = 0; k < 4; ++k) {
    const Piece& piece = pieces_[static_cast<size_t>(k)];
    const Eigen::Index end = std::min(rows, piece.offset + piece.values.size());
    for (Eigen::Index c = 0; c < d; ++c) {
      double* o = out.col(c).data();
      for (Eigen::Index i = piece.offset; i < end; ++i) o[i] = static_cast<double>(o[i] - piece.values(i - piece.offset) * beta(k, c));
    }
  }
}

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

bool BandedJa::solve(const Eigen::MatrixXd& y, double lambda6, bool refined) {
  y_ = &y;
  n_ = y.rows();
  m_ = n_ - 3;
  const Eigen::Index m = m_, d = y.cols();
  mu_ = 1.0 / lambda6;
  lambda6_ = lambda6;
  const std::optional<Cascade> factored = factor_symbol(lambda6);
  if (!factored) return false;
  cascade_ = *factored;
  // a(1) = g(1) = 1 = c f(1)², f(1) = Π (1 − p_k) = −u₁ q.
  const double f_at_1 = cascade_.one_minus_p * cascade_.q;
  c_ = 1.0 / (f_at_1 * f_at_1);
  const Cascade& s = cascade_;
  const Wide inv_c = Wide(1) / Wide(c_);

  // Impulse response of F⁻¹ (h₀ = 1), until it has decayed to 1e-20 of its peak.
  std::vector<Wide> h;
  {
    Wide x1 = 0.0, dd = 0.0, z = 0.0, peak = 0.0;
    for (Eigen::Index j = 0; j < m; ++j) {
      h.push_back(cascade_step<Wide>(j == 0 ? 1.0 : 0.0, x1, dd, z, s.p, s.r2, s.q));
      peak = std::max(peak, std::abs(z));
      const Wide tol = 1e-20 * peak;
      if (j >= 32 && std::abs(x1) < tol && std::abs(dd) < tol && std::abs(z) < tol) break;
    }
  }
  const auto k_h = static_cast<Eigen::Index>(h.size());
  decay_ = k_h;
  wide_rows_ = 3 * decay_;

  // Corners: A − c F Fᵀ = U C Uᵀ, U = [e₀ e₁ e₂ e_{m−1}]. The top block holds the products of
  // f's coefficients that F's truncation drops, (C)_jk = c Σ_{l=1..3} f_{j+l} f_{k+l}, and the
  // half weight of sample 0 (W̃⁻¹ = 2 adds μ Q₀₀² = μ); the last entry the half weight of sample N − 1.
  const std::complex<double> p1 = s.roots[0], p2 = s.roots[1], p3 = s.roots[2];
  const double f[7] = {1.0, -(p1 + p2 + p3).real(), (p1 * p2 + p1 * p3 + p2 * p3).real(), -(p1 * p2 * p3).real(), 0, 0, 0};
  Wide4 corner = Wide4::Zero();
  for (int j = 0; j < 3; ++j) {
    for (int k = 0; k < 3; ++k) {
      for (int l = 1; l <= 3; ++l) corner(j, k) += Wide(c_) * f[j + l] * f[k + l];
    }
  }
  corner(0, 0) += mu_;
  corner(3, 3) = mu_;

  // V = (c F Fᵀ)⁻¹ U, column by column over the rows where it has not decayed, in long double.
  for (int j = 0; j < 3; ++j) {
    Piece& piece = pieces_[static_cast<size_t>(j)];
    const Eigen::Index length = std::min(m, k_h + j);
    piece.offset = 0;
    piece.values = WideVector::Zero(length);
    for (Eigen::Index i = j; i < length; ++i) piece.values(i) = h[static_cast<size_t>(i - j)];
    Wide x1 = 0.0, dd = 0.0, z = 0.0;
    for (Eigen::Index i = length - 1; i >= 0; --i) {
      piece.values(i) = cascade_step(piece.values(i), x1, dd, z, s.p, s.r2, s.q) * inv_c;
    }
  }
  {
    Piece& piece = pieces_[3];  // F⁻¹ e_{m−1} = e_{m−1}; the anticausal pass gives h reversed
    const Eigen::Index length = std::min(m, k_h);
    piece.offset = m - length;
    piece.values.resize(length);
    for (Eigen::Index i = 0; i < length; ++i) piece.values(length - 1 - i) = h[static_cast<size_t>(i)] * inv_c;
  }
  rows_ = {0, 1, 2, m - 1};
  Wide4 ut_v;
  for (int a = 0; a < 4; ++a) {
    for (int k = 0; k < 4; ++k) ut_v(a, k) = pieces_[static_cast<size_t>(k)].at(rows_[a]);
  }
  const Eigen::FullPivLU<Wide4> s_lu(Wide4(Wide4::Identity() + corner * ut_v));
  s_inv_c_ = s_lu.solve(corner);

  // η = μ A⁻¹ Qᵀ y in double (refined below or by refine()).
  if (eta_.rows() != m || eta_.cols() != d) {
    eta_.resize(m, d);
    eta_lo_.resize(m, d);
    rho_.resize(m, d);
    e_.resize(n_, d);
    for (Eigen::MatrixXd* buffer : {&eta_, &eta_lo_, &rho_, &e_}) prefer_huge_pages(*buffer);
  }
  for (Eigen::Index c = 0; c < d; ++c) {  // Qᵀ y, vectorised (inside the recursion it made the pass throughput-bound)
    const double* yc = y.col(c).data();
    double* b = eta_.col(c).data();
    for (Eigen::Index j = 0; j < m; ++j) b[j] = third_difference(yc[j], yc[j + 1], yc[j + 2], yc[j + 3]);
  }
  rhs_scale_ = eta_.cwiseAbs().maxCoeff();
  apply_inverse(eta_.data(), eta_, m);
  lo_zero_ = true;  // eta_lo_ holds no values yet

  // dof = tr(hat) = N − μ tr(A⁻¹ Qᵀ W̃⁻¹ Q) = 3 + tr(A⁻¹ G), with
  // tr((c F Fᵀ)⁻¹ G) = (1/c) Σ_ℓ G_ℓ (2 − [ℓ = 0]) Σ_{i ≤ m−1−ℓ} (m − ℓ − i) h_i h_{i+ℓ}
  // ((F⁻ᵀ F⁻¹)_{j,j+ℓ} = Σ_{i=0}^{m−1−j−ℓ} h_i h_{i+ℓ}) and the Woodbury term tr(S⁻¹ C Vᵀ G V).
  Wide banded_trace = 0.0;
  const double g_lag[3] = {g0, 2 * g1, 2 * g2};
  for (int lag = 0; lag < 3; ++lag) {
    const Eigen::Index last = std::min(m - 1 - lag, k_h - 1 - lag);
    Wide sum = 0.0;
    for (Eigen::Index i = 0; i <= last; ++i) {
      sum += static_cast<Wide>(m - lag - i) * h[static_cast<size_t>(i)] * h[static_cast<size_t>(i + lag)];
    }
    banded_trace += g_lag[lag] * sum;
  }
  Wide4 vgv = Wide4::Zero();
  for (int k = 0; k < 4; ++k) {
    const Piece& pk = pieces_[static_cast<size_t>(k)];
    const Eigen::Index lo = std::max<Eigen::Index>(0, pk.offset - 2);
    const Eigen::Index hi = std::min<Eigen::Index>(m, pk.offset + pk.values.size() + 2);
    for (Eigen::Index i = lo; i < hi; ++i) {
      const Wide gv = g0 * pk.at(i) + g1 * (pk.at(i - 1) + pk.at(i + 1)) + g2 * (pk.at(i - 2) + pk.at(i + 2));
      for (int l = 0; l < 4; ++l) vgv(l, k) += pieces_[static_cast<size_t>(l)].at(i) * gv;
    }
  }
  trace_ = static_cast<double>(3.0 + banded_trace * inv_c - Wide4(s_inv_c_ * vgv).trace());
  if (constant_samples_ != n_) {
    constant_ = log_det_free_of_lambda(n_);
    constant_samples_ = n_;
  }
  log_det_ = constant_ + static_cast<double>(n_) * std::log(lambda6) + 2.0 * std::log(0.5) +
             static_cast<double>(m) * std::log(c_) + std::log(std::abs(static_cast<double>(s_lu.determinant())));
  if (refined) return refine();
  update_errors(0, n_);
  return true;
}

bool BandedJa::refine() {
  const Eigen::Index m = m_;
  // One refinement over the whole trial; then the first end, where the corners' correction
  // leaves a residual (measured: ×5e-4 per pass at λΔt = 0.02), on a leading block long enough
  // for a correction there to decay: 3 decay lengths of residual, one more of response.
  const double scale = rhs_scale_;
  double last = residual(rho_, m);
  apply_inverse(rho_.data(), rho_, m);
  accumulate(m);
  const Eigen::Index window = std::min(m, 3 * decay_), block = std::min(m, 4 * decay_);
  for (int pass = 0;; ++pass) {
    rho_.middleRows(window, block - window).setZero();
    const double now = residual(rho_, window);
    // Converged below 1e-14 of the right-hand side (the floor measured ≈ 2e-16), or stalled
    // above it (at 6e-11 the first knot's acceleration was still off by 6e-7 of its range).
    if (now <= 1e-14 * scale) break;
    if (!(now < 0.25 * last)) {
      if (now <= 1e-12 * scale) break;
      return false;
    }
    if (pass == 8) return false;
    apply_inverse(rho_.data(), rho_, block);
    accumulate(block);
    last = now;
  }
  return true;
}

double BandedJa::log_det_free_of_lambda(Eigen::Index n) {
  const Eigen::Index m = n - 3;
  // log det G: LDLᵀ of the pentadiagonal Toeplitz (g0, g1, g2); the pivots settle within a few
  // dozen rows (g's roots are ≈ −0.43 and −0.04), the rest share the settled pivot.
  double log_det_g = 0.0;
  {
    double d1 = 0.0, d2 = 0.0, e1 = 0.0;  // D_{j−1}, D_{j−2}, l_{j−1,j−2}
    Eigen::Index j = 0;
    for (; j < m; ++j) {
      const double f = j >= 2 ? g2 / d2 : 0.0;
      const double e = j >= 1 ? (g1 - (j >= 2 ? f * e1 * d2 : 0.0)) / d1 : 0.0;
      const double dj = g0 - e * e * (j >= 1 ? d1 : 0.0) - f * f * (j >= 2 ? d2 : 0.0);
      log_det_g += std::log(dj);
      const bool settled = j >= 8 && std::abs(dj - d1) <= 1e-16 * dj;
      d2 = d1;
      d1 = dj;
      e1 = e;
      if (settled) {
        ++j;
        break;
      }
    }
    log_det_g += static_cast<double>(m - j) * std::log(d1);
  }
  // log det H_dd: H's block over the derivative states (r', r'') of the knots, from the prior
  // alone: interval i contributes δᵀ P δ, δ = B d_{i+1} + C d_i, P = Q(1)⁻¹. Block LDLᵀ with
  // 2 × 2 pivots S_i = D_i − Oᵀ S_{i−1}⁻¹ O, settled in the interior.
  const Mat3 p = interval_precision(1.0);
  Eigen::Matrix<double, 3, 2> b, c;
  b << 0, 0, 1, 0, 0, 1;
  c << -1, -0.5, -1, -1, 0, -1;
  const Eigen::Matrix2d first = c.transpose() * p * c, last = b.transpose() * p * b, middle = first + last;
  const Eigen::Matrix2d off = c.transpose() * p * b;
  double log_det_h = std::log(first.determinant());
  Eigen::Matrix2d pivot = first;
  Eigen::Index i = 1;
  for (; i < n - 1; ++i) {
    const Eigen::Matrix2d next = middle - off.transpose() * pivot.inverse() * off;
    log_det_h += std::log(next.determinant());
    const bool settled = (next - pivot).cwiseAbs().maxCoeff() <= 1e-16 * next.cwiseAbs().maxCoeff();
    pivot = next;
    if (settled) {
      ++i;
      break;
    }
  }
  log_det_h += static_cast<double>(std::max<Eigen::Index>(0, n - 1 - i)) * std::log(pivot.determinant());
  log_det_h += std::log((last - off.transpose() * pivot.inverse() * off).determinant());
  return log_det_h - log_det_g;
}

double BandedJa::weighted_rss() const {
  double rss = 0.0;
  for (Eigen::Index c = 0; c < e_.cols(); ++c) {
    const double* e = e_.col(c).data();
    double sum = 0.5 * (e[0] * e[0] + e[n_ - 1] * e[n_ - 1]);
    for (Eigen::Index i = 1; i < n_ - 1; ++i) sum += e[i] * e[i];
    rss += sum;
  }
  return rss;
}

double BandedJa::penalty() const {
  const Eigen::Index m = m_;
  double total = 0.0;
  for (Eigen::Index c = 0; c < eta_.cols(); ++c) {
    const double* g = eta_.col(c).data();
    double sum = 0.0;
    for (Eigen::Index j = 0; j + 2 < m; ++j) sum += g[j] * (g0 * g[j] + 2 * g1 * g[j + 1] + 2 * g2 * g[j + 2]);
    for (Eigen::Index j = std::max<Eigen::Index>(0, m - 2); j < m; ++j) {
      sum += g[j] * (g0 * g[j] + (j + 1 < m ? 2 * g1 * g[j + 1] : 0.0));
    }
    total += sum;
  }
  return total * lambda6_ * lambda6_;  // γ = λ̃⁶ η
}

namespace {

// Velocity and acceleration (and, with High, jerk, snap, crackle) at knots [from, to) of one
// coordinate, in scaled units times unscale (orders 3–5 in units of η: unscale carries λ̃⁶).
// With Checked, η_j is 0 outside [0, m). On piece [i, i+1] the fifth derivative is
// c_i = γ_i − 2γ_{i−1} + γ_{i−2}; at knot i the fourth is γ_{i−1} − γ_{i−2} and the third
// (γ_{i−1} + γ_{i−2}) / 2 (the quadratic B-splines' values and slopes at the knots). Taylor
// expansions of r at knot i to i ± 1 give
//   r_{i+1} + r_{i−1} − 2 r_i = r''_i + r⁽⁴⁾_i / 12 + (c_i − c_{i−1}) / 120,
//   r_{i+1} − r_{i−1} = 2 r'_i + r⁽³⁾_i / 3 + (c_i + c_{i−1}) / 120,
// the differences of r taken as differences of y plus differences of e (r itself is rounded
// to its last bit, far coarser than r'' Δt² at high rates): Δ²y and Δ²e nearly cancel, each is
// exact enough, and their sum is exact where they cancel.
struct KnotInputs {
  const double* eta;  // η, m entries
  const double* y;
  const double* e;  // r − y
  Eigen::Index m;
  double lambda6;
};

template <bool Checked>
double eta_at(const KnotInputs& in, Eigen::Index j) {
  if constexpr (Checked) return j >= 0 && j < in.m ? in.eta[j] : 0.0;
  else return in.eta[j];
}

// r''_i in scaled units (the end formulas need it unrounded by unscale).
template <bool Checked>
double second_at(const KnotInputs& in, Eigen::Index i) {
  const double gm1 = eta_at<Checked>(in, i - 1), gm2 = eta_at<Checked>(in, i - 2);
  const double left = gm1 - 2.0 * gm2 + eta_at<Checked>(in, i - 3), right = eta_at<Checked>(in, i) - 2.0 * gm1 + gm2;
  const double differences = second_difference(in.y[i - 1], in.y[i], in.y[i + 1]) + second_difference(in.e[i - 1], in.e[i], in.e[i + 1]);
  return differences - in.lambda6 * ((gm1 - gm2) / 12 + (right - left) / 120);
}

template <bool Checked, bool High>
void knots(const KnotInputs& in, Eigen::Index from, Eigen::Index to, const std::array<double, 6>& unscale,
           double* __restrict r, double* __restrict vel, double* __restrict acc, double* __restrict jerk,
           double* __restrict snap, double* __restrict crackle) {
  const double* __restrict y = in.y;
  const double* __restrict e = in.e;
  const double lambda6 = in.lambda6;
  for (Eigen::Index i = from; i < to; ++i) {
    r[i] = (y[i] + e[i]) * unscale[0];
    const double gm1 = eta_at<Checked>(in, i - 1), gm2 = eta_at<Checked>(in, i - 2);
    const double left = gm1 - 2.0 * gm2 + eta_at<Checked>(in, i - 3), right = eta_at<Checked>(in, i) - 2.0 * gm1 + gm2;
    const double third = 0.5 * (gm1 + gm2), fourth = gm1 - gm2;
    const double differences = second_difference(y[i - 1], y[i], y[i + 1]) + second_difference(e[i - 1], e[i], e[i + 1]);
    acc[i] = (differences - lambda6 * (fourth / 12 + (right - left) / 120)) * unscale[2];
    vel[i] = (0.5 * ((y[i + 1] - y[i - 1]) + (e[i + 1] - e[i - 1])) - lambda6 * (third / 6 + (right + left) / 240)) * unscale[1];
    if constexpr (High) {
      jerk[i] = third * unscale[3];
      snap[i] = fourth * unscale[4];
      crackle[i] = 0.5 * (left + right) * unscale[5];
    }
  }
}

template <bool High>
void all_knots(const KnotInputs& in, Eigen::Index n, const std::array<double, 6>& unscale, double* r, double* vel,
               double* acc, double* jerk, double* snap, double* crackle) {
  knots<true, High>(in, 1, 4, unscale, r, vel, acc, jerk, snap, crackle);
  knots<false, High>(in, 4, in.m, unscale, r, vel, acc, jerk, snap, crackle);
  knots<true, High>(in, in.m, n - 1, unscale, r, vel, acc, jerk, snap, crackle);
}

}  // namespace

void BandedJa::kinematics(Kinematics& out, const std::array<double, 6>& unscale, int last_order) const {
  const Eigen::Index n = n_, m = m_, d = eta_.cols();
  const Eigen::MatrixXd& y = *y_;
  // Orders 3–5 from γ = λ̃⁶ η: their unscaling factors take λ̃⁶ along.
  std::array<double, 6> high = unscale;
  for (int k = 3; k < 6; ++k) high[static_cast<size_t>(k)] *= lambda6_;
  for (Eigen::Index c = 0; c < d; ++c) {
    const KnotInputs in{eta_.col(c).data(), y.col(c).data(), e_.col(c).data(), m, lambda6_};
    const double* yc = in.y;
    const double* e = in.e;
    double* r = out.value[0].col(c).data();
    double* vel = out.value[1].col(c).data();
    double* acc = out.value[2].col(c).data();
    r[0] = (yc[0] + e[0]) * unscale[0];
    r[n - 1] = (yc[n - 1] + e[n - 1]) * unscale[0];
    if (last_order >= 5) {
      all_knots<true>(in, n, high, r, vel, acc, out.value[3].col(c).data(), out.value[4].col(c).data(), out.value[5].col(c).data());
    } else {
      all_knots<false>(in, n, high, r, vel, acc, nullptr, nullptr, nullptr);
      for (int k = 3; k <= last_order; ++k) {  // jerk alone, or jerk and snap
        double* v = out.value[static_cast<size_t>(k)].col(c).data();
        for (Eigen::Index i = 1; i < n - 1; ++i) {
          const double gm1 = i >= 1 && i - 1 < m ? in.eta[i - 1] : 0.0, gm2 = i >= 2 && i - 2 < m ? in.eta[i - 2] : 0.0;
          v[i] = (k == 3 ? 0.5 * (gm1 + gm2) : gm1 - gm2) * high[static_cast<size_t>(k)];
        }
      }
    }
    // Ends: r⁽³⁾ = r⁽⁴⁾ = 0 (natural), and r'' integrates the third derivative over the end piece.
    const double c_first = lambda6_ * eta_at<true>(in, 0), c_last = lambda6_ * eta_at<true>(in, n - 4);
    const double before_last_jerk = lambda6_ * 0.5 * (eta_at<true>(in, n - 3) + eta_at<true>(in, n - 4));
    const double before_last_snap = lambda6_ * (eta_at<true>(in, n - 3) - eta_at<true>(in, n - 4));
    const double a0 = second_at<true>(in, 1) - c_first / 6;
    const double v0 = (yc[1] - yc[0]) + (e[1] - e[0]) - a0 / 2 - c_first / 120;
    const double a_end = second_at<true>(in, n - 2) + before_last_jerk + before_last_snap / 2 + c_last / 6;
    const double v_end = (yc[n - 1] - yc[n - 2]) + (e[n - 1] - e[n - 2]) + a_end / 2 - c_last / 120;
    vel[0] = v0 * unscale[1];
    acc[0] = a0 * unscale[2];
    vel[n - 1] = v_end * unscale[1];
    acc[n - 1] = a_end * unscale[2];
    for (int k = 3; k <= std::min(last_order, 4); ++k) out.value[static_cast<size_t>(k)](0, c) = out.value[static_cast<size_t>(k)](n - 1, c) = 0.0;
    if (last_order >= 5) {
      out.value[5](0, c) = c_first * unscale[5];
      out.value[5](n - 1, c) = c_last * unscale[5];
    }
  }
}

}  // namespace motionkit::detail
