#include "ja_system.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

#include "../core/memory.hpp"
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

// Householder QR in place of a fixed-size block, reducing its first K columns: R in the upper
// triangle, each reflection's essential part below the diagonal and its coefficient in tau (the
// convention of Eigen's makeHouseholder). Every bound is a compile-time constant, so that the
// 7 × 9 step of an interior knot unrolls completely (Eigen's dynamic-size reflections do not);
// columns from UsedCols on (right-hand-side padding, zero) are left alone.
//
// Triangle: the leading Triangle × Triangle block is upper triangular (the prior's R), so rows
// j + 1 … Triangle − 1 of column j < Triangle are zero and stay zero (a reflection leaves the
// rows where its vector is zero); those rows are skipped, which changes no result.
template <int Rows, int Cols, int K, int Triangle, int UsedCols, int J>
inline void householder_step(Eigen::Matrix<double, Rows, Cols>& a, std::array<double, K>& tau) {
  constexpr int first = J < Triangle ? Triangle : J + 1;  // first row of the reflection's tail
  double tail = 0.0;
#pragma GCC unroll 8
  for (int i = first; i < Rows; ++i) tail += a(i, J) * a(i, J);
  const double alpha = a(J, J);
  if (tail <= std::numeric_limits<double>::min()) {
    tau[J] = 0.0;
#pragma GCC unroll 8
    for (int i = J + 1; i < Rows; ++i) a(i, J) = 0.0;
    return;
  }
  const double norm = std::sqrt(alpha * alpha + tail), beta = alpha >= 0 ? -norm : norm;
  const double scale = 1.0 / (alpha - beta), t = (beta - alpha) / beta;
#pragma GCC unroll 8
  for (int i = first; i < Rows; ++i) a(i, J) *= scale;
  tau[J] = t;
  a(J, J) = beta;
#pragma GCC unroll 9
  for (int c = J + 1; c < UsedCols; ++c) {
    double s = a(J, c);
#pragma GCC unroll 8
    for (int i = first; i < Rows; ++i) s += a(i, J) * a(i, c);
    s *= t;
    a(J, c) -= s;
#pragma GCC unroll 8
    for (int i = first; i < Rows; ++i) a(i, c) -= s * a(i, J);
  }
}

template <int Rows, int Cols, int K, int Triangle, int UsedCols>
void householder_in_place(Eigen::Matrix<double, Rows, Cols>& a, std::array<double, K>& tau) {
  [&]<int... J>(std::integer_sequence<int, J...>) {
    (householder_step<Rows, Cols, K, Triangle, UsedCols, J>(a, tau), ...);
  }(std::make_integer_sequence<int, K>{});
}

// Qᵀ of householder_in_place: the reflections applied in order to the identity.
template <int Rows, int Cols, int K>
Eigen::Matrix<double, Rows, Rows> householder_qt(const Eigen::Matrix<double, Rows, Cols>& a, const std::array<double, K>& tau) {
  Eigen::Matrix<double, Rows, Rows> q = Eigen::Matrix<double, Rows, Rows>::Identity();
  for (int j = 0; j < K; ++j) {
    for (int c = 0; c < Rows; ++c) {
      double s = q(j, c);
      for (int i = j + 1; i < Rows; ++i) s += a(i, j) * q(i, c);
      s *= tau[static_cast<size_t>(j)];
      q(j, c) -= s;
      for (int i = j + 1; i < Rows; ++i) q(i, c) -= s * a(i, j);
    }
  }
  return q;
}

// Capacity for n elements, the new allocation advised for huge pages before its first write.
template <class T>
void reserve_advised(std::vector<T>& v, Eigen::Index n) {
  const auto count = static_cast<size_t>(n);
  if (v.capacity() >= count) return;
  v.reserve(count);
  prefer_huge_pages(static_cast<void*>(v.data()), count * sizeof(T));
}

// Equal step lengths or weights (JaSolveThresholds::equal_step).
inline bool same_step(double u, double v) { return std::abs(u - v) <= ja_solve_thresholds.equal_step * std::abs(v); }

