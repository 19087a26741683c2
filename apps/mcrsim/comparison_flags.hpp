#pragma once
// The flags of the Table II comparison that `compare` and `identify` share: the experiment's time window, the
// simulation's lag, the resampling bins and the experiment's offset.
#include <CLI/CLI.hpp>
#include <vector>

#include "cli_checks.hpp"
#include "mcrsim/analysis/tip_comparison.hpp"

namespace mcrsim::app {

struct ComparisonFlags {
  std::vector<double> window;
  double sim_shift = 0.0;
  double resample = 0.3;
  std::vector<double> offset;

  void add_to(CLI::App* cmd) {
    cmd->add_option("--window", window, "T0,T1: the experiment's time window, s")
        ->delimiter(',')
        ->expected(2)
        ->check(finite_range(-1e6, 1e6));
    cmd->add_option("--sim-shift", sim_shift, "s by which the simulation lags the experiment")
        ->check(finite_range(-1e6, 1e6));
    cmd->add_option("--resample", resample, "bin width, s")->capture_default_str()->check(positive(1e6));
    cmd->add_option("--offset", offset, "DX,DY added to the experiment's x, y, m")
        ->delimiter(',')
        ->expected(2)
        ->check(finite_range(-1e3, 1e3));
  }

  // Sets the comparison's window, lag, bins and offset (the other options are left as they are).
  void apply(analysis::CompareOptions& options) const {
    if (!window.empty()) options.window = Eigen::Vector2d(window[0], window[1]);
    options.sim_shift = sim_shift;
    options.resample_period = resample;
    if (!offset.empty()) options.experiment_offset = {offset[0], offset[1]};
  }
};

}  // namespace mcrsim::app
