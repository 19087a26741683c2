#pragma once
// How a contact sees the rod: the map from the two nodes of its segment to the velocity of the
// rod's surface point at the contact, in the contact frame. Its transpose turns contact impulses
// into node wrenches, and H A^-1 H^T with the rod's Newton matrix A is the Delassus matrix.
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mcrsim/contact/collision_mesh.hpp"

namespace mcrsim {

struct ContactJacobian {
  int node_a = 0;  // segment i joins nodes i and i + 1
  int node_b = 1;
  // Rows [normal, t1, t2]; columns [velocity (world, 3), angular velocity (body frame of the node, 3)].
  Eigen::Matrix<double, 3, 6> block_a = Eigen::Matrix<double, 3, 6>::Zero();
  Eigen::Matrix<double, 3, 6> block_b = Eigen::Matrix<double, 3, 6>::Zero();
};

// The contact point on the rod is axis_point - radius * normal (the rod's surface facing the wall);
// its velocity interpolates the nodes' velocities linearly along the segment and adds the
// interpolated rotation's motion of the lever arm, so that rigid motions are represented exactly.
// `frame` is contact_frame(normal, axis) or any frame whose first row is the normal.
ContactJacobian contact_jacobian(const ContactCandidate& contact, const Eigen::Matrix3d& frame, double radius,
                                 const Eigen::Quaterniond& orientation_a, const Eigen::Quaterniond& orientation_b);

}  // namespace mcrsim
