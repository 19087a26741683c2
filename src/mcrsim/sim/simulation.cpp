#include "mcrsim/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <span>
#include <sstream>
#include <stdexcept>
#include <string>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/contact/swept_check.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/so3.hpp"
#include "mcrsim/rod/forces/magnetic_dipole.hpp"
#include "mcrsim/scene/environment.hpp"
#include "mcrsim/scene/environment_check.hpp"

namespace mcrsim {

namespace {
constexpr int kMaxTunnellingHalvings = 4;
constexpr int kContactPasses = 3;
constexpr double kMaxCorrection = 2e-2;         // m: a larger contact correction is redone in smaller steps
constexpr double kPenetrationTolerance = 1e-6;  // m
constexpr double kUnresolvedPenetration = 0.2;  // of the radius, met by the last contact pass: step halved
// A step that had to be halved is followed by steps halved as often from the start, until this many in a row
// needed no further halving; then one level fewer is tried.
constexpr int kCalmStepsBeforeCoarser = 3;
// A mesh file's sampled distance (contact.walls: distance_field) of more voxels than this is refused: about 4 bytes
// and a closest point each, so a few hundred MB and half a minute at load.
constexpr double kMostFieldVoxels = 5e7;

double smallest_radius(const Rod& rod) {
  double radius = 1.0;
  for (const ElementProperties& e : rod.elements) radius = std::min(radius, e.outer_radius);
  return radius;
}

// The contact settings of the scene's rod.
RodContactSettings contact_settings(const Scene& scene, const Rod& rod) {
  RodContactSettings settings;
  settings.friction = scene.contact.friction;
  settings.distance = scene.contact.distance;
  settings.alarm_distance = scene.contact.alarm_distance;
  const double radius = smallest_radius(rod);
  settings.sample_spacing = std::max(radius, 2e-4);  // a probe every rod radius, so curved walls are seen
  // An axis up to two radii behind a wall still counts as in it (a thin guidewire only queries nearby walls):
  // deeper free motions are redone in smaller steps by the swept check and the last-pass rule. (Three radii let
  // the steered instrument in the shared planar phantom ride up onto the lid: posts' caps seen from inside.)
  settings.max_penetration = std::min(settings.max_penetration, 2.0 * radius);
  if (scene.instrument.insertion) {
    settings.port = scene.instrument.base.position;
    settings.port_axis = scene.instrument.base.orientation * Eigen::Vector3d::UnitX();
    settings.sheath_radius = -1.0;  // the entry's lumen: the distance from the port to the nearest wall
  }
  return settings;
}

// How far from the rod's axis its contact probes look, ahead of a wall or behind it.
double probe_reach(const RodContactSettings& settings, const Rod& rod) {
  const ProximityOptions options = probe_options(settings);
  double reach = 0.0;
  for (const ElementProperties& e : rod.elements) reach = std::max(reach, probe_reach(e.outer_radius, options).reach());
  return reach;
}

std::unique_ptr<RodContactSolver> make_contact(const Scene& scene, const Rod& rod,
                                               const std::optional<anatomy::Anatomy>& generated,
                                               std::vector<EnvironmentMeshReport>& reports) {
  if (scene.environment.empty()) return nullptr;
  const RodContactSettings settings = contact_settings(scene, rod);
  // The meshes are checked against the entry as they load (scale, pose, flip_normals: see environment_check.hpp).
  CheckedEnvironment environment =
      checked_environment_mesh(scene, scene.instrument.base, scene.instrument.insertion.value_or(rod.total_length()),
                               smallest_radius(rod), generated ? &*generated : nullptr);
  reports = std::move(environment.reports);
  const auto mesh = std::make_shared<const CollisionMesh>(std::move(environment.mesh));
  std::shared_ptr<const WallField> field;
  if (scene.contact.walls == ContactSpec::Walls::distance_field) {
    const double reach = probe_reach(settings, rod);
    const bool one_vessel = scene.environment.size() == 1 && generated && generated->field &&
                            scene.environment[0].anatomy == generated->name;
    const bool one_mesh = scene.environment.size() == 1 && scene.environment[0].anatomy.empty();
    if (one_vessel) {
      // A given anatomy (made once for many simulations) holds its default band.
      if (generated->field->band() < reach) {
        std::ostringstream s;
        s << "distance_field: the anatomy's field covers " << generated->field->band()
          << " m on each side of the wall, the probes reach " << reach
          << " m (the rod's radius plus contact.alarm_distance and contact.distance, or the depth behind a wall "
             "they look); use walls: mesh or a smaller alarm distance";
        throw InputError(scene.file.string(), "contact.walls", s.str());
      }
      field = generated->field;
    } else if (one_mesh) {
      const double voxel = mesh_field_voxel(smallest_radius(rod));
      const double voxels = mesh_field_voxels(*mesh, voxel, reach);
      if (voxels > kMostFieldVoxels) {
        std::ostringstream s;
        s << "distance_field: the mesh's walls would take about " << voxels / 1e6 << " million voxels of " << voxel
          << " m (more than " << kMostFieldVoxels / 1e6
          << " million, some GB and minutes at load); use walls: mesh for a mesh this large";
        throw InputError(scene.file.string(), "contact.walls", s.str());
      }
      field = mesh_wall_field(mesh, voxel, reach);
    } else {
      throw InputError(scene.file.string(), "contact.walls",
                       "distance_field needs one vessel as the only environment: the task's generated vessel "
                       "(aortic_arch or ica_aneurysm) or one mesh file");
    }
  }
  return std::make_unique<RodContactSolver>(mesh, settings, std::move(field));
}
}  // namespace

Simulation::Simulation(const Scene& scene, InputSchedule inputs, const anatomy::Anatomy* given)
    : scene_(scene),
      inputs_(std::move(inputs)),
      rod_(discretize(scene.instrument.segments, scene.instrument.magnets)),
      emns_(make_emns(scene.emns)) {
  // A task's anatomy gives the default entry pose and the target region.
  std::optional<anatomy::Anatomy> generated;
  if (!scene_.anatomy.empty()) {
    anatomy::GeneratorOptions options;
    if (scene_.contact.walls == ContactSpec::Walls::distance_field)
      options.field_band = probe_reach(contact_settings(scene_, rod_), rod_);
    generated = given != nullptr ? *given : anatomy::generate(scene_.anatomy, options);
    if (!scene_.base_given) scene_.instrument.base = generated->entry;
    if (!scene_.target.empty()) {
      try {
        target_ = generated->target(scene_.target);
      } catch (const std::out_of_range&) {
        std::string names;
        for (const anatomy::Target& t : generated->targets) names += (names.empty() ? "" : ", ") + t.name();
        throw InputError(scene_.file.string(), "task.target",
                         "expected a target of " + scene_.anatomy + " (" + names + ")");
      }
    }
  }
  const double total = rod_.total_length();
  advancer_ = scene.instrument.insertion.has_value();
  inserted_ = advancer_ ? *scene.instrument.insertion : total;
  // Straight along the insertion line, the inserted length inside (beyond the entry point).
  Pose line = scene_.instrument.base;
  line.position -= (total - inserted_) * (line.orientation * Eigen::Vector3d::UnitX());
  state_ = straight_state(rod_, line);
  stepper_ = std::make_unique<BackwardEulerStepper>(rod_, scene.solver);
  contact_ = make_contact(scene_, rod_, generated, environment_);
  prescribe_outside_nodes();
  previous_tip_ = state_.position.back();
  command_ = inputs_.at(0.0);
  check_command(command_, inputs_.source().string());
  command_emns(false);
}

void Simulation::check_command(const InputSample& c, const std::string& source) const {
  if ((c.gradient || c.force) && !emns_->takes_gradient_commands()) {
    throw InputError(
        source, c.gradient ? "columns gxx,gxy,gxz,gyy,gyz" : "columns fx,fy,fz",
        "a gradient or force command needs a coil-driven eMNS (emns type mpem or coils), not " + emns_->describe());
  }
  if (c.force && rod_.magnet_dipoles == 0) {
    throw InputError(source, "columns fx,fy,fz", "a force command needs a magnet on the instrument");
  }
}

const NodeDipole* Simulation::distal_dipole() const {
  if (rod_.magnet_dipoles == 0) return nullptr;
  // The magnet furthest along the instrument: its node's arc length plus its offset along the node's axis.
  const auto arc = [&](const NodeDipole& d) {
    return rod_.arc_length[static_cast<std::size_t>(d.node)] + d.offset.x();
  };
  const NodeDipole* distal = &rod_.dipoles[0];
  for (int i = 1; i < rod_.magnet_dipoles; ++i) {
    const NodeDipole& d = rod_.dipoles[static_cast<std::size_t>(i)];
    if (arc(d) > arc(*distal)) distal = &d;
  }
  return distal;
}

Eigen::Vector3d Simulation::distal_magnet_moment() const {
  const NodeDipole* d = distal_dipole();
  if (d == nullptr) return Eigen::Vector3d::Zero();
  return state_.orientation[static_cast<std::size_t>(d->node)] * d->moment;
}

FieldCommand Simulation::field_command() const {
  FieldCommand c;
  c.field = command_.field;
  c.gradient = command_.gradient;
  c.force = command_.force;
  c.magnet_position = command_point_;
  c.magnet_moment = command_moment_;
  return c;
}

void Simulation::command_emns(bool count) {
  command_point_ = distal_magnet_position();
  command_moment_ = distal_magnet_moment();
  try {
    emns_->command(field_command());
  } catch (const std::invalid_argument& e) {
    throw InputError("", "command", e.what());
  }
  if (!count) return;
  const CommandReport report = emns_->last_report();
  const Eigen::VectorXd currents = emns_->currents();
  if (currents.size() > 0) totals_.max_current = std::max(totals_.max_current, currents.cwiseAbs().maxCoeff());
  if (report.saturated) {
    ++totals_.saturated_steps;
    totals_.max_saturation_error = std::max(totals_.max_saturation_error, report.field_error);
    totals_.saturation_error_sum += report.field_error;
  }
  if (report.outside_workspace) ++totals_.commands_outside_workspace;
}

void Simulation::watch_workspace() {
  for (int k = 0; k < rod_.magnet_dipoles; ++k) {
    const NodeDipole& d = rod_.dipoles[static_cast<std::size_t>(k)];
    const auto n = static_cast<std::size_t>(d.node);
    const Eigen::Vector3d p = dipole_position(d, state_.position[n], state_.orientation[n]);
    if (emns_->in_workspace(p)) continue;
    ++totals_.steps_outside_workspace;
    if (totals_.first_outside_time < 0.0) {
      totals_.first_outside_time = time_;
      totals_.first_outside_position = p;
    }
    return;
  }
}

std::string Simulation::workspace_note() const {
  if (totals_.first_outside_time < 0.0 &&
      (totals_.commands_outside_workspace == 0 || emns_->in_workspace(command_point_))) {
    return {};
  }
  std::ostringstream out;
  const Eigen::Vector3d& p = totals_.first_outside_position;
  if (totals_.first_outside_time >= 0.0) {
    out << "; a magnet left the eMNS's workspace (" << emns_->describe_workspace()
        << ") at t = " << totals_.first_outside_time << " s at (" << p.x() << ", " << p.y() << ", " << p.z()
        << ") m, where the field model is not valid (" << totals_.steps_outside_workspace << " steps outside)";
  } else {
    // Outside from the first step on: where the distal magnet was when this step's currents were solved.
    const Eigen::Vector3d& q = command_point_;
    out << "; the distal magnet was outside the eMNS's workspace (" << emns_->describe_workspace()
        << ") at t = " << time_ << " s at (" << q.x() << ", " << q.y() << ", " << q.z()
        << ") m, where the field model is not valid (" << totals_.commands_outside_workspace
        << " commands solved at the workspace's edge)";
  }
  return out.str();
}

void Simulation::prescribe_outside_nodes() {
  // Nodes not yet through the entry point lie on the insertion line with the entry's orientation; node 0 (the
  // proximal end, held by the advancer or the clamp) is always prescribed.
  const Pose& entry = scene_.instrument.base;
  const Eigen::Vector3d axis = entry.orientation * Eigen::Vector3d::UnitX();
  const double outside = rod_.total_length() - inserted_;
  loads_.prescribed.clear();
  for (int i = 0; i < rod_.nodes(); ++i) {
    const double s = rod_.arc_length[static_cast<std::size_t>(i)];
    if (i > 0 && s > outside + 1e-12) break;
    loads_.prescribed.push_back({i, entry.position + (s - outside) * axis, entry.orientation});
  }
}

Eigen::Vector3d Simulation::distal_magnet_position() const {
  const NodeDipole* distal = distal_dipole();
  if (distal == nullptr) return state_.position.back();
  const auto n = static_cast<std::size_t>(distal->node);
  return dipole_position(*distal, state_.position[n], state_.orientation[n]);
}

void Simulation::solve_in_halves(double dt, int depth) {
  ++totals_.substeps;
  solve_step(0.5 * dt, depth + 1);
  solve_step(0.5 * dt, depth + 1);
}

void Simulation::solve_step(double dt, int depth) {
  // Halvings the last steps needed are taken at once, without first trying the coarser steps that failed there.
  if (depth < split_) return solve_in_halves(dt, depth);
  const RodState start = state_;
  // 4. Implicit free motion (magnetic wrenches inside the Newton solve).
  const StepStats stats = stepper_->step(state_, dt, *emns_, loads_);
  totals_.newton_iterations += stats.iterations;
  totals_.substeps += stats.substeps - 1;
  contacts_.clear();
  if (contact_) {
    // 5-7. Collision detection, Coulomb constraint solve, corrected state.
    // The correction is linear; a penetration it leaves (a curved wall met elsewhere along a segment) is
    // corrected by further passes on the corrected state, with the same compliance.
    const std::vector<Eigen::Vector3d> free_positions = state_.position;
    bool unstable = false, unresolved = false;
    for (int pass = 0; pass < kContactPasses; ++pass) {
      // Each pass's forces act on top of the earlier passes', each at its own point and inside its own friction
      // cone: each is a record of its own (adding a later pass's force onto an earlier record of a nearby contact,
      // whose normal differs, would leave the sum outside that record's cone).
      const std::vector<RodContact> found =
          contact_->correct(rod_, start, state_, stepper_->newton_matrix(), loads_,
                            pass == 0 ? RodContactSolver::Pass::first : RodContactSolver::Pass::further);
      if (pass == 0) contacts_.clear();
      contacts_.insert(contacts_.end(), found.begin(), found.end());
      unstable = unstable || contact_->indefinite();
      if (contact_->deepest() > -kPenetrationTolerance) break;
      // The last pass still met a penetration of a sizeable part of a radius (a tip driven into a post
      // face-on, its segment turning): the linear correction is not trusted, the step is redone in halves.
      if (pass + 1 == kContactPasses) unresolved = contact_->deepest_relative() < -kUnresolvedPenetration;
    }
    contact_->measure_gaps(rod_, state_, contacts_);

    // No tunnelling: a node chain that crossed a wall during the step is redone in two half steps.
    // Only the free nodes beyond the entry are checked: the segment from the last prescribed node passes
    // through the entry port, which may lie in a wall.
    const auto first = static_cast<std::size_t>(loads_.prescribed.back().node) + 1;
    const std::span<const Eigen::Vector3d> before(start.position.data() + first, start.position.size() - first);
    const std::span<const Eigen::Vector3d> after(state_.position.data() + first, state_.position.size() - first);
    const WallCrossing crossing =
        before.empty() ? WallCrossing{} : first_wall_crossing(contact_->mesh(), before, after);
    // A correction far larger than the contact band is outside its linearisation (a buckled instrument near
    // a snap-through has an almost singular Newton matrix): the step is redone in halves as well, and so is
    // one whose contact problem was indefinite (an unstable free motion; smaller steps add inertia).
    double corrected = 0.0;
    std::size_t most = 0;
    for (std::size_t i = 0; i < state_.position.size(); ++i) {
      const double moved = (state_.position[i] - free_positions[i]).norm();
      if (!(moved <= corrected)) most = i;
      corrected = std::max(corrected, moved);
    }
    const bool too_far = corrected > kMaxCorrection || !std::isfinite(corrected);
    if (too_far && depth >= kMaxTunnellingHalvings) {
      std::ostringstream message;
      message << "the contact correction moved the instrument by " << corrected << " m at t = " << time_
              << " s even with the time step cut to " << dt << " s ("
              << (unstable ? "the free motion is unstable, its contact problem indefinite; " : "")
              << "the contact problem is singular: " << contact_->describe_conditioning() << "; the free motion's "
              << where(most, free_positions[most]) << ")";
      throw SimulationError(message.str());
    }
    if ((crossing.crossed || too_far || unstable || unresolved) && depth < kMaxTunnellingHalvings) {
      state_ = start;
      return solve_in_halves(dt, depth);
    }
    contact_->remember(contacts_);
    finest_ = std::max(finest_, depth);
    for (std::size_t i = 0; i < state_.position.size(); ++i) {
      state_.velocity[i] = (state_.position[i] - start.position[i]) / dt;
      state_.angular_velocity[i] = so3::log(start.orientation[i].conjugate() * state_.orientation[i]) / dt;
    }
  }
  // The advancer's force: the axial reaction of the prescribed nodes at the corrected state (contact forces
  // pushing back on the instrument included).
  if (advancer_) {
    const std::vector<Vector6d>& residual =
        contacts_.empty() ? stepper_->last_residual() : stepper_->residual_at(start, state_, dt, *emns_, loads_);
    const Eigen::Vector3d axis = scene_.instrument.base.orientation * Eigen::Vector3d::UnitX();
    advancer_force_ = 0.0;
    for (const PrescribedNode& p : loads_.prescribed) {
      advancer_force_ += residual[static_cast<std::size_t>(p.node)].head<3>().dot(axis);
    }
    totals_.max_advancer_force = std::max(totals_.max_advancer_force, std::abs(advancer_force_));
  }
}

std::string Simulation::where(std::size_t node, const Eigen::Vector3d& p) const {
  std::ostringstream out;
  out << "node " << node << " at (" << p.x() << ", " << p.y() << ", " << p.z() << ") m";
  if (contact_ && p.allFinite()) {
    const double radius = rod_.elements[std::min(node, rod_.elements.size() - 1)].outer_radius;
    const double distance = contact_->mesh().closest_point(p).signed_distance;
    if (distance < 0.0) {
      out << ", out of the mesh: its axis " << -1e3 * distance << " mm behind the wall";
    } else if (distance < radius) {
      out << ", its surface " << 1e3 * (radius - distance) << " mm into the wall";
    }
  }
  return out.str();
}

void Simulation::step() { step(inputs_.at(time_ + scene_.time_step)); }

void Simulation::solve_with_advancer(double held) {
  const double dt = scene_.time_step;
  // A force-limited advancer stalls: a push that would take the proximal force above the limit is not made,
  // the step is solved again with the inserted length held.
  const std::optional<double>& limit = scene_.instrument.max_advancer_force;
  stalled_ = false;
  if (advancer_ && limit && inserted_ > held) {
    const RodState before = state_;
    const std::vector<RodContact> remembered = contact_ ? contact_->remembered() : std::vector<RodContact>{};
    solve_step(dt, 0);
    if (advancer_force_ > *limit) {
      stalled_ = true;
      ++totals_.advancer_stalls;
      if (totals_.first_stall < 0.0) totals_.first_stall = time_ + dt;
      state_ = before;
      if (contact_) contact_->remember(remembered);
      inserted_ = held;
      prescribe_outside_nodes();
      finest_ = 0;
      solve_step(dt, 0);
    }
  } else {
    solve_step(dt, 0);
  }
}

void Simulation::step(const InputSample& command) {
  const double dt = scene_.time_step;
  // A command the eMNS cannot take at all is refused before anything changes.
  check_command(command, inputs_.source().string());
  // 1. Operator inputs at the end of the step (backward Euler is implicit in the loads too).
  command_ = command;
  const double held = inserted_;
  if (advancer_) {
    const double target = command_.insertion ? *command_.insertion : inserted_ + command_.insertion_speed * dt;
    inserted_ = std::clamp(target, 0.0, rod_.total_length());
    prescribe_outside_nodes();
  }
  // 2. Currents from the desired field.
  command_emns(true);
  // 3-7. Field at each magnet, free motion, contacts; a stop says where the magnets left the eMNS's workspace.
  finest_ = 0;
  try {
    solve_with_advancer(held);
  } catch (const SimulationError& e) {
    throw SimulationError(e.what() + workspace_note());
  }
  // A persistent contact state (a tip pressed on a post by the field, whose free motion goes deep into it every
  // step) needs the same halvings step after step: the next step starts at the finest level this one needed,
  // and a level coarser is tried again after a few calm steps.
  if (finest_ > split_) {
    split_ = finest_;
    calm_ = 0;
  } else if (split_ > 0 && ++calm_ >= kCalmStepsBeforeCoarser) {
    --split_;
    calm_ = 0;
  }
  time_ += dt;
  ++totals_.steps;
  watch_workspace();
  const Eigen::Vector3d tip = state_.position.back();
  totals_.tip_path_length += (tip - previous_tip_).norm();
  previous_tip_ = tip;
  if (target_ && first_reached_ < 0.0 && target_->contains(tip)) first_reached_ = time_;
  totals_.contacts += static_cast<long>(contacts_.size());
  double total_force = 0.0;
  for (const RodContact& c : contacts_) {
    totals_.max_contact_force = std::max(totals_.max_contact_force, c.force.norm());
    total_force += c.force.norm();
  }
  totals_.contact_force_sum += total_force;
  totals_.max_total_contact_force = std::max(totals_.max_total_contact_force, total_force);

  // 8. Divergence watch: a finite state that stays near the instrument's reach.
  const double reach = 10.0 * rod_.total_length() + 1.0;
  for (std::size_t i = 0; i < state_.position.size(); ++i) {
    if (!state_.position[i].allFinite() || (state_.position[i] - scene_.instrument.base.position).norm() > reach) {
      std::ostringstream message;
      message << "the state diverged at t = " << time_ << " s (" << where(i, state_.position[i])
              << ", left the workspace)" << workspace_note();
      throw SimulationError(message.str());
    }
  }
}

SimulationSnapshot Simulation::save_state() const {
  SimulationSnapshot s;
  s.state = state_;
  s.time = time_;
  s.inserted = inserted_;
  s.advancer_force = advancer_force_;
  s.advancer_stalled = stalled_;
  s.command = command_;
  s.command_point = command_point_;
  s.command_moment = command_moment_;
  s.contacts = contacts_;
  if (contact_) s.remembered = contact_->remembered();
  s.first_trial_accepted = stepper_->first_trial_accepted();
  s.split = split_;
  s.calm = calm_;
  s.totals = totals_;
  s.first_reached = first_reached_;
  s.previous_tip = previous_tip_;
  return s;
}

void Simulation::load_state(const SimulationSnapshot& s) {
  const auto n = static_cast<std::size_t>(rod_.nodes());
  if (s.state.position.size() != n || s.state.orientation.size() != n || s.state.velocity.size() != n ||
      s.state.angular_velocity.size() != n) {
    throw std::invalid_argument("the state has " + std::to_string(s.state.position.size()) +
                                " nodes, this simulation's instrument " + std::to_string(n));
  }
  state_ = s.state;
  time_ = s.time;
  inserted_ = s.inserted;
  advancer_force_ = s.advancer_force;
  stalled_ = s.advancer_stalled;
  command_ = s.command;
  command_point_ = s.command_point;
  command_moment_ = s.command_moment;
  contacts_ = s.contacts;
  if (contact_) contact_->remember(s.remembered);
  stepper_->set_first_trial_accepted(s.first_trial_accepted);
  split_ = s.split;
  calm_ = s.calm;
  totals_ = s.totals;
  first_reached_ = s.first_reached;
  previous_tip_ = s.previous_tip;
  prescribe_outside_nodes();
  emns_->command(field_command());
}

}  // namespace mcrsim
