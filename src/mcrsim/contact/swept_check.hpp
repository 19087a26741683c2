#pragma once
// Continuous (swept) check that the rod's centre line does not pass through a wall during a step.
#include <Eigen/Core>
#include <span>

#include "mcrsim/contact/collision_mesh.hpp"

namespace mcrsim {

struct WallCrossing {
  bool crossed = false;
  // Earliest fraction of the step in [0, 1] at which the centre line touches a triangle, with the
  // nodes moving on straight lines from their old to their new positions. 0: already through.
  double fraction = 1.0;
  int segment = -1;                                 // node chain segment i (nodes i, i+1) that touches the wall
  double parameter = 0.0;                           // along that segment, 0 at node i
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // where, at that fraction, m
  int triangle = -1;
  Eigen::Vector3d wall_normal = Eigen::Vector3d::Zero();  // face normal of the triangle (into free space)
};

// Exact for linear node motion: node paths against triangles (vertex-face) and moving segments
// against triangle edges (edge-edge, a quadratic in time because the mesh is static), plus the
// segments at the step's start. With one node, only its path is checked.
WallCrossing first_wall_crossing(const CollisionMesh& mesh, std::span<const Eigen::Vector3d> old_nodes,
                                 std::span<const Eigen::Vector3d> new_nodes);

// Segment-triangle intersection: the parameter along p->q of the first intersection, or a negative
// value when there is none. Touching the boundary of the triangle counts.
double segment_triangle_intersection(const Eigen::Vector3d& p, const Eigen::Vector3d& q, const Eigen::Vector3d& a,
                                     const Eigen::Vector3d& b, const Eigen::Vector3d& c);

}  // namespace mcrsim
