#include "mcrsim/scene/scene.hpp"

#include <cmath>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/field/emns_factory.hpp"
#include "mcrsim/scene/presets.hpp"

namespace mcrsim {

namespace {
// Plausible ranges: a value outside them is almost always a unit mistake (millimetres for metres, MPa for Pa).
const Range kLength{1e-4, 10.0, "a length in metres between 1e-4 and 10 (SI units: 0.11 for 110 mm)"};
const Range kDiameter{1e-5, 0.05, "a diameter in metres between 1e-5 and 0.05 (SI units: 1.0e-3 for 1 mm)"};
const Range kInnerDiameter{0.0, 0.05, "a diameter in metres between 0 and 0.05 (SI units: 0.8e-3 for 0.8 mm)"};
const Range kYoung{1e3, 1e12, "a Young's modulus in pascals between 1e3 and 1e12 (SI units: 40e6 for 40 MPa)"};
const Range kPoisson{0.0, 0.5, "a Poisson ratio between 0 and 0.5"};
const Range kDensity{10.0, 3e4, "a density in kg/m^3 between 10 and 30000"};
const Range kRemanence{0.0, 2.5, "a remanence in tesla between 0 and 2.5"};
const Range kMagnetization{-2e6, 2e6, "a magnetisation in A/m between -2e6 and 2e6"};

SegmentSpec parse_segment(const YamlReader& r) {
  SegmentSpec s;
  s.length = r.number("length", kLength);
  s.outer_diameter = r.number("outer_diameter", kDiameter);
  s.inner_diameter = r.number("inner_diameter", 0.0, kInnerDiameter);
  if (s.inner_diameter >= s.outer_diameter) {
    r.fail("inner_diameter", "expected an inner diameter smaller than outer_diameter");
  }
  s.young_modulus = r.number("young_modulus", kYoung);
  s.poisson_ratio = r.number("poisson_ratio", 0.45, kPoisson);
  s.density = r.number("density", 1100.0, kDensity);
  s.elements = r.integer("elements", 0, 1, 100000);
  if (s.elements == 0) {
    // Node density per metre instead of a count (the paper's "1.15 nodes/cm" is node_density: 115).
    const double density = r.number("node_density", Range{0.1, 1e5, "nodes per metre between 0.1 and 1e5"});
    s.elements = std::max(1, static_cast<int>(std::lround(density * s.length)));
  }
  s.magnetization = r.number("magnetization", 0.0, kMagnetization);
  r.finish();
  return s;
}

MagnetSpec parse_magnet(const YamlReader& r, double total_length, bool gradient_force) {
  MagnetSpec m;
  m.gradient_force = r.boolean("gradient_force", gradient_force);
  m.at = r.number("at", Range{0.0, total_length, "an arc length back from the tip within the instrument's length"});
  m.length = r.number("length", Range{1e-5, 0.1, "a magnet length in metres between 1e-5 and 0.1"});
  m.outer_diameter = r.number("outer_diameter", kDiameter);
  m.inner_diameter = r.number("inner_diameter", 0.0, kInnerDiameter);
  if (m.inner_diameter >= m.outer_diameter) {
    r.fail("inner_diameter", "expected an inner diameter smaller than outer_diameter");
  }
  m.remanence = r.number("remanence", kRemanence);
  m.density = r.number("density", 7500.0, kDensity);
  if (r.has("direction")) {
    const Eigen::Vector3d d = r.vector3("direction");
    if (d.norm() < 1e-9) r.fail("direction", "expected a non-zero direction vector");
    m.direction = d.normalized();
  }
  r.finish();
  return m;
}

}  // namespace

double InstrumentSpec::total_length() const {
  double total = 0.0;
  for (const auto& s : segments) total += s.length;
  return total;
}

Scene parse_scene(const YamlReader& root, const std::filesystem::path& scene_dir) {
  Scene scene;
  scene.file = root.file();
  scene.name = root.string("name", std::filesystem::path(root.file()).stem().string());
  // A Table I preset gives the instrument and the paper's time step and friction; the scene may override each.
  const YamlReader instrument = root.map("instrument");
  const InstrumentPreset* preset = nullptr;
  if (instrument.has("preset")) {
    preset = &instrument_preset(instrument.choice("preset", instrument_preset_names(), ""));
  }
  scene.time_step = root.number("time_step", preset ? preset->time_step : 0.02,
                                Range{1e-6, 1.0, "a time step in seconds between 1e-6 and 1"});
  if (root.has("duration")) {
    scene.duration = root.number("duration", Range{0.0, 1e6, "a duration in seconds between 0 and 1e6"});
  }
  scene.solver.gravity = root.vector3("gravity", Eigen::Vector3d::Zero());
  if (scene.solver.gravity.norm() > 1e3) root.fail("gravity", "expected an acceleration in m/s^2 below 1000");
  scene.shape_every = root.integer("shape_every", 10, 1, 1000000);

  if (preset) scene.contact.friction = preset->friction;
  if (const auto contact = root.optional_map("contact")) {
    scene.contact.friction =
        contact->number("friction", scene.contact.friction, Range{0.0, 2.0, "a friction coefficient between 0 and 2"});
    // Defaults from ContactSpec, the same as for a scene without a contact block.
    scene.contact.distance = contact->number("distance", scene.contact.distance,
                                             Range{0.0, 0.05, "a distance in metres between 0 and 0.05"});
    scene.contact.alarm_distance = contact->number("alarm_distance", scene.contact.alarm_distance,
                                                   Range{0.0, 0.1, "a distance in metres between 0 and 0.1"});
    scene.contact.walls = contact->choice("walls", {"mesh", "distance_field"}, "mesh") == "distance_field"
                              ? ContactSpec::Walls::distance_field
                              : ContactSpec::Walls::mesh;
    contact->finish();
  }

  if (const auto solver = root.optional_map("solver")) {
    scene.solver.newton_tolerance = solver->number("newton_tolerance", scene.solver.newton_tolerance,
                                                   Range{1e-14, 1e-2, "a tolerance between 1e-14 and 1e-2"});
    scene.solver.max_iterations = solver->integer("max_iterations", scene.solver.max_iterations, 1, 1000);
    scene.solver.max_halvings = solver->integer("max_halvings", scene.solver.max_halvings, 0, 12);
    solver->finish();
  }

  scene.base_given = instrument.has("base");
  scene.instrument.base = instrument.pose("base");
  if (preset && !instrument.has("segments")) {
    scene.instrument.segments = preset->segments;
  } else {
    for (const YamlReader& seg : instrument.sequence_of_maps("segments")) {
      scene.instrument.segments.push_back(parse_segment(seg));
    }
  }
  const double total = scene.instrument.total_length();
  if (instrument.has("insertion")) {
    scene.instrument.insertion =
        instrument.number("insertion", Range{0.0, total, "an inserted length between 0 and the instrument's length"});
  }
  if (const auto advancer = instrument.optional_map("advancer")) {
    if (!scene.instrument.insertion) {
      advancer->fail("max_force", "an advancer only with instrument.insertion (the inserted length at t = 0)");
    }
    if (advancer->has("max_force")) {
      scene.instrument.max_advancer_force =
          advancer->number("max_force", Range{1e-4, 100.0, "a force limit in newtons between 1e-4 and 100"});
    }
    advancer->finish();
  }
  // instrument.gradient_force: false drops the gradient force on every magnet (and magnetised segment) at once, for
  // the paper's torque-only model; a magnet's own gradient_force overrides it.
  scene.instrument.gradient_force = instrument.boolean("gradient_force", true);
  if (preset && !instrument.has("magnets")) {
    scene.instrument.magnets = preset->magnets;
    for (MagnetSpec& m : scene.instrument.magnets) m.gradient_force = scene.instrument.gradient_force;
  } else {
    for (const YamlReader& magnet : instrument.optional_sequence_of_maps("magnets")) {
      scene.instrument.magnets.push_back(parse_magnet(magnet, total, scene.instrument.gradient_force));
    }
  }
  if (const auto damping = instrument.optional_map("damping")) {
    scene.solver.rayleigh_stiffness =
        damping->number("rayleigh_stiffness", scene.solver.rayleigh_stiffness,
                        Range{0.0, 100.0, "a stiffness damping in seconds between 0 and 100"});
    scene.solver.rayleigh_mass = damping->number("rayleigh_mass", scene.solver.rayleigh_mass,
                                                 Range{0.0, 1e4, "a mass damping in 1/s between 0 and 1e4"});
    damping->finish();
  }
  instrument.finish();

  // Without an emns section the instrument sits in a zero uniform field.
  const YamlReader emns =
      root.optional_map("emns").value_or(YamlReader(YAML::Node(YAML::NodeType::Map), root.file(), "emns"));
  scene.initial_field = emns.vector3("field", Eigen::Vector3d::Zero());
  if (scene.initial_field.norm() > 1.0)
    emns.fail("field", "expected a field in tesla below 1 T (SI units: 0.02 for 20 mT)");
  scene.emns = read_emns_spec(emns, scene_dir);

  for (const YamlReader& env : root.optional_sequence_of_maps("environment")) {
    EnvironmentMesh m;
    if (env.has("anatomy")) {
      m.anatomy = env.choice("anatomy", anatomy::anatomy_names(), "");
    } else {
      m.mesh = scene_dir / env.string("mesh");
    }
    m.scale = env.number("scale", 1.0, Range{1e-9, 1e3, "a scale factor to metres (0.001 for millimetres)"});
    m.pose = env.pose("pose");
    m.flip_normals = env.boolean("flip_normals", false);
    env.finish();
    scene.environment.push_back(m);
  }
  if (root.has("inputs")) scene.inputs = scene_dir / root.string("inputs");
  if (const auto task = root.optional_map("task")) {
    scene.anatomy = task->choice("anatomy", anatomy::anatomy_names(), "");
    scene.target = task->string("target", "");
    task->finish();
    scene.environment.push_back(EnvironmentMesh{{}, scene.anatomy, 1.0, Pose{}, false});
  }
  root.finish();
  return scene;
}

Scene load_scene(const std::filesystem::path& path) {
  const YamlReader root = YamlReader::load_file(path.string());
  return parse_scene(root, path.parent_path());
}

}  // namespace mcrsim
