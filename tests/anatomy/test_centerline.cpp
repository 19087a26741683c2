// Centerline splines against closed-form curves.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "mcrsim/anatomy/centerline.hpp"

namespace mcrsim::anatomy {
namespace {

TEST(Centerline, StraightLineHasItsLengthAndInterpolatesRadius) {
  const Centerline c("line", {{Eigen::Vector3d(0, 0, 0), 0.002}, {Eigen::Vector3d(0.03, 0.04, 0), 0.004}}, 1e-3);
  EXPECT_NEAR(c.length(), 0.05, 1e-12);
  EXPECT_NEAR(c.radius(0.025), 0.003, 1e-12);
  EXPECT_LT((c.tangent(0.01) - Eigen::Vector3d(0.6, 0.8, 0)).norm(), 1e-9);
  // Samples no farther apart than asked.
  for (std::size_t i = 1; i < c.size(); ++i) EXPECT_LE(c.arc_length()[i] - c.arc_length()[i - 1], 1e-3 + 1e-12);
}

TEST(Centerline, PassesThroughControlPointsAndFollowsACircle) {
  // Nine control points on a half circle of radius 50 mm (22.5 degrees apart): the cubic spans stay
  // within 0.2 % of the circle and the length is the arc's within 0.2 %.
  const double radius = 0.05;
  std::vector<ControlPoint> control;
  for (int i = 0; i <= 8; ++i) {
    const double a = std::numbers::pi * i / 8.0;  // a half circle
    control.push_back({Eigen::Vector3d(radius * std::cos(a), radius * std::sin(a), 0), 0.001});
  }
  const Centerline c("arc", control, 2e-4);
  for (const auto& cp : control) EXPECT_LT(c.project(cp.position).distance, 1e-6);
  double worst = 0;
  for (const auto& p : c.points()) worst = std::max(worst, std::abs(p.norm() - radius));
  EXPECT_LT(worst, 2e-3 * radius);
  EXPECT_NEAR(c.length(), std::numbers::pi * radius, 2e-3 * std::numbers::pi * radius);
}

TEST(Centerline, ProjectionFindsArcLengthAndDistance) {
  const Centerline c("line", {{Eigen::Vector3d(0, 0, 0), 0.002}, {Eigen::Vector3d(0, 0, 0.1), 0.002}}, 1e-3);
  const CenterlineProjection q = c.project(Eigen::Vector3d(0.003, 0.004, 0.0421));
  EXPECT_NEAR(q.s, 0.0421, 1e-12);
  EXPECT_NEAR(q.distance, 0.005, 1e-12);
  EXPECT_NEAR(q.radius, 0.002, 1e-12);
}

TEST(Centerline, RejectsBadInput) {
  EXPECT_THROW(Centerline("one", {{Eigen::Vector3d::Zero(), 0.001}}, 1e-3), std::invalid_argument);
  EXPECT_THROW(Centerline("r", {{Eigen::Vector3d::Zero(), 0.001}, {Eigen::Vector3d::UnitX(), -1.0}}, 1e-3),
               std::invalid_argument);
  EXPECT_THROW(Centerline("same", {{Eigen::Vector3d::Zero(), 0.001}, {Eigen::Vector3d::Zero(), 0.001}}, 1e-3),
               std::invalid_argument);
}

}  // namespace
}  // namespace mcrsim::anatomy
