#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <iostream>
#include <numbers>
#include <random>
#include <vector>

#include "mcrsim/contact/friction_solver.hpp"

namespace mcrsim {
namespace {

// Independent check of the Coulomb conditions at a solution, contact by contact.
void expect_coulomb(const Eigen::MatrixXd& w, const Eigen::VectorXd& b, const std::vector<double>& mu,
                    const Eigen::VectorXd& lambda, double tol) {
  const Eigen::VectorXd v = w * lambda + b;
  const double scale = b.cwiseAbs().maxCoeff();
  const double impulse_scale = lambda.cwiseAbs().maxCoeff() + 1e-300;
  for (std::size_t i = 0; i < mu.size(); ++i) {
    const auto o = 3 * static_cast<Eigen::Index>(i);
    const double ln = lambda[o], vn = v[o];
    const Eigen::Vector2d lt = lambda.segment<2>(o + 1), vt = v.segment<2>(o + 1);
    EXPECT_GE(ln, -tol * impulse_scale);
    EXPECT_GE(vn, -tol * scale);
    EXPECT_LE(std::abs(ln * vn), tol * scale * impulse_scale);
    EXPECT_LE(lt.norm(), mu[i] * ln + tol * impulse_scale);
    if (ln > tol * impulse_scale && vt.norm() > tol * scale) {
      // Sliding: on the cone's boundary, opposite the slip.
      EXPECT_NEAR(lt.norm(), mu[i] * ln, tol * impulse_scale) << "contact " << i;
      EXPECT_NEAR(lt.normalized().dot(vt.normalized()), -1.0, 1e-8) << "contact " << i;
    }
  }
}

// A particle of mass m on a plane: W = I / m. b: its free velocity in the contact frame.
TEST(FrictionSolver, SingleContactNormalImpulseIsExact) {
  const double m = 0.02;
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(3, 3) / m;
  const Eigen::VectorXd b = Eigen::Vector3d(-0.3, 0.0, 0.0);
  const FrictionSolution s = solve_coulomb_friction(w, b, std::vector<double>{0.1});
  ASSERT_TRUE(s.converged);
  EXPECT_NEAR(s.impulse[0], m * 0.3, 1e-15);
  EXPECT_NEAR(s.velocity[0], 0.0, 1e-15);
  // Separating: no impulse at all.
  const FrictionSolution away =
      solve_coulomb_friction(w, Eigen::VectorXd(Eigen::Vector3d(0.1, 0.5, 0.0)), std::vector<double>{0.3});
  EXPECT_TRUE(away.impulse.isZero(0.0));
}

// A block of mass m resting on a plane, pulled tangentially by F for a step dt: the free velocity
// is (-g dt, F dt / m); friction holds it while F <= mu m g, otherwise it accelerates at
// (F - mu m g) / m.
TEST(FrictionSolver, StickBelowMuNAndSlipAboveWithTheExactImpulse) {
  const double m = 0.05, g = 9.81, dt = 0.01, mu = 0.2;
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(3, 3) / m;
  const double normal_force = m * g;
  for (double ratio : {0.3, 0.9, 0.999, 1.001, 1.5, 4.0}) {
    const double force = ratio * mu * normal_force;
    const double angle = 0.7;  // pull direction in the tangent plane
    const Eigen::VectorXd b =
        Eigen::Vector3d(-g * dt, force * dt / m * std::cos(angle), force * dt / m * std::sin(angle));
    const FrictionSolution s = solve_coulomb_friction(w, b, std::vector<double>{mu});
    ASSERT_TRUE(s.converged) << ratio;
    EXPECT_NEAR(s.impulse[0], normal_force * dt, 1e-15);
    const Eigen::Vector2d vt = s.velocity.tail<2>();
    if (ratio <= 1.0) {
      EXPECT_NEAR(vt.norm(), 0.0, 1e-14) << ratio;
      EXPECT_NEAR(s.impulse.tail<2>().norm(), force * dt, 1e-15) << ratio;
    } else {
      const double acceleration = vt.norm() / dt;
      EXPECT_NEAR(acceleration, (force - mu * normal_force) / m, 1e-12) << ratio;
      EXPECT_NEAR(s.impulse.tail<2>().norm(), mu * normal_force * dt, 1e-15) << ratio;
      EXPECT_NEAR(std::atan2(vt.y(), vt.x()), angle, 1e-12);
    }
  }
}

Eigen::MatrixXd random_spd(int n, std::mt19937& rng, double conditioning) {
  std::normal_distribution<double> g;
  Eigen::MatrixXd a(n, n);
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) a(i, j) = g(rng);
  return a * a.transpose() / n + conditioning * Eigen::MatrixXd::Identity(n, n);
}

TEST(FrictionSolver, AnisotropicCoupledSingleContactSatisfiesCoulombExactly) {
  std::mt19937 rng(11);
  std::normal_distribution<double> g;
  int slips = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const Eigen::Matrix3d w = random_spd(3, rng, 0.2);
    Eigen::Vector3d r(-std::abs(g(rng)), 2.0 * g(rng), 2.0 * g(rng));
    const double mu = 0.05 + 0.5 * std::abs(g(rng)) / 3.0;
    const Eigen::Vector3d lambda = solve_single_contact(w, r, mu);
    const Eigen::VectorXd lambda_x = lambda;
    expect_coulomb(w, r, {mu}, lambda_x, 1e-10);
    slips += (w * lambda + r).tail<2>().norm() > 1e-8;
  }
  EXPECT_GT(slips, 50);
}

