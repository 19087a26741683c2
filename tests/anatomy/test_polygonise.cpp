// The polygoniser against shapes with closed-form volume and surface: a straight tube, a ball, a torus
// (genus one), and the fillet of a smooth union.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/anatomy/polygonise.hpp"
#include "mesh_checks.hpp"

namespace mcrsim::anatomy {
namespace {

void expect_closed_manifold(const TriangleMesh& mesh, long euler) {
  const test::Topology topo = test::topology(mesh);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_EQ(topo.misoriented_edges, 0u);
  EXPECT_EQ(topo.non_manifold_vertices, 0u);
  EXPECT_EQ(topo.degenerate_triangles, 0u);
  EXPECT_EQ(topo.euler_characteristic, euler);
}

TEST(Polygonise, StraightTubeEnclosesPiR2LWithNormalsIntoTheLumen) {
  const double r = 0.005, length = 0.04, h = 0.5e-3;
  const Centerline axis(
      "axis", {{Eigen::Vector3d(0.0012, -0.0007, 0), r}, {Eigen::Vector3d(0.0012, -0.0007, length), r}}, 1e-3);
  const TriangleMesh mesh = polygonise(*tube(axis), {h});
  expect_closed_manifold(mesh, 2);
  // Inward normals make the divergence-theorem volume negative.
  const double expected = std::numbers::pi * r * r * length;
  EXPECT_NEAR(-test::signed_volume(mesh), expected, 0.02 * expected);
  // Away from the end caps, every vertex lies on the cylinder within a small fraction of a voxel, and
  // every triangle faces the axis.
  double worst = 0;
  for (const auto& v : mesh.vertices) {
    if (v.z() < 2 * h || v.z() > length - 2 * h) continue;
    worst = std::max(worst, std::abs(std::hypot(v.x() - 0.0012, v.y() + 0.0007) - r));
  }
  EXPECT_LT(worst, 0.1 * h);
  for (const auto& t : mesh.triangles) {
    const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
    const Eigen::Vector3d centroid = (a + b + c) / 3.0;
    if (centroid.z() < 2 * h || centroid.z() > length - 2 * h) continue;
    const Eigen::Vector3d radial(centroid.x() - 0.0012, centroid.y() + 0.0007, 0.0);
    EXPECT_LT((b - a).cross(c - a).dot(radial), 0.0);
  }
  // From a point on the axis the wall is seen from its normal side (the ray meets the front face).
  Eigen::Vector3d normal;
  const Eigen::Vector3d from(0.0012, -0.0007, length / 2), dir = Eigen::Vector3d(1, 2, 0.3).normalized();
  EXPECT_NEAR(test::ray_hit(mesh, from, dir, &normal), r / Eigen::Vector2d(dir.x(), dir.y()).norm(), 0.05 * h / 0.9);
  EXPECT_LT(normal.dot(dir), 0.0);
}

TEST(Polygonise, BallVolumeAndSphericity) {
  const double radius = 0.0125, h = 0.5e-3;
  const Eigen::Vector3d centre(0.003, 0.001, -0.002);
  const TriangleMesh mesh = polygonise(*sphere(centre, radius), {h});
  expect_closed_manifold(mesh, 2);
  const double expected = 4.0 / 3.0 * std::numbers::pi * std::pow(radius, 3);
  EXPECT_NEAR(-test::signed_volume(mesh), expected, 0.01 * expected);
  for (const auto& v : mesh.vertices) EXPECT_NEAR((v - centre).norm(), radius, 0.05 * h);
}

TEST(Polygonise, TorusHasGenusOne) {
  // A closed ring tube: the centerline of a circle of 20 mm, tube radius 4 mm.
  std::vector<ControlPoint> ring;
  for (int i = 0; i <= 16; ++i) {
    const double a = 2 * std::numbers::pi * i / 16.0 + 0.1;
    ring.push_back({Eigen::Vector3d(0.02 * std::cos(a), 0.02 * std::sin(a), 0), 0.004});
  }
  const Centerline c("ring", ring, 5e-4);
  const TriangleMesh mesh = polygonise(*tube(c, TubeEnd::round, TubeEnd::round), {0.5e-3});
  expect_closed_manifold(mesh, 0);
  const double expected = 2 * std::numbers::pi * 0.02 * std::numbers::pi * 0.004 * 0.004;  // Pappus
  EXPECT_NEAR(-test::signed_volume(mesh), expected, 0.02 * expected);
}

TEST(Implicit, SmoothMinIsMinAwayFromTheSeamAndBelowNearIt) {
  EXPECT_DOUBLE_EQ(smooth_min(1.0, 3.0, 1.0), 1.0);
  EXPECT_DOUBLE_EQ(smooth_min(0.5, 0.5, 1.0), 0.25);  // min - k/4 on the seam
  EXPECT_DOUBLE_EQ(smooth_min(0.2, 0.7, 0.0), 0.2);
}

TEST(Polygonise, RejectsBadOptions) {
  const auto ball = sphere(Eigen::Vector3d::Zero(), 0.01);
  EXPECT_THROW(polygonise(*ball, {0.0}), std::invalid_argument);
  EXPECT_THROW(polygonise(*ball, {-1e-3}), std::invalid_argument);
}

}  // namespace
}  // namespace mcrsim::anatomy
