// The banded solve's driver (ja_banded.hpp): the steps in order (ja_banded_steps.hpp), and
// what the fit's summary needs (RSS, penalty, dof, log det).
#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <vector>

#include "../core/memory.hpp"
#include "ja_banded.hpp"
#include "ja_system.hpp"

namespace motionkit::detail {

using banded::g0;
using banded::g1;
using banded::g2;

bool BandedJa::solve(const Eigen::MatrixXd& y, double lambda6, bool refined) {
  y_ = &y;
  n_ = y.rows();
  m_ = n_ - 3;
  const Eigen::Index m = m_, d = y.cols();
  mu_ = 1.0 / lambda6;
  lambda6_ = lambda6;
  const std::optional<Cascade> factored = banded::factor_symbol(lambda6);
  if (!factored) return false;
  cascade_ = *factored;
  c_ = cascade_.c();
  const std::vector<Wide> h = banded::impulse_response(cascade_, m);
  decay_ = static_cast<Eigen::Index>(h.size());
  wide_rows_ = 3 * decay_;
  factor_corners(h);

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
    for (Eigen::Index j = 0; j < m; ++j) b[j] = banded::third_difference(yc[j], yc[j + 1], yc[j + 2], yc[j + 3]);
  }
  rhs_scale_ = eta_.cwiseAbs().maxCoeff();
  apply_inverse(eta_.data(), eta_, m);
  lo_zero_ = true;  // eta_lo_ holds no values yet
  summarise(h);
  if (refined) return refine();
  update_errors(0, n_);
  return true;
}

void BandedJa::summarise(const std::vector<Wide>& h) {
  const Eigen::Index m = m_;
  const auto k_h = static_cast<Eigen::Index>(h.size());
  const Wide inv_c = Wide(1) / Wide(c_);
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
  log_det_ = constant_ + static_cast<double>(n_) * std::log(lambda6_) + 2.0 * std::log(0.5) +
             static_cast<double>(m) * std::log(c_) + std::log(std::abs(static_cast<double>(s_det_)));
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

}  // namespace motionkit::detail
