#include "motionkit/models/macc.hpp"

#include <cmath>

#include "motionkit/core/error.hpp"
#include "models/macc_closed_form.hpp"

namespace motionkit {

MaccProfile macc_profile(double L, double T, double u) {
  if (!(L > 0)) throw OptionError("MACC L = " + format_number(L) + ": must be > 0");
  if (!(T > 0)) throw OptionError("MACC T = " + format_number(T) + ": must be > 0");
  const double uT3 = u * T * T * T;
  if (!(uT3 >= 24 * L)) {
    throw OptionError("MACC u = " + format_number(u) + ": below 24 L/T³ = " + format_number(24 * L / (T * T * T)) +
                      "; no trajectory reaches L in T");
  }
  MaccProfile p;
  p.L = L;
  p.T = T;
  p.u = u;
  const auto switching = detail::macc_switching(L, T, u);
  p.t1 = switching.t1;
  p.t2 = T - switching.t1;  // symmetric about T/2
  p.c0 = switching.c0;
  return p;
}

Eigen::VectorXd evaluate(const MaccProfile& p, const Eigen::VectorXd& t, int order) {
  if (order < 0 || order > 5) throw OptionError("order = " + std::to_string(order) + ": must be 0–5");
  Eigen::VectorXd out(t.size());
  // State at t1 from the first segment x = u t³/6; the middle segment continues it with jerk c0.
  const double x1 = p.u * p.t1 * p.t1 * p.t1 / 6, v1 = p.u * p.t1 * p.t1 / 2, a1 = p.u * p.t1;
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    const double ti = t(i);
    if (ti <= 0 || ti >= p.T) {
      out(i) = order == 0 ? (ti <= 0 ? 0.0 : p.L) : 0.0;
      continue;
    }
    if (order >= 4) {
      out(i) = 0.0;
      continue;
    }
    if (ti < p.t1 || ti > p.t2) {
      // First segment, or the last one written about the end: x = L − u (T − t)³/6.
      const bool first = ti < p.t1;
      const double s = first ? ti : p.T - ti;
      const double sign = first ? 1.0 : -1.0;  // d/dt of (T − t) is −1
      switch (order) {
        case 0: out(i) = first ? p.u * s * s * s / 6 : p.L - p.u * s * s * s / 6; break;
        case 1: out(i) = p.u * s * s / 2; break;
        case 2: out(i) = sign * p.u * s; break;
        default: out(i) = p.u; break;
      }
      continue;
    }
    const double h = ti - p.t1;
    switch (order) {
      case 0: out(i) = x1 + v1 * h + a1 * h * h / 2 + p.c0 * h * h * h / 6; break;
      case 1: out(i) = v1 + a1 * h + p.c0 * h * h / 2; break;
      case 2: out(i) = a1 + p.c0 * h; break;
      default: out(i) = p.c0; break;
    }
  }
  return out;
}

double macc_peak_speed(const MaccProfile& p) {
  return (p.T * p.T * p.u - std::sqrt(p.T * p.u * (p.T * p.T * p.T * p.u - 24 * p.L))) / 8;
}

bool macc_lower_limit_feasible(const MaccProfile& p, double u_m1) { return p.c0 >= -u_m1; }

}  // namespace motionkit
