// mcrsim run SCENE.yaml [--inputs F.csv] [--duration S] [--out DIR] [--shape-every N] [--quiet]
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/inputs.hpp"
#include "mcrsim/sim/recorder.hpp"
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
};

// A one-line progress bar on stderr, redrawn at most ten times a second.
class ProgressBar {
 public:
  explicit ProgressBar(bool enabled) : enabled_(enabled) {}
  void update(double t, double duration, long steps, double wall) {
    if (!enabled_ || (wall - last_ < 0.1 && t < duration)) return;
    last_ = wall;
    const int width = 30;
    const double fraction = duration > 0 ? std::min(1.0, t / duration) : 1.0;
    const int filled = static_cast<int>(fraction * width);
    std::fprintf(stderr, "\r[%.*s%*s] %3.0f%%  t = %.2f / %.2f s  %.0f steps/s ", filled,
                 "==============================", width - filled, "", 100 * fraction, t, duration,
                 wall > 0 ? static_cast<double>(steps) / wall : 0.0);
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
  InputSchedule inputs = InputSchedule::constant(scene.initial_field);
  std::optional<double> inputs_end;
  if (!o.inputs.empty() || scene.inputs) {
    const std::filesystem::path path = o.inputs.empty() ? *scene.inputs : std::filesystem::path(o.inputs);
    inputs = InputSchedule::load(path);
    inputs_end = inputs.end_time();
  }
  const double duration = o.duration >= 0 ? o.duration : scene.duration.value_or(inputs_end.value_or(10.0));
  if (o.shape_every > 0) scene.shape_every = o.shape_every;

  Simulation sim(scene, inputs);
  RunRecorder recorder(o.out, scene.shape_every);
  ProgressBar progress(!o.quiet && isatty(STDERR_FILENO));
  const long steps = std::lround(duration / scene.time_step);
  const auto start = std::chrono::steady_clock::now();
  auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  recorder.record(sim);
  try {
    for (long k = 0; k < steps; ++k) {
      sim.step();
      recorder.record(sim);
      progress.update(sim.time(), duration, sim.totals().steps, wall());
    }
  } catch (const SimulationError& e) {
    progress.done();
    recorder.finish(sim, wall(), e.what());
    throw;
  }
  progress.done();
  recorder.finish(sim, wall(), "");
  if (!o.quiet) {
    const Eigen::Vector3d tip = sim.state().position.back();
    std::printf("%s: %ld steps, %.2f s simulated in %.3f s wall (%.0f steps/s); tip at [%.5f, %.5f, %.5f] m -> %s\n",
                scene.name.c_str(), sim.totals().steps, sim.time(), wall(),
                static_cast<double>(sim.totals().steps) / std::max(wall(), 1e-9), tip.x(), tip.y(), tip.z(),
                o.out.c_str());
  }
  return 0;
}

Command add_run_command(CLI::App& parent) {
  auto options = std::make_shared<RunOptions>();
  CLI::App* cmd = parent.add_subcommand("run", "Simulate a scene and write tip.csv, shapes.csv and summary.json");
  cmd->add_option("scene", options->scene, "Scene file (YAML)")->required();
  cmd->add_option("--inputs", options->inputs, "Inputs CSV (t,bx,by,bz,insertion_speed); overrides the scene's");
  cmd->add_option("--duration", options->duration, "Simulated time in seconds (default: scene, else inputs)");
  cmd->add_option("--out", options->out, "Output folder")->capture_default_str();
  cmd->add_option("--shape-every", options->shape_every, "Record the instrument's shape every N steps");
  cmd->add_flag("--quiet,-q", options->quiet, "No progress bar or summary line");
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(10, add_run_command);

}  // namespace mcrsim::app
