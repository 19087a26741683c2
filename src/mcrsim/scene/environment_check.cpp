#include "mcrsim/scene/environment_check.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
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

// Points of the instrument at t = 0 from the entry on: the entry, up to four diameters ahead of it, and the
// inserted straight line (up to 5 cm) in quarters. All of them start in the free space.
std::vector<Eigen::Vector3d> entry_probes(const Pose& entry, double inserted, double radius) {
  const Eigen::Vector3d axis = entry.orientation * Eigen::Vector3d::UnitX();
  std::vector<Eigen::Vector3d> probes{entry.position};
  for (int k = 1; k <= 4; ++k) {
    const double s = 2.0 * radius * k;
    if (s <= inserted) probes.push_back(entry.position + s * axis);
  }
  const double line = std::min(inserted, 0.05);
  if (line > 8.0 * radius) {
    for (int k = 1; k <= 4; ++k) probes.push_back(entry.position + 0.25 * k * line * axis);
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
                     "a mesh of a body's size: " + env.mesh.filename().string() + " spans " + metres(size) +
                         " with scale " + std::to_string(env.scale) + " (a file in millimetres needs scale: 0.001)");
  }
  if (size < 4.0 * radius) {
    throw InputError(file, key + ".scale",
                     "a mesh larger than the instrument: " + env.mesh.filename().string() + " spans " + metres(size) +
                         ", less than the instrument's diameter of " + metres(2.0 * radius) +
                         " (is it in metres already?)");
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
  double deepest_distance = 0.0, enclosed = 0.0;
  const std::vector<Eigen::Vector3d> probes = entry_probes(entry, inserted, radius);
  for (std::size_t k = 0; k < probes.size(); ++k) {
    const ClosestPoint c = walls.closest_point(probes[k]);
    if (k == 0) report.entry_signed_distance = c.signed_distance;
    if (c.signed_distance > radius) ++free;
    if (c.signed_distance < -radius) {
      ++behind;
      if (c.signed_distance < deepest_distance) {
        deepest_distance = c.signed_distance;
        deepest = probes[k];
      }
      // |winding number| near 1: enclosed by the surface; near 0: outside it. An open end (an entry in a vessel's
      // inlet) lowers it near the entry, so the largest along the inserted line decides.
      enclosed = std::max(enclosed, std::abs(winding_number(mesh, probes[k])));
    }
  }
  if (behind == 0 || behind < free) return;
  if (enclosed > 0.5) {
    throw InputError(file, key + ".flip_normals",
                     std::string(env.flip_normals ? "false" : "true") + ": the instrument's start at " +
                         point_text(deepest) + " lies inside the surface of " + env.mesh.filename().string() +
                         ", whose normals point away from it; normals must point into the free space (the lumen)");
  }
  throw InputError(file, "instrument.base",
                   "an entry pose in the free space: the entry " + point_text(deepest) + " lies " +
                       metres(-deepest_distance) + " behind the walls of " + env.mesh.filename().string() +
                       ", outside its surface (check the entry pose and " + key + ".pose; or " + key +
                       ".flip_normals, for an obstacle whose free space is outside it or an entry in an open inlet)");
}

}  // namespace

double winding_number(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  // The solid angle of each triangle seen from p (Van Oosterom and Strackee 1983), summed over 4 pi.
  double sum = 0.0;
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[static_cast<std::size_t>(t[0])] - p;
    const Eigen::Vector3d b = mesh.vertices[static_cast<std::size_t>(t[1])] - p;
    const Eigen::Vector3d c = mesh.vertices[static_cast<std::size_t>(t[2])] - p;
    const double la = a.norm(), lb = b.norm(), lc = c.norm();
    const double numerator = a.dot(b.cross(c));
    const double denominator = la * lb * lc + a.dot(b) * lc + b.dot(c) * la + c.dot(a) * lb;
    sum += 2.0 * std::atan2(numerator, denominator);
  }
  return sum / (4.0 * std::numbers::pi);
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
                     files.size() == 1 ? "environment[" + std::to_string(files[0].first) + "].pose" : "instrument.base",
                     s.str());
  }
  // 3. The side of every mesh file's walls the instrument starts on.
  for (const auto& [i, mesh] : files) {
    EnvironmentMeshReport& report = out.reports[i];
    check_side(scene, i, mesh, entry, inserted, radius, report);
  }
  return out;
}

}  // namespace mcrsim
