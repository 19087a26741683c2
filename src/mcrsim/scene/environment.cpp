#include "mcrsim/scene/environment.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <span>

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
  const int triangles = static_cast<int>(mesh.mesh().triangles.size());
  for (int t = 0; t < triangles; ++t) {
    const Eigen::Vector3d& a = mesh.vertex(t, 0);
    area += 0.5 * (mesh.vertex(t, 1) - a).cross(mesh.vertex(t, 2) - a).norm();
  }
  // Both sides of a wall, and a voxel beyond the band on each (anatomy::sample_wall_field).
  return area * 2.0 * (band + 2.0 * voxel) / (voxel * voxel * voxel);
}

std::shared_ptr<const WallField> mesh_wall_field(std::shared_ptr<const CollisionMesh> shared, double voxel,
                                                 double band) {
  const CollisionMesh& mesh = *shared;
  const Aabb& box = mesh.bounds();
  const auto distance = [&mesh](const Eigen::Vector3d& p, double limit, int& triangle) {
    const ClosestPoint c = mesh.closest_point(p, limit);
    if (!c.found) return std::numeric_limits<double>::infinity();
    if (mesh.on_open_boundary(c.triangle, c.feature, c.feature_index)) return std::numeric_limits<double>::quiet_NaN();
    triangle = c.triangle;
    return -c.signed_distance;
  };
  // The nearest of the voxels' nearest triangles, exactly: its closest point, the side from its feature's
  // pseudo-normal (CollisionMesh::closest_point), the gradient of the distance into the wall.
  auto resolve = [shared](const Eigen::Vector3d& p, std::span<const int> triangles, double& value,
                          Eigen::Vector3d& gradient) {
    const CollisionMesh& walls = *shared;
    double best = std::numeric_limits<double>::infinity();
    int nearest = -1;
    TrianglePoint at{};
    for (const int t : triangles) {
      const TrianglePoint q = closest_point_on_triangle(p, walls.vertex(t, 0), walls.vertex(t, 1), walls.vertex(t, 2));
      const double d = (q.point - p).squaredNorm();
      if (d < best) {
        best = d;
        nearest = t;
        at = q;
      }
    }
    if (nearest < 0 || walls.on_open_boundary(nearest, at.feature, at.feature_index)) return false;
    const Eigen::Vector3d normal = walls.pseudo_normal(nearest, at.feature, at.feature_index);  // into free space
    const Eigen::Vector3d away = p - at.point;
    const double d = std::sqrt(best);
    const bool free = away.dot(normal) >= 0.0;
    value = free ? -d : d;
    // Along the closest point's direction, into the wall; on the wall itself, against the pseudo-normal.
    const Eigen::Vector3d into_wall = free ? Eigen::Vector3d(-away) : away;
    gradient = d > 1e-12 ? Eigen::Vector3d(into_wall / d) : Eigen::Vector3d(-normal);
    return true;
  };
  return anatomy::sample_wall_field(distance, resolve, Eigen::AlignedBox3d(box.lower, box.upper), voxel, band);
}

}  // namespace mcrsim
