#pragma once
// Internal: the JA fit of an evenly sampled, gap-free trial with free ends, in the banded form
// of formulas.md §1 (b). In scaled time (unit steps τ_i = i, trapezoid weights
// w̃ = (½, 1, …, 1, ½)) the third derivative of the natural quintic spline is a quadratic spline
// Σ_j γ_j B_j, B_j the cardinal quadratic B-spline on [j, j + 3] (j = 0 … m − 1, m = N − 3),
// and the fit solves
//
//   A γ = Qᵀ y,   A = G + μ Qᵀ W̃⁻¹ Q,   r = y − μ W̃⁻¹ Q γ,   μ = λ̃⁻⁶,
//
// Q the third difference ((Qᵀ y)_j = y_{j+3} − 3 y_{j+2} + 3 y_{j+1} − y_j), G_jk = ∫ B_j B_k
// = (1, 26, 66, 26, 1) / 120. (From the normal equations λ̃⁶ W̃ (r − y) + Q G⁻¹ Qᵀ r = 0 with
// γ = G⁻¹ Qᵀ r; γᵀ G γ = ∫ |r'''|² dτ.)
//
// A is 7-diagonal and Toeplitz but for its corners. Forming it would bury G (entries ≈ 1) under
// μ Qᵀ Q (≈ 20 μ, 10⁹–10²⁰): the factorisation is taken from the symbol instead. With
// a(z) = g(z) + μ (2 − z − z⁻¹)³ = c f(z) f(1/z), f(z) = Π_k (1 − p_k z) over the three roots
// inside the unit circle (found as u_k = p_k − 1 to full relative precision),
//
//   A = c F Fᵀ + U C Uᵀ,
//
// F the unit lower-triangular Toeplitz matrix of f, and U C Uᵀ nonzero only in the first 3 × 3
// corner (the terms F's truncation drops, and the half weight of the first sample) and the last
// entry (the half weight of the last sample). (c F Fᵀ)⁻¹ is a causal and an anticausal cascade
// of a first-order and a second-order recursion, the latter in delta form so that its poles
// near z = 1 keep their precision; the corners follow by the Woodbury identity, whose columns
// (c F Fᵀ)⁻¹ U decay like |p|ⁿ away from their ends. The unknown is held as η = μ γ, a pair of
// doubles, so that e = r − y = W̃⁻¹ ∇³η (∇ the backward difference) needs no product: r − y
// lies far below η's last bit, and differences of a finely sampled, smooth sequence taken one
// at a time are exact in double (Sterbenz: neighbours within a factor 2). η is refined with
// residuals ρ = Δ³(y + e) − λ̃⁶ G η computed that way in plain double, but for the first and
// last few decay lengths, where they are taken in long double. Everything is O(N);
// derivatives are local, exact formulas of y, e and γ (docs/smoothing.md, "The banded form").
// The steps (symbol, cascades, corners, refinement, kinematics) each have their own source file
// (ja_banded_steps.hpp).

#include <Eigen/Core>
#include <array>
#include <vector>

#include "ja_banded_steps.hpp"
#include "ja_thresholds.hpp"
#include "motionkit/core/kinematics.hpp"

namespace motionkit::detail {

class BandedJa {
 public:
  using Wide = long double;
  using WideVector = Eigen::Matrix<Wide, Eigen::Dynamic, 1>;
  using Wide4 = Eigen::Matrix<Wide, 4, 4>;

  // Solves for y (N × d, N ≥ 8, no NaN; JaSystem passes N ≥ JaSolveThresholds::
  // banded_min_samples) at unit steps with λ̃⁶ = (λ · step)⁶ > 0. y must outlive the solution.
  // `refined`: refine() too (positions to their last bit and derivatives to working precision;
  // RSS, dof, log det and the penalty do not need it). Returns false where the refinement does
  // not converge (λΔt below ≈ 0.012; JaSolveThresholds::banded_*) or the symbol's roots are not
  // found; the state-space form then takes over.
  bool solve(const Eigen::MatrixXd& y, double lambda6, bool refined = true);
  // Refines η = μ γ, held as a pair of doubles, with residuals Qᵀ y − A γ = Δ³(y + e) −
  // λ̃⁶ G η: e = W̃⁻¹ ∇³η lies far below η's last bit (|∇³η| / |η| ≈ 1e-6 at λΔt = 0.02), and
  // the corners' correction cancels near the first end. One pass over the trial, then passes
  // over the first decay lengths. False when it does not converge.
  bool refine();

