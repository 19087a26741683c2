#pragma once
// Rotations: hat map, exponential and logarithm, and the inverse Jacobians of the logarithm that the
// rod's exact stiffness needs. Increments live in the body frame: R <- R * exp(hat(delta)).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

namespace mcrsim::so3 {

using Eigen::Matrix3d;
using Eigen::Quaterniond;
using Eigen::Vector3d;

inline Matrix3d hat(const Vector3d& v) {
  Matrix3d m;
  m << 0.0, -v.z(), v.y(), v.z(), 0.0, -v.x(), -v.y(), v.x(), 0.0;
  return m;
}

// Unit quaternion of the rotation vector v (angle |v| about v/|v|).
Quaterniond exp(const Vector3d& v);

// Rotation vector of a unit quaternion, angle in [0, pi].
Vector3d log(const Quaterniond& q);

// c(theta) in J_r^{-1}(psi) = I + psi^/2 + c psi^ psi^, and c'(theta)/theta; both smooth at 0.
struct LogJacobianCoefficients {
  double c;
  double dc_over_theta;
};
// Below 0.05 rad (most elements and most per-step node rotations) their series, inline and with constant
// reciprocals (multiplications, not divisions); above, the closed forms.
LogJacobianCoefficients log_jacobian_coefficients_closed_form(double theta);
// The series, from t2 = theta^2 (theta below 0.05).
inline LogJacobianCoefficients log_jacobian_series(double t2) {
  return {1.0 / 12.0 + t2 * (1.0 / 720.0 + t2 * (1.0 / 30240.0 + t2 * (1.0 / 1209600.0))),
          1.0 / 360.0 + t2 * (1.0 / 7560.0 + t2 * (1.0 / 201600.0))};
}
inline LogJacobianCoefficients log_jacobian_coefficients(double theta) {
  if (theta < 0.05) return log_jacobian_series(theta * theta);
  return log_jacobian_coefficients_closed_form(theta);
}

// The next coefficient, (d(dc/dtheta / theta)/dtheta) / theta: the third derivatives of the logarithm that the
// exact tangent of the constant-strain rod element needs. Below 0.5 rad (t2 = theta^2 < 0.25), where the closed
// form cancels, its series: sum 2j (2j - 2) a_j theta^(2j - 4) over the series c = sum a_j theta^(2j) (Bernoulli
// numbers), the first omitted term below 2e-14 of the sum at 0.5 rad.
inline double log_jacobian_third_series(double t2) {
  constexpr double k0 = 1.0 / 3780.0, k1 = 1.0 / 50400.0, k2 = 1.0 / 997920.0, k3 = 691.0 / 16345929600.0;
  constexpr double k4 = 1.0 / 622702080.0, k5 = 3617.0 / 63515612160000.0, k6 = 43867.0 / 22808456326656000.0;
  return k0 + t2 * (k1 + t2 * (k2 + t2 * (k3 + t2 * (k4 + t2 * (k5 + t2 * k6)))));
}
double log_jacobian_third_closed_form(double theta);
// From t2 = theta^2 (the element kernel has it, and needs no square root below 0.5 rad).
inline double log_jacobian_third_squared(double t2) {
  return t2 < 0.25 ? log_jacobian_third_series(t2) : log_jacobian_third_closed_form(std::sqrt(t2));
}
inline double log_jacobian_third(double theta) { return log_jacobian_third_squared(theta * theta); }

// d log(exp(psi) exp(delta)) / d delta at delta = 0.
Matrix3d right_jacobian_inverse(const Vector3d& psi);
// d log(exp(delta) exp(psi)) / d delta at delta = 0.
Matrix3d left_jacobian_inverse(const Vector3d& psi);

}  // namespace mcrsim::so3
