#pragma once
// A training session: one simulation of a scene stepped under the operator's latest command, the static scene
// and the per-step state as JSON messages, training metrics and the record of the run. No networking and no
// threads here: the server calls it from one thread, at step boundaries.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/simulation.hpp"
#include "protocol.hpp"
#include "send_queue.hpp"
#include "session_record.hpp"

namespace mcrsim::web {

// One independent scene for a new simulation (a reset parses the file again: the scene owns its eMNS).
Scene load_session_scene(const std::filesystem::path& file);

struct SessionOptions {
  std::filesystem::path scene_file;
  std::filesystem::path scenes_dir;                 // the `scenario` message picks a scene of this folder by stem
  std::optional<std::filesystem::path> record_dir;  // --record: every run is recorded from its start
  std::filesystem::path button_record_dir = "mcrsim-record";  // where the page's record button writes otherwise
  double contact_warning = 0.3;                               // N: total contact force above which the page warns
};

// What the server measures and the state reports.
struct Telemetry {
  double steps_per_second = 0.0;  // over the last second of wall time
  double real_time_factor = 0.0;  // simulated seconds per wall second, same window
  double state_rate = 0.0;        // state messages per wall second
  double speed = 1.0;             // the factor asked for (0: as fast as possible)
};

class TrainingSession {
 public:
  explicit TrainingSession(SessionOptions options);

  // Acts on a checked message at a step boundary; returns an error text (empty: done). A speed message is the
  // server's (pacing) and is accepted here without effect.
  std::string apply(const ClientMessage& message);
  // One time step under the held command. A step that cannot be solved stops the run (failure()), until reset.
  void step();

  bool paused() const { return paused_; }
  bool running() const { return !paused_ && failure_.empty(); }
  const std::string& failure() const { return failure_; }
  const Simulation& simulation() const { return *sim_; }
  const InputSample& held_command() const { return command_; }
  std::uint64_t generation() const { return generation_; }  // changes when a new scene message is due
  const std::vector<std::string>& scenarios() const { return scenarios_; }
  const SessionRecord& record() const { return *record_; }
  void flush_record() { record_->flush(); }

  nlohmann::json scene_message() const;
  nlohmann::json state_message(const Telemetry& telemetry) const;
  // The anatomy's triangles: u32 vertex count, u32 triangle count, f32 xyz per vertex, u32 ijk per triangle
  // (little endian); empty when the scene has no environment.
  SharedText mesh() const { return mesh_; }

 private:
  void start(const std::filesystem::path& scene_file);
  double target_distance() const;

  SessionOptions options_;
  std::vector<std::string> scenarios_;
  std::filesystem::path scene_file_;
  std::unique_ptr<Simulation> sim_;
  std::optional<anatomy::Anatomy> anatomy_;
  std::optional<anatomy::Centerline> target_path_;
  double target_s_ = 0.0;
  SharedText mesh_;
  Eigen::AlignedBox3d bounds_;
  std::vector<Eigen::Vector3d> grid_;
  InputSample command_;
  bool paused_ = false;
  std::string failure_;
  std::uint64_t generation_ = 0;
  std::unique_ptr<SessionRecord> record_;
  int archived_runs_ = 0;
};

}  // namespace mcrsim::web
