#include "mcrsim/rod/forces/cosserat_element.hpp"

#include <cmath>

#include "mcrsim/core/kernel.hpp"
#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;
using so3::hat;

namespace {

// atan2(s, w) for s, w >= 0. Below s/w = 0.05 (relative rotations under 0.1 rad: most elements and most
// per-step node rotations) the arctangent's series to x^15, accurate to rounding there (the first omitted term is
// below 1e-22 of the sum), instead of a libm call.
double half_angle(double s, double w) {
  if (s < 0.05 * w) {
    const double x = s / w;
    const double x2 = x * x;
    return x * (1.0 - x2 * (1.0 / 3.0 - x2 * (1.0 / 5.0 - x2 * (1.0 / 7.0 - x2 * (1.0 / 9.0 - x2 * (1.0 / 11.0 -
                x2 * (1.0 / 13.0 - x2 / 15.0)))))));
  }
  return std::atan2(s, w);
}

}  // namespace

RelativeRotation relative_rotation(const Eigen::Quaterniond& qa, const Eigen::Quaterniond& qb, bool coefficients) {
  Eigen::Quaterniond q = qa.conjugate() * qb;
  if (q.w() < 0.0) q.coeffs() = -q.coeffs();  // shortest rotation
  const Vector3d u = q.vec();
  const double s = u.norm();  // |q| sin(theta/2)
  const double theta = 2.0 * half_angle(s, q.w());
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

namespace {

// m.block(r, c) += a, for the four blocks of an element at once.
template <int R, int C>
void add_all(const ElementBlocks& b, const Matrix3d& aa, const Matrix3d& ab, const Matrix3d& ba, const Matrix3d& bb) {
  b.aa->template block<3, 3>(R, C) += aa;
  b.ab->template block<3, 3>(R, C) += ab;
  b.ba->template block<3, 3>(R, C) += ba;
  b.bb->template block<3, 3>(R, C) += bb;
}

}  // namespace

// Flattened: the small fixed-size Eigen kernels are inlined into one body (the same operations, in the same order).
MCRSIM_KERNEL double add_cosserat_element(const Vector3d& xa, const Eigen::Quaternion<double>& qa, const Vector3d& xb,
                            const Eigen::Quaternion<double>& qb, const ElementProperties& element, Vector6d& ga,
                            Vector6d& gb, const ElementBlocks* full, const ElementBlocks* material) {
  const double L = element.rest_length;
  const Matrix3d Ra = qa.toRotationMatrix();
  const Matrix3d Rb = qb.toRotationMatrix();

  // 1. Curvature and twist from the relative rotation.
  const RelativeRotation relative = relative_rotation(qa, qb);
  const Vector3d& psi = relative.psi;
  const so3::LogJacobianCoefficients& coef = relative.coef;
  const Vector3d Kl = element.bend_twist_stiffness / L;  // diagonal of K / L
  const Vector3d moment = Kl.cwiseProduct(psi);         // K kappa
  const Vector3d psi_x_m = psi.cross(moment);
  const Vector3d w = psi.cross(psi_x_m);
  // J_r^{-T} m and J_l^{-T} m: the moment pulled back onto each node's rotation increment.
  const Vector3d Fr = moment - 0.5 * psi_x_m + coef.c * w;
  const Vector3d Fl = moment + 0.5 * psi_x_m + coef.c * w;
  double energy = 0.5 * psi.dot(moment);

  // 2. Stretch and shear in the mean of the two node frames.
  const Vector3d d = xb - xa;
  const Vector3d wa = Ra.transpose() * d / L;
  const Vector3d wb = Rb.transpose() * d / L;
  const Vector3d gamma = 0.5 * (wa + wb) - Vector3d::UnitX();
  const Vector3d& Cs = element.stretch_shear_stiffness;
  const Vector3d n = Cs.cwiseProduct(gamma);
  const Matrix3d P = 0.5 * (Ra + Rb);
  energy += 0.5 * L * gamma.dot(n);
  const Vector3d Pn = P * n;
  ga.head<3>() -= Pn;
  gb.head<3>() += Pn;
  ga.tail<3>() -= Fl + 0.5 * L * wa.cross(n);
  gb.tail<3>() += Fr - 0.5 * L * wb.cross(n);
  if (!full && !material) return energy;

  // 3. Tangent of the bending part: D = d(J^{-T} K psi / L)/d psi, then the chain rule through
  //    d psi / d delta_b = J_r^{-1}, d psi / d delta_a = -J_l^{-1}. Note J_r^{-T} = J_l^{-1}.
  const Matrix3d h = hat(psi);
  const Matrix3d h2 = psi * psi.transpose() - psi.squaredNorm() * Matrix3d::Identity();  // hat(psi)^2
  const Matrix3d Jr_inv = Matrix3d::Identity() + 0.5 * h + coef.c * h2;
  const Matrix3d Jl_inv = Matrix3d::Identity() - 0.5 * h + coef.c * h2;
  const auto KlM = Kl.asDiagonal();

  // 4. Tangent of the stretch-shear part: material part L B^T C B (the same in both tangents).
  // d gamma / d(x_a, delta_a, x_b, delta_b) = [-P^T/L, hat(wa)/2, P^T/L, hat(wb)/2]; the products are written
  // block by block so that they stay small fixed-size kernels.
  const Matrix3d PtL = P.transpose() / L;
  const Matrix3d Ba = 0.5 * hat(wa);
  const Matrix3d Bb = 0.5 * hat(wb);
  const auto C = Cs.asDiagonal();
  const Matrix3d CP = L * (C * PtL);  // L C dgamma/dx_b
  const Matrix3d CBa = L * (C * Ba);
  const Matrix3d CBb = L * (C * Bb);
  const Matrix3d xx = PtL.transpose() * CP;
  const Matrix3d x_a = PtL.transpose() * CBa;  // (dgamma/dx_b)^T L C (dgamma/ddelta_a)
  const Matrix3d x_b = PtL.transpose() * CBb;
  const Matrix3d aa = Ba.transpose() * CBa;
  const Matrix3d ab = Ba.transpose() * CBb;
  const Matrix3d bb = Bb.transpose() * CBb;
  const Matrix3d x_aT = x_a.transpose();
  const Matrix3d x_bT = x_b.transpose();
  const Matrix3d abT = ab.transpose();

  if (material) {
    // Material part of the bending tangent: the moment's change through psi only, J^{-T} (K/L) J^{-1}.
    const Matrix3d Dr = Jl_inv * KlM;  // J_r^{-T} K/L
    const Matrix3d Dl = Jr_inv * KlM;  // J_l^{-T} K/L
    const Matrix3d DlJr = Dl * Jr_inv;
    const Matrix3d DrJl = Dr * Jl_inv;
    const ElementBlocks& m = *material;
    add_all<0, 0>(m, xx, -xx, -xx, xx);
    add_all<0, 3>(m, -x_a, -x_b, x_a, x_b);
    add_all<3, 0>(m, -x_aT, x_aT, -x_bT, x_bT);
    add_all<3, 3>(m, Dl * Jl_inv + aa, ab - DlJr, abT - DrJl, Dr * Jr_inv + bb);
  }
  if (!full) return energy;

  // Exact bending tangent (material plus geometric).
  const Vector3d pK = KlM * psi;  // = moment
  const Matrix3d dw = psi * (moment.transpose() + pK.transpose()) + psi.dot(moment) * Matrix3d::Identity() -
                      psi.squaredNorm() * Matrix3d(KlM) - 2.0 * moment * psi.transpose();
  const Matrix3d common = Matrix3d(KlM) + coef.dc_over_theta * w * psi.transpose() + coef.c * dw;
  const Matrix3d d_cross = -hat(moment) + h * KlM;  // d(psi x m)/d psi
  const Matrix3d Dr = common - 0.5 * d_cross;
  const Matrix3d Dl = common + 0.5 * d_cross;

  // Geometric part of the stretch-shear tangent at fixed n.
  const Matrix3d nh = hat(n);
  const Matrix3d Ra_nh = 0.5 * Ra * nh;
  const Matrix3d Rb_nh = 0.5 * Rb * nh;
  const Matrix3d nh_Ra = Ra_nh.transpose();  // (R nh)^T = -nh R^T: the sign is folded in below
  const Matrix3d nh_Rb = Rb_nh.transpose();
  const ElementBlocks& f = *full;
  add_all<0, 0>(f, xx, -xx, -xx, xx);
  // rows x_a / x_b against delta_a / delta_b
  add_all<0, 3>(f, Ra_nh - x_a, Rb_nh - x_b, x_a - Ra_nh, x_b - Rb_nh);
  // rows delta_a / delta_b against x_a / x_b; 0.5 nh R^T = -(0.5 R nh)^T
  add_all<3, 0>(f, nh_Ra - x_aT, x_aT - nh_Ra, nh_Rb - x_bT, x_bT - nh_Rb);
  // rows delta against delta
  // hat(n) hat(w) = w n^T - (n . w) I
  const Matrix3d nh_wa = wa * n.transpose() - n.dot(wa) * Matrix3d::Identity();
  const Matrix3d nh_wb = wb * n.transpose() - n.dot(wb) * Matrix3d::Identity();
  add_all<3, 3>(f, Dl * Jl_inv + aa + 0.5 * L * nh_wa, ab - Dl * Jr_inv, abT - Dr * Jl_inv,
                Dr * Jr_inv + bb + 0.5 * L * nh_wb);
  return energy;
}

ElementForces cosserat_element(const Vector3d& xa, const Eigen::Quaterniond& qa, const Vector3d& xb,
                               const Eigen::Quaterniond& qb, const ElementProperties& element, Tangent tangent) {
  ElementForces out;
  out.tangent_aa.setZero();
  out.tangent_ab.setZero();
  out.tangent_ba.setZero();
  out.tangent_bb.setZero();
  const ElementBlocks blocks{&out.tangent_aa, &out.tangent_ab, &out.tangent_ba, &out.tangent_bb};
  out.energy = add_cosserat_element(xa, qa, xb, qb, element, out.gradient_a, out.gradient_b,
                                    tangent == Tangent::full ? &blocks : nullptr,
                                    tangent == Tangent::material ? &blocks : nullptr);
  return out;
}

}  // namespace mcrsim
