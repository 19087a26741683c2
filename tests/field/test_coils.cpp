// Coils from geometry: loops and finite solenoids against closed forms, the dipole limit, an independent
// quadrature, and the Maxwell constraints on the gradient; the shipped three-coil system's reach.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <random>

#include "field_test_util.hpp"
#include "mcrsim/field/coils.hpp"
#include "mcrsim/field/currents.hpp"
#include "mcrsim/field/dipole.hpp"
#include "mcrsim/field/elliptic.hpp"

namespace mcrsim {
namespace {

constexpr double mu0 = kVacuumPermeability;

TEST(Elliptic, BulirschCelMatchesHighPrecisionValues) {
  // mpmath at 30 digits: ellipk(m), ellipe(m) with m = 0.999^2, ellippi(0.8, 0.25). Forming kc = sqrt(1 - k^2)
  // in double already costs ~1e-14 relative near k = 1.
  const double k = 0.999, kc = std::sqrt(1 - k * k);
  EXPECT_NEAR(bulirsch_cel(kc, 1, 1, 1), 4.49559639584214372787783751405, 1e-13 * 4.5);
  EXPECT_NEAR(bulirsch_cel(kc, 1, 1, kc * kc), 1.00399440996550782077695779985, 1e-15);
  EXPECT_NEAR(bulirsch_cel(std::sqrt(0.75), 1 - 0.8, 1, 1), 3.875070188810807020625954639, 1e-15 * 3.9);
}

TEST(Elliptic, BulirschCelReducesToTheStandardIntegrals) {
  for (double k : {0.0, 0.1, 0.5, 0.9, 0.999}) {
    const double kc = std::sqrt(1 - k * k);
    EXPECT_NEAR(bulirsch_cel(kc, 1, 1, 1), std::comp_ellint_1(k), 1e-14 * std::comp_ellint_1(k));
    EXPECT_NEAR(bulirsch_cel(kc, 1, 1, kc * kc), std::comp_ellint_2(k), 5e-14);
    for (double nu : {-0.5, 0.3, 0.8}) {
      EXPECT_NEAR(bulirsch_cel(kc, 1 - nu, 1, 1), std::comp_ellint_3(k, nu), 1e-13 * std::comp_ellint_3(k, nu));
    }
  }
}

Winding loop(double radius, double turns) {
  Winding w;
  w.radius = radius;
  w.turns = turns;
  return w;
}

Winding solenoid(double radius, double length, double turns) {
  Winding w;
  w.radius = radius;
  w.length = length;
  w.turns = turns;
  return w;
}

TEST(Coils, LoopOnAxisMatchesTheClosedForm) {
  const double a = 0.05;
  for (double z : {-0.2, -0.03, 0.0, 0.01, 0.1}) {
    const double ref = mu0 * a * a / (2 * std::pow(a * a + z * z, 1.5));
    const Eigen::Vector2d on = loop_field_cylindrical(a, 0.0, z);
    EXPECT_NEAR(on[1], ref, 1e-14 * ref);
    EXPECT_EQ(on[0], 0.0);
    // Across the edge of the axis band (series inside, closed form outside) the field is continuous: b_z and
    // b_rho / rho change only by the (rho/a)^2 terms, ~4e-8 relative between these radii.
    const double r_in = 0.99e-3 * a, r_out = 1.01e-3 * a;
    const Eigen::Vector2d inside = loop_field_cylindrical(a, r_in, z);
    const Eigen::Vector2d outside = loop_field_cylindrical(a, r_out, z);
    EXPECT_NEAR(inside[1], outside[1], 1e-7 * ref);
    if (z != 0.0) {
      EXPECT_NEAR(inside[0] / r_in, outside[0] / r_out, 1e-7 * std::abs(inside[0] / r_in));
    }
  }
}

TEST(Coils, SolenoidOnAxisMatchesTheClosedForm) {
  const double a = 0.04, L = 0.12, N = 300;
  const Winding w = solenoid(a, L, N);
  for (double z : {-0.3, -0.06, 0.0, 0.03, 0.2}) {
    const double ref =
        mu0 * N / L / 2 * ((z + L / 2) / std::hypot(z + L / 2, a) - (z - L / 2) / std::hypot(z - L / 2, a));
    Eigen::Vector3d b;
    Eigen::Matrix3d G;
    winding_field(w, Eigen::Vector3d(0, 0, z), b, G);
    EXPECT_NEAR(b.z(), ref, 1e-13 * ref);
    EXPECT_NEAR(b.head<2>().norm(), 0.0, 1e-20);
    // Just off the axis the closed form applies; the field differs by the (rho/a)^2 ~ 4e-6 term only.
    const Eigen::Vector2d off = sheet_field_cylindrical(a, L / 2, 2e-3 * a, z);
    EXPECT_NEAR(off[1] * N / L, ref, 1e-5 * ref);
  }
}

// The sheet by direct quadrature over loops (composite Simpson), independent of the Derby-Olbert closed form.
Eigen::Vector2d sheet_by_quadrature(double a, double h, double rho, double z) {
  const int n = 4000;
  const double dz = 2 * h / n;
  Eigen::Vector2d sum = Eigen::Vector2d::Zero();
  for (int i = 0; i <= n; ++i) {
    const double zp = -h + i * dz;
    const double weight = (i == 0 || i == n) ? 1 : (i % 2 ? 4 : 2);
    sum += weight * loop_field_cylindrical(a, rho, z - zp);
  }
  return sum * dz / 3;
}

TEST(Coils, SolenoidOffAxisMatchesAQuadratureOfLoops) {
  const double a = 0.05, h = 0.06;
  double worst = 0;
  for (double rho : {0.01, 0.025, 0.08, 0.15}) {
    for (double z : {-0.15, -0.02, 0.0, 0.04, 0.2}) {
      const Eigen::Vector2d closed = sheet_field_cylindrical(a, h, rho, z);
      const Eigen::Vector2d quad = sheet_by_quadrature(a, h, rho, z);
      worst = std::max(worst, (closed - quad).norm() / quad.norm());
    }
  }
  EXPECT_LT(worst, 1e-9);
  std::printf("solenoid closed form vs loop quadrature: %.2e\n", worst);
}

TEST(Coils, FarFieldIsTheDipoleOfTheWinding) {
  const double a = 0.03;
  for (const Winding& w : {loop(a, 10), solenoid(a, 0.05, 200)}) {
    const double moment = w.turns * std::numbers::pi * a * a;  // A m^2 per ampere
    for (double distance : {1.0, 3.0}) {
      const Eigen::Vector3d p = distance * Eigen::Vector3d(0.3, -0.5, 0.81).normalized();
      Eigen::Vector3d b, bd;
      Eigen::Matrix3d G, Gd;
      winding_field(w, p, b, G);
      dipole_field(mu0 / (4 * std::numbers::pi) * moment * w.axis, p, bd, Gd);
      // The next multipole (octupole) is smaller by ~(size / distance)^2.
      const double size = std::max(a, w.length);
      EXPECT_LT((b - bd).norm(), 3 * std::pow(size / distance, 2) * bd.norm());
      EXPECT_LT((G - Gd).norm(), 5 * std::pow(size / distance, 2) * Gd.norm());
    }
  }
}

TEST(Coils, GradientIsCurlFreeDivergenceFreeAndTheDerivativeOfTheField) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> d(-0.15, 0.15);
  Winding tilted = solenoid(0.04, 0.08, 250);
  tilted.axis = Eigen::Vector3d(0.2, 0.3, 0.9).normalized();
  tilted.center = Eigen::Vector3d(0.01, -0.02, 0.03);
  tilted.core_gain = 3;
  Winding ring = loop(0.05, 20);
  ring.axis = Eigen::Vector3d(-0.6, 0.0, 0.8);
  double worst_fd = 0, worst_sym = 0, worst_trace = 0;
  for (const Winding& w : {tilted, ring}) {
    std::vector<Eigen::Vector3d> points;
    for (int i = 0; i < 40; ++i) points.emplace_back(d(rng), d(rng), d(rng));
    // On the axis, in the axis band and just outside it.
    for (double f : {0.0, 3e-4, 2e-3})
      points.push_back(w.center + 0.07 * w.axis + f * w.radius * w.axis.unitOrthogonal());
    for (const auto& p : points) {
      const Eigen::Vector3d r = p - w.center;
      const double z = r.dot(w.axis);
      const double rho = (r - z * w.axis).norm();
      if (std::abs(rho - w.radius) < 0.01 && std::abs(z) < 0.5 * w.length + 0.01) continue;  // too near the winding
      Eigen::Vector3d b;
      Eigen::Matrix3d G;
      winding_field(w, p, b, G);
      const Eigen::Matrix3d G_fd = test::jacobian_by_differences(
          [&](const Eigen::Vector3d& q) {
            Eigen::Vector3d bq;
            Eigen::Matrix3d gq;
            winding_field(w, q, bq, gq);
            return bq;
          },
          p, 1e-6);
      worst_fd = std::max(worst_fd, (G - G_fd).norm() / G.norm());
      worst_sym = std::max(worst_sym, (G - G.transpose()).norm() / G.norm());
      worst_trace = std::max(worst_trace, std::abs(G.trace()) / G.norm());
    }
  }
  EXPECT_LT(worst_fd, 1e-6);
  EXPECT_LT(worst_sym, 1e-9);
  EXPECT_LT(worst_trace, 1e-9);
  std::printf("coils: gradient vs differences %.2e, asymmetry %.2e, trace %.2e\n", worst_fd, worst_sym, worst_trace);
}

TEST(Coils, DefaultSystemReaches25mTInAnyDirectionAtTheCentreWithinItsLimits) {
  const CoilSystem system = default_three_coil_system();
  ASSERT_EQ(system.coil_count(), 3);
  // Shape: equal distances of the front faces to p0 (200 mm) and an equilateral base.
  for (const auto& w : system.coils()) EXPECT_NEAR(w.front_face().norm(), 0.2, 1e-12);
  const auto& c = system.coils();
  EXPECT_NEAR((c[0].center - c[1].center).norm(), (c[1].center - c[2].center).norm(), 1e-12);
  EXPECT_NEAR(c[0].center.z(), c[1].center.z(), 1e-12);
  FieldActuation A;
  field_actuation(system, Eigen::Vector3d::Zero(), A);
  double worst_current = 0;
  const int n = 200;
  for (int i = 0; i < n; ++i) {
    // Fibonacci sphere: evenly spread directions.
    const double zc = 1 - 2 * (i + 0.5) / n;
    const double phi = i * std::numbers::pi * (3 - std::sqrt(5.0));
    const Eigen::Vector3d dir(std::sqrt(1 - zc * zc) * std::cos(phi), std::sqrt(1 - zc * zc) * std::sin(phi), zc);
    const Eigen::Vector3d b = 0.025 * dir;
    const CurrentSolution s = currents_for_field(A, b, system.max_current());
    EXPECT_FALSE(s.is_saturated()) << "direction " << dir.transpose();
    EXPECT_LT(s.field_error, 1e-12);
    worst_current = std::max(worst_current, s.currents.cwiseAbs().maxCoeff());
  }
  EXPECT_LE(worst_current, 50.0);
  std::printf("default coils: 25 mT in any direction at p0 needs at most %.2f A (limit 50 A); cond(A(p0)) = %.3f\n",
              worst_current,
              Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()(0) /
                  Eigen::JacobiSVD<Eigen::MatrixXd>(A).singularValues()(2));
}

}  // namespace
}  // namespace mcrsim
