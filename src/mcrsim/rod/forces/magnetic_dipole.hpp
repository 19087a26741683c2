#pragma once
// Wrench of the field on a dipole rigidly attached to a node (paper eq. 3 plus the gradient force):
//   position p = x + R r, moment m = R m_b, energy U = -m . b(p)
//   force    f = (grad b)^T m                         (world frame)
//   torque   tau = m_b x (R^T b) + r x (R^T f)          (body frame, about the node)
// and the exact derivative of (f, tau) with respect to (x, delta), R <- R exp(hat(delta)). A dipole without
// gradient_force feels tau = m_b x (R^T b(p)) alone (f = 0), b still sampled where the magnet is.
#include <Eigen/Core>

#include "mcrsim/field/magnetic_field.hpp"
#include "mcrsim/rod/block_tridiagonal.hpp"
#include "mcrsim/rod/instrument.hpp"

namespace mcrsim {

struct DipoleWrench {
  double energy = 0.0;
  Vector6d wrench = Vector6d::Zero();    // (f, tau): generalised force on the node
  Matrix6d jacobian = Matrix6d::Zero();  // d wrench / d(x, delta)
};

// World position of the dipole.
Eigen::Vector3d dipole_position(const NodeDipole& dipole, const Eigen::Vector3d& x, const Eigen::Quaterniond& q);

DipoleWrench dipole_wrench(const NodeDipole& dipole, const Eigen::Vector3d& x, const Eigen::Quaterniond& q,
                           const MagneticField& field, bool with_jacobian);

}  // namespace mcrsim
