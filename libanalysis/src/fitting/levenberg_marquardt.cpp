#include "levenberg_marquardt.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <utility>

#include "motionkit/core/error.hpp"

namespace motionkit::detail {

LmProblem::LmProblem(Eigen::Index parameters, Evaluate f)
    : evaluate(std::move(f)),
      lower(Eigen::VectorXd::Constant(parameters, -std::numeric_limits<double>::infinity())),
      upper(Eigen::VectorXd::Constant(parameters, std::numeric_limits<double>::infinity())) {}

FitSummary levenberg_marquardt(const LmProblem& problem, Eigen::VectorXd& theta, const LmOptions& options) {
  const Eigen::Index p = theta.size();
  auto clamp = [&](const Eigen::VectorXd& x) { return Eigen::VectorXd(x.cwiseMax(problem.lower).cwiseMin(problem.upper)); };
  FitSummary summary;
  theta = clamp(theta);
  Eigen::VectorXd g(p), candidate_g(p);
  Eigen::MatrixXd a(p, p), candidate_a(p, p);
  double cost = problem.evaluate(theta, &g, &a);
  if (!std::isfinite(cost)) {
    summary.message = "the cost is not finite at the starting point";
    return summary;
  }
  // The damped system (A + μ D²) δ = −g with D² = diag(A) clamped to [1e-6, 1e32] (Ceres's
  // min/max_lm_diagonal); μ = 1 / trust-region radius, starting from Ceres's radius 1e4 and
  // updated by Nielsen's rule on the gain ratio ρ.
  double mu = 1e-4, nu = 2.0;
  auto finish = [&](bool converged, const std::string& message) {
    summary.converged = converged;
    summary.cost = cost;
    summary.message = message;
    return summary;
  };
  for (int iteration = 1;; ++iteration) {
    const double projected_gradient = (theta - clamp(theta - g)).cwiseAbs().maxCoeff();
    if (projected_gradient <= options.gradient_tolerance) {
      return finish(true, "Gradient tolerance reached. Gradient max norm: " + format_number(projected_gradient));
    }
    if (iteration > options.max_iterations) {
      return finish(false, "Maximum number of iterations reached. Number of iterations: " +
                               std::to_string(options.max_iterations) + ".");
    }
    summary.iterations = iteration;
    const Eigen::VectorXd diagonal = a.diagonal().cwiseMax(1e-6).cwiseMin(1e32);
    Eigen::MatrixXd damped = a;
    damped.diagonal() += mu * diagonal;
    Eigen::VectorXd rhs = g;
    for (Eigen::Index j = 0; j < p; ++j) {
      // Held for this step: a parameter with equal bounds, or at a bound the descent direction
      // −g points out of (the active set; projecting a joint step instead would spoil the
      // other parameters' steps).
      const bool at_lower = theta(j) <= problem.lower(j) && g(j) > 0;
      const bool at_upper = theta(j) >= problem.upper(j) && g(j) < 0;
      if (problem.lower(j) == problem.upper(j) || at_lower || at_upper) {
        damped.row(j).setZero();
        damped.col(j).setZero();
        damped(j, j) = 1.0;
        rhs(j) = 0.0;
      }
    }
    const Eigen::LDLT<Eigen::MatrixXd> solver(damped);
    const Eigen::VectorXd candidate = clamp(theta - solver.solve(rhs));
    const Eigen::VectorXd step = candidate - theta;
    if (!step.allFinite()) {
      mu *= nu, nu *= 2;
      continue;
    }
    if (step.norm() <= options.parameter_tolerance * (theta.norm() + options.parameter_tolerance)) {
      return finish(true, "Parameter tolerance reached. Relative step_norm: " +
                              format_number(step.norm() / (theta.norm() + options.parameter_tolerance)));
    }
    // The candidate's normal equations come with its cost: most steps are accepted, and a model
    // evaluation that also builds them costs far less than a second evaluation.
    const double candidate_cost = problem.evaluate(candidate, &candidate_g, &candidate_a);
    const double change = cost - candidate_cost;
    if (std::isfinite(candidate_cost) && std::abs(change) <= options.function_tolerance * cost) {
      if (change > 0) {
        theta = candidate;
        cost = candidate_cost;
      }
      return finish(true, "Function tolerance reached. |cost_change|/cost: " + format_number(std::abs(change) / cost));
    }
    const double predicted = -(g.dot(step) + 0.5 * step.dot(a * step));
    const double rho = predicted > 0 && std::isfinite(candidate_cost) ? change / predicted : -1.0;
    if (rho > 1e-3) {
      theta = candidate;
      cost = candidate_cost;
      g.swap(candidate_g);
      a.swap(candidate_a);
      mu *= std::max(1.0 / 3.0, 1.0 - std::pow(2.0 * rho - 1.0, 3));
      nu = 2.0;
    } else {
      mu *= nu;
      nu *= 2.0;
      if (!(mu < 1e32)) return finish(true, "Minimum trust region radius reached.");
    }
  }
}

}  // namespace motionkit::detail
