#pragma once
// The simulation as the ROS node drives it: one session of a scene from t = 0 with its recording, stepped under
// the operator's commands, and plain snapshots of what the node publishes. Debian's ROS 1 message headers do not
// compile as C++20 (they name std::allocator<void>::rebind), so the node is C++17 and sees the simulation only
// through this header, which uses nothing newer.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <memory>
#include <string>
#include <utility>
#include <vector>

namespace mcrsim::ros_bridge {

struct Placement {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();
};

// Where the field is shown: a square grid of points through p0 in the plane of two unit directions.
struct FieldGrid {
  Eigen::Vector3d u = Eigen::Vector3d::UnitX(), v = Eigen::Vector3d::UnitY();
  double size = 0.1;         // m, edge of the square
  int points = 9;            // per edge
  double arrow_scale = 1.0;  // m of arrow per tesla (20 mT: 2 cm)
};

struct MagnetShape {
  Placement pose;                       // centre; local x along the instrument
  double length = 0.0, diameter = 0.0;  // m
};

// The state after the last step, in the world frame, SI units.
struct Snapshot {
  double time = 0.0;                             // simulated, s
  std::vector<Eigen::Vector3d> positions;        // every node, proximal to distal
  std::vector<Eigen::Quaterniond> orientations;  // node frames (tangent = local x)
  double outer_diameter = 0.0;                   // m, the instrument's largest
  std::vector<MagnetShape> magnets;
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();
  Eigen::Vector3d desired_field = Eigen::Vector3d::Zero();                    // the command applied in the last step, T
  Eigen::Vector3d field_at_p0 = Eigen::Vector3d::Zero();                      // what the eMNS makes there, T
  Eigen::VectorXd currents;                                                   // A; empty for an ideal field
  std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> field_grid;        // (point, field there)
  double inserted_length = 0.0, advancer_force = 0.0, insertion_speed = 0.0;  // m, N, m/s
  double contact_force = 0.0;  // sum of the contact forces' magnitudes, N
};

// What does not move: the environment's triangles, the coils of a coil system, the frames.
struct SceneView {
  struct Coil {
    Eigen::Vector3d center = Eigen::Vector3d::Zero(), axis = Eigen::Vector3d::UnitZ();  // world
    double radius = 0.0, length = 0.0;                                                  // m
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::vector<Coil> coils;
  Placement emns;                                // the eMNS frame (identity for an ideal field)
  Placement instrument_base;                     // the entry point, local +x = insertion direction
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero();  // the eMNS's control point (the world origin for an ideal field)
};

class Session {
 public:
  // Reads the scene (InputError on a bad file), builds the simulation and starts the recording in `out`
  // (the files of `mcrsim run`). The scene is read again for every session, so a reset starts from the file.
  Session(const std::filesystem::path& scene, const std::filesystem::path& out);
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  double time_step() const;
  double time() const;
  long steps() const;
  Eigen::Vector3d initial_field() const;  // the scene's desired field at t = 0, T

  // One time step under the operator's command (desired field at p0 in T, insertion speed in m/s), recorded;
  // a SimulationError when it cannot be solved.
  void step(const Eigen::Vector3d& field, double insertion_speed);
  Snapshot snapshot(const FieldGrid& grid) const;
  SceneView scene_view() const;
  // Writes summary.json (`error` empty for a session that ended normally).
  void finish(double wall_time, const std::string& error);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Reads and checks a scene file (InputError), without simulating it.
void check_scene(const std::filesystem::path& scene);

}  // namespace mcrsim::ros_bridge
