// The block-tridiagonal solver (rod/block_tridiagonal.hpp): against a dense LU, with pivoting and singular blocks,
// with leading rows left out, and against its plain twin (block_tridiagonal_reference.hpp) on random rod-like
// matrices.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <limits>
#include <random>

#include "mcrsim/rod/block_tridiagonal.hpp"
#include "mcrsim/rod/block_tridiagonal_reference.hpp"

namespace mcrsim {
namespace {

TEST(BlockTridiagonal, SolvesLikeADenseLU) {
  std::mt19937 rng(1);
  const int n = 7;
  BlockTridiagonal A;
  A.resize(n);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  for (int i = 0; i < n; ++i) {
    A.diag(i) = Matrix6d::Random() + 8.0 * Matrix6d::Identity();
    dense.block<6, 6>(6 * i, 6 * i) = A.diag(i);
    if (i > 0) {
      A.lower(i) = Matrix6d::Random();
      dense.block<6, 6>(6 * i, 6 * (i - 1)) = A.lower(i);
    }
    if (i + 1 < n) {
      A.upper(i) = Matrix6d::Random();
      dense.block<6, 6>(6 * i, 6 * (i + 1)) = A.upper(i);
    }
  }
  Eigen::VectorXd b = Eigen::VectorXd::Random(6 * n);
  std::vector<Vector6d> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = b.segment<6>(6 * i);
  ASSERT_TRUE(A.factor());
  A.solve(x);
  const Eigen::VectorXd ref = dense.lu().solve(b);
  for (int i = 0; i < n; ++i) EXPECT_LT((x[static_cast<std::size_t>(i)] - ref.segment<6>(6 * i)).norm(), 1e-12);

  // A right-hand side zero below node 4, the solution wanted from node 2 on (the contact compliance's partial
  // solves): the same entries as the full solve, bit for bit.
  std::vector<Vector6d> full(static_cast<std::size_t>(n), Vector6d::Zero()), partial = full;
  for (int i = 4; i < n; ++i)
    full[static_cast<std::size_t>(i)] = partial[static_cast<std::size_t>(i)] = Vector6d::Random();
  A.solve(full);
  A.solve_from(partial, 2, 4);
  for (int i = 2; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    EXPECT_EQ(partial[u], full[u]) << "node " << i;
  }
  EXPECT_EQ(partial[1], Vector6d::Zero());  // below `needed`: left as it was
}

// Blocks whose inverse needs row exchanges (zero diagonal, entries of very different sizes, as between the
// translation and rotation rows of a rod) factorise and solve to rounding; a singular block is reported.
TEST(BlockTridiagonal, PivotsAndReportsSingularBlocks) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const int n = 4;
  BlockTridiagonal A;
  A.resize(n);
  Eigen::MatrixXd dense = Eigen::MatrixXd::Zero(6 * n, 6 * n);
  for (int i = 0; i < n; ++i) {
    Matrix6d d = Matrix6d::Zero();
    for (int r = 0; r < 6; ++r) {
      d(r, (r + 1 + i) % 6) = 2.0 + u(rng);  // a permutation: every diagonal entry is zero
      d(r, (r + 3) % 6) += 0.1 * u(rng);
    }
    d.topRows<3>() *= 1e6;
    A.diag(i) = d;
    dense.block<6, 6>(6 * i, 6 * i) = d;
    if (i > 0) {
      A.lower(i) = 0.01 * Matrix6d::Random();
      dense.block<6, 6>(6 * i, 6 * (i - 1)) = A.lower(i);
    }
    if (i + 1 < n) {
      A.upper(i) = 0.01 * Matrix6d::Random();
      dense.block<6, 6>(6 * i, 6 * (i + 1)) = A.upper(i);
    }
  }
  const Eigen::VectorXd b = Eigen::VectorXd::Random(6 * n);
  std::vector<Vector6d> x(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) x[static_cast<std::size_t>(i)] = b.segment<6>(6 * i);
  ASSERT_TRUE(A.factor());
  A.solve(x);
  Eigen::VectorXd solved(6 * n);
  for (int i = 0; i < n; ++i) solved.segment<6>(6 * i) = x[static_cast<std::size_t>(i)];
  EXPECT_LT((dense * solved - b).norm(), 1e-9 * b.norm());

