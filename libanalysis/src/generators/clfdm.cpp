#include "motionkit/generators/clfdm.hpp"

#include <ceres/first_order_function.h>
#include <ceres/gradient_problem.h>
#include <ceres/gradient_problem_solver.h>

#include <algorithm>
#include <cmath>
#include <limits>

#include "generators/wsaqf_objective.hpp"
#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

void ClfdmOptions::validate() const {
  if (components < 1) throw OptionError("clfdm.components = " + std::to_string(components) + ": must be at least 1");
  if (quadratics < 0) throw OptionError("clfdm.quadratics = " + std::to_string(quadratics) + ": must be ≥ 0");
  if (!(rho0 >= 0) || !std::isfinite(rho0)) throw OptionError("clfdm.rho0 = " + format_number(rho0) + ": must be ≥ 0");
  if (!(kappa0 > 0) || !std::isfinite(kappa0)) throw OptionError("clfdm.kappa0 = " + format_number(kappa0) + ": must be > 0");
  if (!(w_bar >= 0 && w_bar < 1)) throw OptionError("clfdm.w_bar = " + format_number(w_bar) + ": must be in [0, 1)");
  if (!(penalty >= 0) || !std::isfinite(penalty)) throw OptionError("clfdm.penalty = " + format_number(penalty) + ": must be ≥ 0");
  if (!(regularization >= 0) || !std::isfinite(regularization)) {
    throw OptionError("clfdm.regularization = " + format_number(regularization) + ": must be ≥ 0");
  }
  if (stride < 1) throw OptionError("clfdm.stride = " + std::to_string(stride) + ": must be at least 1");
  if (iterations < 1) throw OptionError("clfdm.iterations = " + std::to_string(iterations) + ": must be at least 1");
  if (restarts < 1) throw OptionError("clfdm.restarts = " + std::to_string(restarts) + ": must be at least 1");
  if (substeps < 1) throw OptionError("clfdm.substeps = " + std::to_string(substeps) + ": must be at least 1");
}

double Wsaqf::value(const Eigen::VectorXd& xi) const {
  double v = xi.dot(P0 * xi);
  for (size_t l = 0; l < P.size(); ++l) {
    const double a = xi.dot(P[l] * (xi - mu[l]));
    if (a >= 0) v += a * a;  // β_l = 1
  }
  return v;
}

Eigen::VectorXd Wsaqf::gradient(const Eigen::VectorXd& xi) const {
  Eigen::VectorXd g = 2 * P0 * xi;
  for (size_t l = 0; l < P.size(); ++l) {
    const double a = xi.dot(P[l] * (xi - mu[l]));
    if (a >= 0) g += 2 * a * P[l] * (2 * xi - mu[l]);  // ∇(ξᵀP(ξ − μ)) = P(2ξ − μ) for symmetric P
  }
  return g;
}

Eigen::VectorXd clf_stabilise(const Wsaqf& lyapunov, const Eigen::VectorXd& xi, const Eigen::VectorXd& f, double rho) {
  detail::check_size("clf_stabilise", "xi", xi.size(), lyapunov.P0.rows(), "coordinates (as lyapunov.P0)");
  detail::check_size("clf_stabilise", "f", f.size(), xi.size(), "coordinates (as xi)");
  const Eigen::VectorXd g = lyapunov.gradient(xi);
  const double gg = g.squaredNorm();
  if (!(gg > 0)) return Eigen::VectorXd::Zero(xi.size());  // at the target: ξ̇ = 0
  const double excess = g.dot(f) + rho;
  if (excess <= 0) return f;
  return f - excess / gg * g;  // V̇ = ∇Vᵀ(f + u) = −ρ
}

