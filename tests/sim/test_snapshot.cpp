// Simulation::save_state / load_state and the snapshot's bytes: a run continued from a loaded state is
// bit-identical to one that never stopped.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/simulation.hpp"
#include "mcrsim/sim/snapshot.hpp"

namespace mcrsim {
namespace {

const std::filesystem::path kScene = std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / "aortic_arch_medium.yaml";

// Pushed up the aorta under a field turning in the x-z plane: the instrument meets the walls.
InputSample push(int k) {
  InputSample c;
  c.field = Eigen::Vector3d(0.02 * std::sin(0.05 * k), 0.0, 0.02 * std::cos(0.05 * k));
  c.insertion_speed = 0.03;
  return c;
}

void expect_same(const Simulation& a, const Simulation& b) {
  EXPECT_EQ(a.time(), b.time());
  EXPECT_EQ(a.inserted_length(), b.inserted_length());
  EXPECT_EQ(a.advancer_force(), b.advancer_force());
  for (std::size_t i = 0; i < a.state().position.size(); ++i) {
    EXPECT_EQ(a.state().position[i], b.state().position[i]) << "node " << i;
    EXPECT_EQ(a.state().orientation[i].coeffs(), b.state().orientation[i].coeffs()) << "node " << i;
    EXPECT_EQ(a.state().velocity[i], b.state().velocity[i]) << "node " << i;
    EXPECT_EQ(a.state().angular_velocity[i], b.state().angular_velocity[i]) << "node " << i;
  }
  ASSERT_EQ(a.contacts().size(), b.contacts().size());
  for (std::size_t i = 0; i < a.contacts().size(); ++i) EXPECT_EQ(a.contacts()[i].force, b.contacts()[i].force);
  EXPECT_EQ(a.totals().newton_iterations, b.totals().newton_iterations);
  EXPECT_EQ(a.totals().contacts, b.totals().contacts);
  EXPECT_EQ(a.totals().tip_path_length, b.totals().tip_path_length);
}

TEST(Snapshot, ContinuingFromALoadedStateIsBitIdenticalThroughContacts) {
  const anatomy::Anatomy arch = anatomy::generate("aortic_arch");
  const Scene scene = load_scene(kScene);
  Simulation reference(scene, InputSchedule::constant(scene.initial_field), &arch);
  std::string saved;
  for (int k = 0; k < 150; ++k) {
    if (k == 60) saved = to_bytes(reference.save_state());
    reference.step(push(k));
  }
  EXPECT_GT(reference.totals().contacts, 50);

  // Another simulation of the scene (its own eMNS), moved elsewhere first: the load replaces all of it.
  const Scene other_scene = load_scene(kScene);
  Simulation resumed(other_scene, InputSchedule::constant(other_scene.initial_field), &arch);
  for (int k = 0; k < 10; ++k)
    resumed.step(InputSample{Eigen::Vector3d(0.0, 0.02, 0.0), 0.05, std::nullopt, std::nullopt, std::nullopt});
  resumed.load_state(snapshot_from_bytes(saved));
  for (int k = 60; k < 150; ++k) resumed.step(push(k));
  expect_same(resumed, reference);
}

TEST(Snapshot, BytesRoundTripAndBadBytesAreRefused) {
  const Scene scene = load_scene(kScene);
  Simulation sim(scene, InputSchedule::constant(scene.initial_field));
  for (int k = 0; k < 5; ++k) sim.step(push(k));
  const std::string bytes = to_bytes(sim.save_state());
  EXPECT_EQ(to_bytes(snapshot_from_bytes(bytes)), bytes);
  EXPECT_THROW(snapshot_from_bytes(bytes.substr(0, bytes.size() - 1)), std::invalid_argument);
  EXPECT_THROW(snapshot_from_bytes(bytes + "x"), std::invalid_argument);
  EXPECT_THROW(snapshot_from_bytes("mcrsim-state-0\n"), std::invalid_argument);
  SimulationSnapshot fewer = snapshot_from_bytes(bytes);
  fewer.state.position.pop_back();
  EXPECT_THROW(sim.load_state(fewer), std::invalid_argument);
}

}  // namespace
}  // namespace mcrsim
