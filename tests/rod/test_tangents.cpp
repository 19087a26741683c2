// Exact tangents against central finite differences: elastic element, magnetic torque and force, gravity,
// and the whole backward-Euler Newton matrix (inertia and damping included); the element kernel against its
// plain twin.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>

#include "mcrsim/core/so3.hpp"
#include "mcrsim/rod/forces/cosserat_element.hpp"
#include "mcrsim/rod/forces/cosserat_element_reference.hpp"
#include "mcrsim/rod/forces/magnetic_dipole.hpp"
#include "rod_fixtures.hpp"

namespace mcrsim {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;

Quaterniond random_rotation(std::mt19937& rng, double angle) {
  std::normal_distribution<double> g(0.0, 1.0);
  return so3::exp(Vector3d(g(rng), g(rng), g(rng)).normalized() * angle);
}

// Perturbs node pose coordinate k (0..2: position, 3..5: body rotation) by eps.
void perturb(Vector3d& x, Quaterniond& q, int k, double eps) {
  if (k < 3) {
    x[k] += eps;
  } else {
    Vector3d d = Vector3d::Zero();
    d[k - 3] = eps;
    q = (q * so3::exp(d)).normalized();
  }
}

struct ElementCase {
  Vector3d xa, xb;
  Quaterniond qa, qb;
  ElementProperties props;
};

ElementCase random_element(std::mt19937& rng, double bend) {
  Rod rod = discretize({test::tube_segment(0.01, 1)}, {});
  ElementCase c;
  c.props = rod.elements[0];
  c.qa = random_rotation(rng, 1.0);
  c.qb = c.qa * random_rotation(rng, bend);
  std::normal_distribution<double> g(0.0, 1.0);
  c.xa = Vector3d(g(rng), g(rng), g(rng)) * 1e-3;
  // a chord near the rest length with stretch and shear of a few percent
  c.xb = c.xa + c.qa * (Vector3d(0.01, 0, 0) + Vector3d(g(rng), g(rng), g(rng)) * 3e-4);
  return c;
}

TEST(CosseratElement, GradientMatchesEnergyDifferences) {
  std::mt19937 rng(7);
  for (double bend : {1e-6, 0.1, 0.8, 2.0}) {
    ElementCase c = random_element(rng, bend);
    const ElementForces f = cosserat_element(c.xa, c.qa, c.xb, c.qb, c.props, Tangent::none);
    const double scale = f.gradient_a.cwiseAbs().maxCoeff() + f.gradient_b.cwiseAbs().maxCoeff();
    for (int node = 0; node < 2; ++node) {
      for (int k = 0; k < 6; ++k) {
        const double eps = k < 3 ? 1e-8 : 1e-6;
        ElementCase p = c, m = c;
        perturb(node == 0 ? p.xa : p.xb, node == 0 ? p.qa : p.qb, k, eps);
        perturb(node == 0 ? m.xa : m.xb, node == 0 ? m.qa : m.qb, k, -eps);
        const double fd = (cosserat_element(p.xa, p.qa, p.xb, p.qb, c.props, Tangent::none).energy -
                           cosserat_element(m.xa, m.qa, m.xb, m.qb, c.props, Tangent::none).energy) /
                          (2 * eps);
        const double analytic = node == 0 ? f.gradient_a[k] : f.gradient_b[k];
        EXPECT_NEAR(analytic, fd, 1e-6 * scale) << "bend " << bend << " node " << node << " dof " << k;
      }
    }
  }
}

// Bending and stretch-shear stiffness differ by ~1e8, so each part is checked alone as well as together.
class CosseratTangent : public ::testing::TestWithParam<int> {};

TEST_P(CosseratTangent, MatchesGradientDifferences) {
  std::mt19937 rng(11);
  for (double bend : {1e-7, 0.03, 0.5, 1.5, 2.8}) {
    ElementCase c = random_element(rng, bend);
    if (GetParam() == 1) c.props.stretch_shear_stiffness.setZero();
    if (GetParam() == 2) c.props.bend_twist_stiffness.setZero();
    const ElementForces f = cosserat_element(c.xa, c.qa, c.xb, c.qb, c.props, Tangent::full);
    Eigen::Matrix<double, 12, 12> T;
    T << f.tangent_aa, f.tangent_ab, f.tangent_ba, f.tangent_bb;
    Eigen::Matrix<double, 12, 12> fd;
    for (int node = 0; node < 2; ++node) {
      for (int k = 0; k < 6; ++k) {
        const double eps = k < 3 ? 1e-9 : 1e-7;
        ElementCase p = c, m = c;
        perturb(node == 0 ? p.xa : p.xb, node == 0 ? p.qa : p.qb, k, eps);
        perturb(node == 0 ? m.xa : m.xb, node == 0 ? m.qa : m.qb, k, -eps);
        const ElementForces fp = cosserat_element(p.xa, p.qa, p.xb, p.qb, c.props, Tangent::none);
        const ElementForces fm = cosserat_element(m.xa, m.qa, m.xb, m.qb, c.props, Tangent::none);
        Eigen::Matrix<double, 12, 1> gp, gm;
        gp << fp.gradient_a, fp.gradient_b;
        gm << fm.gradient_a, fm.gradient_b;
        fd.col(6 * node + k) = (gp - gm) / (2 * eps);
      }
    }
    // Compare block by block with the scale of each block type (forces vs torques, per metre vs per radian).
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) {
        const Eigen::Matrix3d a = T.block<3, 3>(3 * i, 3 * j);
        const Eigen::Matrix3d b = fd.block<3, 3>(3 * i, 3 * j);
        const double scale = std::max(T.block<3, 12>(3 * i, 0).cwiseAbs().maxCoeff(), 1e-300);
        EXPECT_LT((a - b).cwiseAbs().maxCoeff(), 2e-5 * scale)
            << "bend " << bend << " block " << i << "," << j << "\nanalytic\n"
            << a << "\nfd\n"
            << b;
      }
  }
}

