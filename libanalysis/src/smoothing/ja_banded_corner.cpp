// The corner correction (ja_banded_steps.hpp): A = c F Fᵀ + U C Uᵀ, inverted by the Woodbury
// identity around the cascades.
#include <Eigen/LU>
#include <algorithm>
#include <complex>

#include "ja_banded.hpp"
#include "ja_banded_cascade.hpp"

namespace motionkit::detail {

void BandedJa::factor_corners(const std::vector<Wide>& h) {
  const Eigen::Index m = m_;
  const auto k_h = static_cast<Eigen::Index>(h.size());
  const Cascade& s = cascade_;
  const Wide inv_c = Wide(1) / Wide(c_);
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
      piece.values(i) = banded::cascade_step(piece.values(i), x1, dd, z, s.p, s.r2, s.q) * inv_c;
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

  s_det_ = s_lu.determinant();
}

void BandedJa::apply_inverse(const double* rhs, Eigen::MatrixXd& out, Eigen::Index rows) const {
  const Eigen::Index m = m_, d = out.cols();
  banded::apply_cascades(cascade_, rhs, out.data(), m, rows, d, mu_ / c_, decay_);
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

}  // namespace motionkit::detail
