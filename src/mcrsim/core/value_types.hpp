#pragma once
// Small value types shared by every subsystem: a frame's pose and the 6-vectors and 6x6 blocks of a rod node
// (translation on top, rotation below). Plain data, no behaviour.
#include <Eigen/Core>
#include <Eigen/Geometry>

namespace mcrsim {

// Pose of a frame: position (m) and unit quaternion [qx, qy, qz, qw].
struct Pose {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

}  // namespace mcrsim
