#pragma once
// A design sweep (the paper's Table I study): the same scene and inputs replayed for every combination of
// parameter values, each design an independent run in its own folder, runs spread over worker threads, over
// the ranks of an MPI job (cluster/task_farm.hpp), or over the shards of a job array. Every design gets its
// own Scene parsed from its own YAML document, so runs share nothing and a parallel or distributed sweep
// writes the same bytes as a serial one.
#include <cstddef>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "mcrsim/scene/scene_overrides.hpp"
#include "mcrsim/sim/run.hpp"

namespace mcrsim {

namespace cluster {
class Session;
}  // namespace cluster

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
  int jobs = 1;                                 // worker threads (per MPI rank)
  std::filesystem::path out;
  // Run only the `shard`-th of `shards` shares (1-based): designs k with k % shards == shard - 1, written
  // with sweep-shard-K-of-N.csv instead of sweep.csv (see merge_sweep_shards). 0 of 0: every design.
  int shard = 0;
  int shards = 0;
};

// Parses "K/N" (1 <= K <= N) of --shard.
std::pair<int, int> parse_shard(const std::string& text);

struct SweepRow {
  SweepDesign design;
  RunResult result;
};

// Called (from a worker thread, one call at a time) when a design has finished: the row, how many designs
// are done and how many there are.
using SweepProgress = std::function<void(const SweepRow& row, std::size_t done, std::size_t total)>;

// Checks every design's scene and the inputs before any run starts, runs the designs in `jobs` threads,
// writes out/<design.folder>/ for each and out/sweep.csv (or the shard's table), and returns the rows in
// design order. A design whose simulation fails is reported in its row; it does not stop the others.
// For a task scene it also writes out/anatomy_centerline.csv, which sweep.png draws the designs over.
std::vector<SweepRow> run_sweep(const SweepOptions& options, const SweepProgress& progress = {});

// The same over the ranks of an MPI job: every rank calls it with the same options. Rank 0 hands the
// designs out, runs its share in its own threads, writes every folder (the other ranks send their files)
// and the table, and returns the rows; the other ranks return no rows. The files are those of
// run_sweep(options) byte for byte, except the wall times.
std::vector<SweepRow> run_sweep(const cluster::Session& session, const SweepOptions& options,
                                const SweepProgress& progress = {});

// out/sweep.csv: the design's values, status, final tip position and direction, the tip's angle from the
// base axis, tip path length, steps, simulated and wall time, steps per second, the task's outcome (target
// reached at the end, first time in the target; empty without a target), the peak contact and advancer
// forces, folder, error. With `design_index`, a first column `design` holds each row's index among all the
// designs (a shard's table).
void write_sweep_table(const std::filesystem::path& file, const std::vector<SweepParameter>& parameters,
                       const std::vector<SweepRow>& rows, const Eigen::Vector3d& base_axis,
                       const std::vector<std::size_t>* design_index = nullptr);

// `mcrsim sweep-merge`: reads the sweep-shard-K-of-N.csv tables in `folders`, checks that they are the N
// shards of one sweep (same columns, each shard once, every design once) and writes out/sweep.csv, the
// table one run would have written. Design folders (and anatomy_centerline.csv) not already in `out` are
// copied there. Returns the number of designs. Anything wrong is an InputError naming the table.
std::size_t merge_sweep_shards(const std::vector<std::filesystem::path>& folders, const std::filesystem::path& out);

// Draws out/sweep.png with scripts/plot_sweep.py ($MCRSIM_PLOT_SWEEP_SCRIPT overrides the path) and the
// interpreter of analysis::plot_python(). Returns an empty string when drawn, else why not (the script's
// exit status 2 means matplotlib is missing). The script's output goes to out/plot_log.txt.
std::string plot_sweep(const std::filesystem::path& out);

}  // namespace mcrsim
