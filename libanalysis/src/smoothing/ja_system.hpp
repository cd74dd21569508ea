#pragma once
// Internal: the JA fit as a least-squares problem in the scaled knot states
// x_i = (r, dr/dτ, d²r/dτ²), τ = (t − t0)/s with s the median time step:
//
//   min  Σ_i |M_i (x_{i+1} − Φ(h_i) x_i)|² + λ̃⁶ Σ_i w̃_i (x_i,0 − y_i)²,
//
// where |M (x_{i+1} − Φ x_i)|² = min ∫ (d³r/dτ³)² over the interval given its end states
// (Mᵀ M = Q(h)⁻¹, Q the covariance of thrice-integrated unit white noise over h), λ̃ = λ s and
// w̃ = w / s. It is solved by a square-root information smoother: one small Householder QR
// per knot gives the block upper-bidiagonal factor R of H = RᵀR. Working with R instead of
// the normal equations H squares root the condition number (≈ (π/λ̃)³ instead of (π/λ̃)⁶),
// makes free ends exact (no diffuse prior), and gives log det H and the blocks of H⁻¹.
// Boundary conditions fix state entries at the first or last knot; they are eliminated.
//
// Evenly sampled, gap-free trials with free ends are solved in the banded form instead
// (ja_banded.hpp) wherever λΔt ≥ JaSolveThresholds::banded_min_lambda_step (ja_thresholds.hpp):
// exact too, ≈ 4× faster to solve, without the states' covariances. Bands switch such a system
// to the state-space form.

#include <Eigen/Core>
#include <array>
#include <limits>
#include <vector>

#include "ja_banded.hpp"
#include "ja_ends.hpp"
#include "ja_thresholds.hpp"
#include "motionkit/smoothing/ja.hpp"
#include "motionkit/smoothing/lambda_selection.hpp"

namespace motionkit::detail {

using Mat3 = Eigen::Matrix3d;
// One knot's state: rows = order 0–2, columns = coordinates, padded with zero columns to 3
// so that every block operation is a fixed-size 3 × 3 one.
using Block = Eigen::Matrix3d;

// Φ(h) and M(h) with Mᵀ M = Q(h)⁻¹ (scaled time).
Mat3 transition(double h);
Mat3 interval_precision(double h);  // Q(h)⁻¹
Mat3 interval_root(double h);       // M(h), upper triangular


class JaSystem {
 public:
  // `recycle`: an earlier system whose buffers this one takes over (left empty; JaSmoother).
  JaSystem(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, JaBoundary boundary, const EndState& start,
           const EndState& end, JaSystem* recycle = nullptr);

  // Factors and solves for λ (s⁻¹). `refined`: bring the states to working precision (needed
  // for derivatives 3–5; residuals and degrees of freedom do not need it). Throws InputError
  // when the data cannot determine the fit. Again at the λ of the last solve, nothing is
  // factored again: an unrefined solution is only refined when asked.
  void solve(double lambda, bool refined = true);
  // After solve(): the trace of the hat matrix (effective degrees of freedom), and with `keep`
  // the diagonal blocks of H⁻¹ and the (i, i+1) cross blocks (zero for fixed entries) for bands.
  // Done once per factorisation. `keep` moves a banded system to the state-space form (and
  // solves it again at the same λ).
  void compute_marginals(bool keep);

  // Whether the current solution is in the banded form (then states(), marginals() are empty
  // and banded_form() holds the fit); use_state_space() turns the banded form off from now on.
  bool banded() const { return banded_solution_; }
  bool banded_applies() const { return use_banded_; }  // even grid, no gaps, free ends
  void use_state_space();
  const BandedJa& banded_form() const { return banded_; }

  Eigen::Index knots() const { return tau_.size(); }
  Eigen::Index dims() const { return y_.cols(); }
  double scale() const { return scale_; }
  const Eigen::VectorXd& tau() const { return tau_; }

  double weighted_rss() const;    // Σ w̃_i |x_i,0 − y_i|², all coordinates
  double position_at(Eigen::Index i, Eigen::Index column) const;  // r_i of the current solution, unit of y
  double penalty_scaled() const;  // ∫ |d³r/dτ³|² dτ, all coordinates
  // log det H; in the banded form less a term that depends only on the sample times (so
  // differences between λ agree).
  double log_det() const { return log_det_; }
  double trace_hat() const;       // needs compute_marginals(…)
  double mean_weight() const { return mean_weight_; }
  Eigen::Index observed() const { return observed_; }
  Eigen::Index gaps() const { return knots() - observed_; }
  int nullity() const { return nullity_; }
  bool free_ends() const;                             // no entry fixed at either end
  bool corrected_ends() const { return corrected_; }  // JaBoundary::corrected: kinematics get the end correction
  double lambda() const { return solved_lambda_; }    // s⁻¹ of the last solve (NaN before)
  bool even_grid() const { return even_grid_; }       // taken as t_i = t₀ + i·scale() exactly
  const Eigen::VectorXd& weights() const { return w_; }  // w̃_i, 0 at gaps
  const Eigen::MatrixXd& data() const { return y_; }     // y_i, 0 at gaps
  double lambda_scaled6() const { return lambda6_; }

