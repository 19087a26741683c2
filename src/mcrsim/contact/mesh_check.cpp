#include "mcrsim/contact/mesh_check.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <sstream>
#include <unordered_map>
#include <utility>
#include <vector>

namespace mcrsim {
namespace {

struct CellKey {
  std::int64_t x, y, z;
  bool operator==(const CellKey&) const = default;
};
struct CellHash {
  std::size_t operator()(const CellKey& k) const {
    auto h = static_cast<std::uint64_t>(k.x) * 0x9E3779B97F4A7C15ULL;
    h ^= static_cast<std::uint64_t>(k.y) * 0xC2B2AE3D27D4EB4FULL + (h << 6) + (h >> 2);
    h ^= static_cast<std::uint64_t>(k.z) * 0x165667B19E3779F9ULL + (h << 6) + (h >> 2);
    return static_cast<std::size_t>(h);
  }
};

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b)));
  const auto hi = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::max(a, b)));
  return (lo << 32) | hi;
}

}  // namespace

std::string MeshReport::summary() const {
  std::ostringstream s;
  s << vertices << " vertices, " << triangles << " triangles, " << duplicate_vertices << " duplicate vertices merged "
    << "(" << near_duplicate_vertices << " not bit-identical) of " << vertex_records << " records, "
    << degenerate_triangles << " degenerate triangles, " << boundary_edges << " boundary edges in " << boundary_loops
    << " open loops, " << non_manifold_edges << " non-manifold edges, " << inconsistent_edges
    << " inconsistently oriented edges";
  return s.str();
}

MergeCounts merge_duplicate_vertices(TriangleMesh& mesh, double merge_distance) {
  const std::size_t n = mesh.vertices.size();
  std::vector<int> remap(n, -1);
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(n);
  const double cell = merge_distance > 0.0 ? merge_distance : 1.0;
  std::unordered_map<CellKey, std::vector<int>, CellHash> grid;
  grid.reserve(n);
  auto key_of = [&](const Eigen::Vector3d& p) {
    return CellKey{static_cast<std::int64_t>(std::floor(p.x() / cell)),
                   static_cast<std::int64_t>(std::floor(p.y() / cell)),
                   static_cast<std::int64_t>(std::floor(p.z() / cell))};
  };
  // Only referenced vertices survive, in order of first reference, so output is deterministic.
  std::vector<bool> referenced(n, false);
  for (const auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) referenced[static_cast<std::size_t>(t[c])] = true;
  MergeCounts counts;
  for (std::size_t i = 0; i < n; ++i) {
    if (!referenced[i]) continue;
    const Eigen::Vector3d& p = mesh.vertices[i];
    const CellKey k = key_of(p);
    int found = -1;
    for (std::int64_t dx = -1; dx <= 1 && found < 0; ++dx)
      for (std::int64_t dy = -1; dy <= 1 && found < 0; ++dy)
        for (std::int64_t dz = -1; dz <= 1 && found < 0; ++dz) {
          auto it = grid.find(CellKey{k.x + dx, k.y + dy, k.z + dz});
          if (it == grid.end()) continue;
          for (int j : it->second)
            if ((kept[static_cast<std::size_t>(j)] - p).norm() <= merge_distance) {
              found = j;
              break;
            }
        }
    if (found >= 0) {
      remap[i] = found;
      ++counts.merged;
      if (kept[static_cast<std::size_t>(found)] != p) ++counts.near;
    } else {
      remap[i] = static_cast<int>(kept.size());
      grid[k].push_back(remap[i]);
      kept.push_back(p);
    }
  }
  for (auto& t : mesh.triangles)
    for (int c = 0; c < 3; ++c) t[c] = remap[static_cast<std::size_t>(t[c])];
  mesh.vertices = std::move(kept);
  return counts;
}

bool is_degenerate(const TriangleMesh& mesh, std::size_t triangle, double min_area) {
  const Eigen::Vector3i& t = mesh.triangles[triangle];
  if (t[0] == t[1] || t[1] == t[2] || t[0] == t[2]) return true;
  const Eigen::Vector3d& a = mesh.vertices[static_cast<std::size_t>(t[0])];
  const Eigen::Vector3d& b = mesh.vertices[static_cast<std::size_t>(t[1])];
  const Eigen::Vector3d& c = mesh.vertices[static_cast<std::size_t>(t[2])];
  const double twice_area = (b - a).cross(c - a).norm();
  const double longest = std::max({(b - a).squaredNorm(), (c - b).squaredNorm(), (a - c).squaredNorm()});
  // A sliver whose height is a rounding error of its longest edge has no usable normal.
  return twice_area <= 1e-12 * longest || 0.5 * twice_area <= min_area;
}

std::size_t remove_degenerate_triangles(TriangleMesh& mesh, double min_area) {
  std::vector<Eigen::Vector3i> kept;
  kept.reserve(mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i)
    if (!is_degenerate(mesh, i, min_area)) kept.push_back(mesh.triangles[i]);
  const std::size_t removed = mesh.triangles.size() - kept.size();
  mesh.triangles = std::move(kept);
  return removed;
}

MeshReport check_mesh(const TriangleMesh& mesh, double min_area) {
  MeshReport r;
  r.vertices = mesh.vertices.size();
  r.triangles = mesh.triangles.size();
  struct EdgeUse {
    int count = 0;
    int forward = 0;  // uses as (min -> max)
    int a = 0, b = 0;
  };
  std::unordered_map<std::uint64_t, EdgeUse> edges;
  edges.reserve(3 * mesh.triangles.size());
  for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
    if (is_degenerate(mesh, i, min_area)) {
      ++r.degenerate_triangles;
      continue;
    }
    const Eigen::Vector3i& t = mesh.triangles[i];
    for (int c = 0; c < 3; ++c) {
      const int a = t[c], b = t[(c + 1) % 3];
      EdgeUse& e = edges[edge_key(a, b)];
      ++e.count;
      if (a < b) ++e.forward;
      e.a = std::min(a, b);
      e.b = std::max(a, b);
    }
  }
  std::unordered_map<int, std::vector<int>> boundary_adjacency;
  for (const auto& [key, e] : edges) {
    if (e.count == 1) {
      ++r.boundary_edges;
      boundary_adjacency[e.a].push_back(e.b);
      boundary_adjacency[e.b].push_back(e.a);
    } else if (e.count > 2) {
      ++r.non_manifold_edges;
    } else if (e.forward != 1) {
      ++r.inconsistent_edges;
    }
  }
  // Boundary loops are the connected components of the boundary-edge graph.
  std::unordered_map<int, bool> visited;
  for (const auto& [start, unused] : boundary_adjacency) {
    if (visited[start]) continue;
    ++r.boundary_loops;
    std::vector<int> stack{start};
    visited[start] = true;
    while (!stack.empty()) {
      const int v = stack.back();
      stack.pop_back();
      for (int w : boundary_adjacency[v])
        if (!visited[w]) {
          visited[w] = true;
          stack.push_back(w);
        }
    }
  }
  return r;
}

}  // namespace mcrsim
