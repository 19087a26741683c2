// inputs_applied.csv as an inputs file: a run driven command by command (a controller, a teleoperator) and the
// replay of what it recorded are bit-identical, step for step.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../temp_folder.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/inputs.hpp"
#include "mcrsim/sim/recorder.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {
namespace {

// One Simulation per scene parse (each simulation owns the eMNS it commands).
Scene fresh_scene() {
  return load_scene(std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / "planar_calibration.yaml");
}

// A teleoperator's commands: the field turns and changes magnitude every few steps, the advancer pushes,
// stops and pulls back; the values are arbitrary doubles, not round decimals.
InputSample operator_command(int k) {
  InputSample c;
  const int phase = k / 7;
  const double angle = 0.37 * phase;
  c.field = (0.02 + 0.001 * std::sin(1.3 * phase)) * Eigen::Vector3d(std::cos(angle), std::sin(angle), 0.0);
  c.insertion_speed = phase % 3 == 0 ? 0.01 : phase % 3 == 1 ? -0.0043 : 0.0;
  return c;
}

TEST(Replay, RecordedInputsReplayBitIdentically) {
  constexpr int steps = 80;
  const std::filesystem::path out = test::fresh_folder("replay_record");
  const Scene scene = fresh_scene();
  std::vector<RodState> driven;
  {
    Simulation sim(scene, InputSchedule::constant(scene.initial_field));
    RunRecorder recorder(out, 10);
    recorder.record(sim);
    for (int k = 0; k < steps; ++k) {
      sim.step(operator_command(k));
      recorder.record(sim);
      driven.push_back(sim.state());
    }
    recorder.finish(sim, 1.0, "");
  }
  ASSERT_GT(driven.back().position.back().norm(), 0.0);

  const Scene again = fresh_scene();
  Simulation replay(again, InputSchedule::load(out / "inputs_applied.csv"));
  for (int k = 0; k < steps; ++k) {
    replay.step();
    const InputSample expected = operator_command(k);
    ASSERT_EQ(replay.command().field, expected.field) << "step " << k;
    ASSERT_EQ(replay.command().insertion_speed, expected.insertion_speed) << "step " << k;
    const RodState& s = replay.state();
    for (int i = 0; i < s.nodes(); ++i) {
      const auto u = static_cast<std::size_t>(i);
      ASSERT_EQ(s.position[u], driven[static_cast<std::size_t>(k)].position[u]) << "step " << k << ", node " << i;
      ASSERT_EQ(s.orientation[u].coeffs(), driven[static_cast<std::size_t>(k)].orientation[u].coeffs())
          << "step " << k << ", node " << i;
    }
  }
}

}  // namespace
}  // namespace mcrsim
