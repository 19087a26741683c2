#pragma once
// Small in-memory rods and fields shared by the rod tests.
#include <Eigen/Geometry>
#include <cmath>
#include <numbers>

#include "mcrsim/field/magnetic_field.hpp"
#include "mcrsim/field/uniform_field.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"

namespace mcrsim::test {

// The paper's validation instrument distal section: OD 1.0 mm, ID 0.8 mm, E 40 MPa.
inline SegmentSpec tube_segment(double length, int elements, double young_modulus = 40e6) {
  SegmentSpec s;
  s.length = length;
  s.outer_diameter = 1.0e-3;
  s.inner_diameter = 0.8e-3;
  s.young_modulus = young_modulus;
  s.poisson_ratio = 0.45;
  s.density = 1100.0;
  s.elements = elements;
  return s;
}

// Second-order polynomial field b_i = b0_i + G0_ij p_j + 1/2 H_ijk p_j p_k: value, gradient and gradient
// derivative are exact, so it tests every term of the magnetic tangent.
class QuadraticField final : public MagneticField {
 public:
  QuadraticField() {
    b0 = Eigen::Vector3d(0.01, -0.02, 0.015);
    G0 << 0.3, -0.2, 0.1, 0.4, 0.5, -0.3, 0.2, 0.1, -0.6;
    for (int k = 0; k < 3; ++k) {
      H[static_cast<std::size_t>(k)] = Eigen::Matrix3d::Random() * 5.0;
    }
    // make H_ijk symmetric in j,k so that the field is a true Taylor polynomial
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        for (int k = 0; k < j; ++k) {
          const double v = 0.5 * (H[static_cast<std::size_t>(k)](i, j) + H[static_cast<std::size_t>(j)](i, k));
          H[static_cast<std::size_t>(k)](i, j) = v;
          H[static_cast<std::size_t>(j)](i, k) = v;
        }
  }
  FieldSample sample(const Eigen::Vector3d& p, bool with_derivative) const override {
    FieldSample s;
    s.gradient = G0;
    for (int k = 0; k < 3; ++k) s.gradient += H[static_cast<std::size_t>(k)] * p[k];
    s.b = b0 + G0 * p;
    for (int k = 0; k < 3; ++k) s.b += 0.5 * H[static_cast<std::size_t>(k)] * p * p[k];
    if (with_derivative) s.gradient_derivative = H;
    return s;
  }
  Eigen::Vector3d b0;
  Eigen::Matrix3d G0;
  std::array<Eigen::Matrix3d, 3> H;  // H[k](i, j) = d^2 b_i / dp_j dp_k
};

// Quasi-static equilibrium: backward Euler steps so long that inertia is negligible, with the load
// applied by `apply(fraction)` in `ramp` increments (load continuation) and then held.
template <typename Apply>
void solve_static(BackwardEulerStepper& stepper, RodState& state, const MagneticField& field, const StepLoads& loads,
                  Apply apply, int ramp = 20, int hold = 10) {
  for (int k = 1; k <= ramp + hold; ++k) {
    apply(std::min(1.0, static_cast<double>(k) / ramp));
    for (std::size_t i = 0; i < state.position.size(); ++i) {
      state.velocity[i].setZero();
      state.angular_velocity[i].setZero();
    }
    stepper.step(state, 1e3, field, loads);
  }
}

inline StepLoads clamp_at(const Pose& base) {
  StepLoads loads;
  loads.prescribed.push_back({0, base.position, base.orientation});
  return loads;
}

inline StepperSettings static_settings() {
  StepperSettings s;
  s.newton_tolerance = 1e-10;
  s.max_iterations = 50;
  s.rayleigh_stiffness = 0.0;
  s.rayleigh_mass = 0.0;
  return s;
}

}  // namespace mcrsim::test