  A.diag(2).row(4) = A.diag(2).row(1) / 1e6;  // rank 5: the Schur complement of row block 2 is singular
  A.lower(2).row(4) = A.lower(2).row(1) / 1e6;
  A.upper(2).row(4) = A.upper(2).row(1) / 1e6;
  EXPECT_FALSE(A.factor());
  A.diag(2)(0, 0) = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(A.factor());
}

// Rows below first() are left out: set_zero and fix_node do not touch them, multiply gives zero there and reads x
// only from first() on, and the factorisation solves the system of the remaining rows.
TEST(BlockTridiagonal, RowsBelowFirstAreLeftOut) {
  const int n = 5;
  BlockTridiagonal A;
  A.resize(n);
  for (int i = 0; i < n; ++i) {
    A.diag(i) = Matrix6d::Random() + 8.0 * Matrix6d::Identity();
    if (i > 0) A.lower(i) = Matrix6d::Random();
    if (i + 1 < n) A.upper(i) = Matrix6d::Random();
  }
  const Matrix6d kept = A.diag(1);
  A.set_first(2);
  A.fix_node(1);
  EXPECT_EQ(A.diag(1), kept);
  std::vector<Vector6d> x(static_cast<std::size_t>(n), Vector6d::Ones()), y;
  x[1] = Vector6d::Constant(std::numeric_limits<double>::quiet_NaN());  // never read
  A.multiply(x, y);
  EXPECT_EQ(y[0], Vector6d::Zero());
  EXPECT_EQ(y[1], Vector6d::Zero());
  for (int i = 2; i < n; ++i) EXPECT_TRUE(y[static_cast<std::size_t>(i)].allFinite());
  ASSERT_TRUE(A.factor());
  std::vector<Vector6d> solved = y;
  A.solve(solved);
  EXPECT_EQ(solved[0], Vector6d::Zero());
  for (int i = 2; i < n; ++i) EXPECT_LT((solved[static_cast<std::size_t>(i)] - Vector6d::Ones()).norm(), 1e-12);
  A.set_zero();
  EXPECT_EQ(A.diag(1), kept);
  EXPECT_EQ(A.diag(2), Matrix6d::Zero());
}

// The fast factorisation (3x3-block Schur inverses where well conditioned, Gauss-Jordan otherwise) and solve against
// the plain block Thomas algorithm with Eigen's LU, on random matrices shaped like a rod's Newton matrix: the
// translation rows 1e6 times the rotation rows, symmetric positive definite diagonal blocks, leading rows left out.
// They agree to rounding (measured 7e-16 of the largest entry).
TEST(BlockTridiagonal, MatchesThePlainReference) {
  std::mt19937 rng(17);
  std::uniform_int_distribution<int> size(1, 40);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k < 100; ++k) {
    const int n = size(rng);
    const int first = k % 3 == 0 ? std::min(n - 1, k % 5) : 0;
    Eigen::Matrix<double, 6, 1> row_scale;
    row_scale << 1e6, 1e6, 1e6, 1.0, 1.0, 1.0;
    const auto random_block = [&] {
      Matrix6d m;
      for (int r = 0; r < 6; ++r)
        for (int c = 0; c < 6; ++c) m(r, c) = unit(rng);
      return m;
    };
    BlockTridiagonal A;
    A.resize(n);
    A.set_first(first);
    for (int i = 0; i < n; ++i) {
      const Matrix6d g = random_block();
      A.diag(i) = row_scale.asDiagonal() * (g * g.transpose() + 12.0 * Matrix6d::Identity());
      if (i > 0) A.lower(i) = row_scale.asDiagonal() * random_block();
      if (i + 1 < n) A.upper(i) = row_scale.asDiagonal() * random_block();
    }
    std::vector<Vector6d> b(static_cast<std::size_t>(n));
    for (Vector6d& v : b) v = row_scale.asDiagonal() * Vector6d(random_block().col(0));
    const std::optional<std::vector<Vector6d>> ref = solve_block_tridiagonal_reference(A, b);
    ASSERT_TRUE(ref.has_value());
    ASSERT_TRUE(A.factor());
    std::vector<Vector6d> x = b;
    A.solve(x);
    double largest = 0.0;
    for (int i = first; i < n; ++i)
      largest = std::max(largest, (*ref)[static_cast<std::size_t>(i)].cwiseAbs().maxCoeff());
    for (int i = first; i < n; ++i) {
      const auto u = static_cast<std::size_t>(i);
      EXPECT_LT((x[u] - (*ref)[u]).cwiseAbs().maxCoeff(), 4e-15 * largest) << "case " << k << " node " << i;
    }
    for (int i = 0; i < first; ++i) {
      EXPECT_EQ(x[static_cast<std::size_t>(i)], Vector6d::Zero());
      EXPECT_EQ((*ref)[static_cast<std::size_t>(i)], Vector6d::Zero());
    }
  }
}

// Both report the same singular pivot: a diagonal block of rank 5 with no coupling.
TEST(BlockTridiagonal, ReferenceAgreesOnSingularPivots) {
  BlockTridiagonal A;
  A.resize(3);
  for (int i = 0; i < 3; ++i) A.diag(i) = Matrix6d::Identity();
  A.diag(1)(4, 4) = 0.0;
  EXPECT_FALSE(A.factor());
  EXPECT_FALSE(solve_block_tridiagonal_reference(A, std::vector<Vector6d>(3, Vector6d::Ones())).has_value());
}

}  // namespace
}  // namespace mcrsim
