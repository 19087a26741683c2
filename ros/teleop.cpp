#include "teleop.hpp"

#include <algorithm>
#include <cmath>
#include <fmt/format.h>

namespace mcrsim::ros_bridge {

std::string check_field_command(const Eigen::Vector3d& b) {
  if (!b.allFinite()) return fmt::format("a finite field in tesla, got [{}, {}, {}]", b.x(), b.y(), b.z());
  if (b.norm() > max_field_command) {
    return fmt::format("a field in tesla below {} T (SI units: 0.02 for 20 mT), got |b| = {} T", max_field_command,
                       b.norm());
  }
  return {};
}

std::string check_insertion_speed(double v) {
  if (!std::isfinite(v)) return fmt::format("a finite insertion speed in m/s, got {}", v);
  if (std::abs(v) > max_insertion_speed) {
    return fmt::format("an insertion speed in m/s below {} in magnitude (SI units: 0.01 for 1 cm/s), got {}",
                       max_insertion_speed, v);
  }
  return {};
}

std::string check_joy_mapping(const JoyMapping& m) {
  const std::pair<const char*, int> axes[] = {{"joy/field_axis_up", m.field_axis_up},
                                              {"joy/field_axis_left", m.field_axis_left},
                                              {"joy/insert_axis", m.insert_axis},
                                              {"joy/retract_axis", m.retract_axis}};
  for (const auto& [name, axis] : axes) {
    if (axis < 0 || axis > 63) return fmt::format("{}: expected an axis number 0 .. 63, got {}", name, axis);
  }
  const auto unit = [](const Eigen::Vector3d& d) { return d.allFinite() && std::abs(d.norm() - 1.0) < 1e-6; };
  if (!unit(m.up_direction)) return "joy/up_direction: expected a unit vector [x, y, z]";
  if (!unit(m.left_direction)) return "joy/left_direction: expected a unit vector [x, y, z]";
  if (std::abs(m.up_direction.dot(m.left_direction)) > 1e-6) {
    return "joy/left_direction: expected a direction orthogonal to joy/up_direction";
  }
  if (!(m.field_magnitude >= 0.0 && m.field_magnitude <= max_field_command)) {
    return fmt::format("joy/field_magnitude: expected a field in tesla, 0 .. {}, got {}", max_field_command,
                       m.field_magnitude);
  }
  if (!(m.max_speed >= 0.0 && m.max_speed <= max_insertion_speed)) {
    return fmt::format("joy/max_speed: expected a speed in m/s, 0 .. {}, got {}", max_insertion_speed, m.max_speed);
  }
  if (!(m.deadzone >= 0.0 && m.deadzone < 1.0)) {
    return fmt::format("joy/deadzone: expected a stick deflection in [0, 1), got {}", m.deadzone);
  }
  return {};
}

JoyTeleop::JoyTeleop(const JoyMapping& mapping, const Eigen::Vector3d& initial_field)
    : mapping_(mapping), field_(initial_field) {}

double JoyTeleop::travel(float value, bool& moved) const {
  if (value != 0.0f) moved = true;
  if (!moved) return 0.0;
  return std::clamp((1.0 - static_cast<double>(value)) / 2.0, 0.0, 1.0);
}

std::string JoyTeleop::update(const std::vector<float>& axes) {
  const int needed =
      std::max({mapping_.field_axis_up, mapping_.field_axis_left, mapping_.insert_axis, mapping_.retract_axis}) + 1;
  if (static_cast<int>(axes.size()) < needed) {
    return fmt::format("a Joy message with at least {} axes for the configured mapping, got {}", needed, axes.size());
  }
  for (std::size_t i = 0; i < axes.size(); ++i) {
    if (!std::isfinite(axes[i]) || std::abs(axes[i]) > 1.0f) {
      return fmt::format("Joy axes in [-1, 1], got {} on axis {}", axes[i], i);
    }
  }
  const auto at = [&](int axis) { return static_cast<double>(axes[static_cast<std::size_t>(axis)]); };
  const double up = at(mapping_.field_axis_up), left = at(mapping_.field_axis_left);
  if (std::hypot(up, left) >= mapping_.deadzone && std::hypot(up, left) > 0.0) {
    const Eigen::Vector3d direction = up * mapping_.up_direction + left * mapping_.left_direction;
    field_ = mapping_.field_magnitude * direction.normalized();
  }
  const double insert = travel(axes[static_cast<std::size_t>(mapping_.insert_axis)], insert_moved_);
  const double retract = travel(axes[static_cast<std::size_t>(mapping_.retract_axis)], retract_moved_);
  speed_ = mapping_.max_speed * (insert - retract);
  return {};
}

}  // namespace mcrsim::ros_bridge
