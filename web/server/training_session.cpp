#include "training_session.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <fmt/format.h>

#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/environment.hpp"
#include "mcrsim/sim/autopilot.hpp"

namespace mcrsim::web {

namespace {

using nlohmann::json;

json vec(const Eigen::Vector3d& v) { return json::array({v.x(), v.y(), v.z()}); }
// For drawing only: rounded to 1 / `per_unit` (a power of ten: the result is the nearest short decimal), so
// that the numbers are short in JSON (states go out 60 times a second).
json rounded(const Eigen::Vector3d& v, double per_unit) {
  const auto r = [per_unit](double x) { return std::round(x * per_unit) / per_unit + 0.0; };
  return json::array({r(v.x()), r(v.y()), r(v.z())});
}

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};

// The page's binary mesh (see TrainingSession::mesh).
SharedText pack_mesh(const TriangleMesh& mesh) {
  const auto nv = static_cast<std::uint32_t>(mesh.vertices.size());
  const auto nt = static_cast<std::uint32_t>(mesh.triangles.size());
  std::string bytes(8 + 12 * std::size_t{nv} + 12 * std::size_t{nt}, '\0');
  char* out = bytes.data();
  std::memcpy(out, &nv, 4);
  std::memcpy(out + 4, &nt, 4);
  out += 8;
  for (const Eigen::Vector3d& v : mesh.vertices) {
    const float f[3] = {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
    std::memcpy(out, f, 12);
    out += 12;
  }
  for (const Eigen::Vector3i& t : mesh.triangles) {
    const std::uint32_t i[3] = {static_cast<std::uint32_t>(t.x()), static_cast<std::uint32_t>(t.y()),
                                static_cast<std::uint32_t>(t.z())};
    std::memcpy(out, i, 12);
    out += 12;
  }
  return std::make_shared<const std::string>(std::move(bytes));
}

// Points of the field-arrow grid through the workspace: about six arrows along its longest side and as many
// along the others as the same spacing fits (at least three where the workspace is not flat, one in the plane of
// a flat one: a planar phantom), inset from the bounds.
std::vector<Eigen::Vector3d> field_grid(const Eigen::AlignedBox3d& box) {
  const Eigen::Vector3d size = box.sizes();
  const double spacing = size.maxCoeff() / 6.0;
  std::array<int, 3> count{};
  for (int a = 0; a < 3; ++a) {
    const bool flat = size[a] < 0.2 * size.maxCoeff() && size[a] < 0.01;
    count[static_cast<std::size_t>(a)] =
        flat ? 1 : std::clamp(static_cast<int>(std::lround(size[a] / spacing)) + 1, 3, 7);
  }
  std::vector<Eigen::Vector3d> points;
  const auto coordinate = [&](int axis, int i) {
    const int n = count[static_cast<std::size_t>(axis)];
    if (n == 1) return box.center()[axis];
    const double inset = 0.1 * size[axis];
    return box.min()[axis] + inset + (size[axis] - 2 * inset) * i / (n - 1);
  };
  for (int i = 0; i < count[0]; ++i)
    for (int j = 0; j < count[1]; ++j)
      for (int k = 0; k < count[2]; ++k) points.emplace_back(coordinate(0, i), coordinate(1, j), coordinate(2, k));
  return points;
}

// Every scene of the folder, by file stem, sorted.
std::vector<std::string> list_scenarios(const std::filesystem::path& dir) {
  std::vector<std::string> names;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

}  // namespace

Scene load_session_scene(const std::filesystem::path& file) { return load_scene(file); }

TrainingSession::TrainingSession(SessionOptions options) : options_(std::move(options)) {
  scenarios_ = list_scenarios(options_.scenes_dir);
  start(options_.scene_file);
}

void TrainingSession::start(const std::filesystem::path& scene_file) {
  Scene scene = load_session_scene(scene_file);
  // The anatomy of the scene being left is reused when the new scene has the same one (generation takes a while).
  std::optional<anatomy::Anatomy> generated;
  if (!scene.anatomy.empty())
    generated = anatomy_ && anatomy_->name == scene.anatomy ? *anatomy_ : anatomy::generate(scene.anatomy);
  auto sim = std::make_unique<Simulation>(scene, InputSchedule::constant(scene.initial_field),
                                          generated ? &*generated : nullptr);
  const bool recording = options_.record_dir.has_value() || (record_ && record_->recording());
  const std::filesystem::path dir = options_.record_dir.value_or(options_.button_record_dir);
  if (record_ && record_->recording()) {
    record_->stop();
    // The folder's files are always the current run; the runs before it move into run-NNN/.
    if (record_->steps() > 0) {
      const std::filesystem::path archive = dir / fmt::format("run-{:03}", ++archived_runs_);
      std::filesystem::create_directories(archive);
      for (const char* name : {"inputs_applied.csv", "tip.csv", "session.json"}) {
        std::error_code ec;
        std::filesystem::rename(dir / name, archive / name, ec);
      }
    }
  }
  // Nothing of the old session changes until the new one is built.
  sim_ = std::move(sim);
  anatomy_ = std::move(generated);
  scene_file_ = scene_file;
  command_ = sim_->command();
  failure_.clear();
  target_path_.reset();
  if (anatomy_ && !scene.target.empty()) {
    target_path_ = target_path(*anatomy_, scene.target);
    target_s_ = target_path_->project(anatomy_->target(scene.target).reference_point()).s;
  }
  const TriangleMesh mesh = environment_mesh(sim_->scene(), anatomy_ ? &*anatomy_ : nullptr);
  mesh_ = mesh.vertices.empty() ? nullptr : pack_mesh(mesh);
  bounds_.setEmpty();
  for (const Eigen::Vector3d& v : mesh.vertices) bounds_.extend(v);
  if (mesh.vertices.empty()) {
    for (const Eigen::Vector3d& p : sim_->state().position) bounds_.extend(p);
    // Free space: the instrument's reach around its base.
    const double reach = sim_->rod().total_length();
    bounds_.extend(sim_->state().position.back() + Eigen::Vector3d::Constant(0.5 * reach));
    bounds_.extend(sim_->state().position.back() - Eigen::Vector3d::Constant(0.5 * reach));
  }
  grid_ = field_grid(bounds_);
  record_ = std::make_unique<SessionRecord>(scene_file_, sim_->time_step());
  record_->add(0.0, sim_->command(), sim_->state().position.back(), sim_->state().orientation.back());
  if (recording) record_->start(dir);
  ++generation_;
}

std::string TrainingSession::apply(const ClientMessage& message) {
  return std::visit(Overloaded{
                        [&](const CommandMessage& c) -> std::string {
                          if (c.field) command_.field = *c.field;
                          if (c.insertion_speed) command_.insertion_speed = *c.insertion_speed;
                          return {};
                        },
                        [&](const ResetMessage&) -> std::string {
                          start(scene_file_);
                          return {};
                        },
                        [&](const PauseMessage&) -> std::string {
                          paused_ = true;
                          return {};
                        },
                        [&](const ResumeMessage&) -> std::string {
                          paused_ = false;
                          return {};
                        },
                        [&](const ScenarioMessage& s) -> std::string {
                          if (std::find(scenarios_.begin(), scenarios_.end(), s.name) == scenarios_.end()) {
                            std::string names;
                            for (const std::string& n : scenarios_) names += (names.empty() ? "" : ", ") + n;
                            return "scenario.name: unknown scene \"" + s.name + "\" (expected one of " + names + ")";
                          }
                          try {
                            start(options_.scenes_dir / (s.name + ".yaml"));
                          } catch (const std::exception& e) {
                            return std::string("scenario ") + s.name + ": " + e.what();
                          }
                          return {};
                        },
                        [&](const SpeedMessage&) -> std::string { return {}; },
                        [&](const RecordMessage& r) -> std::string {
                          try {
                            if (r.on) {
                              record_->start(options_.record_dir.value_or(options_.button_record_dir));
                            } else {
                              record_->stop();
                            }
                          } catch (const InputError& e) {
                            return e.what();
                          }
                          return {};
                        },
                    },
                    message);
}

void TrainingSession::step() {
  if (!running()) return;
  try {
    sim_->step(command_);
  } catch (const SimulationError& e) {
    failure_ = e.what();
    return;
  }
  record_->add(sim_->time(), sim_->command(), sim_->state().position.back(), sim_->state().orientation.back());
}

double TrainingSession::target_distance() const {
  if (!target_path_) return -1.0;
  if (sim_->tip_in_target()) return 0.0;
  return std::max(0.0, target_s_ - target_path_->project(sim_->state().position.back()).s);
}

json TrainingSession::scene_message() const {
  const Scene& scene = sim_->scene();
  const Rod& rod = sim_->rod();
  json j;
  j["type"] = "scene";
  j["name"] = scene.name;
  j["scenario"] = scene_file_.stem().string();
  j["scenarios"] = scenarios_;
  j["generation"] = generation_;
  j["time_step"] = scene.time_step;
  j["mesh"] = mesh_ ? json{{"url", "/mesh.bin?generation=" + std::to_string(generation_)}, {"bytes", mesh_->size()}}
                    : json(nullptr);
  j["bounds"] = {{"min", vec(bounds_.min())}, {"max", vec(bounds_.max())}};
  j["p0"] = vec(Eigen::Vector3d::Zero());
  j["entry"] = {{"position", vec(scene.instrument.base.position)},
                {"direction", vec(scene.instrument.base.orientation * Eigen::Vector3d::UnitX())}};
  json centerlines = json::array();
  if (anatomy_) {
    for (const anatomy::Centerline& c : anatomy_->centerlines) {
      json points = json::array();
      const std::size_t every = std::max<std::size_t>(1, c.size() / 300);
      for (std::size_t i = 0; i < c.size(); i += every) points.push_back(vec(c.points()[i]));
      points.push_back(vec(c.points().back()));
      centerlines.push_back({{"name", c.name()}, {"points", points}});
    }
  }
  j["centerlines"] = centerlines;
  if (target_path_) {
    const anatomy::Target& t = anatomy_->target(scene.target);
    j["target"] = {{"name", t.name()}, {"point", vec(t.reference_point())}, {"path_length", target_s_}};
  } else {
    j["target"] = nullptr;
  }
  double radius = 0.0;
  for (const ElementProperties& e : rod.elements) radius = std::max(radius, e.outer_radius);
  json magnets = json::array();
  for (const MagnetSpec& m : scene.instrument.magnets) {
    magnets.push_back({{"at", m.at}, {"length", m.length}, {"outer_diameter", m.outer_diameter}});
  }
  j["instrument"] = {{"length", rod.total_length()},
                     {"nodes", rod.nodes()},
                     {"outer_radius", radius},
                     {"magnets", magnets},
                     {"advancer", sim_->has_advancer()}};
  json grid = json::array();
  for (const Eigen::Vector3d& p : grid_) grid.push_back(vec(p));
  j["field_grid"] = grid;
  j["emns"] = {{"describe", sim_->emns().describe()}, {"coils", sim_->emns().currents().size()}};
  j["contact_warning"] = options_.contact_warning;
  j["record_dir"] = std::filesystem::absolute(options_.record_dir.value_or(options_.button_record_dir)).string();
  return j;
}

json TrainingSession::state_message(const Telemetry& telemetry) const {
  const Simulation& sim = *sim_;
  const RodState& s = sim.state();
  json j;
  j["type"] = "state";
  j["t"] = sim.time();
  j["step"] = sim.totals().steps;
  j["generation"] = generation_;
  j["tip"] = {{"position", vec(s.position.back())},
              {"direction", vec(s.orientation.back() * Eigen::Vector3d::UnitX())}};
  json nodes = json::array();
  for (const Eigen::Vector3d& p : s.position) nodes.push_back(rounded(p, 1e7));  // 0.1 um
  j["nodes"] = nodes;
  json magnets = json::array();
  for (int i = 0; i < sim.rod().magnet_dipoles; ++i) {
    const NodeDipole& d = sim.rod().dipoles[static_cast<std::size_t>(i)];
    const auto n = static_cast<std::size_t>(d.node);
    magnets.push_back({{"position", rounded(s.position[n] + s.orientation[n] * d.offset, 1e7)},
                       {"direction", rounded((s.orientation[n] * d.moment).normalized(), 1e6)}});
  }
  j["magnets"] = magnets;
  j["field"] = vec(sim.command().field);
  j["command"] = {{"field", vec(command_.field)}, {"insertion_speed", command_.insertion_speed}};
  j["field_at_tip"] = vec(sim.emns().sample(s.position.back()).b);
  json grid = json::array();
  for (const Eigen::Vector3d& p : grid_) grid.push_back(rounded(sim.emns().sample(p).b, 1e9));  // 1 nT
  j["field_grid"] = grid;
  const Eigen::VectorXd currents = sim.emns().currents();
  if (currents.size() > 0) j["currents"] = std::vector<double>(currents.data(), currents.data() + currents.size());
  j["inserted_length"] = sim.inserted_length();
  j["insertion_speed"] = sim.command().insertion_speed;
  double total = 0.0, largest = 0.0;
  for (const RodContact& c : sim.contacts()) {
    total += c.normal_force;
    largest = std::max(largest, c.normal_force);
  }
  j["contact_force"] = total;
  j["max_contact_force"] = largest;
  j["contacts"] = sim.contacts().size();
  j["advancer_force"] = sim.advancer_force();
  const double distance = target_distance();
  j["target_distance"] = distance >= 0.0 ? json(distance) : json(nullptr);
  j["target_reached"] = sim.tip_in_target();
  j["first_reached"] = sim.first_reached() >= 0.0 ? json(sim.first_reached()) : json(nullptr);
  j["paused"] = paused_;
  j["failure"] = failure_.empty() ? json(nullptr) : json(failure_);
  j["recording"] = record_->recording();
  j["speed"] = telemetry.speed;
  j["real_time_factor"] = telemetry.real_time_factor;
  j["steps_per_second"] = telemetry.steps_per_second;
  j["state_rate"] = telemetry.state_rate;
  return j;
}

}  // namespace mcrsim::web