INSTANTIATE_TEST_SUITE_P(Parts, CosseratTangent, ::testing::Values(0, 1, 2));

// The relative rotation of the element and inertia kernels (series below 0.1 rad, without a square root there)
// against so3::log and the closed-form log-Jacobian coefficients, across the series' bounds and up to near pi.
TEST(RelativeRotation, MatchesLogAndCoefficientsAtEveryAngle) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.5, 0.8).normalized();
  const Eigen::Quaterniond qa(Eigen::AngleAxisd(0.7, Eigen::Vector3d(0.1, 0.9, -0.4).normalized()));
  for (double theta : {0.0, 1e-9, 1e-5, 0.01, 0.049, 0.051, 0.09, 0.0999, 0.1001, 0.3, 1.0, 2.0, 3.1}) {
    const Eigen::Quaterniond qb = qa * Eigen::Quaterniond(Eigen::AngleAxisd(theta, axis));
    const RelativeRotation r = relative_rotation(qa, qb);
    const Eigen::Vector3d reference = so3::log(qa.conjugate() * qb);
    EXPECT_LT((r.psi - reference).norm(), 1e-15 + 1e-14 * theta) << "theta " << theta;
    EXPECT_NEAR(r.psi.norm(), theta, 1e-13) << "theta " << theta;
    // Below 0.05 both are the same series. Above, two closed forms: that of dc/theta cancels terms of order
    // theta^-3 (about 7 digits at 0.05, so 1e-8 of it is rounding in either).
    const so3::LogJacobianCoefficients c = so3::log_jacobian_coefficients(r.psi.norm());
    const double tolerance = theta < 0.05 ? 1e-15 : theta < 0.5 ? 1e-7 : 1e-10;
    EXPECT_NEAR(r.coef.c, c.c, tolerance * std::abs(c.c)) << "theta " << theta;
    EXPECT_NEAR(r.coef.dc_over_theta, c.dc_over_theta, tolerance * std::abs(c.dc_over_theta)) << "theta " << theta;
    EXPECT_EQ(relative_rotation(qa, qb, false).psi, r.psi);
  }
}

TEST(CosseratElement, RigidMotionCarriesNoEnergy) {
  std::mt19937 rng(3);
  ElementCase c = random_element(rng, 0.0);
  c.qb = c.qa;
  c.xb = c.xa + c.qa * Vector3d(c.props.rest_length, 0, 0);
  const ElementForces f = cosserat_element(c.xa, c.qa, c.xb, c.qb, c.props, Tangent::none);
  EXPECT_NEAR(f.energy, 0.0, 1e-20);
  EXPECT_LT(f.gradient_a.norm() + f.gradient_b.norm(), 1e-9);
}