// Planar contacts (t2 decoupled, no t2 load): the Coulomb problem is then a linear
// complementarity problem whose solution can be found by trying every combination of
// {separate, stick, slip +t1, slip -t1} per contact and solving the linear equations of each.
Eigen::VectorXd enumerate_planar(const Eigen::MatrixXd& w, const Eigen::VectorXd& b, const std::vector<double>& mu) {
  const int k = static_cast<int>(mu.size());
  int combos = 1;
  for (int i = 0; i < k; ++i) combos *= 4;
  for (int code = 0; code < combos; ++code) {
    std::vector<int> state(static_cast<std::size_t>(k));
    for (int i = 0, c = code; i < k; ++i, c /= 4) state[static_cast<std::size_t>(i)] = c % 4;
    // Unknowns: lambda (3k). Equations per contact by state.
    Eigen::MatrixXd a = Eigen::MatrixXd::Zero(3 * k, 3 * k);
    Eigen::VectorXd rhs = Eigen::VectorXd::Zero(3 * k);
    for (int i = 0; i < k; ++i) {
      const int s = state[static_cast<std::size_t>(i)];
      const int n = 3 * i, t = n + 1, t2 = n + 2;
      a(t2, t2) = 1.0;  // lambda_t2 = 0 (nothing loads it)
      if (s == 0) {     // separate: lambda = 0
        a(n, n) = 1.0;
        a(t, t) = 1.0;
      } else if (s == 1) {  // stick: v_n = 0, v_t1 = 0
        a.row(n) = w.row(n);
        rhs[n] = -b[n];
        a.row(t) = w.row(t);
        rhs[t] = -b[t];
      } else {                                    // slip: v_n = 0, lambda_t1 = -+ mu lambda_n
        const double sign = s == 2 ? 1.0 : -1.0;  // slip velocity along +t1 or -t1
        a.row(n) = w.row(n);
        rhs[n] = -b[n];
        a(t, t) = 1.0;
        a(t, n) = sign * mu[static_cast<std::size_t>(i)];
      }
    }
    Eigen::FullPivLU<Eigen::MatrixXd> lu(a);
    if (!lu.isInvertible()) continue;
    const Eigen::VectorXd lambda = lu.solve(rhs);
    const Eigen::VectorXd v = w * lambda + b;
    bool ok = true;
    const double eps = 1e-12;
    for (int i = 0; i < k && ok; ++i) {
      const int s = state[static_cast<std::size_t>(i)];
      const int n = 3 * i, t = n + 1;
      const double m = mu[static_cast<std::size_t>(i)];
      if (s == 0) ok = v[n] >= -eps;
      if (s == 1) ok = lambda[n] >= -eps && std::abs(lambda[t]) <= m * lambda[n] + eps;
      if (s == 2) ok = lambda[n] >= -eps && v[t] >= -eps;
      if (s == 3) ok = lambda[n] >= -eps && v[t] <= eps;
    }
    if (ok) return lambda;
  }
  return {};
}

