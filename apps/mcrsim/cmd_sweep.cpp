// mcrsim sweep SCENE.yaml --set KEY=V1,V2,... [--set ...] [--inputs F.csv] [--duration S] [--jobs N] [--shard K/N]
//   --out DIR
// Under mpirun (or srun) the designs are spread over the ranks; rank 0 writes every file.
#include <unistd.h>

#include <cstdio>
#include <memory>
#include <string>
#include <tuple>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/cluster/task_farm.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/sweep/shards.hpp"
#include "mcrsim/sweep/sweep.hpp"

namespace mcrsim::app {
namespace {

struct SweepCommandOptions {
  std::string scene;
  std::vector<std::string> sets;
  std::string inputs;
  double duration = -1.0;
  int jobs = 1;
  std::string shard;
  std::string out;
  bool no_plot = false;
  bool quiet = false;
};

int run(const SweepCommandOptions& o, const cluster::Session& session);

int run(const SweepCommandOptions& o) {
  // MPI starts here (when an MPI launcher started the process) and ends when the command returns.
  const cluster::Session session;
  try {
    return run(o, session);
  } catch (const cluster::PeerFailed& e) {
    return e.status;  // the rank that found the bad input said why
  }
}

int run(const SweepCommandOptions& o, const cluster::Session& session) {
  SweepOptions options;
  options.scene = o.scene;
  for (const std::string& s : o.sets) options.parameters.push_back(parse_sweep_parameter(s));
  if (!o.inputs.empty()) options.inputs = o.inputs;
  if (o.duration >= 0) options.duration = o.duration;
  options.jobs = o.jobs;
  options.out = o.out;
  if (!o.shard.empty()) std::tie(options.shard, options.shards) = parse_shard(o.shard);

  const bool terminal = !o.quiet && isatty(STDERR_FILENO);
  const std::vector<SweepRow> rows =
      run_sweep(session, options, [&](const SweepRow& row, std::size_t done, std::size_t total) {
        if (!terminal) return;
        const RunResult& r = row.result;
        std::fprintf(stderr, "[%zu/%zu] %s: %s, %ld steps, %.0f steps/s, tip at [%.5f, %.5f, %.5f] m\n", done, total,
                     row.design.folder.c_str(), r.finished() ? "finished" : "FAILED", r.steps, r.steps_per_second,
                     r.tip_position.x(), r.tip_position.y(), r.tip_position.z());
      });
  if (session.rank() != 0) return 0;

  int failed = 0;
  for (const SweepRow& row : rows) failed += row.result.finished() ? 0 : 1;
  int status = 0;
  if (!o.no_plot && options.shards == 0) {
    const std::string why = plot_sweep(options.out);
    if (!why.empty()) {
      std::fprintf(stderr, "mcrsim sweep: sweep.png not drawn: %s\n", why.c_str());
      status = 2;
    }
  }
  if (!o.quiet) {
    const std::string table = options.shards > 0 ? shard_table_name(options.shard, options.shards) : "sweep.csv";
    std::printf("%zu designs (%d failed) -> %s%s\n", rows.size(), failed, (options.out / table).string().c_str(),
                session.distributed() ? (" (" + std::to_string(session.size()) + " MPI ranks)").c_str() : "");
  }
  if (failed > 0) return 3;
  return status;
}

Command add_sweep_command(CLI::App& parent) {
  auto options = std::make_shared<SweepCommandOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "sweep", "Replay a scene for every combination of --set values; one folder per design, sweep.csv, sweep.png");
  cmd->add_option("scene", options->scene, "Scene file (YAML)")->required();
  cmd->add_option("--set", options->sets, "KEY=V1,V2,... e.g. instrument.segments[1].length=0.014,0.034,0.054")
      ->required()
      ->allow_extra_args(false)
      ->take_all();
  cmd->add_option("--inputs", options->inputs, "Inputs CSV; overrides the scene's");
  cmd->add_option("--duration", options->duration, "Simulated time in seconds (default: scene, else inputs)")
      ->check(positive(1e6));
  cmd->add_option("--jobs,-j", options->jobs, "Designs run at once, each in its own thread (per MPI rank)")
      ->capture_default_str()
      ->check(CLI::Range(1, 1024));
  cmd->add_option("--shard", options->shard,
                  "K/N: run only the K-th of N shares of the designs (job arrays); writes sweep-shard-K-of-N.csv "
                  "for `mcrsim sweep-merge`");
  cmd->add_option("--out", options->out, "Output folder")->required();
  cmd->add_flag("--no-plot", options->no_plot, "Write the CSV files only");
  cmd->add_flag("--quiet,-q", options->quiet, "No progress lines or summary line");
  return {cmd, [options] { return run(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(15, add_sweep_command);

}  // namespace mcrsim::app
