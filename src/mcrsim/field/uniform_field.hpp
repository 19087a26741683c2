#pragma once
// The ideal eMNS: the commanded field everywhere, no gradient (emns.type: uniform).
#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

class UniformField final : public Emns {
 public:
  explicit UniformField(const Eigen::Vector3d& b = Eigen::Vector3d::Zero()) : b_(b) {}
  FieldSample sample(const Eigen::Vector3d& /*p*/, bool /*with_gradient_derivative*/ = false) const override {
    FieldSample s;
    s.b = b_;
    return s;
  }
  void command(const Eigen::Vector3d& b_desired, const Eigen::Vector3d& /*distal_magnet*/) override { b_ = b_desired; }
  std::string describe() const override { return "uniform"; }

 private:
  Eigen::Vector3d b_;
};

}  // namespace mcrsim
