#pragma once
// Names of the derivative orders, as used for datasets in results files.

#include <array>

namespace motionkit {

// Order k (0–5) → dataset name: position, velocity, acceleration, jerk, snap, crackle.
inline constexpr std::array<const char*, 6> kDerivativeNames = {"position", "velocity", "acceleration",
                                                                "jerk",     "snap",     "crackle"};

}  // namespace motionkit
