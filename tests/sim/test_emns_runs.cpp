// The real eMNS end to end: a run of a coil-driven scene writes the currents of every step, and the field those
// currents make at p0 (recomputed here with the coil model) is the commanded one wherever no coil saturated; the
// saturated rows are flagged and carry the field error the summary reports; the Navion calibration drives the planar
// calibration task; a commanded gradient (or force) bends a cantilever as beam theory says; the torque-only option.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <nlohmann/json.hpp>
#include <numbers>

#include "../temp_folder.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/mpem.hpp"
#include "mcrsim/scene/scene.hpp"
#include "mcrsim/sim/field_export.hpp"
#include "mcrsim/sim/run.hpp"
#include "mcrsim/sim/simulation.hpp"
#include "shared_data.hpp"

namespace mcrsim {
namespace {

std::filesystem::path shipped(const std::string& name) {
  return std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / name;
}

nlohmann::json read_json(const std::filesystem::path& file) {
  std::ifstream in(file);
  return nlohmann::json::parse(in);
}

RunResult run(const Scene& scene, const std::filesystem::path& out) {
  const RunPlan plan = plan_run(scene, std::nullopt, std::nullopt);
  return run_scene(scene, plan.inputs, plan.duration, out);
}

// Per currents.csv row: the field A(p0) i at p0 against the commanded field of inputs_applied.csv.
struct FieldCheck {
  long rows = 0, saturated = 0;
  double worst_unsaturated = 0.0;           // relative error where no coil saturated
  double max_error = 0.0, error_sum = 0.0;  // T, over the saturated rows
  double max_current = 0.0;
  double worst_direction = 1.0;  // cos of the angle between the achieved and the commanded field, saturated rows
};

FieldCheck check_currents(const std::filesystem::path& dir, const FieldActuation& A) {
  const NumericCsv currents = read_numeric_csv(dir / "currents.csv");
  const NumericCsv inputs = read_numeric_csv(dir / "inputs_applied.csv");
  EXPECT_EQ(currents.values.rows(), inputs.values.rows());
  const Eigen::Index n = A.cols();
  FieldCheck c;
  for (Eigen::Index r = 0; r < currents.values.rows(); ++r) {
    EXPECT_EQ(currents.values(r, currents.require("t", "")), inputs.values(r, inputs.require("t", "")));
    Eigen::VectorXd i(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      char name[8];
      std::snprintf(name, sizeof name, "i%d", static_cast<int>(j));
      i[j] = currents.values(r, currents.require(name, ""));
    }
    const Eigen::Vector3d b(inputs.values(r, inputs.require("bx", "")), inputs.values(r, inputs.require("by", "")),
                            inputs.values(r, inputs.require("bz", "")));
    const Eigen::Vector3d achieved = A * i;
    const double error = (achieved - b).norm();
    c.max_current = std::max(c.max_current, i.cwiseAbs().maxCoeff());
    ++c.rows;
    if (currents.values(r, currents.require("saturated", "")) != 0.0) {
      ++c.saturated;
      c.max_error = std::max(c.max_error, error);
      c.error_sum += error;
      c.worst_direction = std::min(c.worst_direction, achieved.normalized().dot(b.normalized()));
    } else {
      c.worst_unsaturated = std::max(c.worst_unsaturated, error / std::max(b.norm(), 1e-9));
    }
  }
  return c;
}

FieldActuation default_coils_at_p0() {
  FieldActuation A;
  field_actuation(default_three_coil_system(), Eigen::Vector3d::Zero(), A);
  return A;
}

TEST(EmnsRun, CurrentsReproduceTheCommandedFieldAtP0) {
  const Scene scene = load_scene(shipped("planar_calibration_coils.yaml"));
  const auto out = test::fresh_folder("coils_run");
  const RunResult r = run(scene, out);
  ASSERT_TRUE(r.finished()) << r.error;
  const FieldCheck c = check_currents(out, default_coils_at_p0());
  EXPECT_EQ(c.rows, r.steps + 1);  // the initial command and every step's
  EXPECT_EQ(c.saturated, 0);
  EXPECT_LT(c.worst_unsaturated, 1e-9);
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_EQ(s["coils"], 3);
  EXPECT_EQ(s["max_current"].get<double>(), c.max_current);
  EXPECT_EQ(s["saturated_steps"], 0);
  // Every state the run keeps is inside the workspace; a few rejected Newton trials during the insertion (5
  // samples in the first 3 s) reach beyond it, and are counted.
  EXPECT_EQ(s["steps_outside_workspace"], 0);
  EXPECT_LT(s["field_samples_outside_workspace"].get<long>(), 20);
  std::printf("planar calibration, default coils: largest current %.2f A, %ld rows\n", c.max_current, c.rows);
}

TEST(EmnsRun, SaturatedRowsAreFlaggedWithTheFieldErrorTheSummaryReports) {
  Scene scene = load_scene(shipped("planar_calibration_coils.yaml"));
  // 20 A per coil cannot make 20 mT in some directions at p0 (up to 22.9 A are needed).
  scene.emns.settings.max_current = Eigen::VectorXd::Constant(3, 20.0);
  const auto out = test::fresh_folder("saturated_run");
  const RunResult r = run(scene, out);
  ASSERT_TRUE(r.finished()) << r.error;
  const FieldCheck c = check_currents(out, default_coils_at_p0());
  EXPECT_GT(c.saturated, 0);
  EXPECT_LT(c.saturated, c.rows);
  EXPECT_LT(c.worst_unsaturated, 1e-9);
  EXPECT_LE(c.max_current, 20.0 * (1 + 1e-12));
  EXPECT_GT(c.worst_direction, 1.0 - 1e-12);  // scale: the direction is kept
  const nlohmann::json s = read_json(out / "summary.json");
  // The t = 0 command is not a step; every other saturated row is one.
  const long first_saturated = c.saturated - s["saturated_steps"].get<long>();
  EXPECT_TRUE(first_saturated == 0 || first_saturated == 1);
  EXPECT_NEAR(s["saturation_field_error"]["max"].get<double>(), c.max_error, 1e-12 * c.max_error);
  EXPECT_GT(c.max_error, 1e-3);
  EXPECT_EQ(r.saturated_steps, s["saturated_steps"].get<long>());
  const std::string warning = emns_warnings(r.saturated_steps, r.max_saturation_error, 0, 0);
  EXPECT_NE(warning.find("saturated the coils"), std::string::npos) << warning;
  std::printf("20 A limits: %ld of %ld rows saturated, field error up to %.3f mT (mean %.3f mT)\n", c.saturated, c.rows,
              1e3 * c.max_error, 1e3 * s["saturation_field_error"]["mean"].get<double>());
}

TEST(EmnsRun, NavionCalibrationDrivesThePlanarCalibrationTask) {
  const std::filesystem::path navion = test::shared_dir() / "data" / "navion";
  const std::filesystem::path calibration = navion / "Navion_2_Calibration_24-02-2020.yaml";
  if (!std::filesystem::exists(calibration)) GTEST_SKIP() << "../shared/data/navion is absent: this test needs it";
  // The reference library's actuation matrix at the origin (p0), for the field of the written currents.
  const NumericCsv golden = read_numeric_csv(navion / "mpem_golden_public.csv", {.allow_empty_cells = true});
  FieldActuation A(3, 3);
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      char name[8];
      std::snprintf(name, sizeof name, "A%d%d", i, j);
      A(i, j) = golden.values(0, golden.require(name, ""));
    }
  }
  const YamlReader root = YamlReader::from_string(
      "emns: {type: mpem, calibration: " + calibration.string() + ", control: center}", "t.yaml");
  // As the paper did (torque only), and with the gradient force of the real field.
  double final_distance[2] = {0.0, 0.0};
  for (const bool gradient_force : {false, true}) {
    Scene scene = load_scene(shipped("planar_calibration_coils.yaml"));
    scene.emns = read_emns_spec(root.map("emns"), ".");
    for (MagnetSpec& m : scene.instrument.magnets) m.gradient_force = gradient_force;
    const auto out = test::fresh_folder(gradient_force ? "navion_force" : "navion_torque");
    const RunResult r = run(scene, out);
    ASSERT_TRUE(r.finished()) << r.error;
    const FieldCheck c = check_currents(out, A);
    EXPECT_EQ(c.saturated, 0);
    EXPECT_LT(c.worst_unsaturated, 1e-9);
    // The insertion reaches p0 (3 s of it); the sweeps in Navion's non-uniform field leave the tip off p0 by
    // 24 mm (torque only) and 13 mm (with the force): its magnets 35 and 70 mm back feel other fields than p0's.
    EXPECT_GT(r.first_reached_time, 0.0);
    EXPECT_LT(r.first_reached_time, 8.0);
    final_distance[gradient_force ? 1 : 0] = r.tip_position.norm();
    std::printf(
        "Navion planar calibration (%s): p0 first reached at %.2f s, final tip %.1f mm from p0, largest "
        "current %.2f A, field at p0 from the currents within %.1e\n",
        gradient_force ? "with the gradient force" : "torque only", r.first_reached_time, 1e3 * r.tip_position.norm(),
        c.max_current, c.worst_unsaturated);
  }
  EXPECT_LT(final_distance[0], 0.035);
  EXPECT_LT(final_distance[1], 0.02);
}

