#include "mcrsim/rod/forces/cosserat_element_reference.hpp"

#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using Matrix6x12 = Eigen::Matrix<double, 6, 12>;
using Matrix12d = Eigen::Matrix<double, 12, 12>;
using Vector12d = Eigen::Matrix<double, 12, 1>;
using so3::hat;

ElementForces cosserat_element_reference(const Vector3d& xa, const Eigen::Quaterniond& qa, const Vector3d& xb,
                                         const Eigen::Quaterniond& qb, const ElementProperties& element,
                                         Tangent tangent) {
  const double L = element.rest_length;
  const Matrix3d Ra = qa.toRotationMatrix();
  const Matrix3d Rb = qb.toRotationMatrix();
  const Matrix3d K = element.bend_twist_stiffness.asDiagonal();
  const Matrix3d C = element.stretch_shear_stiffness.asDiagonal();

  // Strains. psi = log(R_a^T R_b) = L kappa; w_a, w_b = R^T (x_b - x_a) / L, gamma their mean minus e1.
  const Vector3d psi = so3::log(qa.conjugate() * qb);
  const Vector3d d = xb - xa;
  const Vector3d wa = Ra.transpose() * d / L;
  const Vector3d wb = Rb.transpose() * d / L;
  const Vector3d gamma = 0.5 * (wa + wb) - Vector3d::UnitX();

  // Strain Jacobian: rows [psi; gamma], columns [x_a, delta_a, x_b, delta_b].
  //   d psi = J_r^{-1}(psi) delta_b - J_l^{-1}(psi) delta_a
  //   d gamma = P^T (dx_b - dx_a) / L + hat(w_a) delta_a / 2 + hat(w_b) delta_b / 2,  P = (R_a + R_b) / 2
  const Matrix3d Jr_inv = so3::right_jacobian_inverse(psi);
  const Matrix3d Jl_inv = so3::left_jacobian_inverse(psi);
  const Matrix3d Pt = 0.5 * (Ra + Rb).transpose();
  Matrix6x12 B = Matrix6x12::Zero();
  B.block<3, 3>(0, 3) = -Jl_inv;
  B.block<3, 3>(0, 9) = Jr_inv;
  B.block<3, 3>(3, 0) = -Pt / L;
  B.block<3, 3>(3, 3) = 0.5 * hat(wa);
  B.block<3, 3>(3, 6) = Pt / L;
  B.block<3, 3>(3, 9) = 0.5 * hat(wb);

  // Stress resultants conjugate to [psi; gamma]: the moment K kappa and the force L C gamma.
  const Vector3d moment = K * psi / L;
  const Vector3d force = L * (C * gamma);
  Eigen::Matrix<double, 6, 1> stress;
  stress << moment, force;

  ElementForces out;
  out.energy = 0.5 * psi.dot(moment) + 0.5 * gamma.dot(force);
  const Vector12d gradient = B.transpose() * stress;
  out.gradient_a = gradient.head<6>();
  out.gradient_b = gradient.tail<6>();

  Matrix12d T = Matrix12d::Zero();
  if (tangent != Tangent::none) {
    // Material stiffness B^T D B, D = diag(K / L, L C).
    Eigen::Matrix<double, 6, 6> D = Eigen::Matrix<double, 6, 6>::Zero();
    D.topLeftCorner<3, 3>() = K / L;
    D.bottomRightCorner<3, 3>() = L * C;
    T = B.transpose() * D * B;
  }
  if (tangent == Tangent::full) {
    // Geometric stiffness: the change of B^T at a fixed stress.
    // Bending: d/dq [J^{-T}(psi) m] at fixed m is, with J^{-T} m = m -+ hat(psi) m / 2 + c(theta) hat(psi)^2 m,
    //   dJ_r^{-T} m / dpsi =  hat(m) / 2 + c (psi^T m I + psi m^T - 2 m psi^T) + hat(psi)^2 m (c'/theta) psi^T
    //   dJ_l^{-T} m / dpsi = -hat(m) / 2 + (the same even part),
    // chained through d psi = B_psi dq.
    const so3::LogJacobianCoefficients coef = so3::log_jacobian_coefficients(psi.norm());
    const Matrix3d even =
        coef.c * (psi.dot(moment) * Matrix3d::Identity() + psi * moment.transpose() - 2.0 * moment * psi.transpose()) +
        coef.dc_over_theta * (hat(psi) * hat(psi) * moment) * psi.transpose();
    const Matrix3d dFr = 0.5 * hat(moment) + even;   // d(J_r^{-T} m)/d psi
    const Matrix3d dFl = -0.5 * hat(moment) + even;  // d(J_l^{-T} m)/d psi
    const Eigen::Matrix<double, 3, 12> Bpsi = B.topRows<3>();
    T.middleRows<3>(3) -= dFl * Bpsi;  // the gradient on delta_a is -J_l^{-T} m
    T.middleRows<3>(9) += dFr * Bpsi;  // on delta_b, +J_r^{-T} m
    // Stretch-shear, at a fixed n = C gamma (the force per length L): g_xa = -P n, g_xb = P n and
    // g_delta_i = -(L/2) w_i x n = (L/2) hat(n) w_i, with d(R_i n)/d delta_i = -R_i hat(n) and
    // d w_i = R_i^T (dx_b - dx_a) / L + hat(w_i) delta_i.
    const Vector3d n = C * gamma;
    const Matrix3d nh = hat(n);
    T.block<3, 3>(0, 3) += 0.5 * Ra * nh;
    T.block<3, 3>(0, 9) += 0.5 * Rb * nh;
    T.block<3, 3>(6, 3) -= 0.5 * Ra * nh;
    T.block<3, 3>(6, 9) -= 0.5 * Rb * nh;
    T.block<3, 3>(3, 0) -= 0.5 * nh * Ra.transpose();
    T.block<3, 3>(3, 6) += 0.5 * nh * Ra.transpose();
    T.block<3, 3>(3, 3) += 0.5 * L * nh * hat(wa);
    T.block<3, 3>(9, 0) -= 0.5 * nh * Rb.transpose();
    T.block<3, 3>(9, 6) += 0.5 * nh * Rb.transpose();
    T.block<3, 3>(9, 9) += 0.5 * L * nh * hat(wb);
  }
  out.tangent_aa = T.topLeftCorner<6, 6>();
  out.tangent_ab = T.topRightCorner<6, 6>();
  out.tangent_ba = T.bottomLeftCorner<6, 6>();
  out.tangent_bb = T.bottomRightCorner<6, 6>();
  return out;
}

}  // namespace mcrsim
