// The `_mcrsim` extension: the simulation, its state, the navigation task and its batches. The Python package
// `mcrsim` (python/mcrsim/) builds the public API on it.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <optional>
#include <string>

#include "batch.hpp"
#include "mcrsim/anatomy/dimensions.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/sim/autopilot.hpp"
#include "mcrsim/sim/recorder.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/simulation.hpp"
#include "mcrsim/sim/snapshot.hpp"
#include "navigation.hpp"
#include "scene_source.hpp"

namespace py = pybind11;

namespace mcrsim::python {
namespace {

// One row of Simulation.contacts: the columns of contacts.csv.
struct ContactRow {
  double t;
  std::int32_t segment;
  double parameter, x, y, z, nx, ny, nz, fx, fy, fz, normal_force, gap;
};

// ---- numpy views of a simulation's state ----

py::array_t<double> vector3(const Eigen::Vector3d& v) {
  py::array_t<double> a(3);
  for (py::ssize_t k = 0; k < 3; ++k) a.mutable_at(k) = v[static_cast<int>(k)];
  return a;
}

py::array_t<double> node_positions(const Simulation& sim) {
  const RodState& s = sim.state();
  py::array_t<double> a({static_cast<py::ssize_t>(s.nodes()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < s.nodes(); ++i) {
    for (py::ssize_t k = 0; k < 3; ++k) m(i, k) = s.position[static_cast<std::size_t>(i)][static_cast<int>(k)];
  }
  return a;
}

py::array_t<double> node_quaternions(const Simulation& sim) {
  const RodState& s = sim.state();
  py::array_t<double> a({static_cast<py::ssize_t>(s.nodes()), py::ssize_t{4}});
  auto m = a.mutable_unchecked<2>();
  for (py::ssize_t i = 0; i < s.nodes(); ++i) {
    const Eigen::Quaterniond& q = s.orientation[static_cast<std::size_t>(i)];
    m(i, 0) = q.x();
    m(i, 1) = q.y();
    m(i, 2) = q.z();
    m(i, 3) = q.w();
  }
  return a;
}

py::array contacts(const Simulation& sim) {
  py::array_t<ContactRow> a(static_cast<py::ssize_t>(sim.contacts().size()));
  auto m = a.mutable_unchecked<1>();
  py::ssize_t i = 0;
  for (const RodContact& c : sim.contacts()) {
    m(i++) = ContactRow{sim.time(),   c.segment,    c.parameter, c.point.x(), c.point.y(), c.point.z(),    c.normal.x(),
                        c.normal.y(), c.normal.z(), c.force.x(), c.force.y(), c.force.z(), c.normal_force, c.end_gap};
  }
  return a;
}

// ---- scenes from dicts ----

YAML::Node to_yaml(const py::handle& value, const std::string& where) {
  if (value.is_none()) return YAML::Node(YAML::NodeType::Null);
  if (py::isinstance<py::bool_>(value)) return YAML::Node(value.cast<bool>() ? "true" : "false");
  if (py::isinstance<py::int_>(value)) return YAML::Node(py::str(value).cast<std::string>());
  if (py::isinstance<py::float_>(value)) return YAML::Node(py::repr(value).cast<std::string>());
  if (py::isinstance<py::str>(value)) return YAML::Node(value.cast<std::string>());
  if (py::isinstance<py::dict>(value)) {
    YAML::Node map(YAML::NodeType::Map);
    for (const auto& [k, v] : value.cast<py::dict>()) {
      const std::string key = py::str(k).cast<std::string>();
      map[key] = to_yaml(v, where.empty() ? key : where + "." + key);
    }
    return map;
  }
  if (py::hasattr(value, "tolist")) return to_yaml(value.attr("tolist")(), where);  // numpy arrays and scalars
  if (py::hasattr(value, "__fspath__")) return YAML::Node(py::str(value).cast<std::string>());
  if (py::isinstance<py::list>(value) || py::isinstance<py::tuple>(value)) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (const auto& v : value) seq.push_back(to_yaml(v, where));
    return seq;
  }
  if (py::hasattr(value, "__index__")) return YAML::Node(py::str(value.attr("__index__")()).cast<std::string>());
  if (py::hasattr(value, "__float__")) {
    return YAML::Node(py::repr(value.attr("__float__")()).cast<std::string>());
  }
  throw InputError(
      "scene dict", where,
      "a number, string, bool, list or dict, not " + py::str(py::type::of(value).attr("__name__")).cast<std::string>());
}

SceneSource source_from_dict(const py::dict& d, const std::optional<std::filesystem::path>& base_dir) {
  YAML::Emitter out;
  out << to_yaml(d, "");
  SceneSource source{out.c_str(), "scene dict",
                     std::filesystem::absolute(base_dir.value_or(std::filesystem::current_path()))};
  parse(source);  // every key checked now
  return source;
}

// ---- Simulation ----

class PySimulation {
 public:
  explicit PySimulation(SceneSource source) : source_(std::move(source)) {
    scene_ = parse(*source_);
    if (!scene_.anatomy.empty()) anatomy_ = shared_anatomy(scene_.anatomy);
    inputs_ = plan_run(scene_, std::nullopt, std::nullopt).inputs;
    sim_ = std::make_shared<Simulation>(scene_, inputs_, anatomy_.get());
  }
  // A view of an environment's simulation (not picklable: its parameters are the episode's).
  explicit PySimulation(std::shared_ptr<Simulation> sim) : sim_(std::move(sim)) {}

  Simulation& sim() { return *sim_; }
  const Simulation& sim() const { return *sim_; }
  const SceneSource& source() const {
    if (!source_) throw std::logic_error("this simulation belongs to an environment and is not picklable");
    return *source_;
  }

  void step(const std::optional<Eigen::Vector3d>& field, double speed, std::optional<double> insertion,
            const std::optional<PackedGradient>& gradient, const std::optional<Eigen::Vector3d>& force) {
    if (gradient && force) throw InputError("", "gradient", "expected a gradient or a force to command, not both");
    const py::gil_scoped_release release;
    if (!field && speed == 0.0 && !insertion && !gradient && !force) {
      sim_->step();
      return;
    }
    InputSample c;
    c.field = field.value_or(Eigen::Vector3d::Zero());
    c.insertion_speed = speed;
    c.insertion = insertion;
    c.gradient = gradient;
    c.force = force;
    sim_->step(c);
  }

  // As `mcrsim run`: the inputs file (else the scene's), the duration (else the scene's, else the inputs' end),
  // from the current state; the tip at every step, and optionally the CLI's files in `out`.
  py::dict run(const std::optional<std::filesystem::path>& inputs, std::optional<double> duration,
               const std::optional<std::filesystem::path>& out) {
    const RunPlan plan = plan_run(sim_->scene(), inputs, duration);
    if (!std::isfinite(plan.duration) || plan.duration < 0.0) {
      throw InputError("duration", "", "expected a duration in seconds, 0 or more");
    }
    const long steps = std::lround(plan.duration / sim_->time_step());
    std::optional<RunRecorder> recorder;
    if (out) recorder.emplace(*out, sim_->scene().shape_every);
    std::vector<double> rows;
    rows.reserve(static_cast<std::size_t>(steps + 1) * 8);
    auto record = [&] {
      const Eigen::Vector3d& p = sim_->state().position.back();
      const Eigen::Quaterniond& q = sim_->state().orientation.back();
      for (double v : {sim_->time(), p.x(), p.y(), p.z(), q.x(), q.y(), q.z(), q.w()}) rows.push_back(v);
      if (recorder) recorder->record(*sim_);
    };
    std::string error;
    const auto start = std::chrono::steady_clock::now();
    {
      const py::gil_scoped_release release;
      record();
      try {
        for (long k = 0; k < steps; ++k) {
          sim_->step(plan.inputs.at(sim_->time() + sim_->time_step()));
          record();
        }
      } catch (const SimulationError& e) {
        error = e.what();
      }
      if (recorder) {
        recorder->finish(*sim_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), error);
      }
    }
    if (!error.empty()) throw SimulationError(error);
    const auto n = static_cast<py::ssize_t>(rows.size() / 8);
    py::array_t<double> table({n, py::ssize_t{8}});
    std::copy(rows.begin(), rows.end(), table.mutable_data());
    py::dict result;
    result["t"] = table[py::make_tuple(py::slice(0, n, 1), 0)];
    result["tip_position"] = table[py::make_tuple(py::slice(0, n, 1), py::slice(1, 4, 1))];
    result["tip_quaternion"] = table[py::make_tuple(py::slice(0, n, 1), py::slice(4, 8, 1))];
    return result;
  }

 private:
  std::optional<SceneSource> source_;
  Scene scene_;
  std::shared_ptr<const anatomy::Anatomy> anatomy_;
  InputSchedule inputs_ = InputSchedule::constant(Eigen::Vector3d::Zero());
  std::shared_ptr<Simulation> sim_;
};

py::dict totals(const Simulation& sim) {
  const SimulationTotals& t = sim.totals();
  py::dict d;
  d["steps"] = t.steps;
  d["newton_iterations"] = t.newton_iterations;
  d["substeps"] = t.substeps;
  d["contacts"] = t.contacts;
  d["max_contact_force"] = t.max_contact_force;
  d["max_total_contact_force"] = t.max_total_contact_force;
  d["contact_force_sum"] = t.contact_force_sum;
  d["max_advancer_force"] = t.max_advancer_force;
  d["tip_path_length"] = t.tip_path_length;
  d["max_current"] = t.max_current;
  d["saturated_steps"] = t.saturated_steps;
  d["max_saturation_error"] = t.max_saturation_error;
  d["steps_outside_workspace"] = t.steps_outside_workspace;
  d["commands_outside_workspace"] = t.commands_outside_workspace;
  return d;
}

py::tuple outcome_tuple(const StepOutcome& o) {
  return py::make_tuple(o.reward, o.terminated, o.truncated, o.error, o.progress, o.contact_force);
}

py::array_t<double> observation_array(const std::vector<double>& v, py::ssize_t rows, py::ssize_t size) {
  py::array_t<double> a({rows, size});
  std::copy(v.begin(), v.end(), a.mutable_data());
  return a;
}

}  // namespace
}  // namespace mcrsim::python

