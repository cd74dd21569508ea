#pragma once
// The MACC closed form of paper 001 Lemma 2 (formulas.md §5), templated on the scalar so that
// models/macc.cpp (double) and the Ceres fit (Jets) evaluate the same expressions.

#include <cmath>

namespace motionkit::detail {

template <typename S>
struct MaccSwitching {
  S t1;  // first switching time, s
  S c0;  // middle-segment jerk
};

// Precondition: L > 0, T > 0, u T³ > 24 L.
template <typename S>
MaccSwitching<S> macc_switching(const S& L, const S& T, const S& u) {
  using std::sqrt;
  const S uT3 = u * T * T * T;
  const S excess = uT3 - 24.0 * L;
  return {T / 2.0 * (1.0 - sqrt(excess / uT3)),                 // Lemma 2, t1
          -24.0 * u * L / (excess + sqrt(uT3 * excess))};        // Lemma 2, c0
}

// Speed at time s after onset (0 outside [0, T]); the profile is symmetric about T/2.
template <typename S>
S macc_speed(const S& L, const S& T, const S& u, const S& s) {
  if (!(s > 0.0) || !(s < T)) return S(0.0);
  const MaccSwitching<S> sw = macc_switching(L, T, u);
  const S mirrored = s < T / 2.0 ? s : T - s;
  if (mirrored < sw.t1) return u * mirrored * mirrored / 2.0;  // jerk u from rest
  const S h = mirrored - sw.t1;
  return u * sw.t1 * sw.t1 / 2.0 + u * sw.t1 * h + sw.c0 * h * h / 2.0;
}

// Position at time s after onset (0 before, L after): the integral of macc_speed, written per
// segment — the first u s³/6, the middle one continuing it with jerk c0 — antisymmetric about
// T/2.
// `sw` = macc_switching(L, T, u), computed once for many s.
template <typename S>
S macc_position(const S& L, const S& T, const S& u, const MaccSwitching<S>& sw, const S& s) {
  if (!(s > 0.0)) return S(0.0);
  if (!(s < T)) return L;
  const bool second_half = !(s < T / 2.0);
  const S m = second_half ? T - s : s;
  S x;
  if (m < sw.t1) {
    x = u * m * m * m / 6.0;
  } else {
    const S h = m - sw.t1;
    x = u * sw.t1 * sw.t1 * sw.t1 / 6.0 + u * sw.t1 * sw.t1 / 2.0 * h + u * sw.t1 * h * h / 2.0 + sw.c0 * h * h * h / 6.0;
  }
  return second_half ? L - x : x;
}

template <typename S>
S macc_position(const S& L, const S& T, const S& u, const S& s) {
  return macc_position(L, T, u, macc_switching(L, T, u), s);
}

}  // namespace motionkit::detail