namespace detail {

namespace {

Eigen::Index triangle(Eigen::Index d) { return d * (d + 1) / 2; }

Eigen::MatrixXd lower(const double* p, Eigen::Index d) {
  Eigen::MatrixXd L = Eigen::MatrixXd::Zero(d, d);
  for (Eigen::Index i = 0, k = 0; i < d; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) L(i, j) = p[k++];
  }
  return L;
}

// ∂/∂L of tr(Gᵀ P) with P = L Lᵀ: (G + Gᵀ) L, lower triangle written to `out`.
void lower_gradient(const Eigen::MatrixXd& G, const Eigen::MatrixXd& L, double* out) {
  const Eigen::MatrixXd dL = (G + G.transpose()) * L;
  const Eigen::Index d = L.rows();
  for (Eigen::Index i = 0, k = 0; i < d; ++i) {
    for (Eigen::Index j = 0; j <= i; ++j) out[k++] += dL(i, j);
  }
}

}  // namespace

Eigen::Index wsaqf_parameter_count(Eigen::Index dims, int quadratics) {
  return triangle(dims) + quadratics * (triangle(dims) + dims);
}

Wsaqf wsaqf_from_parameters(const Eigen::VectorXd& theta, Eigen::Index dims, int quadratics) {
  Wsaqf v;
  const Eigen::MatrixXd L0 = lower(theta.data(), dims);
  const Eigen::MatrixXd M = L0 * L0.transpose();
  v.P0 = kWsaqfFloor * Eigen::MatrixXd::Identity(dims, dims) + (1 - kWsaqfFloor) * static_cast<double>(dims) / M.trace() * M;
  Eigen::Index at = triangle(dims);
  for (int l = 0; l < quadratics; ++l) {
    const Eigen::MatrixXd L = lower(theta.data() + at, dims);
    v.P.push_back(L * L.transpose());
    at += triangle(dims);
    v.mu.push_back(theta.segment(at, dims));
    at += dims;
  }
  return v;
}

