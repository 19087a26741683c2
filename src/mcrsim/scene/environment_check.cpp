#include "mcrsim/scene/environment_check.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>

#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim {
namespace {

// A body is at most a few metres across; a vessel is wider than the instrument in it.
constexpr double kLargestMesh = 5.0;  // m

std::string metres(double v) {
  std::ostringstream s;
  s.precision(4);
  s << v << " m";
  return s.str();
}

std::string point_text(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s.precision(5);
  s << "[" << p.x() << ", " << p.y() << ", " << p.z() << "] m";
  return s.str();
}

// Moeller-Trumbore: whether the ray p + t d (t > 0) crosses the triangle.
bool crosses(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
             const Eigen::Vector3d& c) {
  const Eigen::Vector3d e1 = b - a, e2 = c - a;
  const Eigen::Vector3d h = d.cross(e2);
  const double det = e1.dot(h);
  if (std::abs(det) < 1e-300) return false;
  const double inv = 1.0 / det;
  const Eigen::Vector3d s = p - a;
  const double u = inv * s.dot(h);
  if (u < 0.0 || u > 1.0) return false;
  const Eigen::Vector3d q = s.cross(e1);
  const double v = inv * d.dot(q);
  if (v < 0.0 || u + v > 1.0) return false;
  return inv * e2.dot(q) > 0.0;
}

// Points of the instrument at t = 0 near the entry: the entry and up to four diameters ahead of it on the
// insertion line, within the inserted length.
std::vector<Eigen::Vector3d> entry_probes(const Pose& entry, double inserted, double radius) {
  const Eigen::Vector3d axis = entry.orientation * Eigen::Vector3d::UnitX();
  std::vector<Eigen::Vector3d> probes{entry.position};
  for (int k = 1; k <= 4; ++k) {
    const double s = 2.0 * radius * k;
    if (s > inserted) break;
    probes.push_back(entry.position + s * axis);
  }
  return probes;
}

// 1. Scale: the size of a body, larger than the instrument.
void check_scale(const Scene& scene, std::size_t index, const TriangleMesh& mesh, double radius) {
  const std::string file = scene.file.string();
  const std::string key = "environment[" + std::to_string(index) + "]";
  const EnvironmentMesh& env = scene.environment[index];
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : mesh.vertices) box.extend(v);
  const double size = box.sizes().maxCoeff();
  if (size > kLargestMesh) {
    throw InputError(file, key + ".scale",
                     "a mesh of a body's size: " + env.mesh.filename().string() + " spans " + metres(size) + " with scale " +
                         std::to_string(env.scale) + " (a file in millimetres needs scale: 0.001)");
  }
  if (size < 4.0 * radius) {
    throw InputError(file, key + ".scale",
                     "a mesh larger than the instrument: " + env.mesh.filename().string() + " spans " + metres(size) +
                         ", less than the instrument's diameter of " + metres(2.0 * radius) + " (is it in metres already?)");
  }
}

// 3. Which side of the walls the instrument starts on, where it is clearly off the wall (a probe within a radius
// of the wall, e.g. the entry in an open inlet, decides nothing).
void check_side(const Scene& scene, std::size_t index, const TriangleMesh& mesh, const Pose& entry, double inserted,
                double radius, EnvironmentMeshReport& report) {
  const std::string file = scene.file.string();
  const std::string key = "environment[" + std::to_string(index) + "]";
  const EnvironmentMesh& env = scene.environment[index];
  const CollisionMesh walls(mesh);
  int free = 0, behind = 0;
  Eigen::Vector3d deepest = entry.position;
  double deepest_distance = 0.0;
  const std::vector<Eigen::Vector3d> probes = entry_probes(entry, inserted, radius);
  for (const Eigen::Vector3d& p : probes) {
    const ClosestPoint c = walls.closest_point(p);
    if (&p == &probes.front()) report.entry_signed_distance = c.signed_distance;
    if (c.signed_distance > radius) ++free;
    if (c.signed_distance < -radius) {
      ++behind;
      if (c.signed_distance < deepest_distance) {
        deepest_distance = c.signed_distance;
        deepest = p;
      }
    }
  }
  if (behind == 0 || behind < free) return;
  if (inside_by_parity(mesh, deepest)) {
    throw InputError(file, key + ".flip_normals",
                     std::string(env.flip_normals ? "false" : "true") + ": the entry " + point_text(deepest) +
                         " lies inside the closed surface of " + env.mesh.filename().string() +
                         ", whose normals point away from it; normals must point into the free space (the lumen)");
  }
  throw InputError(file, "instrument.base",
                   "an entry pose in the free space: the entry " + point_text(deepest) + " lies " + metres(-deepest_distance) +
                       " behind the walls of " + env.mesh.filename().string() +
                       ", outside its closed surface (check the entry pose, " + key + ".pose, or, for an obstacle whose "
                       "free space is outside it, " + key + ".flip_normals)");
}

}  // namespace

