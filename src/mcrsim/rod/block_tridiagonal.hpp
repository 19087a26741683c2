#pragma once
// Block-tridiagonal matrix of 6x6 node blocks and its O(n) block LU (block Thomas algorithm). The Newton
// matrix of a rod couples each node only to its neighbours, so one factorisation costs n inversions of 6x6 blocks. The
// factorisation is kept for further solves (the contact compliance needs one solve per contact direction).
#include <Eigen/Core>
#include <vector>

#include "mcrsim/core/value_types.hpp"

namespace mcrsim {

class BlockTridiagonal {
 public:
  void resize(int nodes);  // all blocks zero, first() = 0
  void set_zero();
  int size() const { return static_cast<int>(diag_.size()); }

  Matrix6d& diag(int i) { return diag_[static_cast<std::size_t>(i)]; }
  Matrix6d& lower(int i) { return lower_[static_cast<std::size_t>(i)]; }  // A(i, i-1), i >= 1
  Matrix6d& upper(int i) { return upper_[static_cast<std::size_t>(i)]; }  // A(i, i+1), i < n-1
  const Matrix6d& diag(int i) const { return diag_[static_cast<std::size_t>(i)]; }
  const Matrix6d& lower(int i) const { return lower_[static_cast<std::size_t>(i)]; }
  const Matrix6d& upper(int i) const { return upper_[static_cast<std::size_t>(i)]; }

  // y = A x
  void multiply(const std::vector<Vector6d>& x, std::vector<Vector6d>& y) const;
  // Makes node i a Dirichlet node: identity row, zero coupling column.
  void fix_node(int i);

  // Nodes below `first` are left out (their unknowns are zero): the rod's leading prescribed nodes, e.g. the part
  // of the instrument still outside the body. Their rows are neither zeroed, fixed, factorised nor solved, and
  // multiply() gives zero there and reads x only from `first` on.
  void set_first(int first) { first_ = first; }
  int first() const { return first_; }

  // Factorises A; false when a pivot block is singular or not finite.
  bool factor();
  // Solves A x = b in place (after factor()).
  void solve(std::vector<Vector6d>& b) const;
  // The same solve when only the solution from node `needed` on is wanted and the right-hand side is zero below
  // node `nonzero` (>= needed): the forward sweep starts at `nonzero`, the backward sweep stops at `needed`.
  // The entries from `needed` on are exactly those of solve(); b must be zero from `needed` to `nonzero`, and
  // the entries below `needed` are left as they are.
  void solve_from(std::vector<Vector6d>& b, int needed, int nonzero) const;

 private:
  std::vector<Matrix6d> diag_, lower_, upper_;
  int first_ = 0;
  std::vector<Matrix6d> inverse_;   // inverses of the Schur-complemented diagonal blocks: a solve is then three small
                                    // products per node
  std::vector<Matrix6d> coupling_;  // pivot_i^{-1} * upper_i
};

}  // namespace mcrsim
