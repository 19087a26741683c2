#pragma once
// The time-step loop of the paper's Fig. 4: inputs -> currents -> field at each magnet -> magnetic wrenches
// -> implicit free motion -> collision detection -> constraint solve -> corrected state -> outputs.
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/rod_contact.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"
#include "mcrsim/scene/environment_check.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/inputs.hpp"

namespace mcrsim {

struct SimulationTotals {
  long steps = 0;
  long newton_iterations = 0;
  long substeps = 0;                     // steps beyond one per time step, from retries with smaller steps
  long contacts = 0;                     // contacts summed over steps
  double max_contact_force = 0.0;        // largest single contact force, N
  double max_total_contact_force = 0.0;  // largest sum of contact forces in one step, N
  double contact_force_sum = 0.0;        // sum over steps of each step's total contact force, N
  double max_advancer_force = 0.0;       // N
  long advancer_stalls = 0;              // steps in which the force-limited advancer held instead of pushing
  double first_stall = -1.0;             // s, end of the first such step (negative: none)
  double tip_path_length = 0.0;          // m
  // The eMNS's currents (coil-driven systems): the largest coil current, the steps whose command a current limit
  // cut short and the field error that caused at the control point, and where the magnets left the workspace.
  double max_current = 0.0;             // A, largest |i_j| of any coil and step
  long saturated_steps = 0;             // steps whose currents hit a limit that cost the commanded field
  double max_saturation_error = 0.0;    // T, largest |b_achieved - b_desired| at the control point
  double saturation_error_sum = 0.0;    // T, summed over the saturated steps
  long commands_outside_workspace = 0;  // commands whose control point (control: magnet) lay outside
  long steps_outside_workspace = 0;     // steps that ended with a magnet outside the eMNS's workspace
  double first_outside_time = -1.0;     // s, end of the first such step (negative: none)
  Eigen::Vector3d first_outside_position = Eigen::Vector3d::Zero();  // m, that magnet's position then
};

// Everything that determines the future of a Simulation, as plain data (Simulation::save_state): a run continued
// from a snapshot is bit-identical to one that never stopped. The eMNS's state is its last command, solved again.
struct SimulationSnapshot {
  RodState state;
  double time = 0.0;
  double inserted = 0.0;
  double advancer_force = 0.0;
  bool advancer_stalled = false;  // the last step's push held back by the force limit
  InputSample command;
  Eigen::Vector3d command_point = Eigen::Vector3d::Zero();   // where the eMNS solved the last command
  Eigen::Vector3d command_moment = Eigen::Vector3d::Zero();  // the distal magnet's world moment then
  std::vector<RodContact> contacts;                          // of the last step
  std::vector<RodContact> remembered;                        // the contact solver's warm start
  bool first_trial_accepted = true;                          // the stepper's choice for the next step's first trial
  int split = 0, calm = 0;                                   // step halving carried from step to step
  SimulationTotals totals;
  double first_reached = -1.0;
  Eigen::Vector3d previous_tip = Eigen::Vector3d::Zero();
};

class Simulation {
 public:
  // `generated`: the scene's anatomy when the caller already generated it (else it is generated here).
  Simulation(const Scene& scene, InputSchedule inputs, const anatomy::Anatomy* generated = nullptr);

  // Advances one time step under the inputs schedule; throws SimulationError when the step cannot be solved
  // or the state diverges.
  void step();
  // Advances one time step under `command` (the operator's inputs at the end of the step) instead of the
  // schedule: for controllers that drive the simulation step by step.
  void step(const InputSample& command);

