// Contact physics of the coupled rod: normal force balance, Coulomb friction, insertion without escape.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "contact/mesh_fixtures.hpp"
#include "contact_scenes.hpp"
#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/field_proximity.hpp"
#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/contact/rod_contact.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/yaml_reader.hpp"
#include "mcrsim/field/uniform_field.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {
namespace {

using Eigen::Vector3d;

SegmentSpec tube(double length, int elements, double young) {
  SegmentSpec s;
  s.length = length;
  s.outer_diameter = 1.0e-3;
  s.inner_diameter = 0.8e-3;
  s.young_modulus = young;
  s.elements = elements;
  return s;
}

// A free rod (no prescribed node) lying on a floor, stepped with the same free-motion + contact sequence as the
// simulation loop, with a constant axial pull at the tip.
struct RodOnFloor {
  explicit RodOnFloor(double friction, double pull)
      : rod(discretize({tube(0.1, 20, 40e6)}, {})),
        stepper(rod,
                [] {
                  StepperSettings s;
                  s.gravity = Vector3d(0, 0, -9.81);
                  s.rayleigh_stiffness = 0.0;
                  return s;
                }()),
        contact(CollisionMesh(load_mesh(test::write_stl("floor", test::floor_plate(5.0, 0.0))).mesh), [&] {
          RodContactSettings s;
          s.friction = friction;
          return s;
        }()) {
    Pose base;
    base.position = Vector3d(0, 0, rod.elements[0].outer_radius);
    state = straight_state(rod, base);
    loads.node_wrench.assign(static_cast<std::size_t>(rod.nodes()), Vector6d::Zero());
    loads.node_wrench.back()[0] = pull;
  }
  double step(double dt) {
    const RodState start = state;
    stepper.step(state, dt, field, loads);
    const auto contacts = contact.correct(rod, start, state, stepper.newton_matrix(), loads);
    for (std::size_t i = 0; i < state.position.size(); ++i)
      state.velocity[i] = (state.position[i] - start.position[i]) / dt;
    double normal = 0.0;
    friction_x = 0.0;
    for (const RodContact& c : contacts) {
      normal += c.normal_force;
      friction_x += c.force.x();
    }
    return normal;
  }
  double mass() const {
    double m = 0.0;
    for (double mi : rod.node_mass) m += mi;
    return m;
  }
  double mean_velocity_x() const {
    double p = 0.0;
    for (std::size_t i = 0; i < state.velocity.size(); ++i) p += rod.node_mass[i] * state.velocity[i].x();
    return p / mass();
  }
  Rod rod;
  BackwardEulerStepper stepper;
  RodContactSolver contact;
  UniformField field;
  RodState state;
  StepLoads loads;
  double friction_x = 0.0;
};

TEST(ContactPhysics, RodOnAFloorCarriesItsWeight) {
  RodOnFloor sim(0.1, 0.0);
  double normal = 0.0;
  for (int k = 0; k < 100; ++k) normal = sim.step(0.01);
  const double weight = sim.mass() * 9.81;
  std::printf("rod on a floor: total normal force %.6e N, weight %.6e N, error %.2e\n", normal, weight,
              std::abs(normal - weight) / weight);
  EXPECT_NEAR(normal, weight, 0.01 * weight);
  for (const Vector3d& p : sim.state.position) EXPECT_GT(p.z(), sim.rod.elements[0].outer_radius * 0.95);
}

TEST(ContactPhysics, AxialPullBelowCoulombLimitDoesNotSlide) {
  const double mu = 0.3;
  RodOnFloor probe(mu, 0.0);
  const double limit = mu * probe.mass() * 9.81;
  RodOnFloor sim(mu, 0.7 * limit);
  for (int k = 0; k < 50; ++k) sim.step(0.01);
  const double x0 = sim.state.position[0].x();
  for (int k = 0; k < 100; ++k) sim.step(0.01);
  std::printf("pull 0.7 mu N: slid %.3e m in 1 s\n", sim.state.position[0].x() - x0);
  EXPECT_LT(std::abs(sim.state.position[0].x() - x0), 1e-6);
}

TEST(ContactPhysics, AxialPullAboveCoulombLimitAcceleratesAtTheNetForce) {
  const double mu = 0.3;
  RodOnFloor probe(mu, 0.0);
  const double m = probe.mass();
  const double limit = mu * m * 9.81;
  const double pull = 2.0 * limit;
  RodOnFloor sim(mu, pull);
  for (int k = 0; k < 20; ++k) sim.step(0.005);
  const double v0 = sim.mean_velocity_x();
  double normal = 0.0;
  for (int k = 0; k < 100; ++k) normal = sim.step(0.005);
  const double a = (sim.mean_velocity_x() - v0) / 0.5;
  std::printf("sliding: normal force %.4e N vs weight %.4e N, friction %.4e N vs mu N %.4e N\n", normal, m * 9.81,
              -sim.friction_x, mu * normal);
  EXPECT_NEAR(-sim.friction_x, mu * normal, 1e-6 * mu * normal);
  const double expected = (pull - limit) / m;
  std::printf("pull 2 mu N: acceleration %.5f m/s^2, (F - mu N)/m = %.5f, error %.2e\n", a, expected,
              std::abs(a - expected) / expected);
  EXPECT_NEAR(a, expected, 0.02 * expected);
}

// A solid post (a box, normals out) standing between a channel's floor and lid, 4 mm high. A rod's tip moved in
// one step from 0.6 mm in front of the post's side face to 0.6 mm behind it: its axis is then also behind the
// post's top and bottom caps, 2 mm away with opposite normals. Only the face it crossed is a contact: the
// correction pushes the tip back out of the side, and no force acts through the caps.
TEST(ContactPhysics, AnAxisInsideAPostIsPushedOutOfTheFaceItCrossed) {
  const double h = 2e-3;
  TriangleMesh post;
  for (int k = 0; k < 8; ++k)
    post.vertices.emplace_back((k & 1) ? 4e-3 : 0.0, (k & 2) ? 5e-3 : -5e-3, (k & 4) ? h : -h);
  const int faces[6][4] = {{0, 4, 6, 2}, {1, 3, 7, 5}, {0, 1, 5, 4}, {2, 6, 7, 3}, {0, 2, 3, 1}, {4, 5, 7, 6}};
  for (const auto& f : faces) {  // quads counter-clockwise seen from outside
    post.triangles.emplace_back(f[0], f[1], f[2]);
    post.triangles.emplace_back(f[0], f[2], f[3]);
  }
  const Rod rod = discretize({tube(0.006, 3, 40e6)}, {});
  BackwardEulerStepper stepper(rod, StepperSettings{});
  RodContactSettings settings;
  settings.max_penetration = 2.0e-3;
  RodContactSolver contact{CollisionMesh(post), settings};
  Pose base;
  base.position = Vector3d(-6.6e-3, 0, 0);
  const RodState start = straight_state(rod, base);
  RodState state = start;
  StepLoads loads;
  stepper.step(state, 0.01, UniformField{}, loads);  // a factorised Newton matrix of the straight rod
  for (auto& p : state.position) p.x() += 1.2e-3;    // the free motion: the tip 0.6 mm inside the post
  const auto contacts = contact.correct(rod, start, state, stepper.newton_matrix(), loads);
  ASSERT_FALSE(contacts.empty());
  for (const RodContact& c : contacts) {
    std::printf("contact on segment %d at %.2f: normal [%.2f %.2f %.2f], gap %.3f mm, force %.3e N\n", c.segment,
                c.parameter, c.normal.x(), c.normal.y(), c.normal.z(), 1e3 * c.gap, c.normal_force);
    EXPECT_NEAR(c.normal.x(), -1.0, 1e-9);  // the side face, never a cap
  }
  const double radius = rod.elements.back().outer_radius;
  EXPECT_LT(state.position.back().x(), -radius + 1e-6);  // pushed back out of the side
  EXPECT_NEAR(state.position.back().z(), 0.0, 1e-9);     // and not through a cap
}

// Insertion through a curved tube (torus section) at the highest advancer speed: every free node stays in the
// lumen (distance to the wall >= -5 % of the rod radius) at every step.
TEST(ContactPhysics, InsertionThroughACurvedTubeStaysInTheLumen) {
  const double R = 0.05, r = 2e-3, sweep = 1.4;
  const auto mesh = test::write_stl("torus", test::torus_lumen(R, r, sweep, 120, 24));
  const std::string scene_text = R"(
name: torus-insertion
time_step: 0.01
contact: {friction: 0.05}
instrument:
  base: {position: [0, 0, 0], orientation: [0, 0, 0, 1]}
  insertion: 0.005
  segments:
    - {length: 0.08, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 200e6, elements: 40}
environment:
  - {mesh: )" + mesh.string() + R"(}
)";
  const Scene scene = parse_scene(YamlReader::from_string(scene_text, "torus.yaml"), ".");
  const double speed = 0.05;  // m/s, 0.5 mm per step
  // Insertion speed comes from the inputs; build them with a speed column.
  const auto inputs_path = test::temp_file("torus_inputs.csv");
  std::ofstream(inputs_path) << "t,bx,by,bz,insertion_speed\n0,0,0,0," << speed << "\n";
  Simulation run(scene, InputSchedule::load(inputs_path));
  const double rod_radius = 0.5e-3;
  double worst = 1.0;
  const int steps = static_cast<int>(0.06 / (speed * 0.01));
  for (int k = 0; k < steps; ++k) {
    run.step();
    const double outside = run.rod().total_length() - run.inserted_length();
    for (int i = 0; i < run.rod().nodes(); ++i) {
      if (run.rod().arc_length[static_cast<std::size_t>(i)] <= outside) continue;
      const Vector3d p = run.state().position[static_cast<std::size_t>(i)];
      const Vector3d from_centre = p - Vector3d(0, R, 0);
      const double ring = std::hypot(from_centre.x(), from_centre.y()) - R;
      const double wall_gap = r - std::hypot(ring, p.z()) - rod_radius;  // rod surface to the true torus wall
      worst = std::min(worst, wall_gap / rod_radius);
    }
  }
  std::printf("torus insertion: %.1f mm inserted, worst gap %.3f rod radii, contacts/step %.2f\n",
              1e3 * run.inserted_length(), worst, static_cast<double>(run.totals().contacts) / steps);
  EXPECT_GT(worst, -0.05);
  EXPECT_GT(run.inserted_length(), 0.06);
  // the tip followed the bend
  EXPECT_GT(run.state().position.back().y(), 0.01);
}

