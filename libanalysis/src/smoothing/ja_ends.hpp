#pragma once
// Internal: the boundary-bias correction of a free-end JA fit (JaBoundary::corrected;
// docs/smoothing.md "Corrected ends").
//
// A natural spline treats the data as continuing beyond each end as a quadratic: near a free
// end its jerk, snap and crackle are pulled towards zero over ≈ 2/λ s, whatever the signal
// does there. In the interior the fit reproduces every quintic (the response 1 − λ⁶/(λ⁶ + ω⁶)
// is O(ω⁶)); at an end only quadratics. So a signal's cubic, quartic and quintic terms at an
// end leave a residual r − y that is a combination of six boundary layers: the natural fit's
// errors on the monomials p_k(s) = (λs)^k / k!, k = 3, 4, 5, s the time from that end. The
// correction computes those layers (the fit of p_k on the trial's own times near the end,
// continued beyond the trial so that the far end does not interfere), fits the fit's residual
// by least squares on the six of them, and adds the fitted combination: f = S y + X θ,
// θ = argmin Σ w̃_i |(y − S y)_i − (X θ)_i|², shrunk towards 0 where the layers remove little
// more than noise. A signal that is a quintic near each end is then reproduced there to the
// interior's accuracy. X is a quintic spline on the same knots within its rows, so the
// corrected knot states still define the fit between knots.

#include <Eigen/Core>
#include <array>

#include "motionkit/core/kinematics.hpp"

namespace motionkit::detail {

class JaSystem;

// The boundary layers at one end, at the trial samples within 40/λ s of it (beyond, they are
// below e⁻²⁰ of their size at the end; see EndPrecision), in the trial's time direction.
struct EndLayers {
  Eigen::Index rows = 0;                 // samples covered, counted from that end
  std::array<Eigen::MatrixXd, 6> value;  // order q: rows × 3 (k = 3, 4, 5), per unit θ, 1/s^q
  Eigen::MatrixXd refit;                 // (I − S) of the layers' positions: rows × 3 (with dof)
};

struct EndCorrection {
  std::array<EndLayers, 2> ends;  // start, end
  Eigen::MatrixXd theta;          // 6 × d, unit of the data: start k = 3, 4, 5, then end (shrunk)
  Eigen::MatrixXd covariance;     // 6 × 6: covariance of θ per unit per-sample noise variance,
                                  // the shrinkage factors taken as fixed
  double dof = 0.0;               // added to the hat trace: Σ_e f_e tr_e(G (I − S) X), f_e the factors
  double rss_drop = 0.0;          // decrease of Σ w̃ |r − y|² (all coordinates), scaled weights
};

// How far the layers are followed: `full` to e⁻²⁰ of their size at the end (40/λ s), with
// derivatives 1–5; `search` to e⁻¹² (24/λ s), positions only (for the λ search's residuals and
// dof; EndLayers::value[1 … 5] are left empty).
enum class EndPrecision { full, search };

// Fits the correction of the solved free-end `system` (its last solve, at λ = system.lambda())
// from its residuals near the ends. t: the sample times. Without `with_dof`, dof is left 0
// and EndLayers::refit empty (one fit of each short problem instead of two). With `shrink`
// (the fits returned), each end's θ is shrunk towards 0 by max(0, 1 − 2d/D), D the residual
// its layers remove measured in units of the noise covariance near the ends (d coordinates);
// without (the λ search, whose criteria assume a linear fit), the least-squares θ.
EndCorrection fit_end_correction(const JaSystem& system, const Eigen::VectorXd& t,
                                 EndPrecision precision = EndPrecision::full, bool with_dof = true, bool shrink = true);

// Adds X θ to orders first … last of k (sized N × d at the knots).
void apply_end_correction(const EndCorrection& c, Kinematics& k, int first, int last);

// Adds the variance of X θ (per-sample noise variance noise_var) to k's bands.
void add_end_correction_bands(const EndCorrection& c, double noise_var, Kinematics& k);

}  // namespace motionkit::detail