double wsaqf_objective(const Eigen::VectorXd& theta, Eigen::Index dims, int quadratics, const Eigen::MatrixXd& xi,
                       const Eigen::MatrixXd& direction, double w_bar, double penalty, Eigen::VectorXd* gradient) {
  const Wsaqf V = wsaqf_from_parameters(theta, dims, quadratics);
  const Eigen::MatrixXd L0 = lower(theta.data(), dims);
  std::vector<Eigen::MatrixXd> Ls;
  for (int l = 0; l < quadratics; ++l) Ls.push_back(lower(theta.data() + triangle(dims) + l * (triangle(dims) + dims), dims));
  Eigen::MatrixXd G0 = Eigen::MatrixXd::Zero(dims, dims);
  std::vector<Eigen::MatrixXd> G(static_cast<size_t>(quadratics), Eigen::MatrixXd::Zero(dims, dims));
  std::vector<Eigen::VectorXd> gmu(static_cast<size_t>(quadratics), Eigen::VectorXd::Zero(dims));
  double cost = 0;
  std::vector<double> a(static_cast<size_t>(quadratics));
  // Buffers reused for every point (the loop allocates nothing).
  Eigen::VectorXd x(dims), v(dims), g(dims), r(dims), e(dims), w(dims), t(dims);
  for (Eigen::Index n = 0; n < xi.rows(); ++n) {
    x = xi.row(n).transpose();
    v = direction.row(n).transpose();
    g.noalias() = 2 * V.P0 * x;
    for (int l = 0; l < quadratics; ++l) {
      const auto ll = static_cast<size_t>(l);
      e = x - V.mu[ll];
      t.noalias() = V.P[ll] * e;
      a[ll] = x.dot(t);
      if (a[ll] < 0) continue;
      w = 2 * x - V.mu[ll];
      t.noalias() = V.P[ll] * w;
      g += 2 * a[ll] * t;
    }
    const double norm = g.norm();
    if (!(norm > 0)) continue;
    const double psi = g.dot(v) / norm;
    // (1 + w̄)/2 sign(ψ) ψ² + (1 − w̄)/2 ψ²: ψ² for ψ ≥ 0, −w̄ ψ² below.
    cost += psi >= 0 ? psi * psi : -w_bar * psi * psi;
    if (!gradient) continue;
    const double dc = psi >= 0 ? 2 * psi : -2 * w_bar * psi;
    r = (dc / norm) * (v - (psi / norm) * g);  // ∂c/∂g
    G0.noalias() += 2 * r * x.transpose();    // g ∋ 2 P⁰ ξ
    for (int l = 0; l < quadratics; ++l) {
      const auto ll = static_cast<size_t>(l);
      if (a[ll] < 0) continue;
      e = x - V.mu[ll];
      w = 2 * x - V.mu[ll];
      // g ∋ 2 a P w with a = ξᵀP(ξ − μ): the terms through a, through P and through μ.
      t.noalias() = V.P[ll] * w;
      const double q = 2 * r.dot(t);
      G[ll].noalias() += q * x * e.transpose();
      G[ll].noalias() += (2 * a[ll]) * r * w.transpose();
      t.noalias() = V.P[ll] * x;
      gmu[ll] -= q * t;
      t.noalias() = V.P[ll] * r;
      gmu[ll] -= 2 * a[ll] * t;
    }
  }
  const double count = static_cast<double>(std::max<Eigen::Index>(1, xi.rows()));
  if (gradient) {
    gradient->setZero(theta.size());
    // P⁰ = ε I + (1 − ε) d M / tr M, M = L₀L₀ᵀ: ∂/∂M = (1 − ε) d (G₀ / tr M − tr(G₀ᵀM) I / (tr M)²).
    const Eigen::MatrixXd M = L0 * L0.transpose();
    const double trace = M.trace(), scale = (1 - kWsaqfFloor) * static_cast<double>(dims);
    const Eigen::MatrixXd H =
        scale * (G0 / trace - (G0.cwiseProduct(M)).sum() / (trace * trace) * Eigen::MatrixXd::Identity(dims, dims));
    lower_gradient(H, L0, gradient->data());
    Eigen::Index at = triangle(dims);
    for (int l = 0; l < quadratics; ++l) {
      const auto ll = static_cast<size_t>(l);
      lower_gradient(G[ll], Ls[ll], gradient->data() + at);
      at += triangle(dims);
      gradient->segment(at, dims) += gmu[ll];
      at += dims;
    }
    *gradient /= count;
    // + γ Σ_l ((tr P^l)² + |μ^l|²).
    at = triangle(dims);
    for (int l = 0; l < quadratics; ++l) {
      const auto ll = static_cast<size_t>(l);
      lower_gradient(2 * penalty * V.P[ll].trace() * Eigen::MatrixXd::Identity(dims, dims), Ls[ll], gradient->data() + at);
      at += triangle(dims);
      gradient->segment(at, dims) += 2 * penalty * V.mu[ll];
      at += dims;
    }
  }
  double stiffness = 0;
  for (int l = 0; l < quadratics; ++l) {
    const auto ll = static_cast<size_t>(l);
    stiffness += V.P[ll].trace() * V.P[ll].trace() + V.mu[ll].squaredNorm();
  }
  return cost / count + penalty * stiffness;
}

}  // namespace detail

namespace {

class WsaqfCost final : public ceres::FirstOrderFunction {
 public:
  WsaqfCost(Eigen::Index dims, int quadratics, Eigen::MatrixXd xi, Eigen::MatrixXd direction, double w_bar, double penalty)
      : dims_(dims),
        quadratics_(quadratics),
        xi_(std::move(xi)),
        direction_(std::move(direction)),
        w_bar_(w_bar),
        penalty_(penalty) {}
  bool Evaluate(const double* parameters, double* cost, double* gradient) const override {
    const Eigen::Map<const Eigen::VectorXd> theta(parameters, NumParameters());
    Eigen::VectorXd g;
    *cost = detail::wsaqf_objective(theta, dims_, quadratics_, xi_, direction_, w_bar_, penalty_, gradient ? &g : nullptr);
    if (gradient) Eigen::Map<Eigen::VectorXd>(gradient, NumParameters()) = g;
    return std::isfinite(*cost);
  }
  int NumParameters() const override { return static_cast<int>(detail::wsaqf_parameter_count(dims_, quadratics_)); }

 private:
  Eigen::Index dims_;
  int quadratics_;
  Eigen::MatrixXd xi_, direction_;
  double w_bar_, penalty_;
};

}  // namespace

