// One whole time step (free motion, detection, friction solve, correction, swept check) in the contact-rich
// part of the shipped scenarios: each scene is replayed to a moment with the instrument against the walls,
// then steps are timed from there. Counters: contacts per step and Newton iterations per step. Two more cases
// time the whole 30 s runs of the contact tests in the shared real meshes (../shared/data/meshes, skipped when
// absent): the aortic-arch catheter pushed into the real aorta, and the validation instrument steered in the
// planar phantom.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>

#include "../tests/sim/shared_mesh_runs.hpp"
#include "../tests/temp_folder.hpp"
#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace {

std::filesystem::path scenes() { return std::filesystem::path(__FILE__).parent_path().parent_path() / "scenes"; }

// The scene replayed to `warm_up` seconds, its probes on `walls` (the mesh unless told otherwise, also where the
// scene itself queries a distance field); the steps after it run on the inputs' held last row or beyond.
std::unique_ptr<mcrsim::Simulation> warmed(const std::string& file, double warm_up,
                                           mcrsim::ContactSpec::Walls walls = mcrsim::ContactSpec::Walls::mesh) {
  mcrsim::Scene scene = mcrsim::load_scene(scenes() / file);
  scene.contact.walls = walls;
  const mcrsim::RunPlan plan = mcrsim::plan_run(scene, std::nullopt, std::nullopt);
  auto sim = std::make_unique<mcrsim::Simulation>(scene, plan.inputs);
  const long steps = std::lround(warm_up / scene.time_step);
  for (long k = 0; k < steps; ++k) sim->step();
  return sim;
}

std::filesystem::path shared_meshes() {
  if (const char* env = std::getenv("MCRSIM_SHARED_DIR")) return std::filesystem::path(env) / "data" / "meshes";
  return std::filesystem::path(__FILE__).parent_path().parent_path().parent_path() / "shared" / "data" / "meshes";
}

// A scene given as YAML text, its inputs as CSV rows (t, bx, by, bz, insertion_speed), replayed to `warm_up`.
std::unique_ptr<mcrsim::Simulation> warmed_text(const std::string& name, const std::string& yaml,
                                                const std::string& rows, double warm_up) {
  const std::filesystem::path inputs = mcrsim::test::temp_file(name + ".csv");
  std::ofstream(inputs) << "t,bx,by,bz,insertion_speed\n" << rows;
  const mcrsim::Scene scene = mcrsim::parse_scene(mcrsim::YamlReader::from_string(yaml, name + ".yaml"), ".");
  auto sim = std::make_unique<mcrsim::Simulation>(scene, mcrsim::InputSchedule::load(inputs));
  const long steps = std::lround(warm_up / scene.time_step);
  for (long k = 0; k < steps; ++k) sim->step();
  return sim;
}

void time_steps(benchmark::State& state, mcrsim::Simulation* sim) {
  const long contacts0 = sim->totals().contacts, newton0 = sim->totals().newton_iterations,
             steps0 = sim->totals().steps;
  const long sub0 = sim->totals().substeps;
  for (auto _ : state) sim->step();
  const double steps = static_cast<double>(sim->totals().steps - steps0);
  state.counters["contacts_per_step"] = static_cast<double>(sim->totals().contacts - contacts0) / steps;
  state.counters["newton_per_step"] = static_cast<double>(sim->totals().newton_iterations - newton0) / steps;
  state.counters["substeps_per_step"] = static_cast<double>(sim->totals().substeps - sub0) / steps;
  state.counters["steps_per_s"] = benchmark::Counter(steps, benchmark::Counter::kIsRate);
}

void step_scenario(benchmark::State& state, const std::string& file, double warm_up,
                   mcrsim::ContactSpec::Walls walls = mcrsim::ContactSpec::Walls::mesh) {
  time_steps(state, warmed(file, warm_up, walls).get());
}

// Planar vasculature: the tip in the lower branches, against the channel walls (from t = 8 s).
void BM_StepPlanarVasculature(benchmark::State& state) { step_scenario(state, "planar_vasculature.yaml", 8.0); }
BENCHMARK(BM_StepPlanarVasculature)->Unit(benchmark::kMicrosecond)->Iterations(200);