// A cantilever (L 50 mm, solid 1 mm, E 40 MPa) with a magnet at its tip along its axis, in the eight-coil system
// solving at the magnet: zero field there (no torque) and a gradient dBx/dy = g (or the force itself), so the tip
// feels F = g m across the rod and deflects by F L^3 / (3 E I).
Scene cantilever(const std::string& inputs_file) {
  const std::string text = R"(
name: gradient-cantilever
time_step: 0.01
gravity: [0, 0, 0]
emns: {type: coils, system: eight_coil, control: magnet}
instrument:
  base: {position: [-0.03, 0, 0], orientation: [0, 0, 0, 1]}
  damping: {rayleigh_stiffness: 0.02}
  segments:
    - {length: 0.05, outer_diameter: 1.0e-3, young_modulus: 40e6, poisson_ratio: 0.45, density: 1100, elements: 20}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
inputs: )" + inputs_file + "\n";
  return parse_scene(YamlReader::from_string(text, "cantilever.yaml"), ".");
}

double beam_deflection(double force) {
  const double I = std::numbers::pi * std::pow(1e-3, 4) / 64.0;
  return force * std::pow(0.05, 3) / (3.0 * 40e6 * I);
}

TEST(EmnsRun, CommandedGradientBendsACantileverAsBeamTheorySays) {
  MagnetSpec magnet;
  magnet.length = 4e-3;
  magnet.outer_diameter = 1.33e-3;
  magnet.inner_diameter = 0.86e-3;
  magnet.remanence = 1.45;
  const double m = magnet_moment(magnet);
  const double force = 4e-5;  // N: a 1.7 % of L deflection, in the linear range
  const double g = force / m;
  const auto dir = test::fresh_folder("gradient_cantilever");
  std::ofstream(dir / "gradient.csv") << "t,bx,by,bz,insertion_speed,gxx,gxy,gxz,gyy,gyz\n0,0,0,0,0,0," << g
                                      << ",0,0,0\n";
  std::ofstream(dir / "force.csv") << "t,bx,by,bz,insertion_speed,fx,fy,fz\n0,0,0,0,0,0," << force << ",0\n";
  for (const std::string file : {"gradient.csv", "force.csv"}) {
    const Scene scene = cantilever((dir / file).string());
    Simulation sim(scene, InputSchedule::load(dir / file));
    for (int k = 0; k < 300; ++k) sim.step();
    const double deflection = sim.state().position.back().y();
    const double expected = beam_deflection(force);
    std::printf("%s: tip deflection %.5f mm, beam theory %.5f mm (%.2f %%)\n", file.c_str(), 1e3 * deflection,
                1e3 * expected, 100.0 * (deflection / expected - 1.0));
    EXPECT_NEAR(deflection, expected, 0.01 * expected) << file;
    // Still: the magnet's field is the commanded zero, so the only load is the gradient's force.
    EXPECT_LT(sim.emns().sample(sim.distal_magnet_position()).b.norm(), 1e-9);
  }
}

