#pragma once
// Implicit time stepping of the rod: backward Euler on node poses, Newton iterations with the exact tangent,
// damped by Deuflhard's natural monotonicity test, and an O(n) block-tridiagonal solve per iteration. A step
// whose Newton solve fails is retried as two half steps, recursively; when even the smallest substep fails the
// step throws SimulationError and the state is left as it was before the step.
#include <Eigen/Core>
#include <optional>
#include <vector>

#include "mcrsim/field/magnetic_field.hpp"
#include "mcrsim/rod/block_tridiagonal.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"

namespace mcrsim {

struct StepperSettings {
  double newton_tolerance = 1e-6;  // on the Newton increment: |dx| / element length and |d theta| (rad)
  int max_iterations = 25;
  int max_halvings = 5;              // a failed step retries down to dt / 2^max_halvings
  double rayleigh_mass = 0.0;        // 1/s: damping force -rayleigh_mass * M * v
  double rayleigh_stiffness = 0.01;  // s: damping force -rayleigh_stiffness * K * v
  Eigen::Vector3d gravity = Eigen::Vector3d::Zero();
};

// A node whose pose is imposed for the step (the clamp at the base, later the advancer).
struct PrescribedNode {
  int node = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

struct StepLoads {
  std::vector<PrescribedNode> prescribed;
  // Constant generalised force per node during the step: (force world, torque body). Empty: none.
  std::vector<Vector6d> node_wrench;
};

struct StepStats {
  int iterations = 0;  // Newton iterations, all substeps together
  int substeps = 1;
  double increment = 0.0;  // last scaled Newton increment
};

// Energies of a state, J.
struct RodEnergy {
  double elastic = 0.0;
  double kinetic = 0.0;
  double magnetic = 0.0;
  double gravity = 0.0;
  double total() const { return elastic + kinetic + magnetic + gravity; }
};

class BackwardEulerStepper {
 public:
  BackwardEulerStepper(const Rod& rod, const StepperSettings& settings);

  // Advances `state` by dt under `field` and `loads`.
  StepStats step(RodState& state, double dt, const MagneticField& field, const StepLoads& loads);

  RodEnergy energy(const RodState& state, const MagneticField& field) const;

  // Residual r(q) and Newton matrix dr/dq of the step from `start` to `trial` (exposed for tests).
  void assemble(const RodState& start, const RodState& trial, double dt, const MagneticField& field,
                const StepLoads& loads, bool store_damping, std::vector<Vector6d>& residual, BlockTridiagonal& matrix);

  // Generalised elastic + magnetic + gravity force on every node at a state, and its Jacobian
  // (-d force / d q assembled into `stiffness`); exposed for tests of the exact tangents.
  void static_forces(const RodState& state, const MagneticField& field, std::vector<Vector6d>& force,
                     BlockTridiagonal* stiffness) const;

  // The Newton matrix of the last step's last iterate, factorised (for contact compliance), and the residual
  // there: at prescribed nodes it is the generalised force the support exerts on the rod. The last iterate is
  // the converged state less its final correction (smaller than the Newton tolerance). The factorisation is
  // computed on the first call after a step (free motion never needs it).
  const BlockTridiagonal& newton_matrix() const;
  const std::vector<Vector6d>& last_residual() const { return residual_; }
  // The residual of the step from `start` to `state` (e.g. after contact corrections): at prescribed nodes it is
  // the support's reaction.
  const std::vector<Vector6d>& residual_at(const RodState& start, const RodState& state, double dt,
                                           const MagneticField& field, const StepLoads& loads);
  const Rod& rod() const { return rod_; }
  const StepperSettings& settings() const { return settings_; }
  // Whether the last Newton solve's first full step was accepted (it decides how the next step's first trial is
  // assembled): part of a simulation's saved state.
  bool first_trial_accepted() const { return first_trial_accepted_; }
  void set_first_trial_accepted(bool accepted) { first_trial_accepted_ = accepted; }