  double weighted_rss() const;  // Σ w̃_i |r_i − y_i|², all coordinates
  // r_i of one coordinate (as kinematics() gives it).
  double position_at(Eigen::Index i, Eigen::Index column) const { return (*y_)(i, column) + e_(i, column); }
  double penalty() const;       // ∫ |d³r/dτ³|² dτ = Σ γᵀ G γ, all coordinates
  double trace_hat() const { return trace_; }  // 3 + tr(A⁻¹ G), per coordinate
  // log det of the state-space information matrix H (ja_system.hpp):
  // det H = det(H_dd) λ̃^{6N} Π w̃ det(A) / det(G), H_dd H's block over the derivative states
  // (the Schur complement of H_dd is K + λ̃⁶ W̃, K = Q G⁻¹ Qᵀ the natural spline's penalty).
  double log_det() const { return log_det_; }

  // Position and derivatives 1 … last_order (≥ 2) at the knots into out.value (N × d, sized by
  // the caller), scaled-time derivative k multiplied by unscale[k].
  void kinematics(Kinematics& out, const std::array<double, 6>& unscale, int last_order) const;

  // After solve(): out = μ A⁻¹ rhs on rows [0, rows), column by column (rhs m × out.cols(),
  // column-major; rows < m: rhs is zero beyond a block whose response has decayed by `rows`);
  // out may be rhs. The cascades give (c F Fᵀ)⁻¹, the corners' Woodbury term the rest.
  void apply_inverse(const double* rhs, Eigen::MatrixXd& out, Eigen::Index rows) const;
  Eigen::Index unknowns() const { return m_; }  // m = N − 3

 private:
  using Cascade = banded::Cascade;
  // A column of V = (c F Fᵀ)⁻¹ U: values on rows [offset, offset + size), 0 elsewhere.
  struct Piece {
    Eigen::Index offset = 0;
    WideVector values;
    Wide at(Eigen::Index row) const {
      const Eigen::Index i = row - offset;
      return i >= 0 && i < values.size() ? values(i) : Wide(0);
    }
  };
  // The corners A − c F Fᵀ = U C Uᵀ and what the Woodbury identity needs of them: V's columns
  // (pieces_), S⁻¹ C (s_inv_c_) and det S, from F⁻¹'s impulse response h.
  void factor_corners(const std::vector<Wide>& h);
  // dof (trace_) and log det H (log_det_) of the factored system, from h as above.
  void summarise(const std::vector<Wide>& h);
  // log det H_dd − log det G for n samples (both free of λ).
  static double log_det_free_of_lambda(Eigen::Index n);
  // e_i = r_i − y_i = (∇³η)_i / w̃_i on rows [from, to) of e_, η = eta_ + eta_lo_.
  void update_errors(Eigen::Index from, Eigen::Index to);
  // η += rho_ on rows [0, rows), and e on the rows that changes ([0, rows + 3)).
  void accumulate(Eigen::Index rows);
  // ρ = Qᵀ y − A γ = Δ³(y + e) − λ̃⁶ G η on rows [0, rows), e formed from η (e_ is not read);
  // returns max |ρ|. The first and last wide_rows_ rows are computed by residual_wide.
  double residual(Eigen::MatrixXd& rho, Eigen::Index rows);
  // ρ on rows [from, to) of coordinate c into out, in long double with e from η directly: near
  // the ends the natural spline's boundary modes turn a residual's rounding into an error of e
  // ≈ ρ / λ̃³ that the residual itself barely sees (in double, positions at the ends were off
  // by 4e-14 of the range, against 2e-16 in the interior and for the state-space form).
  void residual_wide(Eigen::Index c, Eigen::Index from, Eigen::Index to, double* out);

  const Eigen::MatrixXd* y_ = nullptr;
  Eigen::Index n_ = 0, m_ = 0;
  Eigen::Index decay_ = 0;  // rows over which F⁻¹'s impulse response decays to 1e-20
  Eigen::Index wide_rows_ = 0;  // rows at each end whose residual is taken in long double
  std::vector<Wide> wide_eta_, wide_e_;  // residual_wide's η and e
  double mu_ = 0.0, lambda6_ = 0.0, c_ = 0.0;  // μ = 1 / λ̃⁶
  double rhs_scale_ = 0.0;                      // max |Qᵀ y|
  Cascade cascade_;
  std::array<Piece, 4> pieces_;
  std::array<Eigen::Index, 4> rows_{};  // U's rows: 0, 1, 2, m − 1
  Wide4 s_inv_c_;                        // S⁻¹ C
  Wide s_det_ = 1;                       // det S
  Eigen::MatrixXd eta_, eta_lo_;         // m × d: η = μ γ = eta_ + eta_lo_ (a pair of doubles)
  Eigen::MatrixXd rho_;                  // m × d: residuals and corrections
  Eigen::MatrixXd e_;                    // N × d: r − y
  bool lo_zero_ = true;                  // eta_lo_ is all zero (not yet written since the solve)
  double trace_ = 0.0, log_det_ = 0.0;
  double constant_ = 0.0;              // log_det_free_of_lambda(constant_samples_)
  Eigen::Index constant_samples_ = 0;
};

}  // namespace motionkit::detail
