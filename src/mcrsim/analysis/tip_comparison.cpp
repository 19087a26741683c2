#include "mcrsim/analysis/tip_comparison.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <numbers>

#include "mcrsim/analysis/resample.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::analysis {
namespace {

constexpr double kMillimetresPerMetre = 1e3;
constexpr double kDegreesPerRadian = 180.0 / std::numbers::pi;

struct CroppedSeries {
  Eigen::MatrixXd samples;
  std::vector<std::int64_t> keys_ns;
};

std::string window_text(double start, double end) {
  return "[" + std::to_string(start) + ", " + std::to_string(end) + "] s";
}

// Steps 1-2 for one series: keep the samples in [start, end] and key them for binning, the first and
// last kept sample pinned to the window's edges.
CroppedSeries crop(const TipSeries& series, const Eigen::MatrixXd& samples, double start, double end) {
  std::vector<Eigen::Index> kept;
  for (Eigen::Index r = 0; r < samples.rows(); ++r) {
    const double t = samples(r, tip_column::time);
    if (t >= start && t <= end) kept.push_back(r);
  }
  if (kept.size() < 2) {
    throw InputError(
        series.source, "window",
        "expected at least two samples in " + window_text(start, end) + " (" + std::to_string(kept.size()) + " found)");
  }
  CroppedSeries out;
  out.samples.resize(static_cast<Eigen::Index>(kept.size()), samples.cols());
  out.keys_ns.resize(kept.size());
  for (std::size_t i = 0; i < kept.size(); ++i) {
    out.samples.row(static_cast<Eigen::Index>(i)) = samples.row(kept[i]);
    out.keys_ns[i] = sample_time_to_ns(samples(kept[i], tip_column::time));
  }
  out.keys_ns.front() = given_time_to_ns(start);
  out.keys_ns.back() = given_time_to_ns(end);
  return out;
}

// |a - b| folded onto [0, π]: the angle between the directions (sin a, cos a) and (sin b, cos b).
double angle_between(double a, double b) {
  const double d = std::remainder(a - b, 2.0 * std::numbers::pi);
  return std::abs(d);
}

}  // namespace

ComparisonResult compare_tip_series(const TipSeries& experiment, const TipSeries& simulation,
                                    const CompareOptions& options) {
  if (!(options.resample_period > 0.0) || !std::isfinite(options.resample_period)) {
    throw InputError("command line", "--resample", "expected a positive bin width in seconds");
  }
  if (experiment.size() == 0) throw InputError(experiment.source, "", "expected at least one sample");
  if (simulation.size() == 0) throw InputError(simulation.source, "", "expected at least one sample");

  ComparisonResult result;
  // 1. Time alignment.
  const Eigen::Vector2d window = options.window.value_or(Eigen::Vector2d(
      experiment.samples(0, tip_column::time), experiment.samples(experiment.size() - 1, tip_column::time)));
  if (!(window.x() < window.y())) {
    throw InputError("command line", "--window", "expected T0 < T1, got " + window_text(window.x(), window.y()));
  }
  result.window = window;
  Eigen::MatrixXd shifted = simulation.samples;
  const double delta = window.x() - simulation.samples(0, tip_column::time);
  shifted.col(tip_column::time).array() += delta;

  const CroppedSeries exp_cropped = crop(experiment, experiment.samples, window.x(), window.y());
  const CroppedSeries sim_cropped =
      crop(simulation, shifted, window.x() + options.sim_shift, window.y() + options.sim_shift);
  result.experiment_samples = static_cast<std::size_t>(exp_cropped.samples.rows());
  result.simulation_samples = static_cast<std::size_t>(sim_cropped.samples.rows());

  // 2. Bins.
  const std::int64_t bin_ns = given_time_to_ns(options.resample_period);
  if (bin_ns <= 0) throw InputError("command line", "--resample", "expected a bin width of at least 1 ns");
  const BinnedSamples exp_bins = resample_mean(exp_cropped.keys_ns, exp_cropped.samples, bin_ns);
  const BinnedSamples sim_bins = resample_mean(sim_cropped.keys_ns, sim_cropped.samples, bin_ns);

  // 3-5. Pair in order, offset, angles, errors.
  const Eigen::Index pairs = std::min(exp_bins.bins(), sim_bins.bins());
  result.bins.reserve(static_cast<std::size_t>(pairs));
  double position_sum = 0.0;
  double angle_sum = 0.0;
  for (Eigen::Index b = 0; b < pairs; ++b) {
    PairedBin bin;
    bin.experiment_time = exp_bins.means(b, tip_column::time);
    bin.simulation_time = sim_bins.means(b, tip_column::time);
    bin.experiment = planar_pose(experiment.format, exp_bins.means.row(b));
    bin.experiment.position += options.experiment_offset;
    bin.simulation = planar_pose(simulation.format, sim_bins.means.row(b));
    bin.position_error = (bin.simulation.position - bin.experiment.position).norm();
    bin.angle_error = angle_between(bin.simulation.angle, bin.experiment.angle);
    bin.experiment_interpolated = exp_bins.sample_counts[static_cast<std::size_t>(b)] == 0;
    bin.simulation_interpolated = sim_bins.sample_counts[static_cast<std::size_t>(b)] == 0;
    position_sum += bin.position_error;
    angle_sum += bin.angle_error;
    result.bins.push_back(bin);
  }

  // 6. Means and way-points.
  result.mean_position_error = position_sum / static_cast<double>(pairs);
  result.mean_angle_error = angle_sum / static_cast<double>(pairs);
  for (const double t : options.waypoint_times) {
    std::size_t nearest = 0;
    for (std::size_t b = 1; b < result.bins.size(); ++b) {
      if (std::abs(result.bins[b].simulation_time - t) < std::abs(result.bins[nearest].simulation_time - t)) {
        nearest = b;
      }
    }
    result.waypoints.push_back({t, nearest, result.bins[nearest].position_error, result.bins[nearest].angle_error});
  }
  return result;
}

