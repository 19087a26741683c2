#include "mcrsim/rod/block_tridiagonal.hpp"

#include <algorithm>
#include <cmath>

#include "mcrsim/core/kernel.hpp"

namespace mcrsim {

namespace {

// Elimination step K of a 6x6 LU with partial pivoting; the loop bounds are constants, so each step unrolls.
template <int K>
bool eliminate(Matrix6d& lu, int* perm, double tiny) {
  int p = K;
  for (int i = K + 1; i < 6; ++i) {
    if (std::abs(lu(i, K)) > std::abs(lu(p, K))) p = i;
  }
  if (!(std::abs(lu(p, K)) > tiny)) return false;
  if (p != K) {
    lu.row(p).swap(lu.row(K));
    std::swap(perm[p], perm[K]);
  }
  const double inv = 1.0 / lu(K, K);
  for (int i = K + 1; i < 6; ++i) {
    const double f = lu(i, K) * inv;
    lu(i, K) = f;
    for (int j = K + 1; j < 6; ++j) lu(i, j) -= f * lu(K, j);
  }
  return true;
}

}  // namespace

bool Lu6::compute(const Matrix6d& a) {
  lu_ = a;
  const double scale = a.cwiseAbs().maxCoeff();
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  for (int i = 0; i < 6; ++i) perm_[i] = i;
  const double tiny = 1e-14 * scale;
  return eliminate<0>(lu_, perm_, tiny) && eliminate<1>(lu_, perm_, tiny) && eliminate<2>(lu_, perm_, tiny) &&
         eliminate<3>(lu_, perm_, tiny) && eliminate<4>(lu_, perm_, tiny) && eliminate<5>(lu_, perm_, tiny);
}

void Lu6::solve_in_place(Matrix6d& b) const {
  // The same substitutions as for one column, on whole rows: six right-hand sides at a time.
  Eigen::Matrix<double, 6, 6, Eigen::RowMajor> y;
  for (int i = 0; i < 6; ++i) {
    y.row(i) = b.row(perm_[i]);
    for (int j = 0; j < i; ++j) y.row(i) -= lu_(i, j) * y.row(j);
  }
  for (int i = 5; i >= 0; --i) {
    for (int j = i + 1; j < 6; ++j) y.row(i) -= lu_(i, j) * y.row(j);
    y.row(i) /= lu_(i, i);
  }
  b = y;
}

void BlockTridiagonal::resize(int nodes) {
  const auto n = static_cast<std::size_t>(nodes);
  diag_.resize(n);
  lower_.resize(n);
  upper_.resize(n);
  pivots_.resize(n);
  inverse_.resize(n);
  coupling_.resize(n);
  first_ = 0;
  set_zero();
}

void BlockTridiagonal::set_zero() {
  for (std::size_t i = static_cast<std::size_t>(first_); i < diag_.size(); ++i) {
    diag_[i].setZero();
    lower_[i].setZero();
    upper_[i].setZero();
  }
}

MCRSIM_KERNEL void BlockTridiagonal::multiply(const std::vector<Vector6d>& x, std::vector<Vector6d>& y) const {
  const std::size_t n = diag_.size();
  const auto first = static_cast<std::size_t>(first_);
  y.resize(n);
  for (std::size_t i = 0; i < first; ++i) y[i].setZero();
  for (std::size_t i = first; i < n; ++i) {
    y[i] = diag_[i] * x[i];
    if (i > first) y[i] += lower_[i] * x[i - 1];
    if (i + 1 < n) y[i] += upper_[i] * x[i + 1];
  }
}

void BlockTridiagonal::fix_node(int node) {
  if (node < first_) return;
  const auto i = static_cast<std::size_t>(node);
  diag_[i].setIdentity();
  lower_[i].setZero();
  upper_[i].setZero();
  if (i > 0) upper_[i - 1].setZero();
  if (i + 1 < diag_.size()) lower_[i + 1].setZero();
}

MCRSIM_KERNEL bool BlockTridiagonal::factor() {
  const std::size_t n = diag_.size();
  const auto first = static_cast<std::size_t>(first_);
  Matrix6d pivot;
  for (std::size_t i = first; i < n; ++i) {
    pivot = diag_[i];
    if (i > first) pivot.noalias() -= lower_[i] * coupling_[i - 1];
    if (!pivots_[i].compute(pivot)) return false;
    inverse_[i].setIdentity();
    pivots_[i].solve_in_place(inverse_[i]);
    if (i + 1 < n) coupling_[i].noalias() = inverse_[i] * upper_[i];
  }
  return true;
}

MCRSIM_KERNEL void BlockTridiagonal::solve(std::vector<Vector6d>& b) const {
  const auto first = static_cast<std::size_t>(first_);
  for (std::size_t i = 0; i < first; ++i) b[i].setZero();
  solve_from(b, first_, first_);
}

MCRSIM_KERNEL void BlockTridiagonal::solve_from(std::vector<Vector6d>& b, int needed, int nonzero) const {
  const std::size_t n = diag_.size();
  const auto low = static_cast<std::size_t>(std::max(needed, first_));
  const auto start = std::max(low, static_cast<std::size_t>(nonzero));
  // Below `start` the right-hand side is zero, and so is the forward sweep's result: it starts at `start` as if
  // that row had no lower coupling.
  Vector6d rhs;
  for (std::size_t i = start; i < n; ++i) {
    rhs = b[i];
    if (i > start) rhs.noalias() -= lower_[i] * b[i - 1];
    b[i].noalias() = inverse_[i] * rhs;
  }
  for (std::size_t i = n - 1; i-- > low;) b[i].noalias() -= coupling_[i] * b[i + 1];
}

}  // namespace mcrsim
