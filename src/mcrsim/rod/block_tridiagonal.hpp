#pragma once
// Block-tridiagonal matrix of 6x6 node blocks and its O(n) block LU (block Thomas algorithm). The Newton
// matrix of a rod couples each node only to its neighbours, so one factorisation costs n small LUs. The
// factorisation is kept for further solves (the contact compliance needs one solve per contact direction).
#include <Eigen/Core>
#include <Eigen/LU>
#include <vector>

namespace mcrsim {

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

// LU with partial pivoting of one 6x6 block, written out for the fixed size: Eigen's general path for a
// matrix right-hand side is built for large blocks and costs several times more here.
class Lu6 {
 public:
  // False when a pivot is zero, not finite, or below 1e-14 of the block's largest entry.
  bool compute(const Matrix6d& a);
  void solve_in_place(Vector6d& b) const {
    double y[6];
    for (int i = 0; i < 6; ++i) {
      double v = b[perm_[i]];
      for (int j = 0; j < i; ++j) v -= lu_(i, j) * y[j];
      y[i] = v;
    }
    for (int i = 5; i >= 0; --i) {
      double v = y[i];
      for (int j = i + 1; j < 6; ++j) v -= lu_(i, j) * b[j];
      b[i] = v / lu_(i, i);
    }
  }
  void solve_in_place(Matrix6d& b) const;  // six columns at a time

 private:
  Matrix6d lu_;
  int perm_[6] = {0, 1, 2, 3, 4, 5};
};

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
  std::vector<Lu6> pivots_;        // LU of the Schur-complemented diagonal blocks
  std::vector<Matrix6d> inverse_;  // their inverses (from the LU): a solve is then three small products per node
  std::vector<Matrix6d> coupling_;  // pivot_i^{-1} * upper_i
};

}  // namespace mcrsim