// Central differences (step 1e-7) of a dipole's energy and wrench along degree of freedom k of its node.
struct DipoleDifference {
  double energy = 0.0;
  Vector6d wrench = Vector6d::Zero();
};
DipoleDifference dipole_difference(const NodeDipole& d, const Vector3d& x0, const Quaterniond& q0,
                                   const MagneticField& field, int k) {
  const double eps = 1e-7;
  Vector3d xp = x0, xm = x0;
  Quaterniond qp = q0, qm = q0;
  perturb(xp, qp, k, eps);
  perturb(xm, qm, k, -eps);
  const DipoleWrench wp = dipole_wrench(d, xp, qp, field, false);
  const DipoleWrench wm = dipole_wrench(d, xm, qm, field, false);
  return {(wp.energy - wm.energy) / (2 * eps), (wp.wrench - wm.wrench) / (2 * eps)};
}

TEST(MagneticDipole, WrenchIsMinusEnergyGradientAndJacobianIsExact) {
  test::QuadraticField field;
  std::mt19937 rng(5);
  NodeDipole d{0, Vector3d(0.002, 0.0, 0.0), Vector3d(0.01, 0.002, -0.004)};
  const Vector3d x0(0.01, -0.02, 0.03);
  const Quaterniond q0 = random_rotation(rng, 0.7);
  const DipoleWrench w = dipole_wrench(d, x0, q0, field, true);
  for (int k = 0; k < 6; ++k) {
    const DipoleDifference fd = dipole_difference(d, x0, q0, field, k);
    EXPECT_NEAR(w.wrench[k], -fd.energy, 1e-8 * w.wrench.cwiseAbs().maxCoeff()) << "dof " << k;
    EXPECT_LT((w.jacobian.col(k) - fd.wrench).cwiseAbs().maxCoeff(), 1e-6 * w.jacobian.cwiseAbs().maxCoeff())
        << "dof " << k << "\n"
        << w.jacobian.col(k).transpose() << "\n"
        << fd.wrench.transpose();
  }
}

// The paper's torque-only model: no force, and the torque's exact Jacobian (b still varies with the position).
TEST(MagneticDipole, TorqueOnlyDipoleHasNoForceAndAnExactJacobian) {
  test::QuadraticField field;
  std::mt19937 rng(6);
  NodeDipole d{0, Vector3d(0.002, 0.0, 0.0), Vector3d(0.01, 0.002, -0.004), false};
  NodeDipole full = d;
  full.gradient_force = true;
  const Vector3d x0(0.01, -0.02, 0.03);
  const Quaterniond q0 = random_rotation(rng, 0.7);
  const DipoleWrench w = dipole_wrench(d, x0, q0, field, true);
  EXPECT_EQ(w.wrench.head<3>().norm(), 0.0);
  // The torque is m_b x R^T b(p) alone: the full model's torque less its force's moment about the node.
  const DipoleWrench f = dipole_wrench(full, x0, q0, field, false);
  const Vector3d torque = f.wrench.tail<3>() - d.offset.cross(q0.conjugate() * Vector3d(f.wrench.head<3>()));
  EXPECT_LT((w.wrench.tail<3>() - torque).norm(), 1e-14 * torque.norm());
  for (int k = 0; k < 6; ++k) {
    const Vector6d col = dipole_difference(d, x0, q0, field, k).wrench;
    EXPECT_LT((w.jacobian.col(k) - col).cwiseAbs().maxCoeff(), 1e-6 * w.jacobian.cwiseAbs().maxCoeff()) << k;
  }
}

TEST(MagneticDipole, UniformFieldGivesPureCouple) {
  UniformField field(Vector3d(0.0, 0.02, 0.0));
  NodeDipole d{0, Vector3d::Zero(), Vector3d(0.05, 0, 0)};
  const DipoleWrench w = dipole_wrench(d, Vector3d::Zero(), Quaterniond::Identity(), field, false);
  EXPECT_EQ(w.wrench.head<3>().norm(), 0.0);
  // m x b = 0.05 x 0.02 about +z
  EXPECT_NEAR(w.wrench[5], 0.05 * 0.02, 1e-15);
}

