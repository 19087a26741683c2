#pragma once
// Shared helpers of the field tests.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <string>
#include "shared_data.hpp"

namespace mcrsim::test {

inline std::string navion_file(const std::string& name) {
  return (test::shared_dir() / "data" / "navion" / name).string();
}
inline bool have_file(const std::string& path) { return std::filesystem::exists(path); }

// Central-difference Jacobian of a vector function of a point.
inline Eigen::Matrix3d jacobian_by_differences(const std::function<Eigen::Vector3d(const Eigen::Vector3d&)>& f,
                                               const Eigen::Vector3d& p, double h) {
  Eigen::Matrix3d J;
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(k);
    J.col(k) = (f(p + e) - f(p - e)) / (2.0 * h);
  }
  return J;
}

}  // namespace mcrsim::test
