#pragma once
// One run of a scene from t = 0 to a duration, recorded into a folder: the loop shared by `mcrsim run`
// and every design of `mcrsim sweep`.
#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>

#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/inputs.hpp"

namespace mcrsim {

// What a run is driven by: the inputs schedule and how long to simulate.
struct RunPlan {
  InputSchedule inputs;
  double duration = 0.0;  // s
};

// The inputs file is `inputs_file` when given, else the scene's, else a constant field; the duration is
// `duration` when given, else the scene's, else the inputs' last time, else 10 s.
RunPlan plan_run(const Scene& scene, const std::optional<std::filesystem::path>& inputs_file,
                 std::optional<double> duration);

struct RunResult {
  std::string error;  // empty when the run finished; else why it stopped (what was written is kept)
  long steps = 0;
  double simulated_time = 0.0;  // s
  double wall_time = 0.0;       // s
  double steps_per_second = 0.0;
  Eigen::Vector3d tip_position = Eigen::Vector3d::Zero();    // m, at the end
  Eigen::Vector3d tip_direction = Eigen::Vector3d::UnitX();  // unit tangent (local x) at the end
  double tip_path_length = 0.0;      // m, the length of the tip's polyline over the recorded steps
  bool has_target = false;           // the scene is a task with a target region
  bool target_reached = false;       // the tip is in the target at the end
  double first_reached_time = -1.0;  // s, when the tip first entered the target; < 0: never
  double max_contact_force = 0.0;    // N, the largest contact force of any contact and step
  double max_advancer_force = 0.0;   // N, the largest advancer force magnitude
  // The eMNS (coil-driven): the largest coil current, steps a current limit cut short, steps ended with a magnet
  // outside the workspace and commands solved at its edge.
  double max_current = 0.0;  // A
  long saturated_steps = 0;
  double max_saturation_error = 0.0;  // T
  long steps_outside_workspace = 0;
  long commands_outside_workspace = 0;
  bool finished() const { return error.empty(); }
};

class Simulation;
// Called after every step with the simulation, the planned duration and the wall time so far.
using ProgressCallback = std::function<void(const Simulation& sim, double duration, double wall_time)>;

// The eMNS's warnings of a run so far, one phrase (empty when there are none): "12 steps saturated the coils
// (field error up to 3.1 mT), 40 steps with a magnet outside the workspace".
std::string emns_warnings(long saturated_steps, double max_saturation_error, long steps_outside_workspace,
                          long commands_outside_workspace);

namespace anatomy {
struct Anatomy;
}  // namespace anatomy
// An operator in the loop: the command for the next step from the current simulation (see Autopilot).
using Controller = std::function<InputSample(const Simulation&)>;

// Simulates `scene` and records tip.csv, shapes.csv (every scene.shape_every steps), inputs_applied.csv and
// summary.json into `out`. A SimulationError stops the run and is returned in RunResult::error; an
// unwritable folder throws InputError. The run builds its own eMNS from the scene, so concurrent runs may
// share one Scene. With a `controller` its commands replace `inputs` (inputs_applied.csv records them).
// `generated`: the scene's anatomy when the caller already generated it.
RunResult run_scene(const Scene& scene, const InputSchedule& inputs, double duration, const std::filesystem::path& out,
                    const ProgressCallback& progress = {}, const Controller& controller = {},
                    const anatomy::Anatomy* generated = nullptr);

}  // namespace mcrsim
