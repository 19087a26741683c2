#include "mcrsim/scene/environment.hpp"

#include <algorithm>
#include <limits>

#include "mcrsim/anatomy/polygonise.hpp"
#include "mcrsim/contact/mesh_io.hpp"

namespace mcrsim {

TriangleMesh environment_mesh(const Scene& scene, const anatomy::Anatomy* generated) {
  TriangleMesh all;
  for (const EnvironmentMesh& env : scene.environment) {
    if (!env.anatomy.empty()) {
      append_mesh(all,
                  generated && generated->name == env.anatomy ? generated->mesh : anatomy::generate(env.anatomy).mesh);
      continue;
    }
    MeshPlacement placement;
    placement.scale = env.scale;
    placement.position = env.pose.position;
    placement.orientation = env.pose.orientation;
    placement.flip_normals = env.flip_normals;
    append_mesh(all, load_mesh(env.mesh, placement).mesh);
  }
  return all;
}

double mesh_field_voxel(double radius) { return std::clamp(radius, 0.25e-3, 1e-3); }

double mesh_field_voxels(const CollisionMesh& mesh, double voxel, double band) {
  double area = 0.0;
  const TriangleMesh& m = mesh.mesh();
  for (const Eigen::Vector3i& t : m.triangles) {
    const Eigen::Vector3d& a = m.vertices[static_cast<std::size_t>(t[0])];
    area +=
        0.5 *
        (m.vertices[static_cast<std::size_t>(t[1])] - a).cross(m.vertices[static_cast<std::size_t>(t[2])] - a).norm();
  }
  // Both sides of a wall, and a voxel beyond the band on each (anatomy::sample_wall_field).
  return area * 2.0 * (band + 2.0 * voxel) / (voxel * voxel * voxel);
}

std::shared_ptr<const WallField> mesh_wall_field(const CollisionMesh& mesh, double voxel, double band) {
  const Aabb& box = mesh.bounds();
  const auto distance = [&mesh](const Eigen::Vector3d& p, double limit) {
    const ClosestPoint c = mesh.closest_point(p, limit);
    if (!c.found) return std::numeric_limits<double>::infinity();
    if (mesh.on_open_boundary(c.triangle, c.feature, c.feature_index)) return std::numeric_limits<double>::quiet_NaN();
    return -c.signed_distance;
  };
  return anatomy::sample_wall_field(distance, Eigen::AlignedBox3d(box.lower, box.upper), voxel, band);
}

}  // namespace mcrsim
