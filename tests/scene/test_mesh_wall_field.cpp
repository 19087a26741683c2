// A loaded mesh's walls as a sampled signed distance (contact.walls: distance_field on a mesh file): exact in front
// of and behind its flat faces, and no wall beyond its open ends.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <numbers>

#include "contact/mesh_fixtures.hpp"
#include "mcrsim/scene/environment.hpp"

namespace mcrsim {
namespace {

// An open octagonal prism (circumradius 8 mm, 40 mm long, normals into the lumen) sampled on 0.5 mm voxels within
// 1.5 mm of its walls. In front of each face's middle and behind it the field is the face's distance and its gradient
// the face's outward normal, to round-off: a sample is resolved on the nearest of its voxels' nearest triangles.
// Beyond either end, where the nearest point is a rim, it sees no wall.
TEST(MeshWallField, AnOpenPrismsFieldIsItsFacesDistanceAndEndsAtItsRims) {
  const int sides = 8;
  const double radius = 8e-3, length = 40e-3, voxel = 0.5e-3, band = 1.5e-3;
  const auto mesh = std::make_shared<const CollisionMesh>(test::make_tube(radius, length, sides, 4));
  const auto field = mesh_wall_field(mesh, voxel, band);
  ASSERT_NE(field, nullptr);
  EXPECT_DOUBLE_EQ(field->band(), band);
  const double apothem = radius * std::cos(std::numbers::pi / sides);
  double worst_value = 0.0, worst_angle = 0.0;
  int sampled = 0;
  for (int i = 0; i < sides; ++i) {
    const double a = 2.0 * std::numbers::pi * (i + 0.5) / sides;  // the face's middle
    const Eigen::Vector3d out(std::cos(a), std::sin(a), 0.0);     // its outward normal (into the wall)
    const Eigen::Vector3d along(-std::sin(a), std::cos(a), 0.0);
    for (double lateral : {-1.2e-3, 0.0, 0.7e-3}) {
      for (double depth : {-1.4e-3, -0.9e-3, -0.2e-3, 0.3e-3, 1.0e-3}) {  // < 0 in the lumen
        for (double z : {5e-3, 20.3e-3, 34.1e-3}) {
          const Eigen::Vector3d p = (apothem + depth) * out + lateral * along + Eigen::Vector3d(0, 0, z);
          double value = 0.0;
          Eigen::Vector3d gradient;
          ASSERT_TRUE(field->sample(p, value, gradient)) << "depth " << depth << " z " << z;
          ++sampled;
          worst_value = std::max(worst_value, std::abs(value - depth));
          worst_angle = std::max(worst_angle, std::acos(std::min(1.0, gradient.normalized().dot(out))));
          EXPECT_NEAR(gradient.norm(), 1.0, 1e-5);
        }
      }
    }
    // Beyond the ends, in line with the wall and on either side of it: the rims are no wall.
    for (double depth : {-0.8e-3, 0.0, 0.6e-3}) {
      for (double z : {-1.2e-3, length + 1.2e-3}) {
        double value = 0.0;
        Eigen::Vector3d gradient;
        EXPECT_FALSE(field->sample((apothem + depth) * out + Eigen::Vector3d(0, 0, z), value, gradient))
            << "depth " << depth << " z " << z << ": value " << value;
      }
    }
  }
  std::printf("open prism: %d samples, value within %.2e m of the faces' distance, gradient within %.2e rad\n", sampled,
              worst_value, worst_angle);
  // Measured: 2e-18 m, 1.5e-8 rad (the arc cosine's resolution near 1).
  EXPECT_LT(worst_value, 1e-15);
  EXPECT_LT(worst_angle, 1e-7);
  // Farther than the band from every wall (the axis): no sample.
  double value = 0.0;
  Eigen::Vector3d gradient;
  EXPECT_FALSE(field->sample(Eigen::Vector3d(0, 0, 20e-3), value, gradient));
}

}  // namespace
}  // namespace mcrsim
