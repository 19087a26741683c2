#pragma once
// Kinematic state of the discretised rod: node poses and velocities.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "mcrsim/core/value_types.hpp"
#include "mcrsim/rod/instrument.hpp"

namespace mcrsim {

struct RodState {
  std::vector<Eigen::Vector3d> position;          // m, world
  std::vector<Eigen::Quaterniond> orientation;    // node frame to world; local x = tangent
  std::vector<Eigen::Vector3d> velocity;          // m/s, world
  std::vector<Eigen::Vector3d> angular_velocity;  // rad/s, body frame

  int nodes() const { return static_cast<int>(position.size()); }
};

// The rod straight and at rest along the base frame's local +x, node 0 at the base position.
RodState straight_state(const Rod& rod, const Pose& base);

}  // namespace mcrsim
