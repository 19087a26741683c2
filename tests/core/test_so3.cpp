// Rotations (core/so3): the exponential and logarithm against each other and against Eigen's angle-axis, and
// the inverse Jacobians of the logarithm against central differences of log(exp(psi) exp(delta)).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <numbers>
#include <random>

#include "mcrsim/core/so3.hpp"

namespace mcrsim {
namespace {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

Vector3d random_rotation_vector(std::mt19937_64& random, double max_angle) {
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> angle(0.0, max_angle);
  const Vector3d axis = Vector3d(normal(random), normal(random), normal(random)).normalized();
  return angle(random) * axis;
}

TEST(So3, ExpIsEigensAngleAxisAndLogInvertsIt) {
  std::mt19937_64 random(7);
  double worst_exp = 0.0, worst_log = 0.0;
  for (int k = 0; k < 2000; ++k) {
    // Angles up to just below pi (log returns the angle in [0, pi]), tiny ones included.
    const Vector3d v = random_rotation_vector(random, k % 4 == 0 ? 1e-6 : 3.1);
    const Quaterniond q = so3::exp(v);
    const Quaterniond reference(Eigen::AngleAxisd(v.norm(), v.norm() > 0.0 ? v.normalized() : Vector3d::UnitX()));
    worst_exp = std::max(worst_exp, q.angularDistance(reference));
    worst_log = std::max(worst_log, (so3::log(q) - v).norm());
  }
  EXPECT_LT(worst_exp, 5e-16);
  EXPECT_LT(worst_log, 5e-15);
}

TEST(So3, LogOfTheIdentityAndOfTheNegatedQuaternionAreTheSameRotation) {
  EXPECT_EQ(so3::log(Quaterniond::Identity()).norm(), 0.0);
  const Vector3d v(0.3, -0.4, 1.2);
  Quaterniond negated = so3::exp(v);
  negated.coeffs() *= -1.0;  // the same rotation
  EXPECT_LT((so3::log(negated) - v).norm(), 1e-15);
}

TEST(So3, HatIsTheCrossProduct) {
  const Vector3d a(0.2, -1.5, 3.0), b(-0.7, 0.1, 2.2);
  EXPECT_LT((so3::hat(a) * b - a.cross(b)).norm(), 1e-15);
  EXPECT_LT((so3::hat(a) + so3::hat(a).transpose()).norm(), 0.0 + 1e-300);
}

// d log(exp(psi) exp(delta)) / d delta and d log(exp(delta) exp(psi)) / d delta by central differences.
Matrix3d numeric_jacobian(const Vector3d& psi, bool right) {
  const double h = 1e-6;
  Matrix3d j;
  for (int c = 0; c < 3; ++c) {
    const Vector3d d = h * Vector3d::Unit(c);
    auto at = [&](const Vector3d& delta) {
      return right ? so3::log(so3::exp(psi) * so3::exp(delta)) : so3::log(so3::exp(delta) * so3::exp(psi));
    };
    j.col(c) = (at(d) - at(-d)) / (2.0 * h);
  }
  return j;
}

TEST(So3, InverseJacobiansOfTheLogarithmMatchCentralDifferences) {
  std::mt19937_64 random(11);
  double worst = 0.0;
  for (int k = 0; k < 300; ++k) {
    const Vector3d psi = random_rotation_vector(random, k % 3 == 0 ? 0.05 : 2.5);
    worst = std::max(worst, (so3::right_jacobian_inverse(psi) - numeric_jacobian(psi, true)).norm());
    worst = std::max(worst, (so3::left_jacobian_inverse(psi) - numeric_jacobian(psi, false)).norm());
  }
  // Central differences with h = 1e-6: truncation ~h^2 and round-off ~eps/h, about 1e-10.
  EXPECT_LT(worst, 2e-9);
}

TEST(So3, SeriesAndClosedFormOfTheLogJacobianCoefficientsAgreeAtTheSwitch) {
  // The series is used below 0.05 rad, the closed form above: at the switch they agree to round-off of the
  // closed form (which loses digits as theta -> 0), and the series' first omitted term is below 1e-19.
  for (const double theta : {0.01, 0.03, 0.049999, 0.05}) {
    const so3::LogJacobianCoefficients series = so3::log_jacobian_series(theta * theta);
    const so3::LogJacobianCoefficients closed = so3::log_jacobian_coefficients_closed_form(theta);
    EXPECT_NEAR(series.c, closed.c, 1e-12 * (theta < 0.02 ? 1e2 : 1.0)) << theta;
    EXPECT_NEAR(series.dc_over_theta, closed.dc_over_theta, 1e-8 * (theta < 0.02 ? 1e2 : 1.0)) << theta;
  }
  EXPECT_DOUBLE_EQ(so3::log_jacobian_series(0.0).c, 1.0 / 12.0);
}

}  // namespace
}  // namespace mcrsim
