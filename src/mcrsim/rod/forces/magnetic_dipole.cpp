#include "mcrsim/rod/forces/magnetic_dipole.hpp"

#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using so3::hat;

Vector3d dipole_position(const NodeDipole& dipole, const Vector3d& x, const Eigen::Quaterniond& q) {
  return x + q * dipole.offset;
}

DipoleWrench dipole_wrench(const NodeDipole& dipole, const Vector3d& x, const Eigen::Quaterniond& q,
                           const MagneticField& field, bool with_jacobian) {
  const Matrix3d R = q.toRotationMatrix();
  const Vector3d p = x + R * dipole.offset;
  const Vector3d m = R * dipole.moment;
  const FieldSample s = field.sample(p, with_jacobian && dipole.gradient_force);
  // Torque only (the paper's model): the field still varies with the magnet's position, the force is dropped.
  const Vector3d f = dipole.gradient_force ? Vector3d(s.gradient.transpose() * m) : Vector3d::Zero();
  const Vector3d b_body = R.transpose() * s.b;
  const Vector3d f_body = R.transpose() * f;

  DipoleWrench out;
  out.energy = -m.dot(s.b);
  out.wrench.head<3>() = f;
  out.wrench.tail<3>() = dipole.moment.cross(b_body) + dipole.offset.cross(f_body);
  if (!with_jacobian) return out;

  Matrix3d df_dp = Matrix3d::Zero();  // column k: (dG/dp_k)^T m
  if (dipole.gradient_force) {
    for (int k = 0; k < 3; ++k) df_dp.col(k) = s.gradient_derivative[static_cast<std::size_t>(k)].transpose() * m;
  }
  const Matrix3d dp_ddelta = -R * hat(dipole.offset);
  const Matrix3d dm_ddelta = -R * hat(dipole.moment);
  const Matrix3d df_dx = df_dp;
  const Matrix3d df_ddelta =
      dipole.gradient_force ? Matrix3d(s.gradient.transpose() * dm_ddelta + df_dp * dp_ddelta) : Matrix3d::Zero();
  const Matrix3d db_body_dx = R.transpose() * s.gradient;
  const Matrix3d db_body_ddelta = hat(b_body) + R.transpose() * s.gradient * dp_ddelta;
  const Matrix3d df_body_dx = R.transpose() * df_dx;
  const Matrix3d df_body_ddelta = hat(f_body) + R.transpose() * df_ddelta;
  const Matrix3d m_hat = hat(dipole.moment);
  const Matrix3d r_hat = hat(dipole.offset);

  out.jacobian.block<3, 3>(0, 0) = df_dx;
  out.jacobian.block<3, 3>(0, 3) = df_ddelta;
  out.jacobian.block<3, 3>(3, 0) = m_hat * db_body_dx + r_hat * df_body_dx;
  out.jacobian.block<3, 3>(3, 3) = m_hat * db_body_ddelta + r_hat * df_body_ddelta;
  return out;
}

}  // namespace mcrsim
