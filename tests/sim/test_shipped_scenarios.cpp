// The shipped scenarios (scenes/): each replays its recorded inputs and must achieve its task, with the
// instrument inside the anatomy at every step. A regression in the rod, the field or the contact physics shows
// up here as a missed target or an escape through a wall.
#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <optional>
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

// `walls`: what the probes query, when not the scene's own choice.
Outcome replay(const std::string& file, std::optional<ContactSpec::Walls> walls = std::nullopt) {
  Scene scene = load_scene(std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / file);
  if (walls) scene.contact.walls = *walls;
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
        out.worst_gap =
            std::min(out.worst_gap, (mesh.closest_point(sim.state().position[u]).signed_distance - radius) / radius);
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

// Bounds about twice what the recorded navigations measure (docs/validation.md): the latest time the target may
// first be reached, the deepest a node's surface may sit behind a wall (radii, measured against the mesh; contact
// itself is gap 0), and the largest single contact force. The stiff ICA guidewire (20 GPa, mu 0.3) pushed through
// the siphon carries newtons, the catheters millinewtons. The vessels' probes query the lumen's sampled signed
// distance (contact.walls: distance_field): their nodes sit behind the mesh by what separates the two surfaces
// (the mesh's chords inside curved walls, the field's interpolation), 0.04 to 0.15 radii of these instruments.
struct Expected {
  double latest_reach;  // s
  double deepest_gap;   // radii
  double max_force;     // N
};

Expected expected(const std::string& scene) {
  if (scene == "planar_calibration.yaml") return {6.5, -0.05, 1e-3};     // measured 6.00 s, in free space, no contact
  if (scene == "planar_vasculature.yaml") return {12.5, -0.05, 3.5e-3};  // 11.48 s, +0.024, 1.7 mN
  if (scene == "planar_freeform.yaml") return {16.5, -0.05, 0.01};       // 15.14 s, -0.000, 4.9 mN
  if (scene == "aortic_arch_short.yaml") return {18.0, -0.08, 0.025};    // 16.54 s, -0.037, 11.5 mN
  if (scene == "aortic_arch_medium.yaml") return {17.5, -0.08, 0.02};    // 16.14 s, -0.037, 9.6 mN
  if (scene == "aortic_arch_long.yaml") return {17.5, -0.12, 0.012};     // 15.92 s, -0.063, 5.4 mN
  // The coil-driven scenes: the gradient force presses the magnets onto the plate's floor (planar) and towards the
  // coils behind the patient (arch).
  if (scene == "planar_calibration_coils.yaml") return {4.0, -0.05, 4e-3};    // 2.02 s, -0.005, 2.0 mN
  if (scene == "aortic_arch_medium_coils.yaml") return {16.5, -0.08, 0.027};  // 8.18 s, -0.042, 14.1 mN
  if (scene == "ica_aneurysm_medium.yaml") return {19.0, -0.3, 18.0};         // 17.59 s, -0.149, 9.0 N
  ADD_FAILURE() << "no expectations for " << scene;
  return {0.0, 0.0, 0.0};
}

// The run of `scene` (its walls labelled `walls` in the report) held to `e`.
void expect_within(const std::string& scene, const char* walls, const Outcome& o, const Expected& e) {
  std::printf("%s (%s): target first reached at %.2f s, worst surface gap %.3f radii, max contact force %.4f N\n",
              scene.c_str(), walls, o.first_reached, o.worst_gap, o.max_contact_force);
  EXPECT_TRUE(o.finished);
  EXPECT_TRUE(o.reached) << scene << ": the tip is not in the target at the end";
  EXPECT_GT(o.first_reached, 0.0);
  EXPECT_LT(o.first_reached, e.latest_reach) << scene;
  EXPECT_GT(o.worst_gap, e.deepest_gap) << scene;
  EXPECT_LT(o.max_contact_force, e.max_force) << scene;
}

class ShippedScenario : public testing::TestWithParam<std::string> {};

TEST_P(ShippedScenario, AchievesItsTaskInsideTheAnatomy) {
  expect_within(GetParam(), "the scene's walls", replay(GetParam()), expected(GetParam()));
}

std::string scene_name(const testing::TestParamInfo<std::string>& p) { return p.param.substr(0, p.param.find('.')); }

INSTANTIATE_TEST_SUITE_P(Planar, ShippedScenario,
                         testing::Values("planar_calibration.yaml", "planar_vasculature.yaml", "planar_freeform.yaml"),
                         scene_name);
INSTANTIATE_TEST_SUITE_P(AorticArch, ShippedScenario,
                         testing::Values("aortic_arch_short.yaml", "aortic_arch_medium.yaml", "aortic_arch_long.yaml"),
                         scene_name);
INSTANTIATE_TEST_SUITE_P(Coils, ShippedScenario,
                         testing::Values("planar_calibration_coils.yaml", "aortic_arch_medium_coils.yaml"), scene_name);
INSTANTIATE_TEST_SUITE_P(Carotid, ShippedScenario, testing::Values("ica_aneurysm_medium.yaml"), scene_name);

// The vessel navigations with the probes querying the mesh's triangles instead (contact.walls: mesh): the same
// tasks achieved. Bounds about twice the measured (in the comments).
Expected mesh_expected(const std::string& scene) {
  if (scene == "aortic_arch_short.yaml") return {18.0, -0.12, 0.025};  // 16.54 s, -0.063 (the tip's jitter), 12.3 mN
  if (scene == "aortic_arch_medium.yaml") return {17.5, -0.05, 0.02};  // 16.16 s, -0.001, 10.3 mN
  if (scene == "aortic_arch_long.yaml") return {17.5, -0.05, 0.017};   // 15.92 s, -0.000, 8.2 mN
  if (scene == "ica_aneurysm_medium.yaml") return {19.0, -0.1, 35.0};  // 17.76 s, -0.039, 17.3 N
  ADD_FAILURE() << "no expectations for " << scene;
  return {0.0, 0.0, 0.0};
}

class MeshWallsScenario : public testing::TestWithParam<std::string> {};

TEST_P(MeshWallsScenario, AchievesItsTaskInsideTheAnatomy) {
  expect_within(GetParam(), "mesh walls", replay(GetParam(), ContactSpec::Walls::mesh), mesh_expected(GetParam()));
}

INSTANTIATE_TEST_SUITE_P(Vessels, MeshWallsScenario,
                         testing::Values("aortic_arch_short.yaml", "aortic_arch_medium.yaml", "aortic_arch_long.yaml",
                                         "ica_aneurysm_medium.yaml"),
                         scene_name);

}  // namespace
}  // namespace mcrsim
