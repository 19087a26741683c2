// The backward model: pseudo-inverse solutions, field-and-gradient solves and current limits.
#include <gtest/gtest.h>

#include <Eigen/SVD>
#include <random>

#include "mcrsim/field/currents.hpp"

namespace mcrsim {
namespace {

Eigen::MatrixXd random_matrix(Eigen::Index rows, Eigen::Index cols, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::normal_distribution<double> d(0.0, 1e-3);
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < m.size(); ++i) m.data()[i] = d(rng);
  return m;
}

Eigen::VectorXd svd_pinv_solve(const Eigen::MatrixXd& M, const Eigen::VectorXd& b) {
  return Eigen::JacobiSVD<Eigen::MatrixXd>(M, Eigen::ComputeThinU | Eigen::ComputeThinV).solve(b);
}

TEST(Currents, RedundantSystemGetsTheMinimumNormPseudoInverseSolution) {
  const FieldActuation A = random_matrix(3, 6, 1);
  const Eigen::Vector3d b(0.01, -0.02, 0.015);
  const CurrentSolution s = currents_for_field(A, b);
  const Eigen::VectorXd ref = svd_pinv_solve(A, b);
  EXPECT_LT((s.currents - ref).norm(), 1e-10 * ref.norm());
  EXPECT_LT(s.field_error, 1e-14);
  EXPECT_FALSE(s.is_saturated());
}

TEST(Currents, RankDeficientSystemMatchesTheSvdPseudoInverse) {
  FieldActuation A = random_matrix(3, 3, 2);
  A.col(2) = 2.0 * A.col(0);  // two coils that make the same field shape
  const Eigen::Vector3d b(0.01, 0.0, -0.01);
  const CurrentSolution s = currents_for_field(A, b);
  const Eigen::VectorXd ref = svd_pinv_solve(A, b);
  EXPECT_LT((s.currents - ref).norm(), 1e-9 * ref.norm());
  // The achieved field is the projection of b onto the reachable plane, so the residual is orthogonal to it.
  const Eigen::Vector3d residual = A * s.currents - b;
  EXPECT_LT(std::abs(residual.dot(A.col(0))), 1e-12 * residual.norm() * A.col(0).norm() + 1e-20);
  EXPECT_LT(std::abs(residual.dot(A.col(1))), 1e-12 * residual.norm() * A.col(1).norm() + 1e-20);
}

TEST(Currents, FieldAndGradientTogetherWithEightCoilsAreExact) {
  const FieldActuation A = random_matrix(3, 8, 3);
  const GradientActuation G = random_matrix(5, 8, 4) * 10.0;
  const Eigen::Vector3d b(0.01, 0.02, -0.005);
  PackedGradient g;
  g << 0.1, -0.2, 0.05, 0.3, -0.1;
  const CurrentSolution s = currents_for_field_and_gradient(A, G, b, g, 0.01);
  EXPECT_LT(s.field_error, 1e-12);
  EXPECT_LT(s.gradient_error, 1e-10);
  // Weight 0 on the gradient is the field-only minimum-norm answer.
  const CurrentSolution field_only = currents_for_field_and_gradient(A, G, b, g, 0.0);
  EXPECT_LT((field_only.currents - currents_for_field(A, b).currents).norm(), 1e-9 * field_only.currents.norm());
}

TEST(Currents, ScalingAtTheLimitKeepsTheFieldDirectionAndReportsTheCoil) {
  const FieldActuation A = random_matrix(3, 3, 5);
  const Eigen::Vector3d b(0.01, 0.02, -0.005);
  const Eigen::VectorXd free = currents_for_field(A, b).currents;
  Eigen::Index worst = 0;
  const double peak = free.cwiseAbs().maxCoeff(&worst);
  const Eigen::VectorXd limits = Eigen::VectorXd::Constant(3, 0.5 * peak);
  const CurrentSolution s = currents_for_field(A, b, limits, SaturationPolicy::scale);
  ASSERT_EQ(s.saturated.size(), 1u);
  EXPECT_EQ(s.saturated[0], worst);
  EXPECT_NEAR(s.currents.cwiseAbs().maxCoeff(), 0.5 * peak, 1e-12 * peak);
  const Eigen::Vector3d achieved = A * s.currents;
  EXPECT_NEAR(achieved.normalized().dot(b.normalized()), 1.0, 1e-12);
  EXPECT_NEAR(s.field_error, 0.5 * b.norm(), 1e-12 * b.norm());
}

// The bounded least-squares optimum by brute force: every coil at -limit, +limit or free (3^n cases).
double best_bounded_error(const Eigen::MatrixXd& A, const Eigen::Vector3d& b, const Eigen::VectorXd& limits) {
  const Eigen::Index n = A.cols();
  int cases = 1;
  for (Eigen::Index j = 0; j < n; ++j) cases *= 3;
  double best = b.norm();
  for (int code = 0; code < cases; ++code) {
    int rest = code;
    std::vector<int> st(static_cast<std::size_t>(n));
    for (auto& s : st) {
      s = rest % 3 - 1;
      rest /= 3;
    }
    Eigen::Vector3d rhs = b;
    std::vector<Eigen::Index> free;
    Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (st[static_cast<std::size_t>(j)] == 0) {
        free.push_back(j);
      } else {
        x[j] = st[static_cast<std::size_t>(j)] * limits[j];
        rhs -= A.col(j) * x[j];
      }
    }
    if (!free.empty()) {
      Eigen::MatrixXd Af(3, static_cast<Eigen::Index>(free.size()));
      for (std::size_t f = 0; f < free.size(); ++f) Af.col(static_cast<Eigen::Index>(f)) = A.col(free[f]);
      const Eigen::VectorXd xf = svd_pinv_solve(Af, rhs);
      for (std::size_t f = 0; f < free.size(); ++f) x[free[f]] = xf[static_cast<Eigen::Index>(f)];
    }
    if ((x.cwiseAbs() - limits).maxCoeff() > 1e-12 * limits.maxCoeff()) continue;
    best = std::min(best, (A * x - b).norm());
  }
  return best;
}

TEST(Currents, ClippingFindsTheBestFieldWithinTheLimits) {
  for (unsigned seed = 10; seed < 30; ++seed) {
    const FieldActuation A = random_matrix(3, 4, seed);
    const Eigen::Vector3d b(0.01, 0.02, -0.005);
    const Eigen::VectorXd free = currents_for_field(A, b).currents;
    const Eigen::VectorXd limits = Eigen::VectorXd::Constant(4, 0.6 * free.cwiseAbs().maxCoeff());
    const CurrentSolution clip = currents_for_field(A, b, limits, SaturationPolicy::clip);
    const CurrentSolution scale = currents_for_field(A, b, limits, SaturationPolicy::scale);
    EXPECT_TRUE(clip.is_saturated());
    EXPECT_LE(clip.currents.cwiseAbs().maxCoeff(), limits[0] * (1 + 1e-12)) << seed;
    EXPECT_LE(clip.field_error, scale.field_error * (1 + 1e-9)) << seed;
    EXPECT_NEAR(clip.field_error, best_bounded_error(A, b, limits), 1e-9 * b.norm()) << seed;
  }
}

}  // namespace
}  // namespace mcrsim
