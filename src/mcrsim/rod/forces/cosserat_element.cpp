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

// The part of d/dpsi [J^{-1}(psi) y] that is even in psi (the same for J_r and J_l), psi_y = psi . y:
//   c ((psi.y) I + psi y^T - 2 y psi^T) + (dc/theta) hat(psi)^2 y psi^T.
MCRSIM_ALWAYS_INLINE lanes::M3 even(const lanes::Lanes4& psi, double psi2, const so3::LogJacobianCoefficients& coef,
                                    const lanes::Lanes4& y, double psi_y) {
  using namespace lanes;
  return coef.c * (identity(psi_y) + outer(psi, y) - outer(2.0 * y, psi)) +
         outer(coef.dc_over_theta * (psi_y * psi - psi2 * y), psi);
}

}  // namespace

using Eigen::Vector3d;

// Flattened: relative_rotation() is inlined into one body. The arithmetic is in four-lane 3-vectors and 3x3 blocks
// (lanes.hpp): one register per vector or column. The formulas are those of the plain twin
// (cosserat_element_reference.cpp), which derives them; the blocks are its 12x12 products written out.
MCRSIM_KERNEL double add_cosserat_element(const Vector3d& xa, const Eigen::Quaternion<double>& qa, const Vector3d& xb,
                                          const Eigen::Quaternion<double>& qb, const ElementProperties& element,
                                          Vector6d& ga, Vector6d& gb, const ElementBlocks* full,
                                          const ElementBlocks* material) {
  using namespace lanes;
  const double L = element.rest_length;
  const double inv_L = 1.0 / L;
  const M3 Ra = rotation(qa);
  const M3 RaT = transpose(Ra);

  // 1. The relative pose and its logarithm: psi = L kappa, v = J_l^{-1}(psi) p = L (gamma + e1).
  const RelativeRotation relative = relative_rotation(qa, qb);
  const so3::LogJacobianCoefficients& coef = relative.coef;
  const Lanes4 psi = load3(relative.psi);
  const Lanes4 p = RaT * (load3(xb) - load3(xa));
  const Lanes4 psi_x_p = cross(psi, p);
  const Lanes4 v = p - 0.5 * psi_x_p + coef.c * cross(psi, psi_x_p);
  const Lanes4 gamma = inv_L * v - Lanes4{1.0, 0.0, 0.0, 0.0};
  const Lanes4 Kl = load3(element.bend_twist_stiffness) * inv_L;  // diagonal of K / L
  const Lanes4 Cl = load3(element.stretch_shear_stiffness) * inv_L;
  const Lanes4 m = Kl * psi;        // K kappa
  const Lanes4 n = L * Cl * gamma;  // C gamma
  double energy = 0.5 * dot(psi, m) + 0.5 * L * dot(gamma, n);

  // 2. Gradient: f = J_r^{-1} n, mu = m + M^T n with M^T n = -p x n / 2 + c grad q + (dc/theta) q psi,
  //    q = (psi.p)(psi.n) - theta^2 (p.n) (reference: phi = n^T J_l^{-1}(psi) p).
  const Lanes4 psi_x_n = cross(psi, n);
  const Lanes4 f = n + 0.5 * psi_x_n + coef.c * cross(psi, psi_x_n);
  const double psi2 = dot(psi, psi);
  const double psi_p = dot(psi, p);
  const double psi_n = dot(psi, n);
  const double pn = dot(p, n);
  const double q = psi_p * psi_n - psi2 * pn;
  const Lanes4 grad_q = psi_n * p + psi_p * n - (2.0 * pn) * psi;
  const Lanes4 mu = m - 0.5 * cross(p, n) + coef.c * grad_q + (coef.dc_over_theta * q) * psi;
  const Lanes4 psi_x_mu = cross(psi, mu);
  const Lanes4 psi_psi_mu = cross(psi, psi_x_mu);
  const Lanes4 Jr_mu = mu + 0.5 * psi_x_mu + coef.c * psi_psi_mu;
  const Lanes4 Jl_mu = mu - 0.5 * psi_x_mu + coef.c * psi_psi_mu;
  const Lanes4 Ra_f = Ra * f;
  add_halves(ga, -Ra_f, -cross(p, f) - Jr_mu);
  add_halves(gb, Ra_f, Jl_mu);
  if (!full && !material) return energy;

  // 3. Strain Jacobian blocks: d psi = [0, -J_l^{-1}, 0, J_r^{-1}], d v = [-A, E, A, F] with A = J_l^{-1} R_a^T,
  //    E = J_l^{-1} hat(p) - M J_l^{-1}, F = M J_r^{-1}, M = hat(p)/2 + even(p).
  const M3 h = hat(psi);
  const M3 h2 = outer(psi, psi) - identity(psi2);  // hat(psi)^2
  const M3 Jr_inv = identity(1.0) + 0.5 * h + coef.c * h2;
  const M3 Jl_inv = identity(1.0) - 0.5 * h + coef.c * h2;
  const M3 ph = hat(p);
  const M3 M = 0.5 * ph + even(psi, psi2, coef, p, psi_p);
  const M3 A = Jl_inv * RaT;
  const M3 E = Jl_inv * ph - M * Jl_inv;
  const M3 F = M * Jr_inv;
  const M3 CA = scale_rows(Cl, A);
  const M3 CE = scale_rows(Cl, E);
  const M3 CF = scale_rows(Cl, F);
  const M3 AT = transpose(A);
  const M3 ET = transpose(E);
  const M3 FT = transpose(F);
  const M3 xx = AT * CA;
  const M3 xe = AT * CE;
  const M3 xf = AT * CF;
  const M3 xeT = transpose(xe);
  const M3 xfT = transpose(xf);
  const M3 ee = ET * CE;
  const M3 ef = ET * CF;
  const M3 efT = transpose(ef);
  const M3 ff = FT * CF;
  // Bending, material part: J^{-T} (K/L) J^{-1}, with J_l^{-T} = J_r^{-1} and J_r^{-T} = J_l^{-1}.
  const M3 KJl = scale_rows(Kl, Jl_inv);
  const M3 KJr = scale_rows(Kl, Jr_inv);
  const M3 k_aa = Jr_inv * KJl;
  const M3 k_ab = -(Jr_inv * KJr);
  const M3 k_ba = -(Jl_inv * KJl);
  const M3 k_bb = Jl_inv * KJr;

  if (material) {
    put(*material, {xx, -xe, -xeT, k_aa + ee}, {-xx, -xf, xeT, k_ab + ef}, {-xx, xe, -xfT, k_ba + efT},
        {xx, xf, xfT, k_bb + ff});
  }
  if (!full) return energy;

  // 4. Geometric stiffness at fixed m and n (the reference's G_xa, G_delta_a, G_delta_b written per block).
  const M3 nh = hat(n);
  const M3 fh = hat(f);
  const M3 muh = hat(mu);
  const M3 Fn = -0.5 * nh + even(psi, psi2, coef, n, psi_n);  // d(J_r^{-1} n)/d psi
  const M3 even_mu = even(psi, psi2, coef, mu, dot(psi, mu));
  const M3 Fmu = even_mu - 0.5 * muh;  // d(J_r^{-1} mu)/d psi
  const M3 Gmu = even_mu + 0.5 * muh;  // d(J_l^{-1} mu)/d psi
  const double k = so3::log_jacobian_third_squared(psi2);
  const M3 H = coef.c * (outer(p, n) + outer(n, p) - identity(2.0 * pn)) +
               coef.dc_over_theta * (outer(grad_q, psi) + outer(psi, grad_q)) + identity(q * coef.dc_over_theta) +
               outer((q * k) * psi, psi);
  const M3 FnT = transpose(Fn);
  const M3 Ra_Fn = Ra * Fn;
  const M3 W = Ra_Fn * Jl_inv + Ra * fh;   // (x_a, delta_a)
  const M3 V = -(Ra_Fn * Jr_inv);          // (x_a, delta_b)
  const M3 S = (Jr_inv * FnT - fh) * RaT;  // (delta_a, x_a)
  const M3 U = Jl_inv * (FnT * RaT);       // (delta_b, x_b)
  const M3 Q = ph * Fn + Fmu;
  const M3 FnT_ph = FnT * ph;
  const M3 H_Jl = H * Jl_inv;
  const M3 H_Jr = H * Jr_inv;
  const M3 g_aa = fh * ph + Q * Jl_inv + Jr_inv * (H_Jl - FnT_ph);
  const M3 g_ab = -(Q * Jr_inv + Jr_inv * H_Jr);
  const M3 g_ba = Jl_inv * (FnT_ph - H_Jl) - Gmu * Jl_inv;
  const M3 g_bb = Gmu * Jr_inv + Jl_inv * H_Jr;
  put(*full, {xx, W - xe, S - xeT, k_aa + ee + g_aa}, {-xx, V - xf, xeT - S, k_ab + ef + g_ab},
      {-xx, xe - W, -xfT - U, k_ba + efT + g_ba}, {xx, xf - V, xfT + U, k_bb + ff + g_bb});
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
