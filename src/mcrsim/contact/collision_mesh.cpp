#include "mcrsim/contact/collision_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <numbers>
#include <unordered_map>

#include "mcrsim/core/kernel.hpp"

namespace mcrsim {
namespace {

std::uint64_t edge_key(int a, int b) {
  const auto lo = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::min(a, b)));
  const auto hi = static_cast<std::uint64_t>(static_cast<std::uint32_t>(std::max(a, b)));
  return (lo << 32) | hi;
}

Eigen::Vector3d normalized_or(const Eigen::Vector3d& v, const Eigen::Vector3d& fallback) {
  const double n = v.norm();
  return n > 0.0 ? Eigen::Vector3d(v / n) : fallback;
}

// Compressed adjacency lists from (key, value) pairs with keys in [0, key_count).
void build_csr(int key_count, const std::vector<std::pair<int, int>>& pairs, std::vector<int>& offsets,
               std::vector<int>& values) {
  offsets.assign(static_cast<std::size_t>(key_count) + 1, 0);
  for (const auto& [k, v] : pairs) ++offsets[static_cast<std::size_t>(k) + 1];
  for (std::size_t i = 1; i < offsets.size(); ++i) offsets[i] += offsets[i - 1];
  values.assign(pairs.size(), 0);
  std::vector<int> cursor(offsets.begin(), offsets.end() - 1);
  for (const auto& [k, v] : pairs) values[static_cast<std::size_t>(cursor[static_cast<std::size_t>(k)]++)] = v;
}

}  // namespace

TrianglePoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, MeshFeature::vertex, 0};
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, MeshFeature::vertex, 1};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + (d1 / (d1 - d3)) * ab, MeshFeature::edge, 0};
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, MeshFeature::vertex, 2};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + (d2 / (d2 - d6)) * ac, MeshFeature::edge, 2};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return {b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b), MeshFeature::edge, 1};
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), MeshFeature::face, 0};
}

Eigen::Matrix3d contact_frame(const Eigen::Vector3d& normal, const Eigen::Vector3d& axis) {
  const Eigen::Vector3d n = normal.normalized();
  Eigen::Vector3d t1 = axis - axis.dot(n) * n;
  if (t1.norm() <= 1e-6 * axis.norm() || !(t1.norm() > 0.0)) {
    // Any perpendicular: cross with the coordinate axis least aligned with n.
    int least = 0;
    n.cwiseAbs().minCoeff(&least);
    t1 = n.cross(Eigen::Vector3d::Unit(least));
  }
  t1.normalize();
  Eigen::Matrix3d frame;
  frame.row(0) = n;
  frame.row(1) = t1;
  frame.row(2) = n.cross(t1);
  return frame;
}

CollisionMesh::CollisionMesh(TriangleMesh mesh) : mesh_(std::move(mesh)) {
  const std::size_t nt = mesh_.triangles.size(), nv = mesh_.vertices.size();
  face_normals_.resize(nt);
  plane_normals_.resize(nt);
  corners_.resize(nt);
  vertex_normals_.assign(nv, Eigen::Vector3d::Zero());
  triangle_edges_.resize(nt);
  std::vector<Aabb> boxes(nt);
  std::unordered_map<std::uint64_t, int> edge_index;
  edge_index.reserve(3 * nt);
  std::vector<std::pair<int, int>> edge_pairs, vertex_pairs;
  for (std::size_t t = 0; t < nt; ++t) {
    const Eigen::Vector3i& tri = mesh_.triangles[t];
    Eigen::Vector3d corner[3];
    for (int k = 0; k < 3; ++k) {
      corner[k] = mesh_.vertices[static_cast<std::size_t>(tri[k])];
      boxes[t].grow(corner[k]);
      bounds_.grow(corner[k]);
    }
    corners_[t] = {corner[0], corner[1], corner[2]};
    const Eigen::Vector3d area_normal = (corner[1] - corner[0]).cross(corner[2] - corner[0]);
    face_normals_[t] = normalized_or(area_normal, Eigen::Vector3d::UnitZ());
    plane_normals_[t] = normalized_or(area_normal, Eigen::Vector3d::Zero());
    for (int k = 0; k < 3; ++k) {
      const Eigen::Vector3d e1 = corner[(k + 1) % 3] - corner[k], e2 = corner[(k + 2) % 3] - corner[k];
      const double angle = std::atan2(e1.cross(e2).norm(), e1.dot(e2));
      vertex_normals_[static_cast<std::size_t>(tri[k])] += angle * face_normals_[t];
      vertex_pairs.emplace_back(tri[k], static_cast<int>(t));
      const auto [it, inserted] =
          edge_index.try_emplace(edge_key(tri[k], tri[(k + 1) % 3]), static_cast<int>(edge_index.size()));
      triangle_edges_[t][k] = it->second;
      edge_pairs.emplace_back(it->second, static_cast<int>(t));
    }
  }
  for (auto& n : vertex_normals_) n = normalized_or(n, Eigen::Vector3d::UnitZ());
  const int ne = static_cast<int>(edge_index.size());
  build_csr(ne, edge_pairs, edge_triangle_offsets_, edge_triangles_);
  build_csr(static_cast<int>(nv), vertex_pairs, vertex_triangle_offsets_, vertex_triangles_);
  edge_normals_.assign(static_cast<std::size_t>(ne), Eigen::Vector3d::Zero());
  for (const auto& [e, t] : edge_pairs)
    edge_normals_[static_cast<std::size_t>(e)] += face_normals_[static_cast<std::size_t>(t)];
  for (auto& n : edge_normals_) n = normalized_or(n, Eigen::Vector3d::UnitZ());
  open_vertices_.assign(nv, 0);
  for (std::size_t t = 0; t < nt; ++t) {
    for (int k = 0; k < 3; ++k) {
      if (!open_edge(triangle_edges_[t][k])) continue;
      open_vertices_[static_cast<std::size_t>(mesh_.triangles[t][k])] = 1;
      open_vertices_[static_cast<std::size_t>(mesh_.triangles[t][(k + 1) % 3])] = 1;
    }
  }
  tree_ = AabbTree(boxes);
  triangle_boxes_ = std::move(boxes);
}

