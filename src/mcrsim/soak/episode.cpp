#include "mcrsim/soak/episode.hpp"

#include <chrono>
#include <ctime>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/diagnosis.hpp"
#include "mcrsim/sim/inputs.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim::soak {
namespace {

namespace fs = std::filesystem;

void write_text(const fs::path& path, const std::string& text) {
  std::ofstream out(path);
  out << text;
  if (!out) throw InputError(path.string(), "", "a writable file");
}

// Each kind is recorded once, at its first occurrence, with a count of the steps or records that showed it.
class Findings {
 public:
  void add(const std::string& kind, double t, long step, const std::string& message, long count = 1) {
    const auto it = index_.find(kind);
    if (it != index_.end()) {
      list_[it->second].count += count;
      return;
    }
    index_[kind] = list_.size();
    list_.push_back({kind, t, step, message, count});
  }
  std::vector<Finding> take() { return std::move(list_); }

 private:
  std::vector<Finding> list_;
  std::map<std::string, std::size_t> index_;
};

// The per-step invariants on the simulation's current state.
void check_state(const Simulation& sim, const SceneSlot& slot, const EpisodeSettings& settings, long step,
                 Findings& findings) {
  const double t = sim.time();
  if (const auto bad = non_finite(sim.state(), sim.contacts())) findings.add("non_finite", t, step, *bad);
  if (slot.walls) {
    const int first = first_inside_node(sim.rod(), sim.inserted_length());
    if (const auto escaped = wall_escape(*slot.walls, sim.rod(), sim.state(), first, settings.tolerances)) {
      findings.add("wall_escape", t, step, *escaped);
    }
  }
  const double friction = settings.injection == Injection::zero_friction ? 0.0 : sim.scene().contact.friction;
  long coulomb = 0, complementarity = 0;
  std::string first_coulomb, first_complementarity;
  for (const RodContact& c : sim.contacts()) {
    if (const auto v = coulomb_violation(c, friction, settings.tolerances)) {
      if (coulomb++ == 0) first_coulomb = *v;
    }
    if (const auto v = complementarity_violation(c, settings.tolerances)) {
      if (complementarity++ == 0) first_complementarity = *v;
    }
  }
  if (coulomb > 0) findings.add("coulomb", t, step, first_coulomb, coulomb);
  if (complementarity > 0) findings.add("complementarity", t, step, first_complementarity, complementarity);
}

}  // namespace

std::string replay_command(double duration) {
  std::ostringstream s;
  s.precision(17);
  s << "mcrsim run scene.yaml --inputs inputs.csv --duration " << duration << " --out replay";
  return s.str();
}

EpisodeResult run_episode(const SceneSlot& slot, long index, std::uint64_t seed, const EpisodeSettings& settings,
                          const fs::path& folder) {
  EpisodeResult result;
  result.index = index;
  result.seed = seed;
  result.scene = slot.name;
  result.duration = settings.duration;

  // 1. The episode's files: the slot's scene, its mesh beside it, and random inputs from the seed.
  fs::create_directories(folder);
  write_text(folder / "scene.yaml", slot.yaml);
  if (!slot.mesh_file.empty()) {
    const fs::path link = folder / slot.mesh_file.filename();
    std::error_code error;
    fs::remove(link, error);
    fs::create_hard_link(slot.mesh_file, link, error);
    if (error) fs::copy_file(slot.mesh_file, link, fs::copy_options::overwrite_existing);
  }
  Random random(seed);
  random.next();  // the slot was drawn from the same seed; the inputs come after it
  write_inputs_csv(random_inputs(random, settings.duration, settings.ranges), folder / "inputs.csv");
  write_text(folder / "replay.sh", "#!/bin/sh\n# Replays soak episode " + std::to_string(index) + " (seed " +
                                       std::to_string(seed) + ", scene " + slot.name +
                                       ").\ncd \"$(dirname \"$0\")\" && " + "${MCRSIM:-mcrsim}" +
                                       replay_command(settings.duration).substr(6) + "\n");

  // 2. The simulation, from those files as `mcrsim run` reads them.
  Findings findings;
  const auto start = std::chrono::steady_clock::now();
  const auto wall = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  // The budget is on the CPU time of this thread (the episode runs on one): a machine loaded by other work
  // slows an episode's wall clock, not its CPU time, and must not turn a slow episode into a hang.
  const auto thread_cpu = [] {
    timespec t{};
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
  };
  const double cpu_start = thread_cpu();
  const auto cpu = [&] { return thread_cpu() - cpu_start; };
  long step = 0;
  std::optional<Simulation> sim;
  try {
    const Scene scene = load_scene(folder / "scene.yaml");
    sim.emplace(scene, InputSchedule::load(folder / "inputs.csv"), slot.anatomy.get());
    const long steps = std::lround(settings.duration / scene.time_step);
    check_state(*sim, slot, settings, 0, findings);
    // 3. Step by step, every invariant after every step, within the CPU-time budget.
    for (step = 1; step <= steps; ++step) {
      sim->step();
      check_state(*sim, slot, settings, step, findings);
      result.contact_records += static_cast<long>(sim->contacts().size());
      if (cpu() > settings.budget) {
        std::ostringstream s;
        s << "still running after " << cpu() << " s of CPU time (" << wall()
          << " s of wall time) at t = " << sim->time() << " s (step " << step << " of " << steps << ")";
        findings.add("hang", sim->time(), step, s.str());
        break;
      }
    }
  } catch (const InputError& e) {
    findings.add("input_error", sim ? sim->time() : 0.0, step, e.what());
  } catch (const SimulationError& e) {
    findings.add("simulation_error", sim ? sim->time() : 0.0, step,
                 e.what() + (sim ? stop_diagnosis(*sim) : std::string()));
  } catch (const std::exception& e) {
    findings.add("exception", sim ? sim->time() : 0.0, step, e.what());
  }
  result.wall_time = wall();
  if (sim) {
    result.steps = sim->totals().steps;
    result.simulated_time = sim->time();
    result.max_contact_force = sim->totals().max_contact_force;
    result.final_tip = sim->state().position.back();
    result.workspace_warnings = sim->emns().workspace_warnings();
  }
  result.findings = findings.take();
  return result;
}

}  // namespace mcrsim::soak
