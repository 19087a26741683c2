#include "mcrsim/rod/forces/cosserat_element_reference.hpp"

#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix3x12 = Eigen::Matrix<double, 3, 12>;
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using so3::hat;

namespace {

// The part of d/dpsi [J^{-1}(psi) y] (at a fixed y) that is even in psi, for J_r and J_l alike:
//   d/dpsi [c hat(psi)^2 y] = c ((psi . y) I + psi y^T - 2 y psi^T) + (dc/dtheta / theta) hat(psi)^2 y psi^T.
Matrix3d even_part(const Vector3d& psi, const Vector3d& y, const so3::LogJacobianCoefficients& coef) {
  return coef.c * (psi.dot(y) * Matrix3d::Identity() + psi * y.transpose() - 2.0 * y * psi.transpose()) +
         coef.dc_over_theta * (hat(psi) * hat(psi) * y) * psi.transpose();
}

}  // namespace

ElementForces cosserat_element_reference(const Vector3d& xa, const Eigen::Quaterniond& qa, const Vector3d& xb,
                                         const Eigen::Quaterniond& qb, const ElementProperties& element,
                                         Tangent tangent) {
  const double L = element.rest_length;
  const Matrix3d Ra = qa.toRotationMatrix();
  const Matrix3d K = element.bend_twist_stiffness.asDiagonal();
  const Matrix3d C = element.stretch_shear_stiffness.asDiagonal();

  // Strains from the relative pose (R_a^T R_b, p = R_a^T (x_b - x_a)) and its logarithm on SE(3):
  // psi = log(R_a^T R_b) = L kappa and v = J_l^{-1}(psi) p = L (gamma + e1).
  const Vector3d psi = so3::log(qa.conjugate() * qb);
  const so3::LogJacobianCoefficients coef = so3::log_jacobian_coefficients(psi.norm());
  const Vector3d p = Ra.transpose() * (xb - xa);
  const Matrix3d Jr_inv = so3::right_jacobian_inverse(psi);
  const Matrix3d Jl_inv = so3::left_jacobian_inverse(psi);
  const Vector3d v = Jl_inv * p;
  const Vector3d gamma = v / L - Vector3d::UnitX();

  // Strain Jacobian: rows [psi; v], columns [x_a, delta_a, x_b, delta_b].
  //   d psi = J_r^{-1}(psi) delta_b - J_l^{-1}(psi) delta_a
  //   d p   = R_a^T (dx_b - dx_a) + hat(p) delta_a
  //   d v   = J_l^{-1} d p + M d psi,   M = d(J_l^{-1}(psi) p)/d psi = hat(p)/2 + even_part(p)
  Matrix3x12 Bpsi = Matrix3x12::Zero();
  Bpsi.block<3, 3>(0, 3) = -Jl_inv;
  Bpsi.block<3, 3>(0, 9) = Jr_inv;
  Matrix3x12 Bp = Matrix3x12::Zero();
  Bp.block<3, 3>(0, 0) = -Ra.transpose();
  Bp.block<3, 3>(0, 3) = hat(p);
  Bp.block<3, 3>(0, 6) = Ra.transpose();
  const Matrix3d M = 0.5 * hat(p) + even_part(psi, p, coef);
  Matrix6x12 B;
  B.topRows<3>() = Bpsi;
  B.bottomRows<3>() = Jl_inv * Bp + M * Bpsi;

  // Stress resultants conjugate to [psi; v]: the moment m = K kappa and the force n = C gamma.
  const Vector3d m = K * psi / L;
  const Vector3d n = C * gamma;
  Eigen::Matrix<double, 6, 1> stress;
  stress << m, n;

  ElementForces out;
  out.energy = 0.5 * psi.dot(m) + 0.5 * L * gamma.dot(n);
  const Vector12d gradient = B.transpose() * stress;
  out.gradient_a = gradient.head<6>();
  out.gradient_b = gradient.tail<6>();

  Matrix12d T = Matrix12d::Zero();
  if (tangent != Tangent::none) {
    // Material stiffness B^T D B, D = diag(K / L, C / L).
    Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
    D.topLeftCorner<3, 3>() = K / L;
    D.bottomRightCorner<3, 3>() = C / L;
    T = B.transpose() * D * B;
  }
  if (tangent == Tangent::full) {
    // Geometric stiffness: the change of B^T [m; n] at fixed m and n. With f = J_r^{-1} n (the force in node a's
    // frame) and mu = m + M^T n (all that is conjugate to psi), the gradient is
    //   g_xa = -R_a f,  g_xb = R_a f,  g_delta_a = -hat(p) f - J_r^{-1} mu,  g_delta_b = J_l^{-1} mu,
    // and M^T n is the gradient in psi of phi = n^T J_l^{-1}(psi) p, whose Hessian in psi is H below and whose
    // mixed second derivative is d f / d psi = Fn.
    const Vector3d f = Jr_inv * n;
    const Vector3d mu = m + M.transpose() * n;
    const Matrix3d Fn = -0.5 * hat(n) + even_part(psi, n, coef);     // d(J_r^{-1} n)/d psi
    const Matrix3d Fmu = -0.5 * hat(mu) + even_part(psi, mu, coef);  // d(J_r^{-1} mu)/d psi
    const Matrix3d Gmu = 0.5 * hat(mu) + even_part(psi, mu, coef);   // d(J_l^{-1} mu)/d psi
    // phi = n.p - n.(psi x p)/2 + c(theta) q,  q = (psi.p)(psi.n) - theta^2 (p.n).
    const double pn = p.dot(n);
    const double q = psi.dot(p) * psi.dot(n) - psi.squaredNorm() * pn;
    const Vector3d grad_q = p * psi.dot(n) + n * psi.dot(p) - 2.0 * pn * psi;
    const double k = so3::log_jacobian_third(psi.norm());
    const Matrix3d H = coef.c * (p * n.transpose() + n * p.transpose() - 2.0 * pn * Matrix3d::Identity()) +
                       coef.dc_over_theta * (grad_q * psi.transpose() + psi * grad_q.transpose()) +
                       q * coef.dc_over_theta * Matrix3d::Identity() + q * k * psi * psi.transpose();
    const Matrix3x12 dmu = H * Bpsi + Fn.transpose() * Bp;  // d(M^T n) at fixed n
    Matrix3x12 G_xa = -Ra * Fn * Bpsi;
    G_xa.block<3, 3>(0, 3) += Ra * hat(f);
    const Matrix3x12 G_da = hat(f) * Bp - hat(p) * Fn * Bpsi - Fmu * Bpsi - Jr_inv * dmu;
    const Matrix3x12 G_db = Gmu * Bpsi + Jl_inv * dmu;
    T.middleRows<3>(0) += G_xa;
    T.middleRows<3>(3) += G_da;
    T.middleRows<3>(6) -= G_xa;
    T.middleRows<3>(9) += G_db;
  }
  out.tangent_aa = T.topLeftCorner<6, 6>();
  out.tangent_ab = T.topRightCorner<6, 6>();
  out.tangent_ba = T.bottomLeftCorner<6, 6>();
  out.tangent_bb = T.bottomRightCorner<6, 6>();
  return out;
}

}  // namespace mcrsim