// The inverse of an invertible upper-triangular 3 × 3 matrix, by back substitution.
Mat3 upper_inverse(const Mat3& r) {
  Mat3 inv = Mat3::Zero();
  inv(0, 0) = 1 / r(0, 0);
  inv(1, 1) = 1 / r(1, 1);
  inv(2, 2) = 1 / r(2, 2);
  inv(0, 1) = -r(0, 1) * inv(1, 1) * inv(0, 0);
  inv(1, 2) = -r(1, 2) * inv(2, 2) * inv(1, 1);
  inv(0, 2) = -(r(0, 1) * inv(1, 2) + r(0, 2) * inv(2, 2)) * inv(0, 0);
  return inv;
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
  left.row(0) = 6 * c3;
  left.row(1) = 24 * c4;
  left.row(2) = 120 * c5;
  right.row(0) = 6 * c3 + 24 * h * c4 + 60 * h2 * c5;
  right.row(1) = 24 * c4 + 120 * h * c5;
  right.row(2) = 120 * c5;
}

JaSystem::JaSystem(const Eigen::VectorXd& t, const Eigen::MatrixXd& y, JaBoundary boundary, const EndState& start,
                   const EndState& end, JaSystem* recycle) {
  if (recycle) {  // the large buffers only: every other member starts afresh
    tau_.swap(recycle->tau_);
    h_.swap(recycle->h_);
    w_.swap(recycle->w_);
    y_.swap(recycle->y_);
    banded_ = std::move(recycle->banded_);
  }
  const Eigen::Index n = t.size(), d = y.cols();
  if (y.rows() != n) {
    throw InputError("JA smoothing: t has " + std::to_string(n) + " times but y has " + std::to_string(y.rows()) +
                     " rows; one row per time");
  }
  if (d < 1 || d > 3) {
    throw InputError("JA smoothing: y has " + std::to_string(d) + " columns; 1 to 3 coordinates are supported");
  }
  if (n < 3) throw InputError("JA smoothing needs at least 3 samples; the trial has " + std::to_string(n));
  for (Eigen::Index i = 0; i < n; ++i) {
    if (!std::isfinite(t(i)) || (i > 0 && !(t(i) > t(i - 1)))) {
      throw InputError("JA smoothing: t[" + std::to_string(i) + "] = " + format_number(t(i)) +
                       ": times must be finite and strictly increasing");
    }
  }
  // An even grid (every time within JaSolveThresholds::even_grid of a step of t₀ + i Δt, Δt the
  // mean step) is scaled
  // by Δt, so that τ_i = i to rounding (a median step can differ from Δt by the rounding of the
  // times, ≈ 1e-10 relative at 10⁶ samples, which would shift the last τ by 1e-4); other grids
  // by their median step.
  const double mean_step = (t(n - 1) - t(0)) / static_cast<double>(n - 1);
  even_grid_ = mean_step > 0;
  if (even_grid_) {
    const double t0 = t(0), tolerance = ja_solve_thresholds.even_grid * mean_step;
    const double* times = t.data();
    bool even = true;  // no early exit: the loop vectorises
    for (Eigen::Index i = 0; i < n; ++i) even &= std::abs(times[i] - t0 - static_cast<double>(i) * mean_step) <= tolerance;
    even_grid_ = even;
  }
  if (even_grid_) {
    scale_ = mean_step;
  } else {
    std::vector<double> steps(static_cast<size_t>(n - 1));
    for (Eigen::Index i = 0; i + 1 < n; ++i) steps[static_cast<size_t>(i)] = t(i + 1) - t(i);
    std::nth_element(steps.begin(), steps.begin() + static_cast<long>(steps.size() / 2), steps.end());
    scale_ = steps[steps.size() / 2];
  }
  assign_advised(tau_, (t.array() - t(0)) / scale_);
  assign_advised(h_, tau_.tail(n - 1) - tau_.head(n - 1));

  // Trapezoid weights in scaled time; a sample with any NaN coordinate is a gap.
  assign_advised(y_, y);
  w_.resize(n);
  prefer_huge_pages(w_);
  w_(0) = 0.5 * h_(0);
  w_(n - 1) = 0.5 * h_(n - 2);
  w_.segment(1, n - 2) = 0.5 * (h_.head(n - 2) + h_.tail(n - 2));
  observed_ = n;
  if (y.hasNaN()) {
    for (Eigen::Index i = 0; i < n; ++i) {
      if (y.row(i).array().isNaN().any()) {
        y_.row(i).setZero();
        w_(i) = 0.0;
        --observed_;
      }
    }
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
  corrected_ = boundary == JaBoundary::corrected;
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

  // The banded form needs an even grid (taken as τ_i = i, JaSolveThresholds::even_grid), no gaps
  // and free ends.
  use_banded_ = n >= ja_solve_thresholds.banded_min_samples && even_grid_ && observed_ == n && free_ends();
}

void JaSystem::use_state_space() {
  use_banded_ = false;
  if (!banded_solution_) return;
  banded_solution_ = false;
  solved_lambda_ = std::numeric_limits<double>::quiet_NaN();
  refined_ = marginals_ = marginals_kept_ = false;
}

double JaSystem::position_at(Eigen::Index i, Eigen::Index column) const {
  return banded_solution_ ? banded_.position_at(i, column) : x_[static_cast<size_t>(i)](0, column);
}

bool JaSystem::free_ends() const {
  for (const auto& end : fixed_) {
    for (bool fixed : end) {
      if (fixed) return false;
    }
  }
  return true;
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
  Block v = Block::Zero();
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return v;
  const int e = knot == 0 ? 0 : 1;
  for (int k = 0; k < 3; ++k) {
    if (fixed_[static_cast<size_t>(e)][static_cast<size_t>(k)]) v.row(k).head(dims()) = fixed_value_[static_cast<size_t>(e)][static_cast<size_t>(k)];
  }
  return v;
}

Mat3 JaSystem::embed(const Small& compact, Eigen::Index row_knot, Eigen::Index col_knot, bool identity_on_fixed) const {
  const Eigen::Index n = knots();
  auto slots = [&](Eigen::Index knot) {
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
  const auto ri = slots(row_knot);
  const std::array<int, 3> ci = col_knot < 0 ? std::array<int, 3>{0, 1, 2} : slots(col_knot);
  Mat3 out = Mat3::Zero();
  for (Eigen::Index a = 0; a < compact.rows(); ++a) {
    for (Eigen::Index b = 0; b < compact.cols(); ++b) out(ri[static_cast<size_t>(a)], ci[static_cast<size_t>(b)]) = compact(a, b);
  }
  if (identity_on_fixed) {
    for (int k = 0; k < 3; ++k) {
      if (out.row(k).isZero() && out.col(k).isZero()) out(k, k) = 1.0;
    }
  }
  return out;
}

Block JaSystem::clear_fixed(Block g, Eigen::Index knot) const {
  const Eigen::Index n = knots();
  if (knot != 0 && knot != n - 1) return g;
  const auto& f = fixed_[knot == 0 ? 0 : 1];
  for (int k = 0; k < 3; ++k) {
    if (f[static_cast<size_t>(k)]) g.row(k).setZero();
  }
  return g;
}

void JaSystem::solve(double lambda, bool refined) {
  if (lambda == solved_lambda_) {
    if (refined && !refined_) refine_current();
    return;
  }
  banded_solution_ = false;
  if (use_banded_ && solve_banded(lambda, refined)) return;
  solve_state_space(lambda, refined);
}

void JaSystem::refine_current() {
  if (!banded_solution_) {
    refine_to_precision();
  } else if (banded_.refine()) {
    refined_ = true;
  } else {
    // The banded refinement does not converge at this λΔt: the state-space form solves instead.
    // (The banded form is not tried again: its solve is deterministic and would fail the same way.)
    banded_solution_ = false;
    solve_state_space(solved_lambda_, true);
  }
}

bool JaSystem::solve_banded(double lambda, bool refined) {
  // The banded form where its refinement converges (JaSolveThresholds::banded_min_lambda_step); the
  // state-space form for smaller λΔt. Both give log det H in full, so a λ search may cross.
  lambda6_ = std::pow(lambda * scale_, 6);
  if (!(lambda * scale_ >= ja_solve_thresholds.banded_min_lambda_step && banded_.solve(y_, lambda6_, refined))) return false;
  banded_solution_ = true;
  log_det_ = banded_.log_det();
  trace_ = banded_.trace_hat();
  solved_lambda_ = lambda;
  refined_ = refined;
  marginals_ = true;  // the trace comes with the solve
  marginals_kept_ = false;
  return true;
}

void JaSystem::solve_state_space(double lambda, bool refined) {
  const Eigen::Index n = knots();
  factor_state_space(lambda);
  reserve_advised(x_, n);
  x_.resize(static_cast<size_t>(n));
  back_substitute(buffer_, x_);
  x_.front() += fixed_part(0);
  x_.back() += fixed_part(n - 1);
  solved_lambda_ = lambda;
  if (refined) refine_to_precision();
}

void JaSystem::factor_state_space(double lambda) {
  const Eigen::Index n = knots(), d = dims();
  solved_lambda_ = std::numeric_limits<double>::quiet_NaN();  // until the factors are complete
  refined_ = marginals_ = marginals_kept_ = false;
  lambda6_ = std::pow(lambda * scale_, 6);
  log_det_ = 0.0;
  factors_.clear();
  reserve_advised(factors_, n);  // virtual until used: steady stretches share one
  reserve_advised(factor_of_, n);
  factor_of_.assign(static_cast<size_t>(n), -1);
  std::vector<Block>& z = buffer_;  // R x = z, full coordinates
  reserve_advised(z, n);
  z.resize(static_cast<size_t>(n));

  Sweep sweep;
  sweep.prior_r = Small(0, 0);
  sweep.prior_z = Small(0, d);
  for (Eigen::Index i = 0; i < n; ++i) {
    if (sweep.steady) {
      i = steady_stretch(sweep, z, i);
      sweep.prior_z = sweep.carried.leftCols(d);
      sweep.steady = false;
    }
    const bool last = i == n - 1;
    const double a = data_root(i);
    if (!last && width(i) == 3 && width(i + 1) == 3 && sweep.prior_r.rows() == 3) {
      interior_knot(sweep, z, i, a);
    } else {
      end_knot(sweep, z, i, a);
    }
  }
}

double JaSystem::data_root(Eigen::Index i) const {
  const bool position_fixed = (i == 0 && fixed_[0][0]) || (i == knots() - 1 && fixed_[1][0]);
  return (w_(i) > 0 && !position_fixed) ? std::sqrt(lambda6_ * w_(i)) : 0.0;
}

void JaSystem::update_interval(Sweep& sweep, Eigen::Index i) const {
  if (same_step(h_(i), sweep.root_h)) return;
  sweep.root_h = h_(i);
  sweep.m_root = interval_root(sweep.root_h);
  sweep.m_phi = sweep.m_root * transition(sweep.root_h);
}

Eigen::Index JaSystem::steady_stretch(Sweep& sweep, std::vector<Block>& z, Eigen::Index i) {
  const Eigen::Index n = knots(), d = dims();
  // Locals, so that the stores into z cannot alias them.
  const Eigen::Matrix<double, 6, 4> map = sweep.steady_map;
  Block carried = sweep.carried;
  const int factor = sweep.steady_factor;
  const double step_log_det = sweep.steady_log_det, steady_h = sweep.steady_h, steady_w = sweep.steady_w;
  for (; i + 1 < n - 1; ++i) {
    const double a = data_root(i);
    if (!(same_step(h_(i), steady_h) && same_step(w_(i), steady_w) && a > 0)) break;
    // [z_i; carried] = map [carried; a y_i], column by coordinate (padding stays 0).
    const auto k = static_cast<size_t>(i);
    Block& zk = z[k];
    for (Eigen::Index c = 0; c < d; ++c) {
      const double c0 = carried(0, c), c1 = carried(1, c), c2 = carried(2, c), ay = a * y_(i, c);
      double out[6];
      for (int r = 0; r < 6; ++r) out[r] = map(r, 0) * c0 + map(r, 1) * c1 + map(r, 2) * c2 + map(r, 3) * ay;
      zk(0, c) = out[0], zk(1, c) = out[1], zk(2, c) = out[2];
      carried(0, c) = out[3], carried(1, c) = out[4], carried(2, c) = out[5];
    }
    for (Eigen::Index c = d; c < 3; ++c) zk.col(c).setZero();
    factor_of_[k] = factor;
    log_det_ += step_log_det;
  }
  sweep.carried = carried;
  return i;
}

void JaSystem::interior_knot(Sweep& sweep, std::vector<Block>& z, Eigen::Index i, double a) {
  const Eigen::Index d = dims();
  const auto k = static_cast<size_t>(i);
  const JaSolveThresholds& limits = ja_solve_thresholds;
  // Rows prior (0–2), interval (3–5), sample (6, zero in a gap); columns x_i, x_{i+1},
  // right-hand side.
  Eigen::Matrix<double, 7, 9> q = Eigen::Matrix<double, 7, 9>::Zero();
  q.topLeftCorner<3, 3>() = sweep.prior_r;
  q.block(0, 6, 3, d) = sweep.prior_z;
  update_interval(sweep, i);
  q.block<3, 3>(3, 0) = -sweep.m_phi;
  q.block<3, 3>(3, 3) = sweep.m_root;
  if (a > 0) {
    q(6, 0) = a;
    q.block(6, 6, 1, d) = a * y_.row(i);
  }
  std::array<double, 6> tau;
  switch (d) {  // the right-hand side's columns: one per coordinate
    case 1: householder_in_place<7, 9, 6, 3, 7>(q, tau); break;
    case 2: householder_in_place<7, 9, 6, 3, 8>(q, tau); break;
    default: householder_in_place<7, 9, 6, 3, 9>(q, tau); break;
  }
  // R_ii is never singular here: it contains the interval's full-rank M Φ.
  const Mat3 rii = q.topLeftCorner<3, 3>().triangularView<Eigen::Upper>();
  const double step_log_det = 2.0 * std::log(std::abs(rii(0, 0) * rii(1, 1) * rii(2, 2)));
  log_det_ += step_log_det;
  factors_.push_back({upper_inverse(rii), q.block<3, 3>(0, 3)});
  factor_of_[k] = static_cast<int>(factors_.size() - 1);
  z[k] = q.block<3, 3>(0, 6);
  const Mat3 next_r = q.block<3, 3>(3, 3).triangularView<Eigen::Upper>();
  // Steady state: on even, gap-free steps the carried information converges to a fixed point;
  // once its change is at the rounding floor the transform is frozen (the thresholds'
  // steady_* fields say when). The long-double refinement in refine() uses the exact system
  // and removes what freezing leaves.
  const bool even_step = a > 0 && same_step(h_(i), sweep.prev_h) && same_step(w_(i), sweep.prev_w);
  const double change = (next_r - sweep.prior_r).cwiseAbs().maxCoeff() / sweep.prior_r.cwiseAbs().maxCoeff();
  if (even_step && change <= limits.steady_floor) {
    sweep.stalled = change >= sweep.smallest_change ? sweep.stalled + 1 : 0;
    sweep.smallest_change = std::min(sweep.smallest_change, change);
  } else {
    sweep.stalled = 0;
    sweep.smallest_change = std::numeric_limits<double>::infinity();
  }
  if (even_step && (change <= limits.steady_change || sweep.stalled >= limits.steady_stalled)) {
    const Eigen::Matrix<double, 7, 7> qt = householder_qt<7, 9, 6>(q, tau);
    sweep.steady_map << qt.block<6, 3>(0, 0), qt.block<6, 1>(0, 6);
    sweep.steady = true;
    sweep.steady_factor = factor_of_[k];
    sweep.steady_log_det = step_log_det;
    sweep.steady_h = h_(i);
    sweep.steady_w = w_(i);
    sweep.carried = Block::Zero();
    sweep.carried.leftCols(d) = q.block(3, 6, 3, d);
  }
  sweep.prev_h = h_(i);
  sweep.prev_w = w_(i);
  sweep.prior_r = next_r;
  sweep.prior_z = q.block(3, 6, 3, d);
}

void JaSystem::end_knot(Sweep& sweep, std::vector<Block>& z, Eigen::Index i, double a) {
  const Eigen::Index n = knots(), d = dims();
  const auto k = static_cast<size_t>(i);
  const bool last = i == n - 1;
  const int m = width(i), mn = last ? 0 : width(i + 1);
  if (last && m == 0) {
    // Every entry of the last knot is fixed (given position, velocity and acceleration): its
    // state is known; an identity factor keeps the back substitution uniform. (A fully fixed
    // first knot still goes through the QR: its interval rows inform the next knot.)
    factors_.push_back({Mat3::Identity(), Mat3::Zero()});
    factor_of_[k] = static_cast<int>(factors_.size() - 1);
    z[k] = Block::Zero();
    return;
  }
  // The augmented block at its own size, in compact coordinates of the free entries.
  const Eigen::Index prior_rows = sweep.prior_r.rows();
  const Eigen::Index rows = prior_rows + (a > 0 ? 1 : 0) + (last ? 0 : 3);
  const Eigen::Index cols = m + mn;
  Augmented aug = Augmented::Zero(std::max(rows, cols), cols + d);
  Eigen::Index r = 0;
  if (prior_rows) {
    aug.block(0, 0, prior_rows, m) = sweep.prior_r;
    aug.block(0, cols, prior_rows, d) = sweep.prior_z;
    r = prior_rows;
  }
  const Block v = fixed_part(i);
  if (a > 0) {
    const Eigen::Vector3d e1(1, 0, 0);
    aug.block(r, 0, 1, m) = a * free_columns(Mat3(e1 * e1.transpose()), i).row(0);
    aug.block(r, cols, 1, d) = a * (y_.row(i) - v.row(0).head(d));
    ++r;
  }
  if (!last) {
    update_interval(sweep, i);
    aug.block(r, 0, 3, m) = -free_columns(sweep.m_phi, i);
    aug.block(r, m, 3, mn) = free_columns(sweep.m_root, i + 1);
    aug.block(r, cols, 3, d) = -(sweep.m_root * fixed_part(i + 1) - sweep.m_phi * v).leftCols(d);
  }
  // Householder QR of the whole augmented block, unblocked: at these sizes (≤ 8 × 9) Eigen's
  // blocked HouseholderQR spends more on its block reflectors than on the reflections.
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, 9, 1> h_coeffs(std::min(aug.rows(), aug.cols()));
  for (Eigen::Index j = 0; j < h_coeffs.size(); ++j) {
    const Eigen::Index below = aug.rows() - j;
    double beta = 0.0;
    aug.col(j).tail(below).makeHouseholderInPlace(h_coeffs(j), beta);
    aug(j, j) = beta;
    double workspace[9];
    aug.bottomRightCorner(below, aug.cols() - j - 1).applyHouseholderOnTheLeft(aug.col(j).tail(below - 1), h_coeffs(j), workspace);
  }
  const Augmented rmat = aug.triangularView<Eigen::Upper>();
  const Small rii = rmat.block(0, 0, m, m);
  double step_log_det = 0.0;
  const double largest = rmat.cwiseAbs().maxCoeff();
  for (int j = 0; j < m; ++j) {
    if (!(std::abs(rii(j, j)) > ja_solve_thresholds.pivot * largest)) {
      throw InputError("the observed samples do not determine the JA fit (" + std::to_string(observed_) +
                       " observed, boundary conditions included)");
    }
    step_log_det += 2.0 * std::log(std::abs(rii(j, j)));
  }
  log_det_ += step_log_det;
  Factor f;
  f.r_inv = embed(Small(rii.triangularView<Eigen::Upper>().solve(Small::Identity(m, m))), i, i, true);
  f.r_next = last ? Mat3::Zero() : embed(Small(rmat.block(0, m, m, mn)), i, i + 1, false);
  factors_.push_back(f);
  factor_of_[k] = static_cast<int>(factors_.size() - 1);
  Small padded = Small::Zero(m, 3);
  padded.leftCols(d) = rmat.block(0, cols, m, d);
  z[k] = embed(padded, i, -1, false);
  if (last) return;
  sweep.prev_h = h_(i);
  sweep.prev_w = w_(i);
  sweep.prior_r = rmat.block(m, m, mn, mn);
  sweep.prior_z = rmat.block(m, cols, mn, d);
}

void JaSystem::refine_to_precision() {
  // Derivatives 3–5 are differences of the states far below their magnitude (crackle · s⁵
  // against position): bring the states to working precision.
  const JaSolveThresholds& limits = ja_solve_thresholds;
  for (int pass = 0; pass < limits.refine_passes && refine() > limits.refine_step; ++pass) {
  }
  refined_ = true;
}
void JaSystem::back_substitute(const std::vector<Block>& v, std::vector<Block>& u) const {
  const Eigen::Index n = knots(), d = dims();
  double next[3][3] = {};  // u_{i+1}, [row][column]
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const Factor& f = factors_[static_cast<size_t>(factor_of_[k])];
    const Block& vk = v[k];
    Block& uk = u[k];
    for (Eigen::Index c = 0; c < d; ++c) {
      double rhs[3];
      for (int r = 0; r < 3; ++r) {
        rhs[r] = vk(r, c) - (f.r_next(r, 0) * next[0][c] + f.r_next(r, 1) * next[1][c] + f.r_next(r, 2) * next[2][c]);
      }
      for (int r = 0; r < 3; ++r) next[r][c] = f.r_inv(r, 0) * rhs[0] + f.r_inv(r, 1) * rhs[1] + f.r_inv(r, 2) * rhs[2];
      uk(0, c) = next[0][c], uk(1, c) = next[1][c], uk(2, c) = next[2][c];
    }
    for (Eigen::Index c = d; c < 3; ++c) uk.col(c).setZero();
  }
}

double JaSystem::refine() {
  using Long = long double;
  const Eigen::Index n = knots(), d = dims();
  // Gradient / 2 of Σ |M (x_{i+1} − Φ x_i)|² + λ̃⁶ Σ w̃_i (x_i,0 − y_i)², in long double, column
  // by column (the padding columns of a block are zero).
  std::vector<Block>& grad = buffer_;
  grad.resize(static_cast<size_t>(n));
  Long carry[3][3] = {};  // P δ of interval i−1, its contribution to knot i: [row][column]
  double cached_h = -1.0;
  Long p[3][3] = {}, h = 0, half_h2 = 0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const Block& xi = x_[k];
    Block g = Block::Zero();
    const bool position_fixed = (i == 0 && fixed_[0][0]) || (i == n - 1 && fixed_[1][0]);
    const Long data_weight = (w_(i) > 0 && !position_fixed) ? static_cast<Long>(lambda6_ * w_(i)) : 0;
    if (i + 1 < n && !same_step(h_(i), cached_h)) {
      cached_h = h_(i);
      // P = Q(h)⁻¹ = MᵀM (interval_precision), in long double.
      h = cached_h;
      half_h2 = h * h / 2;
      const Long h2 = h * h, h3 = h2 * h, h4 = h3 * h, h5 = h4 * h;
      const Long values[3][3] = {{720 / h5, -360 / h4, 60 / h3}, {-360 / h4, 192 / h3, -36 / h2}, {60 / h3, -36 / h2, 9 / h}};
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) p[r][c] = values[r][c];
      }
    }
    for (Eigen::Index c = 0; c < d; ++c) {
      const Long x0 = xi(0, c), x1 = xi(1, c), x2 = xi(2, c);
      Long g0 = carry[0][c], g1 = carry[1][c], g2 = carry[2][c];
      if (data_weight > 0) g0 += data_weight * (x0 - static_cast<Long>(y_(i, c)));
      if (i + 1 < n) {
        // δ = x_{i+1} − Φ x_i, Φ = [[1, h, h²/2], [0, 1, h], [0, 0, 1]]; then P δ and Φᵀ P δ.
        const Block& xn = x_[k + 1];
        const Long d0 = xn(0, c) - (x0 + h * x1 + half_h2 * x2), d1 = xn(1, c) - (x1 + h * x2), d2 = xn(2, c) - x2;
        const Long q0 = p[0][0] * d0 + p[0][1] * d1 + p[0][2] * d2;
        const Long q1 = p[1][0] * d0 + p[1][1] * d1 + p[1][2] * d2;
        const Long q2 = p[2][0] * d0 + p[2][1] * d1 + p[2][2] * d2;
        g0 -= q0;
        g1 -= h * q0 + q1;
        g2 -= half_h2 * q0 + h * q1 + q2;
        carry[0][c] = q0, carry[1][c] = q1, carry[2][c] = q2;
      }
      g(0, c) = static_cast<double>(g0), g(1, c) = static_cast<double>(g1), g(2, c) = static_cast<double>(g2);
    }
    grad[k] = clear_fixed(g, i);
  }
  // Solve Rᵀ v = g forward (v_i = R_ii⁻ᵀ (g_i − R_{i−1,i}ᵀ v_{i−1}), R_ii⁻ᵀ = r_invᵀ), then
  // R Δ = v backward; fixed slots stay 0.
  double previous[3][3] = {};  // v_{i−1}, [row][column]
  const Mat3* previous_next = nullptr;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    const Factor& f = factors_[static_cast<size_t>(factor_of_[k])];
    Block& gk = grad[k];
    for (Eigen::Index c = 0; c < d; ++c) {
      double rhs[3] = {gk(0, c), gk(1, c), gk(2, c)};
      if (previous_next) {
        const Mat3& b = *previous_next;
        for (int r = 0; r < 3; ++r) rhs[r] -= b(0, r) * previous[0][c] + b(1, r) * previous[1][c] + b(2, r) * previous[2][c];
      }
      for (int r = 0; r < 3; ++r) previous[r][c] = f.r_inv(0, r) * rhs[0] + f.r_inv(1, r) * rhs[1] + f.r_inv(2, r) * rhs[2];
      gk(0, c) = previous[0][c], gk(1, c) = previous[1][c], gk(2, c) = previous[2][c];
    }
    if (i == 0 || i == n - 1) {
      gk = clear_fixed(gk, i);
      for (int r = 0; r < 3; ++r) {
        for (Eigen::Index c = 0; c < d; ++c) previous[r][c] = gk(r, c);
      }
    }
    previous_next = &f.r_next;
  }
  // R Δ = v: the fixed slots of v are 0 and R carries identity rows there, so Δ keeps them 0.
  back_substitute(grad, grad);
  double largest_step = 0.0, largest_state = 0.0;
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto k = static_cast<size_t>(i);
    x_[k] -= grad[k];
    largest_step = std::max(largest_step, grad[k].row(0).cwiseAbs().maxCoeff());
    largest_state = std::max(largest_state, x_[k].row(0).cwiseAbs().maxCoeff());
  }
  return largest_state > 0 ? largest_step / largest_state : 0.0;
}

