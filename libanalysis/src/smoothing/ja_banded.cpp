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

// a − 3b + 3c − e, grouped so that nearly equal neighbours cancel first: (Qᵀ y)_j with
// (a, b, c, e) = (y_{j+3}, …, y_j), (Q γ)_i with (γ_{i−3}, …, γ_i).
template <class T>
T third_difference(T a, T b, T c, T e) {
  return (a - e) + 3 * (c - b);
}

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
// hides the latency of each): column c of `in` starts at in + c * stride_in, of `out` at
// out + c * stride_out; m rows. Without Differences the input is the right-hand side itself
// (out may be in).
template <int D, bool Differences>
void passes(const double* in, double* out, Eigen::Index stride_in, Eigen::Index stride_out, Eigen::Index m, double p,
            double r2, double q, double scale) {
  double x1[D] = {}, dd[D] = {}, z[D] = {};
  for (Eigen::Index j = 0; j < m; ++j) {
#pragma GCC unroll 3
    for (int c = 0; c < D; ++c) {
      const double* y = in + c * stride_in + j;
      const double b = Differences ? third_difference(y[3], y[2], y[1], y[0]) : y[0];  // Qᵀ y on the fly
      out[c * stride_out + j] = cascade_step(b, x1[c], dd[c], z[c], p, r2, q);
    }
  }
#pragma GCC unroll 3
  for (int c = 0; c < D; ++c) x1[c] = dd[c] = z[c] = 0.0;
  for (Eigen::Index j = m - 1; j >= 0; --j) {
#pragma GCC unroll 3
    for (int c = 0; c < D; ++c) {
      double& v = out[c * stride_out + j];
      v = cascade_step(v, x1[c], dd[c], z[c], p, r2, q) * scale;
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

template <bool Differences>
void BandedJa::apply_inverse(const double* rhs, Eigen::MatrixXd& out, Eigen::Index rows) const {
  const Eigen::Index m = m_, d = out.cols();
  const Eigen::Index stride = Differences ? n_ : m;
  const double inv_c = 1.0 / c_;
  const Cascade& s = cascade_;
  for (Eigen::Index c = 0; c < d; c += 3) {
    const auto block = std::min<Eigen::Index>(3, d - c);
    const double* in = rhs + c * stride;
    double* o = out.data() + c * m;
    if (block == 3) passes<3, Differences>(in, o, stride, m, rows, s.p, s.r2, s.q, inv_c);
    else if (block == 2) passes<2, Differences>(in, o, stride, m, rows, s.p, s.r2, s.q, inv_c);
    else passes<1, Differences>(in, o, stride, m, rows, s.p, s.r2, s.q, inv_c);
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

double BandedJa::residual(Eigen::MatrixXd& rho, Eigen::Index rows, double* rhs_scale) const {
  const Eigen::Index n = n_, m = m_;
  const Eigen::MatrixXd& y = *y_;
  double largest = 0.0, largest_rhs = 0.0;
  for (Eigen::Index c = 0; c < rho.cols(); ++c) {
    const double* hi = gamma_.col(c).data();
    const double* lo = gamma_lo_.col(c).data();
    const double* yc = y.col(c).data();
    auto g = [&](Eigen::Index j) -> Wide { return j >= 0 && j < m ? Wide(hi[j]) + Wide(lo[j]) : Wide(0); };
    // Row j needs γ_{j−2} … γ_{j+2} (G γ) and ζ_i = (Q γ)_i / w̃_i for samples i = j … j + 3
    // ((Q γ)_i = γ_{i−3} − 3γ_{i−2} + 3γ_{i−1} − γ_i): windows slid by one value per row.
    Wide w[6] = {g(-2), g(-1), g(0), g(1), g(2), g(3)};  // γ_{j−2} … γ_{j+3}
    auto zeta = [&](Eigen::Index i, Wide a, Wide b, Wide c, Wide e) -> Wide {  // γ_{i−3} … γ_i
      const Wide q = third_difference(a, b, c, e);
      return i == 0 || i == n - 1 ? 2 * q : q;
    };
    Wide z0 = zeta(0, 0, 0, 0, w[2]), z1 = zeta(1, 0, 0, w[2], w[3]), z2 = zeta(2, 0, w[2], w[3], w[4]);
    for (Eigen::Index j = 0; j < rows; ++j) {
      const Wide z3 = zeta(j + 3, w[2], w[3], w[4], w[5]);
      const Wide b = third_difference<Wide>(yc[j + 3], yc[j + 2], yc[j + 1], yc[j]);
      const Wide g_gamma = g0 * w[2] + g1 * (w[1] + w[3]) + g2 * (w[0] + w[4]);
      const Wide qt_zeta = third_difference(z3, z2, z1, z0);
      rho(j, c) = static_cast<double>(b - g_gamma - Wide(mu_) * qt_zeta);
      largest = std::max(largest, std::abs(rho(j, c)));
      largest_rhs = std::max(largest_rhs, static_cast<double>(std::abs(b)));
      z0 = z1;
      z1 = z2;
      z2 = z3;
      for (int k = 0; k < 5; ++k) w[k] = w[k + 1];
      w[5] = g(j + 4);
    }
  }
  if (rhs_scale) *rhs_scale = largest_rhs;
  return largest;
}

bool BandedJa::solve(const Eigen::MatrixXd& y, double lambda6, bool refined) {
  y_ = &y;
  n_ = y.rows();
  m_ = n_ - 3;
  const Eigen::Index m = m_, d = y.cols();
  mu_ = 1.0 / lambda6;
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

  // γ = A⁻¹ Qᵀ y in double (refined below or by refine()).
  if (gamma_.rows() != m || gamma_.cols() != d) {
    gamma_.resize(m, d);
    gamma_lo_.resize(m, d);
    rho_.resize(m, d);
    prefer_huge_pages(gamma_);
    prefer_huge_pages(gamma_lo_);
    prefer_huge_pages(rho_);
  }
  apply_inverse<true>(y.data(), gamma_, m);
  gamma_lo_.setZero();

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
  return !refined || refine();
}

bool BandedJa::refine() {
  const Eigen::Index m = m_, d = gamma_.cols();
  auto accumulate = [&](Eigen::Index rows) {
    for (Eigen::Index c = 0; c < d; ++c) {
      for (Eigen::Index j = 0; j < rows; ++j) {
        const Wide sum = Wide(gamma_(j, c)) + Wide(gamma_lo_(j, c)) + Wide(rho_(j, c));
        gamma_(j, c) = static_cast<double>(sum);
        gamma_lo_(j, c) = static_cast<double>(sum - Wide(gamma_(j, c)));
      }
    }
  };
  // One refinement over the whole trial; then the first end, where the corners' correction
  // leaves a residual (measured: ×5e-4 per pass at λΔt = 0.02), on a leading block long enough
  // for a correction there to decay: 3 decay lengths of residual, one more of response.
  double scale = 0.0;  // max |Qᵀ y|
  double last = residual(rho_, m, &scale);
  apply_inverse<false>(rho_.data(), rho_, m);
  accumulate(m);
  const Eigen::Index window = std::min(m, 3 * decay_), block = std::min(m, 4 * decay_);
  for (int pass = 0;; ++pass) {
    rho_.middleRows(window, block - window).setZero();
    const double now = residual(rho_, window);
    // Converged below 1e-13 of the right-hand side (the rounding floor is ≈ 5e-15; at 6e-11 the
    // first knot's acceleration was still off by 6e-7 of its range), or stalled at the floor.
    if (now <= 1e-13 * scale) break;
    if (!(now < 0.25 * last)) {
      if (now <= 1e-12 * scale) break;
      return false;
    }
    if (pass == 8) return false;
    apply_inverse<false>(rho_.data(), rho_, block);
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

BandedJa::Wide BandedJa::residual_at(Eigen::Index i, Eigen::Index c) const {
  const double* hi = gamma_.col(c).data();
  const double* lo = gamma_lo_.col(c).data();
  auto g = [&](Eigen::Index j) -> Wide { return j >= 0 && j < m_ ? Wide(hi[j]) + Wide(lo[j]) : Wide(0); };
  const Wide q = third_difference(g(i - 3), g(i - 2), g(i - 1), g(i));
  return -Wide(mu_) * (i == 0 || i == n_ - 1 ? 2 * q : q);
}

double BandedJa::weighted_rss() const {
  Wide rss = 0.0;
  for (Eigen::Index c = 0; c < gamma_.cols(); ++c) {
    for (Eigen::Index i = 0; i < n_; ++i) {
      const Wide e = residual_at(i, c);
      rss += (i == 0 || i == n_ - 1 ? 0.5 : 1.0) * e * e;
    }
  }
  return static_cast<double>(rss);
}

double BandedJa::penalty() const {
  const Eigen::Index m = m_;
  double total = 0.0;
  for (Eigen::Index c = 0; c < gamma_.cols(); ++c) {
    const double* g = gamma_.col(c).data();
    for (Eigen::Index j = 0; j < m; ++j) {
      const double next = j + 1 < m ? g[j + 1] : 0.0, after = j + 2 < m ? g[j + 2] : 0.0;
      total += g[j] * (g0 * g[j] + 2 * g1 * next + 2 * g2 * after);
    }
  }
  return total;
}

void BandedJa::kinematics(Kinematics& out, const std::array<double, 6>& unscale, int last_order) const {
  const Eigen::Index n = n_, m = m_, d = gamma_.cols();
  const Eigen::MatrixXd& y = *y_;
  for (Eigen::Index c = 0; c < d; ++c) {
    const double* g = gamma_.col(c).data();
    const double* lo = gamma_lo_.col(c).data();
    const double* yc = y.col(c).data();
    double* r = out.value[0].col(c).data();
    double* vel = out.value[1].col(c).data();
    double* acc = out.value[2].col(c).data();
    double* jerk = last_order >= 3 ? out.value[3].col(c).data() : nullptr;
    double* snap = last_order >= 4 ? out.value[4].col(c).data() : nullptr;
    double* crackle = last_order >= 5 ? out.value[5].col(c).data() : nullptr;
    // γ_j (and its low part), 0 outside [0, m): Checked near the ends, direct in the interior.
    auto gamma_at = [&]<bool Checked>(Eigen::Index j) {
      if constexpr (Checked) return j >= 0 && j < m ? g[j] : 0.0;
      else return g[j];
    };
    auto wide_at = [&]<bool Checked>(Eigen::Index j) -> Wide {
      if constexpr (Checked) return j >= 0 && j < m ? Wide(g[j]) + Wide(lo[j]) : Wide(0);
      else return Wide(g[j]) + Wide(lo[j]);
    };
    // Residual e_i = r_i − y_i = −μ (Q γ)_i / w̃_i from the pair of doubles, parked in the
    // acceleration column until the knot loop reads it; r_i = y_i + e_i.
    auto residual = [&]<bool Checked>(Eigen::Index i) {
      const Wide q = third_difference(wide_at.template operator()<Checked>(i - 3), wide_at.template operator()<Checked>(i - 2),
                                      wide_at.template operator()<Checked>(i - 1), wide_at.template operator()<Checked>(i));
      const Wide e = -Wide(mu_) * (Checked && (i == 0 || i == n - 1) ? 2 * q : q);
      acc[i] = static_cast<double>(e);
      r[i] = static_cast<double>(Wide(yc[i]) + e);
    };
    for (Eigen::Index i = 0; i < 3; ++i) residual.template operator()<true>(i);
    for (Eigen::Index i = 3; i < m; ++i) residual.template operator()<false>(i);
    for (Eigen::Index i = m; i < n; ++i) residual.template operator()<true>(i);

    // On piece [i, i+1] the fifth derivative is c_i = γ_i − 2γ_{i−1} + γ_{i−2}; at knot i the
    // fourth is γ_{i−1} − γ_{i−2} and the third (γ_{i−1} + γ_{i−2}) / 2 (the quadratic
    // B-splines' values and slopes at the knots). Taylor expansions of r at knot i to i ± 1 give
    //   r_{i+1} + r_{i−1} − 2 r_i = r''_i + r⁽⁴⁾_i / 12 + (c_i − c_{i−1}) / 120,
    //   r_{i+1} − r_{i−1} = 2 r'_i + r⁽³⁾_i / 3 + (c_i + c_{i−1}) / 120,
    // the differences of r taken as differences of y plus differences of e (r itself is
    // rounded to its last bit, far coarser than r'' Δt² at high rates).
    double first_acc = 0.0, last_acc = 0.0, before_last_jerk = 0.0, before_last_snap = 0.0;
    const double e0 = acc[0], e1 = acc[1];
    double e_prev = e0, e_cur = e1;  // e_{i−1}, e_i
    auto knot = [&]<bool Checked>(Eigen::Index i) {
      const double e_next = acc[i + 1];  // not yet overwritten
      const double gm1 = gamma_at.template operator()<Checked>(i - 1), gm2 = gamma_at.template operator()<Checked>(i - 2);
      const double left = gm1 - 2.0 * gm2 + gamma_at.template operator()<Checked>(i - 3);
      const double right = gamma_at.template operator()<Checked>(i) - 2.0 * gm1 + gm2;
      const double third = 0.5 * (gm1 + gm2), fourth = gm1 - gm2;
      const Wide second_difference =
          (Wide(yc[i + 1]) - 2 * Wide(yc[i]) + Wide(yc[i - 1])) + (Wide(e_next) - 2 * Wide(e_cur) + Wide(e_prev));
      const double second = static_cast<double>(second_difference) - fourth / 12 - (right - left) / 120;
      const double first = 0.5 * ((yc[i + 1] - yc[i - 1]) + (e_next - e_prev)) - third / 6 - (right + left) / 240;
      vel[i] = first * unscale[1];
      acc[i] = second * unscale[2];
      if (jerk) jerk[i] = third * unscale[3];
      if (snap) snap[i] = fourth * unscale[4];
      if (crackle) crackle[i] = 0.5 * (left + right) * unscale[5];
      if (Checked) {
        if (i == 1) first_acc = second;
        if (i == n - 2) {
          last_acc = second;
          before_last_jerk = third;
          before_last_snap = fourth;
        }
      }
      e_prev = e_cur;
      e_cur = e_next;
    };
    for (Eigen::Index i = 1; i < 4; ++i) knot.template operator()<true>(i);
    for (Eigen::Index i = 4; i < m; ++i) knot.template operator()<false>(i);
    for (Eigen::Index i = m; i < n - 1; ++i) knot.template operator()<true>(i);
    // Ends: r⁽³⁾ = r⁽⁴⁾ = 0 (natural), and r'' integrates the third derivative over the end piece.
    const double c_first = gamma_at.template operator()<true>(0), c_last = gamma_at.template operator()<true>(n - 4);
    const double a0 = first_acc - c_first / 6;
    const double v0 = (yc[1] - yc[0]) + (e1 - e0) - a0 / 2 - c_first / 120;
    const double a_end = last_acc + before_last_jerk + before_last_snap / 2 + c_last / 6;
    const double v_end = (yc[n - 1] - yc[n - 2]) + (e_cur - e_prev) + a_end / 2 - c_last / 120;
    vel[0] = v0 * unscale[1];
    acc[0] = a0 * unscale[2];
    vel[n - 1] = v_end * unscale[1];
    acc[n - 1] = a_end * unscale[2];
    if (jerk) jerk[0] = jerk[n - 1] = 0.0;
    if (snap) snap[0] = snap[n - 1] = 0.0;
    if (crackle) {
      crackle[0] = c_first * unscale[5];
      crackle[n - 1] = c_last * unscale[5];
    }
    if (unscale[0] != 1.0) {
      for (Eigen::Index i = 0; i < n; ++i) r[i] *= unscale[0];
    }
  }
}

}  // namespace motionkit::detail
