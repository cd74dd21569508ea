#include "ja_system.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "motionkit/core/error.hpp"

namespace motionkit::detail {
namespace {

using Augmented = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, 8, 9>;

// Q(1) = [[1/20, 1/8, 1/6], [1/8, 1/3, 1/2], [1/6, 1/2, 1]]; Q(h) = D Q(1) D with
// D = diag(h^{5/2}, h^{3/2}, h^{1/2}), so M(h) = L⁻¹ D⁻¹ with Q(1) = L Lᵀ.
const Mat3& unit_root() {
  static const Mat3 root = [] {
    Mat3 q;
    q << 1.0 / 20, 1.0 / 8, 1.0 / 6, 1.0 / 8, 1.0 / 3, 1.0 / 2, 1.0 / 6, 1.0 / 2, 1.0;
    const Mat3 l = q.llt().matrixL();
    return Mat3(l.triangularView<Eigen::Lower>().solve(Mat3::Identity()));
  }();
  return root;
}

}  // namespace

Mat3 transition(double h) {
  Mat3 phi;
  phi << 1, h, h * h / 2, 0, 1, h, 0, 0, 1;
  return phi;
}

Mat3 interval_precision(double h) {
  const double h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
  Mat3 p;
  p << 720 / h5, -360 / h4, 60 / h3, -360 / h4, 192 / h3, -36 / h2, 60 / h3, -36 / h2, 9 / h;
  return p;
}

Mat3 interval_root(double h) {
  const Eigen::Vector3d d_inv(std::pow(h, -2.5), std::pow(h, -1.5), std::pow(h, -0.5));
  return unit_root() * d_inv.asDiagonal();
}

void hermite_high_orders(const Block& a, const Block& b, double h, Block& left, Block& right) {
  const auto d0 = (b.row(0) - a.row(0) - a.row(1) * h - a.row(2) * (h * h / 2)).eval();
  const auto d1 = (b.row(1) - a.row(1) - a.row(2) * h).eval();
  const auto d2 = (b.row(2) - a.row(2)).eval();
  const double h2 = h * h;
  const auto c3 = ((20 * d0 - 8 * h * d1 + h2 * d2) / (2 * h2 * h)).eval();
  const auto c4 = ((-30 * d0 + 14 * h * d1 - 2 * h2 * d2) / (2 * h2 * h2)).eval();
  const auto c5 = ((12 * d0 - 6 * h * d1 + h2 * d2) / (2 * h2 * h2 * h)).eval();
  left.resize(3, a.cols());
  right.resize(3, a.cols());
  left.row(0) = 6 * c3;
  left.row(1) = 24 * c4;
  left.row(2) = 120 * c5;
  right.row(0) = 6 * c3 + 24 * h * c4 + 60 * h2 * c5;
  right.row(1) = 24 * c4 + 120 * h * c5;
  right.row(2) = 120 * c5;
}

JaSystem::JaSystem(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, JaBoundary boundary, const EndState& start,
                   const EndState& end) {
  const Eigen::Index n = t.size(), d = y.cols();
  if (n < 3) throw InputError("JA smoothing needs at least 3 samples; the trial has " + std::to_string(n));
  std::vector<double> steps(static_cast<size_t>(n - 1));
  for (Eigen::Index i = 0; i + 1 < n; ++i) steps[static_cast<size_t>(i)] = t(i + 1) - t(i);
  std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
  scale_ = steps[steps.size() / 2];
  tau_ = (t.array() - t(0)) / scale_;
  h_ = tau_.tail(n - 1) - tau_.head(n - 1);

  // Trapezoid weights in scaled time; a sample with any NaN coordinate is a gap.
  w_ = Eigen::VectorXd::Zero(n);
  y_ = y;
  for (Eigen::Index i = 0; i < n; ++i) {
    if (y.row(i).array().isNaN().any()) {
      y_.row(i).setZero();
      continue;
    }
    w_(i) = 0.5 * ((i > 0 ? h_(i - 1) : 0.0) + (i + 1 < n ? h_(i) : 0.0));
    ++observed_;
  }
  if (observed_ < 3) {
    throw InputError("JA smoothing needs at least 3 observed samples; the trial has " + std::to_string(observed_) +
                     " (the others are gaps)");
  }
  mean_weight_ = w_.sum() / static_cast<double>(observed_);

  auto fix = [&](int end_index, int order, const Eigen::VectorXd& value) {
    fixed_[static_cast<size_t>(end_index)][static_cast<size_t>(order)] = true;
    fixed_value_[static_cast<size_t>(end_index)][static_cast<size_t>(order)] = value.transpose() * std::pow(scale_, order);
  };
  if (boundary == JaBoundary::rest) {
    for (int e = 0; e < 2; ++e) {
      fix(e, 1, Eigen::VectorXd::Zero(d));
      fix(e, 2, Eigen::VectorXd::Zero(d));
    }
  } else if (boundary == JaBoundary::given) {
    const EndState* states[2] = {&start, &end};
    for (int e = 0; e < 2; ++e) {
      if (states[e]->position.size()) fix(e, 0, states[e]->position);
      if (states[e]->velocity.size()) fix(e, 1, states[e]->velocity);
      if (states[e]->acceleration.size()) fix(e, 2, states[e]->acceleration);
    }
  }
  // Unpenalised directions (polynomials a + bτ + cτ²) left free by the fixed entries.
  Eigen::MatrixXd constraints = Eigen::MatrixXd::Zero(6, 3);
  for (int e = 0; e < 2; ++e) {
    const double tau = e == 0 ? 0.0 : tau_(n - 1);
    const double rows[3][3] = {{1, tau, tau * tau}, {0, 1, 2 * tau}, {0, 0, 2}};
    for (int k = 0; k < 3; ++k) {
      if (fixed_[static_cast<size_t>(e)][static_cast<size_t>(k)]) {
        for (int j = 0; j < 3; ++j) constraints(3 * e + k, j) = rows[k][j];
      }
    }
  }
  nullity_ = 3 - static_cast<int>(Eigen::FullPivLU<Eigen::MatrixXd>(constraints).rank());
}

int JaSystem::width(Eigen::Index knot) const {
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return 3;
  const auto& f = fixed_[knot == 0 ? 0 : 1];
  return 3 - static_cast<int>(f[0]) - static_cast<int>(f[1]) - static_cast<int>(f[2]);
}

JaSystem::Small JaSystem::free_columns(const Mat3& a, Eigen::Index knot) const {
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return a;
  const auto& f = fixed_[knot == 0 ? 0 : 1];
  Small out(3, width(knot));
  int c = 0;
  for (int k = 0; k < 3; ++k) {
    if (!f[static_cast<size_t>(k)]) out.col(c++) = a.col(k);
  }
  return out;
}

Block JaSystem::fixed_part(Eigen::Index knot) const {
  Block v = Block::Zero(3, dims());
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return v;
  const int e = knot == 0 ? 0 : 1;
  for (int k = 0; k < 3; ++k) {
    if (fixed_[static_cast<size_t>(e)][static_cast<size_t>(k)]) v.row(k) = fixed_value_[static_cast<size_t>(e)][static_cast<size_t>(k)];
  }
  return v;
}

Block JaSystem::expand(const Small& u, Eigen::Index knot) const {
  Block x = fixed_part(knot);
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return u;
  const auto& f = fixed_[knot == 0 ? 0 : 1];
  int c = 0;
  for (int k = 0; k < 3; ++k) {
    if (!f[static_cast<size_t>(k)]) x.row(k) = u.row(c++);
  }
  return x;
}

void JaSystem::solve(double lambda) {
  const Eigen::Index n = knots(), d = dims();
  lambda6_ = std::pow(lambda * scale_, 6);
  log_det_ = 0.0;
  factors_.clear();
  factor_of_.assign(static_cast<size_t>(n), -1);
  std::vector<Small> z(static_cast<size_t>(n));
  const Eigen::Vector3d e1(1, 0, 0);

  Small prior_r(0, 0), prior_z(0, d);
  // Steady state (even steps, no gaps): the same orthogonal transform every step.
  bool steady = false;
  int steady_factor = -1;
  double steady_log_det = 0.0, steady_h = 0.0, steady_w = 0.0;
  Eigen::Matrix<double, 6, 4> steady_map;
  double root_h = -1.0;           // step of the cached m_root, m_phi
  double prev_h = -1.0, prev_w = -1.0;  // step and weight of the previous knot
  Mat3 m_phi, m_root;

  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const bool last = i == n - 1;
    const int m = width(i), mn = last ? 0 : width(i + 1);
    const bool position_fixed = (i == 0 && fixed_[0][0]) || (last && fixed_[1][0]);
    const double a = (w_(i) > 0 && !position_fixed) ? std::sqrt(lambda6_ * w_(i)) : 0.0;

    if (steady && !last && i + 1 < n - 1 && h_(i) == steady_h && w_(i) == steady_w && a > 0) {
      Eigen::Matrix<double, 4, Eigen::Dynamic, 0, 4, 3> in(4, d);
      in.topRows(3) = prior_z;
      in.row(3) = a * y_.row(i);
      const Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, 3> out = steady_map * in;
      z[k] = out.topRows(3);
      prior_z = out.bottomRows(3);
      factor_of_[k] = steady_factor;
      log_det_ += steady_log_det;
      continue;
    }
    steady = false;

    const Eigen::Index prior_rows = prior_r.rows();
    const Eigen::Index rows = prior_rows + (a > 0 ? 1 : 0) + (last ? 0 : 3);
    const Eigen::Index cols = m + mn;
    Augmented aug = Augmented::Zero(std::max(rows, cols), cols + d);
    Eigen::Index r = 0;
    if (prior_rows) {
      aug.block(0, 0, prior_rows, m) = prior_r;
      aug.block(0, cols, prior_rows, d) = prior_z;
      r = prior_rows;
    }
    const Block v = fixed_part(i);
    if (a > 0) {
      aug.block(r, 0, 1, m) = a * free_columns(Mat3(e1 * e1.transpose()), i).row(0);
      aug.block(r, cols, 1, d) = a * (y_.row(i) - v.row(0));
      ++r;
    }
    if (!last) {
      if (h_(i) != root_h) {
        m_root = interval_root(h_(i));
        m_phi = m_root * transition(h_(i));
        root_h = h_(i);
      }
      aug.block(r, 0, 3, m) = -free_columns(m_phi, i);
      aug.block(r, m, 3, mn) = free_columns(m_root, i + 1);
      const Block vn = fixed_part(i + 1);
      aug.block(r, cols, 3, d) = -(m_root * vn - m_phi * v);
    }
    Eigen::HouseholderQR<Augmented> qr(aug);
    const Augmented rmat = qr.matrixQR().triangularView<Eigen::Upper>();
    const Small rii = rmat.block(0, 0, m, m);
    double step_log_det = 0.0;
    const double largest = rmat.cwiseAbs().maxCoeff();
    for (int j = 0; j < m; ++j) {
      if (!(std::abs(rii(j, j)) > 1e-13 * largest)) {
        throw InputError("the observed samples do not determine the JA fit (" + std::to_string(observed_) +
                         " observed, boundary conditions included)");
      }
      step_log_det += 2.0 * std::log(std::abs(rii(j, j)));
    }
    log_det_ += step_log_det;
    Factor f;
    f.r_inv = rii.triangularView<Eigen::Upper>().solve(Small::Identity(m, m));
    f.r_next = rmat.block(0, m, m, mn);
    factors_.push_back(f);
    factor_of_[k] = static_cast<int>(factors_.size() - 1);
    z[k] = rmat.block(0, cols, m, d);
    if (last) break;
    Small next_r = rmat.block(m, m, mn, mn);
    Small next_z = rmat.block(m, cols, mn, d);
    // Steady state reached when the carried information stops changing on even, gap-free steps.
    if (m == 3 && mn == 3 && prior_rows == 3 && a > 0 && rows == 7 && h_(i) == prev_h && w_(i) == prev_w &&
        (next_r - prior_r).cwiseAbs().maxCoeff() <= 1e-14 * prior_r.cwiseAbs().maxCoeff()) {
      const Eigen::Matrix<double, 7, 7> qt = qr.householderQ().transpose() * Eigen::Matrix<double, 7, 7>::Identity();
      steady_map = qt.block(0, 0, 6, 4);
      steady = true;
      steady_factor = factor_of_[k];
      steady_log_det = step_log_det;
      steady_h = h_(i);
      steady_w = w_(i);
    }
    prev_h = h_(i);
    prev_w = w_(i);
    prior_r = next_r;
    prior_z = next_z;
  }

