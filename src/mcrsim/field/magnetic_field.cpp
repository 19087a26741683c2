#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

std::array<Eigen::Matrix3d, 3> MagneticField::gradient_derivative_by_differences(const Eigen::Vector3d& p,
                                                                                 double step) const {
  std::array<Eigen::Matrix3d, 3> d;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d e = Eigen::Vector3d::Zero();
    e[k] = step;
    d[static_cast<std::size_t>(k)] = (sample(p + e).gradient - sample(p - e).gradient) / (2.0 * step);
  }
  return d;
}

}  // namespace mcrsim