bool inside_by_parity(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  // Irrational-looking directions, so that a ray through an edge or a vertex is unlikely.
  const Eigen::Vector3d directions[3] = {Eigen::Vector3d(0.5773, 0.5774, 0.5775).normalized(),
                                         Eigen::Vector3d(-0.7071, 0.0123, 0.7072).normalized(),
                                         Eigen::Vector3d(0.1234, -0.9876, -0.0987).normalized()};
  int inside = 0;
  for (const Eigen::Vector3d& d : directions) {
    int crossings = 0;
    for (const Eigen::Vector3i& t : mesh.triangles) {
      if (crosses(p, d, mesh.vertices[static_cast<std::size_t>(t[0])], mesh.vertices[static_cast<std::size_t>(t[1])],
                  mesh.vertices[static_cast<std::size_t>(t[2])])) {
        ++crossings;
      }
    }
    inside += crossings % 2;
  }
  return inside >= 2;
}

CheckedEnvironment checked_environment_mesh(const Scene& scene, const Pose& entry, double inserted, double radius,
                                            const anatomy::Anatomy* generated) {
  CheckedEnvironment out;
  std::vector<std::pair<std::size_t, TriangleMesh>> files;
  for (std::size_t i = 0; i < scene.environment.size(); ++i) {
    const EnvironmentMesh& env = scene.environment[i];
    EnvironmentMeshReport report;
    if (!env.anatomy.empty()) {
      // Generated anatomies are closed with normals into the lumen by construction (tests/anatomy).
      const TriangleMesh& mesh =
          generated && generated->name == env.anatomy ? generated->mesh : anatomy::generate(env.anatomy).mesh;
      report.source = "anatomy " + env.anatomy;
      report.mesh = check_mesh(mesh);
      append_mesh(out.mesh, mesh);
      out.reports.push_back(report);
      continue;
    }
    MeshPlacement placement;
    placement.scale = env.scale;
    placement.position = env.pose.position;
    placement.orientation = env.pose.orientation;
    placement.flip_normals = env.flip_normals;
    LoadedMesh loaded = load_mesh(env.mesh, placement);
    check_scale(scene, i, loaded.mesh, radius);
    report.source = env.mesh.string();
    report.mesh = loaded.report;
    append_mesh(out.mesh, loaded.mesh);
    out.reports.push_back(report);
    files.emplace_back(i, std::move(loaded.mesh));
  }
  if (files.empty()) return out;
  // 2. Pose: the entry within reach of the environment's bounding box.
  Eigen::AlignedBox3d box;
  for (const Eigen::Vector3d& v : out.mesh.vertices) box.extend(v);
  const double outside = box.exteriorDistance(entry.position);
  if (outside > 0.25 * box.diagonal().norm() + 0.01) {
    std::ostringstream s;
    s << "an entry at the environment: the entry " << point_text(entry.position) << " lies " << metres(outside)
      << " outside the bounding box of the meshes, " << point_text(box.min()) << " to " << point_text(box.max())
      << " (check instrument.base and the meshes' pose and scale)";
    throw InputError(scene.file.string(),
                     files.size() == 1 ? "environment[" + std::to_string(files[0].first) + "].pose" : "instrument.base", s.str());
  }
  // 3. The side of every mesh file's walls the instrument starts on.
  for (const auto& [i, mesh] : files) {
    EnvironmentMeshReport& report = out.reports[i];
    check_side(scene, i, mesh, entry, inserted, radius, report);
  }
  return out;
}

}  // namespace mcrsim