// Aortic arch, medium tip: over the arch and into the BCA (from t = 14 s), probes on the mesh.
void BM_StepAorticArch(benchmark::State& state) { step_scenario(state, "aortic_arch_medium.yaml", 14.0); }
BENCHMARK(BM_StepAorticArch)->Unit(benchmark::kMicrosecond)->Iterations(200);

// ICA, medium tip: in the siphon (from t = 12 s), probes on the mesh.
void BM_StepCarotidSiphon(benchmark::State& state) { step_scenario(state, "ica_aneurysm_medium.yaml", 12.0); }
BENCHMARK(BM_StepCarotidSiphon)->Unit(benchmark::kMicrosecond)->Iterations(400);

// The same two moments with the probes querying the lumen's sampled signed distance (contact.walls:
// distance_field) instead of the mesh's triangles.
void BM_StepAorticArchField(benchmark::State& state) {
  step_scenario(state, "aortic_arch_medium.yaml", 14.0, mcrsim::ContactSpec::Walls::distance_field);
}
BENCHMARK(BM_StepAorticArchField)->Unit(benchmark::kMicrosecond)->Iterations(200);

void BM_StepCarotidSiphonField(benchmark::State& state) {
  step_scenario(state, "ica_aneurysm_medium.yaml", 12.0, mcrsim::ContactSpec::Walls::distance_field);
}
BENCHMARK(BM_StepCarotidSiphonField)->Unit(benchmark::kMicrosecond)->Iterations(400);

// The shared real aorta (J2-Naviworks.stl), the medium aortic-arch catheter pushed in at 1 cm/s from the
// reference entry with no field, as in the shared-aorta contact test: the whole 30 s (0.3 m) run, the catheter
// buckling over the arch against several walls in its second half.
void BM_StepSharedAorta(benchmark::State& state) {
  const auto mesh = shared_meshes() / "J2-Naviworks.stl";
  if (!std::filesystem::exists(mesh))
    return state.SkipWithError(("needs " + mesh.string() + " (../shared is absent)").c_str());
  const auto sim = warmed_text("shared_aorta", mcrsim::test::shared_aorta_scene(mesh.string(), "aa_medium"),
                               mcrsim::test::shared_aorta_inputs(), 0.0);
  time_steps(state, sim.get());
}
BENCHMARK(BM_StepSharedAorta)->Unit(benchmark::kMicrosecond)->Iterations(1500);

// The same run with the probes on the mesh file's sampled signed distance (contact.walls: distance_field).
void BM_StepSharedAortaField(benchmark::State& state) {
  const auto mesh = shared_meshes() / "J2-Naviworks.stl";
  if (!std::filesystem::exists(mesh))
    return state.SkipWithError(("needs " + mesh.string() + " (../shared is absent)").c_str());
  const auto sim =
      warmed_text("shared_aorta_field",
                  mcrsim::test::shared_aorta_scene(mesh.string(), "aa_medium") + "contact: {walls: distance_field}\n",
                  mcrsim::test::shared_aorta_inputs(), 0.0);
  time_steps(state, sim.get());
}
BENCHMARK(BM_StepSharedAortaField)->Unit(benchmark::kMicrosecond)->Iterations(1500);

// The shared planar phantom (flat_model_circles.stl, closed by the generated plate's floor and lid), the
// validation instrument inserted at 4 mm/s and steered by 20 mT sweeping +-60 deg at 0.1 Hz, as in the shared
// planar contact test: the whole 30 s run among the posts.
void BM_StepSharedPlanarPhantom(benchmark::State& state) {
  const auto mesh = shared_meshes() / "flat_model_circles.stl";
  if (!std::filesystem::exists(mesh))
    return state.SkipWithError(("needs " + mesh.string() + " (../shared is absent)").c_str());
  const auto sim = warmed_text("shared_planar", mcrsim::test::shared_planar_scene(mesh.string()),
                               mcrsim::test::shared_planar_inputs(), 0.0);
  time_steps(state, sim.get());
}
BENCHMARK(BM_StepSharedPlanarPhantom)->Unit(benchmark::kMicrosecond)->Iterations(1500);

}  // namespace
