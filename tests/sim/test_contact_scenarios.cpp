// Longer contact scenarios: a blocked tip under a pushing advancer, a steered run between two plates, and runs in
// the shared real meshes (skipped, with a message, when ../shared is absent).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>
#include <tuple>

#include "contact_scenes.hpp"
#include "shared_mesh_runs.hpp"
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/field_proximity.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/scene/environment.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {
namespace {

using Eigen::Vector3d;

std::filesystem::path write_inputs(const std::string& name, const std::string& rows) {
  const auto path = test::temp_file(name + ".csv");
  std::ofstream(path) << "t,bx,by,bz,insertion_speed\n" << rows;
  return path;
}

Scene scene_from(const std::string& text) { return parse_scene(YamlReader::from_string(text, "test.yaml"), "."); }

// Smallest signed distance (axis to wall, > 0 in free space) of the nodes through the entry point, in rod radii
// beyond the rod's own radius: < 0 means the rod's surface is in the wall.
double worst_surface_gap(const Simulation& sim, const CollisionMesh& mesh, double rod_radius) {
  double worst = 1e9;
  const double outside = sim.rod().total_length() - sim.inserted_length();
  for (int i = 0; i < sim.rod().nodes(); ++i) {
    if (sim.rod().arc_length[static_cast<std::size_t>(i)] <= outside + 1e-9) continue;
    const ClosestPoint c = mesh.closest_point(sim.state().position[static_cast<std::size_t>(i)]);
    worst = std::min(worst, (c.signed_distance - rod_radius) / rod_radius);
  }
  return worst;
}

TEST(ContactScenarios, BlockedTipBucklesTheProximalPartAndStoresEnergy) {
  const auto wall = test::write_stl("blocking_wall", test::wall_facing_minus_x(0.04, 0.2));
  const Scene scene = scene_from(R"(
time_step: 0.02
contact: {friction: 0.1}
instrument:
  insertion: 0.035
  segments:
    - {length: 0.2, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 200e6, elements: 40}
environment:
  - {mesh: )" + wall.string() + ", pose: {orientation: [0, 0, 0.0871557427476582, 0.9961946980917455]}}\n");
  // The wall is turned 10 degrees about z so that the blocked tip is pushed sideways and the rod buckles.
  Simulation sim(scene, InputSchedule::load(write_inputs("blocked", "0,0,0,0,0.01\n")));
  MeshPlacement turned;
  turned.orientation = Eigen::Quaterniond(0.9961946980917455, 0, 0, 0.0871557427476582);
  const CollisionMesh mesh(load_mesh(wall, turned).mesh);
  double first_force = 0.0, first_energy = 0.0, worst = 1e9, peak_force = 0.0, free_force = 0.0;
  for (int k = 0; k < 150; ++k) {
    sim.step();
    if (k == 10) free_force = sim.advancer_force();  // before the tip reaches the wall
    peak_force = std::max(peak_force, sim.advancer_force());
    worst = std::min(worst, worst_surface_gap(sim, mesh, 0.5e-3));
    for (const Vector3d& p : sim.state().position) ASSERT_TRUE(p.allFinite());
    if (k == 30) {
      first_force = sim.advancer_force();
      first_energy = sim.energy().elastic;
    }
  }
  const double lateral = [&] {
    double m = 0.0;
    for (const Vector3d& p : sim.state().position) m = std::max(m, std::hypot(p.y(), p.z()));
    return m;
  }();
  std::printf(
      "blocked tip: advancer force free %.2e N, blocked %.4f, peak %.4f, final %.4f N, elastic energy %.3e -> %.3e J, "
      "buckle %.1f mm, worst gap %.3f radii\n",
      free_force, first_force, peak_force, sim.advancer_force(), first_energy, sim.energy().elastic, 1e3 * lateral,
      worst);
  EXPECT_GT(peak_force, 100.0 * std::abs(free_force));  // the blocked tip loads the advancer
  EXPECT_GT(sim.energy().elastic, 2.0 * first_energy);
  EXPECT_GT(lateral, 2e-3);  // the pushed part bowed out sideways
  EXPECT_GT(worst, -0.05);   // never through the wall
}

TEST(ContactScenarios, SteeredRunStaysBetweenTwoPlates) {
  // A 4 mm channel: floor z = 0 and ceiling z = 4 mm; the instrument enters at mid-height and is steered.
  const auto floor = test::write_stl("channel_floor", test::floor_plate(0.3, 0.0));
  const auto ceiling = test::write_stl("channel_ceiling", test::ceiling_plate(0.3, 4e-3));
  const Scene scene = scene_from(R"(
time_step: 0.02
gravity: [0, 0, -9.81]
contact: {friction: 0.05}
emns: {type: uniform}
instrument:
  base: {position: [0, 0, 0.002], orientation: [0, 0, 0, 1]}
  insertion: 0.03
  segments:
    - {length: 0.3, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 600e6, node_density: 115}
    - {length: 0.05, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, elements: 7}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
environment:
  - {mesh: )" + floor.string() + R"(}
  - {mesh: )" + ceiling.string() +
                                 "}\n");
  Simulation sim(scene, InputSchedule::load(
                            write_inputs("steered", "0,0,0.02,0.01,0.01\n3,0,-0.02,-0.01,0.01\n6,0.02,0,0.01,0.0\n")));
  double zmin = 1.0, zmax = -1.0, steered = 0.0;
  for (int k = 0; k < 300; ++k) {
    sim.step();
    steered = std::max(steered, std::abs(sim.state().position.back().y()));
    const double outside = sim.rod().total_length() - sim.inserted_length();
    for (int i = 0; i < sim.rod().nodes(); ++i) {
      if (sim.rod().arc_length[static_cast<std::size_t>(i)] <= outside) continue;
      zmin = std::min(zmin, sim.state().position[static_cast<std::size_t>(i)].z());
      zmax = std::max(zmax, sim.state().position[static_cast<std::size_t>(i)].z());
    }
  }
  std::printf("channel: node heights %.4f .. %.4f mm (rod radius 0.5 mm), tip steered up to %.1f mm sideways\n",
              1e3 * zmin, 1e3 * zmax, 1e3 * steered);
  EXPECT_GT(zmin, 0.5e-3 * 0.95);
  EXPECT_LT(zmax, 4e-3 - 0.5e-3 * 0.95);
  EXPECT_GT(steered, 5e-3);  // the field steered the tip sideways
}

// The shipped aortic-arch instruments (Table I presets) in the shared real aorta, as a second anatomy, probing its
// mesh and its sampled distance (contact.walls: distance_field); every inserted node checked against the mesh.
class SharedAorta : public testing::TestWithParam<std::tuple<std::string, ContactSpec::Walls>> {};

TEST_P(SharedAorta, ThirtySecondInsertionStaysInTheLumen) {
  const std::string mesh = test::shared_data_dir() + "/meshes/J2-Naviworks.stl";
  if (!std::filesystem::exists(mesh)) GTEST_SKIP() << "needs " << mesh << " (../shared is absent)";
  // The preset's numerics (0.6 nodes/cm proximal, 6 distal nodes, mu 0.02).
  const auto& [preset, walls] = GetParam();
  Scene scene = scene_from(test::shared_aorta_scene(mesh, preset));
  scene.contact.walls = walls;
  Simulation sim(scene, InputSchedule::load(write_inputs("aorta", test::shared_aorta_inputs())));
  MeshPlacement placement;
  placement.scale = 0.001;
  placement.flip_normals = true;
  const CollisionMesh collision(load_mesh(mesh, placement).mesh);
  double worst = 1e9;
  for (int k = 0; k < 1500; ++k) {
    sim.step();
    worst = std::min(worst, worst_surface_gap(sim, collision, 0.665e-3));
  }
  std::printf(
      "aorta, %s: inserted %.3f m, tip at [%.1f %.1f %.1f] mm, worst surface gap %.3f radii, %.2f contacts/step, "
      "max contact force %.3f N\n",
      (preset + (walls == ContactSpec::Walls::mesh ? " on the mesh" : " on the field")).c_str(), sim.inserted_length(),
      1e3 * sim.state().position.back().x(), 1e3 * sim.state().position.back().y(),
      1e3 * sim.state().position.back().z(), worst,
      static_cast<double>(sim.totals().contacts) / static_cast<double>(sim.totals().steps),
      sim.totals().max_contact_force);
  EXPECT_GT(worst, -1.0);  // the axis never leaves the lumen
  EXPECT_NEAR(sim.inserted_length(), 0.02 + 0.30, 1e-9);
}

INSTANTIATE_TEST_SUITE_P(TableOne, SharedAorta,
                         testing::Combine(testing::Values("aa_short", "aa_medium", "aa_long"),
                                          testing::Values(ContactSpec::Walls::mesh,
                                                          ContactSpec::Walls::distance_field)));

// The shared aorta's walls as a distance sampled from the mesh file (contact.walls: distance_field), against the
// mesh's own probes: the medium catheter's inserted shapes every 50 steps of its 30 s insertion (mesh walls),
// probed every radius with the scene's alarm distance. Every probe the mesh gives a candidate is given one by the
// field, its nearest wall: the same gap and normal (the field resolves its samples on the mesh's triangles). Then the
// same insertion on the field: in the lumen, ending where the mesh's run ends.
TEST(SharedAortaField, SeesTheWallsItsTrianglesDoAndKeepsTheCatheterInTheLumen) {
  const std::string file = test::shared_data_dir() + "/meshes/J2-Naviworks.stl";
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "needs " << file << " (../shared is absent)";
  Scene scene = scene_from(test::shared_aorta_scene(file, "aa_medium"));
  ASSERT_EQ(scene.contact.walls, ContactSpec::Walls::mesh);
  MeshPlacement placement;
  placement.scale = 0.001;
  placement.flip_normals = true;
  const auto shared = std::make_shared<const CollisionMesh>(load_mesh(file, placement).mesh);
  const CollisionMesh& mesh = *shared;
  const double radius = 0.665e-3;
  ProximityOptions options;
  options.alarm_distance = scene.contact.alarm_distance;
  options.max_sample_spacing = radius;
  options.max_penetration = 2.0 * radius;
  const auto field = mesh_wall_field(shared, mesh_field_voxel(radius), probe_reach(radius, options).reach());

  Simulation on_mesh(scene, InputSchedule::load(write_inputs("aorta_mesh", test::shared_aorta_inputs())));
  std::vector<double> gaps;
  double worst_gap = 0.0, worst_angle = 0.0;
  int matched = 0, unmatched = 0, beyond = 0, other_wall = 0;
  for (int k = 1; k <= 1500; ++k) {
    on_mesh.step();
    if (k % 50 != 0) continue;
    const Rod& rod = on_mesh.rod();
    const double outside = rod.total_length() - on_mesh.inserted_length();
    std::vector<RodSegment> segments;
    for (std::size_t e = 0; e + 1 < on_mesh.state().position.size(); ++e) {
      if (rod.arc_length[e] <= outside) continue;  // the entry lies beyond the mesh's open end
      segments.push_back({on_mesh.state().position[e], on_mesh.state().position[e + 1], radius});
    }
    std::vector<ContactCandidate> from_mesh, from_field;
    mesh.proximity(segments, options, from_mesh);
    field_proximity(*field, segments, options, from_field);
    // Each probe's nearest wall on the mesh (its candidates are ordered by segment and parameter) against the
    // field's one candidate there; the mesh's further local minima at a probe are other walls.
    for (std::size_t i = 0; i < from_mesh.size();) {
      std::size_t end = i;
      const ContactCandidate* nearest = &from_mesh[i];
      while (end < from_mesh.size() && from_mesh[end].segment == from_mesh[i].segment &&
             from_mesh[end].parameter == from_mesh[i].parameter) {
        if (from_mesh[end].gap < nearest->gap) nearest = &from_mesh[end];
        ++end;
      }
      other_wall += static_cast<int>(end - i) - 1;
      i = end;
      const ContactCandidate& m = *nearest;
      const auto f = std::find_if(from_field.begin(), from_field.end(), [&](const ContactCandidate& c) {
        return c.segment == m.segment && c.parameter == m.parameter;
      });
      if (f == from_field.end()) {
        (m.gap > options.alarm_distance - 1e-6 ? beyond : unmatched) += 1;
        continue;
      }
      ++matched;
      gaps.push_back(std::abs(f->gap - m.gap));
      worst_gap = std::max(worst_gap, gaps.back());
      worst_angle = std::max(worst_angle, std::acos(std::min(1.0, f->normal.dot(m.normal))));
    }
  }
  ASSERT_FALSE(gaps.empty());
  std::sort(gaps.begin(), gaps.end());
  const auto quantile = [&gaps](double q) {
    return gaps[static_cast<std::size_t>(q * static_cast<double>(gaps.size() - 1))];
  };
  std::printf(
      "shared aorta: %d probes' nearest walls matched by the field, gap within %.2f um (median %.2f um, 90 %% within "
      "%.2f um), normal within %.3f rad; %d at the band's edge, %d unmatched; %d further walls of the mesh's\n",
      matched, 1e6 * worst_gap, 1e6 * quantile(0.5), 1e6 * quantile(0.9), worst_angle, beyond, unmatched, other_wall);
  // Measured (Release; the sanitizer build's run takes other shapes): 1,920 (1,903) matched, 90 % to the bit, all
  // within 4.2 um (10.8) and 0.105 rad (0.167): where the eight voxels around a probe do not hold its nearest
  // triangle, a neighbour's is as near to within that; 416 (457) further local minima of the mesh's at the same probes
  // (the faces on both sides of an edge, or the far wall), which one wall per probe leaves out.
  EXPECT_EQ(unmatched, 0);
  EXPECT_GT(matched, 1800);
  EXPECT_LT(quantile(0.9), 1e-9);
  EXPECT_LT(worst_gap, 20e-6);
  EXPECT_LT(worst_angle, 0.25);

  scene.contact.walls = ContactSpec::Walls::distance_field;
  Simulation on_field(scene, InputSchedule::load(write_inputs("aorta_field", test::shared_aorta_inputs())));
  double worst = 1e9;
  for (int k = 0; k < 1500; ++k) {
    on_field.step();
    worst = std::min(worst, worst_surface_gap(on_field, mesh, radius));
  }
  const double apart = (on_field.state().position.back() - on_mesh.state().position.back()).norm();
  std::printf("on the field: worst surface gap %.4f radii, tip %.3f mm from the mesh run's\n", worst, 1e3 * apart);
  // Measured: worst surface gap -0.0004 radii against the mesh (0.000 on the mesh's own probes), the tips 0.059 mm
  // apart after 0.3 m.
  EXPECT_GT(worst, -0.01);
  EXPECT_NEAR(on_field.inserted_length(), 0.02 + 0.30, 1e-9);
  EXPECT_LT(apart, 0.1e-3);
}

// The shared free-form phantom (obstacle walls, 200 mm, 4 mm high, z from 0 to 4 mm as stored) closed by the
// generated plate's floor and lid (z = -2 and +2 mm): shifted down by 2 mm. The validation instrument is
// inserted from the reference entry (-40, 10) mm heading +x and steered by a field sweeping +-60 deg for 30 s;
// every inserted node is checked against both meshes at every step.
TEST(ContactScenarios, ThirtySecondSteeredRunInTheSharedPlanarPhantom) {
  const std::string mesh = test::shared_data_dir() + "/meshes/flat_model_circles.stl";
  if (!std::filesystem::exists(mesh)) GTEST_SKIP() << "needs " << mesh << " (../shared is absent)";
  const Scene scene = scene_from(test::shared_planar_scene(mesh));
  Simulation sim(scene, InputSchedule::load(write_inputs("planar_shared", test::shared_planar_inputs())));
  MeshPlacement placement;
  placement.scale = 0.001;
  placement.position = Vector3d(0, 0, -0.002);
  TriangleMesh walls = load_mesh(mesh, placement).mesh;
  append_mesh(walls, anatomy::generate("planar_calibration").mesh);
  const CollisionMesh collision(std::move(walls));
  const double radius = 0.5e-3;
  double worst = 1e9, zmin = 1.0, zmax = -1.0, steered = 0.0;
  for (int k = 0; k < 1500; ++k) {
    try {
      sim.step();
    } catch (const SimulationError& e) {
      FAIL() << "stopped at t = " << sim.time() << " s: " << e.what();
    }
    worst = std::min(worst, worst_surface_gap(sim, collision, radius));
    steered = std::max(steered, std::abs(sim.state().position.back().y() - 0.010));
    const double outside = sim.rod().total_length() - sim.inserted_length();
    for (int i = 0; i < sim.rod().nodes(); ++i) {
      if (sim.rod().arc_length[static_cast<std::size_t>(i)] <= outside + 1e-9) continue;
      zmin = std::min(zmin, sim.state().position[static_cast<std::size_t>(i)].z());
      zmax = std::max(zmax, sim.state().position[static_cast<std::size_t>(i)].z());
    }
  }
  std::printf(
      "shared planar phantom: inserted %.3f m, worst surface gap %.3f radii, heights %.3f .. %.3f mm, tip steered "
      "%.1f mm, %.2f contacts/step, max contact force %.4f N\n",
      sim.inserted_length(), worst, 1e3 * zmin, 1e3 * zmax, 1e3 * steered,
      static_cast<double>(sim.totals().contacts) / static_cast<double>(sim.totals().steps),
      sim.totals().max_contact_force);
  EXPECT_GT(worst, -0.05);  // no node into a post, a side wall, the floor or the lid by more than 5% of a radius
  EXPECT_GT(zmin, -2e-3);
  EXPECT_LT(zmax, 2e-3);
  EXPECT_GT(steered, 5e-3);  // the field steered the tip
  EXPECT_NEAR(sim.inserted_length(), 0.02 + 0.12, 1e-9);
}

}  // namespace
}  // namespace mcrsim
