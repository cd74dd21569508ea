#pragma once
// Regeneration of a sampled template under new boundary conditions (paper 000 §III-A/B): the
// minimiser of ∫ |r'''|² dt + λ⁶ Σ_i w_i |r(t_i) − r0(t_i)|² over the template's time span
// with start and end position, velocity and acceleration given — the JA boundary-value
// problem of eq. 28–30, solved by the JA smoother's `given` mode. Affine invariant
// (eq. 40–41): regenerating M(r0) with M(B) gives M(r).

#include <Eigen/Core>
#include <vector>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/smoothing/ja.hpp"

namespace motionkit {

struct RegenerateOptions {
  double lambda = 8.0;  // s⁻¹, > 0 (paper 000 Fig. 3 uses 8)
  // New boundary conditions; an empty vector keeps the template's own value there.
  EndState start;
  EndState end;
  // Throws OptionError naming the field, the value and the rule.
  void validate(Eigen::Index dims) const;
};

struct Regeneration {
  JaSpline spline;
  Kinematics kinematics;  // at the template's times
  EndState start, end;    // the boundary conditions used (template's own where not given)
  JaSummary summary;      // penalty = ∫ |r'''|² dt; rss = Σ w_i |r − r0|² / mean(w)
};

// The template's own position, velocity and acceleration at its first (at_end = false) or
// last sample: a least-squares quintic in time over the 11 samples nearest that end (all when
// fewer), exact for polynomial templates of degree ≤ 5. Gap (NaN) rows are skipped. Throws
// InputError for fewer than 3 usable samples.
EndState template_end_state(const Eigen::VectorXd& t, const Eigen::MatrixXd& r0, bool at_end);

// Regenerates the template r0 (N × d at times t, s). Throws InputError for a template that
// cannot be regenerated (fewer than 3 samples), OptionError for bad options.
Regeneration regenerate(const Eigen::VectorXd& t, const Eigen::MatrixXd& r0, const RegenerateOptions& options);

// The trade-off of paper 000 Fig. 7 for one demonstration: regenerated with its own endpoint
// kinematics at each λ, the total jerk ∫ |r'''|² dt and the RMS distance to the samples.
struct TradeoffPoint {
  double lambda = 0.0;      // s⁻¹
  double total_jerk = 0.0;  // unit²/s⁵
  double error = 0.0;       // unit: sqrt(Σ w_i |r − r0|² / Σ w_i)
};
struct Tradeoff {
  std::vector<TradeoffPoint> points;  // in the order of the λ given
  double minimum_jerk = 0.0;  // ∫ |p'''|² of the quintic between the end states (the λ → 0 limit)
  double demonstration_jerk = 0.0;  // ∫ |r'''|² of the spline through the samples (λ = 20 / median Δt)
};
Tradeoff regeneration_tradeoff(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration,
                               const std::vector<double>& lambdas);

}  // namespace motionkit
