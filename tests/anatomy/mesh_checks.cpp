#include "mesh_checks.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <vector>

namespace mcrsim::test {
namespace {

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Eigen::Vector3d closest_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                    const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + d1 / (d1 - d3) * ab;
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + d2 / (d2 - d6) * ac;
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (d4 - d3) / ((d4 - d3) + (d5 - d6)) * (c - b);
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

const Eigen::Vector3d& corner(const TriangleMesh& m, std::size_t t, int c) {
  return m.vertices[static_cast<std::size_t>(m.triangles[t][c])];
}

}  // namespace

Topology topology(const TriangleMesh& mesh) {
  Topology topo;
  std::map<std::pair<int, int>, int> directed;  // directed edge -> count
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const auto& tri = mesh.triangles[t];
    if (tri[0] == tri[1] || tri[1] == tri[2] || tri[2] == tri[0] ||
        (corner(mesh, t, 1) - corner(mesh, t, 0)).cross(corner(mesh, t, 2) - corner(mesh, t, 0)).norm() == 0.0)
      ++topo.degenerate_triangles;
    for (int c = 0; c < 3; ++c) ++directed[{tri[c], tri[(c + 1) % 3]}];
  }
  std::size_t edges = 0;
  for (const auto& [e, count] : directed) {
    const auto back = directed.find({e.second, e.first});
    const int reverse = back == directed.end() ? 0 : back->second;
    if (e.first > e.second && reverse > 0) continue;  // counted from the other direction
    ++edges;
    const int total = count + reverse;
    if (total == 1)
      ++topo.boundary_edges;
    else if (total > 2)
      ++topo.non_manifold_edges;
    else if (count != 1 || reverse != 1)
      ++topo.misoriented_edges;
  }
  // A manifold vertex: the edges opposite to it in its triangles chain into a single cycle.
  std::vector<std::vector<std::pair<int, int>>> link(mesh.vertices.size());
  for (const auto& tri : mesh.triangles) {
    for (int c = 0; c < 3; ++c) link[static_cast<std::size_t>(tri[c])].push_back({tri[(c + 1) % 3], tri[(c + 2) % 3]});
  }
  std::size_t used_vertices = 0;
  for (const auto& fan : link) {
    if (fan.empty()) continue;
    ++used_vertices;
    std::map<int, int> next;
    for (const auto& [a, b] : fan) next[a] = b;
    if (next.size() != fan.size()) {
      ++topo.non_manifold_vertices;
      continue;
    }
    int v = fan[0].first;
    std::size_t steps = 0;
    do {
      const auto it = next.find(v);
      if (it == next.end()) break;
      v = it->second;
      ++steps;
    } while (v != fan[0].first && steps <= fan.size());
    if (steps != fan.size() || v != fan[0].first) ++topo.non_manifold_vertices;
  }
  topo.euler_characteristic =
      static_cast<long>(used_vertices) - static_cast<long>(edges) + static_cast<long>(mesh.triangles.size());
  return topo;
}

double signed_volume(const TriangleMesh& mesh) {
  double six_v = 0.0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t)
    six_v += corner(mesh, t, 0).dot(corner(mesh, t, 1).cross(corner(mesh, t, 2)));
  return six_v / 6.0;
}

double distance_to_mesh(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d& a = corner(mesh, t, 0);
    // Cheap reject: a triangle farther than `best` from p by more than its own size cannot be closer.
    const double reach = std::max((corner(mesh, t, 1) - a).norm(), (corner(mesh, t, 2) - a).norm());
    if ((p - a).norm() - reach > best) continue;
    best = std::min(best, (p - closest_on_triangle(p, a, corner(mesh, t, 1), corner(mesh, t, 2))).norm());
  }
  return best;
}

double ray_hit(const TriangleMesh& mesh, const Eigen::Vector3d& p, const Eigen::Vector3d& d, Eigen::Vector3d* normal) {
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    // Moeller-Trumbore.
    const Eigen::Vector3d& a = corner(mesh, t, 0);
    const Eigen::Vector3d e1 = corner(mesh, t, 1) - a, e2 = corner(mesh, t, 2) - a;
    const Eigen::Vector3d h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-30) continue;
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    const double dist = e2.dot(q) / det;
    if (dist > 0.0 && dist < best) {
      best = dist;
      if (normal) *normal = e1.cross(e2).normalized();
    }
  }
  return best;
}

bool inside(const TriangleMesh& mesh, const Eigen::Vector3d& p) {
  // An irrational-looking direction keeps the ray off edges and vertices of grid-aligned meshes.
  const Eigen::Vector3d d = Eigen::Vector3d(0.5773, 0.6123, 0.5403).normalized();
  int crossings = 0;
  for (std::size_t t = 0; t < mesh.triangles.size(); ++t) {
    const Eigen::Vector3d& a = corner(mesh, t, 0);
    const Eigen::Vector3d e1 = corner(mesh, t, 1) - a, e2 = corner(mesh, t, 2) - a;
    const Eigen::Vector3d h = d.cross(e2);
    const double det = e1.dot(h);
    if (std::abs(det) < 1e-30) continue;
    const Eigen::Vector3d s = p - a;
    const double u = s.dot(h) / det;
    if (u < 0.0 || u > 1.0) continue;
    const Eigen::Vector3d q = s.cross(e1);
    const double v = d.dot(q) / det;
    if (v < 0.0 || u + v > 1.0) continue;
    if (e2.dot(q) / det > 0.0) ++crossings;
  }
  return crossings % 2 == 1;
}

}  // namespace mcrsim::test