TEST(FrictionSolver, CoupledContactsMatchTheEnumeratedSolution) {
  std::mt19937 rng(12);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 40; ++trial) {
    const int k = 3 + trial % 2;
    // Normal and t1 rows coupled through a random SPD matrix; t2 uncoupled.
    const Eigen::MatrixXd w2 = random_spd(2 * k, rng, 0.3);
    Eigen::MatrixXd w = Eigen::MatrixXd::Zero(3 * k, 3 * k);
    for (int i = 0; i < k; ++i) {
      for (int j = 0; j < k; ++j)
        for (int a = 0; a < 2; ++a)
          for (int c = 0; c < 2; ++c) w(3 * i + a, 3 * j + c) = w2(2 * i + a, 2 * j + c);
      w(3 * i + 2, 3 * i + 2) = 1.0;
    }
    Eigen::VectorXd b = Eigen::VectorXd::Zero(3 * k);
    std::vector<double> mu;
    for (int i = 0; i < k; ++i) {
      b[3 * i] = g(rng) - 0.5;
      b[3 * i + 1] = g(rng);
      mu.push_back(0.05 + 0.25 * (i % 3) / 2.0);
    }
    const Eigen::VectorXd reference = enumerate_planar(w, b, mu);
    ASSERT_EQ(reference.size(), 3 * k) << "no enumerated solution, trial " << trial;
    for (const bool active_set : {false, true}) {
      FrictionSolverOptions options;
      options.tolerance = 1e-13;
      options.max_iterations = 5000;
      options.active_set = active_set;
      const FrictionSolution s = solve_coulomb_friction(w, b, mu, {}, options);
      ASSERT_TRUE(s.converged) << trial;
      EXPECT_LT((s.impulse - reference).norm(), 1e-9 * (reference.norm() + 1.0))
          << "trial " << trial << (active_set ? ", active set" : ", sweeps only");
    }
  }
}

TEST(FrictionSolver, ManyCoupledThreeDimensionalContactsSatisfyCoulomb) {
  std::mt19937 rng(13);
  std::normal_distribution<double> g;
  for (int trial = 0; trial < 10; ++trial) {
    const int k = 8;
    const Eigen::MatrixXd w = random_spd(3 * k, rng, 0.5);
    Eigen::VectorXd b(3 * k);
    for (int i = 0; i < 3 * k; ++i) b[i] = g(rng) - (i % 3 == 0 ? 0.5 : 0.0);
    const std::vector<double> mu(static_cast<std::size_t>(k), 0.3);
    FrictionSolverOptions options;
    options.tolerance = 1e-12;
    options.max_iterations = 5000;
    const FrictionSolution s = solve_coulomb_friction(w, b, mu, {}, options);
    ASSERT_TRUE(s.converged) << "residual " << s.residual;
    EXPECT_NEAR(coulomb_residual(w, b, mu, s.impulse), s.residual, 1e-12);
    expect_coulomb(w, b, mu, s.impulse, 1e-8);
  }
}

