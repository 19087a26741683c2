#include "mcrsim/rod/forces/cosserat_element.hpp"

#include <cmath>

#include "mcrsim/core/kernel.hpp"
#include "mcrsim/core/lanes.hpp"
#include "mcrsim/core/so3.hpp"

namespace mcrsim {

namespace {

// The element's four 6x6 blocks, each from its four 3x3 blocks, into `out` (added, or written, see ElementBlocks).
MCRSIM_ALWAYS_INLINE void put(const ElementBlocks& out, const lanes::M3 (&aa)[4], const lanes::M3 (&ab)[4],
                              const lanes::M3 (&ba)[4], const lanes::M3 (&bb)[4]) {
  lanes::add_blocks(*out.aa, aa[0], aa[1], aa[2], aa[3]);
  if (out.overwrite) {
    lanes::set_blocks(*out.ab, ab[0], ab[1], ab[2], ab[3]);
    lanes::set_blocks(*out.ba, ba[0], ba[1], ba[2], ba[3]);
    lanes::set_blocks(*out.bb, bb[0], bb[1], bb[2], bb[3]);
  } else {
    lanes::add_blocks(*out.ab, ab[0], ab[1], ab[2], ab[3]);
    lanes::add_blocks(*out.ba, ba[0], ba[1], ba[2], ba[3]);
    lanes::add_blocks(*out.bb, bb[0], bb[1], bb[2], bb[3]);
  }
}

}  // namespace

using Eigen::Vector3d;

// Flattened: relative_rotation() is inlined into one body. The arithmetic is in four-lane 3-vectors and 3x3 blocks
// (lanes.hpp): one register per vector or column.
MCRSIM_KERNEL double add_cosserat_element(const Vector3d& xa, const Eigen::Quaternion<double>& qa, const Vector3d& xb,
                                          const Eigen::Quaternion<double>& qb, const ElementProperties& element,
                                          Vector6d& ga, Vector6d& gb, const ElementBlocks* full,
                                          const ElementBlocks* material) {
  using namespace lanes;
  const double L = element.rest_length;
  const double inv_L = 1.0 / L;
  const M3 Ra = rotation(qa);
  const M3 Rb = rotation(qb);

  // 1. Curvature and twist from the relative rotation.
  const RelativeRotation relative = relative_rotation(qa, qb);
  const so3::LogJacobianCoefficients& coef = relative.coef;
  const Lanes4 psi = load3(relative.psi);
  const Lanes4 Kl = load3(element.bend_twist_stiffness) * inv_L;  // diagonal of K / L
  const Lanes4 moment = Kl * psi;                                 // K kappa
  const Lanes4 psi_x_m = cross(psi, moment);
  const Lanes4 w = cross(psi, psi_x_m);
  // J_r^{-T} m and J_l^{-T} m: the moment pulled back onto each node's rotation increment.
  const Lanes4 Fr = moment - 0.5 * psi_x_m + coef.c * w;
  const Lanes4 Fl = moment + 0.5 * psi_x_m + coef.c * w;
  const double psi_m = dot(psi, moment);
  double energy = 0.5 * psi_m;

  // 2. Stretch and shear in the mean of the two node frames.
  const Lanes4 d = load3(xb) - load3(xa);
  const Lanes4 wa = (transpose(Ra) * d) * inv_L;
  const Lanes4 wb = (transpose(Rb) * d) * inv_L;
  const Lanes4 gamma = 0.5 * (wa + wb) - Lanes4{1.0, 0.0, 0.0, 0.0};
  const Lanes4 C = load3(element.stretch_shear_stiffness);
  const Lanes4 n = C * gamma;
  const M3 P = 0.5 * (Ra + Rb);
  energy += 0.5 * L * dot(gamma, n);
  const Lanes4 Pn = P * n;
  add_halves(ga, -Pn, -(Fl + 0.5 * L * cross(wa, n)));
  add_halves(gb, Pn, Fr - 0.5 * L * cross(wb, n));
  if (!full && !material) return energy;

  // 3. Tangent of the bending part: D = d(J^{-T} K psi / L)/d psi, then the chain rule through
  //    d psi / d delta_b = J_r^{-1}, d psi / d delta_a = -J_l^{-1}. Note J_r^{-T} = J_l^{-1}.
  const double psi2 = dot(psi, psi);
  const M3 h = hat(psi);
  const M3 h2 = outer(psi, psi) - identity(psi2);  // hat(psi)^2
  const M3 Jr_inv = identity(1.0) + 0.5 * h + coef.c * h2;
  const M3 Jl_inv = identity(1.0) - 0.5 * h + coef.c * h2;

  // 4. Tangent of the stretch-shear part: material part L B^T C B (the same in both tangents), with
  // d gamma / d(x_a, delta_a, x_b, delta_b) = [-P^T/L, hat(wa)/2, P^T/L, hat(wb)/2] and hat(w)^T = -hat(w).
  const M3 P_L = inv_L * P;                   // (dgamma/dx_b)^T
  const M3 CP = scale_rows(C, transpose(P));  // L C dgamma/dx_b
  const M3 Ba = hat(0.5 * wa);
  const M3 Bb = hat(0.5 * wb);
  const M3 CBa = L * scale_rows(C, Ba);  // L C dgamma/ddelta_a
  const M3 CBb = L * scale_rows(C, Bb);
  const M3 xx = P_L * CP;
  const M3 x_a = P_L * CBa;  // (dgamma/dx_b)^T L C (dgamma/ddelta_a)
  const M3 x_b = P_L * CBb;
  const M3 aa = -(Ba * CBa);
  const M3 ab = -(Ba * CBb);
  const M3 bb = -(Bb * CBb);
  const M3 x_aT = transpose(x_a);
  const M3 x_bT = transpose(x_b);
  const M3 abT = transpose(ab);

  if (material) {
    // Material part of the bending tangent: the moment's change through psi only, J^{-T} (K/L) J^{-1}.
    const M3 Dr = scale_columns(Jl_inv, Kl);  // J_r^{-T} K/L
    const M3 Dl = scale_columns(Jr_inv, Kl);  // J_l^{-T} K/L
    put(*material, {xx, -x_a, -x_aT, Dl * Jl_inv + aa}, {-xx, -x_b, x_aT, ab - Dl * Jr_inv},
        {-xx, x_a, -x_bT, abT - Dr * Jl_inv}, {xx, x_b, x_bT, Dr * Jr_inv + bb});
  }
  if (!full) return energy;

  // Exact bending tangent (material plus geometric).
  const M3 KlM = diagonal(Kl);
  const M3 dw = outer(psi, 2.0 * moment) + identity(psi_m) - psi2 * KlM - 2.0 * outer(moment, psi);
  const M3 common = KlM + outer(coef.dc_over_theta * w, psi) + coef.c * dw;
  const M3 d_cross = scale_columns(h, Kl) - hat(moment);  // d(psi x m)/d psi
  const M3 Dr = common - 0.5 * d_cross;
  const M3 Dl = common + 0.5 * d_cross;

  // Geometric part of the stretch-shear tangent at fixed n.
  const M3 nh = hat(n);
  const M3 Ra_nh = 0.5 * (Ra * nh);
  const M3 Rb_nh = 0.5 * (Rb * nh);
  const M3 nh_Ra = transpose(Ra_nh);  // (R nh)^T = -nh R^T: the sign is folded in below
  const M3 nh_Rb = transpose(Rb_nh);
  // hat(n) hat(w) = w n^T - (n . w) I
  const M3 nh_wa = outer(wa, n) - identity(dot(n, wa));
  const M3 nh_wb = outer(wb, n) - identity(dot(n, wb));
  put(*full, {xx, Ra_nh - x_a, nh_Ra - x_aT, Dl * Jl_inv + aa + (0.5 * L) * nh_wa},
      {-xx, Rb_nh - x_b, x_aT - nh_Ra, ab - Dl * Jr_inv}, {-xx, x_a - Ra_nh, nh_Rb - x_bT, abT - Dr * Jl_inv},
      {xx, x_b - Rb_nh, x_bT - nh_Rb, Dr * Jr_inv + bb + (0.5 * L) * nh_wb});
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
