#pragma once
// The ideal eMNS: the commanded field everywhere, no gradient (emns.type: uniform).
#include <stdexcept>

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
  using Emns::command;
  void command(const FieldCommand& c) override {
    if (c.gradient || c.force) {
      throw std::invalid_argument(
          "an ideal uniform field has no gradient: a gradient or force command needs emns type mpem or coils");
    }
    b_ = c.field;
  }
  std::string describe() const override { return "uniform"; }

 private:
  Eigen::Vector3d b_;
};

}  // namespace mcrsim
