#include "mcrsim/rod/forces/cosserat_element.hpp"

#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using so3::hat;

ElementForces cosserat_element(const Vector3d& xa, const Eigen::Quaterniond& qa, const Vector3d& xb,
                               const Eigen::Quaterniond& qb, const ElementProperties& element, Tangent tangent) {
  ElementForces out;
  const double L = element.rest_length;
  const Matrix3d Ra = qa.toRotationMatrix();
  const Matrix3d Rb = qb.toRotationMatrix();

  // 1. Curvature and twist from the relative rotation.
  const Vector3d psi = so3::log(qa.conjugate() * qb);
  const Vector3d Kl = element.bend_twist_stiffness / L;  // diagonal of K / L
  const Vector3d moment = Kl.cwiseProduct(psi);         // K kappa
  const so3::LogJacobianCoefficients coef = so3::log_jacobian_coefficients(psi.norm());
  const Vector3d psi_x_m = psi.cross(moment);
  const Vector3d w = psi.cross(psi_x_m);
  // J_r^{-T} m and J_l^{-T} m: the moment pulled back onto each node's rotation increment.
  const Vector3d Fr = moment - 0.5 * psi_x_m + coef.c * w;
  const Vector3d Fl = moment + 0.5 * psi_x_m + coef.c * w;
  out.energy = 0.5 * psi.dot(moment);
  out.gradient_a.tail<3>() = -Fl;
  out.gradient_b.tail<3>() = Fr;

  // 2. Stretch and shear in the mean of the two node frames.
  const Vector3d d = xb - xa;
  const Vector3d wa = Ra.transpose() * d / L;
  const Vector3d wb = Rb.transpose() * d / L;
  const Vector3d gamma = 0.5 * (wa + wb) - Vector3d::UnitX();
  const Vector3d& Cs = element.stretch_shear_stiffness;
  const Vector3d n = Cs.cwiseProduct(gamma);
  const Matrix3d P = 0.5 * (Ra + Rb);
  out.energy += 0.5 * L * gamma.dot(n);
  out.gradient_a.head<3>() = -P * n;
  out.gradient_b.head<3>() = P * n;
  out.gradient_a.tail<3>() += -0.5 * L * wa.cross(n);
  out.gradient_b.tail<3>() += -0.5 * L * wb.cross(n);
  if (tangent == Tangent::none) return out;
  const bool geometric = tangent == Tangent::full;

  // 3. Tangent of the bending part: D = d(J^{-T} K psi / L)/d psi, then the chain rule through
  //    d psi / d delta_b = J_r^{-1}, d psi / d delta_a = -J_l^{-1}.
  const Matrix3d h = hat(psi);
  const Matrix3d h2 = h * h;
  const Matrix3d Jr_inv = Matrix3d::Identity() + 0.5 * h + coef.c * h2;
  const Matrix3d Jl_inv = Matrix3d::Identity() - 0.5 * h + coef.c * h2;
  const Matrix3d KlM = Kl.asDiagonal();
  const Matrix3d dw = psi * (moment.transpose() + psi.transpose() * KlM) + psi.dot(moment) * Matrix3d::Identity() -
                      psi.squaredNorm() * KlM - 2.0 * moment * psi.transpose();
  const Matrix3d common = KlM + coef.dc_over_theta * w * psi.transpose() + coef.c * dw;
  const Matrix3d d_cross = -hat(moment) + h * KlM;  // d(psi x m)/d psi
  // Material part: the moment's change through psi only, J^{-T} (K/L) J^{-1}.
  const Matrix3d Dr = geometric ? Matrix3d(common - 0.5 * d_cross) : Matrix3d(Jr_inv.transpose() * KlM);
  const Matrix3d Dl = geometric ? Matrix3d(common + 0.5 * d_cross) : Matrix3d(Jl_inv.transpose() * KlM);

  out.tangent_aa.setZero();
  out.tangent_ab.setZero();
  out.tangent_ba.setZero();
  out.tangent_bb.setZero();
  out.tangent_aa.bottomRightCorner<3, 3>() = Dl * Jl_inv;
  out.tangent_ab.bottomRightCorner<3, 3>() = -Dl * Jr_inv;
  out.tangent_ba.bottomRightCorner<3, 3>() = -Dr * Jl_inv;
  out.tangent_bb.bottomRightCorner<3, 3>() = Dr * Jr_inv;

  // 4. Tangent of the stretch-shear part: material part L B^T C B plus the geometric part at fixed n.
  // d gamma / d(x_a, delta_a, x_b, delta_b) = [-P^T/L, hat(wa)/2, P^T/L, hat(wb)/2]; the products are written
  // block by block so that they stay small fixed-size kernels.
  const Matrix3d PtL = P.transpose() / L;
  const Matrix3d Ba = 0.5 * hat(wa);
  const Matrix3d Bb = 0.5 * hat(wb);
  const auto C = Cs.asDiagonal();
  const Matrix3d CP = L * (C * PtL);   // L C dgamma/dx_b
  const Matrix3d CBa = L * (C * Ba);
  const Matrix3d CBb = L * (C * Bb);
  const Matrix3d xx = PtL.transpose() * CP;
  const Matrix3d x_a = PtL.transpose() * CBa;  // (dgamma/dx_b)^T L C (dgamma/ddelta_a)
  const Matrix3d x_b = PtL.transpose() * CBb;
  const Matrix3d aa = Ba.transpose() * CBa;
  const Matrix3d ab = Ba.transpose() * CBb;
  const Matrix3d bb = Bb.transpose() * CBb;
  auto add = [](Matrix6d& m, const Matrix3d& tl, const Matrix3d& tr, const Matrix3d& bl, const Matrix3d& br) {
    m.topLeftCorner<3, 3>() += tl;
    m.topRightCorner<3, 3>() += tr;
    m.bottomLeftCorner<3, 3>() += bl;
    m.bottomRightCorner<3, 3>() += br;
  };
  add(out.tangent_aa, xx, -x_a, -x_a.transpose(), aa);
  add(out.tangent_ab, -xx, -x_b, x_a.transpose(), ab);
  add(out.tangent_ba, -xx, x_a, -x_b.transpose(), ab.transpose());
  add(out.tangent_bb, xx, x_b, x_b.transpose(), bb);
  if (!geometric) return out;
  const Matrix3d nh = hat(n);
  const Matrix3d Ra_nh = 0.5 * Ra * nh;
  const Matrix3d Rb_nh = 0.5 * Rb * nh;
  const Matrix3d nh_Ra = 0.5 * nh * Ra.transpose();
  const Matrix3d nh_Rb = 0.5 * nh * Rb.transpose();
  // rows x_a / x_b against delta_a / delta_b
  out.tangent_aa.block<3, 3>(0, 3) += Ra_nh;
  out.tangent_ab.block<3, 3>(0, 3) += Rb_nh;
  out.tangent_ba.block<3, 3>(0, 3) -= Ra_nh;
  out.tangent_bb.block<3, 3>(0, 3) -= Rb_nh;
  // rows delta_a / delta_b against x_a / x_b
  out.tangent_aa.block<3, 3>(3, 0) -= nh_Ra;
  out.tangent_ab.block<3, 3>(3, 0) += nh_Ra;
  out.tangent_ba.block<3, 3>(3, 0) -= nh_Rb;
  out.tangent_bb.block<3, 3>(3, 0) += nh_Rb;
  // rows delta against the same delta
  out.tangent_aa.block<3, 3>(3, 3) += 0.5 * L * nh * hat(wa);
  out.tangent_bb.block<3, 3>(3, 3) += 0.5 * L * nh * hat(wb);
  return out;
}

}  // namespace mcrsim
