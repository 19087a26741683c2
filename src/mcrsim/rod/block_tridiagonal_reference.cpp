#include "mcrsim/rod/block_tridiagonal_reference.hpp"

#include <Eigen/LU>

namespace mcrsim {

std::optional<std::vector<Vector6d>> solve_block_tridiagonal_reference(const BlockTridiagonal& A,
                                                                       std::vector<Vector6d> b) {
  const int n = A.size();
  const int first = A.first();
  std::vector<Eigen::PartialPivLU<Matrix6d>> pivot(static_cast<std::size_t>(n));
  // Forward elimination: S_i = D_i - L_i S_{i-1}^{-1} U_{i-1}, y_i = b_i - L_i S_{i-1}^{-1} y_{i-1}.
  for (int i = first; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    Matrix6d S = A.diag(i);
    if (i > first) {
      S -= A.lower(i) * pivot[u - 1].solve(A.upper(i - 1));
      b[u] -= A.lower(i) * pivot[u - 1].solve(b[u - 1]);
    }
    if (!S.allFinite()) return std::nullopt;
    pivot[u].compute(S);
    // A pivot block is singular when its LU's smallest pivot vanishes against its largest entry.
    const double largest = S.cwiseAbs().maxCoeff();
    const double smallest = pivot[u].matrixLU().diagonal().cwiseAbs().minCoeff();
    if (!(smallest > 1e-14 * largest)) return std::nullopt;
  }
  // Back substitution: x_i = S_i^{-1} (y_i - U_i x_{i+1}).
  for (int i = n - 1; i >= first; --i) {
    const auto u = static_cast<std::size_t>(i);
    if (i + 1 < n) b[u] -= A.upper(i) * b[u + 1];
    b[u] = pivot[u].solve(b[u]);
  }
  for (int i = 0; i < first; ++i) b[static_cast<std::size_t>(i)].setZero();  // the left-out unknowns
  return b;
}

}  // namespace mcrsim
