#pragma once
// Real-time jerk-accuracy movement regeneration, RTJAMG (paper 000 §V-A). Offline, the
// demonstration is JA-filtered into a template r1(t). Online, at each control step at time t
// the window [t, t + W0] of the template is taken as a time polynomial (the quintic through
// the template's position, velocity and acceleration at both window ends) and six modes are
// superimposed on it (the closed form of eq. 34/39) so that the plan starts at the plant's
// state (position, velocity, zero acceleration) and ends at the template's (position,
// velocity, zero acceleration) at t + W0 (Algorithm 2's B1, B2). The command is the plan's
// mean velocity over the next control step, so a kinematic integrator lands on the plan.

#include <Eigen/Core>

#include "motionkit/regeneration/closed_form.hpp"
#include "motionkit/smoothing/ja.hpp"

namespace motionkit {

struct RtjamgOptions {
  double lambda = 100.0;           // s⁻¹, > 0: the plan's accuracy demand towards the template window
  double window = 0.2;             // W0, s, > 0
  double rate_hz = 100.0;          // control rate, Hz, > 0; the step 1/rate must be below W0
  double template_lambda = 200.0;  // s⁻¹, > 0: the offline JA filter of the demonstration (free ends; 32 Hz)
  // Throws OptionError naming the field, the value and the rule.
  void validate() const;
};

// The RTJAMG controller of one demonstration: its filtered template (held at rest at its end
// point after the last sample) and the 6 × 6 mode system of (λ, W0), factorised once.
class Rtjamg {
 public:
  // `t` (s, strictly increasing, ≥ 3 samples) and `demonstration` (N × d). Throws InputError
  // for a demonstration the JA filter cannot take, OptionError for bad options.
  Rtjamg(const Eigen::VectorXd& t, const Eigen::MatrixXd& demonstration, const RtjamgOptions& options);

  // The filtered template's position, velocity, acceleration at time s (from the
  // demonstration's first sample); before 0 and after the end: the end position, at rest.
  EndState template_state(double s) const;
  double duration() const { return duration_; }
  Eigen::Index dims() const { return dims_; }
  const RtjamgOptions& options() const { return options_; }

  // The velocity command at time t for the plant at `position` moving with `velocity`, with
  // the template shifted by `shift` (a target displacement known at t; empty = none).
  Eigen::VectorXd command(double t, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity,
                          const Eigen::VectorXd& shift = Eigen::VectorXd());
  // The plan of the last command (local time 0 … W0).
  const JaClosedForm& plan() const { return plan_; }

 private:
  RtjamgOptions options_;
  JaSpline template_;
  double t0_ = 0.0, duration_ = 0.0;
  Eigen::Index dims_ = 0;
  JaBoundarySolver solver_;
  JaClosedForm plan_;
};

}  // namespace motionkit
