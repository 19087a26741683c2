#include "mcrsim/sim/simulation.hpp"

#include <sstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/rod/forces/magnetic_dipole.hpp"

namespace mcrsim {

Simulation::Simulation(const Scene& scene, InputSchedule inputs)
    : scene_(scene),
      inputs_(std::move(inputs)),
      rod_(discretize(scene.instrument.segments, scene.instrument.magnets)),
      state_(straight_state(rod_, scene.instrument.base)),
      stepper_(std::make_unique<BackwardEulerStepper>(rod_, scene.solver)) {
  // The base node is clamped at the entry point; the advancer will drive it along the insertion line.
  loads_.prescribed.push_back({0, scene.instrument.base.position, scene.instrument.base.orientation});
  command_ = inputs_.at(0.0);
  scene_.emns->command(command_.field, distal_magnet_position());
}

Eigen::Vector3d Simulation::distal_magnet_position() const {
  if (rod_.magnet_dipoles == 0) return state_.position.back();
  const NodeDipole* distal = &rod_.dipoles[0];
  for (int i = 0; i < rod_.magnet_dipoles; ++i) {
    const NodeDipole& d = rod_.dipoles[static_cast<std::size_t>(i)];
    if (d.node + d.offset.x() / 1e9 > distal->node + distal->offset.x() / 1e9) distal = &d;
  }
  const auto n = static_cast<std::size_t>(distal->node);
  return dipole_position(*distal, state_.position[n], state_.orientation[n]);
}

void Simulation::step() {
  const double dt = scene_.time_step;
  // 1. Operator inputs at the end of the step (backward Euler is implicit in the loads too).
  command_ = inputs_.at(time_ + dt);
  // 2. Currents from the desired field.
  scene_.emns->command(command_.field, distal_magnet_position());
  // 3-4. Field at each magnet, magnetic wrenches and the implicit free motion (inside the Newton solve).
  const StepStats stats = stepper_->step(state_, dt, *scene_.emns, loads_);
  // 5-7. Collision detection, constraint solve and correction come with the contact subsystem.
  time_ += dt;
  ++totals_.steps;
  totals_.newton_iterations += stats.iterations;
  totals_.substeps += stats.substeps - 1;

  // 8. Divergence watch: a finite state that stays near the instrument's reach.
  const double reach = 10.0 * rod_.total_length() + 1.0;
  for (std::size_t i = 0; i < state_.position.size(); ++i) {
    if (!state_.position[i].allFinite() || (state_.position[i] - scene_.instrument.base.position).norm() > reach) {
      std::ostringstream message;
      message << "the state diverged at t = " << time_ << " s (node " << i << " left the workspace)";
      throw SimulationError(message.str());
    }
  }
}

}  // namespace mcrsim