Wsaqf learn_wsaqf(const Eigen::MatrixXd& xi, const Eigen::MatrixXd& velocity, const ClfdmOptions& options) {
  if (velocity.rows() != xi.rows() || velocity.cols() != xi.cols()) {
    throw InputError("learn_wsaqf: velocity is " + std::to_string(velocity.rows()) + " × " +
                     std::to_string(velocity.cols()) + " but xi is " + std::to_string(xi.rows()) + " × " +
                     std::to_string(xi.cols()) + "; one velocity per position");
  }
  options.validate();
  const Eigen::Index d = xi.cols();
  // Points at the target or at rest carry no direction.
  const double top_speed = velocity.rowwise().norm().maxCoeff(), top_distance = xi.rowwise().norm().maxCoeff();
  std::vector<Eigen::Index> keep;
  for (Eigen::Index i = 0; i < xi.rows(); ++i) {
    if (velocity.row(i).norm() > 1e-3 * top_speed && xi.row(i).norm() > 1e-3 * top_distance) keep.push_back(i);
  }
  if (keep.size() < 2) throw InputError("clfdm: fewer than 2 demonstration points away from the target and moving");
  Eigen::MatrixXd x(static_cast<Eigen::Index>(keep.size()), d), direction(x.rows(), d);
  for (size_t i = 0; i < keep.size(); ++i) {
    x.row(static_cast<Eigen::Index>(i)) = xi.row(keep[i]);
    direction.row(static_cast<Eigen::Index>(i)) = velocity.row(keep[i]).normalized();
  }
  // Starts: P⁰ = I, P^l = I, μ^l at data points; restart r takes for term l the point at
  // fraction (l R + r + ½) / (L R) of the kept points (all the demonstrations' in order), so
  // the starts cover the data. The fit of the lowest objective is kept.
  const Eigen::Index count = detail::wsaqf_parameter_count(d, options.quadratics);
  const int restarts = options.quadratics > 0 ? options.restarts : 1;
  Eigen::VectorXd best;
  double best_cost = std::numeric_limits<double>::infinity();
  for (int r = 0; r < restarts; ++r) {
    Eigen::VectorXd theta = Eigen::VectorXd::Zero(count);
    auto identity = [&](Eigen::Index at) {
      for (Eigen::Index i = 0, k = 0; i < d; ++i) {
        for (Eigen::Index j = 0; j <= i; ++j, ++k) theta[at + k] = i == j ? 1.0 : 0.0;
      }
    };
    identity(0);
    Eigen::Index at = d * (d + 1) / 2;
    for (int l = 0; l < options.quadratics; ++l) {
      identity(at);
      at += d * (d + 1) / 2;
      const double fraction = (l * restarts + r + 0.5) / (options.quadratics * restarts);
      theta.segment(at, d) = x.row(static_cast<Eigen::Index>(fraction * static_cast<double>(x.rows() - 1))).transpose();
      at += d;
    }
    ceres::GradientProblem problem(new WsaqfCost(d, options.quadratics, x, direction, options.w_bar, options.penalty));
    ceres::GradientProblemSolver::Options o;
    o.line_search_direction_type = ceres::LBFGS;
    o.max_num_iterations = options.iterations;
    o.logging_type = ceres::SILENT;
    o.function_tolerance = 1e-10;
    o.gradient_tolerance = 1e-12;
    ceres::GradientProblemSolver::Summary summary;
    ceres::Solve(o, problem, theta.data(), &summary);
    if (summary.final_cost < best_cost) {
      best_cost = summary.final_cost;
      best = theta;
    }
  }
  return detail::wsaqf_from_parameters(best, d, options.quadratics);
}

