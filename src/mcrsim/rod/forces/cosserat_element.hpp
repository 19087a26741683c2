#pragma once
// Elastic energy of one rod element between nodes a and b (Simo-Reissner / Cosserat rod), exact for constant
// strain: L [kappa; gamma + e1] = log_SE(3)(H_a^{-1} H_b), the logarithm of the relative pose of the nodes.
//   curvature-twist  kappa = psi / L,  psi = log(R_a^T R_b)
//   stretch-shear    gamma = J_l^{-1}(psi) R_a^T (x_b - x_a) / L - e1  (a pure couple's arc is exact at any length)
//   energy           U = L/2 (kappa^T K kappa + gamma^T C gamma),  K = diag(GJ, EI, EI), C = diag(EA, kGA, kGA)
// The gradient and the exact tangent are with respect to world position increments and body-frame rotation
// increments, R <- R exp(hat(delta)); node order in the 12-vectors is [x_a, delta_a, x_b, delta_b].
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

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
namespace detail {

// atan(x)/x as a polynomial in y = x^2, for x below 0.05 (relative rotations under 0.1 rad: most elements and most
// per-step node rotations): the arctangent's series to x^15, accurate to rounding there (the first omitted term is
// below 1e-22 of the sum). Summed by Estrin's scheme (powers y^2 and y^4 alongside the pairs): it lies on the
// element's longest dependency chain, which Horner's rule would double.
inline double atan_over_x(double y) {
  const double y2 = y * y;
  const double y4 = y2 * y2;
  const double a0 = 1.0 - y * (1.0 / 3.0), a1 = 1.0 / 5.0 - y * (1.0 / 7.0);
  const double a2 = 1.0 / 9.0 - y * (1.0 / 11.0), a3 = 1.0 / 13.0 - y * (1.0 / 15.0);
  return (a0 + y2 * a1) + y4 * (a2 + y2 * a3);
}

}  // namespace detail

// Without `coefficients`, only psi is computed (coef is left zero). Inline: it is part of the element and of the
// inertia kernels.
inline RelativeRotation relative_rotation(const Eigen::Quaterniond& qa, const Eigen::Quaterniond& qb,
                                          bool coefficients = true) {
  Eigen::Quaterniond q = qa.conjugate() * qb;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Eigen::Vector3d u = q.vec();
  const double w = q.w();
  const double s2 = u.squaredNorm();  // sin^2(theta/2)
  RelativeRotation out;
  out.coef = {0.0, 0.0};
  // Below theta/2 = atan(x), x = s/w = 0.05: psi = theta u / s = (2/w) (atan(x)/x) u and theta^2 = 4 x^2
  // (atan(x)/x)^2, with neither s = |u| nor theta (no square root, one division). Above, as so3::log (s is then
  // at least 0.05 w, far from 0).
  const bool small = s2 < 0.0025 * w * w;
  double theta = 0.0;
  double t2 = 0.0;  // theta^2
  if (small) {
    const double inv_w = 1.0 / w;
    const double y = s2 * inv_w * inv_w;
    const double p = detail::atan_over_x(y);
    out.psi = (2.0 * inv_w * p) * u;
    t2 = 4.0 * y * p * p;
  } else {
    const double s = std::sqrt(s2);
    theta = 2.0 * std::atan2(s, w);
    out.psi = (theta / s) * u;
    t2 = theta * theta;
  }
  if (!coefficients) return out;
  if (t2 < 0.0025) {
    out.coef = so3::log_jacobian_series(t2);
    return out;
  }
  const double s = std::sqrt(s2);
  if (small) theta = 2.0 * std::atan2(s, w);
  const double cot_half = w / s;
  const double sin_half2 = s2 / (w * w + s2);
  out.coef.c = 1.0 / t2 - cot_half / (2.0 * theta);
  const double dc = -2.0 / (t2 * theta) + cot_half / (2.0 * t2) + 1.0 / (4.0 * theta * sin_half2);
  out.coef.dc_over_theta = dc / theta;
  return out;
}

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
                            const Eigen::Quaterniond& qb, const ElementProperties& element, Vector6d& ga, Vector6d& gb,
                            const ElementBlocks* full, const ElementBlocks* material);

}  // namespace mcrsim
