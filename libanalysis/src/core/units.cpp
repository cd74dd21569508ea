#include "motionkit/core/units.hpp"

#include "motionkit/core/error.hpp"

namespace motionkit {

std::optional<double> metres_per_unit(const std::string& unit) {
  if (unit == "m") return 1.0;
  if (unit == "cm") return 0.01;
  if (unit == "mm") return 0.001;
  return std::nullopt;
}

double unit_conversion_factor(const std::string& from, const std::string& to) {
  if (from == to) return 1.0;
  auto f = metres_per_unit(from);
  auto t = metres_per_unit(to);
  if (!f || !t) {
    throw OptionError("cannot convert positions from '" + from + "' to '" + to +
                      "': only the lengths m, cm and mm convert");
  }
  return *f / *t;
}

double seconds_per_time_unit(const std::string& unit) {
  if (unit == "s") return 1.0;
  if (unit == "ms") return 1e-3;
  throw OptionError("time-unit = '" + unit + "': must be s or ms");
}

}  // namespace motionkit