ClfdmModel learn_clfdm(const std::vector<DemoTrajectory>& demos, const ClfdmOptions& options) {
  options.validate();
  check_demonstrations(demos, "clfdm");
  ClfdmModel m;
  m.options = options;
  m.dims = demos.front().dims();
  m.scale = demonstrations_extent(demos);
  if (!(m.scale > 0)) throw InputError("clfdm: the demonstrations do not move");
  const Eigen::Index d = m.dims;
  Eigen::Index rows = 0;
  for (const auto& demo : demos) rows += (demo.t.size() + options.stride - 1) / options.stride;
  Eigen::MatrixXd data(rows, 2 * d);
  Eigen::VectorXd phase(rows);
  Eigen::Index r = 0;
  for (const auto& demo : demos) {
    const Eigen::RowVectorXd target = demo.position.row(demo.t.size() - 1);
    for (Eigen::Index j = 0; j < demo.t.size(); j += options.stride, ++r) {
      data.block(r, 0, 1, d) = (demo.position.row(j) - target) / m.scale;
      data.block(r, d, 1, d) = demo.velocity.row(j) / m.scale;
      phase[r] = demo.t[j] / demo.duration();
    }
  }
  m.lyapunov = learn_wsaqf(data.leftCols(d), data.rightCols(d), options);
  GmmOptions g;
  g.components = options.components;
  g.regularization = options.regularization;
  m.mixture = fit_gmm(data, phase, g).mixture;
  return m;
}

namespace {

std::vector<Eigen::Index> range(Eigen::Index from, Eigen::Index count) {
  std::vector<Eigen::Index> out;
  for (Eigen::Index i = 0; i < count; ++i) out.push_back(from + i);
  return out;
}

}  // namespace

ClfdmGenerator::ClfdmGenerator(ClfdmModel model)
    : model_(std::move(model)), gmr_(model_.mixture, range(0, model_.dims), range(model_.dims, model_.dims)) {}

void ClfdmGenerator::reset(const Eigen::VectorXd& start, const Eigen::VectorXd& target, double duration, double step) {
  detail::check_generator_reset("ClfdmGenerator::reset", model_.dims, start, target, duration, step);
  step_ = step;
}

Eigen::VectorXd ClfdmGenerator::velocity(const Eigen::VectorXd& position, const Eigen::VectorXd& target, bool stabilised) const {
  const Eigen::VectorXd xi = (position - target) / model_.scale;
  const Eigen::VectorXd f = gmr_.mean(xi);
  if (!stabilised) return model_.scale * f;
  const ClfdmOptions& o = model_.options;
  const double rho = o.rho0 * (1 - std::exp(-o.kappa0 * xi.norm())) / o.kappa0 * model_.lyapunov.gradient(xi).norm();
  return model_.scale * clf_stabilise(model_.lyapunov, xi, f, rho);
}

double ClfdmGenerator::lyapunov(const Eigen::VectorXd& position, const Eigen::VectorXd& target) const {
  return model_.lyapunov.value((position - target) / model_.scale);
}

Eigen::VectorXd ClfdmGenerator::command(double, const Eigen::VectorXd& position, const Eigen::VectorXd& velocity_state,
                                        const Eigen::VectorXd& target) {
  detail::check_generator_command("ClfdmGenerator::command", model_.dims, position, velocity_state, target);
  // An autonomous system: time and the velocity state do not enter. Its flow over the step in
  // Euler steps of at most step/substeps, each moving at most 5% of the distance to the target
  // (or of 1% of the extent, nearer) and halved (up to 20 times) until V decreases: a step
  // across a strongly curved level set of V would raise it. The flow stops where no such step
  // lowers V, or within 10⁻³ extents of the target (arrived: ξ̇ = 0 there; nearer, the DS's
  // own velocity at the target, which GMR does not make 0, would need ever shorter steps).
  Eigen::VectorXd x = position;
  double left = step_;
  for (int i = 0; left > 0 && i < 10000; ++i) {
    const double distance = (x - target).norm();
    if (distance <= 1e-3 * model_.scale) break;
    const Eigen::VectorXd v = velocity(x, target);
    const double reach = 0.05 * std::max(distance, 1e-2 * model_.scale);
    double h = std::min({left, step_ / model_.options.substeps, reach / std::max(v.norm(), 1e-300)});
    const double before = lyapunov(x, target);
    int halvings = 0;
    while (halvings < 20 && lyapunov(x + h * v, target) > before) {
      h /= 2;
      ++halvings;
    }
    if (halvings == 20) break;
    x += h * v;
    left -= h;
  }
  return (x - position) / step_;
}

}  // namespace motionkit
