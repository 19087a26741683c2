// eMNS as the simulation drives them: the scene factory, poses, control points, limits, workspace warnings,
// permanent magnets, the derivative of the gradient and the field grid.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "../temp_folder.hpp"
#include "field_test_util.hpp"
#include "mcrsim/core/error.hpp"
#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/dipole.hpp"
#include "mcrsim/field/emns_factory.hpp"
#include "mcrsim/field/field_grid.hpp"
#include "mcrsim/field/mpem.hpp"
#include "mcrsim/field/permanent_magnets.hpp"

namespace mcrsim {
namespace {

// A scene `emns:` section, the way the scene reader hands it over: `field` already read by the caller.
std::unique_ptr<Emns> emns_from(const std::string& yaml, const std::filesystem::path& dir = ".") {
  const YamlReader root = YamlReader::from_string(yaml, "scene.yaml");
  const YamlReader emns = root.map("emns");
  if (emns.has("field")) emns.vector3("field");
  return make_emns(emns, dir);
}

std::filesystem::path write_dipole_calibration() {
  const auto dir = test::temp_file("field");
  std::filesystem::create_directories(dir / "cal");
  std::ofstream(dir / "cal" / "three.yaml") << R"(
System_Name: ThreeDipoles
Coil_List: [Coil_0, Coil_1, Coil_2]
Coil_0:
  Source_List: [S]
  S: {A_Coeff: ~, B_Coeff: [0.0004], Source_Direction: [1, 0, 0.3], Source_Position: [-0.3, 0.02, 0]}
Coil_1:
  Source_List: [S]
  S: {A_Coeff: ~, B_Coeff: [0.0004], Source_Direction: [0, 1, 0.2], Source_Position: [0.01, -0.3, 0]}
Coil_2:
  Source_List: [S]
  S: {A_Coeff: ~, B_Coeff: [0.0004], Source_Direction: [0.1, 0, 1], Source_Position: [0, 0.03, -0.3]}
Workspace_Dimensions: [[-0.05, 0.05], [-0.05, 0.05], [-0.05, 0.05]]
)";
  return dir;
}

TEST(EmnsFactory, UniformKeepsTheCommandedFieldAndRejectsUnknownKeys) {
  auto e = emns_from("emns: {type: uniform, field: [0, 0.02, 0]}");
  e->command(Eigen::Vector3d(0.01, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_EQ(e->sample(Eigen::Vector3d(1, 2, 3)).b, Eigen::Vector3d(0.01, 0, 0));
  EXPECT_EQ(e->describe(), "uniform");
  EXPECT_THROW(emns_from("emns: {type: uniform, calibraton: x.yaml}"), InputError);
  EXPECT_THROW(emns_from("emns: {type: unifrom}"), InputError);
}

TEST(EmnsFactory, MpemWithPoseSolvesAtTheCentreAndFieldsRotateToTheWorld) {
  const auto dir = write_dipole_calibration();
  // 90 degrees about z, then a shift: model x -> world y.
  const double s = std::sqrt(0.5);
  auto e = emns_from(
      "emns:\n  type: mpem\n  calibration: cal/three.yaml\n  pose: {position: [0.1, 0.2, 0.3], "
      "orientation: [0, 0, " +
          std::to_string(s) + ", " + std::to_string(s) + "]}\n  field: [0, 0.02, 0]\n",
      dir);
  const MpemCalibration cal = MpemCalibration::load((dir / "cal" / "three.yaml").string());
  const Eigen::Matrix3d R = Eigen::Quaterniond(s, 0, 0, s).toRotationMatrix();
  const Eigen::Vector3d t(0.1, 0.2, 0.3);
  const Eigen::Vector3d b_desired(0.004, -0.01, 0.006);
  e->command(b_desired, Eigen::Vector3d(5, 5, 5));  // the magnet position is ignored under control: center
  ASSERT_EQ(e->currents().size(), 3);
  // The default centre is the calibration origin mapped to the world.
  EXPECT_LT((e->sample(t).b - b_desired).norm(), 1e-12 * b_desired.norm());
  const Eigen::Vector3d p_world = t + Eigen::Vector3d(0.02, -0.01, 0.03);
  const FieldSample world = e->sample(p_world);
  const FieldSample local = field_for_currents(cal, R.transpose() * (p_world - t), e->currents());
  EXPECT_LT((world.b - R * local.b).norm(), 1e-15);
  EXPECT_LT((world.gradient - R * local.gradient * R.transpose()).norm(), 1e-13);
  EXPECT_EQ(e->workspace_warnings(), 0);
  e->sample(t + Eigen::Vector3d(0.2, 0, 0));
  EXPECT_EQ(e->workspace_warnings(), 1);
}

TEST(EmnsFactory, MagnetControlSolvesAtTheMagnetAndLimitsAreReported) {
  const auto dir = write_dipole_calibration();
  auto e = emns_from("emns: {type: mpem, calibration: cal/three.yaml, control: magnet, max_current: 1000}", dir);
  const Eigen::Vector3d magnet(0.03, -0.02, 0.01);
  const Eigen::Vector3d b_desired(0.004, 0.01, -0.006);
  e->command(b_desired, magnet);
  EXPECT_LT((e->sample(magnet).b - b_desired).norm(), 1e-12 * b_desired.norm());
  auto limited = emns_from("emns: {type: mpem, calibration: cal/three.yaml, max_current: [1, 1, 1]}", dir);
  auto* driven = dynamic_cast<CurrentDrivenEmns*>(limited.get());
  ASSERT_NE(driven, nullptr);
  driven->command(Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d::Zero());
  EXPECT_TRUE(driven->last_solution().is_saturated());
  EXPECT_LE(driven->currents().cwiseAbs().maxCoeff(), 1.0 + 1e-12);
  EXPECT_GT(driven->last_solution().field_error, 0.0);
  EXPECT_EQ(driven->saturated_commands(), 1);
  EXPECT_THROW(emns_from("emns: {type: mpem, calibration: cal/three.yaml, max_current: [1, 1]}", dir), InputError);
  EXPECT_THROW(emns_from("emns: {type: mpem, calibration: cal/missing.yaml}", dir), InputError);
  EXPECT_THROW(emns_from("emns: {type: mpem, calibration: cal/three.yaml, control: centre}", dir), InputError);
}

// dG/dp of an eMNS against central differences of its own gradient.
void expect_gradient_derivative(const Emns& e, const Eigen::Vector3d& p, double tolerance) {
  const FieldSample s = e.sample(p, true);
  for (int k = 0; k < 3; ++k) {
    const Eigen::Vector3d h = 1e-5 * Eigen::Vector3d::Unit(k);
    const Eigen::Matrix3d ref = (e.sample(p + h).gradient - e.sample(p - h).gradient) / 2e-5;
    EXPECT_LT((s.gradient_derivative[static_cast<std::size_t>(k)] - ref).norm(), tolerance * ref.norm()) << k;
  }
}

TEST(EmnsFactory, GradientDerivativeOfEverySourceMatchesDifferences) {
  const auto dir = write_dipole_calibration();
  auto mpem =
      emns_from("emns: {type: mpem, calibration: cal/three.yaml, pose: {orientation: [0.1, 0.2, 0.3, 0.927362]}}", dir);
  mpem->command(Eigen::Vector3d(0.01, 0.02, 0.0), Eigen::Vector3d::Zero());
  expect_gradient_derivative(*mpem, Eigen::Vector3d(0.01, 0.02, -0.03), 1e-6);
  auto coils = emns_from("emns: {type: coils, system: default}");
  coils->command(Eigen::Vector3d(0.01, 0.02, 0.0), Eigen::Vector3d::Zero());
  expect_gradient_derivative(*coils, Eigen::Vector3d(0.01, 0.02, -0.03), 1e-5);
  auto magnets = emns_from(
      "emns: {type: permanent, magnets: [{pose: {position: [0, 0, -0.2]}, moment: 50}, "
      "{pose: {position: [0.1, 0, -0.2], orientation: [0, 0.7071068, 0, 0.7071068]}, "
      "remanence: 1.4, volume: 1e-4}]}");
  expect_gradient_derivative(*magnets, Eigen::Vector3d(0.01, 0.02, -0.03), 1e-6);
}

TEST(EmnsFactory, PermanentMagnetsAreDipolesWithThePosedMoment) {
  auto e = emns_from(
      "emns: {type: permanent, magnets: [{pose: {position: [0, 0, -0.2], orientation: [0.7071068, 0, 0, "
      "0.7071068]}, remanence: 1.2, volume: 2e-4}]}");
  // Rotated 90 degrees about x: local z -> world -y. |m| = Br V / mu0.
  const double m = 1.2 * 2e-4 / kVacuumPermeability;
  const Eigen::Vector3d b = e->sample(Eigen::Vector3d(0, 0, 0)).b;
  // On the equator of the dipole (r perpendicular to m): b = -mu0 m / (4 pi r^3).
  const Eigen::Vector3d ref =
      -kVacuumPermeability / (4 * std::numbers::pi) * m / std::pow(0.2, 3) * Eigen::Vector3d(0, -1, 0);
  EXPECT_LT((b - ref).norm(), 1e-6 * ref.norm());
  EXPECT_THROW(emns_from("emns: {type: permanent, magnets: [{moment: 1, remanence: 1, volume: 1}]}"), InputError);
}

TEST(EmnsFactory, CoilsFromAListMatchTheWindingModel) {
  auto e = emns_from(
      "emns: {type: coils, coils: [{position: [0, 0, -0.3], axis: [0, 0, 1], radius: 0.05, length: 0.1, "
      "turns: 400, core_gain: 2, max_current: 20}], max_current: 10}");
  auto* driven = dynamic_cast<CurrentDrivenEmns*>(e.get());
  ASSERT_NE(driven, nullptr);
  EXPECT_EQ(driven->settings().max_current[0], 10.0);  // the section's limit overrides the coil's
  driven->set_currents(Eigen::VectorXd::Constant(1, 3.0));
  Winding w;
  w.center = Eigen::Vector3d(0, 0, -0.3);
  w.radius = 0.05;
  w.length = 0.1;
  w.turns = 400;
  w.core_gain = 2;
  Eigen::Vector3d b;
  Eigen::Matrix3d G;
  const Eigen::Vector3d p(0.01, 0.02, 0.0);
  winding_field(w, p, b, G);
  EXPECT_LT((e->sample(p).b - 3.0 * b).norm(), 1e-15);
  // A coil without a limit next to one with a limit: only the limited coil is held.
  auto mixed = emns_from(
      "emns: {type: coils, coils: [{position: [0, 0, -0.3], axis: [0, 0, 1], radius: 0.05, "
      "max_current: 1}, {position: [0, -0.3, 0], axis: [0, 1, 0], radius: 0.05}], saturation: clip}");
  mixed->command(Eigen::Vector3d(0, 0.001, 0.001), Eigen::Vector3d::Zero());
  EXPECT_LE(std::abs(mixed->currents()[0]), 1.0 + 1e-12);
  EXPECT_GT(std::abs(mixed->currents()[1]), 1.0);
  EXPECT_THROW(emns_from("emns: {type: coils, coils: [{position: [0, 0, 0], axis: [0, 0, 0], radius: 0.05}]}"),
               InputError);
  EXPECT_THROW(emns_from("emns: {type: coils, system: large}"), InputError);
}

TEST(FieldGrid, SamplesAPlaneWithXFastest) {
  auto e = emns_from("emns: {type: coils, system: default}");
  e->command(Eigen::Vector3d(0, 0.02, 0), Eigen::Vector3d::Zero());
  const auto grid = sample_field_grid(*e, Eigen::Vector3d(-0.05, -0.05, 0), Eigen::Vector3d(0.05, 0.05, 0), {3, 2, 1});
  ASSERT_EQ(grid.size(), 6u);
  EXPECT_EQ(grid[1].position, Eigen::Vector3d(0, -0.05, 0));
  EXPECT_EQ(grid[3].position, Eigen::Vector3d(-0.05, 0.05, 0));
  EXPECT_EQ(grid[4].b, e->sample(grid[4].position).b);
}

}  // namespace
}  // namespace mcrsim