// A shipped scene, and the input rows of a soak episode (the CSV after its header) as an input schedule.
Scene shipped_scene(const std::string& name) {
  return load_scene(std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / name);
}
InputSchedule soak_inputs(const std::string& file_name, const char* rows) {
  const auto path = test::temp_file(file_name);
  std::ofstream(path) << "t,bx,by,bz,insertion_speed\n" << rows;
  return InputSchedule::load(path);
}

// Probes on a distance field need one vessel alone (a generated one, or one mesh file): a planar phantom (floor and
// lid within one probe's reach) with contact.walls: distance_field is refused with the key named, before any step.
TEST(ContactPhysics, ADistanceFieldNeedsOneVessel) {
  Scene scene = shipped_scene("planar_vasculature.yaml");
  scene.contact.walls = ContactSpec::Walls::distance_field;
  try {
    Simulation sim(scene, InputSchedule::constant(Eigen::Vector3d::Zero()));
    ADD_FAILURE() << "accepted a distance field for a planar phantom";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "contact.walls");
    EXPECT_NE(std::string(e.what()).find("one vessel"), std::string::npos) << e.what();
  }
}

// A mesh file's walls sampled on voxels of the rod's radius: a mesh of a room's size (a 1.5 m box, 13.5 m^2 of wall)
// would take some 500 million voxels of 0.5 mm; it is refused with the key named, before anything is sampled, and
// the same box of 40 mm (0.0096 m^2, 0.4 million voxels) is sampled.
TEST(ContactPhysics, ADistanceFieldOfAMeshTooLargeForItsVoxelsIsRefused) {
  const auto scene_in = [](double half) {
    const auto mesh = test::temp_file("field_box_" + std::to_string(half) + ".stl");
    test::write_binary_stl(mesh,
                           test::make_box(Eigen::Vector3d::Constant(-half), Eigen::Vector3d::Constant(half), true));
    return parse_scene(
        YamlReader::from_string("instrument: {preset: validation, base: {position: [" + std::to_string(0.005 - half) +
                                    ", 0, 0], orientation: [0, 0, 0, 1]}, insertion: 0.01}\n"
                                    "contact: {walls: distance_field}\n"
                                    "environment:\n  - {mesh: " +
                                    mesh.string() + "}\n",
                                "box.yaml"),
        ".");
  };
  try {
    Simulation sim(scene_in(0.75), InputSchedule::constant(Eigen::Vector3d::Zero()));
    ADD_FAILURE() << "sampled a 1.5 m box on 0.5 mm voxels";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "contact.walls");
    EXPECT_NE(std::string(e.what()).find("million voxels"), std::string::npos) << e.what();
  }
  Simulation small(scene_in(0.02), InputSchedule::constant(Eigen::Vector3d::Zero()));
  small.step();
  EXPECT_GT(small.time(), 0.0);
}