  x_.resize(static_cast<size_t>(n));
  Small u;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const Factor& f = factors_[static_cast<size_t>(factor_of_[k])];
    u = i == n - 1 ? Small(f.r_inv * z[k]) : Small(f.r_inv * (z[k] - f.r_next * u));
    x_[k] = expand(u, i);
  }
  // Derivatives 3–5 are differences of the states far below their magnitude (crackle · s⁵
  // against position): bring the states to working precision.
  refine();
  refine();
}

JaSystem::Small JaSystem::restrict_free(const Block& g, Eigen::Index knot) const {
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return g;
  const auto& f = fixed_[knot == 0 ? 0 : 1];
  Small out(width(knot), g.cols());
  int c = 0;
  for (int k = 0; k < 3; ++k) {
    if (!f[static_cast<size_t>(k)]) out.row(c++) = g.row(k);
  }
  return out;
}

void JaSystem::refine() {
  using LongBlock = Eigen::Matrix<long double, 3, Eigen::Dynamic, 0, 3, 3>;
  using LongMat = Eigen::Matrix<long double, 3, 3>;
  const Eigen::Index n = knots(), d = dims();
  // Gradient / 2 of Σ |M (x_{i+1} − Φ x_i)|² + λ̃⁶ Σ w̃_i (x_i,0 − y_i)², in long double.
  std::vector<LongBlock> grad(static_cast<size_t>(n), LongBlock::Zero(3, d));
  double cached_h = -1.0;
  LongMat p, phi, phi_t_p;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const LongBlock xi = x_[k].cast<long double>();
    const bool position_fixed = (i == 0 && fixed_[0][0]) || (i == n - 1 && fixed_[1][0]);
    if (w_(i) > 0 && !position_fixed) {
      grad[k].row(0) += static_cast<long double>(lambda6_ * w_(i)) * (xi.row(0) - y_.row(i).cast<long double>());
    }
    if (i + 1 < n) {
      if (h_(i) != cached_h) {
        cached_h = h_(i);
        const LongMat root = interval_root(cached_h).cast<long double>();
        p = root.transpose() * root;
        phi = transition(cached_h).cast<long double>();
        phi_t_p = phi.transpose() * p;
      }
      const LongBlock delta = x_[k + 1].cast<long double>() - phi * xi;
      grad[k] -= phi_t_p * delta;
      grad[k + 1] += p * delta;
    }
  }
  // Solve Rᵀ v = g forward, then R Δ = v backward (R_ii⁻ᵀ = r_invᵀ); fixed entries do not move.
  std::vector<Small> v(static_cast<size_t>(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    Small g = restrict_free(Block(grad[k].cast<double>()), i);
    if (i > 0) g -= factors_[static_cast<size_t>(factor_of_[k - 1])].r_next.transpose() * v[k - 1];
    v[k] = factors_[static_cast<size_t>(factor_of_[k])].r_inv.transpose() * g;
  }
  Small delta;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const Factor& f = factors_[static_cast<size_t>(factor_of_[k])];
    delta = i == n - 1 ? Small(f.r_inv * v[k]) : Small(f.r_inv * (v[k] - f.r_next * delta));
    x_[k] -= expand(delta, i) - fixed_part(i);
  }
}

