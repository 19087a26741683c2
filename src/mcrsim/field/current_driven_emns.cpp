#include "mcrsim/field/current_driven_emns.hpp"

#include <cstdio>
#include <stdexcept>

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

bool CurrentDrivenEmns::in_workspace(const Eigen::Vector3d& p) const {
  return model_->in_workspace(rotation_.transpose() * (p - settings_.pose.position));
}

std::string CurrentDrivenEmns::describe_workspace() const {
  const std::string box = model_->describe_workspace();
  return box.empty() ? box : box + " in the eMNS frame";
}

namespace {
// F(m): the 3 x 5 map from a packed gradient to the force G m on a moment m.
Eigen::Matrix<double, 3, 5> force_map(const Eigen::Vector3d& m) {
  Eigen::Matrix<double, 3, 5> F;
  F << m.x(), m.y(), m.z(), 0.0, 0.0,  //
      0.0, m.x(), 0.0, m.y(), m.z(),   //
      -m.z(), 0.0, m.x(), -m.z(), m.y();
  return F;
}
}  // namespace

void CurrentDrivenEmns::command(const FieldCommand& c) {
  const Eigen::Vector3d wanted = settings_.control == ControlPoint::center ? settings_.center : c.magnet_position;
  Eigen::Vector3d q = rotation_.transpose() * (wanted - settings_.pose.position);
  report_ = CommandReport{};
  if (!model_->in_workspace(q)) {
    report_.outside_workspace = true;
    q = model_->nearest_in_workspace(q);
  }
  // The background (MPEM Offset) is there regardless of the currents, so the coils make up the rest.
  Eigen::Vector3d background;
  Eigen::Matrix3d background_gradient;
  model_->background_field(q, background, background_gradient);
  const Eigen::Vector3d b_local = rotation_.transpose() * c.field - background;
  if (!c.gradient && !c.force) {
    FieldActuation A;
    field_actuation(*model_, q, A);
    solution_ = solve_currents(A, b_local, Eigen::VectorXd(), settings_.max_current, settings_.saturation,
                               settings_.allocation);
  } else {
    FieldActuation A;
    GradientActuation G;
    actuation(*model_, q, A, G);
    const Eigen::Matrix3d R = rotation_;
    const Eigen::Index n = A.cols();
    Eigen::MatrixXd M;
    Eigen::VectorXd target, weights;
    if (c.gradient) {
      // World gradient -> model frame: G_local = R^T G R.
      const Eigen::Matrix3d g_local = R.transpose() * unpack_gradient(*c.gradient) * R;
      M.resize(8, n);
      M << A, G;
      target.resize(8);
      target << b_local, pack_gradient(g_local) - pack_gradient(background_gradient);
      weights.resize(8);
      weights << Eigen::Vector3d::Ones(), Eigen::VectorXd::Constant(5, settings_.gradient_weight);
    } else {
      const Eigen::Vector3d m_local = R.transpose() * c.magnet_moment;
      const double m_norm = m_local.norm();
      if (!(m_norm > 0.0)) throw std::invalid_argument("a force command needs a magnet on the instrument");
      const Eigen::Matrix<double, 3, 5> F = force_map(m_local);
      M.resize(6, n);
      M << A, F * G;
      target.resize(6);
      target << b_local, R.transpose() * *c.force - background_gradient * m_local;
      weights.resize(6);
      weights << Eigen::Vector3d::Ones(), Eigen::Vector3d::Constant(settings_.gradient_weight / m_norm);
    }
    solution_ = solve_currents(M, target, weights, settings_.max_current, settings_.saturation, settings_.allocation);
  }
  currents_ = solution_.currents;
  report_.saturated = solution_.is_saturated();
  report_.field_error = solution_.field_error;
  report_.gradient_error = solution_.gradient_error;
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
