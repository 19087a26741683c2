#pragma once
// Field of a point dipole, b = (mu0 / 4 pi) (3 (m.r) r / rho^5 - m / rho^3), with its gradient and the derivative of
// the gradient in closed form. Used by permanent magnets and by dipole-only MPEM sources.
#include <Eigen/Core>
#include <array>

namespace mcrsim {

inline constexpr double kVacuumPermeability = 1.25663706212e-6;  // mu0, N/A^2

// `c` = mu0 m / (4 pi) (T m^3), `r` = p - dipole position. Fills b, G(i,j) = d b_i / d p_j and, when
// `gradient_derivative` is given, its k-th entry = d G / d p_k. Requires r != 0.
void dipole_field(const Eigen::Vector3d& c, const Eigen::Vector3d& r, Eigen::Vector3d& b, Eigen::Matrix3d& gradient,
                  std::array<Eigen::Matrix3d, 3>* gradient_derivative = nullptr);

}  // namespace mcrsim