TEST(FrictionSolver, WarmStartFromThePreviousStepConvergesFasterInGaussSeidel) {
  std::mt19937 rng(14);
  std::normal_distribution<double> g;
  const int k = 20;
  // A chain-like compliance: neighbouring contacts strongly coupled, as along a rod.
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(3 * k, 3 * k);
  for (int i = 0; i < 3 * k; ++i)
    for (int j = 0; j < 3 * k; ++j) w(i, j) = std::exp(-std::abs(i / 3 - j / 3) / 3.0) * (i % 3 == j % 3 ? 1.0 : 0.0);
  w += 0.05 * Eigen::MatrixXd::Identity(3 * k, 3 * k);
  Eigen::VectorXd b(3 * k);
  for (int i = 0; i < 3 * k; ++i) b[i] = (i % 3 == 0 ? -1.0 : 0.3 * g(rng));
  const std::vector<double> mu(static_cast<std::size_t>(k), 0.1);
  FrictionSolverOptions sweeps_only;
  sweeps_only.active_set = false;
  const FrictionSolution previous = solve_coulomb_friction(w, b, mu, {}, sweeps_only);
  ASSERT_TRUE(previous.converged);
  Eigen::VectorXd b_next = b;
  for (int i = 0; i < 3 * k; ++i) b_next[i] += 0.01 * g(rng);
  const FrictionSolution cold = solve_coulomb_friction(w, b_next, mu, {}, sweeps_only);
  const FrictionSolution warm = solve_coulomb_friction(w, b_next, mu, previous.impulse, sweeps_only);
  ASSERT_TRUE(cold.converged);
  ASSERT_TRUE(warm.converged);
  EXPECT_LT(warm.iterations, cold.iterations);
  EXPECT_LT((warm.impulse - cold.impulse).norm(), 1e-6 * cold.impulse.norm());
  std::cout << "iterations cold " << cold.iterations << ", warm " << warm.iterations << "\n";
}

// A 0.9 mm nitinol wire of 20 nodes 2 mm apart resting on a plane, backward Euler with dt = 1 ms:
// A = M / dt^2 + K (discrete Euler-Bernoulli bending), W = A^-1 for the normal and lateral rows.
// The contacts are strongly coupled; the solve must still converge to a Coulomb solution, in which
// the stiff wire rests on a few of its nodes only.
TEST(FrictionSolver, StronglyCoupledContactsAlongAStiffWireConverge) {
  const int k = 20;
  const double young = 50e9, diameter = 0.0009, spacing = 0.002, density = 6450, dt = 0.001;
  const double bending = young * std::numbers::pi * std::pow(diameter, 4) / 64.0;
  const double mass = density * std::numbers::pi * diameter * diameter / 4.0 * spacing;
  Eigen::MatrixXd second_difference = Eigen::MatrixXd::Zero(k - 2, k);
  for (int i = 0; i + 2 < k; ++i) second_difference.row(i).segment<3>(i) << 1.0, -2.0, 1.0;
  const Eigen::MatrixXd a = mass / (dt * dt) * Eigen::MatrixXd::Identity(k, k) +
                            bending / std::pow(spacing, 3) * second_difference.transpose() * second_difference;
  const Eigen::MatrixXd compliance = a.inverse();
  Eigen::MatrixXd w = Eigen::MatrixXd::Zero(3 * k, 3 * k);
  Eigen::VectorXd b(3 * k);
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      w(3 * i, 3 * j) = compliance(i, j);
      w(3 * i + 1, 3 * j + 1) = compliance(i, j);
    }
    w(3 * i + 2, 3 * i + 2) = dt * dt / mass;  // axial: stiff, local
    b.segment<3>(3 * i) << -9.81 * dt * dt * (1.0 + 0.3 * std::sin(i)), 0.2 * 9.81 * dt * dt, 0.05 * 9.81 * dt * dt;
  }
  const std::vector<double> mu(static_cast<std::size_t>(k), 0.1);
  FrictionSolverOptions options;
  options.tolerance = 1e-6;
  options.max_iterations = 2000;
  const FrictionSolution s = solve_coulomb_friction(w, b, mu, {}, options);
  ASSERT_TRUE(s.converged) << "residual " << s.residual;
  expect_coulomb(w, b, mu, s.impulse, 1e-5);
  // The same solution from Gauss-Seidel alone, which needs far more sweeps here.
  FrictionSolverOptions sweeps_only = options;
  sweeps_only.active_set = false;
  sweeps_only.tolerance = 1e-10;
  sweeps_only.max_iterations = 100000;
  const FrictionSolution plain = solve_coulomb_friction(w, b, mu, {}, sweeps_only);
  ASSERT_TRUE(plain.converged) << "residual " << plain.residual;
  EXPECT_LT((s.impulse - plain.impulse).norm(), 1e-4 * plain.impulse.norm());
  EXPECT_TRUE(s.refined);
  EXPECT_LT(s.iterations, plain.iterations);
  std::cout << "stiff wire, 20 contacts: " << s.iterations << " sweeps with the active-set refinement, "
            << plain.iterations << " without\n";
}

