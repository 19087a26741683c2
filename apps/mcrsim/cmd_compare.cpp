// `mcrsim compare`: the Table II comparison of a simulated tip trajectory with a tracked experiment.
#include <fmt/format.h>

#include <iostream>
#include <memory>
#include <numbers>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "comparison_flags.hpp"
#include "commands.hpp"
#include "mcrsim/analysis/comparison_plot.hpp"
#include "mcrsim/analysis/tip_comparison.hpp"
#include "mcrsim/analysis/tip_series.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::app {
namespace {

struct CompareArgs {
  std::string experiment;
  std::string simulation;
  ComparisonFlags comparison;
  std::vector<double> waypoints;
  bool json = false;
  std::string plot_dir;
};

int run_compare(const CompareArgs& args) {
  using namespace mcrsim::analysis;
  const TipSeries experiment = read_tip_series(args.experiment);
  const TipSeries simulation = read_tip_series(args.simulation);
  CompareOptions options;
  args.comparison.apply(options);
  options.waypoint_times = args.waypoints;
  const ComparisonResult result = compare_tip_series(experiment, simulation, options);

  if (args.json) {
    std::cout << to_json(result).dump(2) << "\n";
  } else {
    constexpr double deg = 180.0 / std::numbers::pi;
    std::cout << fmt::format("experiment: {} ({}, {} samples in the window)\n", experiment.source,
                             format_name(experiment.format), result.experiment_samples)
              << fmt::format("simulation: {} ({}, {} samples in the window)\n", simulation.source,
                             format_name(simulation.format), result.simulation_samples)
              << fmt::format("window [{}, {}] s, {} bins of {} s\n", result.window.x(), result.window.y(),
                             result.bins.size(), options.resample_period)
              << fmt::format("mean position error {:.1f} mm, mean angle error {:.1f} deg\n",
                             1e3 * result.mean_position_error, deg * result.mean_angle_error);
    for (const auto& w : result.waypoints) {
      std::cout << fmt::format("way-point t = {} s (bin at {:.2f} s): {:.1f} mm, {:.1f} deg\n", w.time,
                               result.bins[w.bin].simulation_time, 1e3 * w.position_error, deg * w.angle_error);
    }
  }

  if (!args.plot_dir.empty()) {
    write_comparison_csv(result, args.plot_dir);
    const PlotOutcome plot = run_comparison_plot(args.plot_dir);
    if (!plot.ok()) {
      std::cerr << "error: no plots drawn: " << plot.message << "\n"
                << "(the paired data is in " << args.plot_dir << "/bins.csv and waypoints.csv)\n";
      return 2;
    }
    if (!args.json) std::cout << "plots: " << args.plot_dir << "/trajectory.png, errors.png\n";
  }
  return 0;
}

Command add_compare_command(CLI::App& parent) {
  auto* cmd =
      parent.add_subcommand("compare", "Table II errors between a tracked experiment and a simulated tip trajectory");
  auto args = std::make_shared<CompareArgs>();
  cmd->add_option("--experiment", args->experiment, "tracked tip (t,x,y,ang), a topic dump or a tip.csv")->required();
  cmd->add_option("--simulation", args->simulation, "simulated tip: tip.csv, a topic dump or t,x,y,ang")->required();
  args->comparison.add_to(cmd);
  cmd->add_option("--waypoints", args->waypoints, "T1,T2,...: way-point times on the simulation clock, s")
      ->delimiter(',')
      ->check(finite_range(-1e6, 1e6));
  cmd->add_flag("--json", args->json, "print the errors as JSON");
  cmd->add_option("--plot", args->plot_dir, "folder for the paired data (CSV) and the plots (PNG)");
  return {cmd, [args]() { return run_compare(*args); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(70, add_compare_command);

}  // namespace mcrsim::app
