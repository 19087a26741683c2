// mcrsim soak [--episodes N] [--seed S] [--duration S] [--budget S] [--jobs J] [--random-vessels K]
//             [--scenes DIR] [--only TEXT] [--out DIR] [--inject KIND] [--quiet]
#include <unistd.h>

#include <cstdio>
#include <iostream>
#include <memory>

#include "cli_checks.hpp"
#include "commands.hpp"
#include "mcrsim/soak/soak.hpp"

namespace mcrsim::app {
namespace {

struct SoakOptions {
  soak::SoakSettings settings;
  std::string inject = "none";
  bool quiet = false;
};

int run(SoakOptions o) {
  o.settings.episode.injection = o.inject == "flipped-walls"   ? soak::Injection::flipped_walls
                                 : o.inject == "zero-friction" ? soak::Injection::zero_friction
                                                               : soak::Injection::none;
  const bool tty = isatty(STDERR_FILENO) != 0;
  double last = -1.0;
  const soak::SoakReport report = soak::run_soak(o.settings, [&](long done, long failed, long total, double wall) {
    if (o.quiet || (wall - last < (tty ? 0.5 : 10.0) && done < total)) return;
    last = wall;
    std::fprintf(stderr, "%ssoak: %ld / %ld episodes, %ld failed, %.0f s%s", tty ? "\r" : "", done, total, failed, wall,
                 tty && done < total ? " " : "\n");
    std::fflush(stderr);
  });
  if (!o.quiet) std::cout << report.summary() << "report: " << (o.settings.out / "report.json").string() << "\n";
  return report.failed() == 0 ? 0 : 3;
}

Command add_soak_command(CLI::App& parent) {
  auto o = std::make_shared<SoakOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "soak",
      "Randomised episodes over every shipped scene and random vessels, every step checked (finite state, no wall "
      "escape, Coulomb's law, no hang); a reproducer folder per failed episode; exit status 3 when any failed");
  soak::SoakSettings& s = o->settings;
  cmd->add_option("--episodes,-n", s.episodes, "Episodes")->capture_default_str()->check(CLI::Range(0L, 10000000L));
  cmd->add_option("--seed", s.seed, "Seed of the run (each episode's seed is drawn from it)")->capture_default_str();
  cmd->add_option("--duration", s.episode.duration, "Simulated time per episode, s")
      ->capture_default_str()
      ->check(positive(3600.0));
  cmd->add_option("--budget", s.episode.budget,
                  "CPU time per episode (of the thread running it) before it counts as a hang, s")
      ->capture_default_str()
      ->check(positive(86400.0));
  cmd->add_option("--jobs,-j", s.jobs, "Episodes run at once (0: every hardware thread)")
      ->capture_default_str()
      ->check(CLI::Range(0, 1024));
  cmd->add_option("--random-vessels", s.random_vessels, "Random vessels generated beside the shipped scenes")
      ->capture_default_str()
      ->check(CLI::Range(0, 1000));
  cmd->add_option("--scenes", s.scenes, "Folder of shipped scenes (every *.yaml)")->capture_default_str();
  cmd->add_option("--only", s.only, "Only the scenes whose name contains this");
  cmd->add_option("--out", s.out, "Output folder: report.json, summary.txt, reproducers/")->capture_default_str();
  cmd->add_option("--max-field", s.episode.ranges.max_field, "Largest field magnitude, T")
      ->capture_default_str()
      ->check(finite_range(0.0, 1.0));
  cmd->add_option("--min-speed", s.episode.ranges.min_speed, "Fastest retraction, m/s (negative)")
      ->capture_default_str()
      ->check(finite_range(-0.5, 0.0));
  cmd->add_option("--max-speed", s.episode.ranges.max_speed, "Fastest insertion, m/s")
      ->capture_default_str()
      ->check(finite_range(0.0, 0.5));
  cmd->add_option("--inject", o->inject,
                  "Plant a fault to show the checks fire: flipped-walls (walls read with reversed normals), "
                  "zero-friction (Coulomb's law checked with mu = 0)")
      ->capture_default_str()
      ->check(CLI::IsMember({"none", "flipped-walls", "zero-friction"}));
  cmd->add_flag("--quiet,-q", o->quiet, "No progress and no summary");
  return {cmd, [o] { return run(*o); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(25, add_soak_command);

}  // namespace mcrsim::app
