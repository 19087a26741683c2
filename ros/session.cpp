#include "session.hpp"

#include <algorithm>
#include <optional>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/rod/forces/magnetic_dipole.hpp"
#include "mcrsim/scene/environment.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/recorder.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim::ros_bridge {

namespace {
// -0 becomes +0: an inputs file's interpolation returns +0 for it, so the replay applies +0.
double canonical(double x) { return x + 0.0; }

const CurrentDrivenEmns* current_driven(const Simulation& sim) {
  return dynamic_cast<const CurrentDrivenEmns*>(&sim.emns());
}
}  // namespace

struct Session::Impl {
  Scene scene;
  std::optional<anatomy::Anatomy> generated;
  std::unique_ptr<Simulation> sim;
  std::unique_ptr<RunRecorder> recorder;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
};

void check_scene(const std::filesystem::path& scene) { load_scene(scene); }

Session::Session(const std::filesystem::path& scene, const std::filesystem::path& out)
    : impl_(std::make_unique<Impl>()) {
  Impl& s = *impl_;
  s.scene = load_scene(scene);
  if (!s.scene.anatomy.empty()) s.generated = anatomy::generate(s.scene.anatomy);
  s.sim = std::make_unique<Simulation>(s.scene, InputSchedule::constant(s.scene.initial_field),
                                       s.generated ? &*s.generated : nullptr);
  const CurrentDrivenEmns* e = current_driven(*s.sim);
  s.p0 = e ? e->settings().center : Eigen::Vector3d::Zero();
  s.recorder = std::make_unique<RunRecorder>(out, s.scene.shape_every);
  s.recorder->record(*s.sim);
}

Session::~Session() = default;

double Session::time_step() const { return impl_->sim->time_step(); }
double Session::time() const { return impl_->sim->time(); }
long Session::steps() const { return impl_->sim->totals().steps; }
Eigen::Vector3d Session::initial_field() const { return impl_->scene.initial_field; }

void Session::step(const Eigen::Vector3d& field, double insertion_speed) {
  InputSample command;
  command.field = {canonical(field.x()), canonical(field.y()), canonical(field.z())};
  command.insertion_speed = canonical(insertion_speed);
  impl_->sim->step(command);
  impl_->recorder->record(*impl_->sim);
}

Snapshot Session::snapshot(const FieldGrid& grid) const {
  const Simulation& sim = *impl_->sim;
  const RodState& state = sim.state();
  const Rod& rod = sim.rod();
  Snapshot out;
  out.time = sim.time();
  out.positions = state.position;
  out.orientations = state.orientation;
  for (const ElementProperties& e : rod.elements)
    out.outer_diameter = std::max(out.outer_diameter, 2.0 * e.outer_radius);
  const std::vector<MagnetSpec>& specs = sim.scene().instrument.magnets;
  for (int i = 0; i < rod.magnet_dipoles; ++i) {
    const auto u = static_cast<std::size_t>(i);
    const NodeDipole& d = rod.dipoles[u];
    const auto n = static_cast<std::size_t>(d.node);
    MagnetShape m;
    m.pose = {dipole_position(d, state.position[n], state.orientation[n]), state.orientation[n]};
    m.length = u < specs.size() ? specs[u].length : 2.0 * out.outer_diameter;
    m.diameter = u < specs.size() ? specs[u].outer_diameter : 1.5 * out.outer_diameter;
    out.magnets.push_back(m);
  }
  out.p0 = impl_->p0;
  out.desired_field = sim.command().field;
  out.field_at_p0 = sim.emns().sample(impl_->p0).b;
  out.currents = sim.emns().currents();
  const double spacing = grid.points > 1 ? grid.size / (grid.points - 1) : 0.0;
  for (int a = 0; a < grid.points; ++a) {
    for (int c = 0; c < grid.points; ++c) {
      const Eigen::Vector3d p =
          impl_->p0 + (a * spacing - grid.size / 2) * grid.u + (c * spacing - grid.size / 2) * grid.v;
      out.field_grid.emplace_back(p, sim.emns().sample(p).b);
    }
  }
  out.inserted_length = sim.inserted_length();
  out.advancer_force = sim.advancer_force();
  out.insertion_speed = sim.command().insertion_speed;
  for (const RodContact& c : sim.contacts()) out.contact_force += c.force.norm();
  return out;
}

SceneView Session::scene_view() const {
  const Simulation& sim = *impl_->sim;
  SceneView out;
  const TriangleMesh mesh = environment_mesh(sim.scene(), impl_->generated ? &*impl_->generated : nullptr);
  out.vertices = mesh.vertices;
  out.triangles = mesh.triangles;
  if (const CurrentDrivenEmns* e = current_driven(sim)) {
    const Pose& frame = e->settings().pose;
    out.emns = {frame.position, frame.orientation};
    if (const auto* coils = dynamic_cast<const CoilSystem*>(&e->model())) {
      for (const Winding& w : coils->coils()) {
        out.coils.push_back(
            {frame.orientation * w.center + frame.position, frame.orientation * w.axis, w.radius, w.length});
      }
    }
  }
  const Pose& base = sim.scene().instrument.base;
  out.instrument_base = {base.position, base.orientation};
  out.p0 = impl_->p0;
  return out;
}

void Session::finish(double wall_time, const std::string& error) {
  impl_->recorder->finish(*impl_->sim, wall_time, error);
}

}  // namespace mcrsim::ros_bridge
