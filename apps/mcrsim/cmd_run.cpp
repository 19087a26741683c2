// mcrsim run SCENE.yaml [--inputs F.csv] [--duration S] [--out DIR] [--shape-every N] [--quiet]
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

#include "commands.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/run.hpp"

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
  const RunPlan plan = plan_run(scene, o.inputs.empty() ? std::nullopt : std::optional<std::filesystem::path>(o.inputs),
                                o.duration >= 0 ? std::optional<double>(o.duration) : std::nullopt);
  if (o.shape_every > 0) scene.shape_every = o.shape_every;

  ProgressBar progress(!o.quiet && isatty(STDERR_FILENO));
  const RunResult result = run_scene(scene, plan.inputs, plan.duration, o.out,
                                     [&](double t, double duration, long steps, double wall) {
                                       progress.update(t, duration, steps, wall);
                                     });
  progress.done();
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
  cmd->add_option("--duration", options->duration, "Simulated time in seconds (default: scene, else inputs)");
  cmd->add_option("--out", options->out, "Output folder")->capture_default_str();
  cmd->add_option("--shape-every", options->shape_every, "Record the instrument's shape every N steps");
  cmd->add_flag("--quiet,-q", options->quiet, "No progress bar or summary line");
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(10, add_run_command);

}  // namespace mcrsim::app
