// mcrsim sweep-merge DIR... [--out DIR] [--no-plot] [--quiet]: the shards of a job array's sweep
// (sweep --shard K/N) assembled into the sweep.csv and sweep.png of one run.
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "commands.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/sweep/sweep.hpp"

namespace mcrsim::app {
namespace {

struct SweepMergeOptions {
  std::vector<std::string> folders;
  std::string out;
  bool no_plot = false;
  bool quiet = false;
};

int run(const SweepMergeOptions& o) {
  std::vector<std::filesystem::path> folders(o.folders.begin(), o.folders.end());
  if (o.out.empty() && folders.size() > 1) {
    throw InputError("sweep-merge", "--out", "an output folder when the shards are in several folders");
  }
  const std::filesystem::path out = o.out.empty() ? folders.front() : std::filesystem::path(o.out);
  const std::size_t designs = merge_sweep_shards(folders, out);
  int status = 0;
  if (!o.no_plot) {
    const std::string why = plot_sweep(out);
    if (!why.empty()) {
      std::fprintf(stderr, "mcrsim sweep-merge: sweep.png not drawn: %s\n", why.c_str());
      status = 2;
    }
  }
  if (!o.quiet) std::printf("%zu designs -> %s\n", designs, (out / "sweep.csv").string().c_str());
  return status;
}

Command add_sweep_merge_command(CLI::App& parent) {
  auto options = std::make_shared<SweepMergeOptions>();
  CLI::App* cmd = parent.add_subcommand("sweep-merge",
                                        "Assemble the shards of `sweep --shard K/N` into one sweep.csv and sweep.png");
  cmd->add_option("folders", options->folders, "Folders holding the sweep-shard-K-of-N.csv tables")->required();
  cmd->add_option("--out", options->out, "Output folder (default: the one folder given)");
  cmd->add_flag("--no-plot", options->no_plot, "Write sweep.csv only");
  cmd->add_flag("--quiet,-q", options->quiet, "No summary line");
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(16, add_sweep_merge_command);

}  // namespace mcrsim::app
