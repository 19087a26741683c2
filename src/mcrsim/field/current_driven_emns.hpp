#pragma once
// An eMNS driven by coil currents (emns.type: mpem | coils): a linear actuation model placed in the world by a pose,
// the backward model turning each command into currents, and the forward field of those currents at every point.
#include <atomic>
#include <memory>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/actuation.hpp"
#include "mcrsim/field/currents.hpp"
#include "mcrsim/field/magnetic_field.hpp"

namespace mcrsim {

// Where the commanded field is solved for: once at the workspace centre p0 (the paper; every magnet then feels
// the real, non-uniform field of those currents) or at the distal magnet (the reference code).
enum class ControlPoint { center, magnet };

struct EmnsSettings {
  Pose pose;  // model (eMNS) frame in the world
  ControlPoint control = ControlPoint::center;
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // world; the control point for ControlPoint::center
  Eigen::VectorXd max_current;                       // A per coil; empty = unlimited
  SaturationPolicy saturation = SaturationPolicy::scale;
  Allocation allocation = Allocation::pseudo_inverse;
  // m: the gradient rows' weight against the field rows in a field-and-gradient command that the coils cannot meet
  // exactly (0.01: 1 T/m counts like 10 mT); a force command's rows are weighted as the gradient that makes it.
  double gradient_weight = 0.01;
};

class CurrentDrivenEmns final : public Emns {
 public:
  CurrentDrivenEmns(std::shared_ptr<const ActuationModel> model, EmnsSettings settings);

  FieldSample sample(const Eigen::Vector3d& p, bool with_gradient_derivative = false) const override;
  using Emns::command;
  // Solves the currents at the control point: the field alone (3 rows, eq. 4), with a gradient (the 8-row inverse
  // [A; G5]) or with a force on the distal magnet (the 6 rows [A; F(m) G5], F(m) g5 = G m). With `control: magnet`
  // and the magnet outside the workspace, the currents are solved at the workspace point nearest to it (the model
  // is not valid further out) and the command is reported as outside the workspace.
  void command(const FieldCommand& command) override;
  CommandReport last_report() const override { return report_; }
  bool takes_gradient_commands() const override { return true; }
  Eigen::VectorXd currents() const override { return currents_; }
  bool in_workspace(const Eigen::Vector3d& p) const override;
  std::string describe_workspace() const override;
  long workspace_warnings() const override { return warnings_.load(std::memory_order_relaxed); }
  std::string describe() const override;

  // Sets the currents directly (A), bypassing the backward model.
  void set_currents(const Eigen::VectorXd& currents);
  // The last backward solve (saturated coils, achieved vs desired field).
  const CurrentSolution& last_solution() const { return solution_; }
  // Number of commands whose currents hit a limit.
  long saturated_commands() const { return saturated_commands_; }
  const ActuationModel& model() const { return *model_; }
  const EmnsSettings& settings() const { return settings_; }
  // A(p) at a world point, as a world-frame 3 x n matrix (the field each coil makes per ampere).
  FieldActuation world_field_actuation(const Eigen::Vector3d& p) const;

 private:
  std::shared_ptr<const ActuationModel> model_;
  EmnsSettings settings_;
  Eigen::Matrix3d rotation_;  // model frame -> world
  Eigen::VectorXd currents_;
  CurrentSolution solution_;
  CommandReport report_;
  long saturated_commands_ = 0;
  mutable std::atomic<long> warnings_{0};
};

}  // namespace mcrsim
