#pragma once
// The navigation task behind mcrsim.envs: one simulation of a task scene steered by actions (a turn of the
// field direction by two angles and an advancer speed), observed as plain numbers, rewarded for progress
// along the centerline to the target. Written in C++ so that a batch of them steps in threads without Python.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "mcrsim/sim/simulation.hpp"
#include "scene_source.hpp"

namespace mcrsim::python {

struct NavigationSettings {
  std::string target;                 // a target of the scene's anatomy; empty: the scene's task target
  double field_magnitude = 0.0;       // T; 0: the scene's initial field, else 20 mT
  double max_turn_rate = 2.0;         // rad/s of the field direction per unit of each angle action
  double max_insertion_speed = 0.02;  // m/s per unit of the speed action
  double time_limit = 20.0;           // s of simulated time per episode
  int shape_points = 16;              // instrument points in the observation, from the tip back
  double shape_spacing = 5e-3;        // m between them along the instrument
  double progress_reward = 100.0;     // per metre of progress of the tip along the path to the target
  double force_threshold = 0.5;       // N: total contact force above it is penalised
  double force_penalty = 1.0;         // per newton above the threshold, per step
  double target_bonus = 10.0;         // once, when the tip enters the target
  double failure_penalty = 10.0;      // when the solver fails (the episode is truncated)
};

// Physical parameters of one episode (domain randomisation): factors on the scene's values, or values.
struct EpisodeParameters {
  double stiffness_scale = 1.0;  // on every segment's Young's modulus
  double remanence_scale = 1.0;  // on every magnet's remanence
  double field_magnitude = 0.0;  // T
  double friction = 0.0;         // Coulomb coefficient
  int anatomy_variant = 0;       // 0: the nominal anatomy; k > 0: anatomy::dimension_variant(name, k)
  bool operator==(const EpisodeParameters&) const = default;
};

// Ranges the parameters are drawn from at each reset: relative tolerances (0.1: +-10 %) around the nominal
// values, and an absolute range of friction (min > max: the scene's friction).
struct Randomization {
  double stiffness = 0.0;
  double remanence = 0.0;
  double field = 0.0;
  double friction_min = 1.0, friction_max = 0.0;
  // Anatomy variants 1 .. anatomy_variants (each with vessel dimensions drawn within the cited adult ranges,
  // anatomy/dimensions.hpp), one picked at each reset; 0: the nominal anatomy.
  int anatomy_variants = 0;
};

struct StepOutcome {
  double reward = 0.0;
  bool terminated = false;  // the tip reached the target
  bool truncated = false;   // time limit, or a solver failure (error says why)
  std::string error;
  double progress = 0.0;       // m along the path this step
  double contact_force = 0.0;  // N, total this step
};

class NavigationTask {
 public:
  static constexpr int kActionSize = 3;  // turn about the field frame's first and second axes, advancer speed

  NavigationTask(SceneSource source, NavigationSettings settings, Randomization randomization);

  // Starts an episode: re-seeds the generator when `seed` is given, draws the episode's parameters (or takes
  // `parameters`), and rebuilds the simulation when they changed (else restores the initial state).
  void reset(std::optional<std::uint64_t> seed, std::optional<EpisodeParameters> parameters = std::nullopt,
             std::optional<Randomization> randomization = std::nullopt);
  // One time step under `action` (kActionSize numbers, clipped to [-1, 1]); never throws for a solver failure.
  StepOutcome step(const double* action);

  // Observation layout: tip position (3), tip direction (3), shape (shape_points x 3), field (3, T), field frame
  // (3 x 3, rows: the two turn axes and the field direction), target point (3), inserted length (1).
  int observation_size() const { return 3 + 3 + 3 * settings_.shape_points + 3 + 9 + 3 + 1; }
  void observe(double* out) const;
  // The action that turns the field towards `direction` and advances at `speed` (for scripted controllers).
  Eigen::Vector3d action_towards(const Eigen::Vector3d& direction, double speed) const;

  const Simulation& simulation() const { return *sim_; }
  Simulation& simulation() { return *sim_; }
  // The current episode's simulation (a reset with new parameters replaces it).
  std::shared_ptr<Simulation> shared_simulation() const { return sim_; }
  const anatomy::Anatomy& anatomy() const { return *anatomy_; }
  const anatomy::Centerline& path() const { return path_; }
  const anatomy::Target& target() const { return target_; }
  const NavigationSettings& settings() const { return settings_; }
  const EpisodeParameters& parameters() const { return parameters_; }
  Eigen::Vector3d field() const { return parameters_.field_magnitude * (frame_ * Eigen::Vector3d::UnitZ()); }
  double path_progress() const { return s_; }  // m, arc length of the tip's projection on the path
  bool done() const { return done_; }
  long episode_steps() const { return steps_; }

 private:
  void build(const EpisodeParameters& p);
  void use_anatomy(int variant);                     // the anatomy, target and path of that variant
  double project(const Eigen::Vector3d& tip) const;  // arc length on the path near the last projection
  double uniform(double lo, double hi);

  SceneSource source_;
  NavigationSettings settings_;
  Randomization randomization_;
  std::string anatomy_name_;
  int anatomy_variant_ = -1;
  std::shared_ptr<const anatomy::Anatomy> anatomy_;
  anatomy::Centerline path_;
  anatomy::Target target_;
  EpisodeParameters nominal_, parameters_;
  std::shared_ptr<Simulation> sim_;
  SimulationSnapshot initial_;
  Eigen::Quaterniond initial_frame_ = Eigen::Quaterniond::Identity();
  Eigen::Quaterniond frame_ = Eigen::Quaterniond::Identity();  // field frame; the field is along its z axis
  std::mt19937_64 random_;
  bool seeded_ = false;
  double s_ = 0.0;
  bool reached_ = false, done_ = true;
  long steps_ = 0;
};

}  // namespace mcrsim::python
