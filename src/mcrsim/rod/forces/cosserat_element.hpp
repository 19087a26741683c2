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

// atan2(s, w) for s, w >= 0. Below s/w = 0.05 (relative rotations under 0.1 rad: most elements and most
// per-step node rotations) the arctangent's series to x^15, accurate to rounding there (the first omitted term is
// below 1e-22 of the sum), instead of a libm call. The series is summed by Estrin's scheme (powers x^4 and x^8
// alongside the pairs): it lies on the element's longest dependency chain, which Horner's rule would double.
inline double half_angle(double s, double w) {
  if (s < 0.05 * w) {
    const double x = s / w;
    const double y = x * x;
    const double y2 = y * y;
    const double y4 = y2 * y2;
    const double a0 = 1.0 - y * (1.0 / 3.0), a1 = 1.0 / 5.0 - y * (1.0 / 7.0);
    const double a2 = 1.0 / 9.0 - y * (1.0 / 11.0), a3 = 1.0 / 13.0 - y * (1.0 / 15.0);
    return x * ((a0 + y2 * a1) + y4 * (a2 + y2 * a3));
  }
  return std::atan2(s, w);
}

}  // namespace detail

// Without `coefficients`, only psi is computed (coef is left zero). Inline: it is part of the element and of the
// inertia kernels.
inline RelativeRotation relative_rotation(const Eigen::Quaterniond& qa, const Eigen::Quaterniond& qb,
                                          bool coefficients = true) {
  Eigen::Quaterniond q = qa.conjugate() * qb;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Eigen::Vector3d u = q.vec();
  const double s = u.norm();  // |q| sin(theta/2)
  const double theta = 2.0 * detail::half_angle(s, q.w());
  RelativeRotation out;
  out.psi = (s < 1e-8 ? 2.0 / q.w() : theta / s) * u;  // as so3::log
  out.coef = {0.0, 0.0};
  if (!coefficients) return out;
  if (theta < 0.05) {
    out.coef = so3::log_jacobian_coefficients(theta);
    return out;
  }
  const double t2 = theta * theta;
  const double cot_half = q.w() / s;
  const double sin_half2 = s * s / (q.w() * q.w() + s * s);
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
                            const Eigen::Quaterniond& qb, const ElementProperties& element, Vector6d& ga,
                            Vector6d& gb, const ElementBlocks* full, const ElementBlocks* material);

}  // namespace mcrsim
