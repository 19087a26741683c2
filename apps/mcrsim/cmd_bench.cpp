// mcrsim bench [SCENE] [--steps N] [--repeats R]: steps per second of the implicit solver (wall clock, and the
// thread's CPU time, which a machine shared with other jobs disturbs less).
// Without a scene: the paper's validation instrument (Table I: 0.5 m proximal at 1.15 nodes/cm, 110 mm distal
// with 7 nodes, three magnets) in free space under a 20 mT field rotating at 0.5 Hz, dt = 20 ms.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>
#include <numbers>
#include <ctime>

#include <nlohmann/json.hpp>

#include "commands.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim::app {
namespace {

// CPU time of this thread, s: on a shared machine it counts only the time the solver ran.
double thread_cpu_seconds() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

constexpr const char* kValidationInstrument = R"(
name: bench-validation-free
time_step: 0.02
emns: {type: uniform}
instrument:
  segments:
    - {length: 0.5,  outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, elements: 58}
    - {length: 0.11, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, elements: 7}
  magnets:
    - {at: 0.0,   length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
    - {at: 0.035, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
    - {at: 0.07,  length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
)";

struct BenchOptions {
  std::string scene;
  long steps = 2000;
  int repeats = 5;
  bool json = false;
};

int bench(const BenchOptions& o) {
  const Scene scene = o.scene.empty() ? parse_scene(YamlReader::from_string(kValidationInstrument, "<builtin>"), ".")
                                      : load_scene(o.scene);
  InputSchedule inputs = InputSchedule::constant(scene.initial_field);
  if (!o.scene.empty() && scene.inputs) {
    inputs = InputSchedule::load(*scene.inputs);
  } else if (o.scene.empty()) {
    // Input rows every 50 ms, to past the end of the run: the field turns for as long as the bench runs.
    constexpr double interval = 0.05;
    std::vector<double> t;
    std::vector<Eigen::Vector3d> b;
    const auto last_row = static_cast<long>(std::ceil(static_cast<double>(o.steps) * scene.time_step / interval)) + 1;
    for (long k = 0; k <= last_row; ++k) {
      const double time = interval * static_cast<double>(k);
      const double angle = 2.0 * std::numbers::pi * 0.5 * time;
      t.push_back(time);
      b.emplace_back(0.02 * std::cos(angle), 0.02 * std::sin(angle), 0.0);
    }
    inputs = InputSchedule::from_fields(t, b);
  }
  std::vector<double> rates, cpu_rates;
  long nodes = 0;
  double iterations = 0.0;
  for (int r = 0; r < o.repeats; ++r) {
    Simulation sim(scene, inputs);
    nodes = sim.rod().nodes();
    const auto start = std::chrono::steady_clock::now();
    const double cpu_start = thread_cpu_seconds();
    for (long k = 0; k < o.steps; ++k) sim.step();
    const double cpu = thread_cpu_seconds() - cpu_start;
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    rates.push_back(static_cast<double>(o.steps) / wall);
    cpu_rates.push_back(static_cast<double>(o.steps) / cpu);
    iterations = static_cast<double>(sim.totals().newton_iterations) / static_cast<double>(o.steps);
  }
  std::sort(rates.begin(), rates.end());
  std::sort(cpu_rates.begin(), cpu_rates.end());
  const double median = rates[rates.size() / 2];
  const double cpu_median = cpu_rates[cpu_rates.size() / 2];
  const double us_per_step = 1e6 / median;
  if (o.json) {
    nlohmann::ordered_json j{{"scene", scene.name},
                             {"nodes", nodes},
                             {"steps", o.steps},
                             {"repeats", o.repeats},
                             {"median_steps_per_second", median},
                             {"min_steps_per_second", rates.front()},
                             {"max_steps_per_second", rates.back()},
                             {"median_cpu_steps_per_second", cpu_median},
                             {"us_per_step", us_per_step},
                             {"us_per_node_step", us_per_step / static_cast<double>(nodes)},
                             {"newton_iterations_per_step", iterations},
                             {"real_time_factor", median * scene.time_step}};
    std::printf("%s\n", j.dump(2).c_str());
  } else {
    std::printf(
        "%s: %ld nodes, %ld steps x %d runs: median %.0f steps/s (min %.0f, max %.0f), %.1f us/step, "
        "%.2f us/(node step), %.2f Newton iterations/step, %.0fx real time; CPU time: median %.0f steps/s\n",
        scene.name.c_str(), nodes, o.steps, o.repeats, median, rates.front(), rates.back(), us_per_step,
        us_per_step / static_cast<double>(nodes), iterations, median * scene.time_step, cpu_median);
  }
  return 0;
}

Command add_bench_command(CLI::App& parent) {
  auto options = std::make_shared<BenchOptions>();
  CLI::App* cmd = parent.add_subcommand("bench", "Measure simulation steps per second (median of several runs)");
  cmd->add_option("scene", options->scene, "Scene file (default: the paper's validation instrument, rotating 20 mT)");
  cmd->add_option("--steps", options->steps, "Steps per run")->capture_default_str()->check(CLI::Range(1L, 1000000L));
  cmd->add_option("--repeats", options->repeats, "Runs; the median is reported")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
  cmd->add_flag("--json", options->json, "Print JSON");
  return {cmd, [options] { return bench(*options); }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(90, add_bench_command);

}  // namespace mcrsim::app
