#pragma once
// The perturbation benchmark of paper 000 §V-C: a demonstration is reproduced by a kinematic
// integrator x_{k+1} = x_k + Δt (u_k + w_k) under perturbations (w: a velocity disturbance),
// by three controllers, each given the plant's position and its velocity state u_{k−1} (the
// last command; a disturbance shows in the position):
//   rtjamg          the RTJAMG command (rtjamg.hpp);
//   replay          open loop: u = the template's velocity at t (no correction);
//   minjerk-replan  at each step a minimum-jerk quintic from the plant's position, with the
//                   velocity and acceleration its previous plan had reached, to the template's
//                   end point at rest at T (at least two steps ahead); u = its mean velocity
//                   over the step.
// Scenarios (parameters drawn from a seed, `draws` per demonstration):
//   none            no perturbation;
//   push            at t_p ~ U(0.2, 0.6) T the plant is displaced by `magnitude` × extent in a
//                   random direction;
//   target          the end point moves by `magnitude` × extent in a random direction, along a
//                   minimum-jerk ramp over [t_a, t_a + 0.3 T], t_a ~ U(0.2, 0.5) T; the
//                   controllers know the displacement reached so far; the demonstration for
//                   the metrics is shifted by it;
//   generalization  the plant starts `magnitude` × extent away from the demonstration's start;
//   continuous      a constant velocity disturbance w over [t_a, t_a + 0.2 T] whose integral is
//                   `magnitude` × extent, t_a ~ U(0.2, 0.5) T.
// Metrics per run (unit of the demonstration; T its duration; Δt the control step):
//   spatial_error   mean over the steps in [0, T] of |x(t) − demonstration(t)| (matched in time;
//                   the demonstration linearly interpolated);
//   speed_error     mean over the same steps of | |ẋ(t)| − |template velocity(t)| |;
//   mean_jerk, max_jerk  |second difference of the commands| / Δt², mean and maximum over
//                   the run (the controller's jerk; a push's own jump is not the controller's);
//   final_error     |x − demonstration end| at the end of the run (T + W0).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "motionkit/core/table.hpp"
#include "motionkit/regeneration/rtjamg.hpp"

namespace motionkit {

struct BenchmarkOptions {
  std::vector<std::string> scenarios = {"push", "target", "generalization", "continuous"};
  int draws = 10;           // ≥ 1, per demonstration and scenario
  uint64_t seed = 1;
  double magnitude = 0.1;   // perturbation size as a fraction of the demonstration's extent, > 0
  RtjamgOptions rtjamg;
  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

struct BenchmarkRun {
  std::string scenario, method;
  int draw = 0;
  double extent = 0.0;        // the demonstration's bounding-box diagonal, unit
  double perturbation = 0.0;  // the perturbation's size, unit (0 for none)
  double spatial_error = 0.0, speed_error = 0.0, mean_jerk = 0.0, max_jerk = 0.0, final_error = 0.0;
};

// The runs of one demonstration (t in s, N × d samples) for every scenario, draw and method;
// `demonstration_index` enters the seed so that demonstrations get different draws.
// Throws InputError for a demonstration the JA filter cannot take.
std::vector<BenchmarkRun> benchmark_demonstration(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration,
                                                  size_t demonstration_index, const BenchmarkOptions& options);

// Columns method, draw, extent, perturbation, spatial_error, speed_error, mean_jerk,
// max_jerk, final_error (subject and trial are added by the caller).
Table benchmark_table(const std::vector<BenchmarkRun>& runs);

}  // namespace motionkit
