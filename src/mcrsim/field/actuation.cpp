#include "mcrsim/field/actuation.hpp"

namespace mcrsim {

void ActuationModel::background_field(const Eigen::Vector3d& /*p*/, Eigen::Vector3d& b,
                                      Eigen::Matrix3d& gradient) const {
  b.setZero();
  gradient.setZero();
}

bool ActuationModel::coil_gradient_derivative(int /*coil*/, const Eigen::Vector3d& /*p*/,
                                              std::array<Eigen::Matrix3d, 3>& /*gradient_derivative*/) const {
  return false;
}

bool ActuationModel::in_workspace(const Eigen::Vector3d& /*p*/) const { return true; }

Eigen::Vector3d ActuationModel::workspace_center() const { return Eigen::Vector3d::Zero(); }

PackedGradient pack_gradient(const Eigen::Matrix3d& gradient) {
  PackedGradient g;
  g << gradient(0, 0), gradient(0, 1), gradient(0, 2), gradient(1, 1), gradient(1, 2);
  return g;
}

Eigen::Matrix3d unpack_gradient(const PackedGradient& g) {
  Eigen::Matrix3d m;
  m << g[0], g[1], g[2], g[1], g[3], g[4], g[2], g[4], -(g[0] + g[3]);
  return m;
}

void field_actuation(const ActuationModel& model, const Eigen::Vector3d& p, FieldActuation& field) {
  const int n = model.coil_count();
  if (field.cols() != n) field.resize(3, n);
  Eigen::Vector3d b;
  Eigen::Matrix3d g;
  for (int j = 0; j < n; ++j) {
    model.coil_field(j, p, b, g);
    field.col(j) = b;
  }
}

void actuation(const ActuationModel& model, const Eigen::Vector3d& p, FieldActuation& field,
               GradientActuation& gradient) {
  const int n = model.coil_count();
  if (field.cols() != n) field.resize(3, n);
  if (gradient.cols() != n) gradient.resize(5, n);
  Eigen::Vector3d b;
  Eigen::Matrix3d g;
  for (int j = 0; j < n; ++j) {
    model.coil_field(j, p, b, g);
    field.col(j) = b;
    gradient.col(j) = pack_gradient(g);
  }
}

void gradient_per_coil(const ActuationModel& model, const Eigen::Vector3d& p, std::vector<Eigen::Matrix3d>& gradients) {
  const auto n = static_cast<std::size_t>(model.coil_count());
  if (gradients.size() != n) gradients.resize(n);
  Eigen::Vector3d b;
  for (std::size_t j = 0; j < n; ++j) model.coil_field(static_cast<int>(j), p, b, gradients[j]);
}

FieldSample field_for_currents(const ActuationModel& model, const Eigen::Vector3d& p, const Eigen::VectorXd& currents) {
  FieldSample s;
  model.background_field(p, s.b, s.gradient);
  Eigen::Vector3d b;
  Eigen::Matrix3d g;
  const int n = model.coil_count();
  for (int j = 0; j < n && j < currents.size(); ++j) {
    if (currents[j] == 0.0) continue;
    model.coil_field(j, p, b, g);
    s.b += currents[j] * b;
    s.gradient += currents[j] * g;
  }
  return s;
}

}  // namespace mcrsim
