// The polygoniser against shapes with closed-form volume and surface: a straight tube, a ball, a torus
// (genus one), and the fillet of a smooth union.
#include <gtest/gtest.h>

#include <algorithm>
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

// The sampled wall field of a straight tube against its signed distance |p - axis| - r: value and gradient over
// the band on both sides of the wall, nothing reported beyond it, and the mesh that of polygonise().
TEST(Polygonise, TheWallFieldOfATubeIsItsSignedDistance) {
  const double r = 0.005, length = 0.04, h = 0.5e-3, band = 2e-3;
  const Centerline axis("axis", {{Eigen::Vector3d(0, 0, 0), r}, {Eigen::Vector3d(0, 0, length), r}}, 1e-3);
  const PolygonisedWall wall = polygonise_wall(*tube(axis), {h, band});
  ASSERT_NE(wall.field, nullptr);
  EXPECT_DOUBLE_EQ(wall.field->band(), band);
  const TriangleMesh mesh = polygonise(*tube(axis), {h});
  EXPECT_EQ(wall.mesh.triangles.size(), mesh.triangles.size());
  EXPECT_EQ(wall.mesh.vertices, mesh.vertices);
  double worst_value = 0.0, worst_angle = 0.0;
  int sampled = 0;
  for (int i = 0; i < 2000; ++i) {
    const double angle = 0.0137 * i, z = 0.01 + 0.02 * (i % 97) / 97.0;
    const double distance = -band + 2.0 * band * (i % 101) / 100.0;  // signed, > 0 in the wall
    const Eigen::Vector3d radial(std::cos(angle), std::sin(angle), 0.0);
    const Eigen::Vector3d p = (r + distance) * radial + Eigen::Vector3d(0, 0, z);
    double value = 0.0;
    Eigen::Vector3d gradient;
    ASSERT_TRUE(wall.field->sample(p, value, gradient)) << "within the band at " << distance << " m";
    ++sampled;
    worst_value = std::max(worst_value, std::abs(value - distance));
    worst_angle = std::max(worst_angle, std::acos(std::clamp(gradient.normalized().dot(radial), -1.0, 1.0)));
  }
  EXPECT_EQ(sampled, 2000);
  // Trilinear interpolation of a distance whose level sets curve with 1 / (r + distance), in the two directions
  // across the axis: at most 2 h^2 / (8 (r - band)) = 21 um, measured 10.2 um (the mesh's wall: within 50 um, a
  // tenth of a voxel); the gradient of the interpolant is piecewise linear across a voxel: 0.083 rad measured.
  EXPECT_LT(worst_value, 1.2e-5);
  EXPECT_LT(worst_angle, 0.09);
  double value = 0.0;
  Eigen::Vector3d gradient;
  EXPECT_FALSE(wall.field->sample(Eigen::Vector3d(0, 0, length / 2), value, gradient));  // on the axis, 5 mm away
  EXPECT_FALSE(wall.field->sample(Eigen::Vector3d(r + band + 3 * h, 0, length / 2), value, gradient));
}

}  // namespace
}  // namespace mcrsim::anatomy
