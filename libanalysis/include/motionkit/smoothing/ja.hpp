#pragma once
// The jerk-accuracy (JA) smoother (paper 000 §III-C; formulas.md §1): the exact minimiser of
//   ∫ |r'''|² dt + λ⁶ Σ_i w_i |r(t_i) − y_i|²
// over the whole trial, w_i the trapezoid quadrature weights of the sample times (so the sum
// approximates ∫ |r − y|² dt). The minimiser is a quintic smoothing spline with knots at the
// samples, C⁴ at the knots. It is computed exactly in O(N) time and memory: as a block-
// tridiagonal system in the knot states (r, r', r''), or, for evenly sampled, gap-free trials
// with free ends, in the banded form of its third derivative's B-spline coefficients — see
// docs/smoothing.md.
//
// With JaBoundary::corrected the free-end fit is corrected for its boundary bias: a natural
// spline's jerk, snap and crackle are pulled to zero over ≈ 2/λ s at each end, whatever the
// signal does there. The fit's residual near each end is regressed on the natural fit's own
// errors for cubic, quartic and quintic end terms (six boundary layers, shared by the
// coordinates) and the fitted layers are added — shrunk towards the natural fit where they
// remove little more than noise — so that a signal that is a quintic near an end is reproduced
// there as in the interior. The result is a quintic spline on the same knots (C⁴ to rounding)
// but no longer the minimiser above; the summary's dof, rss and noise_sd are
// the corrected fit's, log_det and penalty the natural fit's. docs/smoothing.md "Corrected ends".
//
// Interior frequency response λ⁶ / (λ⁶ + ω⁶): a zero-phase low-pass with corner ω = λ, i.e.
// cutoff λ / 2π Hz. Samples with a NaN coordinate are gaps: weight 0, bridged by the spline.

#include <Eigen/Core>
#include <memory>
#include <string>

#include "motionkit/core/kinematics.hpp"

namespace motionkit {

enum class JaBoundary {
  free,       // natural ends: the exact minimiser; jerk, snap and crackle pulled to 0 at the ends
  corrected,  // free ends with that boundary bias removed (see below)
  rest,       // velocity and acceleration zero at both ends
  given,      // the entries of JaOptions::start / end that are set (non-empty vectors) are imposed
};

// Prescribed state at one end; an empty vector leaves that derivative free.
struct EndState {
  Eigen::VectorXd position;      // d entries, unit of the data
  Eigen::VectorXd velocity;      // unit/s
  Eigen::VectorXd acceleration;  // unit/s²
};

struct JaOptions {
  double lambda = 25.0;               // s⁻¹, > 0; cutoff λ/2π Hz
  JaBoundary boundary = JaBoundary::free;
  EndState start;                     // with boundary = given
  EndState end;
  bool bands = false;                 // posterior standard deviations for every order
  bool spline = true;                 // also return JaResult::spline (a copy of orders 0–2: 3 N d doubles)
  double noise_sd = 0.0;              // for bands: per-sample noise SD; 0 = estimate from residuals
  // Throws OptionError naming the field, the value and the rule.
  void validate(Eigen::Index dims) const;
};

// What a JA fit reports besides the kinematics.
struct JaSummary {
  double lambda = 0.0;     // s⁻¹
  double cutoff_hz = 0.0;  // λ / 2π
  double dof = 0.0;        // effective degrees of freedom: trace of the hat matrix, per coordinate
  double noise_sd = 0.0;   // per-sample noise SD: given, or sqrt(weighted RSS / (n − dof)) per coordinate
  double rss = 0.0;        // Σ_i w_i |r(t_i) − y_i|² / mean(w), all coordinates
  double log_det = 0.0;    // log det of the (scaled) system matrix, for marginal likelihood
  double penalty = 0.0;    // ∫ |r'''|² dt of the fit
  Eigen::Index samples = 0;  // observed (non-gap) samples
  Eigen::Index gaps = 0;     // gap samples bridged
  int nullity = 3;           // dimension of the unpenalised polynomials left free by the boundary
};

// The fitted spline: the state (position, velocity, acceleration) at each knot; on each
// interval it is the quintic Hermite interpolant of the two end states.
struct JaSpline {
  Eigen::VectorXd knots;                 // s, strictly increasing, ≥ 2
  std::array<Eigen::MatrixXd, 3> state;  // order k = 0, 1, 2: N × d, unit/s^k
};

struct JaResult {
  JaSpline spline;  // empty with JaOptions::spline = false
  Kinematics kinematics;  // at the sample times
  JaSummary summary;
};

// Smooths samples y (N × d, NaN rows = gaps) at times t (s, strictly increasing, N ≥ 3) with
// a fixed λ. Throws InputError for fewer than 3 observed samples, OptionError for bad options.
JaResult ja_smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const JaOptions& options);

namespace detail {
class JaSystem;
}

// ja_smooth for trial after trial, keeping the buffers of the last call: the system's, and the
// result's, which the next call overwrites (a fit of 10⁶ × 2 samples writes ≈ 200 MB, so reuse
// saves the allocation and first touch of that memory). Trials of the same length reuse
// everything; other lengths reallocate what they must. Results are those of ja_smooth, bit for
// bit. Not thread-safe: one smoother per thread.
class JaSmoother {
 public:
  JaSmoother();
  ~JaSmoother();
  JaSmoother(JaSmoother&&) noexcept;
  JaSmoother& operator=(JaSmoother&&) noexcept;

  // The fit of (t, y), as ja_smooth; the reference is valid until the next call or destruction.
  // Throws as ja_smooth (the previous result is then unspecified).
  const JaResult& smooth(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, const JaOptions& options);

 private:
  std::unique_ptr<detail::JaSystem> system_;  // the last call's, whose buffers the next takes over
  JaResult result_;
};

// Position and derivatives 1–5 of the spline at times `at`. Outside [knots.front(),
// knots.back()] the end piece's polynomial is continued.
Kinematics evaluate(const JaSpline& spline, const Eigen::VectorXd& at);

}  // namespace motionkit