PYBIND11_MODULE(_mcrsim, m) {
  using namespace mcrsim;
  using namespace mcrsim::python;
  m.doc() = "mcrsim: magnetic continuum robot simulation (C++ core)";

  // Errors: bad input as for the CLI (exit status 2 there), a simulation that cannot go on (exit status 3).
  static py::exception<InputError> scene_error(m, "SceneError", PyExc_ValueError);
  static py::exception<SimulationError> simulation_error(m, "SimulationError", PyExc_RuntimeError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      scene_error(e.what());
    } catch (const SimulationError& e) {
      simulation_error(e.what());
    }
  });

  PYBIND11_NUMPY_DTYPE(ContactRow, t, segment, parameter, x, y, z, nx, ny, nz, fx, fy, fz, normal_force, gap);

  py::class_<SceneSource>(m, "SceneSource")
      .def_static("from_file", &SceneSource::from_file, py::arg("path"))
      .def_static("from_dict", &source_from_dict, py::arg("scene"), py::arg("base_dir") = std::nullopt)
      .def_readonly("text", &SceneSource::text)
      .def_readonly("label", &SceneSource::label)
      .def_readonly("base_dir", &SceneSource::base_dir)
      .def(py::pickle([](const SceneSource& s) { return py::make_tuple(s.text, s.label, s.base_dir.string()); },
                      [](const py::tuple& t) {
                        return SceneSource{t[0].cast<std::string>(), t[1].cast<std::string>(),
                                           std::filesystem::path(t[2].cast<std::string>())};
                      }));

  py::class_<PySimulation>(m, "Simulation")
      .def(py::init<SceneSource>(), py::arg("source"))
      .def("step", &PySimulation::step, py::arg("field") = std::nullopt, py::arg("insertion_speed") = 0.0,
           py::arg("insertion") = std::nullopt, py::arg("gradient") = std::nullopt, py::arg("force") = std::nullopt)
      .def("run", &PySimulation::run, py::arg("inputs") = std::nullopt, py::arg("duration") = std::nullopt,
           py::arg("out") = std::nullopt)
      .def_property_readonly("source", &PySimulation::source)
      .def_property_readonly("name", [](const PySimulation& s) { return s.sim().scene().name; })
      .def_property_readonly("t", [](const PySimulation& s) { return s.sim().time(); })
      .def_property_readonly("time_step", [](const PySimulation& s) { return s.sim().time_step(); })
      .def_property_readonly("steps", [](const PySimulation& s) { return s.sim().totals().steps; })
      .def_property_readonly("tip_position",
                             [](const PySimulation& s) { return vector3(s.sim().state().position.back()); })
      .def_property_readonly(
          "tip_direction",
          [](const PySimulation& s) { return vector3(s.sim().state().orientation.back() * Eigen::Vector3d::UnitX()); })
      .def_property_readonly("node_positions", [](const PySimulation& s) { return node_positions(s.sim()); })
      .def_property_readonly("node_quaternions", [](const PySimulation& s) { return node_quaternions(s.sim()); })
      .def_property_readonly("node_arc_lengths",
                             [](const PySimulation& s) {
                               const std::vector<double>& a = s.sim().rod().arc_length;
                               return py::array_t<double>(static_cast<py::ssize_t>(a.size()), a.data());
                             })
      .def_property_readonly("inserted_length", [](const PySimulation& s) { return s.sim().inserted_length(); })
      .def_property_readonly("total_length", [](const PySimulation& s) { return s.sim().rod().total_length(); })
      .def_property_readonly("has_advancer", [](const PySimulation& s) { return s.sim().has_advancer(); })
      .def_property_readonly("advancer_force", [](const PySimulation& s) { return s.sim().advancer_force(); })
      .def_property_readonly("contacts", [](const PySimulation& s) { return contacts(s.sim()); })
      .def_property_readonly(
          "field_at_tip",
          [](const PySimulation& s) { return vector3(s.sim().emns().sample(s.sim().state().position.back()).b); })
      .def_property_readonly("commanded_field", [](const PySimulation& s) { return vector3(s.sim().command().field); })
      .def_property_readonly("currents",
                             [](const PySimulation& s) {
                               const Eigen::VectorXd c = s.sim().emns().currents();
                               return py::array_t<double>(static_cast<py::ssize_t>(c.size()), c.data());
                             })
      .def_property_readonly("has_target", [](const PySimulation& s) { return s.sim().has_target(); })
      .def_property_readonly("tip_in_target", [](const PySimulation& s) { return s.sim().tip_in_target(); })
      .def_property_readonly("first_reached",
                             [](const PySimulation& s) {
                               return s.sim().first_reached() >= 0.0 ? py::cast(s.sim().first_reached()) : py::none();
                             })
      .def_property_readonly("totals", [](const PySimulation& s) { return totals(s.sim()); })
      .def_property_readonly("energy",
                             [](const PySimulation& s) {
                               const RodEnergy e = s.sim().energy();
                               py::dict d;
                               d["elastic"] = e.elastic;
                               d["kinetic"] = e.kinetic;
                               d["magnetic"] = e.magnetic;
                               d["gravity"] = e.gravity;
                               return d;
                             })
      .def("save_state", [](const PySimulation& s) { return py::bytes(to_bytes(s.sim().save_state())); })
      .def("load_state",
           [](PySimulation& s, const py::bytes& b) { s.sim().load_state(snapshot_from_bytes(std::string_view(b))); });

  py::class_<NavigationSettings>(m, "NavigationSettings")
      .def(py::init<>())
      .def_readwrite("target", &NavigationSettings::target)
      .def_readwrite("field_magnitude", &NavigationSettings::field_magnitude)
      .def_readwrite("max_turn_rate", &NavigationSettings::max_turn_rate)
      .def_readwrite("max_insertion_speed", &NavigationSettings::max_insertion_speed)
      .def_readwrite("time_limit", &NavigationSettings::time_limit)
      .def_readwrite("shape_points", &NavigationSettings::shape_points)
      .def_readwrite("shape_spacing", &NavigationSettings::shape_spacing)
      .def_readwrite("progress_reward", &NavigationSettings::progress_reward)
      .def_readwrite("force_threshold", &NavigationSettings::force_threshold)
      .def_readwrite("force_penalty", &NavigationSettings::force_penalty)
      .def_readwrite("target_bonus", &NavigationSettings::target_bonus)
      .def_readwrite("failure_penalty", &NavigationSettings::failure_penalty);

  py::class_<Randomization>(m, "Randomization")
      .def(py::init<>())
      .def_readwrite("stiffness", &Randomization::stiffness)
      .def_readwrite("remanence", &Randomization::remanence)
      .def_readwrite("field", &Randomization::field)
      .def_readwrite("friction_min", &Randomization::friction_min)
      .def_readwrite("friction_max", &Randomization::friction_max)
      .def_readwrite("anatomy_variants", &Randomization::anatomy_variants);

  py::class_<EpisodeParameters>(m, "EpisodeParameters")
      .def(py::init<>())
      .def_readwrite("stiffness_scale", &EpisodeParameters::stiffness_scale)
      .def_readwrite("remanence_scale", &EpisodeParameters::remanence_scale)
      .def_readwrite("field_magnitude", &EpisodeParameters::field_magnitude)
      .def_readwrite("friction", &EpisodeParameters::friction)
      .def_readwrite("anatomy_variant", &EpisodeParameters::anatomy_variant);

  py::class_<NavigationTask>(m, "NavigationTask")
      .def(py::init<SceneSource, NavigationSettings, Randomization>(), py::arg("source"), py::arg("settings"),
           py::arg("randomization"), py::call_guard<py::gil_scoped_release>())
      .def("reset", &NavigationTask::reset, py::arg("seed") = std::nullopt, py::arg("parameters") = std::nullopt,
           py::arg("randomization") = std::nullopt, py::call_guard<py::gil_scoped_release>())
      .def("step",
           [](NavigationTask& t, const py::array_t<double, py::array::c_style | py::array::forcecast>& action) {
             if (action.size() != NavigationTask::kActionSize) {
               throw std::invalid_argument("expected an action of " + std::to_string(NavigationTask::kActionSize) +
                                           " numbers, got " + std::to_string(action.size()));
             }
             StepOutcome o;
             {
               const py::gil_scoped_release release;
               o = t.step(action.data());
             }
             return outcome_tuple(o);
           })
      .def("step_observe",
           [](NavigationTask& t, const py::array_t<double, py::array::c_style | py::array::forcecast>& action) {
             // One call per environment step: the outcome, the observation and the numbers of the info dict.
             if (action.size() != NavigationTask::kActionSize) {
               throw std::invalid_argument("expected an action of " + std::to_string(NavigationTask::kActionSize) +
                                           " numbers, got " + std::to_string(action.size()));
             }
             py::array_t<double> obs(t.observation_size());
             StepOutcome o;
             double distance = 0.0;
             {
               const py::gil_scoped_release release;
               o = t.step(action.data());
               t.observe(obs.mutable_data());
               distance = (t.simulation().state().position.back() - t.target().reference_point()).norm();
             }
             return py::make_tuple(obs, o.reward, o.terminated, o.truncated,
                                   o.error.empty() ? py::object(py::none()) : py::object(py::str(o.error)), o.progress,
                                   o.contact_force, t.simulation().time(), t.path_progress(), distance);
           })
      .def("observe",
           [](const NavigationTask& t) {
             py::array_t<double> a(t.observation_size());
             t.observe(a.mutable_data());
             return a;
           })
      .def_property_readonly("observation_size", &NavigationTask::observation_size)
      .def(
          "run_steps",
          [](NavigationTask& t, const py::array_t<double, py::array::c_style | py::array::forcecast>& actions) {
            // The environment's step loop in C++ alone (step, observe, reset at the end of an episode): the
            // reference for the cost of a step from Python. Returns the wall time, s.
            if (actions.ndim() != 2 || actions.shape(1) != NavigationTask::kActionSize) {
              throw std::invalid_argument("expected actions of shape (k, 3)");
            }
            const py::gil_scoped_release release;
            std::vector<double> obs(static_cast<std::size_t>(t.observation_size()));
            const auto start = std::chrono::steady_clock::now();
            for (py::ssize_t i = 0; i < actions.shape(0); ++i) {
              t.step(actions.data() + i * NavigationTask::kActionSize);
              t.observe(obs.data());
              if (t.done()) t.reset(std::nullopt);
            }
            return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
          },
          py::arg("actions"))
      .def(
          "action_towards",
          [](const NavigationTask& t, const Eigen::Vector3d& d, double speed) {
            return vector3(t.action_towards(d, speed));
          },
          py::arg("direction"), py::arg("speed"))
      .def_property_readonly("simulation", [](const NavigationTask& t) { return PySimulation(t.shared_simulation()); })
      .def_property_readonly("parameters", &NavigationTask::parameters)
      .def_property_readonly("target_name", [](const NavigationTask& t) { return t.settings().target; })
      .def_property_readonly("target_point",
                             [](const NavigationTask& t) { return vector3(t.target().reference_point()); })
      .def_property_readonly("anatomy_name", [](const NavigationTask& t) { return t.anatomy().name; })
      .def_property_readonly("path",
                             [](const NavigationTask& t) {
                               const auto& p = t.path().points();
                               py::array_t<double> a({static_cast<py::ssize_t>(p.size()), py::ssize_t{3}});
                               auto w = a.mutable_unchecked<2>();
                               for (py::ssize_t i = 0; i < w.shape(0); ++i) {
                                 for (py::ssize_t k = 0; k < 3; ++k)
                                   w(i, k) = p[static_cast<std::size_t>(i)][static_cast<int>(k)];
                               }
                               return a;
                             })
      .def_property_readonly("centerlines",
                             [](const NavigationTask& t) {
                               py::list out;
                               for (const anatomy::Centerline& c : t.anatomy().centerlines) {
                                 py::array_t<double> a({static_cast<py::ssize_t>(c.size()), py::ssize_t{4}});
                                 auto w = a.mutable_unchecked<2>();
                                 for (py::ssize_t i = 0; i < w.shape(0); ++i) {
                                   const auto u = static_cast<std::size_t>(i);
                                   for (py::ssize_t k = 0; k < 3; ++k) w(i, k) = c.points()[u][static_cast<int>(k)];
                                   w(i, 3) = c.radii()[u];
                                 }
                                 out.append(py::make_tuple(c.name(), a));
                               }
                               return out;
                             })
      .def_property_readonly("anatomy_dimensions",
                             [](const NavigationTask& t) {
                               const anatomy::Dimensions d = anatomy::dimension_variant(
                                   t.anatomy().name, static_cast<std::uint64_t>(t.parameters().anatomy_variant));
                               py::dict out;
                               out["radius_scale"] = d.radius_scale;
                               out["length_scale"] = d.length_scale;
                               return out;
                             })
      .def_property_readonly("path_progress", &NavigationTask::path_progress)
      .def_property_readonly("path_length", [](const NavigationTask& t) { return t.path().length(); })
      .def_property_readonly("field", [](const NavigationTask& t) { return vector3(t.field()); })
      .def_property_readonly("done", &NavigationTask::done)
      .def_property_readonly("episode_steps", &NavigationTask::episode_steps);

  py::class_<NavigationBatch>(m, "NavigationBatch")
      .def(py::init([](const SceneSource& source, const NavigationSettings& settings, const Randomization& r, int n,
                       int threads) {
             if (n < 1) throw std::invalid_argument("expected at least one environment");
             const py::gil_scoped_release release;
             std::vector<std::unique_ptr<NavigationTask>> tasks;
             for (int i = 0; i < n; ++i) tasks.push_back(std::make_unique<NavigationTask>(source, settings, r));
             return std::make_unique<NavigationBatch>(std::move(tasks), threads);
           }),
           py::arg("source"), py::arg("settings"), py::arg("randomization"), py::arg("n"), py::arg("threads"))
      .def_property_readonly("size", &NavigationBatch::size)
      .def_property_readonly("threads", &NavigationBatch::threads)
      .def("task", &NavigationBatch::task, py::return_value_policy::reference_internal)
      .def(
          "reset",
          [](NavigationBatch& b, const std::vector<std::optional<std::uint64_t>>& seeds,
             const std::vector<std::optional<EpisodeParameters>>& parameters,
             const std::optional<Randomization>& randomization) {
            std::vector<double> obs;
            {
              const py::gil_scoped_release release;
              obs = b.reset(seeds, parameters, randomization);
            }
            return observation_array(obs, b.size(), b.task(0).observation_size());
          },
          py::arg("seeds"), py::arg("parameters") = std::vector<std::optional<EpisodeParameters>>{},
          py::arg("randomization") = std::nullopt)
      .def("step", [](NavigationBatch& b,
                      const py::array_t<double, py::array::c_style | py::array::forcecast>& actions) {
        if (actions.ndim() != 2 || actions.shape(0) != b.size() || actions.shape(1) != NavigationTask::kActionSize) {
          throw std::invalid_argument("expected actions of shape (" + std::to_string(b.size()) + ", " +
                                      std::to_string(NavigationTask::kActionSize) + ")");
        }
        BatchStep s;
        {
          const py::gil_scoped_release release;
          s = b.step(actions.data());
        }
        const py::ssize_t n = b.size(), size = b.task(0).observation_size();
        py::array_t<double> rewards(n), progress(n), force(n);
        py::array_t<bool> terminated(n), truncated(n);
        py::list errors;
        for (py::ssize_t i = 0; i < n; ++i) {
          const StepOutcome& o = s.outcomes[static_cast<std::size_t>(i)];
          rewards.mutable_at(i) = o.reward;
          terminated.mutable_at(i) = o.terminated;
          truncated.mutable_at(i) = o.truncated;
          progress.mutable_at(i) = o.progress;
          force.mutable_at(i) = o.contact_force;
          errors.append(o.error);
        }
        return py::make_tuple(observation_array(s.observations, n, size), rewards, terminated, truncated, errors,
                              observation_array(s.final_observations, n, size), progress, force);
      });

  py::class_<Autopilot>(m, "Autopilot")
      .def(py::init([](const std::string& anatomy_name, const std::string& target, double field, double speed) {
             AutopilotSettings s;
             s.field = field;
             s.insertion_speed = speed;
             s.planar = anatomy_name.rfind("planar", 0) == 0;
             return Autopilot(*shared_anatomy(anatomy_name), target, s);
           }),
           py::arg("anatomy"), py::arg("target"), py::arg("field") = 0.02, py::arg("insertion_speed") = 0.02)
      .def(
          "command",
          [](Autopilot& a, const PySimulation& sim) {
            const InputSample c = a.command(sim.sim());
            return py::make_tuple(vector3(c.field), c.insertion_speed);
          },
          py::arg("simulation"))
      .def_property_readonly("progress", &Autopilot::progress);
}