  double time() const { return time_; }
  double time_step() const { return scene_.time_step; }
  const Scene& scene() const { return scene_; }
  const Rod& rod() const { return rod_; }
  const RodState& state() const { return state_; }
  const Emns& emns() const { return *emns_; }
  const InputSample& command() const { return command_; }
  const SimulationTotals& totals() const { return totals_; }
  RodEnergy energy() const { return stepper_->energy(state_, *emns_); }
  // World position of the most distal magnet (the tip when there are none), and its world moment (zero).
  Eigen::Vector3d distal_magnet_position() const;
  Eigen::Vector3d distal_magnet_moment() const;
  // The eMNS command of the current inputs sample, at the distal magnet's pose when the command was given.
  FieldCommand field_command() const;

  // Insertion: inserted length (m), and the advancer's axial force on the instrument (N, + pushes in).
  bool has_advancer() const { return advancer_; }
  double inserted_length() const { return inserted_; }
  double advancer_force() const { return advancer_force_; }
  // Whether the last step's push was not made: it would have taken the advancer force above
  // instrument.advancer.max_force.
  bool advancer_stalled() const { return stalled_; }
  const std::vector<RodContact>& contacts() const { return contacts_; }
  // What was found in each environment mesh as it loaded (open boundaries, the entry's side).
  const std::vector<EnvironmentMeshReport>& environment_report() const { return environment_; }
  // The contact model's walls (null without an environment).
  const CollisionMesh* walls() const { return contact_ ? &contact_->mesh() : nullptr; }

  // Task: the target region of the scene's anatomy, and when the tip first entered it (negative: not yet).
  bool has_target() const { return target_.has_value(); }
  bool tip_in_target() const { return target_ && target_->contains(state_.position.back()); }
  double first_reached() const { return first_reached_; }

  // Snapshot of the state that determines the future; load_state() throws std::invalid_argument for a snapshot
  // of another instrument (a different node count).
  SimulationSnapshot save_state() const;
  void load_state(const SimulationSnapshot& snapshot);

 private:
  void prescribe_outside_nodes();
  void command_emns(bool count);  // 2. currents from the command (counted in the totals for a step)
  // InputError for a command the eMNS cannot take (a gradient or force asked of an ideal field; a force without a
  // magnet), naming `source` (the inputs file, or empty for a live command).
  void check_command(const InputSample& c, const std::string& source) const;
  void watch_workspace();              // after a step: magnets outside the eMNS's valid volume
  std::string workspace_note() const;  // for a stop's message: where and when the magnets left it
  const NodeDipole* distal_dipole() const;
  void solve_with_advancer(double held);  // the step, solved again with the length held if the advancer stalls
  void solve_step(double dt, int depth);
  void solve_in_halves(double dt, int depth);  // two steps of dt / 2 at depth + 1
  // For messages: node `node` at `p`, and how far its surface is out of the meshes' free space.
  std::string where(std::size_t node, const Eigen::Vector3d& p) const;

  Scene scene_;
  InputSchedule inputs_;
  Rod rod_;
  RodState state_;
  std::unique_ptr<Emns> emns_;  // built from scene_.emns; holds the commanded currents
  std::unique_ptr<BackwardEulerStepper> stepper_;
  std::unique_ptr<RodContactSolver> contact_;
  StepLoads loads_;
  InputSample command_;
  double time_ = 0.0;
  bool advancer_ = false;
  double inserted_ = 0.0;
  double advancer_force_ = 0.0;
  bool stalled_ = false;
  std::vector<RodContact> contacts_;
  std::vector<EnvironmentMeshReport> environment_;
  SimulationTotals totals_;
  std::optional<anatomy::Target> target_;
  double first_reached_ = -1.0;
  // Step halving carried from step to step (see step()): levels each step is halved before its first try, the
  // deepest level a part of this step was accepted at, and the steps in a row that needed no more than split_.
  int split_ = 0, finest_ = 0, calm_ = 0;
  Eigen::Vector3d previous_tip_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d command_point_ = Eigen::Vector3d::Zero();   // the distal magnet at the last eMNS command
  Eigen::Vector3d command_moment_ = Eigen::Vector3d::Zero();  // and its world moment
};

}  // namespace mcrsim
