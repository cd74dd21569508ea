#pragma once
// Position units. Lengths (m, cm, mm) convert between each other; pixels (px) and device
// units carry no physical length and convert to nothing but themselves.

#include <optional>
#include <string>

namespace motionkit {

// Metres per one `unit`, or nullopt when `unit` is not a length (px, device units).
std::optional<double> metres_per_unit(const std::string& unit);

// Factor that converts values in `from` to values in `to`. Throws OptionError naming both
// units when either is not a known length and the two differ.
double unit_conversion_factor(const std::string& from, const std::string& to);

// Seconds per one time unit: "s" → 1, "ms" → 0.001. Throws OptionError otherwise.
double seconds_per_time_unit(const std::string& unit);

}  // namespace motionkit
