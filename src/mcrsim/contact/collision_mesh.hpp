#pragma once
// Proximity queries against a static triangle surface whose normals point into the free space the
// instrument moves in: closest points with the side known, and rod-capsule contact candidates.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <array>
#include <limits>
#include <span>
#include <vector>

#include "mcrsim/contact/aabb_tree.hpp"
#include "mcrsim/contact/triangle_mesh.hpp"

namespace mcrsim {

// Where on a triangle a closest point lies. Edge k joins corners k and k+1 (mod 3); vertex k is corner k.
enum class MeshFeature { face, edge, vertex };

struct ClosestPoint {
  bool found = false;
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  // on the mesh, m
  // Angle-weighted pseudo-normal of the feature (Baerentzen & Aanaes 2005): its sign against
  // (query - point) tells the side correctly also at edges and vertices. Unit length.
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();
  double distance = std::numeric_limits<double>::infinity();         // unsigned, m
  double signed_distance = std::numeric_limits<double>::infinity();  // > 0 in free space, m
  int triangle = -1;
  MeshFeature feature = MeshFeature::face;
  int feature_index = 0;  // local edge or corner index within `triangle`
};

// One piece of the rod's centre line between two points, as a capsule of the rod's outer radius.
struct RodSegment {
  Eigen::Vector3d start;
  Eigen::Vector3d end;
  double radius = 0.0;  // m
};

struct ProximityOptions {
  // Candidates are reported while the gap (rod surface to wall) is at most this, m.
  double alarm_distance = 0.0;
  // The axis is probed at points no farther apart than this, independent of the mechanical nodes, m.
  // A convex wall feature of curvature radius R between two probes is seen with a gap error of at
  // most spacing^2 / (8 R); planar walls are exact.
  double max_sample_spacing = 1e-3;
  // How far behind a wall (axis distance) a probe still counts as penetrating that wall rather than
  // lying on the far side of a thin wall, m. Negative: use the segment's radius.
  double max_penetration = -1.0;
};

// How far from a probe of the axis of a segment of `radius` walls are reported: up to `front` on the free side (the
// radius plus the alarm distance), up to `behind` a wall (ProximityOptions::max_penetration).
struct ProbeReach {
  double front = 0.0;
  double behind = 0.0;
  double reach() const { return std::max(front, behind); }
};
ProbeReach probe_reach(double radius, const ProximityOptions& options);

// Where segment i of `segments` is probed: at parameters k / pieces for k = 0 .. last, no farther apart than
// ProximityOptions::max_sample_spacing; a node shared with the next segment (its start) is left to that segment.
struct SegmentProbes {
  int pieces = 1;
  int last = 1;
  double at(int k) const { return static_cast<double>(k) / static_cast<double>(pieces); }
};
SegmentProbes segment_probes(std::span<const RodSegment> segments, std::size_t i, const ProximityOptions& options);

struct ContactCandidate {
  int segment = -1;                                      // index into the segment list
  double parameter = 0.0;                                // along the segment, 0 at start, 1 at end
  Eigen::Vector3d axis_point = Eigen::Vector3d::Zero();  // on the rod's centre line, m
  Eigen::Vector3d wall_point = Eigen::Vector3d::Zero();  // closest point on the mesh, m
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();      // unit, from the wall into free space
  double gap = 0.0;  // rod surface to wall along `normal`, m; negative when penetrating
  int triangle = -1;
  MeshFeature feature = MeshFeature::face;
};

// Closest point on one triangle, with the feature it lies on (Ericson, Real-Time Collision Detection 5.1.5).
struct TrianglePoint {
  Eigen::Vector3d point;
  MeshFeature feature;
  int feature_index;
};
TrianglePoint closest_point_on_triangle(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                        const Eigen::Vector3d& c);

// The contact frame as rows [normal; t1; t2], right-handed. t1 is `axis` (the rod's direction)
// projected onto the tangent plane, so that sliding along the rod is t1; when the axis is (nearly)
// along the normal any perpendicular is used.
Eigen::Matrix3d contact_frame(const Eigen::Vector3d& normal, const Eigen::Vector3d& axis);

class CollisionMesh {
 public:
  // The mesh should be merged and free of degenerate triangles (load_mesh/place_mesh do that).
  explicit CollisionMesh(TriangleMesh mesh);

  const TriangleMesh& mesh() const { return mesh_; }
  const AabbTree& tree() const { return tree_; }
  const Aabb& bounds() const { return bounds_; }
  const Eigen::Vector3d& face_normal(int triangle) const { return face_normals_[static_cast<std::size_t>(triangle)]; }
  const Eigen::Vector3d& vertex(int triangle, int corner) const {
    return corners_[static_cast<std::size_t>(triangle)][static_cast<std::size_t>(corner)];
  }
  // Pseudo-normal of a triangle's feature (face normal, edge or vertex pseudo-normal).
  Eigen::Vector3d pseudo_normal(int triangle, MeshFeature feature, int feature_index) const;
  // Whether a triangle's feature lies on an open end of the surface (an edge of one triangle only, or a vertex of
  // such an edge): a point whose closest point is there lies beyond the end, not in front of a wall or behind it.
  bool on_open_boundary(int triangle, MeshFeature feature, int feature_index) const;

  // Nearest point of the mesh to p; found == false when nothing lies within max_distance.
  ClosestPoint closest_point(const Eigen::Vector3d& p,
                             double max_distance = std::numeric_limits<double>::infinity()) const;

  // Every local minimum of the distance from each probe point on the segments to the surface whose
  // gap is within the alarm distance (walls on several sides of a probe are all reported). `out`
  // is cleared first; results are ordered by segment, then parameter.
  void proximity(std::span<const RodSegment> segments, const ProximityOptions& options,
                 std::vector<ContactCandidate>& out) const;
  std::vector<ContactCandidate> proximity(std::span<const RodSegment> segments, const ProximityOptions& options) const;

 private:
  // A triangle within a probe's reach, and its closest point to the probe.
  struct Reached {
    int triangle;
    double distance;
    TrianglePoint point;
  };
  void probe(const Eigen::Vector3d& p, int segment, double parameter, double radius, const ProximityOptions& options,
             std::span<const int> nearby, std::vector<Reached>& reached, std::vector<ContactCandidate>& out) const;
  double squared_distance_to_triangle(const Eigen::Vector3d& p, int triangle) const;
  bool open_edge(int edge) const;

  TriangleMesh mesh_;
  AabbTree tree_;
  Aabb bounds_;
  std::vector<Aabb> triangle_boxes_;
  std::vector<std::array<Eigen::Vector3d, 3>> corners_;  // each triangle's corners, together (the probes read them)
  std::vector<Eigen::Vector3d> face_normals_;
  std::vector<Eigen::Vector3d> plane_normals_;   // the same, zero for a triangle without area (it has no plane)
  std::vector<Eigen::Vector3d> vertex_normals_;  // angle-weighted
  std::vector<Eigen::Vector3d> edge_normals_;    // sum of the adjacent face normals, normalised
  std::vector<Eigen::Vector3i> triangle_edges_;  // global edge index of each triangle's local edge k
  std::vector<int> edge_triangle_offsets_, edge_triangles_;      // CSR: triangles on each edge
  std::vector<int> vertex_triangle_offsets_, vertex_triangles_;  // CSR: triangles on each vertex
  std::vector<char> open_vertices_;                              // 1 for a vertex of an open edge
};

}  // namespace mcrsim
