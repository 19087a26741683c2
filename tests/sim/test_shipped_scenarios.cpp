// The shipped scenarios (scenes/): each replays its recorded inputs and must achieve its task, with the
// instrument inside the anatomy at every step. A regression in the rod, the field or the contact physics shows
// up here as a missed target or an escape through a wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {
namespace {

struct Outcome {
  bool finished = false;
  bool reached = false;
  double first_reached = -1.0;
  double worst_gap = 1e9;  // smallest (axis-to-wall distance - outer radius) / outer radius of an inserted node
  double max_contact_force = 0.0;
};

Outcome replay(const std::string& file) {
  const Scene scene = load_scene(std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / file);
  const RunPlan plan = plan_run(scene, std::nullopt, std::nullopt);
  const anatomy::Anatomy anatomy = anatomy::generate(scene.anatomy);
  const CollisionMesh mesh(anatomy.mesh);
  Simulation sim(scene, plan.inputs);
  Outcome out;
  const long steps = std::lround(plan.duration / scene.time_step);
  try {
    for (long k = 0; k < steps; ++k) {
      sim.step();
      const double outside = sim.rod().total_length() - sim.inserted_length();
      for (int i = 0; i < sim.rod().nodes(); ++i) {
        const auto u = static_cast<std::size_t>(i);
        if (sim.rod().arc_length[u] <= outside + 1e-9) continue;
        const double radius = sim.rod().elements[std::min<std::size_t>(u, sim.rod().elements.size() - 1)].outer_radius;
        out.worst_gap = std::min(out.worst_gap, (mesh.closest_point(sim.state().position[u]).signed_distance - radius) / radius);
      }
    }
    out.finished = true;
  } catch (const SimulationError& e) {
    ADD_FAILURE() << file << " stopped at t = " << sim.time() << " s: " << e.what();
  }
  out.reached = sim.tip_in_target();
  out.first_reached = sim.first_reached();
  out.max_contact_force = sim.totals().max_contact_force;
  return out;
}

class ShippedScenario : public testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, AchievesItsTaskInsideTheAnatomy) {
  const Outcome o = replay(GetParam());
  std::printf("%s: target first reached at %.2f s, worst surface gap %.3f radii, max contact force %.4f N\n",
              GetParam().c_str(), o.first_reached, o.worst_gap, o.max_contact_force);
  EXPECT_TRUE(o.finished);
  EXPECT_TRUE(o.reached) << GetParam() << ": the tip is not in the target at the end";
  EXPECT_GT(o.first_reached, 0.0);
  // Nodes sit at the wall in contact (gap 0); a node through the wall by more than half its radius is an escape.
  EXPECT_GT(o.worst_gap, -0.5) << GetParam();
  // Catheter contact forces are millinewtons to a few tenths of a newton; more is a blow-up. The stiff ICA
  // guidewire (20 GPa, mu 0.3) pushed through the siphon shows single-step spikes of several newtons
  // (docs/validation.md), so its bound is looser.
  const bool guidewire = GetParam().rfind("ica_", 0) == 0;
  EXPECT_LT(o.max_contact_force, guidewire ? 20.0 : 1.0) << GetParam();
}

std::string scene_name(const testing::TestParamInfo<std::string>& p) { return p.param.substr(0, p.param.find('.')); }

INSTANTIATE_TEST_SUITE_P(Planar, ShippedScenario,
                         testing::Values("planar_calibration.yaml", "planar_vasculature.yaml", "planar_freeform.yaml"),
                         scene_name);
INSTANTIATE_TEST_SUITE_P(AorticArch, ShippedScenario,
                         testing::Values("aortic_arch_short.yaml", "aortic_arch_medium.yaml", "aortic_arch_long.yaml"),
                         scene_name);
INSTANTIATE_TEST_SUITE_P(Carotid, ShippedScenario, testing::Values("ica_aneurysm_medium.yaml"), scene_name);

}  // namespace
}  // namespace mcrsim
