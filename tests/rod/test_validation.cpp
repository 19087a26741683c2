// Validation of the rod against closed-form and independently solved references (docs/validation.md).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <numbers>
#include <random>

#include "mcrsim/core/so3.hpp"
#include "rod_fixtures.hpp"

namespace mcrsim {
namespace {

using Eigen::Quaterniond;
using Eigen::Vector3d;
constexpr double kPi = std::numbers::pi;

// Tip angle of the rod's tangent in the x-y plane.
double planar_angle(const Quaterniond& q) {
  const Vector3d t = q * Vector3d::UnitX();
  return std::atan2(t.y(), t.x());
}

// Root of f on [a, b] by bisection (f(a), f(b) of opposite sign).
double bisect(const std::function<double(double)>& f, double a, double b) {
  double fa = f(a);
  for (int i = 0; i < 200; ++i) {
    const double m = 0.5 * (a + b);
    const double fm = f(m);
    if ((fm > 0) == (fa > 0)) {
      a = m;
      fa = fm;
    } else {
      b = m;
    }
  }
  return 0.5 * (a + b);
}

// Planar elastica theta'' = g(s, theta) on [0, L], theta(0) = 0, theta'(L) = 0, solved by shooting from the
// free end (theta(L) = a, theta'(L) = 0) with RK4; returns theta(L) and the tip position.
struct Elastica {
  double tip_angle;
  Vector3d tip;
};
Elastica shoot(const std::function<double(double, double)>& g, double L, double lo, double hi) {
  const int steps = 20000;
  auto integrate = [&](double a, bool keep) {
    // integrate from s = L down to 0: y = (theta, theta')
    double th = a, dth = 0.0, s = L;
    const double h = -L / steps;
    std::vector<double> theta(static_cast<std::size_t>(steps + 1));
    theta[static_cast<std::size_t>(steps)] = th;
    for (int k = steps; k > 0; --k) {
      auto f = [&](double ss, double t, double dt) { return std::pair{dt, g(ss, t)}; };
      auto [k1a, k1b] = f(s, th, dth);
      auto [k2a, k2b] = f(s + h / 2, th + h / 2 * k1a, dth + h / 2 * k1b);
      auto [k3a, k3b] = f(s + h / 2, th + h / 2 * k2a, dth + h / 2 * k2b);
      auto [k4a, k4b] = f(s + h, th + h * k3a, dth + h * k3b);
      th += h / 6 * (k1a + 2 * k2a + 2 * k3a + k4a);
      dth += h / 6 * (k1b + 2 * k2b + 2 * k3b + k4b);
      s += h;
      theta[static_cast<std::size_t>(k - 1)] = th;
    }
    if (!keep) return std::pair{th, Vector3d(0, 0, 0)};
    // tip position by Simpson's rule of (cos, sin) of theta(s) - theta(0)
    Vector3d tip = Vector3d::Zero();
    const double ds = L / steps;
    for (int k = 0; k <= steps; ++k) {
      const double w = (k == 0 || k == steps) ? 1.0 : (k % 2 ? 4.0 : 2.0);
      const double t = theta[static_cast<std::size_t>(k)] - theta[0];
      tip += w * ds / 3.0 * Vector3d(std::cos(t), std::sin(t), 0.0);
    }
    return std::pair{th, tip};
  };
  const double a = bisect([&](double x) { return integrate(x, false).first; }, lo, hi);
  const auto [theta0, tip] = integrate(a, true);
  return {a - theta0, tip};
}

struct PlanarResult {
  double tip_angle;
  Vector3d tip;
};

// ---------------------------------------------------------------------------------------------------------
// 1. End couple: tip magnet in a uniform field. Circular arc, EI theta / L = |m||b| sin(phi - theta).
PlanarResult end_couple(int elements, double phi, double field_strength) {
  const double L = 0.1;
  MagnetSpec magnet{0.0, 4e-3, 1.0e-3, 0.5e-3, 1.45};
  const Rod rod = discretize({test::tube_segment(L, elements)}, {magnet});
  BackwardEulerStepper stepper(rod, test::static_settings());
  UniformField field;
  RodState state = straight_state(rod, Pose{});
  const StepLoads loads = test::clamp_at(Pose{});
  test::solve_static(stepper, state, field, loads, [&](double f) {
    field.command(f * field_strength * Vector3d(std::cos(phi), std::sin(phi), 0.0), Vector3d::Zero());
  });
  return {planar_angle(state.orientation.back()), state.position.back()};
}

double end_couple_reference_angle(double phi, double field_strength) {
  const double L = 0.1;
  MagnetSpec magnet{0.0, 4e-3, 1.0e-3, 0.5e-3, 1.45};
  const Rod rod = discretize({test::tube_segment(L, 1)}, {magnet});
  const double EI = rod.elements[0].bend_twist_stiffness[1];
  const double mb = magnet_moment(magnet) * field_strength;
  return bisect([&](double t) { return EI * t / L - mb * std::sin(phi - t); }, 0.0, phi);
}

// The element is exact for constant strain (its strains are the SE(3) logarithm of the relative node pose), so
// the arc of a pure end couple is exact at any element count: tip angle and tip position to round-off.
TEST(Validation, EndCoupleCircularArc) {
  const double L = 0.1;
  for (double phi_deg : {30.0, 90.0, 135.0, 170.0}) {
    for (double strength : {0.005, 0.02}) {
      const double phi = phi_deg * kPi / 180.0;
      const double theta = end_couple_reference_angle(phi, strength);
      const Vector3d exact_tip(L * std::sin(theta) / theta, L * (1 - std::cos(theta)) / theta, 0.0);
      for (int n : {5, 10, 20, 40}) {
        const PlanarResult r = end_couple(n, phi, strength);
        const double angle_error = std::abs(r.tip_angle - theta) / theta;
        const double position_error = (r.tip - exact_tip).norm() / L;
        std::printf("end couple phi %5.1f B %.3f n %2d: theta %.5f angle err %.2e  tip err %.2e L\n", phi_deg, strength,
                    n, theta, angle_error, position_error);
        EXPECT_LT(angle_error, 1e-14);  // measured 4e-16
        EXPECT_LT(position_error, 1e-14);
      }
    }
  }
}

// The end couple of the beam comparison (L 50 mm, d 1 mm, E 40 MPa, couple 4e-5 N m: theta = M L / EI =
// 1.018592 rad), applied by a tip dipole in a field at right angles to the tip's final direction, so that the
// couple at equilibrium is |m| |B|. The target is a tip error below 1e-6 of L at 5 elements.
TEST(Validation, EndCoupleOfTheBeamComparisonIsExactAtFiveElements) {
  const double L = 0.05, d = 1e-3, E = 40e6, couple = 4e-5;
  SegmentSpec section = test::tube_segment(L, 5, E);
  section.inner_diameter = 0.0;
  section.outer_diameter = d;
  const double EI = E * kPi * std::pow(d, 4) / 64.0;
  const double theta = couple * L / EI;
  EXPECT_NEAR(theta, 1.018592, 1e-6);
  MagnetSpec magnet{0.0, 1e-3, 0.5e-3, 0.0, 1.0};
  const double field_strength = couple / magnet_moment(magnet);
  const Vector3d exact_tip(L * std::sin(theta) / theta, L * (1 - std::cos(theta)) / theta, 0.0);
  for (int n : {5, 10, 40}) {
    section.elements = n;
    const Rod rod = discretize({section}, {magnet});
    ASSERT_EQ(rod.elements.size(), static_cast<std::size_t>(n));
    BackwardEulerStepper stepper(rod, test::static_settings());
    UniformField field;
    RodState state = straight_state(rod, Pose{});
    const StepLoads loads = test::clamp_at(Pose{});
    const double phi = theta + kPi / 2;
    test::solve_static(stepper, state, field, loads, [&](double f) {
      field.command(f * field_strength * Vector3d(std::cos(phi), std::sin(phi), 0.0), Vector3d::Zero());
    });
    const double position_error = (state.position.back() - exact_tip).norm() / L;
    std::printf("beam comparison end couple, %2d elements: tip error %.2e L\n", n, position_error);
    EXPECT_LT(position_error, 1e-14);  // measured 0 to 1.6e-16
    EXPECT_NEAR(planar_angle(state.orientation.back()), theta, 1e-14);
  }
}

// ---------------------------------------------------------------------------------------------------------
// 2. Hard-magnetic elastica (uniform magnetisation M along the rod): theta'' = -(M A B / EI) sin(phi - theta).
TEST(Validation, HardMagneticElastica) {
  const double L = 0.05;
  for (double phi_deg : {90.0, 150.0}) {
    const double phi = phi_deg * kPi / 180.0;
    SegmentSpec seg = test::tube_segment(L, 40);
    seg.magnetization = 8e4;  // A/m
    const double B = 0.02;
    const Rod rod = discretize({seg}, {});
    const double EI = rod.elements[0].bend_twist_stiffness[1];
    const double area = kPi * (seg.outer_diameter * seg.outer_diameter - seg.inner_diameter * seg.inner_diameter) / 4;
    const double lambda = seg.magnetization * area * B / EI;
    const Elastica ref = shoot([&](double, double t) { return -lambda * std::sin(phi - t); }, L, 0.0, phi);

    BackwardEulerStepper stepper(rod, test::static_settings());
    UniformField field;
    RodState state = straight_state(rod, Pose{});
    test::solve_static(stepper, state, field, test::clamp_at(Pose{}), [&](double f) {
      field.command(f * B * Vector3d(std::cos(phi), std::sin(phi), 0.0), Vector3d::Zero());
    });
    const double angle_error = std::abs(planar_angle(state.orientation.back()) - ref.tip_angle) / ref.tip_angle;
    const double deflection_error = std::abs(state.position.back().y() - ref.tip.y()) / ref.tip.y();
    std::printf(
        "hard-magnetic elastica phi %.0f lambda L^2 %.2f: tip angle %.4f (ref %.4f) err %.2e, deflection err %.2e\n",
        phi_deg, lambda * L * L, planar_angle(state.orientation.back()), ref.tip_angle, angle_error, deflection_error);
    EXPECT_LT(angle_error, 5e-3);
    EXPECT_LT(deflection_error, 5e-3);
  }
}

// ---------------------------------------------------------------------------------------------------------
// 3. Heavy cantilever at large deflection: EI theta'' = w (L - s) cos(theta).
TEST(Validation, HeavyCantileverLargeDeflection) {
  const double L = 0.1;
  const Rod rod = discretize({test::tube_segment(L, 40)}, {});
  const double EI = rod.elements[0].bend_twist_stiffness[1];
  const double rhoA = rod.elements[0].mass_per_length;
  for (double load : {2.0, 6.0}) {  // w L^3 / EI
    const double g = load * EI / (rhoA * L * L * L);
    const double w = rhoA * g;
    const Elastica ref = shoot([&](double s, double t) { return w * (L - s) * std::cos(t) / EI; }, L, -kPi / 2, 0.0);
    StepperSettings settings = test::static_settings();
    BackwardEulerStepper stepper(rod, settings);
    UniformField field;
    RodState state = straight_state(rod, Pose{});
    // Gravity is ramped through the settings by rebuilding the stepper each load step.
    for (int k = 1; k <= 30; ++k) {
      settings.gravity = Vector3d(0, -g * std::min(1.0, k / 20.0), 0);
      BackwardEulerStepper s(rod, settings);
      for (auto& v : state.velocity) v.setZero();
      for (auto& v : state.angular_velocity) v.setZero();
      s.step(state, 1e3, field, test::clamp_at(Pose{}));
    }
    const double angle_error =
        std::abs(planar_angle(state.orientation.back()) - ref.tip_angle) / std::abs(ref.tip_angle);
    const double deflection_error = std::abs(state.position.back().y() - ref.tip.y()) / std::abs(ref.tip.y());
    std::printf(
        "heavy cantilever wL^3/EI %.1f: tip angle %.4f (ref %.4f) err %.2e, deflection %.5f (ref %.5f) err %.2e\n",
        load, planar_angle(state.orientation.back()), ref.tip_angle, angle_error, state.position.back().y(),
        ref.tip.y(), deflection_error);
    EXPECT_LT(angle_error, 5e-3);
    EXPECT_LT(deflection_error, 5e-3);
  }
}

// ---------------------------------------------------------------------------------------------------------
// 4. Free vibration: first bending frequency 1.8751^2/(2 pi) sqrt(EI/(rho A L^4)); energy never grows.
TEST(Validation, FirstBendingFrequencyAndEnergyDecay) {
  const double L = 0.1;
  const Rod rod = discretize({test::tube_segment(L, 20)}, {});
  const double EI = rod.elements[0].bend_twist_stiffness[1];
  const double rhoA = rod.elements[0].mass_per_length;
  const double f1 = 1.8751 * 1.8751 / (2 * kPi) * std::sqrt(EI / (rhoA * std::pow(L, 4)));
  StepperSettings settings = test::static_settings();
  settings.newton_tolerance = 1e-10;
  BackwardEulerStepper stepper(rod, settings);
  UniformField field;
  RodState state = straight_state(rod, Pose{});
  // Small static tip deflection (0.1% of L) by a tip force, then release.
  StepLoads loads = test::clamp_at(Pose{});
  loads.node_wrench.assign(static_cast<std::size_t>(rod.nodes()), Vector6d::Zero());
  loads.node_wrench.back()[1] = 3.0 * EI * 1e-3 * L / (L * L * L);
  test::solve_static(
      stepper, state, field, loads, [](double) {}, 1, 3);
  for (auto& v : state.velocity) v.setZero();
  for (auto& v : state.angular_velocity) v.setZero();
  const StepLoads free = test::clamp_at(Pose{});
  const double period = 1.0 / f1;
  const double dt = period / 500.0;
  std::vector<double> crossings;
  double previous_y = state.position.back().y();
  double previous_energy = stepper.energy(state, field).total();
  double t = 0.0;
  for (int k = 0; k < 2500; ++k) {
    stepper.step(state, dt, field, free);
    t += dt;
    const double y = state.position.back().y();
    if (previous_y > 0.0 && y <= 0.0) crossings.push_back(t - dt * y / (y - previous_y));
    previous_y = y;
    const double energy = stepper.energy(state, field).total();
    ASSERT_LE(energy, previous_energy * (1 + 1e-9) + 1e-18) << "energy grew at step " << k;
    previous_energy = energy;
  }
  ASSERT_GE(crossings.size(), 4u);
  const double measured = static_cast<double>(crossings.size() - 2) / (crossings.back() - crossings[1]);
  std::printf("first bending frequency %.5f Hz, Euler-Bernoulli %.5f Hz, error %.2e\n", measured, f1,
              std::abs(measured - f1) / f1);
  EXPECT_LT(std::abs(measured - f1) / f1, 0.02);
}

// ---------------------------------------------------------------------------------------------------------
// 5. Frame indifference, zero field, and rest.
RodState rotating_field_run(const Pose& base, const Eigen::Matrix3d& frame, int steps) {
  MagnetSpec magnet{0.0, 4e-3, 1.0e-3, 0.5e-3, 1.45};
  static const Rod rod = discretize({test::tube_segment(0.3, 10, 600e6), test::tube_segment(0.05, 7)}, {magnet});
  StepperSettings settings;
  settings.gravity = frame * Vector3d(0, 0, -9.81);
  BackwardEulerStepper stepper(rod, settings);
  UniformField field;
  RodState state = straight_state(rod, base);
  const StepLoads loads = test::clamp_at(base);
  for (int k = 0; k < steps; ++k) {
    const double t = 0.02 * k;
    field.command(frame * (0.02 * Vector3d(std::cos(t), std::sin(t), 0.3)), Vector3d::Zero());
    stepper.step(state, 0.02, field, loads);
  }
  return state;
}

TEST(Validation, FrameIndifference) {
  const RodState reference = rotating_field_run(Pose{}, Eigen::Matrix3d::Identity(), 100);
  const Quaterniond S = so3::exp(Vector3d(0.3, -1.1, 0.7));
  Pose base;
  base.position = Vector3d(0.1, -0.2, 0.05);
  base.orientation = S;
  const RodState rotated = rotating_field_run(base, S.toRotationMatrix(), 100);
  double error = 0.0;
  for (int i = 0; i < reference.nodes(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    error = std::max(error, (S * reference.position[u] + base.position - rotated.position[u]).norm());
    error = std::max(error, (S * reference.orientation[u]).angularDistance(rotated.orientation[u]) * 0.35);
  }
  std::printf("frame indifference: max difference %.2e m over a 0.35 m rod\n", error);
  EXPECT_LT(error, 1e-9);
}

TEST(Validation, ZeroFieldKeepsStraightRodStraightAndAtRest) {
  MagnetSpec magnet{0.0, 4e-3, 1.0e-3, 0.5e-3, 1.45};
  const Rod rod = discretize({test::tube_segment(0.5, 58, 600e6), test::tube_segment(0.11, 7)}, {magnet});
  BackwardEulerStepper stepper(rod, StepperSettings{});
  UniformField field;  // zero field, no gravity
  Pose base;
  base.orientation = so3::exp(Vector3d(0.2, 0.4, -0.1));
  const RodState initial = straight_state(rod, base);
  RodState state = initial;
  const StepLoads loads = test::clamp_at(base);
  for (int k = 0; k < 10000; ++k) stepper.step(state, 0.02, field, loads);
  double drift = 0.0;
  for (int i = 0; i < rod.nodes(); ++i) {
    const auto u = static_cast<std::size_t>(i);
    drift = std::max(drift, (state.position[u] - initial.position[u]).norm());
  }
  std::printf("rest: max drift after 1e4 steps %.2e m\n", drift);
  EXPECT_LT(drift, 1e-12);

  // A field along the rod exerts no torque on a straight rod with its magnet along the axis.
  field.command(0.02 * (base.orientation * Vector3d::UnitX()), Vector3d::Zero());
  for (int k = 0; k < 500; ++k) stepper.step(state, 0.02, field, loads);
  double off_axis = 0.0;
  const Vector3d axis = base.orientation * Vector3d::UnitX();
  for (const Vector3d& p : state.position) off_axis = std::max(off_axis, (p - axis * axis.dot(p)).norm());
  EXPECT_LT(off_axis, 1e-12);
}

}  // namespace
}  // namespace mcrsim
