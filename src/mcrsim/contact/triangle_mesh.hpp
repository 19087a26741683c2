#pragma once
// A triangle surface in metres: the common currency of mesh loading, the anatomy generators and contact.
#include <Eigen/Core>
#include <vector>

namespace mcrsim {

struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;   // m
  std::vector<Eigen::Vector3i> triangles;  // vertex indices, counter-clockwise seen from the normal's side
};

}  // namespace mcrsim