nlohmann::json to_json(const ComparisonResult& result) {
  nlohmann::json waypoints = nlohmann::json::array();
  for (const auto& w : result.waypoints) {
    waypoints.push_back({{"t", w.time},
                         {"position_error_mm", w.position_error * kMillimetresPerMetre},
                         {"angle_error_deg", w.angle_error * kDegreesPerRadian},
                         {"simulation_time", result.bins[w.bin].simulation_time}});
  }
  return {{"mean_position_error_mm", result.mean_position_error * kMillimetresPerMetre},
          {"mean_angle_error_deg", result.mean_angle_error * kDegreesPerRadian},
          {"bins", result.bins.size()},
          {"waypoints", waypoints},
          {"window", {result.window.x(), result.window.y()}}};
}

void write_comparison_csv(const ComparisonResult& result, const std::filesystem::path& dir) {
  std::error_code ec;
  std::filesystem::create_directories(dir, ec);
  if (ec) throw InputError(dir.string(), "--plot", "expected a folder that can be created: " + ec.message());
  const auto open = [&](const char* name) {
    std::ofstream out(dir / name);
    if (!out) throw InputError((dir / name).string(), "--plot", "expected a writable file");
    out.precision(17);
    return out;
  };
  {
    std::ofstream out = open("bins.csv");
    out << "experiment_time,simulation_time,experiment_x,experiment_y,experiment_angle,simulation_x,"
           "simulation_y,simulation_angle,position_error_mm,angle_error_deg,experiment_interpolated,"
           "simulation_interpolated\n";
    for (const auto& b : result.bins) {
      out << b.experiment_time << ',' << b.simulation_time << ',' << b.experiment.position.x() << ','
          << b.experiment.position.y() << ',' << b.experiment.angle << ',' << b.simulation.position.x() << ','
          << b.simulation.position.y() << ',' << b.simulation.angle << ',' << b.position_error * kMillimetresPerMetre
          << ',' << b.angle_error * kDegreesPerRadian << ',' << (b.experiment_interpolated ? 1 : 0) << ','
          << (b.simulation_interpolated ? 1 : 0) << '\n';
    }
  }
  {
    std::ofstream out = open("waypoints.csv");
    out << "t,bin,simulation_time,position_error_mm,angle_error_deg\n";
    for (const auto& w : result.waypoints) {
      out << w.time << ',' << w.bin << ',' << result.bins[w.bin].simulation_time << ','
          << w.position_error * kMillimetresPerMetre << ',' << w.angle_error * kDegreesPerRadian << '\n';
    }
  }
}

}  // namespace mcrsim::analysis