// An anatomy made once for many simulations keeps its default band: probes that reach farther (a 3 mm alarm
// distance in the ICA) are refused with the key named, instead of reading the band's background as a distance.
TEST(ContactPhysics, ADistanceFieldNarrowerThanTheProbesReachIsRefused) {
  Scene scene = shipped_scene("ica_aneurysm_medium.yaml");
  ASSERT_EQ(scene.contact.walls, ContactSpec::Walls::distance_field);
  scene.contact.alarm_distance = 3e-3;
  const anatomy::Anatomy given = anatomy::generate("ica_aneurysm");
  ASSERT_NE(given.field, nullptr);
  EXPECT_DOUBLE_EQ(given.field->band(), anatomy::default_field_band("ica_aneurysm"));
  try {
    Simulation sim(scene, InputSchedule::constant(Eigen::Vector3d::Zero()), &given);
    ADD_FAILURE() << "accepted probes beyond the field's band";
  } catch (const InputError& e) {
    EXPECT_EQ(e.key(), "contact.walls");
    EXPECT_NE(std::string(e.what()).find("the probes reach"), std::string::npos) << e.what();
  }
  // Generated for the scene itself, the band is widened to the reach.
  Simulation own(scene, InputSchedule::constant(Eigen::Vector3d::Zero()));
  own.step();
  EXPECT_GT(own.time(), 0.0);
}