Eigen::Vector3d CollisionMesh::pseudo_normal(int triangle, MeshFeature feature, int feature_index) const {
  const auto t = static_cast<std::size_t>(triangle);
  switch (feature) {
    case MeshFeature::face:
      return face_normals_[t];
    case MeshFeature::edge:
      return edge_normals_[static_cast<std::size_t>(triangle_edges_[t][feature_index])];
    case MeshFeature::vertex:
      return vertex_normals_[static_cast<std::size_t>(mesh_.triangles[t][feature_index])];
  }
  return face_normals_[t];
}

bool CollisionMesh::open_edge(int edge) const {
  const auto e = static_cast<std::size_t>(edge);
  return edge_triangle_offsets_[e + 1] - edge_triangle_offsets_[e] == 1;
}

bool CollisionMesh::on_open_boundary(int triangle, MeshFeature feature, int feature_index) const {
  const auto t = static_cast<std::size_t>(triangle);
  switch (feature) {
    case MeshFeature::face:
      return false;
    case MeshFeature::edge:
      return open_edge(triangle_edges_[t][feature_index]);
    case MeshFeature::vertex:
      return open_vertices_[static_cast<std::size_t>(mesh_.triangles[t][feature_index])] != 0;
  }
  return false;
}

double CollisionMesh::squared_distance_to_triangle(const Eigen::Vector3d& p, int triangle) const {
  return (closest_point_on_triangle(p, vertex(triangle, 0), vertex(triangle, 1), vertex(triangle, 2)).point - p)
      .squaredNorm();
}

ClosestPoint CollisionMesh::closest_point(const Eigen::Vector3d& p, double max_distance) const {
  ClosestPoint result;
  double best_squared =
      std::isfinite(max_distance) ? max_distance * max_distance : std::numeric_limits<double>::infinity();
  const int best = tree_.nearest(p, best_squared, [&](int t) { return squared_distance_to_triangle(p, t); });
  if (best < 0) return result;
  const TrianglePoint tp = closest_point_on_triangle(p, vertex(best, 0), vertex(best, 1), vertex(best, 2));
  result.found = true;
  result.point = tp.point;
  result.triangle = best;
  result.feature = tp.feature;
  result.feature_index = tp.feature_index;
  result.normal = pseudo_normal(best, tp.feature, tp.feature_index);
  result.distance = std::sqrt(best_squared);
  result.signed_distance = (p - tp.point).dot(result.normal) >= 0.0 ? result.distance : -result.distance;
  return result;
}

ProbeReach probe_reach(double radius, const ProximityOptions& options) {
  return {radius + options.alarm_distance, options.max_penetration < 0.0 ? radius : options.max_penetration};
}

SegmentProbes segment_probes(std::span<const RodSegment> segments, std::size_t i, const ProximityOptions& options) {
  const double spacing =
      options.max_sample_spacing > 0.0 ? options.max_sample_spacing : std::numeric_limits<double>::infinity();
  const RodSegment& s = segments[i];
  SegmentProbes probes;
  // The slack keeps a length that is a whole number of spacings from gaining a piece to rounding.
  probes.pieces = std::max(1, static_cast<int>(std::ceil((s.end - s.start).norm() / spacing * (1.0 - 1e-12))));
  const bool joined = i + 1 < segments.size() && segments[i + 1].start == s.end;
  probes.last = joined ? probes.pieces - 1 : probes.pieces;
  return probes;
}