  // The state-space solution (while banded() they belong to an earlier solve, or are empty).
  const std::vector<Block>& states() const { return x_; }
  const std::vector<Mat3>& marginals() const { return sigma_; }
  const std::vector<Mat3>& cross_marginals() const { return cross_; }

 private:
  using Small = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 3, 3>;
  // One step of R in full state coordinates: fixed entries of a knot carry an identity row
  // in R_ii and zero rows in R_i,i+1, so their slot of the solution is 0 (value in fixed_part).
  struct Factor {
    Mat3 r_inv;   // R_ii⁻¹
    Mat3 r_next;  // R_i,i+1
  };

  // The state-space factorisation's forward sweep over the knots: what one knot's QR step
  // carries to the next.
  struct Sweep {
    Small prior_r, prior_z;  // information carried to the next knot (compact coordinates)
    // The steady-state transform of an even, gap-free stretch (its map [z_i; carried] =
    // steady_map [carried; a y_i], the factor and log det it repeats, the step and weight).
    bool steady = false;
    int steady_factor = -1;
    double steady_log_det = 0.0, steady_h = 0.0, steady_w = 0.0;
    Eigen::Matrix<double, 6, 4> steady_map;
    Block carried = Block::Zero();  // prior_z padded, in the steady stretch
    double root_h = -1.0, prev_h = -1.0, prev_w = -1.0;
    double smallest_change = std::numeric_limits<double>::infinity();  // of R on this even stretch
    int stalled = 0;     // steps since the change last reached a new low (below steady_floor)
    Mat3 m_phi, m_root;  // M(h) Φ(h) and M(h) of the last step length seen (root_h)
  };

  // solve() at the λ already solved: refines the solution if asked and not yet refined. Where
  // the banded form's refinement does not converge, the state-space form solves again.
  void refine_current();
  // The banded form at λ; false where it does not apply at this λΔt or does not converge.
  bool solve_banded(double lambda, bool refined);
  // The state-space form at λ: factor_state_space(), back substitution, refinement if asked.
  void solve_state_space(double lambda, bool refined);
  // R and z with R x = z (buffer_), knot by knot: steady_stretch where the transform is
  // frozen, interior_knot for the other knots with three free entries on both sides,
  // end_knot for the first and last knots and their neighbours. Sets log_det_.
  void factor_state_space(double lambda);
  // The square root of a knot's data weight λ̃⁶ w̃_i (0 at gaps and fixed positions).
  double data_root(Eigen::Index i) const;
  // Knots from i on that repeat the frozen steady-state transform; returns the first that
  // does not (always before the last two knots).
  Eigen::Index steady_stretch(Sweep& sweep, std::vector<Block>& z, Eigen::Index i);
  // An interior knot: the 7 × 9 QR unrolled at compile time; freezes the transform once R has
  // converged (JaSolveThresholds::steady_*).
  void interior_knot(Sweep& sweep, std::vector<Block>& z, Eigen::Index i, double a);
  // Any other knot, at its own size in compact coordinates of the free entries. Throws
  // InputError on a pivot below JaSolveThresholds::pivot.
  void end_knot(Sweep& sweep, std::vector<Block>& z, Eigen::Index i, double a);
  void update_interval(Sweep& sweep, Eigen::Index i) const;  // m_root, m_phi for h_(i)

  int width(Eigen::Index knot) const;                 // free entries at a knot
  Small free_columns(const Mat3& a, Eigen::Index knot) const;  // a · E_knot
  Block fixed_part(Eigen::Index knot) const;           // v_knot: fixed values, 0 elsewhere
  // A compact block (rows: free entries of row_knot; columns: free entries of col_knot, or
  // coordinates when col_knot < 0) in full state coordinates; identity_on_fixed puts 1 on the
  // diagonal of fixed entries.
  Mat3 embed(const Small& compact, Eigen::Index row_knot, Eigen::Index col_knot, bool identity_on_fixed) const;
  Block clear_fixed(Block g, Eigen::Index knot) const;  // zero the fixed entries' rows
  // One step of iterative refinement: the gradient of the least-squares objective at x_ in
  // long double, then x_ −= H⁻¹ (gradient / 2) through R. Returns the largest position
  // correction relative to the largest position.
  double refine();
  // u = R⁻¹ v by back substitution (u may be v), over the coordinate columns; padding 0.
  void back_substitute(const std::vector<Block>& v, std::vector<Block>& u) const;
  // refine() until a pass corrects by ≤ JaSolveThresholds::refine_step (≤ refine_passes).
  void refine_to_precision();