// The ICA's sampled distance against the mesh polygonised from the same samples: 2 mm pieces of a 0.35 mm wire
// along the centerline, offset towards the wall so that their surface is 0.05-0.45 mm from it, probed every radius
// with the scene's alarm distance. Every probe that the mesh gives a candidate gets one from the field, with the
// same gap to within the two surfaces' difference and the same normal to within the facets' tilt.
TEST(ContactPhysics, TheDistanceFieldSeesTheWallTheMeshSees) {
  anatomy::GeneratorOptions generator;
  generator.field_band = 1.2e-3;
  const anatomy::Anatomy ica = anatomy::generate("ica_aneurysm", generator);
  ASSERT_NE(ica.field, nullptr);
  const CollisionMesh mesh(ica.mesh);
  const anatomy::Centerline& line = ica.centerlines.front();
  const double radius = 0.35e-3;
  std::vector<RodSegment> segments;
  int k = 0;
  for (double s = 8e-3; s + 2e-3 < line.length() - 8e-3; s += 4e-3, ++k) {
    const Eigen::Vector3d t = line.tangent(s);
    const Eigen::Vector3d side = t.unitOrthogonal();
    const Eigen::Vector3d out = Eigen::AngleAxisd(0.7 * k, t) * side;  // around the vessel from piece to piece
    const double clearance = 0.05e-3 + 0.4e-3 * (k % 5) / 4.0;
    const double offset = line.radius(s) - radius - clearance;
    segments.push_back({line.position(s) + offset * out, line.position(s + 2e-3) + offset * out, radius});
  }
  ProximityOptions options;
  options.alarm_distance = 0.5e-3;
  options.max_sample_spacing = radius;
  options.max_penetration = 2.0 * radius;
  std::vector<ContactCandidate> from_mesh, from_field;
  mesh.proximity(segments, options, from_mesh);
  field_proximity(*ica.field, segments, options, from_field);
  ASSERT_GT(from_mesh.size(), 100u);
  double worst_gap = 0.0, worst_angle = 0.0;
  std::vector<double> gaps;
  int matched = 0, beyond = 0;
  for (const ContactCandidate& m : from_mesh) {
    const auto f = std::find_if(from_field.begin(), from_field.end(), [&](const ContactCandidate& c) {
      return c.segment == m.segment && c.parameter == m.parameter;
    });
    if (f == from_field.end()) {
      // Only at the edge of the alarm band, where the two surfaces' difference takes the field's gap beyond it.
      EXPECT_GT(m.gap, options.alarm_distance - 0.1e-3) << "segment " << m.segment << " at " << m.parameter;
      ++beyond;
      continue;
    }
    if (f->normal.dot(m.normal) < std::cos(0.5)) continue;  // another wall of the mesh's (a second local minimum)
    ++matched;
    worst_gap = std::max(worst_gap, std::abs(f->gap - m.gap));
    gaps.push_back(std::abs(f->gap - m.gap));
    worst_angle = std::max(worst_angle, std::acos(std::min(1.0, f->normal.dot(m.normal))));
  }
  std::nth_element(gaps.begin(), gaps.begin() + static_cast<std::ptrdiff_t>(gaps.size() / 2), gaps.end());
  std::printf(
      "%zu mesh candidates: %d matched, gap within %.1f um (median %.1f um), normal within %.3f rad; %d at "
      "the band's edge\n",
      from_mesh.size(), matched, 1e6 * worst_gap, 1e6 * gaps[gaps.size() / 2], worst_angle, beyond);
  // Measured: 299 of 305 matched, gaps within 81.7 um (median 15.3 um; the largest in the petrous bend, where the
  // mesh's chords cut deepest), normals within 0.33 rad (the facets' own tilt near the genu, 0.5 mm voxels on a 2 mm
  // radius); 5 at the band's edge.
  EXPECT_GT(matched, 290);
  EXPECT_LT(gaps[gaps.size() / 2], 20e-6);
  EXPECT_LT(worst_gap, 0.1e-3);
  EXPECT_LT(worst_angle, 0.4);
}

