#include <gtest/gtest.h>

#include <random>

#include "mcrsim/contact/contact_jacobian.hpp"

namespace mcrsim {
namespace {

Eigen::Quaterniond random_rotation(std::mt19937& rng) {
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized();
}

// Any rigid motion (V, Omega) of the rod moves the contact's surface point with V + Omega x p; the
// Jacobian applied to the nodes' rigid velocities must give exactly that, in the contact frame.
TEST(ContactJacobian, RepresentsRigidMotionsExactly) {
  std::mt19937 rng(21);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::Vector3d xa(g(rng), g(rng), g(rng)), xb = xa + 0.005 * Eigen::Vector3d(g(rng), g(rng), g(rng));
    const Eigen::Quaterniond qa = random_rotation(rng), qb = random_rotation(rng);
    ContactCandidate c;
    c.segment = 3;
    c.parameter = std::uniform_real_distribution<double>(0.0, 1.0)(rng);
    c.axis_point = xa + c.parameter * (xb - xa);
    c.normal = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double radius = 0.0004;
    const Eigen::Matrix3d frame = contact_frame(c.normal, xb - xa);
    const ContactJacobian j = contact_jacobian(c, frame, radius, qa, qb);
    EXPECT_EQ(j.node_a, 3);
    EXPECT_EQ(j.node_b, 4);
    const Eigen::Vector3d v(g(rng), g(rng), g(rng)), omega(g(rng), g(rng), g(rng));
    Eigen::Matrix<double, 6, 1> qdot_a, qdot_b;
    qdot_a << v + omega.cross(xa), qa.conjugate() * omega;
    qdot_b << v + omega.cross(xb), qb.conjugate() * omega;
    const Eigen::Vector3d surface_point = c.axis_point - radius * c.normal;
    const Eigen::Vector3d expected = frame * (v + omega.cross(surface_point));
    EXPECT_LT((j.block_a * qdot_a + j.block_b * qdot_b - expected).norm(), 1e-12 * (1.0 + expected.norm()));
  }
}

}  // namespace
}  // namespace mcrsim
