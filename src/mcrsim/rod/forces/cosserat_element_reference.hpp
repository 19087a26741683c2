#pragma once
// The plain twin of the rod element kernel (cosserat_element.hpp): the same energy, gradient and tangents, written
// straight from the formulas in Eigen, with the element's strain Jacobian B as one 6x12 matrix. It is slow and
// it is not used by the solver; tests compare the four-lane kernel with it (tests/rod/test_reference_kernels.cpp).
//   U = L/2 (kappa^T K kappa + gamma^T C gamma),   L [kappa; gamma + e1] = log_SE(3)(H_a^{-1} H_b),
//   i.e. kappa = psi / L, psi = log(R_a^T R_b), gamma = J_l^{-1}(psi) R_a^T (x_b - x_a) / L - e1;
//   increments [x_a, delta_a, x_b, delta_b], R <- R exp(hat(delta)).
#include "mcrsim/rod/forces/cosserat_element.hpp"

namespace mcrsim {

ElementForces cosserat_element_reference(const Eigen::Vector3d& xa, const Eigen::Quaterniond& qa,
                                         const Eigen::Vector3d& xb, const Eigen::Quaterniond& qb,
                                         const ElementProperties& element, Tangent tangent);

}  // namespace mcrsim
