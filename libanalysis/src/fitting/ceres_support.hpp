#pragma once
// Shared Ceres settings and helpers of the fits (Ceres stays out of the public headers).

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <string>

#include "motionkit/fitting/fitting.hpp"

namespace motionkit::detail {

// Small dense problems, one thread each (the caller parallelises over movements), silent.
// glog is the host's: the library neither initialises it nor changes its flags (the motionkit
// command line, as a host, quiets Ceres's messages in tools/main.cpp).
inline ceres::Solver::Options solver_options(int max_iterations) {
  ceres::Solver::Options o;
  o.linear_solver_type = ceres::DENSE_QR;
  o.max_num_iterations = max_iterations;
  o.num_threads = 1;
  o.logging_type = ceres::SILENT;
  o.minimizer_progress_to_stdout = false;
  o.function_tolerance = 1e-10;
  o.parameter_tolerance = 1e-10;
  o.gradient_tolerance = 1e-12;
  return o;
}

inline FitSummary summarize(const ceres::Solver::Summary& s) {
  FitSummary out;
  out.converged = s.termination_type == ceres::CONVERGENCE;
  out.cost = s.final_cost;
  out.iterations = static_cast<int>(s.iterations.size()) - 1;
  out.message = s.message;
  return out;
}

// A robust loss by name (nullptr for "none"); Ceres's Problem takes ownership.
inline ceres::LossFunction* make_loss(const std::string& name, double scale) {
  if (name == "huber") return new ceres::HuberLoss(scale);
  if (name == "cauchy") return new ceres::CauchyLoss(scale);
  if (name == "soft_l1") return new ceres::SoftLOneLoss(scale);
  return nullptr;
}

// Sample index range [first, last) of t within [a, b].
inline std::pair<Eigen::Index, Eigen::Index> sample_range(const Eigen::VectorXd& t, double a, double b) {
  const double* begin = t.data();
  const double* end = t.data() + t.size();
  const auto first = static_cast<Eigen::Index>(std::lower_bound(begin, end, a) - begin);
  const auto last = static_cast<Eigen::Index>(std::upper_bound(begin, end, b) - begin);
  return {first, std::max(first, last)};
}

// Coordinate names for table columns: x, y, z.
inline std::string coordinate_name(int c) { return std::string(1, static_cast<char>('x' + c)); }

}  // namespace motionkit::detail