TEST(EmnsRun, GradientColumnsNeedACoilDrivenEmns) {
  const auto dir = test::fresh_folder("gradient_uniform");
  std::ofstream(dir / "g.csv") << "t,bx,by,bz,insertion_speed,gxx,gxy,gxz,gyy,gyz\n0,0,0,0,0,0,0.1,0,0,0\n";
  Scene scene = cantilever((dir / "g.csv").string());
  scene.emns = EmnsSpec{};  // uniform
  try {
    Simulation sim(scene, InputSchedule::load(dir / "g.csv"));
    FAIL() << "a gradient command to a uniform field was taken";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("gxx"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("g.csv"), std::string::npos) << e.what();
  }
  std::ofstream(dir / "half.csv") << "t,bx,by,bz,gxx,gxy\n0,0,0,0,0,0.1\n";
  EXPECT_THROW(InputSchedule::load(dir / "half.csv"), InputError);
  std::ofstream(dir / "big.csv") << "t,bx,by,bz,fx,fy,fz\n0,0,0,0,0,2,0\n";
  EXPECT_THROW(InputSchedule::load(dir / "big.csv"), InputError);
}

TEST(EmnsRun, TorqueOnlyOptionDropsTheGradientForce) {
  Scene with = load_scene(shipped("planar_calibration_coils.yaml"));
  Scene without = with;
  for (MagnetSpec& m : without.instrument.magnets) m.gradient_force = false;
  const auto a = test::fresh_folder("with_gradient_force");
  const auto b = test::fresh_folder("torque_only");
  const RunResult ra = run(with, a);
  const RunResult rb = run(without, b);
  ASSERT_TRUE(ra.finished() && rb.finished());
  const double apart = (ra.tip_position - rb.tip_position).norm();
  std::printf("planar calibration, default coils: final tips %.3f mm apart with and without the gradient force\n",
              1e3 * apart);
  EXPECT_GT(apart, 1e-5);
  // In an ideal uniform field there is no gradient: the switch changes nothing, bit for bit.
  Scene uniform = load_scene(shipped("planar_calibration.yaml"));
  Scene uniform_torque = uniform;
  for (MagnetSpec& m : uniform_torque.instrument.magnets) m.gradient_force = false;
  const RunResult ua = run(uniform, test::fresh_folder("uniform_a"));
  const RunResult ub = run(uniform_torque, test::fresh_folder("uniform_b"));
  EXPECT_EQ(ua.tip_position, ub.tip_position);
}

