#pragma once
// Elastic energy of one rod element between nodes a and b (Simo-Reissner / Cosserat rod).
//   curvature-twist  kappa = log(R_a^T R_b) / L           (exact for constant curvature: no locking, and the
//                                                          tip angle of a pure end couple is exact)
//   stretch-shear    gamma = (R_a^T + R_b^T)(x_b - x_a) / (2 L) - e1
//   energy           U = L/2 (kappa^T K kappa + gamma^T C gamma),  K = diag(GJ, EI, EI), C = diag(EA, kGA, kGA)
// The gradient and the exact tangent are with respect to world position increments and body-frame rotation
// increments, R <- R exp(hat(delta)); node order in the 12-vectors is [x_a, delta_a, x_b, delta_b].
#include <Eigen/Core>
#include <Eigen/Geometry>

#include "mcrsim/core/so3.hpp"
#include "mcrsim/rod/block_tridiagonal.hpp"
#include "mcrsim/rod/instrument.hpp"

namespace mcrsim {

// psi = log(qa^* qb) (bit for bit so3::log) and the coefficients of the inverse Jacobians of the logarithm,
// J_r^{-1}(psi) = I + hat(psi)/2 + c hat(psi)^2: cot(theta/2) and sin(theta/2) are components of the relative
// quaternion, so one atan2 is the only transcendental function evaluated.
struct RelativeRotation {
  Eigen::Vector3d psi;
  so3::LogJacobianCoefficients coef;
};
// Without `coefficients`, only psi is computed (coef is left zero).
RelativeRotation relative_rotation(const Eigen::Quaterniond& qa, const Eigen::Quaterniond& qb, bool coefficients = true);

struct ElementForces {
  double energy = 0.0;
  Vector6d gradient_a = Vector6d::Zero();  // dU/d(x_a, delta_a): minus the force and body torque on node a
  Vector6d gradient_b = Vector6d::Zero();
  Matrix6d tangent_aa, tangent_ab, tangent_ba, tangent_bb;  // d gradient_i / d q_j
};

enum class Tangent {
  none,      // energy and gradient only
  full,      // the exact tangent: material plus geometric stiffness
  material,  // B^T C B only: symmetric positive semi-definite, zero for rigid motions (viscous damping)
};

ElementForces cosserat_element(const Eigen::Vector3d& xa, const Eigen::Quaterniond& qa, const Eigen::Vector3d& xb,
                               const Eigen::Quaterniond& qb, const ElementProperties& element, Tangent tangent);

// The four 6x6 blocks an element adds to a block-tridiagonal matrix: (a,a), (a,b), (b,a), (b,b). With
// `overwrite`, the element is the first to contribute to (a,b), (b,a) and (b,b), as in an assembly running from
// node a = 0 up: it writes them instead of adding to them, so that they need no zeroing first.
struct ElementBlocks {
  Matrix6d* aa;
  Matrix6d* ab;
  Matrix6d* ba;
  Matrix6d* bb;
  bool overwrite = false;
};

// The same element, accumulated in place (the assembly kernel): adds the gradient to ga and gb, the exact
// tangent to `full` and the material tangent to `material` when they are given; returns the energy.
double add_cosserat_element(const Eigen::Vector3d& xa, const Eigen::Quaterniond& qa, const Eigen::Vector3d& xb,
                            const Eigen::Quaterniond& qb, const ElementProperties& element, Vector6d& ga,
                            Vector6d& gb, const ElementBlocks* full, const ElementBlocks* material);

}  // namespace mcrsim
