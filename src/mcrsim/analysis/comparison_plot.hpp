#pragma once
// Plots of a comparison (trajectory overlay, errors over time) are drawn by scripts/plot_compare.py with
// matplotlib; this runs it on the CSV files that write_comparison_csv left in a folder.
#include <filesystem>
#include <string>

namespace mcrsim::analysis {

struct PlotOutcome {
  enum class Status { drawn, no_python, no_matplotlib, failed };
  Status status = Status::failed;
  std::string message;  // what went wrong, with the script's own output
  bool ok() const { return status == Status::drawn; }
};

// The plotting script: $MCRSIM_PLOT_COMPARE_SCRIPT if set, else scripts/plot_compare.py of the source
// tree this library was built from.
std::filesystem::path comparison_plot_script();

// The interpreter: $MCRSIM_PYTHON if set, else Debian's /usr/bin/python3 (where python3-matplotlib is
// installed) when it exists, else `python3` from PATH.
std::string plot_python();

// Runs `python3 plot_compare.py DIR`; its output goes to DIR/plot_log.txt. Writes trajectory.png and
// errors.png into DIR when matplotlib is there.
PlotOutcome run_comparison_plot(const std::filesystem::path& dir);

}  // namespace mcrsim::analysis
