#pragma once
// One soak episode: a scene (one of the shipped ones or a random vessel), random bounded inputs, and the
// invariants checked after every step. The episode runs from the scene and inputs files it writes into its
// folder, so that `mcrsim run scene.yaml --inputs inputs.csv --duration D` replays it bit for bit.
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/soak/checks.hpp"
#include "mcrsim/soak/random_inputs.hpp"

namespace mcrsim::soak {

// A scene episodes are drawn over, prepared once per soak run.
struct SceneSlot {
  std::string name;                 // file stem of a shipped scene, or random_vessel_K
  std::string description;          // one line
  std::string yaml;                 // the scene file's text: no inputs key, file paths absolute or beside it
  std::filesystem::path mesh_file;  // a random vessel's STL, written beside every episode's scene.yaml
  std::shared_ptr<const anatomy::Anatomy> anatomy;  // the scene's task anatomy, generated once (may be null)
  std::shared_ptr<const CollisionMesh> walls;       // every environment mesh, for the escape check (null: none)
};

// Faults a soak run plants on purpose, to show that its checks fire (tests and `mcrsim soak --inject`).
enum class Injection {
  none,
  flipped_walls,  // the escape check reads the walls with their normals reversed: every inside node escapes
  zero_friction,  // Coulomb's law is checked with mu = 0: every record with a tangential force breaks it
};

struct EpisodeSettings {
  double duration = 10.0;  // simulated s
  double budget = 120.0;   // s of the episode thread's CPU time; beyond it the episode is stopped, reported as a hang
  InputRanges ranges;
  CheckTolerances tolerances;
  Injection injection = Injection::none;
};

// One kind of failure seen in an episode: when first, what, and how many steps (or records) showed it.
struct Finding {
  std::string
      kind;  // input_error, simulation_error, exception, non_finite, hang, wall_escape, coulomb, complementarity
  double time = 0.0;  // s, simulated, of the first occurrence
  long step = 0;
  std::string message;
  long count = 1;
};

struct EpisodeResult {
  long index = 0;
  std::uint64_t seed = 0;
  std::string scene;
  double duration = 0.0;  // planned, s
  long steps = 0;
  double simulated_time = 0.0;  // s
  double wall_time = 0.0;       // s
  long contact_records = 0;
  double max_contact_force = 0.0;                       // N
  Eigen::Vector3d final_tip = Eigen::Vector3d::Zero();  // m, where the last step left the tip
  long workspace_warnings = 0;                          // field evaluations outside the eMNS's calibrated workspace
  std::vector<Finding> findings;
  std::filesystem::path reproducer;  // folder, when the episode failed
  bool failed() const { return !findings.empty(); }
};

// Writes scene.yaml, inputs.csv (and the slot's mesh) into `folder` and runs the episode from them.
EpisodeResult run_episode(const SceneSlot& slot, long index, std::uint64_t seed, const EpisodeSettings& settings,
                          const std::filesystem::path& folder);

// The command line that replays an episode from its folder.
std::string replay_command(double duration);

}  // namespace mcrsim::soak
