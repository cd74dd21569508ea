#include "motionkit/regeneration/closed_form.hpp"

#include <Eigen/LU>
#include <cmath>
#include <complex>

#include "core/shapes.hpp"
#include "motionkit/core/error.hpp"

namespace motionkit {

namespace {

double falling_factorial(int i, int k) {  // i! / (i − k)!
  double f = 1.0;
  for (int j = 0; j < k; ++j) f *= i - j;
  return f;
}

void check_state(const EndState& s, Eigen::Index d, const char* which) {
  auto check = [&](const Eigen::VectorXd& v, const char* name) {
    if (v.size() != d) {
      throw OptionError(std::string(which) + "." + name + " has " + std::to_string(v.size()) +
                        " entries: the closed form needs all " + std::to_string(d));
    }
    if (!v.allFinite()) throw OptionError(std::string(which) + "." + name + " is not finite");
  };
  check(s.position, "position");
  check(s.velocity, "velocity");
  check(s.acceleration, "acceleration");
}

void check_window(double T, double lambda) {
  if (!(lambda > 0) || !std::isfinite(lambda)) throw OptionError("lambda = " + format_number(lambda) + ": must be > 0");
  if (!(T > 0) || !std::isfinite(T)) throw OptionError("T = " + format_number(T) + ": must be > 0");
}

void check_template(const PolynomialTemplate& r0) {
  if (r0.coefficients.rows() < 1 || r0.coefficients.rows() > 6 || r0.coefficients.cols() < 1) {
    throw OptionError("template has degree " + std::to_string(r0.coefficients.rows() - 1) +
                      ": the closed form takes polynomials of degree 0 to 5 with at least one coordinate");
  }
}

const Eigen::VectorXd& state_entry(const EndState& s, int j) {
  return j == 0 ? s.position : j == 1 ? s.velocity : s.acceleration;
}

// Growing orbits (ζ^k with eigenvalues of positive real part cos(kπ/3)) are anchored at T.
bool growing(int k) { return std::cos(k * M_PI / 3) > 0; }

}  // namespace

Eigen::MatrixXd PolynomialTemplate::evaluate(const Eigen::VectorXd& t, int order) const {
  const Eigen::Index d = coefficients.cols();
  Eigen::MatrixXd out = Eigen::MatrixXd::Zero(t.size(), d);
  for (Eigen::Index n = 0; n < t.size(); ++n) {
    // Horner on the differentiated coefficients.
    for (int i = static_cast<int>(coefficients.rows()) - 1; i >= order; --i) {
      out.row(n) = out.row(n) * t[n] + falling_factorial(i, order) * coefficients.row(i);
    }
  }
  return out;
}

EndState PolynomialTemplate::state(double t) const {
  const Eigen::VectorXd at = Eigen::VectorXd::Constant(1, t);
  return {evaluate(at, 0).row(0).transpose(), evaluate(at, 1).row(0).transpose(), evaluate(at, 2).row(0).transpose()};
}

PolynomialTemplate quintic_between(const EndState& start, const EndState& end, double T) {
  if (!(T > 0)) throw OptionError("T = " + format_number(T) + ": must be > 0");
  const Eigen::Index d = start.position.size();
  check_state(start, d, "start");
  check_state(end, d, "end");
  // c0 + c1 t + c2 t² fixed by the start; c3…c5 by the end (Δ: what the start's parabola misses).
  const Eigen::VectorXd dx = end.position - start.position - start.velocity * T - start.acceleration * (T * T / 2);
  const Eigen::VectorXd dv = end.velocity - start.velocity - start.acceleration * T;
  const Eigen::VectorXd da = end.acceleration - start.acceleration;
  PolynomialTemplate p;
  p.coefficients.resize(6, d);
  p.coefficients.row(0) = start.position.transpose();
  p.coefficients.row(1) = start.velocity.transpose();
  p.coefficients.row(2) = start.acceleration.transpose() / 2;
  p.coefficients.row(3) = ((20 * dx - 8 * T * dv + T * T * da) / (2 * std::pow(T, 3))).transpose();
  p.coefficients.row(4) = ((-30 * dx + 14 * T * dv - 2 * T * T * da) / (2 * std::pow(T, 4))).transpose();
  p.coefficients.row(5) = ((12 * dx - 6 * T * dv + T * T * da) / (2 * std::pow(T, 5))).transpose();
  return p;
}

std::array<double, 6> ja_mode_values(double lambda, double T, double t, int order) {
  using C = std::complex<double>;
  const double theta = lambda * std::sqrt(3.0) / 2;
  const C decaying(-lambda / 2, theta), rising(lambda / 2, theta);
  const C d = std::pow(decaying, order) * std::exp(decaying * t);
  const C g = std::pow(rising, order) * std::exp(rising * (t - T));
  return {std::pow(lambda, order) * std::exp(lambda * (t - T)), std::pow(-lambda, order) * std::exp(-lambda * t),
          d.real(), d.imag(), g.real(), g.imag()};
}

Eigen::MatrixXd JaClosedForm::evaluate(const Eigen::VectorXd& t, int order) const {
  Eigen::MatrixXd out = r0.evaluate(t, order);
  for (Eigen::Index n = 0; n < t.size(); ++n) {
    const auto phi = ja_mode_values(lambda, T, t[n], order);
    for (int m = 0; m < 6; ++m) out.row(n) += phi[static_cast<size_t>(m)] * coefficients.row(m);
  }
  return out;
}

namespace {

Eigen::Matrix<double, 6, 6> boundary_matrix(double lambda, double T) {
  // Rows: (end b, order j) scaled by λ^−j, so every row is O(1) whatever λ.
  Eigen::Matrix<double, 6, 6> M;
  for (int b = 0; b < 2; ++b) {
    for (int j = 0; j < 3; ++j) {
      const auto phi = ja_mode_values(lambda, T, b == 0 ? 0.0 : T, j);
      for (int m = 0; m < 6; ++m) M(3 * b + j, m) = phi[static_cast<size_t>(m)] * std::pow(lambda, -j);
    }
  }
  return M;
}

}  // namespace

JaBoundarySolver::JaBoundarySolver(double lambda, double T) : lambda_(lambda), T_(T) {
  check_window(T, lambda);
  lu_.compute(boundary_matrix(lambda, T));
}

JaClosedForm JaBoundarySolver::solve(const PolynomialTemplate& r0, const EndState& start, const EndState& end) const {
  check_template(r0);
  const Eigen::Index d = r0.coefficients.cols();
  check_state(start, d, "start");
  check_state(end, d, "end");
  Eigen::MatrixXd rhs(6, d);
  for (int b = 0; b < 2; ++b) {
    const double tb = b == 0 ? 0.0 : T_;
    const EndState& s = b == 0 ? start : end;
    for (int j = 0; j < 3; ++j) {
      rhs.row(3 * b + j) =
          (state_entry(s, j).transpose() - r0.evaluate(Eigen::VectorXd::Constant(1, tb), j)) * std::pow(lambda_, -j);
    }
  }
  return JaClosedForm{r0, lambda_, T_, Eigen::Matrix<double, 6, Eigen::Dynamic>(lu_.solve(rhs))};
}

JaClosedForm ja_closed_form(const PolynomialTemplate& r0, double T, double lambda, const EndState& start,
                            const EndState& end) {
  return JaBoundarySolver(lambda, T).solve(r0, start, end);
}

JaClosedForm ja_reach(const Eigen::VectorXd& start, const Eigen::VectorXd& target, double T, double lambda) {
  detail::check_at_least("ja_reach", "start", start.size(), 1);
  detail::check_size("ja_reach", "target", target.size(), start.size(), "coordinates (as start)");
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(start.size());
  PolynomialTemplate r0;
  r0.coefficients = target.transpose();
  return ja_closed_form(r0, T, lambda, {start, zero, zero}, {target, zero, zero});
}

Eigen::Matrix2d zeta() { return (Eigen::Matrix2d() << 0, 1, -1, 1).finished(); }

Eigen::Matrix2d zeta_power(int k) {
  const int m = ((k % 6) + 6) % 6;  // ζ⁶ = I
  Eigen::Matrix2d p = Eigen::Matrix2d::Identity();
  for (int i = 0; i < m; ++i) p = p * zeta();
  return p;
}

Eigen::Matrix2d orbit_exponential(int k, double s) {
  const Eigen::Matrix2d M = zeta_power(k);
  const double tau = M.trace();
  if (std::abs(tau) > 1.5) return std::exp(s * tau / 2) * Eigen::Matrix2d::Identity();  // ζ³ = −I, ζ⁶ = I
  const double omega = std::sqrt(3.0) / 2;
  return std::exp(s * tau / 2) *
         (std::cos(omega * s) * Eigen::Matrix2d::Identity() +
          (std::sin(omega * s) / omega) * (M - tau / 2 * Eigen::Matrix2d::Identity()));
}

Eigen::MatrixXd AffineOrbits::evaluate(const Eigen::VectorXd& t, int order) const {
  Eigen::MatrixXd out = r0.evaluate(t, order);
  for (int k = 1; k <= 6; ++k) {
    const size_t i = static_cast<size_t>(k - 1);
    Eigen::Matrix2d D = Eigen::Matrix2d::Identity();
    for (int j = 0; j < order; ++j) D = D * (lambda * generator[i]);
    for (Eigen::Index n = 0; n < t.size(); ++n) {
      out.row(n) += (D * orbit_exponential(k, lambda * (t[n] - anchor[i])) * q[i]).transpose();
    }
  }
  return out;
}

Eigen::MatrixXd AffineOrbits::orbit(int k, const Eigen::VectorXd& t) const {
  if (k < 1 || k > 6) throw OptionError("AffineOrbits::orbit: k = " + std::to_string(k) + ": must be 1–6");
  const size_t i = static_cast<size_t>(k - 1);
  Eigen::MatrixXd out(t.size(), 2);
  for (Eigen::Index n = 0; n < t.size(); ++n) {
    out.row(n) = (orbit_exponential(k, lambda * (t[n] - anchor[i])) * q[i]).transpose();
  }
  return out;
}

AffineOrbits ja_affine_orbits(const PolynomialTemplate& r0, double T, double lambda, const EndState& start,
                              const EndState& end) {
  check_window(T, lambda);
  check_template(r0);
  if (r0.coefficients.cols() != 2) {
    throw OptionError("the affine-orbit form is 2-D; the template has " + std::to_string(r0.coefficients.cols()) +
                      " coordinates");
  }
  check_state(start, 2, "start");
  check_state(end, 2, "end");
  AffineOrbits out;
  out.r0 = r0;
  out.lambda = lambda;
  out.T = T;
  for (int k = 1; k <= 6; ++k) {
    out.generator[static_cast<size_t>(k - 1)] = zeta_power(k);
    out.anchor[static_cast<size_t>(k - 1)] = growing(k) ? T : 0.0;
  }
  // Rows (end b, order j, coordinate) scaled by λ^−j; columns (orbit k, component).
  Eigen::Matrix<double, 12, 12> M;
  Eigen::Matrix<double, 12, 1> rhs;
  for (int b = 0; b < 2; ++b) {
    const double tb = b == 0 ? 0.0 : T;
    const EndState& s = b == 0 ? start : end;
    for (int j = 0; j < 3; ++j) {
      const int row = 2 * (3 * b + j);
      for (int k = 1; k <= 6; ++k) {
        const size_t i = static_cast<size_t>(k - 1);
        Eigen::Matrix2d Z = Eigen::Matrix2d::Identity();
        for (int n = 0; n < j; ++n) Z = Z * out.generator[i];
        M.block<2, 2>(row, 2 * (k - 1)) = Z * orbit_exponential(k, lambda * (tb - out.anchor[i]));
      }
      rhs.segment<2>(row) = (state_entry(s, j) - r0.evaluate(Eigen::VectorXd::Constant(1, tb), j).row(0).transpose()) *
                            std::pow(lambda, -j);
    }
  }
  const Eigen::Matrix<double, 12, 1> q = M.fullPivLu().solve(rhs);
  for (int k = 1; k <= 6; ++k) {
    const size_t i = static_cast<size_t>(k - 1);
    out.q[i] = q.segment<2>(2 * (k - 1));
    out.p[i] = orbit_exponential(k, -lambda * out.anchor[i]) * out.q[i];
  }
  return out;
}

}  // namespace motionkit
