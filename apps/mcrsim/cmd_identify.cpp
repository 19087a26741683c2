// mcrsim identify SCENE --inputs I.csv --experiment E.csv --fit NAME,NAME [--start V,V] [--bounds LO:HI,LO:HI]
//   [--window T0,T1] [--sim-shift S] [--resample DT] [--offset DX,DY] [--position-weight W] [--angle-weight W]
//   [--jobs N] [--max-iterations N] [--stages N] [--out report.json] [--quiet]
// Under mpirun (or srun) the candidate simulations are spread over the ranks; rank 0 reports.
#include <fmt/format.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iostream>
#include <memory>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "cli_checks.hpp"
#include "comparison_flags.hpp"
#include "commands.hpp"
#include "mcrsim/analysis/tip_series.hpp"
#include "mcrsim/cluster/task_farm.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/identify/identify.hpp"
#include "mcrsim/sim/inputs.hpp"

namespace mcrsim::app {
namespace {

constexpr double kDegree = 180.0 / std::numbers::pi;

struct IdentifyArgs {
  std::string scene;
  std::string inputs;
  std::string experiment;
  std::string fit;
  std::vector<double> start;
  std::vector<std::string> bounds;
  ComparisonFlags comparison;
  double position_weight = 1.0;
  double angle_weight = 1.0;
  int jobs = 0;
  int max_iterations = 50;
  int stages = 1;
  double difference_step = 1e-3;
  std::string out;
  bool quiet = false;
};

double parse_bound(const std::string& text, const std::string& item) {
  try {
    std::size_t used = 0;
    const double v = std::stod(text, &used);
    if (used == text.size()) return v;
  } catch (const std::exception&) {
  }
  throw InputError("command line", "--bounds", "LO:HI numbers for each fitted parameter, got '" + item + "'");
}

std::string values_text(const std::vector<double>& values) {
  std::string s;
  for (double v : values) s += fmt::format("{}{:.6g}", s.empty() ? "" : ", ", v);
  return s;
}

int run_identify(const IdentifyArgs& args, const cluster::Session& session) {
  using namespace mcrsim::analysis;
  // Every input is read and checked before the first simulation, on every rank of an MPI job.
  std::optional<SceneSource> source;
  std::optional<InputSchedule> schedule;
  TipSeries experiment;
  IdentifyOptions options;
  cluster::check_on_all_ranks(session, [&] {
    source.emplace(SceneSource::from_file(args.scene));
    const Scene& prototype = source->prototype();
    if (args.inputs.empty() && !prototype.inputs) {
      throw InputError(args.scene, "inputs", "an inputs file: the scene's `inputs` key or --inputs");
    }
    schedule.emplace(InputSchedule::load(args.inputs.empty() ? *prototype.inputs : std::filesystem::path(args.inputs)));
    experiment = read_tip_series(args.experiment);

    const std::vector<FitParameter> parameters = parse_fit_parameters(args.fit, prototype, "--fit");
    if (!args.start.empty() && args.start.size() != parameters.size()) {
      throw InputError(
          "command line", "--start",
          fmt::format("{} values, one per fitted parameter, got {}", parameters.size(), args.start.size()));
    }
    if (!args.bounds.empty() && args.bounds.size() != parameters.size()) {
      throw InputError(
          "command line", "--bounds",
          fmt::format("{} LO:HI pairs, one per fitted parameter, got {}", parameters.size(), args.bounds.size()));
    }
    for (std::size_t i = 0; i < parameters.size(); ++i) {
      FitSetup s;
      s.parameter = parameters[i];
      s.start = args.start.empty() ? parameter_value(prototype, parameters[i]) : args.start[i];
      const Eigen::Vector2d bounds = default_bounds(parameters[i]);
      s.lower = bounds.x();
      s.upper = bounds.y();
      if (!args.bounds.empty()) {
        const std::string& item = args.bounds[i];
        const std::size_t colon = item.find(':');
        if (colon == std::string::npos) {
          throw InputError("command line", "--bounds", "LO:HI for each fitted parameter, got '" + item + "'");
        }
        s.lower = parse_bound(item.substr(0, colon), item);
        s.upper = parse_bound(item.substr(colon + 1), item);
      }
      options.parameters.push_back(s);
    }
    args.comparison.apply(options.compare);
    options.position_weight = args.position_weight;
    options.angle_weight = args.angle_weight;
    options.jobs = args.jobs;
    options.max_iterations = args.max_iterations;
    options.stages = args.stages;
    options.difference_step = args.difference_step;
  });
  const SceneSource& scene = *source;
  const InputSchedule& inputs = *schedule;

  const bool terminal = isatty(STDERR_FILENO) != 0;
  if (!args.quiet && session.rank() == 0) {
    options.progress = [terminal](const IdentifyProgress& p) {
      std::fprintf(stderr, "%sstage %d, %3d %s  objective %.6g  %.2f mm  %.2f deg  [%s]  %ld sims  %.1f s%s",
                   terminal ? "\r\033[K" : "", p.stage, p.iteration, p.step_accepted ? "  " : "x ", p.objective,
                   1e3 * p.mean_position_error, kDegree * p.mean_angle_error, values_text(p.values).c_str(),
                   p.simulations, p.wall_time, terminal ? "" : "\n");
      std::fflush(stderr);
    };
  }

  const IdentifyResult result = identify(session, scene, inputs, experiment, options);
  if (session.rank() != 0) return 0;
  if (!args.quiet && terminal) std::fprintf(stderr, "\n");

  const nlohmann::json report = to_json(result);
  if (!args.out.empty()) {
    std::ofstream file(args.out);
    if (!file) throw InputError(args.out, "--out", "a writable report file");
    file << report.dump(2) << "\n";
  }
  if (!args.quiet) {
    for (const FittedParameter& p : result.parameters) {
      std::cout << fmt::format("{:<32} {:.6g}  (start {:.6g}, bounds {:.6g}:{:.6g}){}\n", p.name, p.value, p.start,
                               p.lower, p.upper, p.at_bound ? "  AT BOUND" : "");
    }
    std::cout << fmt::format("errors: start {:.2f} mm, {:.2f} deg; fit {:.2f} mm, {:.2f} deg ({} bins)\n",
                             1e3 * result.start.mean_position_error, kDegree * result.start.mean_angle_error,
                             1e3 * result.fit.mean_position_error, kDegree * result.fit.mean_angle_error,
                             result.fit.bins)
              << fmt::format("{} iterations, {} simulations ({} failed) on {} jobs, {:.2f} s; {}\n", result.iterations,
                             result.simulations, result.failed_simulations, result.jobs, result.wall_time,
                             result.termination);
    if (!args.out.empty()) std::cout << "report: " << args.out << "\n";
  }
  return 0;
}

int run_identify(const IdentifyArgs& args) {
  // MPI starts here (when an MPI launcher started the process) and ends when the command returns.
  const cluster::Session session;
  try {
    return run_identify(args, session);
  } catch (const cluster::PeerFailed& e) {
    return e.status;  // the rank that found the bad input said why
  }
}

Command add_identify_command(CLI::App& parent) {
  auto* cmd = parent.add_subcommand(
      "identify", "Fit simulation parameters (Young's moduli, remanence, damping) to a tracked experiment");
  auto args = std::make_shared<IdentifyArgs>();
  cmd->add_option("scene", args->scene, "Scene file (YAML)")->required();
  cmd->add_option("--inputs", args->inputs, "Recorded inputs CSV (default: the scene's)");
  cmd->add_option("--experiment", args->experiment, "Tracked tip (t,x,y,ang), a topic dump or a tip.csv")->required();
  cmd->add_option("--fit", args->fit,
                  "Parameters, comma-separated scene key paths: instrument.segments[i].young_modulus, "
                  "instrument.magnets[i].remanence, instrument.magnets[*].remanence, contact.friction, "
                  "instrument.damping.rayleigh_stiffness, instrument.damping.rayleigh_mass ('instrument.' optional)")
      ->required();
  cmd->add_option("--start", args->start, "Start values, one per parameter (default: the scene's)")
      ->delimiter(',')
      ->check(finite());
  cmd->add_option("--bounds", args->bounds, "LO:HI per parameter (default: the admissible range)")->delimiter(',');
  args->comparison.add_to(cmd);
  cmd->add_option("--position-weight", args->position_weight, "weight of the squared position error, per mm^2")
      ->capture_default_str()
      ->check(finite_range(0.0, 1e12));
  cmd->add_option("--angle-weight", args->angle_weight, "weight of the squared angle error, per deg^2")
      ->capture_default_str()
      ->check(finite_range(0.0, 1e12));
  cmd->add_option("--jobs,-j", args->jobs, "parallel simulations per MPI rank (0: all hardware threads)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--max-iterations", args->max_iterations, "solver iterations")
      ->capture_default_str()
      ->check(CLI::Range(0, 100000));
  cmd->add_option("--stages", args->stages, "fit on 1..N growing windows, each from the last fit")
      ->capture_default_str()
      ->check(CLI::Range(1, 100));
  cmd->add_option("--difference-step", args->difference_step, "finite-difference step (relative)")
      ->capture_default_str()
      ->check(positive(0.5));
  cmd->add_option("--out", args->out, "write the report as JSON");
  cmd->add_flag("--quiet,-q", args->quiet, "no progress and no summary");
  return {cmd, [args]() { return run_identify(*args); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(75, add_identify_command);

}  // namespace mcrsim::app
