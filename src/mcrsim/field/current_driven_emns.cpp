#include "mcrsim/field/current_driven_emns.hpp"

#include <cstdio>

namespace mcrsim {

CurrentDrivenEmns::CurrentDrivenEmns(std::shared_ptr<const ActuationModel> model, EmnsSettings settings)
    : model_(std::move(model)),
      settings_(std::move(settings)),
      rotation_(settings_.pose.orientation.toRotationMatrix()),
      currents_(Eigen::VectorXd::Zero(model_->coil_count())) {}

FieldSample CurrentDrivenEmns::sample(const Eigen::Vector3d& p, bool with_gradient_derivative) const {
  const Eigen::Vector3d q = rotation_.transpose() * (p - settings_.pose.position);
  if (!model_->in_workspace(q)) warnings_.fetch_add(1, std::memory_order_relaxed);
  const FieldSample local = field_for_currents(*model_, q, currents_);
  FieldSample s;
  s.b = rotation_ * local.b;
  s.gradient = rotation_ * local.gradient * rotation_.transpose();
  if (!with_gradient_derivative) return s;

  std::array<Eigen::Matrix3d, 3> local_derivative{Eigen::Matrix3d::Zero(), Eigen::Matrix3d::Zero(),
                                                  Eigen::Matrix3d::Zero()};
  std::array<Eigen::Matrix3d, 3> coil_derivative;
  bool closed_form = true;
  for (int j = 0; j < model_->coil_count() && closed_form; ++j) {
    if (currents_[j] == 0.0) continue;
    closed_form = model_->coil_gradient_derivative(j, q, coil_derivative);
    for (std::size_t k = 0; k < 3 && closed_form; ++k) local_derivative[k] += currents_[j] * coil_derivative[k];
  }
  if (!closed_form) {
    // Central differences of the model's exact gradient, in the model frame so that they do not count as
    // workspace evaluations; 10 um is far below every length scale of an eMNS (cm) and far above rounding.
    const double h = 1e-5;
    for (std::size_t m = 0; m < 3; ++m) {
      const Eigen::Vector3d e = h * Eigen::Vector3d::Unit(static_cast<Eigen::Index>(m));
      local_derivative[m] = (field_for_currents(*model_, q + e, currents_).gradient -
                             field_for_currents(*model_, q - e, currents_).gradient) /
                            (2.0 * h);
    }
  }
  // p_model = R^T (p - t): d/dp_k = sum_m R(k, m) d/dq_m, and G_world = R G R^T.
  for (int k = 0; k < 3; ++k) {
    Eigen::Matrix3d d = Eigen::Matrix3d::Zero();
    for (int m = 0; m < 3; ++m) d += rotation_(k, m) * local_derivative[static_cast<std::size_t>(m)];
    s.gradient_derivative[static_cast<std::size_t>(k)] = rotation_ * d * rotation_.transpose();
  }
  return s;
}

FieldActuation CurrentDrivenEmns::world_field_actuation(const Eigen::Vector3d& p) const {
  const Eigen::Vector3d q = rotation_.transpose() * (p - settings_.pose.position);
  FieldActuation A;
  field_actuation(*model_, q, A);
  return rotation_ * A;
}

void CurrentDrivenEmns::command(const Eigen::Vector3d& b_desired, const Eigen::Vector3d& distal_magnet) {
  const Eigen::Vector3d target = settings_.control == ControlPoint::center ? settings_.center : distal_magnet;
  const Eigen::Vector3d q = rotation_.transpose() * (target - settings_.pose.position);
  FieldActuation A;
  field_actuation(*model_, q, A);
  // The background (MPEM Offset) is there regardless of the currents, so the coils make up the rest.
  Eigen::Vector3d background;
  Eigen::Matrix3d background_gradient;
  model_->background_field(q, background, background_gradient);
  const Eigen::Vector3d b_local = rotation_.transpose() * b_desired - background;
  solution_ = currents_for_field(A, b_local, settings_.max_current, settings_.saturation);
  currents_ = solution_.currents;
  if (solution_.is_saturated()) ++saturated_commands_;
}

void CurrentDrivenEmns::set_currents(const Eigen::VectorXd& currents) {
  currents_ = Eigen::VectorXd::Zero(model_->coil_count());
  currents_.head(std::min(currents_.size(), currents.size())) =
      currents.head(std::min(currents_.size(), currents.size()));
}

std::string CurrentDrivenEmns::describe() const {
  std::string text = model_->describe();
  text +=
      settings_.control == ControlPoint::center ? ", currents solved at the centre" : ", currents solved at the magnet";
  if (settings_.max_current.size() > 0 && settings_.max_current.allFinite()) {
    char buffer[64];
    std::snprintf(buffer, sizeof buffer, ", limit %.3g A", settings_.max_current.maxCoeff());
    text += buffer;
  }
  return text;
}

}  // namespace mcrsim