// The active-set refinement's Newton steps: a sliding contact coupled to a stuck one and to a separated one, from
// a cold start, is solved exactly (residual at round-off) before any sweep, with the friction force opposite to
// the sliding velocity and of magnitude mu lambda_n.
TEST(FrictionSolver, ActiveSetRefinementSolvesSlidingCoupledContactsExactly) {
  std::mt19937 rng(15);
  const int k = 3;
  const Eigen::MatrixXd w = random_spd(3 * k, rng, 0.4);
  Eigen::VectorXd b(3 * k);
  b << -1.0, 2.0, 1.0,  // pressed in and driven sideways hard: slides
      -1.0, 0.01, 0.0,  // pressed in, barely driven: sticks
      1.0, 0.3, 0.0;    // moving away: separates
  const std::vector<double> mu = {0.2, 0.5, 0.3};
  FrictionSolverOptions options;
  options.tolerance = 1e-14;
  const FrictionSolution s = solve_coulomb_friction(w, b, mu, {}, options);
  ASSERT_TRUE(s.converged) << "residual " << s.residual;
  expect_coulomb(w, b, mu, s.impulse, 1e-12);
  FrictionSolverOptions sweeps_only = options;
  sweeps_only.active_set = false;
  sweeps_only.max_iterations = 100000;
  const FrictionSolution plain = solve_coulomb_friction(w, b, mu, {}, sweeps_only);
  ASSERT_TRUE(plain.converged);
  EXPECT_LT((s.impulse - plain.impulse).norm(), 1e-10 * plain.impulse.norm());
  const Eigen::VectorXd v = w * s.impulse + b;
  EXPECT_GT(v.segment<2>(1).norm(), 0.1);  // contact 0 slides, on the cone's boundary
  EXPECT_NEAR(s.impulse.segment<2>(1).norm(), mu[0] * s.impulse[0], 1e-12);
  EXPECT_LT(v.segment<3>(3).norm(), 1e-12);  // contact 1 sticks, inside the cone
  EXPECT_LT(s.impulse.segment<2>(4).norm(), mu[1] * s.impulse[3]);
  EXPECT_EQ(s.impulse.segment<3>(6).norm(), 0.0);  // contact 2 separates
  EXPECT_GT(v[6], 0.0);
  EXPECT_TRUE(s.refined);
  EXPECT_EQ(s.iterations, 0);
  std::cout << "refined: " << s.refined << " after " << s.iterations << " sweeps; sweeps alone: " << plain.iterations
            << "\n";
}

TEST(FrictionSolver, RejectsInconsistentInput) {
  const Eigen::MatrixXd w = Eigen::MatrixXd::Identity(3, 3);
  const Eigen::VectorXd b = Eigen::Vector3d(-1, 0, 0);
  EXPECT_THROW(solve_coulomb_friction(w, b, std::vector<double>{-0.1}), std::invalid_argument);
  EXPECT_THROW(solve_coulomb_friction(w, b, std::vector<double>{0.1, 0.1}), std::invalid_argument);
}

}  // namespace
}  // namespace mcrsim
