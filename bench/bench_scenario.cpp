// One whole time step (free motion, detection, friction solve, correction, swept check) in the contact-rich
// part of the shipped scenarios: each scene is replayed to a moment with the instrument against the walls,
// then steps are timed from there. Counters: contacts per step and Newton iterations per step.
#include <benchmark/benchmark.h>

#include <cmath>
#include <filesystem>
#include <memory>
#include <string>

#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace {

std::filesystem::path scenes() { return std::filesystem::path(__FILE__).parent_path().parent_path() / "scenes"; }

// The scene replayed to `warm_up` seconds; the steps after it run on the inputs' held last row or beyond.
std::unique_ptr<mcrsim::Simulation> warmed(const std::string& file, double warm_up) {
  const mcrsim::Scene scene = mcrsim::load_scene(scenes() / file);
  const mcrsim::RunPlan plan = mcrsim::plan_run(scene, std::nullopt, std::nullopt);
  auto sim = std::make_unique<mcrsim::Simulation>(scene, plan.inputs);
  const long steps = std::lround(warm_up / scene.time_step);
  for (long k = 0; k < steps; ++k) sim->step();
  return sim;
}

void step_scenario(benchmark::State& state, const std::string& file, double warm_up) {
  const auto sim = warmed(file, warm_up);
  const long contacts0 = sim->totals().contacts, newton0 = sim->totals().newton_iterations, steps0 = sim->totals().steps;
  const long sub0 = sim->totals().substeps;
  for (auto _ : state) sim->step();
  const double steps = static_cast<double>(sim->totals().steps - steps0);
  state.counters["contacts_per_step"] = static_cast<double>(sim->totals().contacts - contacts0) / steps;
  state.counters["newton_per_step"] = static_cast<double>(sim->totals().newton_iterations - newton0) / steps;
  state.counters["substeps_per_step"] = static_cast<double>(sim->totals().substeps - sub0) / steps;
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
}

// Planar vasculature: the tip in the lower branches, against the channel walls (from t = 8 s).
void BM_StepPlanarVasculature(benchmark::State& state) { step_scenario(state, "planar_vasculature.yaml", 8.0); }
BENCHMARK(BM_StepPlanarVasculature)->Unit(benchmark::kMicrosecond)->Iterations(200);

// Aortic arch, medium tip: over the arch and into the BCA (from t = 14 s).
void BM_StepAorticArch(benchmark::State& state) { step_scenario(state, "aortic_arch_medium.yaml", 14.0); }
BENCHMARK(BM_StepAorticArch)->Unit(benchmark::kMicrosecond)->Iterations(200);

// ICA, medium tip: in the siphon (from t = 12 s).
void BM_StepCarotidSiphon(benchmark::State& state) { step_scenario(state, "ica_aneurysm_medium.yaml", 12.0); }
BENCHMARK(BM_StepCarotidSiphon)->Unit(benchmark::kMicrosecond)->Iterations(400);

}  // namespace
