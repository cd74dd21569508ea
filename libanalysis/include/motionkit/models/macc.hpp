#pragma once
// Minimum acceleration with constraints (MACC, paper 001 Lemma 2; formulas.md §5): the
// rest-to-rest 1-D trajectory minimising ∫ ẍ² dt with jerk bounded by −u_m1 ≤ j ≤ u_m2.
// Three cubic segments: jerk u_m2 on [0, t1], c0 on [t1, t2], u_m2 on [t2, T].

#include <Eigen/Core>

namespace motionkit {

struct MaccProfile {
  double L = 0.0;   // extent, > 0
  double T = 0.0;   // duration, s, > 0
  double u = 0.0;   // u_m2, upper jerk limit, ≥ 24 L/T³
  double t1 = 0.0;  // switching times, s
  double t2 = 0.0;
  double c0 = 0.0;  // jerk of the middle segment (negative)
};

// Builds the profile. Throws OptionError when L ≤ 0, T ≤ 0 or u < 24 L/T³ (infeasible).
MaccProfile macc_profile(double L, double T, double u);

// Derivative `order` (0 position … 3 jerk; 4 and 5 are zero between switches) at times t,
// clamped to [0, T] with the end state held outside.
Eigen::VectorXd evaluate(const MaccProfile& profile, const Eigen::VectorXd& t, int order);

// Peak speed at T/2: (T²u − sqrt(T u (T³u − 24 L))) / 8.
double macc_peak_speed(const MaccProfile& profile);

// True when the lower jerk limit u_m1 admits the profile: c0 ≥ −u_m1.
bool macc_lower_limit_feasible(const MaccProfile& profile, double u_m1);

}  // namespace motionkit
