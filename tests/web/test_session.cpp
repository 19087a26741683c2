// The training session: commands act at step boundaries, bad messages change nothing, the state carries the
// contract's keys, and a recorded session replays bit-identically, in process and with `mcrsim run`.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>

#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/simulation.hpp"
#include "training_session.hpp"
#include "web_test_scene.hpp"

namespace mcrsim::web {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

SessionOptions options_for(const fs::path& dir, const std::string& scene) {
  SessionOptions o;
  o.scene_file = dir / (scene + ".yaml");
  o.scenes_dir = dir;
  o.button_record_dir = dir / "button-record";
  return o;
}

CommandMessage command(std::optional<Eigen::Vector3d> field, std::optional<double> speed) { return {field, speed}; }

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

bool same_bits(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::memcmp(a.data(), b.data(), sizeof(double) * 3) == 0;
}
bool same_bits(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return std::memcmp(a.coeffs().data(), b.coeffs().data(), sizeof(double) * 4) == 0;
}

TEST(TrainingSession, CommandsActAtTheNextStep) {
  const fs::path dir = test::web_test_scene("session_commands");
  TrainingSession s(options_for(dir, "free_insertion"));
  EXPECT_EQ(s.simulation().inserted_length(), 0.05);
  const Eigen::Vector3d b(0.0, 0.0, 0.015);
  EXPECT_EQ(s.apply(command(b, 0.01)), "");
  EXPECT_EQ(s.simulation().time(), 0.0);  // nothing moves until the next step
  EXPECT_EQ(s.simulation().inserted_length(), 0.05);
  for (int k = 0; k < 10; ++k) s.step();
  EXPECT_EQ(s.simulation().command().field, b);
  EXPECT_NEAR(s.simulation().inserted_length(), 0.05 + 10 * 0.02 * 0.01, 1e-15);
  // A command with one key keeps the other.
  EXPECT_EQ(s.apply(command(std::nullopt, -0.01)), "");
  s.step();
  EXPECT_EQ(s.simulation().command().field, b);
  EXPECT_EQ(s.simulation().command().insertion_speed, -0.01);
  // Paused, steps do nothing; resumed, they go on.
  s.apply(PauseMessage{});
  const double t = s.simulation().time();
  s.step();
  EXPECT_EQ(s.simulation().time(), t);
  s.apply(ResumeMessage{});
  s.step();
  EXPECT_GT(s.simulation().time(), t);
}

TEST(TrainingSession, TheTipFollowsTheField) {
  // A soft magnetic tip in free space aligns with a uniform field: turned from y to z, the tip direction
  // turns towards z.
  const fs::path dir = test::web_test_scene("session_field");
  TrainingSession s(options_for(dir, "clamped"));
  s.apply(command(Eigen::Vector3d(0, 0.02, 0), 0.0));
  for (int k = 0; k < 100; ++k) s.step();
  const Eigen::Vector3d towards_y = s.simulation().state().orientation.back() * Eigen::Vector3d::UnitX();
  s.apply(command(Eigen::Vector3d(0, 0, 0.02), 0.0));
  for (int k = 0; k < 100; ++k) s.step();
  const Eigen::Vector3d towards_z = s.simulation().state().orientation.back() * Eigen::Vector3d::UnitX();
  EXPECT_GT(towards_y.y(), 0.5);
  EXPECT_LT(std::abs(towards_y.z()), 0.05);
  EXPECT_GT(towards_z.z(), 0.5);
  EXPECT_LT(std::abs(towards_z.y()), 0.05);
}

TEST(TrainingSession, RefusedScenarioChangesNothing) {
  const fs::path dir = test::web_test_scene("session_scenario");
  TrainingSession s(options_for(dir, "free_insertion"));
  EXPECT_EQ(s.scenarios(), (std::vector<std::string>{"clamped", "free_insertion"}));
  for (int k = 0; k < 5; ++k) s.step();
  const auto generation = s.generation();
  const std::string error = s.apply(ScenarioMessage{"../free_insertion"});
  EXPECT_NE(error.find("unknown scene"), std::string::npos) << error;
  EXPECT_NE(error.find("clamped, free_insertion"), std::string::npos) << error;
  EXPECT_EQ(s.generation(), generation);
  EXPECT_EQ(s.simulation().totals().steps, 5);
  // A known one switches, and a reset starts the scene again.
  EXPECT_EQ(s.apply(ScenarioMessage{"clamped"}), "");
  EXPECT_EQ(s.simulation().scene().name, "web-test-clamped");
  EXPECT_EQ(s.simulation().time(), 0.0);
  EXPECT_GT(s.generation(), generation);
  s.step();
  EXPECT_EQ(s.apply(ResetMessage{}), "");
  EXPECT_EQ(s.simulation().totals().steps, 0);
}

TEST(TrainingSession, StateAndSceneMessagesCarryTheContract) {
  const fs::path dir = test::web_test_scene("session_messages");
  TrainingSession s(options_for(dir, "free_insertion"));
  s.apply(command(Eigen::Vector3d(0.003, 0.004, 0.0), 0.02));
  for (int k = 0; k < 3; ++k) s.step();
  const json scene = s.scene_message();
  EXPECT_EQ(scene["type"], "scene");
  EXPECT_EQ(scene["time_step"], 0.02);
  EXPECT_TRUE(scene["mesh"].is_null());  // free space
  EXPECT_EQ(scene["instrument"]["nodes"], 16);
  EXPECT_EQ(scene["instrument"]["magnets"].size(), 1u);
  // The arrow grid spans the workspace: 3 to 7 points along each axis, all inside the bounds.
  EXPECT_GE(scene["field_grid"].size(), 27u);
  EXPECT_LE(scene["field_grid"].size(), 343u);
  for (const json& p : scene["field_grid"]) {
    for (std::size_t a = 0; a < 3; ++a) {
      EXPECT_GE(p[a].get<double>(), scene["bounds"]["min"][a].get<double>());
      EXPECT_LE(p[a].get<double>(), scene["bounds"]["max"][a].get<double>());
    }
  }

  const json state = s.state_message(Telemetry{});
  EXPECT_EQ(state["type"], "state");
  EXPECT_DOUBLE_EQ(state["t"].get<double>(), 0.06);
  ASSERT_EQ(state["nodes"].size(), 16u);
  const Eigen::Vector3d tip = s.simulation().state().position.back();
  for (int i = 0; i < 3; ++i) {
    EXPECT_EQ(state["tip"]["position"][static_cast<std::size_t>(i)].get<double>(), tip[i]);
    EXPECT_NEAR(state["nodes"][15][static_cast<std::size_t>(i)].get<double>(), tip[i], 0.5e-7);  // drawn: 0.1 um
  }
  EXPECT_NEAR(
      Eigen::Vector3d(state["tip"]["direction"][0], state["tip"]["direction"][1], state["tip"]["direction"][2]).norm(),
      1.0, 1e-12);
  EXPECT_EQ(state["field"], json::array({0.003, 0.004, 0.0}));
  // A uniform field is the command everywhere.
  for (const json& b : state["field_grid"]) EXPECT_EQ(b, json::array({0.003, 0.004, 0.0}));
  EXPECT_FALSE(state.contains("currents"));  // an ideal field has no coils
  EXPECT_NEAR(state["inserted_length"].get<double>(), 0.05 + 3 * 0.02 * 0.02, 1e-15);
  EXPECT_EQ(state["contact_force"], 0.0);
  EXPECT_TRUE(state["advancer_force"].is_number());
  EXPECT_TRUE(state["target_distance"].is_null());  // no task
  EXPECT_EQ(state["target_reached"], false);
  EXPECT_EQ(state["magnets"].size(), 1u);
}

TEST(TrainingSession, TaskSceneReportsTheDistanceToTheTarget) {
  // The shipped aortic arch: the tip starts in the descending aorta, the BCA is further along the path.
  SessionOptions o;
  o.scene_file = fs::path(MCRSIM_SOURCE_DIR) / "scenes" / "aortic_arch_medium.yaml";
  o.scenes_dir = fs::path(MCRSIM_SOURCE_DIR) / "scenes";
  o.button_record_dir = test::fresh_folder("session_task_record");
  TrainingSession s(o);
  const json scene = s.scene_message();
  ASSERT_FALSE(scene["mesh"].is_null());
  ASSERT_FALSE(scene["target"].is_null());
  EXPECT_EQ(scene["target"]["name"], "BCA");
  std::uint32_t counts[2];
  std::memcpy(counts, s.mesh()->data(), sizeof counts);
  EXPECT_GT(counts[1], 1000u);
  EXPECT_EQ(s.mesh()->size(), 8 + 12 * std::size_t{counts[0]} + 12 * std::size_t{counts[1]});
  const double path = scene["target"]["path_length"].get<double>();
  const double before = s.state_message({})["target_distance"].get<double>();
  EXPECT_GT(before, 0.0);
  EXPECT_LT(before, path);
  // Pushed straight up the aorta at 2 cm/s for a second, the tip gets about 2 cm closer along the path.
  s.apply(command(std::nullopt, 0.02));
  for (int k = 0; k < 50; ++k) s.step();
  const double after = s.state_message({})["target_distance"].get<double>();
  EXPECT_NEAR(before - after, 0.02, 0.005);
}

// Drives a session with a sequence of commands (irregular values, changed at irregular steps), recording;
// returns the tip after every step.
struct Driven {
  std::vector<Eigen::Vector3d> tips;
  std::vector<Eigen::Quaterniond> orientations;
  long steps = 0;
};
Driven drive(TrainingSession& s, int steps) {
  Driven d;
  for (int k = 0; k < steps; ++k) {
    if (k % 7 == 0) {
      const double a = 0.37 * k;
      s.apply(command(Eigen::Vector3d(0.0123456789 * std::cos(a), 0.0198765432 * std::sin(a), 0.001 * k / 3.0),
                      std::nullopt));
    }
    if (k % 11 == 0) s.apply(command(std::nullopt, (k % 22 == 0 ? 0.0137 : -0.0041) / 3.0));
    s.step();
    d.tips.push_back(s.simulation().state().position.back());
    d.orientations.push_back(s.simulation().state().orientation.back());
  }
  d.steps = s.simulation().totals().steps;
  return d;
}

TEST(TrainingSession, RecordedSessionReplaysBitIdentically) {
  const fs::path dir = test::web_test_scene("session_replay");
  SessionOptions o = options_for(dir, "free_insertion");
  o.record_dir = dir / "record";
  Driven driven;
  {
    TrainingSession s(o);
    driven = drive(s, 150);
    ASSERT_TRUE(s.failure().empty()) << s.failure();
  }  // the record is closed with the session
  ASSERT_EQ(driven.steps, 150);
  // In process: the inputs file as `mcrsim run` reads it, stepped as it steps.
  Simulation replay(load_scene(o.scene_file), InputSchedule::load(*o.record_dir / "inputs_applied.csv"));
  for (std::size_t k = 0; k < driven.tips.size(); ++k) {
    replay.step();
    ASSERT_TRUE(same_bits(replay.state().position.back(), driven.tips[k])) << "step " << k + 1;
    ASSERT_TRUE(same_bits(replay.state().orientation.back(), driven.orientations[k])) << "step " << k + 1;
  }
  // session.json names the command line that replays it.
  const json summary = json::parse(read_file(*o.record_dir / "session.json"));
  EXPECT_EQ(summary["steps"], 150);
  EXPECT_NE(summary["replay"].get<std::string>().find("--inputs"), std::string::npos);
}

TEST(TrainingSession, RecordedSessionReplaysWithTheCli) {
  // The shipped aortic arch (contacts with the wall): steer and push for 3 s, record, replay with
  // `mcrsim run`, compare tip.csv byte for byte.
  const fs::path out = test::fresh_folder("session_cli_replay");
  SessionOptions o;
  o.scene_file = fs::path(MCRSIM_SOURCE_DIR) / "scenes" / "aortic_arch_medium.yaml";
  o.scenes_dir = o.scene_file.parent_path();
  o.record_dir = out / "record";
  long steps = 0;
  {
    TrainingSession s(o);
    drive(s, 150);
    steps = s.simulation().totals().steps;
    ASSERT_TRUE(s.failure().empty()) << s.failure();
  }
  const json summary = json::parse(read_file(*o.record_dir / "session.json"));
  const std::string command = std::string(MCRSIM_CLI) + " run " + o.scene_file.string() + " --inputs " +
                              (*o.record_dir / "inputs_applied.csv").string() + " --duration " +
                              nlohmann::json(static_cast<double>(summary["steps"].get<long>()) * 0.02).dump() +
                              " --out " + (out / "replay").string() + " --quiet";
  ASSERT_EQ(std::system(command.c_str()), 0) << command;
  const std::string recorded = read_file(*o.record_dir / "tip.csv");
  const std::string replayed = read_file(out / "replay" / "tip.csv");
  EXPECT_EQ(std::count(recorded.begin(), recorded.end(), '\n'), steps + 2);  // header, t = 0, every step
  EXPECT_EQ(recorded, replayed);
}

TEST(TrainingSession, RecordButtonRecordsTheRunFromItsStart) {
  const fs::path dir = test::web_test_scene("session_button");
  TrainingSession s(options_for(dir, "free_insertion"));
  drive(s, 20);
  EXPECT_FALSE(s.record().recording());
  EXPECT_EQ(s.apply(RecordMessage{true}), "");
  drive(s, 10);
  s.apply(RecordMessage{false});
  const std::string inputs = read_file(dir / "button-record" / "inputs_applied.csv");
  EXPECT_EQ(std::count(inputs.begin(), inputs.end(), '\n'), 1 + 1 + 30);
  // Recording again after a reset: the previous run moves into run-001/.
  s.apply(RecordMessage{true});
  s.apply(ResetMessage{});
  EXPECT_TRUE(s.record().recording());
  EXPECT_TRUE(fs::exists(dir / "button-record" / "run-001" / "inputs_applied.csv"));
  EXPECT_EQ(read_file(dir / "button-record" / "run-001" / "inputs_applied.csv"), inputs);
}

}  // namespace
}  // namespace mcrsim::web
