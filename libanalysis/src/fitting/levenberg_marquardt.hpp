#pragma once
// Internal: a bounded Levenberg–Marquardt for small problems whose model hands over the normal
// equations (JᵀJ and Jᵀr) instead of the Jacobian, so that a mostly-zero Jacobian is never
// stored, copied or scanned. Used by the submovement decomposition (Jacobian zero outside each
// submovement's support: there Ceres spent ≈ 80% of the fit checking, copying and scaling the
// dense Jacobian), the plain minimum-jerk fit and the MACC position fit (bench/RESULTS.md).
// Same stopping rules and step control as Ceres's LEVENBERG_MARQUARDT trust region with
// Jacobi scaling; bounds by projection with an active set (a parameter at a bound that the
// descent direction points out of is held for that step). Robust losses stay on Ceres.

#include <Eigen/Core>
#include <functional>

#include "motionkit/fitting/fitting.hpp"

namespace motionkit::detail {

struct LmProblem {
  // The cost ½ |r(θ)|² (+∞ when θ cannot be evaluated) and, when g and a are given, the normal
  // equations g = Jᵀr and a = JᵀJ at θ.
  using Evaluate = std::function<double(const Eigen::VectorXd& theta, Eigen::VectorXd* g, Eigen::MatrixXd* a)>;
  Evaluate evaluate;
  Eigen::VectorXd lower, upper;  // bounds on θ (±∞ for none; equal bounds hold a parameter)
  // Unbounded in all `parameters`.
  LmProblem(Eigen::Index parameters, Evaluate f);
};

struct LmOptions {
  int max_iterations = 100;           // ≥ 1
  double function_tolerance = 1e-10;  // stop when |Δcost| ≤ this × cost
  double parameter_tolerance = 1e-10; // stop when |Δθ| ≤ this × (|θ| + this)
  double gradient_tolerance = 1e-12;  // stop when the projected gradient's max norm ≤ this
};

// Minimises the cost from θ (clamped into the bounds) and leaves the minimiser in θ.
FitSummary levenberg_marquardt(const LmProblem& problem, Eigen::VectorXd& theta, const LmOptions& options);

}  // namespace motionkit::detail