// A magnet tip retracted to the entry port while the field turns into the floor (a soak episode's inputs, seed
// 11): the segment through the port (one node prescribed outside, the tip inside) tilts until its tip sags behind
// the port's plane, yet what is inside is still probed, so the tip stays on the floor. Before, the candidates
// were cut at the port's plane and the tip went 1.9 radii behind the floor.
TEST(ContactPhysics, ASegmentTiltedThroughTheEntryPortKeepsItsTipOnTheFloor) {
  const Scene scene = shipped_scene("planar_vasculature.yaml");
  Simulation run(scene, soak_inputs("port_tilt_inputs.csv",
                                    "0,-0.0040194750415476523,-0.0023365288877204553,0.005265047165055845,"
                                    "-0.015261341903918649\n"
                                    "0.86763825421265117,-0.00077981470197032842,0.006200743976712041,"
                                    "-0.022828881483114363,-0.015277636987120532\n"
                                    "1.8408998862244146,-0.0002412155352168039,0.00027254879019001,"
                                    "0.00018938835713839251,0\n"));
  const double floor_z = -2e-3, radius = 0.5e-3;
  const double port_x = run.scene().instrument.base.position.x();
  double lowest = 1.0;
  double tilted = 0.0;  // how far behind the port's plane the tip came while inside
  for (int k = 0; k < 100; ++k) {
    run.step();
    const Vector3d tip = run.state().position.back();
    lowest = std::min(lowest, (tip.z() - radius - floor_z) / radius);
    if (run.inserted_length() > 0.0) tilted = std::max(tilted, port_x - tip.x());
  }
  std::printf(
      "tip retracted through the port under a downward field: lowest surface gap %.3f radii, tip %.3f mm "
      "behind the port's plane while inside\n",
      lowest, 1e3 * tilted);
  EXPECT_GT(tilted, 0.0);  // the case this test is about
  EXPECT_GT(lowest, -0.05);
}

// Withdrawn to the port and pushed in again while the field points up (another soak episode, seed 11): the tip
// node, a few micrometres in, swings about the prescribed node a segment behind. The segment's point at the port
// is kept within the entry's lumen, so the tip stays inside the phantom. Before, it swung out through the entry
// and up behind the phantom's end, 5.8 radii outside the mesh.
TEST(ContactPhysics, TheSegmentThroughTheEntryStaysInTheEntrysLumen) {
  const Scene scene = shipped_scene("planar_vasculature.yaml");
  Simulation run(scene,
                 soak_inputs("entry_lumen_inputs.csv",
                             "0,-0.0074231175709601723,0.0030079166882395875,0.0011093606978007523,"
                             "-0.012702592758145406\n"
                             "0.66846888044511155,-0.0016189827482601124,-0.0017582852234135518,"
                             "-0.012221724035091728,-0.0096039749681242487\n"
                             "1.2789711558534538,0.011961265864959082,-0.0051320520966705039,0.01388679711749979,"
                             "-0.017207816344213329\n"
                             "2.2298558429204265,-0.0055149551874501303,0.011490682245338488,0.016752424969513114,"
                             "0.011426739617577487\n"));
  const CollisionMesh mesh(anatomy::generate(scene.anatomy).mesh);
  const double radius = 0.5e-3;
  double worst = 1.0;
  bool withdrawn = false;
  for (int k = 0; k < 100; ++k) {
    run.step();
    withdrawn = withdrawn || run.inserted_length() == 0.0;
    if (run.inserted_length() == 0.0) continue;
    const ClosestPoint c = mesh.closest_point(run.state().position.back());
    if (c.found) worst = std::min(worst, c.signed_distance / radius);
  }
  std::printf("withdrawn and pushed in under an upward field: the tip's axis at least %.3f radii inside the mesh\n",
              worst);
  EXPECT_TRUE(withdrawn);
  EXPECT_GT(worst, -0.05);
}

}  // namespace
}  // namespace mcrsim