MCRSIM_KERNEL void CollisionMesh::probe(const Eigen::Vector3d& p, int segment, double parameter, double radius,
                                        const ProximityOptions& options, std::span<const int> nearby,
                                        std::vector<Reached>& reached, std::vector<ContactCandidate>& out) const {
  const auto [front, behind] = probe_reach(radius, options);
  const double reach = std::max(front, behind);
  const std::size_t first_of_probe = out.size();
  // 1. The closest point of every triangle within reach.
  reached.clear();
  for (const int t : nearby) {
    if (triangle_boxes_[static_cast<std::size_t>(t)].squared_distance(p) > reach * reach) continue;
    const double plane = plane_normals_[static_cast<std::size_t>(t)].dot(p - vertex(t, 0));
    if (plane * plane > reach * reach) continue;  // the triangle's plane is farther: so is the triangle
    const TrianglePoint tp = closest_point_on_triangle(p, vertex(t, 0), vertex(t, 1), vertex(t, 2));
    const double d = (p - tp.point).norm();
    if (d <= reach) reached.push_back({t, d, tp});
  }
  // 2. The local minima of the distance among them.
  for (const Reached& r : reached) {
    const int t = r.triangle;
    const double d = r.distance;
    const TrianglePoint& tp = r.point;
    // A point on an edge or vertex is a local minimum of the distance over the surface only if no
    // triangle around that feature comes closer; each feature is then reported once, from the
    // lowest-numbered triangle around it. A triangle around it that is not within reach is farther.
    const double tolerance = 1e-12 + 1e-9 * d;
    if (tp.feature != MeshFeature::face) {
      const bool is_edge = tp.feature == MeshFeature::edge;
      const int id = is_edge ? triangle_edges_[static_cast<std::size_t>(t)][tp.feature_index]
                             : mesh_.triangles[static_cast<std::size_t>(t)][tp.feature_index];
      const std::vector<int>& offsets = is_edge ? edge_triangle_offsets_ : vertex_triangle_offsets_;
      const std::vector<int>& around = is_edge ? edge_triangles_ : vertex_triangles_;
      const int begin = offsets[static_cast<std::size_t>(id)], end = offsets[static_cast<std::size_t>(id) + 1];
      if (around[static_cast<std::size_t>(begin)] != t) continue;  // the lists are sorted by triangle
      bool closer_around = false;
      for (int i = begin + 1; i < end && !closer_around; ++i) {
        const int u = around[static_cast<std::size_t>(i)];
        for (const Reached& other : reached) {
          if (other.triangle == u) {
            closer_around = other.distance < d - tolerance;
            break;
          }
        }
      }
      if (closer_around) continue;
    }
    const Eigen::Vector3d pseudo = pseudo_normal(t, tp.feature, tp.feature_index);
    const Eigen::Vector3d offset = p - tp.point;
    const bool free_side = offset.dot(pseudo) >= 0.0;
    if (free_side ? d > front : d > behind) continue;
    ContactCandidate c;
    c.segment = segment;
    c.parameter = parameter;
    c.axis_point = p;
    c.wall_point = tp.point;
    // The direction to the axis is the exact distance gradient; the pseudo-normal only decides
    // its sign, and stands in when the axis touches the wall.
    c.normal = d > 1e-12 ? Eigen::Vector3d((free_side ? 1.0 : -1.0) * offset / d) : pseudo;
    c.gap = (free_side ? d : -d) - radius;
    c.triangle = t;
    c.feature = tp.feature;
    out.push_back(c);
  }
  // Traversal order depends on the tree; sort the probe's candidates for deterministic output.
  std::sort(out.begin() + static_cast<std::ptrdiff_t>(first_of_probe), out.end(),
            [](const ContactCandidate& a, const ContactCandidate& b) { return a.triangle < b.triangle; });
}

MCRSIM_KERNEL void CollisionMesh::proximity(std::span<const RodSegment> segments, const ProximityOptions& options,
                                            std::vector<ContactCandidate>& out) const {
  out.clear();
  // One tree query per run of a few probes gathers the triangles they can reach: a query per segment would,
  // for a long element lying across a vessel, gather a box of wall far larger than the probes' reach.
  constexpr int kProbesPerQuery = 8;
  thread_local std::vector<int> nearby;  // scratch, kept for the next call
  thread_local std::vector<Reached> reached;
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const RodSegment& s = segments[i];
    const double reach = probe_reach(s.radius, options).reach();
    const SegmentProbes probes = segment_probes(segments, i, options);
    const int last = probes.last;
    const auto at = [&](int k) { return probes.at(k); };
    for (int first = 0; first <= last; first += kProbesPerQuery) {
      const int end = std::min(last, first + kProbesPerQuery - 1);
      Aabb box;
      box.grow(s.start + at(first) * (s.end - s.start));
      box.grow(s.start + at(end) * (s.end - s.start));
      nearby.clear();
      tree_.for_each_overlapping(box.inflated(reach), [&](int t) { nearby.push_back(t); });
      if (nearby.empty()) continue;
      for (int k = first; k <= end; ++k) {
        probe(s.start + at(k) * (s.end - s.start), static_cast<int>(i), at(k), s.radius, options, nearby, reached, out);
      }
    }
  }
}

std::vector<ContactCandidate> CollisionMesh::proximity(std::span<const RodSegment> segments,
                                                       const ProximityOptions& options) const {
  std::vector<ContactCandidate> out;
  proximity(segments, options, out);
  return out;
}

}  // namespace mcrsim
