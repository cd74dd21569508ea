#include "core/shapes.hpp"

#include <cmath>

#include "motionkit/core/error.hpp"

namespace motionkit::detail {

namespace {

std::string count(Eigen::Index n, const char* one, const char* many) {
  return std::to_string(n) + " " + (n == 1 ? one : many);
}

std::string str(std::string_view s) { return std::string(s); }

}  // namespace

void check_rows(std::string_view where, std::string_view t_name, Eigen::Index times, std::string_view name,
                Eigen::Index rows) {
  if (rows != times) {
    throw InputError(str(where) + ": " + str(t_name) + " has " + count(times, "time", "times") + " but " + str(name) +
                     " has " + count(rows, "row", "rows") + "; one row per time");
  }
}

void check_coordinates(std::string_view where, std::string_view name, Eigen::Index cols, Eigen::Index lo,
                       Eigen::Index hi) {
  if (cols < lo || cols > hi) {
    throw InputError(str(where) + ": " + str(name) + " has " + count(cols, "column", "columns") + "; " +
                     std::to_string(lo) + (lo == hi ? "" : " to " + std::to_string(hi)) +
                     (hi == 1 ? " coordinate is" : " coordinates are") + " supported");
  }
}

void check_at_least(std::string_view where, std::string_view name, Eigen::Index size, Eigen::Index min) {
  if (size < min) {
    throw InputError(str(where) + ": " + str(name) + " has " + count(size, "entry", "entries") + "; at least " +
                     std::to_string(min) + " needed");
  }
}

void check_size(std::string_view where, std::string_view name, Eigen::Index size, Eigen::Index expected,
                std::string_view of) {
  if (size != expected) {
    throw InputError(str(where) + ": " + str(name) + " has " + std::to_string(size) + " " + str(of) + "; " +
                     std::to_string(expected) + " expected");
  }
}

void check_times(std::string_view where, std::string_view name, const Eigen::VectorXd& t) {
  for (Eigen::Index i = 0; i < t.size(); ++i) {
    if (!std::isfinite(t(i)) || (i > 0 && !(t(i) > t(i - 1)))) {
      throw InputError(str(where) + ": " + str(name) + "[" + std::to_string(i) + "] = " + format_number(t(i)) +
                       ": times must be finite and strictly increasing");
    }
  }
}

void check_kinematics(std::string_view where, std::string_view name, const Kinematics& k, int last_order,
                      Eigen::Index max_d) {
  const Eigen::Index n = k.t.size(), d = k.value[0].cols();
  const auto field = [&](const char* member, int order) {
    return str(name) + "." + member + "[" + std::to_string(order) + "]";
  };
  check_coordinates(where, field("value", 0), d, 1, max_d);
  for (int order = 0; order <= last_order; ++order) {
    const Eigen::MatrixXd& v = k.value[static_cast<size_t>(order)];
    if (v.rows() != n) check_rows(where, str(name) + ".t", n, field("value", order), v.rows());
    if (v.cols() != d) {
      throw InputError(str(where) + ": " + field("value", order) + " has " + count(v.cols(), "column", "columns") +
                       " but " + field("value", 0) + " has " + std::to_string(d) +
                       "; every order has the same coordinates");
    }
  }
  if (!k.has_bands()) return;
  for (int order = 0; order <= last_order; ++order) {
    const Eigen::MatrixXd& sd = k.sd[static_cast<size_t>(order)];
    if (sd.rows() != n || sd.cols() != d) {
      throw InputError(str(where) + ": " + field("sd", order) + " is " + std::to_string(sd.rows()) + " × " +
                       std::to_string(sd.cols()) + " but the values are " + std::to_string(n) + " × " +
                       std::to_string(d) + "; bands have the values' shape");
    }
  }
}

void check_trial_shape(std::string_view where, std::string_view name, const Trial& trial) {
  const std::string t = str(name) + ".t";
  check_rows(where, t, trial.t.size(), str(name) + ".positions", trial.positions.rows());
  check_coordinates(where, str(name) + ".positions", trial.positions.cols(), 1, 3);
  if (!trial.invalid.empty()) {
    check_size(where, str(name) + ".invalid", static_cast<Eigen::Index>(trial.invalid.size()), trial.t.size(),
               "entries (one per sample, or none)");
  }
  check_times(where, t, trial.t);
}

void check_generator_reset(std::string_view where, Eigen::Index dims, const Eigen::VectorXd& start,
                           const Eigen::VectorXd& target, double duration, double step) {
  check_size(where, "start", start.size(), dims, "coordinates (as the model)");
  check_size(where, "target", target.size(), dims, "coordinates (as the model)");
  if (!(duration > 0) || !std::isfinite(duration)) {
    throw InputError(str(where) + ": duration = " + format_number(duration) + " s: must be finite and > 0");
  }
  if (!(step > 0) || !std::isfinite(step)) {
    throw InputError(str(where) + ": step = " + format_number(step) + " s: must be finite and > 0");
  }
}

void check_generator_command(std::string_view where, Eigen::Index dims, const Eigen::VectorXd& position,
                             const Eigen::VectorXd& velocity, const Eigen::VectorXd& target) {
  check_size(where, "position", position.size(), dims, "coordinates (as the model)");
  check_size(where, "velocity", velocity.size(), dims, "coordinates (as the model)");
  check_size(where, "target", target.size(), dims, "coordinates (as the model)");
}

}  // namespace motionkit::detail