  double scale_ = 1.0;
  Eigen::VectorXd tau_, h_, w_;
  Eigen::MatrixXd y_;
  std::array<std::array<bool, 3>, 2> fixed_{};                 // [start/end][order]
  std::array<std::array<Eigen::RowVectorXd, 3>, 2> fixed_value_;  // scaled values
  double mean_weight_ = 1.0;
  Eigen::Index observed_ = 0;
  int nullity_ = 3;

  double lambda6_ = 0.0;
  double log_det_ = 0.0;
  // What the current factors hold: λ (NaN before the first solve), whether the states are
  // refined, whether the marginals (and their blocks, `keep`) are computed.
  double solved_lambda_ = std::numeric_limits<double>::quiet_NaN();
  bool refined_ = false, marginals_ = false, marginals_kept_ = false;
  std::vector<Factor> factors_;       // pool; steady steps share one entry
  std::vector<int> factor_of_;        // knot → index into factors_
  std::vector<Block> x_;
  std::vector<Block> buffer_;  // right-hand sides of solve(), gradients of refine()
  std::vector<Mat3> sigma_, cross_;
  double trace_ = 0.0;
  bool corrected_ = false;
  bool even_grid_ = false;  // t_i = t₀ + i·scale_ to JaSolveThresholds::even_grid of a step
  bool use_banded_ = false, banded_solution_ = false;
  BandedJa banded_;
};

// Position and derivatives 1–5 at the knots (sample times) of the current solution, in
// seconds and data units. Orders 0–2 are the states. Orders 3–5 (3 and 4 continuous, 5 the mean
// of the pieces on either side of a knot): in the banded form, locally from γ; otherwise, for
// λΔt < 1, exactly from the optimality conditions — the fifth derivative is constant on each
// piece and jumps by λ̃⁶ w̃_i (r_i − y_i) at interior knot i, so all three are sums along the
// trial, free of the cancellation of differencing states. They start at 0 (third, fourth) and
// at the jump of knot 0 (fifth) with free ends; with fixed end entries, at the values of the
// first piece's quintic, from the Hermite formula over a baseline of ≈ 3/λ̃ with the jumps
// inside it taken out. For λΔt ≥ 1 (where the sums cancel and differences do not), from the
// quintic Hermite pieces.
// With `spline`, also the fitted spline (the knot states). Orders 3–5 above `last_order` are
// left empty (last_order ≤ 2 skips them). A system with corrected ends gets the end correction
// (ja_ends.hpp) at every order returned, at `precision`; `correction` receives it (with its
// dof, which takes a second fit of each short problem).
Kinematics kinematics_at_knots(const JaSystem& system, const Eigen::VectorXd& t, JaSpline* spline = nullptr,
                               int last_order = 5, EndCorrection* correction = nullptr,
                               EndPrecision precision = EndPrecision::full);
// The same into `out`, whose buffers are reused where their sizes fit (orders above
// max(last_order, 2) are emptied, bands are left to the caller).
void kinematics_at_knots(const JaSystem& system, const Eigen::VectorXd& t, Kinematics& out, JaSpline* spline,
                         int last_order, EndCorrection* correction, EndPrecision precision);

// Adds posterior standard deviations (needs compute_marginals(true)): the covariance of the
// scaled states is noise_var · λ̃⁶ · mean(w̃) · H⁻¹, noise_var the per-sample noise variance.
// Orders 3–5 use the quintic piece to the right of each knot (left at the last).
void add_bands(const JaSystem& system, double noise_var, Kinematics& k);

// The result of a solved system (solve(options.lambda) and compute_marginals(options.bands)
// done): kinematics at the knots, spline and summary, bands with options.bands.
// Without `with_spline` the result's spline is left empty (a copy of the states saved when the
// caller evaluates only at the knots).
JaResult ja_result(const JaSystem& system, const Eigen::VectorXd& t, const JaOptions& options, bool with_spline = true);
// The same into `result`, reusing its buffers where their sizes fit.
void ja_result(const JaSystem& system, const Eigen::VectorXd& t, const JaOptions& options, bool with_spline,
               JaResult& result);

// select_lambda on a system of the samples (options validated; `fixed` is λ for mode fixed).
// Leaves the system solved, refined, at the chosen λ[0] with compute_marginals(false) done, so
// that the position fit need not be repeated.
LambdaChoice select_lambda(JaSystem& system, const Eigen::VectorXd& t, const Eigen::MatrixXd& y, LambdaMode mode,
                           const LambdaSearch& search, double fixed);

// Derivatives 3–5 (rows) at the left (s = 0) and right (s = h) ends of the quintic Hermite
// interpolant between states a and b over length h.
void hermite_high_orders(const Block& a, const Block& b, double h, Block& left, Block& right);

}  // namespace motionkit::detail