TEST(EmnsRun, MagnetsOutsideTheWorkspaceAreReportedWithWhereAndWhen) {
  // The default system's workspace is the 200 mm cube about p0; this cantilever's tip sits at x = 0.12 m.
  const std::string text = R"(
name: outside
time_step: 0.01
duration: 0.1
gravity: [0, 0, 0]
emns: {type: coils, system: default, control: magnet, field: [0, 0.02, 0]}
instrument:
  base: {position: [0.07, 0, 0], orientation: [0, 0, 0, 1]}
  segments:
    - {length: 0.05, outer_diameter: 1.0e-3, young_modulus: 40e6, poisson_ratio: 0.45, density: 1100, elements: 10}
  magnets:
    - {at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}
)";
  const Scene scene = parse_scene(YamlReader::from_string(text, "outside.yaml"), ".");
  const auto out = test::fresh_folder("outside_run");
  const RunResult r = run(scene, out);
  ASSERT_TRUE(r.finished()) << r.error;
  EXPECT_EQ(r.steps_outside_workspace, r.steps);
  EXPECT_EQ(r.commands_outside_workspace, r.steps);
  const nlohmann::json s = read_json(out / "summary.json");
  EXPECT_DOUBLE_EQ(s["first_outside_workspace"]["time"].get<double>(), 0.01);
  EXPECT_NEAR(s["first_outside_workspace"]["position"][0].get<double>(), 0.12, 2e-3);
  EXPECT_GT(s["field_samples_outside_workspace"].get<long>(), 0);
  // A stop there names the workspace, the time and the place: the same scene with a Newton solve that cannot
  // converge in one iteration.
  Scene failing = scene;
  failing.solver.max_iterations = 1;
  failing.solver.max_halvings = 0;
  failing.solver.newton_tolerance = 1e-14;
  const RunResult f = run(failing, test::fresh_folder("outside_fail"));
  ASSERT_FALSE(f.finished());
  EXPECT_NE(f.error.find("outside the eMNS's workspace (x -0.1..0.1 m"), std::string::npos) << f.error;
  EXPECT_NE(f.error.find("at t = 0 s at (0.12"), std::string::npos) << f.error;
}

TEST(EmnsRun, FieldOfARunIsExportedOnAGridFromItsCurrents) {
  const Scene scene = load_scene(shipped("planar_calibration_coils.yaml"));
  const auto out = test::fresh_folder("export_run");
  ASSERT_TRUE(run(scene, out).finished());
  FieldGridSpec grid;
  grid.counts = {5, 5, 1};
  const FieldExport e = export_run_field(scene, out, 10.0, grid, out / "field");
  EXPECT_NEAR(e.time, 10.0, 1e-9);
  EXPECT_EQ(e.points, 25u);
  // The middle of the 5 x 5 plane is p0, where the field is the one commanded at t = 10 s.
  const NumericCsv csv = read_numeric_csv(e.csv);
  const NumericCsv inputs = read_numeric_csv(out / "inputs_applied.csv");
  Eigen::Index row = 0;
  while (inputs.values(row, 0) < 10.0 - 1e-9) ++row;
  const Eigen::Vector3d b(csv.values(12, csv.require("bx", "")), csv.values(12, csv.require("by", "")),
                          csv.values(12, csv.require("bz", "")));
  const Eigen::Vector3d desired(inputs.values(row, 1), inputs.values(row, 2), inputs.values(row, 3));
  EXPECT_LT((b - desired).norm(), 1e-9 * desired.norm());
  EXPECT_TRUE(std::filesystem::exists(e.vtp));
  EXPECT_THROW(export_run_field(load_scene(shipped("planar_calibration.yaml")), out, std::nullopt, grid, out / "f"),
               InputError);
}

}  // namespace
}  // namespace mcrsim
