#pragma once
// Tip trajectories as the sim-to-real comparison reads them: a tracked experiment, the reference
// simulator's ROS topic dump, or mcrsim's own tip.csv. The format is recognised by the header.
#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace mcrsim::analysis {

enum class TipSeriesFormat {
  tracked,     // t,x,y,ang: video tracker output (s, m, m, rad from +y towards +x)
  topic_dump,  // %time (ns), field.position.{x,y,z}, field.orientation.{x,y,z,w}
  mcrsim_tip,  // t,x,y,z,qx,qy,qz,qw: `mcrsim run` output
};

std::string_view format_name(TipSeriesFormat format);

// Column positions in TipSeries::samples, whatever the order in the file. Time is always column 0.
namespace tip_column {
inline constexpr Eigen::Index time = 0;
inline constexpr Eigen::Index x = 1;
inline constexpr Eigen::Index y = 2;
inline constexpr Eigen::Index tracked_angle = 3;  // tracked format only
inline constexpr Eigen::Index z = 3;              // quaternion formats only
inline constexpr Eigen::Index qx = 4;
inline constexpr Eigen::Index qy = 5;
inline constexpr Eigen::Index qz = 6;
inline constexpr Eigen::Index qw = 7;
}  // namespace tip_column

// Every column of the file, in file row order, so that a resampling can average all of them (the
// Table II procedure averages the time and the quaternion components too).
struct TipSeries {
  TipSeriesFormat format = TipSeriesFormat::tracked;
  std::string source;  // file name, for messages
  // One row per sample. Time in seconds (a topic dump's nanoseconds are converted as double(ns)·1e-9,
  // the reference's arithmetic); positions in metres; then `ang` (rad) or z and the quaternion.
  Eigen::MatrixXd samples;

  Eigen::Index size() const { return samples.rows(); }
  bool has_quaternion() const { return format != TipSeriesFormat::tracked; }
};

// Pose in the plane of the phantom: position (m) and the tip direction's angle from +y towards +x
// (rad), so that the direction is (sin angle, cos angle).
struct PlanarTipPose {
  Eigen::Vector2d position = Eigen::Vector2d::Zero();
  double angle = 0.0;
};

// Reads the planar pose from one row of `samples` of a series of `format`. For the quaternion formats
// the quaternion is normalised first and the tip direction is its frame's local x axis.
PlanarTipPose planar_pose(TipSeriesFormat format, const Eigen::Ref<const Eigen::RowVectorXd>& row);

// Parses CSV text; `source` names it in errors. Malformed input throws one InputError naming the
// source, the line and column, and what was expected.
TipSeries parse_tip_series(std::string_view text, const std::string& source);
TipSeries read_tip_series(const std::filesystem::path& path);

}  // namespace mcrsim::analysis