void JaSystem::compute_marginals(bool keep) {
  if (marginals_ && (marginals_kept_ || !keep)) return;
  if (banded_solution_) {  // keep: the covariances need the state-space factors
    const double lambda = solved_lambda_;
    use_state_space();
    solve(lambda, true);
  }
  const Eigen::Index n = knots();
  // The steady-state test needs Σ two knots back; without `keep` only a window of three is held.
  std::vector<Mat3> window(3, Mat3::Zero());
  sigma_.resize(keep ? static_cast<size_t>(n) : 0);
  cross_.resize(keep ? static_cast<size_t>(n - 1) : 0);
  Mat3 cov = Mat3::Zero(), cross_k = Mat3::Zero(), previous_cross = Mat3::Zero();
  int previous_factor = -1;
  trace_ = 0.0;
  for (Eigen::Index i = n - 1; i >= 0; --i) {
    const auto k = static_cast<size_t>(i);
    const int index = factor_of_[k];
    const Factor& f = factors_[static_cast<size_t>(index)];
    const Mat3& two_back = window[static_cast<size_t>((i + 2) % 3)];
    if (i == n - 1) {
      cov = clear_fixed(f.r_inv * f.r_inv.transpose(), i);
    } else if (index == previous_factor && i + 1 < n - 1 &&
               (cov - two_back).cwiseAbs().maxCoeff() <= ja_solve_thresholds.steady_covariance * cov.cwiseAbs().maxCoeff()) {
      // Steady stretch and converged covariance: the recursion is at its fixed point.
      cross_k = previous_cross;
    } else {
      const Mat3 g = -f.r_inv * f.r_next;
      cross_k = g * cov;
      cov = f.r_inv * f.r_inv.transpose() + cross_k * g.transpose();
      cov = clear_fixed(Mat3(clear_fixed(cov, i).transpose()), i);
    }
    window[static_cast<size_t>(i % 3)] = cov;
    previous_cross = cross_k;
    if (keep) {
      sigma_[k] = cov;
      if (i + 1 < n) cross_[k] = cross_k;
    }
    trace_ += lambda6_ * w_(i) * cov(0, 0);
    previous_factor = index;
  }
  marginals_ = true;
  marginals_kept_ = keep;
}

double JaSystem::weighted_rss() const {
  if (banded_solution_) return banded_.weighted_rss();
  double rss = 0.0;
  for (Eigen::Index i = 0; i < knots(); ++i) {
    if (w_(i) > 0) rss += w_(i) * (x_[static_cast<size_t>(i)].row(0).head(dims()) - y_.row(i)).squaredNorm();
  }
  return rss;
}

double JaSystem::penalty_scaled() const {
  if (banded_solution_) return banded_.penalty();
  double total = 0.0, cached_h = -1.0;
  Mat3 root = Mat3::Zero(), phi = Mat3::Zero();
  for (Eigen::Index i = 0; i + 1 < knots(); ++i) {
    const auto k = static_cast<size_t>(i);
    if (std::abs(h_(i) - cached_h) > ja_solve_thresholds.equal_step * cached_h) {
      cached_h = h_(i);
      root = interval_root(cached_h);
      phi = transition(cached_h);
    }
    total += (root * (x_[k + 1] - phi * x_[k])).squaredNorm();
  }
  return total;
}

double JaSystem::trace_hat() const { return trace_; }

}  // namespace motionkit::detail