// The assembled Newton matrix of a whole step (elastic, inertia, Rayleigh damping, magnets with gradient
// forces, gravity) is the derivative of the assembled residual.
TEST(BackwardEuler, NewtonMatrixMatchesResidualDifferences) {
  test::QuadraticField field;
  SegmentSpec prox = test::tube_segment(0.05, 4, 600e6);
  SegmentSpec dist = test::tube_segment(0.03, 3);
  dist.magnetization = 2e4;
  MagnetSpec magnet{0.0, 4e-3, 1.33e-3, 0.86e-3, 1.45};
  const Rod rod = discretize({prox, dist}, {magnet});
  StepperSettings settings;
  settings.rayleigh_mass = 0.7;
  settings.rayleigh_stiffness = 0.02;
  settings.gravity = Vector3d(0, -9.81, 0);
  BackwardEulerStepper stepper(rod, settings);

  std::mt19937 rng(9);
  std::normal_distribution<double> g(0.0, 1.0);
  RodState start = straight_state(rod, Pose{});
  for (int i = 0; i < start.nodes(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    start.velocity[u] = Vector3d(g(rng), g(rng), g(rng)) * 0.01;
    start.angular_velocity[u] = Vector3d(g(rng), g(rng), g(rng)) * 0.3;
  }
  RodState trial = start;
  for (int i = 0; i < trial.nodes(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    trial.position[u] += Vector3d(g(rng), g(rng), g(rng)) * 2e-4;
    trial.orientation[u] = (trial.orientation[u] * so3::exp(Vector3d(g(rng), g(rng), g(rng)) * 0.05)).normalized();
  }
  const double dt = 0.01;
  StepLoads loads;
  std::vector<Vector6d> r0, rp, rm;
  BlockTridiagonal A, scratch;
  A.resize(rod.nodes());
  scratch.resize(rod.nodes());
  stepper.assemble(start, trial, dt, field, loads, true, r0, A);
  for (int node = 0; node < rod.nodes(); ++node) {
    for (int k = 0; k < 6; ++k) {
      const double eps = k < 3 ? 1e-9 : 1e-7;
      RodState p = trial, m = trial;
      const auto u = static_cast<std::size_t>(node);
      perturb(p.position[u], p.orientation[u], k, eps);
      perturb(m.position[u], m.orientation[u], k, -eps);
      stepper.assemble(start, p, dt, field, loads, false, rp, scratch);
      stepper.assemble(start, m, dt, field, loads, false, rm, scratch);
      for (int row = std::max(0, node - 1); row <= std::min(rod.nodes() - 1, node + 1); ++row) {
        const auto ur = static_cast<std::size_t>(row);
        const Vector6d fd = (rp[ur] - rm[ur]) / (2 * eps);
        const Matrix6d& block = row == node ? A.diag(row) : (row < node ? A.upper(row) : A.lower(row));
        const double scale = std::max(A.diag(row).cwiseAbs().maxCoeff(), 1e-300);
        EXPECT_LT((block.col(k) - fd).cwiseAbs().maxCoeff(), 1e-5 * scale)
            << "row " << row << " node " << node << " dof " << k << "\n"
            << block.col(k).transpose() << "\n"
            << fd.transpose();
      }
    }
  }
}

// The four-lane kernel against its plain Eigen twin (cosserat_element_reference.hpp) across random states, its
// blocks accumulated onto filled ones and written over them (ElementBlocks::overwrite: the (a,a) block is still
// added to). Energy, gradient and both tangents agree to rounding (measured 4e-15, 7e-15, 1.2e-13 of their scales:
// the tangent's geometric part is a sum of a dozen 3x3 products, each rounded).
TEST(CosseratElement, KernelMatchesThePlainReference) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> log_bend(-7.0, std::log10(3.0));
  for (int k = 0; k < 200; ++k) {
    const double bend = std::pow(10.0, log_bend(rng));  // 1e-7 .. 3 rad: the series and the closed forms
    const ElementCase c = random_element(rng, bend);
    const ElementForces ref_full = cosserat_element_reference(c.xa, c.qa, c.xb, c.qb, c.props, Tangent::full);
    const ElementForces ref_material = cosserat_element_reference(c.xa, c.qa, c.xb, c.qb, c.props, Tangent::material);
    for (const bool overwrite : {false, true}) {
      Matrix6d f[4], m[4];
      for (int b = 0; b < 4; ++b) {
        f[b].setConstant(1.0);
        m[b].setConstant(-1.0);
      }
      Vector6d ga = Vector6d::Constant(2.0), gb = Vector6d::Constant(3.0);
      const ElementBlocks fb{&f[0], &f[1], &f[2], &f[3], overwrite}, mb{&m[0], &m[1], &m[2], &m[3], overwrite};
      const double energy = add_cosserat_element(c.xa, c.qa, c.xb, c.qb, c.props, ga, gb, &fb, &mb);
      EXPECT_NEAR(energy, ref_full.energy, 2e-13 * std::abs(ref_full.energy)) << "bend " << bend;
      const double gscale =
          std::max(ref_full.gradient_a.cwiseAbs().maxCoeff(), ref_full.gradient_b.cwiseAbs().maxCoeff());
      EXPECT_LT((ga - Vector6d::Constant(2.0) - ref_full.gradient_a).cwiseAbs().maxCoeff(), 2e-13 * gscale);
      EXPECT_LT((gb - Vector6d::Constant(3.0) - ref_full.gradient_b).cwiseAbs().maxCoeff(), 2e-13 * gscale);
      const Matrix6d* rf[4] = {&ref_full.tangent_aa, &ref_full.tangent_ab, &ref_full.tangent_ba, &ref_full.tangent_bb};
      const Matrix6d* rm[4] = {&ref_material.tangent_aa, &ref_material.tangent_ab, &ref_material.tangent_ba,
                               &ref_material.tangent_bb};
      for (int b = 0; b < 4; ++b) {
        const bool written = overwrite && b > 0;
        const Matrix6d f_added = written ? f[b] : Matrix6d(f[b] - Matrix6d::Constant(1.0));
        const Matrix6d m_added = written ? m[b] : Matrix6d(m[b] + Matrix6d::Constant(1.0));
        // Each 3x3 block row against its own scale: forces and torques differ by orders of magnitude.
        for (int r = 0; r < 2; ++r) {
          const double fs = rf[b]->middleRows<3>(3 * r).cwiseAbs().maxCoeff() + 1e-300;
          const double ms = rm[b]->middleRows<3>(3 * r).cwiseAbs().maxCoeff() + 1e-300;
          EXPECT_LT((f_added - *rf[b]).middleRows<3>(3 * r).cwiseAbs().maxCoeff(), 3e-13 * fs)
              << "bend " << bend << " block " << b << " rows " << r << " overwrite " << overwrite;
          EXPECT_LT((m_added - *rm[b]).middleRows<3>(3 * r).cwiseAbs().maxCoeff(), 3e-13 * ms)
              << "bend " << bend << " block " << b << " rows " << r << " overwrite " << overwrite;
        }
      }
    }
  }
}

// After a step the stepper's factorised Newton matrix (the contact compliance) is the one of the converged
// state: it solves like a matrix assembled and factorised there, and the residual there is at the tolerance.
TEST(BackwardEuler, NewtonMatrixAfterAStepIsTheConvergedOne) {
  MagnetSpec magnet{0.0, 4e-3, 1.33e-3, 0.86e-3, 1.45};
  const Rod rod = discretize({test::tube_segment(0.1, 10, 600e6), test::tube_segment(0.03, 4)}, {magnet});
  BackwardEulerStepper stepper(rod, StepperSettings{});
  UniformField field;
  RodState state = straight_state(rod, Pose{});
  const StepLoads loads = test::clamp_at(Pose{});
  for (int k = 0; k < 20; ++k) {
    field.command(0.02 * Vector3d(std::cos(0.3 * k), std::sin(0.3 * k), 0.0), Vector3d::Zero());
    const RodState start = state;
    stepper.step(state, 0.02, field, loads);
    std::vector<Vector6d> residual;
    BlockTridiagonal fresh;
    fresh.resize(rod.nodes());
    stepper.assemble(start, state, 0.02, field, loads, false, residual, fresh);
    ASSERT_TRUE(fresh.factor());
    std::vector<Vector6d> x(residual.size()), y(residual.size());
    for (std::size_t i = 0; i < x.size(); ++i) x[i] = Vector6d::Constant(1e-3 * static_cast<double>(i + 1));
    y = x;
    stepper.newton_matrix().solve(x);
    fresh.solve(y);
    double diff = 0.0, size = 0.0;
    for (std::size_t i = 0; i < x.size(); ++i) {
      diff = std::max(diff, (x[i] - y[i]).cwiseAbs().maxCoeff());
      size = std::max(size, y[i].cwiseAbs().maxCoeff());
    }
    EXPECT_LT(diff, 1e-4 * size) << "step " << k;
    // The Newton correction left at the converged state is below the tolerance (1e-6 element lengths).
    std::vector<Vector6d> correction(residual.size());
    for (std::size_t i = 0; i < residual.size(); ++i)
      correction[i] = i == 0 ? Vector6d::Zero() : Vector6d(-residual[i]);
    fresh.solve(correction);
    double largest = 0.0;
    const double element = rod.total_length() / static_cast<double>(rod.elements.size());
    for (const Vector6d& d : correction)
      largest = std::max({largest, d.head<3>().norm() / element, d.tail<3>().norm()});
    EXPECT_LT(largest, 1e-6) << "step " << k;
  }
}

}  // namespace
}  // namespace mcrsim
