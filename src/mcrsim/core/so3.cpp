#include "mcrsim/core/so3.hpp"

#include <cmath>

namespace mcrsim::so3 {

Quaterniond exp(const Vector3d& v) {
  const double theta = v.norm();
  const double half = 0.5 * theta;
  // sin(theta/2)/theta, with its series below 1e-4 where the quotient loses digits.
  const double s = theta < 1e-4 ? 0.5 - theta * theta * (1.0 / 48.0) : std::sin(half) / theta;
  return Quaterniond(std::cos(half), s * v.x(), s * v.y(), s * v.z());
}

Vector3d log(const Quaterniond& q_in) {
  Quaterniond q = q_in;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vector3d u = q.vec();
  const double sin_half = u.norm();
  // theta = 2 atan2(|u|, w) is accurate at every angle; theta/sin(theta/2) -> 2 at 0.
  const double theta = 2.0 * std::atan2(sin_half, q.w());
  const double scale = sin_half < 1e-8 ? 2.0 / q.w() : theta / sin_half;
  return scale * u;
}

LogJacobianCoefficients log_jacobian_coefficients_closed_form(double theta) {
  const double t2 = theta * theta;
  const double cot_half = 1.0 / std::tan(0.5 * theta);
  const double sin_half = std::sin(0.5 * theta);
  const double c = 1.0 / t2 - cot_half / (2.0 * theta);
  const double dc = -2.0 / (t2 * theta) + cot_half / (2.0 * t2) + 1.0 / (4.0 * theta * sin_half * sin_half);
  return {c, dc / theta};
}

double log_jacobian_third_closed_form(double theta) {
  const double t2 = theta * theta;
  const double cot_half = 1.0 / std::tan(0.5 * theta);
  const double sin_half = std::sin(0.5 * theta);
  const double csc2 = 1.0 / (sin_half * sin_half);
  const double dc = -2.0 / (t2 * theta) + cot_half / (2.0 * t2) + csc2 / (4.0 * theta);
  const double ddc = 6.0 / (t2 * t2) - cot_half / (t2 * theta) - csc2 / (2.0 * t2) - csc2 * cot_half / (4.0 * theta);
  return ddc / t2 - dc / (t2 * theta);
}

Matrix3d right_jacobian_inverse(const Vector3d& psi) {
  const Matrix3d h = hat(psi);
  return Matrix3d::Identity() + 0.5 * h + log_jacobian_coefficients(psi.norm()).c * h * h;
}

Matrix3d left_jacobian_inverse(const Vector3d& psi) {
  const Matrix3d h = hat(psi);
  return Matrix3d::Identity() - 0.5 * h + log_jacobian_coefficients(psi.norm()).c * h * h;
}

}  // namespace mcrsim::so3
