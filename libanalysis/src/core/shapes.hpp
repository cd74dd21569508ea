#pragma once
// Internal: the shape checks of the public functions. Each throws InputError with a message
// "<where>: <what is wrong>; <the rule>", naming the argument as the header declares it.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "motionkit/core/kinematics.hpp"
#include "motionkit/core/trial.hpp"

namespace motionkit::detail {

// `rows` (the rows of argument `name`) must equal `times`, the length of argument `t_name`.
void check_rows(std::string_view where, std::string_view t_name, Eigen::Index times, std::string_view name,
                Eigen::Index rows);
// Argument `name` has `cols` coordinates; lo ≤ cols ≤ hi.
void check_coordinates(std::string_view where, std::string_view name, Eigen::Index cols, Eigen::Index lo,
                       Eigen::Index hi);
// Argument `name` (a vector or a container) has at least `min` entries.
void check_at_least(std::string_view where, std::string_view name, Eigen::Index size, Eigen::Index min);
// Argument `name` has exactly `expected` entries (`of` says of what: "coordinates", "entries").
void check_size(std::string_view where, std::string_view name, Eigen::Index size, Eigen::Index expected,
                std::string_view of);
// t strictly increasing and finite.
void check_times(std::string_view where, std::string_view name, const Eigen::VectorXd& t);
// A Kinematics argument `name`: t of N times, value[k] N × d for k ≤ last_order, d in [1, max_d],
// sd empty or of the same shapes.
void check_kinematics(std::string_view where, std::string_view name, const Kinematics& k, int last_order,
                      Eigen::Index max_d = 3);

// The shapes of a Trial argument `name` (not its names or values, which Trial::validate checks):
// t of N strictly increasing times, positions N × d with d in [1, 3], invalid empty or N.
void check_trial_shape(std::string_view where, std::string_view name, const Trial& trial);

// A MovementGenerator's reset (generators/generator.hpp): start and target of `dims`
// coordinates, duration and step finite and > 0.
void check_generator_reset(std::string_view where, Eigen::Index dims, const Eigen::VectorXd& start,
                           const Eigen::VectorXd& target, double duration, double step);
// Its command: position, velocity and target of `dims` coordinates.
void check_generator_command(std::string_view where, Eigen::Index dims, const Eigen::VectorXd& position,
                             const Eigen::VectorXd& velocity, const Eigen::VectorXd& target);

}  // namespace motionkit::detail
