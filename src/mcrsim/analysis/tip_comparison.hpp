#pragma once
// The sim-to-real comparison of the paper's Table II: align a simulated tip trajectory with a tracked
// experiment in time, resample both onto fixed bins, pair them bin by bin and measure the planar
// position error and the tip angle error, on average and at chosen way-points.
//
// The procedure, in the order compare_tip_series applies it (each step is the reference's own):
//  1. Simulation clock: the whole simulated series is shifted so that its first sample (in file order)
//     sits at the window start t0; simulation samples are then taken in [t0 + s, t1 + s] (s = sim_shift)
//     and experiment samples in [t0, t1], both ends included.
//  2. Both cropped series are resampled onto bins of `resample_period` aligned to whole multiples of it
//     (see resample.hpp); for the binning only, the first and last sample of each cropped series count
//     as if they sat exactly at its window's start and end. Every column is averaged (time and
//     quaternion components too) and empty bins are interpolated. The bins are paired in order.
//  3. The offset is added to the experiment's x and y.
//  4. Angles: the tracked `ang` as averaged; for a quaternion series atan2(dx, dy) of the local x axis
//     of the (normalised) mean quaternion.
//  5. Position error = planar distance; angle error = |angle difference|, wrapped to [0, π] so that it
//     is the angle between the two pointing directions.
//  6. Means over all paired bins; a way-point's error is that of the bin whose mean simulation time is
//     nearest the way-point time (the first such bin on a tie).
#include <Eigen/Core>
#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <vector>

#include "mcrsim/analysis/tip_series.hpp"

namespace mcrsim::analysis {

struct CompareOptions {
  // [t0, t1] on the experiment's clock, s; absent: the experiment's first and last sample times.
  std::optional<Eigen::Vector2d> window;
  double sim_shift = 0.0;                                       // s by which the simulation lags the video
  double resample_period = 0.3;                                 // s
  Eigen::Vector2d experiment_offset = Eigen::Vector2d::Zero();  // m, added to the experiment's x, y
  std::vector<double> waypoint_times;                           // s, on the (shifted) simulation clock
};

struct PairedBin {
  double experiment_time = 0.0;  // bin mean of the experiment's time column, s
  double simulation_time = 0.0;  // bin mean of the shifted simulation time, s
  PlanarTipPose experiment;      // offset applied
  PlanarTipPose simulation;
  double position_error = 0.0;           // m
  double angle_error = 0.0;              // rad
  bool experiment_interpolated = false;  // the bin held no sample and was interpolated
  bool simulation_interpolated = false;
};

struct WaypointError {
  double time = 0.0;            // the requested way-point time, s
  std::size_t bin = 0;          // index into ComparisonResult::bins
  double position_error = 0.0;  // m
  double angle_error = 0.0;     // rad
};

struct ComparisonResult {
  std::vector<PairedBin> bins;
  double mean_position_error = 0.0;  // m
  double mean_angle_error = 0.0;     // rad
  std::vector<WaypointError> waypoints;
  Eigen::Vector2d window = Eigen::Vector2d::Zero();  // the window used, s
  std::size_t experiment_samples = 0;                // samples inside the window
  std::size_t simulation_samples = 0;
};

// Throws InputError (naming the file) for options that cannot apply: a window that is empty or leaves
// fewer than two samples of a series, a non-positive resample period.
ComparisonResult compare_tip_series(const TipSeries& experiment, const TipSeries& simulation,
                                    const CompareOptions& options);

// {"mean_position_error_mm", "mean_angle_error_deg", "bins", "waypoints": [{"t", "position_error_mm",
// "angle_error_deg", "simulation_time"}], "window": [t0, t1]}
nlohmann::json to_json(const ComparisonResult& result);

// Writes `dir`/bins.csv (one row per paired bin, poses in m and rad, errors in mm and degrees) and
// `dir`/waypoints.csv, the input of scripts/plot_compare.py. Creates `dir`.
void write_comparison_csv(const ComparisonResult& result, const std::filesystem::path& dir);

}  // namespace mcrsim::analysis
