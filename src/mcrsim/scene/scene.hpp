#pragma once
// A scene file (YAML, SI units) read into plain, copyable data, every key checked once; the scene format is
// described in docs/architecture.md and the shipped examples are in scenes/.
#include <Eigen/Core>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/emns_factory.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/rod/instrument.hpp"

namespace mcrsim {

struct ContactSpec {
  double friction = 0.01;
  double distance = 0.0;         // m: contact acts when the gap falls below this (0: at the outer radius)
  double alarm_distance = 1e-3;  // m: candidates are collected within this gap
  // What the probes of the rod's axis query: the wall mesh's triangles, or (one vessel alone: a generated one, or one
  // mesh file) its signed distance sampled on a narrow band (field_proximity.hpp).
  enum class Walls { mesh, distance_field };
  Walls walls = Walls::mesh;
};

struct EnvironmentMesh {
  std::filesystem::path mesh;  // resolved against the scene's folder; empty for a generated anatomy
  std::string anatomy;         // name of a generated anatomy (planar_calibration, aortic_arch, ...) instead of a file
  double scale = 1.0;          // to metres
  Pose pose;
  bool flip_normals = false;
};

struct InstrumentSpec {
  Pose base;                        // entry point; local +x = insertion direction
  std::optional<double> insertion;  // inserted length at t = 0 (none: whole length, no advancer)
  // instrument.advancer.max_force: the advancer stalls (holds the inserted length) in a step whose push would
  // take the proximal force above this, N; none: displacement-controlled without a limit.
  std::optional<double> max_advancer_force;
  std::vector<SegmentSpec> segments;
  std::vector<MagnetSpec> magnets;
  // false: no gradient force on the magnetised segments (the magnets carry their own flag, which defaults to this).
  bool gradient_force = true;
  double total_length() const;
};

struct Scene {
  std::string name;
  std::filesystem::path file;
  double time_step = 0.02;
  std::optional<double> duration;                           // s; absent: the inputs' last time, else 10 s
  Eigen::Vector3d initial_field = Eigen::Vector3d::Zero();  // desired field at t = 0, T
  ContactSpec contact;
  InstrumentSpec instrument;
  StepperSettings solver;  // tolerances, damping and gravity
  std::vector<EnvironmentMesh> environment;
  // Task: a generated anatomy whose entry pose is the default base, and a named target region of it.
  std::string anatomy;
  std::string target;
  bool base_given = false;
  std::optional<std::filesystem::path> inputs;
  int shape_every = 10;  // steps between recorded shapes
  EmnsSpec emns;         // what the eMNS is; each Simulation builds its own from it
};

// Reads and checks a scene file; errors name the file, the key and what was expected.
Scene load_scene(const std::filesystem::path& path);
Scene parse_scene(const YamlReader& root, const std::filesystem::path& scene_dir);

}  // namespace mcrsim
