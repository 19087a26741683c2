// Field-and-gradient control of a coil-driven eMNS: the 8-component inverse at the control point, force commands on
// the distal magnet, the minimum-norm allocation of a redundant system within its limits, the two saturation
// policies, control at a magnet outside the workspace, and the Navion calibration's currents for 20 mT at p0 against
// the reference library's matrix.
#include <gtest/gtest.h>

#include <Eigen/QR>
#include <Eigen/SVD>
#include <algorithm>
#include <cstdio>
#include <stdexcept>
#include <vector>

#include "field_test_util.hpp"
#include "mcrsim/core/numeric_csv.hpp"
#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/current_driven_emns.hpp"
#include "mcrsim/field/currents.hpp"
#include "mcrsim/field/mpem.hpp"
#include "mcrsim/field/uniform_field.hpp"

namespace mcrsim {
namespace {

std::shared_ptr<const ActuationModel> eight_coils() { return std::make_shared<const CoilSystem>(eight_coil_system()); }

EmnsSettings rotated_settings() {
  EmnsSettings s;
  s.pose.position = Eigen::Vector3d(0.01, -0.02, 0.03);
  s.pose.orientation = Eigen::Quaterniond(0.9, 0.1, -0.3, 0.2).normalized();
  s.center = s.pose.position;
  return s;
}

TEST(EightCoilSystem, FieldAndGradientHaveFullRankAtTheCentre) {
  const CoilSystem system = eight_coil_system();
  FieldActuation A;
  GradientActuation G;
  actuation(system, Eigen::Vector3d::Zero(), A, G);
  Eigen::MatrixXd M(8, 8);
  M << A, 0.01 * G;  // gradient rows in the units of the field rows (1 T/m ~ 10 mT)
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  const double condition = svd.singularValues()(0) / svd.singularValues()(7);
  std::printf("eight-coil [A; 0.01 G5] at p0: condition number %.1f\n", condition);
  EXPECT_LT(condition, 50.0);
  // 20 mT in every axis direction with the minimum-norm currents stays inside the 30 A limits.
  for (int k = 0; k < 3; ++k) {
    const CurrentSolution s = currents_for_field(A, 0.02 * Eigen::Vector3d::Unit(k), system.max_current());
    EXPECT_FALSE(s.is_saturated()) << k;
  }
}

TEST(FieldControl, FieldAndGradientCommandIsMetExactlyAtTheControlPoint) {
  CurrentDrivenEmns emns(eight_coils(), rotated_settings());
  FieldCommand c;
  c.field = Eigen::Vector3d(0.01, -0.004, 0.008);
  PackedGradient g;
  g << 0.12, -0.05, 0.08, -0.2, 0.03;  // T/m, world frame
  c.gradient = g;
  emns.command(c);
  const FieldSample s = emns.sample(rotated_settings().center);
  EXPECT_LT((s.b - c.field).norm(), 1e-9 * c.field.norm());
  EXPECT_LT((pack_gradient(s.gradient) - g).norm(), 1e-9 * g.norm());
  EXPECT_FALSE(emns.last_report().saturated);
}

TEST(FieldControl, ForceCommandPullsTheMagnetWithTheCommandedForce) {
  EmnsSettings settings = rotated_settings();
  settings.control = ControlPoint::magnet;
  CurrentDrivenEmns emns(eight_coils(), settings);
  FieldCommand c;
  c.field = Eigen::Vector3d(0.0, 0.015, 0.005);
  c.force = Eigen::Vector3d(2e-4, -1e-4, 3e-4);  // N
  c.magnet_position = Eigen::Vector3d(0.02, 0.01, -0.01);
  c.magnet_moment = Eigen::Vector3d(1e-3, 3e-3, -2e-3);  // A m^2
  emns.command(c);
  const FieldSample s = emns.sample(c.magnet_position);
  // F = grad(m . b) = G^T m for a curl-free field.
  const Eigen::Vector3d force = s.gradient.transpose() * c.magnet_moment;
  EXPECT_LT((s.b - c.field).norm(), 1e-9 * c.field.norm());
  EXPECT_LT((force - *c.force).norm(), 1e-9 * c.force->norm());
}

TEST(FieldControl, IdealUniformFieldRefusesGradientCommands) {
  UniformField uniform;
  FieldCommand c;
  c.gradient = PackedGradient::Zero();
  EXPECT_THROW(uniform.command(c), std::invalid_argument);
  EXPECT_FALSE(uniform.takes_gradient_commands());
}

TEST(FieldControl, MinimumNormAllocationMeetsTheFieldWithinTheLimitsWithTheLeastCurrent) {
  const CoilSystem system = eight_coil_system();
  FieldActuation A;
  field_actuation(system, Eigen::Vector3d::Zero(), A);
  const Eigen::Vector3d b(0.012, -0.007, 0.025);  // off the system's symmetry planes
  const Eigen::VectorXd free = currents_for_field(A, b).currents;
  // Limits that the pseudo-inverse breaks on its largest coil only.
  Eigen::Index worst = 0;
  const double peak = free.cwiseAbs().maxCoeff(&worst);
  Eigen::VectorXd second = free.cwiseAbs();
  second[worst] = 0.0;
  const double limit = 0.5 * (peak + second.maxCoeff());
  const Eigen::VectorXd limits = Eigen::VectorXd::Constant(8, limit);

  const CurrentSolution scaled = currents_for_field(A, b, limits, SaturationPolicy::scale);
  EXPECT_TRUE(scaled.is_saturated());
  EXPECT_GT(scaled.field_error, 0.01 * b.norm());
  const CurrentSolution least = currents_for_field(A, b, limits, SaturationPolicy::scale, Allocation::minimum_norm);
  EXPECT_FALSE(least.is_saturated());  // the redundant system still makes the field exactly
  EXPECT_LT(least.field_error, 1e-12 * b.norm());
  EXPECT_LE(least.currents.cwiseAbs().maxCoeff(), limit * (1 + 1e-12));
  // Its optimality, in closed form: with the coils at their limits fixed, the others are the minimum-norm solution
  // of what remains.
  ASSERT_FALSE(least.at_limit.empty());
  Eigen::MatrixXd rest(3, 8 - static_cast<Eigen::Index>(least.at_limit.size()));
  Eigen::Vector3d remaining = b;
  std::vector<Eigen::Index> free_coils;
  for (Eigen::Index j = 0; j < 8; ++j) {
    if (std::find(least.at_limit.begin(), least.at_limit.end(), j) != least.at_limit.end()) {
      remaining -= A.col(j) * least.currents[j];
    } else {
      rest.col(static_cast<Eigen::Index>(free_coils.size())) = A.col(j);
      free_coils.push_back(j);
    }
  }
  const Eigen::VectorXd x = rest.completeOrthogonalDecomposition().solve(remaining);
  for (std::size_t f = 0; f < free_coils.size(); ++f) {
    EXPECT_NEAR(least.currents[free_coils[f]], x[static_cast<Eigen::Index>(f)], 1e-9 * limit) << free_coils[f];
  }
  // Below the limits it is the pseudo-inverse.
  const CurrentSolution unlimited = currents_for_field(A, b, Eigen::VectorXd::Constant(8, 2 * peak),
                                                       SaturationPolicy::scale, Allocation::minimum_norm);
  EXPECT_LT((unlimited.currents - free).norm(), 1e-12 * free.norm());
  // A field beyond every allocation falls back to the saturation policy.
  const CurrentSolution beyond =
      currents_for_field(A, 10.0 * b, limits, SaturationPolicy::scale, Allocation::minimum_norm);
  EXPECT_TRUE(beyond.is_saturated());
  EXPECT_NEAR(beyond.achieved.normalized().dot(b.normalized()), 1.0, 1e-12);
}

TEST(FieldControl, SaturationKeepsTheDirectionOrTheBestFieldAsChosen) {
  // The default three-coil system asked for 60 mT at p0: beyond its 50 A limits.
  const CoilSystem system = default_three_coil_system();
  FieldActuation A;
  field_actuation(system, Eigen::Vector3d::Zero(), A);
  const Eigen::Vector3d b = 0.06 * Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const CurrentSolution scale = currents_for_field(A, b, system.max_current(), SaturationPolicy::scale);
  const CurrentSolution clip = currents_for_field(A, b, system.max_current(), SaturationPolicy::clip);
  ASSERT_TRUE(scale.is_saturated());
  ASSERT_TRUE(clip.is_saturated());
  // scale: the direction is kept, the magnitude lost; clip: the nearest field the limits allow, so a smaller error
  // and (here) a turned direction.
  EXPECT_NEAR(scale.achieved.normalized().dot(b.normalized()), 1.0, 1e-12);
  EXPECT_LT(clip.field_error, scale.field_error);
  EXPECT_LT(clip.achieved.normalized().dot(b.normalized()), 1.0 - 1e-6);
  EXPECT_LE(clip.currents.cwiseAbs().maxCoeff(), 50.0 * (1 + 1e-12));
  EXPECT_NEAR(scale.field_error, (A * scale.currents - b).norm(), 1e-15);
}

TEST(FieldControl, MagnetOutsideTheWorkspaceIsSolvedAtItsNearestPoint) {
  EmnsSettings settings;
  settings.control = ControlPoint::magnet;
  CurrentDrivenEmns emns(std::make_shared<const CoilSystem>(default_three_coil_system()), settings);
  const Eigen::Vector3d outside(0.15, 0.02, -0.01);  // the workspace is the 200 mm cube about p0
  const Eigen::Vector3d b(0.0, 0.01, 0.01);
  emns.command(b, outside);
  EXPECT_TRUE(emns.last_report().outside_workspace);
  EXPECT_FALSE(emns.in_workspace(outside));
  const Eigen::Vector3d nearest(0.1, 0.02, -0.01);
  EXPECT_LT((emns.sample(nearest).b - b).norm(), 1e-12 * b.norm());
  EXPECT_EQ(emns.describe_workspace(), "x -0.1..0.1 m, y -0.1..0.1 m, z -0.1..0.1 m in the eMNS frame");
  emns.command(b, Eigen::Vector3d(0.05, 0, 0));
  EXPECT_FALSE(emns.last_report().outside_workspace);
}

TEST(FieldControl, NavionCurrentsForTwentyMilliteslaAtP0MatchTheReferenceMatrix) {
  const std::string calibration = test::navion_file("Navion_2_Calibration_24-02-2020.yaml");
  const std::string golden = test::navion_file("mpem_golden_public.csv");
  if (!test::have_file(calibration) || !test::have_file(golden)) {
    GTEST_SKIP() << "../shared/data/navion is absent: the Navion calibration test needs it";
  }
  // The reference library's A at p0 (point_id 0 = the origin), and its pseudo-inverse solution (SVD).
  const NumericCsv csv = read_numeric_csv(golden, {.allow_empty_cells = true});
  Eigen::Matrix3d A_ref;
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      char name[8];
      std::snprintf(name, sizeof name, "A%d%d", i, j);
      A_ref(i, j) = csv.values(0, csv.require(name, "the actuation matrix"));
    }
  }
  ASSERT_EQ(csv.values(0, csv.require("x", "")), 0.0);
  CurrentDrivenEmns emns(std::make_shared<const MpemCalibration>(MpemCalibration::load(calibration)), EmnsSettings{});
  const std::vector<Eigen::Vector3d> fields{Eigen::Vector3d(0.02, 0, 0), Eigen::Vector3d(0, 0.02, 0),
                                            Eigen::Vector3d(0, 0, 0.02)};
  for (const Eigen::Vector3d& b : fields) {
    emns.command(b, Eigen::Vector3d::Zero());
    const Eigen::Vector3d reference =
        Eigen::JacobiSVD<Eigen::Matrix3d>(A_ref, Eigen::ComputeFullU | Eigen::ComputeFullV).solve(b);
    EXPECT_LT((emns.currents() - reference).norm(), 1e-10 * reference.norm()) << b.transpose();
    std::printf("Navion, %s mT at p0: currents [%.6f, %.6f, %.6f] A\n",
                b.x() != 0 ? "x 20" : (b.y() != 0 ? "y 20" : "z 20"), emns.currents()[0], emns.currents()[1],
                emns.currents()[2]);
  }
}

}  // namespace
}  // namespace mcrsim
