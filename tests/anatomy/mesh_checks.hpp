#pragma once
// Independent checks of triangle meshes for the anatomy tests: topology by edge counting, geometry by
// brute force (closest points, ray parity), so that nothing here shares code with the generator.
#include <Eigen/Core>
#include <cstddef>

#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim::test {

struct Topology {
  std::size_t boundary_edges = 0;         // used by one triangle
  std::size_t non_manifold_edges = 0;     // used by three or more
  std::size_t misoriented_edges = 0;      // the two triangles traverse it in the same direction
  std::size_t non_manifold_vertices = 0;  // triangles around the vertex do not form one fan
  std::size_t degenerate_triangles = 0;   // repeated corner or zero area
  long euler_characteristic = 0;          // V - E + F
};

Topology topology(const TriangleMesh& mesh);

// Volume enclosed, by the divergence theorem: negative when normals point inward.
double signed_volume(const TriangleMesh& mesh);

// Closest distance from p to the surface.
double distance_to_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& p);

// Ray parity: true when p is enclosed by the (closed) surface.
bool inside(const TriangleMesh& mesh, const Eigen::Vector3d& p);

// Distance along the ray p + t d (d unit) to the first triangle hit; infinity if none. Also gives the
// triangle's geometric normal (counter-clockwise rule) at the hit.
double ray_hit(const TriangleMesh& mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& d,
               Eigen::Vector3d* normal = nullptr);

}  // namespace mcrsim::test