 private:
  // follow_chords: positions follow the rotation of the element chords to second order (see retract()).
  bool newton(const RodState& start, RodState& state, double dt, const MagneticField& field, const StepLoads& loads,
              bool follow_chords, StepStats& stats);
  // The steps of newton() (backward_euler.cpp): where the iteration stands, and what one damped step found.
  struct NewtonRun {
    int factorisations = 0;
    int chord_steps = 0;
    bool chord = false;  // increment_ is a simplified correction from the factorisation of an earlier iterate
    double norm = 0.0;   // scaled norm of increment_
  };
  struct DampedStep {
    double scale = 1.0;       // of the increment
    double simplified = 0.0;  // scaled norm of the simplified correction at the trial
    bool accepted = false;    // the trial passed the monotonicity test
    bool speculated = false;  // the trial was assembled with its matrix (in trial_matrix_)
    bool too_small = false;   // damped below kSmallestDamping: the (sub)step is cut instead
  };
  void start_iterate(const RodState& start, RodState& state, const StepLoads& loads);
  void right_hand_side(const std::vector<Vector6d>& residual, std::vector<Vector6d>& rhs, const StepLoads& loads) const;
  double newton_increment(const StepLoads& loads, NewtonRun& run, StepStats& stats);
  DampedStep damped_step(const RodState& start, const RodState& state, double dt, const MagneticField& field,
                         const StepLoads& loads, bool follow_chords, const NewtonRun& run);
  bool converged_on_simplified(const DampedStep& step, const NewtonRun& run) const;
  bool keeps_factorisation(const DampedStep& step, const NewtonRun& run) const;
  void finish_on_simplified(const RodState& start, RodState& state, double dt, const MagneticField& field,
                            const StepLoads& loads, bool follow_chords, const DampedStep& step, StepStats& stats);
  void fresh_matrix(const RodState& start, const RodState& state, double dt, const MagneticField& field,
                    const StepLoads& loads, const DampedStep& step);
  // Residual, and the Newton matrix when `matrix` is not null. Without a field the magnets' Jacobians are those
  // kept with the last iterate (the residual is then incomplete: only the matrix is used).
  void assemble_into(const RodState& start, const RodState& trial, double dt, const MagneticField* field,
                     const StepLoads& loads, bool store_damping, std::vector<Vector6d>& residual,
                     BlockTridiagonal* matrix) const;
  // Keeps what newton_matrix() needs to assemble the matrix of the converged step's last iterate.
  void keep_last_iterate(const RodState& start, const RodState& state, double dt, const MagneticField& field,
                         const StepLoads& loads);
  void substep(RodState& state, double dt, const MagneticField& field, const StepLoads& loads, int depth,
               StepStats& stats);

  const Rod& rod_;
  StepperSettings settings_;
  double length_scale_;
  // Simplified corrections are taken without a new factorisation while they contract at least this fast.
  static constexpr double kChordContraction = 0.25;
  // Smallest damping factor of a Newton step before the (sub)step is cut in two.
  static constexpr double kSmallestDamping = 1.0 / 64.0;
  // matrix_ is factorised. When `pending_` (the step ended on a simplified correction), newton_matrix()
  // assembles the matrix of the last iterate into trial_matrix_ and factorises it.
  mutable BlockTridiagonal matrix_, trial_matrix_;
  mutable bool pending_ = false, pending_assembly_ = false;
  bool first_trial_accepted_ = true;  // whether the last Newton solve's first full step passed the test
  const RodState* last_start_ = nullptr;
  double last_dt_ = 0.0;
  StepLoads last_loads_;
  RodState last_iterate_;
  std::vector<Matrix6d> last_dipole_jacobians_;
  mutable BlockTridiagonal damping_;
  std::vector<Vector6d> residual_, trial_residual_, increment_, trial_increment_, reaction_;
  mutable std::vector<Vector6d> velocity_, scratch_residual_;  // assembly scratch
  RodState trial_;
  std::vector<char> prescribed_;  // per node, for the step being solved
  std::vector<RodState> starts_;  // the start of the substep at each halving depth
};

}  // namespace mcrsim
