#include "mcrsim/field/dipole.hpp"

namespace mcrsim {

void dipole_field(const Eigen::Vector3d& c, const Eigen::Vector3d& r, Eigen::Vector3d& b, Eigen::Matrix3d& gradient,
                  std::array<Eigen::Matrix3d, 3>* gradient_derivative) {
  const double rho2 = r.squaredNorm();
  const double inv2 = 1.0 / rho2;
  const double inv3 = inv2 / std::sqrt(rho2);
  const double inv5 = inv3 * inv2;
  const double inv7 = inv5 * inv2;
  const double cr = c.dot(r);
  b = 3.0 * cr * inv5 * r - inv3 * c;
  // G_ij = 3 [(c_j r_i + c_i r_j + (c.r) d_ij) / rho^5 - 5 (c.r) r_i r_j / rho^7]
  gradient = 3.0 * inv5 * (r * c.transpose() + c * r.transpose() + cr * Eigen::Matrix3d::Identity()) -
             15.0 * cr * inv7 * (r * r.transpose());
  // Symmetric in exact arithmetic; contracted multiply-adds can round the two triangles differently.
  gradient = 0.5 * (gradient + gradient.transpose()).eval();
  if (gradient_derivative == nullptr) return;
  // d_k G_ij = 3 [(c_j d_ik + c_i d_jk + c_k d_ij) / rho^5
  //             - 5 ((c_j r_i + c_i r_j + (c.r) d_ij) r_k + c_k r_i r_j + (c.r)(d_ik r_j + r_i d_jk)) / rho^7
  //             + 35 (c.r) r_i r_j r_k / rho^9]   (fully symmetric in i, j, k)
  const double inv9 = inv7 * inv2;
  const Eigen::Matrix3d rr = r * r.transpose();
  const Eigen::Matrix3d sym = r * c.transpose() + c * r.transpose() + cr * Eigen::Matrix3d::Identity();
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
    const Eigen::Vector3d e = Eigen::Vector3d::Unit(k);
    d += inv5 * (e * c.transpose() + c * e.transpose() + c[k] * Eigen::Matrix3d::Identity());
    d -= 5.0 * inv7 * (sym * r[k] + c[k] * rr + cr * (e * r.transpose() + r * e.transpose()));
    d += 35.0 * cr * inv9 * r[k] * rr;
    (*gradient_derivative)[static_cast<std::size_t>(k)] = 3.0 * d;
  }
}

}  // namespace mcrsim
