// mcrsim run SCENE.yaml [--inputs F.csv] [--duration S] [--out DIR] [--shape-every N] [--quiet]
//            [--autopilot [--target NAME] [--autopilot-speed V] [--autopilot-field B] ...]
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <stdexcept>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/autopilot.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim::app {
namespace {

struct RunOptions {
  std::string scene;
  std::string inputs;
  double duration = -1.0;
  std::string out = "out";
  int shape_every = 0;
  bool quiet = false;
  bool autopilot = false;
  std::string target;
  AutopilotSettings steering;
};

// The autopilot of a task scene: follows the anatomy's centerline to the task's (or the named) target.
Autopilot make_autopilot(const Scene& scene, const RunOptions& o, const anatomy::Anatomy& a) {
  const std::string target = o.target.empty() ? scene.target : o.target;
  if (target.empty())
    throw InputError(scene.file.string(), "task.target", "a target for --autopilot (or --target NAME)");
  AutopilotSettings settings = o.steering;
  settings.planar = scene.anatomy.rfind("planar", 0) == 0;
  try {
    return Autopilot(a, target, settings);
  } catch (const std::invalid_argument& e) {
    throw InputError(scene.file.string(), "task.target", std::string("a target the autopilot can reach: ") + e.what());
  } catch (const std::out_of_range&) {
    std::string names;
    for (const anatomy::Target& t : a.targets) names += (names.empty() ? "" : ", ") + t.name();
    throw InputError("--target", target, "a target of " + scene.anatomy + " (" + names + ")");
  }
}

// A one-line progress bar on stderr, redrawn at most ten times a second.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  void update(const Simulation& sim, double duration, double wall) {
    const double t = sim.time();
    const long steps = sim.totals().steps;
    if (!enabled_ || (wall - last_ < 0.1 && t < duration)) return;
    last_ = wall;
    const SimulationTotals& n = sim.totals();
    const std::string warnings = emns_warnings(n.saturated_steps, n.max_saturation_error, n.steps_outside_workspace,
                                               n.commands_outside_workspace);
    const int width = 30;
    const double fraction = duration > 0 ? std::min(1.0, t / duration) : 1.0;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%  t = %.2f / %.2f s  %.0f steps/s ", filled,
                 "==============================", width - filled, "", 100 * fraction, t, duration,
                 wall > 0 ? static_cast<double>(steps) / wall : 0.0);
    if (!warnings.empty()) std::fprintf(stderr, " ! %s ", warnings.c_str());
    std::fflush(stderr);
  }
  void done() {
    if (enabled_) std::fprintf(stderr, "\n");
  }

 private:
  bool enabled_;
  double last_ = -1.0;
};

int run(const RunOptions& o) {
  // Every input is read and checked before anything is written.
  Scene scene = load_scene(o.scene);
  const std::optional<double> asked = o.duration >= 0 ? std::optional<double>(o.duration) : std::nullopt;
  // The autopilot replaces the inputs file: it runs for --duration, else the scene's, else 60 s.
  const RunPlan plan =
      o.autopilot
          ? RunPlan{InputSchedule::constant(scene.initial_field), asked.value_or(scene.duration.value_or(60.0))}
          : plan_run(scene, o.inputs.empty() ? std::nullopt : std::optional<std::filesystem::path>(o.inputs), asked);
  if (o.shape_every > 0) scene.shape_every = o.shape_every;

  // The autopilot's anatomy is generated once, for the autopilot and the simulation.
  std::optional<anatomy::Anatomy> generated;
  std::optional<Autopilot> autopilot;
  if (o.autopilot) {
    if (scene.anatomy.empty()) {
      throw InputError(scene.file.string(), "task.anatomy",
                       "a task with a generated anatomy for --autopilot to follow");
    }
    generated = anatomy::generate(scene.anatomy);
    autopilot = make_autopilot(scene, o, *generated);
  }
  Controller controller;
  if (autopilot) controller = [&](const Simulation& sim) { return autopilot->command(sim); };

  ProgressBar progress(!o.quiet && isatty(STDERR_FILENO));
  const RunResult result = run_scene(
      scene, plan.inputs, plan.duration, o.out,
      [&](const Simulation& sim, double duration, double wall) { progress.update(sim, duration, wall); }, controller,
      generated ? &*generated : nullptr);
  progress.done();
  const std::string warnings = emns_warnings(result.saturated_steps, result.max_saturation_error,
                                             result.steps_outside_workspace, result.commands_outside_workspace);
  if (!warnings.empty()) {
    std::fprintf(stderr, "warning: %s (see currents.csv and summary.json in %s)\n", warnings.c_str(), o.out.c_str());
  }
  if (!result.finished()) throw SimulationError(result.error);
  if (!o.quiet) {
    const Eigen::Vector3d& tip = result.tip_position;
    std::printf("%s: %ld steps, %.2f s simulated in %.3f s wall (%.0f steps/s); tip at [%.5f, %.5f, %.5f] m -> %s\n",
                scene.name.c_str(), result.steps, result.simulated_time, result.wall_time, result.steps_per_second,
                tip.x(), tip.y(), tip.z(), o.out.c_str());
  }
  return 0;
}

Command add_run_command(CLI::App& parent) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = parent.add_subcommand("run", "Simulate a scene and write tip.csv, shapes.csv and summary.json");
  cmd->add_option("scene", options->scene, "Scene file (YAML)")->required();
  cmd->add_option("--inputs", options->inputs, "Inputs CSV (t,bx,by,bz,insertion_speed); overrides the scene's");
  cmd->add_option("--duration", options->duration, "Simulated time in seconds (default: scene, else inputs)")
      ->check(positive(1e6));
  cmd->add_option("--out", options->out, "Output folder")->capture_default_str();
  cmd->add_option("--shape-every", options->shape_every, "Record the instrument's shape every N steps")
      ->check(CLI::Range(0, 100000000));
  cmd->add_flag("--quiet,-q", options->quiet, "No progress bar or summary line");
  cmd->add_flag("--autopilot", options->autopilot,
                "Steer along the anatomy's centerline to the task's target instead of replaying inputs; "
                "inputs_applied.csv is then an inputs file that replays the navigation");
  cmd->add_option("--target", options->target, "Target for --autopilot (default: the scene's task.target)");
  cmd->add_option("--autopilot-speed", options->steering.insertion_speed, "Insertion speed of --autopilot, m/s")
      ->capture_default_str()
      ->check(finite_range(0.0, 1.0));
  cmd->add_option("--autopilot-field", options->steering.field, "Field magnitude of --autopilot, T")
      ->capture_default_str()
      ->check(finite_range(0.0, 1.0));
  cmd->add_option("--autopilot-lookahead", options->steering.lookahead, "Look-ahead along the path, m")
      ->capture_default_str()
      ->check(finite_range(1e-4, 1.0));
  cmd->add_option("--autopilot-centering", options->steering.centering, "Pull of --autopilot back to the centerline")
      ->capture_default_str()
      ->check(finite_range(0.0, 10.0));
  cmd->add_option("--autopilot-lead", options->steering.lead, "Field lead on the tip's direction error")
      ->capture_default_str()
      ->check(finite_range(0.0, 10.0));
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(10, add_run_command);

}  // namespace mcrsim::app
