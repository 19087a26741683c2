#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "contact/mesh_fixtures.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/contact/swept_check.hpp"

namespace mcrsim {
namespace {

// A thin wall: the square x = 0, |y|, |z| <= half, normals +x.
TriangleMesh thin_wall(double half) {
  TriangleMesh m;
  m.vertices = {{0, -half, -half}, {0, half, -half}, {0, half, half}, {0, -half, half}};
  m.triangles = {{0, 1, 2}, {0, 2, 3}};
  return m;
}

TEST(SweptCheck, FastPointThroughAThinWallIsCaughtAtTheRightFraction) {
  const CollisionMesh mesh(thin_wall(0.01));
  // 2 m in one step through a wall of zero thickness: any end-of-step check would miss it.
  const std::vector<Eigen::Vector3d> before{{-0.5, 0.001, 0.002}}, after{{1.5, 0.001, 0.002}};
  const WallCrossing hit = first_wall_crossing(mesh, before, after);
  ASSERT_TRUE(hit.crossed);
  EXPECT_NEAR(hit.fraction, 0.25, 1e-15);
  EXPECT_TRUE(hit.point.isApprox(Eigen::Vector3d(0, 0.001, 0.002), 1e-14));
  EXPECT_TRUE(hit.wall_normal.isApprox(Eigen::Vector3d::UnitX(), 1e-15));
  // Alongside the wall, never crossing.
  const std::vector<Eigen::Vector3d> parallel{{-0.001, -0.5, 0.0}}, parallel_after{{-0.001, 0.5, 0.0}};
  EXPECT_FALSE(first_wall_crossing(mesh, parallel, parallel_after).crossed);
}

TEST(SweptCheck, SegmentSweepingThroughAWallBetweenItsNodesIsCaught) {
  const CollisionMesh mesh(thin_wall(0.01));
  // Both nodes pass outside the wall (|y| = 0.5 > 0.01), the segment between them cuts through it.
  const std::vector<Eigen::Vector3d> before{{-0.2, -0.5, 0.0}, {-0.2, 0.5, 0.0}};
  const std::vector<Eigen::Vector3d> after{{0.6, -0.5, 0.0}, {0.6, 0.5, 0.0}};
  const WallCrossing hit = first_wall_crossing(mesh, before, after);
  ASSERT_TRUE(hit.crossed);
  EXPECT_NEAR(hit.fraction, 0.25, 1e-14);
  EXPECT_EQ(hit.segment, 0);
  EXPECT_NEAR(std::abs(hit.point.y()), 0.01, 1e-14);  // touches the wall's edge first
  EXPECT_NEAR(hit.point.x(), 0.0, 1e-14);
  // The same sweep above the wall misses it.
  std::vector<Eigen::Vector3d> high_before = before, high_after = after;
  for (auto* chain : {&high_before, &high_after})
    for (auto& p : *chain) p.z() = 0.0101;
  EXPECT_FALSE(first_wall_crossing(mesh, high_before, high_after).crossed);
}

TEST(SweptCheck, SegmentAlreadyThroughReportsFractionZero) {
  const CollisionMesh mesh(thin_wall(0.01));
  const std::vector<Eigen::Vector3d> chain{{-0.001, 0, 0}, {0.001, 0, 0}};
  const WallCrossing hit = first_wall_crossing(mesh, chain, chain);
  ASSERT_TRUE(hit.crossed);
  EXPECT_EQ(hit.fraction, 0.0);
  EXPECT_NEAR(hit.parameter, 0.5, 1e-14);
}

TEST(SweptCheck, TipDrivenIntoATubeWallIsCaughtAndStaysCaughtAtAnyStepSize) {
  const CollisionMesh mesh(test::make_tube(0.002, 0.05, 16, 10));
  const std::vector<Eigen::Vector3d> before{{0, 0, 0.010}, {0, 0, 0.015}, {0, 0, 0.020}};
  for (double speed : {0.01, 0.1, 1.0, 10.0}) {  // lateral tip displacement per step, m
    std::vector<Eigen::Vector3d> after = before;
    after[2].x() += speed;
    const WallCrossing hit = first_wall_crossing(mesh, before, after);
    ASSERT_TRUE(hit.crossed) << speed;
    // The tip's path along +x meets the wall at the tube's vertex line x = R; the segment behind
    // it crosses later.
    EXPECT_NEAR(hit.fraction, 0.002 / speed, 1e-12) << speed;
    EXPECT_EQ(hit.segment, 1);
    EXPECT_EQ(hit.parameter, 1.0);
  }
}

// Against the aorta: the exact check agrees with a dense substepped reference on random motions.
TEST(SweptCheck, SharedAortaAgreesWithDenseSubstepping) {
  const auto file = test::shared_mesh("J2-Naviworks.stl");
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared mesh not found: " << file;
  MeshPlacement placement;
  placement.scale = 1e-3;
  placement.flip_normals = true;
  const CollisionMesh mesh(load_mesh(file, placement).mesh);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0), z(0.05, 0.3);
  const int substeps = 400;
  int crossings = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d start(-0.01 + 0.02 * u(rng), 0.005 * u(rng), z(rng));
    std::vector<Eigen::Vector3d> before, after;
    const Eigen::Vector3d step(0.01 * u(rng), 0.01 * u(rng), 0.01 * u(rng));
    for (int k = 0; k < 4; ++k) {
      before.push_back(start + Eigen::Vector3d(0.003 * u(rng), 0.003 * u(rng), 0.004 * k));
      after.push_back(before.back() + step + Eigen::Vector3d(0.003 * u(rng), 0.003 * u(rng), 0.003 * u(rng)));
    }
    const WallCrossing hit = first_wall_crossing(mesh, before, after);
    // Reference: first substep at whose end a segment intersects a triangle. Only triangles whose
    // box meets the swept box can be hit (a plain loop, independent of the tree under test).
    Aabb swept;
    for (std::size_t i = 0; i < before.size(); ++i) {
      swept.grow(before[i]);
      swept.grow(after[i]);
    }
    std::vector<int> reachable;
    for (std::size_t t = 0; t < mesh.mesh().triangles.size(); ++t) {
      Aabb box;
      for (int k = 0; k < 3; ++k) box.grow(mesh.vertex(static_cast<int>(t), k));
      if (box.overlaps(swept)) reachable.push_back(static_cast<int>(t));
    }
    int first = -1;
    for (int s = 0; s <= substeps && first < 0; ++s) {
      const double f = static_cast<double>(s) / substeps;
      for (std::size_t i = 0; i + 1 < before.size() && first < 0; ++i) {
        const Eigen::Vector3d a = before[i] + f * (after[i] - before[i]),
                              b = before[i + 1] + f * (after[i + 1] - before[i + 1]);
        for (const int t : reachable)
          if (segment_triangle_intersection(a, b, mesh.vertex(t, 0), mesh.vertex(t, 1), mesh.vertex(t, 2)) >= 0.0) {
            first = s;
            break;
          }
      }
    }
    if (first < 0) {
      // Substepping can miss a brief graze that the exact check sees, never the reverse.
      if (hit.crossed) {
        EXPECT_GT(hit.fraction, 0.0);
      }
      continue;
    }
    ++crossings;
    ASSERT_TRUE(hit.crossed) << "trial " << trial;
    EXPECT_LE(hit.fraction, static_cast<double>(first) / substeps + 1e-12);
    EXPECT_GE(hit.fraction, static_cast<double>(first - 1) / substeps - 1e-12);
  }
  EXPECT_GT(crossings, 5);
}

}  // namespace
}  // namespace mcrsim
