#include "mcrsim/rod/block_tridiagonal.hpp"

#include <cmath>

namespace mcrsim {

void BlockTridiagonal::resize(int nodes) {
  const auto n = static_cast<std::size_t>(nodes);
  diag_.resize(n);
  lower_.resize(n);
  upper_.resize(n);
  pivots_.resize(n);
  coupling_.resize(n);
  set_zero();
}

void BlockTridiagonal::set_zero() {
  for (std::size_t i = 0; i < diag_.size(); ++i) {
    diag_[i].setZero();
    lower_[i].setZero();
    upper_[i].setZero();
  }
}

void BlockTridiagonal::multiply(const std::vector<Vector6d>& x, std::vector<Vector6d>& y) const {
  const std::size_t n = diag_.size();
  y.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    y[i] = diag_[i] * x[i];
    if (i > 0) y[i] += lower_[i] * x[i - 1];
    if (i + 1 < n) y[i] += upper_[i] * x[i + 1];
  }
}

void BlockTridiagonal::fix_node(int node) {
  const auto i = static_cast<std::size_t>(node);
  diag_[i].setIdentity();
  lower_[i].setZero();
  upper_[i].setZero();
  if (i > 0) upper_[i - 1].setZero();
  if (i + 1 < diag_.size()) lower_[i + 1].setZero();
}

bool BlockTridiagonal::factor() {
  const std::size_t n = diag_.size();
  Matrix6d pivot;
  for (std::size_t i = 0; i < n; ++i) {
    pivot = diag_[i];
    if (i > 0) pivot.noalias() -= lower_[i] * coupling_[i - 1];
    if (!pivot.allFinite()) return false;
    pivots_[i].compute(pivot);
    // A pivot whose LU has a vanishing diagonal entry relative to its size is singular.
    const auto& lu = pivots_[i].matrixLU();
    const double scale = pivot.cwiseAbs().maxCoeff();
    if (!(scale > 0.0) || lu.diagonal().cwiseAbs().minCoeff() < 1e-14 * scale) return false;
    if (i + 1 < n) coupling_[i] = pivots_[i].solve(upper_[i]);
  }
  return true;
}

void BlockTridiagonal::solve(std::vector<Vector6d>& b) const {
  const std::size_t n = diag_.size();
  Vector6d rhs;
  for (std::size_t i = 0; i < n; ++i) {
    rhs = b[i];
    if (i > 0) rhs.noalias() -= lower_[i] * b[i - 1];
    b[i] = pivots_[i].solve(rhs);
  }
  for (std::size_t i = n - 1; i-- > 0;) b[i].noalias() -= coupling_[i] * b[i + 1];
}

}  // namespace mcrsim