void JaSystem::compute_marginals() {
  const Eigen::Index n = knots();
  sigma_.assign(static_cast<size_t>(n), Mat3::Zero());
  cross_.assign(static_cast<size_t>(n - 1), Mat3::Zero());
  auto embed = [&](const Small& c, Eigen::Index row_knot, Eigen::Index col_knot) {
    Mat3 out = Mat3::Zero();
    // Position in the full state of each free entry of a knot.
    auto index = [&](Eigen::Index knot) {
      std::array<int, 3> idx{0, 1, 2};
      if (knot == 0 || knot == n - 1) {
        const auto& f = fixed_[knot == 0 ? 0 : 1];
        int c = 0;
        for (int k = 0; k < 3; ++k) {
          if (!f[static_cast<size_t>(k)]) idx[static_cast<size_t>(c++)] = k;
        }
      }
      return idx;
    };
    const auto ri = index(row_knot), ci = index(col_knot);
    for (Eigen::Index a = 0; a < c.rows(); ++a) {
      for (Eigen::Index b = 0; b < c.cols(); ++b) out(ri[static_cast<size_t>(a)], ci[static_cast<size_t>(b)]) = c(a, b);
    }
    return out;
  };
  Small cov;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const Factor& f = factors_[static_cast<size_t>(factor_of_[k])];
    const Small own = f.r_inv * f.r_inv.transpose();
    if (i == n - 1) {
      cov = own;
    } else {
      const Small g = -f.r_inv * f.r_next;
      const Small cross = g * cov;
      cross_[k] = embed(cross, i, i + 1);
      cov = own + cross * g.transpose();
    }
    sigma_[k] = embed(cov, i, i);
  }
}

double JaSystem::weighted_rss() const {
  double rss = 0.0;
  for (Eigen::Index i = 0; i < knots(); ++i) {
    if (w_(i) > 0) rss += w_(i) * (x_[static_cast<size_t>(i)].row(0) - y_.row(i)).squaredNorm();
  }
  return rss;
}

double JaSystem::penalty_scaled() const {
  double total = 0.0;
  for (Eigen::Index i = 0; i + 1 < knots(); ++i) {
    const auto k = static_cast<size_t>(i);
    total += (interval_root(h_(i)) * (x_[k + 1] - transition(h_(i)) * x_[k])).squaredNorm();
  }
  return total;
}

double JaSystem::trace_hat() const {
  double trace = 0.0;
  for (Eigen::Index i = 0; i < knots(); ++i) trace += lambda6_ * w_(i) * sigma_[static_cast<size_t>(i)](0, 0);
  return trace;
}

}  // namespace motionkit::detail
