// Contact forces of the coupled rod against closed forms: a cantilever propped by a wall under a tip load (the
// wall reaction of the statics), a soft rod drawn around a fixed cylinder (the capstan law T1 / T0 = e^(mu theta)),
// and a rod on an inclined plane under gravity (sticking below tan(alpha) = mu, sliding with
// g (sin alpha - mu cos alpha) above).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <vector>

#include "contact_scenes.hpp"
#include "mcrsim/contact/mesh_io.hpp"
#include "mcrsim/contact/rod_contact.hpp"
#include "mcrsim/core/so3.hpp"
#include "mcrsim/field/uniform_field.hpp"
#include "mcrsim/rod/backward_euler.hpp"

namespace mcrsim {
namespace {

using Eigen::Vector3d;

SegmentSpec solid(double length, int elements, double diameter, double young) {
  SegmentSpec s;
  s.length = length;
  s.outer_diameter = diameter;
  s.inner_diameter = 0.0;
  s.young_modulus = young;
  s.elements = elements;
  return s;
}

// One rod, one wall mesh, stepped as the simulation loop steps it: free motion, then up to three contact passes.
struct Harness {
  Harness(const Rod& r, const StepperSettings& settings, TriangleMesh wall, double friction)
      : rod(r), stepper(rod, settings), contact(CollisionMesh(std::move(wall)), [&] {
          RodContactSettings s;
          s.friction = friction;
          s.sample_spacing = std::max(rod.elements[0].outer_radius, 2e-4);
          return s;
        }()) {
    loads.node_wrench.assign(static_cast<std::size_t>(rod.nodes()), Vector6d::Zero());
  }
  void step(double dt) {
    const RodState start = state;
    stepper.step(state, dt, field, loads);
    contacts.clear();
    for (int pass = 0; pass < 3; ++pass) {  // each pass's forces act on top of the earlier passes'
      const std::vector<RodContact> found =
          contact.correct(rod, start, state, stepper.newton_matrix(), loads,
                          pass == 0 ? RodContactSolver::Pass::first : RodContactSolver::Pass::further);
      contacts.insert(contacts.end(), found.begin(), found.end());
      if (contact.deepest() > -1e-6) break;
    }
    contact.remember(contacts);

    for (std::size_t i = 0; i < state.position.size(); ++i) {
      state.velocity[i] = (state.position[i] - start.position[i]) / dt;
      state.angular_velocity[i] = so3::log(start.orientation[i].conjugate() * state.orientation[i]) / dt;
    }
    reaction = stepper.residual_at(start, state, dt, field, loads);
  }
  Vector3d total_contact_force() const {
    Vector3d f = Vector3d::Zero();
    for (const RodContact& c : contacts) f += c.force;
    return f;
  }
  double mass() const {
    double m = 0.0;
    for (double mi : rod.node_mass) m += mi;
    return m;
  }
  Rod rod;
  BackwardEulerStepper stepper;
  RodContactSolver contact;
  UniformField field;
  RodState state;
  StepLoads loads;
  std::vector<RodContact> contacts;
  std::vector<Vector6d> reaction;  // at prescribed nodes: the support's force on the rod
};

TriangleMesh plane_mesh(const std::string& name, const std::vector<test::Triangle>& triangles) {
  return load_mesh(test::write_stl(name, triangles)).mesh;  // read back merged, as a scene's mesh is
}

// (a) A cantilever clamped horizontally with its axis h above where its surface would touch a floor, pressed down
// by a tip load P = 6 EI h / L^3 (twice what brings its tip onto the floor). It touches at the tip only, and the
// statics of the propped cantilever give the floor's reaction R = P - 3 EI h / L^3 = P / 2 (small deflections:
// h / L = 0.01, so the geometric nonlinearity is of order 1e-4).
double propped_cantilever_error(int elements) {
  const double length = 0.1, diameter = 0.5e-3, young = 200e6, h = 1e-3;
  const Rod rod = discretize({solid(length, elements, diameter, young)}, {});
  const double radius = 0.5 * diameter;
  const double ei = young * std::numbers::pi * std::pow(radius, 4) / 4.0;
  const double load = 6.0 * ei * h / std::pow(length, 3);
  StepperSettings settings;
  settings.rayleigh_mass = 20.0;  // settle to the static equilibrium
  Harness run(rod, settings, plane_mesh("cantilever_floor", test::floor_plate(0.5, -h - radius)), 0.0);
  run.state = straight_state(rod, Pose{});
  run.loads.prescribed = {{0, Vector3d::Zero(), Eigen::Quaterniond::Identity()}};
  run.loads.node_wrench.back()[2] = -load;
  for (int k = 0; k < 400; ++k) run.step(0.01);
  const double reaction = run.total_contact_force().z();
  const double expected = load - 3.0 * ei * h / std::pow(length, 3);
  const double clamp = run.reaction[0][2];
  std::printf(
      "propped cantilever, %d elements: floor reaction %.6e N, statics %.6e N, error %.2e; clamp %.6e N "
      "(statics %.6e); %zu contacts, tip at z = %.4f mm\n",
      elements, reaction, expected, std::abs(reaction - expected) / expected, clamp, load - expected,
      run.contacts.size(), 1e3 * run.state.position.back().z());
  // Forces balance: floor + clamp = tip load.
  EXPECT_NEAR(reaction + clamp, load, 1e-6 * load);
  for (const RodContact& c : run.contacts) EXPECT_GE(c.segment, elements - 2);  // at the tip only
  return std::abs(reaction - expected) / expected;
}

TEST(ContactClosedForm, ProppedCantileverWallReactionIsTheStatics) {
  const double coarse = propped_cantilever_error(10);
  const double fine = propped_cantilever_error(40);
  // Measured 1.2e-3 and 3.0e-3: the error is the linearised contact correction's, not the discretisation's.
  EXPECT_LT(coarse, 2.5e-3);
  EXPECT_LT(fine, 6e-3);
}

// (b) The capstan law: a soft rod (E 10 MPa, d 0.5 mm) wrapped half way (theta = pi) around a fixed cylinder of
// radius R = 20 mm (faceted), one end loaded with T0 = 10 mN pulling it off the cylinder, the other drawn away at
// 5 mm/s so that the rod slides over the cylinder with friction mu = 0.3: a rope would need T1 = T0 e^(mu theta) =
// 2.566 T0 at the drawn end. The rod's bending stiffness makes the difference; it shrinks towards the rope's law as
// the rod gets thinner at the same strain (d 0.5 -> 0.25 mm, elements and facets refined with it).
TriangleMesh cylinder_mesh(double radius, int facets, double half_height) {
  std::vector<test::Triangle> t;
  const double r = radius / std::cos(std::numbers::pi / facets);  // facets tangent to the cylinder at their middle
  for (int k = 0; k < facets; ++k) {
    const double a = 2.0 * std::numbers::pi * k / facets, b = 2.0 * std::numbers::pi * (k + 1) / facets;
    const Vector3d p(r * std::cos(a), r * std::sin(a), -half_height), q(r * std::cos(b), r * std::sin(b), -half_height);
    const Vector3d dz(0, 0, 2 * half_height);
    t.push_back({p, q, q + dz});  // counter-clockwise seen from outside: the free space is outside the cylinder
    t.push_back({p, q + dz, p + dz});
  }
  return plane_mesh("capstan_cylinder_" + std::to_string(facets), t);
}

double capstan_ratio(double d, int elements_per_length, int facets) {
  // T0 grows with the cross-section, so that the strain (0.5 .. 1.3 %) and the slide are the same for every d.
  const double R = 0.02, tail = 0.03, mu = 0.3, T0 = 0.01 * (d / 0.5e-3) * (d / 0.5e-3), speed = 5e-3;
  const double r = 0.5 * d, rho = R + r;  // the axis lies on the cylinder at R + r
  const double length = 2.0 * tail + std::numbers::pi * rho;
  const int elements = static_cast<int>(std::lround(elements_per_length * length));
  SegmentSpec seg = solid(length, elements, d, 10e6);
  // A heavy rod (1e5 kg/m^3), so that a time step's free motion under T0 stays small beside the rod's radius; its
  // inertia in the steady slide (v^2 / R: 6e-7 N) is 2e-5 of T0.
  seg.density = 1e5;
  const Rod rod = discretize({seg}, {});
  StepperSettings settings;
  settings.rayleigh_stiffness = 0.0;
  settings.rayleigh_mass = 1.0;  // damps the start's transients; its drag in the slide, 1/s x mass x v, is 3e-4 T0
  Harness run(rod, settings, cylinder_mesh(R, facets, 0.01), mu);
  // U shape in the z = 0 plane: in along y = -rho (+x), half way round the cylinder's +x side, out along y = +rho.
  RodState& state = run.state;
  state = straight_state(rod, Pose{});
  for (int i = 0; i < rod.nodes(); ++i) {
    const double s = rod.arc_length[static_cast<std::size_t>(i)];
    Vector3d p;
    double heading;
    if (s <= tail) {
      p = Vector3d(s - tail, -rho, 0);
      heading = 0.0;
    } else if (s <= tail + std::numbers::pi * rho) {
      const double phi = (s - tail) / rho;  // swept angle
      p = Vector3d(rho * std::sin(phi), -rho * std::cos(phi), 0);
      heading = phi;
    } else {
      p = Vector3d(-(s - tail - std::numbers::pi * rho), rho, 0);
      heading = std::numbers::pi;
    }
    state.position[static_cast<std::size_t>(i)] = p;
    state.orientation[static_cast<std::size_t>(i)] = Eigen::Quaterniond(Eigen::AngleAxisd(heading, Vector3d::UnitZ()));
  }
  const Vector3d start = state.position[0];
  const double dt = 0.001;
  double pull = 0.0;
  int samples = 0;
  for (int k = 0; k < 1500; ++k) {
    const double t = (k + 1) * dt;
    // T0 pulls the free end off the cylinder (-x), ramped up over 0.2 s; the drawn end moves away along -x from 0.3 s.
    run.loads.node_wrench.back().head<3>() = Vector3d(-T0 * std::min(1.0, t / 0.2), 0, 0);
    const double drawn = t < 0.3 ? 0.0 : speed * (t - 0.3);
    run.loads.prescribed = {{0, start - Vector3d(drawn, 0, 0), Eigen::Quaterniond::Identity()}};
    run.step(dt);
    if (t > 1.0) {  // steady sliding
      pull += -run.reaction[0].x();
      ++samples;
    }
  }
  const double ratio = pull / samples / T0;
  std::printf(
      "capstan, %d elements (%.0f per m), %d facets: T1 / T0 = %.4f, e^(mu pi) = %.4f, error %.2e; %zu contacts, free "
      "end at (%.2f, %.2f, %.2f) mm\n",
      elements, static_cast<double>(elements_per_length), facets, ratio, std::exp(mu * std::numbers::pi),
      std::abs(ratio / std::exp(mu * std::numbers::pi) - 1.0), run.contacts.size(), 1e3 * state.position.back().x(),
      1e3 * state.position.back().y(), 1e3 * state.position.back().z());
  return ratio;
}

TEST(ContactClosedForm, RodDrawnAroundACylinderNeedsTheCapstanRatio) {
  const double exact = std::exp(0.3 * std::numbers::pi);
  const double coarse = std::abs(capstan_ratio(0.5e-3, 600, 96) / exact - 1.0);
  const double fine = std::abs(capstan_ratio(0.25e-3, 1200, 192) / exact - 1.0);
  // Measured 1.94e-2 and 1.21e-2: the rod leaves the cylinder a bending length sqrt(EI / T) before the rope's
  // tangent points (1.8 and 0.9 mm at T0), so the wrap is shorter than pi by about that over R at each end; halving
  // d at the same strain halves that length, and the error falls towards the rope's law.
  EXPECT_LT(coarse, 0.025);
  EXPECT_LT(fine, 0.015);
  EXPECT_LT(fine, 0.7 * coarse);
}

// (c) A rod lying along the slope of a plane inclined at alpha, under gravity, friction mu = 0.3: it sticks for
// tan(alpha) < mu and slides down the slope with acceleration g (sin alpha - mu cos alpha) above. The plane is the
// floor z = 0 and gravity is tilted by alpha in the x-z plane (the same problem).
struct Incline {
  double slid = 0.0;          // m along the slope over the measured second
  double acceleration = 0.0;  // m/s^2 along the slope
  double expected = 0.0;
};

Incline incline(double alpha) {
  const double mu = 0.3, g = 9.81;
  const Rod rod = discretize({solid(0.1, 20, 0.5e-3, 40e6)}, {});
  StepperSettings settings;
  settings.rayleigh_stiffness = 0.0;
  settings.gravity = Vector3d(-g * std::sin(alpha), 0.0, -g * std::cos(alpha));  // down the slope is -x
  Harness run(rod, settings, plane_mesh("incline", test::floor_plate(5.0, 0.0)), mu);
  Pose base;
  base.position = Vector3d(0, 0, rod.elements[0].outer_radius);
  run.state = straight_state(rod, base);
  const auto mean_velocity = [&] {
    double p = 0.0;
    for (std::size_t i = 0; i < run.state.velocity.size(); ++i) p += rod.node_mass[i] * run.state.velocity[i].x();
    return -p / run.mass();
  };
  const double dt = 0.005;
  for (int k = 0; k < 20; ++k) run.step(dt);
  const double x0 = run.state.position[0].x(), v0 = mean_velocity();
  for (int k = 0; k < 200; ++k) run.step(dt);
  Incline r;
  r.slid = x0 - run.state.position[0].x();
  r.acceleration = (mean_velocity() - v0) / (200 * dt);
  r.expected = std::max(0.0, g * (std::sin(alpha) - mu * std::cos(alpha)));
  std::printf("incline tan(alpha) = %.3f mu: slid %.3e m in 1 s, acceleration %.6f m/s^2, g (sin - mu cos) = %.6f\n",
              std::tan(alpha) / mu, r.slid, r.acceleration, r.expected);
  return r;
}

TEST(ContactClosedForm, RodOnAnInclineSticksBelowTheFrictionAngle) {
  for (const double ratio : {0.5, 0.95}) {
    const Incline r = incline(std::atan(ratio * 0.3));
    EXPECT_LT(std::abs(r.slid), 1e-9) << ratio;  // measured 1.7e-14 and 2.6e-10 m
  }
}

TEST(ContactClosedForm, RodOnAnInclineSlidesAboveTheFrictionAngleWithTheCoulombAcceleration) {
  for (const double ratio : {1.2, 2.0, 4.0}) {
    const Incline r = incline(std::atan(ratio * 0.3));
    EXPECT_NEAR(r.acceleration, r.expected, 1e-5 * r.expected) << ratio;  // equal to the 6 digits printed
  }
}

}  // namespace
}  // namespace mcrsim
