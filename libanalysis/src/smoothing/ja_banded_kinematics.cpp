// The kinematics (ja_banded_steps.hpp): position and derivatives 1–5 at the knots, local exact
// formulas of y, e and γ.
#include <algorithm>
#include <array>

#include "ja_banded.hpp"

namespace motionkit::detail {

using banded::second_difference;

namespace {

// Velocity and acceleration (and, with High, jerk, snap, crackle) at knots [from, to) of one
// coordinate, in scaled units times unscale (orders 3–5 in units of η: unscale carries λ̃⁶).
// With Checked, η_j is 0 outside [0, m). On piece [i, i+1] the fifth derivative is
// c_i = γ_i − 2γ_{i−1} + γ_{i−2}; at knot i the fourth is γ_{i−1} − γ_{i−2} and the third
// (γ_{i−1} + γ_{i−2}) / 2 (the quadratic B-splines' values and slopes at the knots). Taylor
// expansions of r at knot i to i ± 1 give
//   r_{i+1} + r_{i−1} − 2 r_i = r''_i + r⁽⁴⁾_i / 12 + (c_i − c_{i−1}) / 120,
//   r_{i+1} − r_{i−1} = 2 r'_i + r⁽³⁾_i / 3 + (c_i + c_{i−1}) / 120,
// the differences of r taken as differences of y plus differences of e (r itself is rounded
// to its last bit, far coarser than r'' Δt² at high rates): Δ²y and Δ²e nearly cancel, each is
// exact enough, and their sum is exact where they cancel.
struct KnotInputs {
  const double* eta;  // η, m entries
  const double* y;
  const double* e;  // r − y
  Eigen::Index m;
  double lambda6;
};

template <bool Checked>
double eta_at(const KnotInputs& in, Eigen::Index j) {
  if constexpr (Checked) return j >= 0 && j < in.m ? in.eta[j] : 0.0;
  else return in.eta[j];
}

// r''_i in scaled units (the end formulas need it unrounded by unscale).
template <bool Checked>
double second_at(const KnotInputs& in, Eigen::Index i) {
  const double gm1 = eta_at<Checked>(in, i - 1), gm2 = eta_at<Checked>(in, i - 2);
  const double left = gm1 - 2.0 * gm2 + eta_at<Checked>(in, i - 3), right = eta_at<Checked>(in, i) - 2.0 * gm1 + gm2;
  const double differences = second_difference(in.y[i - 1], in.y[i], in.y[i + 1]) + second_difference(in.e[i - 1], in.e[i], in.e[i + 1]);
  return differences - in.lambda6 * ((gm1 - gm2) / 12 + (right - left) / 120);
}

template <bool Checked, bool High>
void knots(const KnotInputs& in, Eigen::Index from, Eigen::Index to, const std::array<double, 6>& unscale,
           double* __restrict r, double* __restrict vel, double* __restrict acc, double* __restrict jerk,
           double* __restrict snap, double* __restrict crackle) {
  const double* __restrict y = in.y;
  const double* __restrict e = in.e;
  const double lambda6 = in.lambda6;
  for (Eigen::Index i = from; i < to; ++i) {
    r[i] = (y[i] + e[i]) * unscale[0];
    const double gm1 = eta_at<Checked>(in, i - 1), gm2 = eta_at<Checked>(in, i - 2);
    const double left = gm1 - 2.0 * gm2 + eta_at<Checked>(in, i - 3), right = eta_at<Checked>(in, i) - 2.0 * gm1 + gm2;
    const double third = 0.5 * (gm1 + gm2), fourth = gm1 - gm2;
    const double differences = second_difference(y[i - 1], y[i], y[i + 1]) + second_difference(e[i - 1], e[i], e[i + 1]);
    acc[i] = (differences - lambda6 * (fourth / 12 + (right - left) / 120)) * unscale[2];
    vel[i] = (0.5 * ((y[i + 1] - y[i - 1]) + (e[i + 1] - e[i - 1])) - lambda6 * (third / 6 + (right + left) / 240)) * unscale[1];
    if constexpr (High) {
      jerk[i] = third * unscale[3];
      snap[i] = fourth * unscale[4];
      crackle[i] = 0.5 * (left + right) * unscale[5];
    }
  }
}

template <bool High>
void all_knots(const KnotInputs& in, Eigen::Index n, const std::array<double, 6>& unscale, double* r, double* vel,
               double* acc, double* jerk, double* snap, double* crackle) {
  knots<true, High>(in, 1, 4, unscale, r, vel, acc, jerk, snap, crackle);
  knots<false, High>(in, 4, in.m, unscale, r, vel, acc, jerk, snap, crackle);
  knots<true, High>(in, in.m, n - 1, unscale, r, vel, acc, jerk, snap, crackle);
}

}  // namespace

void BandedJa::kinematics(Kinematics& out, const std::array<double, 6>& unscale, int last_order) const {
  const Eigen::Index n = n_, m = m_, d = eta_.cols();
  const Eigen::MatrixXd& y = *y_;
  // Orders 3–5 from γ = λ̃⁶ η: their unscaling factors take λ̃⁶ along.
  std::array<double, 6> high = unscale;
  for (int k = 3; k < 6; ++k) high[static_cast<size_t>(k)] *= lambda6_;
  for (Eigen::Index c = 0; c < d; ++c) {
    const KnotInputs in{eta_.col(c).data(), y.col(c).data(), e_.col(c).data(), m, lambda6_};
    const double* yc = in.y;
    const double* e = in.e;
    double* r = out.value[0].col(c).data();
    double* vel = out.value[1].col(c).data();
    double* acc = out.value[2].col(c).data();
    r[0] = (yc[0] + e[0]) * unscale[0];
    r[n - 1] = (yc[n - 1] + e[n - 1]) * unscale[0];
    if (last_order >= 5) {
      all_knots<true>(in, n, high, r, vel, acc, out.value[3].col(c).data(), out.value[4].col(c).data(), out.value[5].col(c).data());
    } else {
      all_knots<false>(in, n, high, r, vel, acc, nullptr, nullptr, nullptr);
      for (int k = 3; k <= last_order; ++k) {  // jerk alone, or jerk and snap
        double* v = out.value[static_cast<size_t>(k)].col(c).data();
        for (Eigen::Index i = 1; i < n - 1; ++i) {
          const double gm1 = i >= 1 && i - 1 < m ? in.eta[i - 1] : 0.0, gm2 = i >= 2 && i - 2 < m ? in.eta[i - 2] : 0.0;
          v[i] = (k == 3 ? 0.5 * (gm1 + gm2) : gm1 - gm2) * high[static_cast<size_t>(k)];
        }
      }
    }
    // Ends: r⁽³⁾ = r⁽⁴⁾ = 0 (natural), and r'' integrates the third derivative over the end piece.
    const double c_first = lambda6_ * eta_at<true>(in, 0), c_last = lambda6_ * eta_at<true>(in, n - 4);
    const double before_last_jerk = lambda6_ * 0.5 * (eta_at<true>(in, n - 3) + eta_at<true>(in, n - 4));
    const double before_last_snap = lambda6_ * (eta_at<true>(in, n - 3) - eta_at<true>(in, n - 4));
    const double a0 = second_at<true>(in, 1) - c_first / 6;
    const double v0 = (yc[1] - yc[0]) + (e[1] - e[0]) - a0 / 2 - c_first / 120;
    const double a_end = second_at<true>(in, n - 2) + before_last_jerk + before_last_snap / 2 + c_last / 6;
    const double v_end = (yc[n - 1] - yc[n - 2]) + (e[n - 1] - e[n - 2]) + a_end / 2 - c_last / 120;
    vel[0] = v0 * unscale[1];
    acc[0] = a0 * unscale[2];
    vel[n - 1] = v_end * unscale[1];
    acc[n - 1] = a_end * unscale[2];
    for (int k = 3; k <= std::min(last_order, 4); ++k) out.value[static_cast<size_t>(k)](0, c) = out.value[static_cast<size_t>(k)](n - 1, c) = 0.0;
    if (last_order >= 5) {
      out.value[5](0, c) = c_first * unscale[5];
      out.value[5](n - 1, c) = c_last * unscale[5];
    }
  }
}

}  // namespace motionkit::detail
