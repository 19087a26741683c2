#pragma once
// A design sweep (the paper's Table I study): the same scene and inputs replayed for every combination of
// parameter values, each design an independent run in its own folder, runs spread over worker threads.
// Every design gets its own Scene parsed from its own YAML document, so runs share nothing and a parallel
// sweep writes the same bytes as a serial one.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "mcrsim/scene/scene_overrides.hpp"
#include "mcrsim/sim/run.hpp"

namespace mcrsim {

// One swept key and its values: `instrument.segments[1].length=0.014,0.034,0.054`.
struct SweepParameter {
  std::string path;
  std::vector<std::string> values;  // YAML text of each value
};

// Parses "KEY=V1,V2,..."; commas inside [ ] belong to a list value ("emns.field=[0,0.02,0],[0.02,0,0]").
SweepParameter parse_sweep_parameter(const std::string& text);

struct SweepDesign {
  std::vector<SceneOverride> overrides;  // one per parameter, in parameter order
  std::string folder;                    // e.g. "segments1.length=0.034"
};

// The Cartesian product of the parameters' values, the last parameter varying fastest. Folder names drop
// the first key of each path (usually "instrument") and the brackets; a name that two designs would share
// is an InputError.
std::vector<SweepDesign> sweep_designs(const std::vector<SweepParameter>& parameters);

struct SweepOptions {
  std::filesystem::path scene;
  std::vector<SweepParameter> parameters;
  std::optional<std::filesystem::path> inputs;  // default: the scene's
  std::optional<double> duration;               // default: as `mcrsim run`
  int jobs = 1;                                 // worker threads
  std::filesystem::path out;
};

struct SweepRow {
  SweepDesign design;
  RunResult result;
};

// Called (from a worker thread, one call at a time) when a design has finished: the row, how many designs
// are done and how many there are.
using SweepProgress = std::function<void(const SweepRow& row, std::size_t done, std::size_t total)>;

// Checks every design's scene and the inputs before any run starts, runs the designs in `jobs` threads,
// writes out/<design.folder>/ for each and out/sweep.csv, and returns the rows in design order. A design
// whose simulation fails is reported in its row; it does not stop the others.
std::vector<SweepRow> run_sweep(const SweepOptions& options, const SweepProgress& progress = {});

// out/sweep.csv: the design's values, status, final tip position and direction, the tip's angle from the
// base axis, tip path length, steps, simulated and wall time, steps per second, folder, error.
void write_sweep_table(const std::filesystem::path& file, const std::vector<SweepParameter>& parameters,
                       const std::vector<SweepRow>& rows, const Eigen::Vector3d& base_axis);

// Draws out/sweep.png with scripts/plot_sweep.py ($MCRSIM_PLOT_SWEEP_SCRIPT overrides the path) and the
// interpreter of analysis::plot_python(). Returns an empty string when drawn, else why not (the script's
// exit status 2 means matplotlib is missing). The script's output goes to out/plot_log.txt.
std::string plot_sweep(const std::filesystem::path& out);

}  // namespace mcrsim
