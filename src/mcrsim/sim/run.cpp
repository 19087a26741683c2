#include "mcrsim/sim/run.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>

#include "mcrsim/core/error.hpp"
#include "mcrsim/sim/diagnosis.hpp"
#include "mcrsim/sim/recorder.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {

RunPlan plan_run(const Scene& scene, const std::optional<std::filesystem::path>& inputs_file,
                 std::optional<double> duration) {
  RunPlan plan{InputSchedule::constant(scene.initial_field), 0.0};
  std::optional<double> inputs_end;
  if (inputs_file || scene.inputs) {
    plan.inputs = InputSchedule::load(inputs_file ? *inputs_file : *scene.inputs);
    inputs_end = plan.inputs.end_time();
  }
  plan.duration = duration ? *duration : scene.duration.value_or(inputs_end.value_or(10.0));
  return plan;
}

RunResult run_scene(const Scene& scene, const InputSchedule& inputs, double duration, const std::filesystem::path& out,
                    const ProgressCallback& progress, const Controller& controller, const anatomy::Anatomy* generated) {
  Simulation sim(scene, inputs, generated);
  RunRecorder recorder(out, scene.shape_every);
  const long steps = std::lround(duration / scene.time_step);
  const auto start = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };

  RunResult result;
  Eigen::Vector3d last_tip = sim.state().position.back();
  recorder.record(sim);
  try {
    for (long k = 0; k < steps; ++k) {
      if (controller) {
        sim.step(controller(sim));
      } else {
        sim.step();
      }
      recorder.record(sim);
      const Eigen::Vector3d& tip = sim.state().position.back();
      result.tip_path_length += (tip - last_tip).norm();
      last_tip = tip;
      if (progress) progress(sim, duration, wall());
    }
  } catch (const SimulationError& e) {
    result.error = e.what() + stop_diagnosis(sim);
  }
  result.wall_time = wall();
  recorder.finish(sim, result.wall_time, result.error);
  result.steps = sim.totals().steps;
  result.simulated_time = sim.time();
  result.steps_per_second = result.wall_time > 0.0 ? static_cast<double>(result.steps) / result.wall_time : 0.0;
  result.tip_position = sim.state().position.back();
  result.tip_direction = sim.state().orientation.back() * Eigen::Vector3d::UnitX();
  result.has_target = sim.has_target();
  result.target_reached = sim.has_target() && sim.tip_in_target();
  result.first_reached_time = sim.has_target() ? sim.first_reached() : -1.0;
  result.max_contact_force = sim.totals().max_contact_force;
  result.max_advancer_force = sim.totals().max_advancer_force;
  result.max_current = sim.totals().max_current;
  result.saturated_steps = sim.totals().saturated_steps;
  result.max_saturation_error = sim.totals().max_saturation_error;
  result.steps_outside_workspace = sim.totals().steps_outside_workspace;
  result.commands_outside_workspace = sim.totals().commands_outside_workspace;
  return result;
}

std::string emns_warnings(long saturated_steps, double max_saturation_error, long steps_outside_workspace,
                          long commands_outside_workspace) {
  std::string text;
  const auto add = [&](const std::string& part) { text += (text.empty() ? "" : ", ") + part; };
  if (saturated_steps > 0) {
    add(fmt::format("{} step{} saturated the coils (field error up to {:.3g} mT)", saturated_steps,
                    saturated_steps == 1 ? "" : "s", 1e3 * max_saturation_error));
  }
  if (steps_outside_workspace > 0) {
    add(fmt::format("{} step{} with a magnet outside the eMNS's workspace", steps_outside_workspace,
                    steps_outside_workspace == 1 ? "" : "s"));
  }
  if (commands_outside_workspace > 0) {
    add(fmt::format("{} command{} solved at the workspace's edge", commands_outside_workspace,
                    commands_outside_workspace == 1 ? "" : "s"));
  }
  return text;
}

}  // namespace mcrsim
