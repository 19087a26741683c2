#pragma once
// The instrument shapes of a finished run, read from its output folder: shapes.csv (every node at each
// recorded step: step,t,node,x,y,z,qx,qy,qz,qw) and, when present, tip.csv (t,x,y,z,qx,qy,qz,qw), whose
// pose is the tip the markers sit on. Without tip.csv the tip is the node with the highest index (nodes
// run from proximal to distal).
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <filesystem>
#include <vector>

namespace mcrsim::tracking {

struct InstrumentShape {
  double time = 0.0;                   // s
  std::vector<Eigen::Vector3d> nodes;  // m, proximal to distal
  Eigen::Vector3d tip_position = Eigen::Vector3d::Zero();
  Eigen::Quaterniond tip_orientation = Eigen::Quaterniond::Identity();  // tip direction = local x

  Eigen::Vector3d tip_direction() const { return tip_orientation * Eigen::Vector3d::UnitX(); }
};

struct RunRecording {
  std::vector<InstrumentShape> steps;  // in time order

  // The recorded step nearest to `time` (the earlier one on a tie). Needs at least one step.
  const InstrumentShape& nearest(double time) const;
};

// Throws InputError naming the file, line and column for a malformed or missing shapes.csv.
RunRecording read_run(const std::filesystem::path& run_dir);

}  // namespace mcrsim::tracking
