#pragma once
// A smoothed trajectory: position and its derivatives 1–5 at a set of times, with optional
// standard deviations. What every smoother returns.

#include <Eigen/Core>
#include <array>

namespace motionkit {

// Order k (0–5) → dataset name: position, velocity, acceleration, jerk, snap, crackle.
inline constexpr std::array<const char*, 6> kDerivativeNames = {"position", "velocity", "acceleration",
                                                                "jerk",     "snap",     "crackle"};

struct Kinematics {
  Eigen::VectorXd t;                        // s
  std::array<Eigen::MatrixXd, 6> value;     // order k: N × d, in unit/s^k
  std::array<Eigen::MatrixXd, 6> sd;        // same shapes when bands were asked for, else empty
  bool has_bands() const { return sd[0].size() > 0; }
};

}  // namespace motionkit
