#pragma once
// Internal: the thresholds of the JA solve (ja_system.hpp, ja_banded.hpp), in one place.

#include <Eigen/Core>

namespace motionkit::detail {

// Every numeric threshold of JaSystem's solve (ja_system.hpp): the grid test, the choice of the
// banded form and when it hands back to the state-space form, the state-space factorisation,
// the refinements and the covariance recursion. All are dimensionless (relative, or counts).
struct JaSolveThresholds {
  // An even grid: every time within this fraction of a step of t₀ + i·Δt. Taking such a grid
  // as τ_i = i moves the fit by about this fraction of its change over a step.
  double even_grid = 1e-8;
  // The banded form (ja_banded.hpp) takes trials of at least `banded_min_samples` (shorter ones
  // gain nothing) at λΔt ≥ `banded_min_lambda_step`: below it its refinement stops converging
  // (measured: converges at 0.015, not at 0.01), and the state-space form solves.
  Eigen::Index banded_min_samples = 16;
  double banded_min_lambda_step = 0.012;
  // The banded refinement (BandedJa::refine): its passes over the first end stop when the
  // largest residual is at most `banded_converged` of the right-hand side's largest entry (the
  // floor measured ≈ 2e-16), or when a pass leaves it above `banded_shrink` times the previous
  // pass's and it is at most `banded_stalled` (stalled at the floor); stalled above that, or
  // still shrinking after `banded_passes` passes, the refinement has not
  // converged (at 6e-11 the first knot's acceleration was still off by 6e-7 of its range) and
  // the state-space form solves instead.
  double banded_converged = 1e-14;
  double banded_shrink = 0.25;
  double banded_stalled = 1e-12;
  int banded_passes = 8;
  // Two step lengths (or two trapezoid weights) are equal when they differ by at most this,
  // relative: steps of an evenly sampled trial differ in their last bits only (t₀ + i·Δt
  // rounded), and 1e-10 lies far below any timing precision.
  double equal_step = 1e-10;
  // Freezing the steady-state transform on even, gap-free stretches: the relative change of the
  // carried factor R from one knot to the next. At or below `steady_change` it is at the
  // rounding floor (usually ≈ 3e-13). At small λΔt the floor can sit above that, so a change
  // at or below `steady_floor` that has not reached a new low for `steady_stalled` knots counts
  // as the floor too (a 10⁵-sample trial at λΔt ≈ 0.01 otherwise never froze).
  double steady_change = 1e-12;
  double steady_floor = 1e-11;
  int steady_stalled = 16;
  // A pivot of R (the end knots' factor) smaller than this times the block's largest entry
  // means the observed samples and boundary conditions do not determine the fit (InputError).
  // The interior pivots are never tested: R_ii there contains the interval's full-rank M Φ.
  double pivot = 1e-13;
  // Iterative refinement of the state-space solution: a further pass follows while the last
  // one moved the positions by more than `refine_step` of their largest value, up to
  // `refine_passes` passes in all. Each pass shrinks the error by ≈ cond(H)·ε (measured: a first
  // correction of 3e-9 relative is followed by 8e-17 at λΔt = 0.025 and 0.125), so a second
  // pass runs only after a large first correction.
  double refine_step = 1e-7;
  int refine_passes = 3;
  // The covariance recursion of compute_marginals() reuses the last cross block on a steady
  // stretch once Σ differs from Σ two knots back by at most this, relative to its largest entry.
  double steady_covariance = 1e-11;
};
inline constexpr JaSolveThresholds ja_solve_thresholds{};

}  // namespace motionkit::detail
