#include "mcrsim/rod/block_tridiagonal.hpp"

#include <algorithm>
#include <cmath>

#include "mcrsim/core/kernel.hpp"
#include "mcrsim/core/lanes.hpp"

namespace mcrsim {

namespace {

using lanes::Lanes4;
using lanes::Lanes6;
using lanes::load;
using lanes::store;

// The 6x6 kernels below work on the columns of the blocks in four-lane vectors (lanes.hpp): Eigen's fixed-size
// products of this size stay two lanes wide.

// a x, the six column products summed pairwise: the solves' sweeps are chains of these products, and a pairwise
// sum halves the chain's length against a running one.
MCRSIM_ALWAYS_INLINE Lanes6 times(const Matrix6d& a_, const Lanes6& x) {
  const double* a = a_.data();
  const double xs[6] = {x.head[0], x.head[1], x.head[2], x.head[3], x.tail[0], x.tail[1]};
  Lanes6 pair[3];
  for (int k = 0; k < 3; ++k) {
    const Lanes6 c0 = load(a + 12 * k);
    const Lanes6 c1 = load(a + 12 * k + 6);
    pair[k] = {c0.head * xs[2 * k] + c1.head * xs[2 * k + 1], c0.tail * xs[2 * k] + c1.tail * xs[2 * k + 1]};
  }
  return {(pair[0].head + pair[1].head) + pair[2].head, (pair[0].tail + pair[1].tail) + pair[2].tail};
}

// One row of the augmented matrix of invert(): twelve entries.
struct Row12 {
  Lanes4 part[3];
  MCRSIM_ALWAYS_INLINE double operator[](int j) const { return part[j / 4][j % 4]; }
};

// Elimination step K of invert(); the loop bounds are constants, so each step unrolls.
template <int K>
MCRSIM_ALWAYS_INLINE bool gauss_jordan_step(Row12 (&w)[6], double tiny) {
  int p = K;
  for (int i = K + 1; i < 6; ++i) {
    if (std::abs(w[i][K]) > std::abs(w[p][K])) p = i;
  }
  if (!(std::abs(w[p][K]) > tiny)) return false;
  if (p != K) std::swap(w[p], w[K]);
  const double inv = 1.0 / w[K][K];
  for (Lanes4& v : w[K].part) v *= inv;
  for (int i = 0; i < 6; ++i) {
    if (i == K) continue;
    const double f = w[i][K];
    for (int c = 0; c < 3; ++c) w[i].part[c] -= f * w[K].part[c];
  }
  return true;
}

// c = a b, column by column.
MCRSIM_ALWAYS_INLINE void product(const Matrix6d& a, const Matrix6d& b, Matrix6d& c) {
  for (int j = 0; j < 6; ++j) store(times(a, load(b.data() + 6 * j)), c.data() + 6 * j);
}

// Inverse of a 6x6 block, given by its columns, by Gauss-Jordan elimination with partial pivoting on [A^T | I]:
// the columns of A are the rows of A^T, and the rows of (A^T)^{-1} that it leaves on the right are the columns of
// A^{-1}. False when a pivot is zero, not finite, or below 1e-14 of the block's largest entry.
MCRSIM_ALWAYS_INLINE bool invert(const Lanes6 (&a)[6], Matrix6d& inverse) {
  // The largest magnitude as a tree of four-lane maxima (a running maximum is a long dependency chain). A NaN
  // entry is passed over, as by std::max; the elimination then meets it.
  using lanes::larger;
  using lanes::magnitude;
  Lanes4 m[6];
  for (int j = 0; j < 6; ++j) {
    const Lanes4 tail{a[j].tail[0], a[j].tail[1], 0.0, 0.0};
    m[j] = larger(magnitude(a[j].head), magnitude(tail));
  }
  const Lanes4 all = larger(larger(larger(m[0], m[1]), larger(m[2], m[3])), larger(m[4], m[5]));
  const double scale = std::max(std::max(all[0], all[1]), std::max(all[2], all[3]));
  if (!(scale > 0.0) || !std::isfinite(scale)) return false;
  const double tiny = 1e-14 * scale;
  Row12 w[6];
  for (int i = 0; i < 6; ++i) {
    w[i].part[0] = a[i].head;
    w[i].part[1] = Lanes4{a[i].tail[0], a[i].tail[1], i == 0 ? 1.0 : 0.0, i == 1 ? 1.0 : 0.0};
    w[i].part[2] = Lanes4{i == 2 ? 1.0 : 0.0, i == 3 ? 1.0 : 0.0, i == 4 ? 1.0 : 0.0, i == 5 ? 1.0 : 0.0};
  }
  if (!(gauss_jordan_step<0>(w, tiny) && gauss_jordan_step<1>(w, tiny) && gauss_jordan_step<2>(w, tiny) &&
        gauss_jordan_step<3>(w, tiny) && gauss_jordan_step<4>(w, tiny) && gauss_jordan_step<5>(w, tiny))) {
    return false;
  }
  for (int i = 0; i < 6; ++i) {
    const Lanes6 column{__builtin_shufflevector(w[i].part[1], w[i].part[2], 2, 3, 4, 5),
                        __builtin_shufflevector(w[i].part[2], w[i].part[2], 2, 3)};
    store(column, inverse.data() + 6 * i);
  }
  return true;
}

// 3x3 inverse by the adjugate (one division); false unless |det| is above 1e-8 of the cube of the largest entry.
MCRSIM_ALWAYS_INLINE bool invert3(const lanes::M3& a, lanes::M3& inverse) {
  using lanes::cross;
  const Lanes4 r0 = cross(a.col[1], a.col[2]);
  const Lanes4 r1 = cross(a.col[2], a.col[0]);
  const Lanes4 r2 = cross(a.col[0], a.col[1]);
  const double det = lanes::dot(a.col[0], r0);
  const double largest = lanes::largest_entry(a);
  if (!(std::abs(det) > 1e-8 * largest * largest * largest) || !std::isfinite(det)) return false;
  inverse = (1.0 / det) * lanes::transpose(lanes::M3{{r0, r1, r2}});  // rows of the inverse: the cofactor columns
  return true;
}

// The fast path for the Newton matrix's pivots: the 6x6 inverse from its 3x3 blocks [P Q; R S] (translations,
// rotations) by the Schur complement S' = S - R P^{-1} Q, with the 3x3 inverses by their adjugates:
//   A^{-1} = [P^{-1} + X S'^{-1} Y, -X S'^{-1}; -S'^{-1} Y, S'^{-1}],  X = P^{-1} Q, Y = R P^{-1}.
// Two divisions where Gauss-Jordan takes six, and a dependency chain half as long: the factorisation is a chain
// of these inversions. It does not pivot, so it is taken only where both 3x3 inverses are well conditioned and
// neither sum cancels badly (below); the translation block is the stiff stretch-shear and the inertia, the Schur
// complement the bending. Otherwise (or for an arbitrary matrix) it returns false and Gauss-Jordan decides.
MCRSIM_ALWAYS_INLINE bool invert_by_blocks(const Lanes6 (&a)[6], Matrix6d& inverse) {
  using lanes::bottom_half;
  using lanes::largest_entry;
  using lanes::M3;
  using lanes::top_half;
  const M3 P{{top_half(a[0]), top_half(a[1]), top_half(a[2])}};
  const M3 Q{{top_half(a[3]), top_half(a[4]), top_half(a[5])}};
  const M3 R{{bottom_half(a[0]), bottom_half(a[1]), bottom_half(a[2])}};
  const M3 S{{bottom_half(a[3]), bottom_half(a[4]), bottom_half(a[5])}};
  M3 Pi, Si;
  if (!invert3(P, Pi)) return false;
  const M3 X = Pi * Q;
  const M3 Y = R * Pi;
  // Cancellation: S' = S - R X loses about log10(|R X| / |S'|) digits to rounding, and the upper-left block
  // P^{-1} + X S'^{-1} Y about log10(|X S'^{-1} Y| / |upper left|). For the rod both ratios are below 10^3 (the
  // ratio of shear to bending stiffness); far beyond, the block needs pivots (a small translation block).
  const M3 RX = R * X;
  const M3 schur = S - RX;
  if (!(largest_entry(RX) < 1e6 * largest_entry(schur))) return false;
  if (!invert3(schur, Si)) return false;

  const M3 XSi = X * Si;
  const M3 SiY = Si * Y;
  const M3 XSiY = XSi * Y;
  const M3 upper_left = Pi + XSiY;
  if (!(largest_entry(XSiY) < 1e6 * largest_entry(upper_left))) return false;
  lanes::set_blocks(inverse, upper_left, -XSi, -SiY, Si);
  return true;
}

}  // namespace

void BlockTridiagonal::resize(int nodes) {
  const auto n = static_cast<std::size_t>(nodes);
  diag_.resize(n);
  lower_.resize(n);
  upper_.resize(n);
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
    Lanes6 sum = times(diag_[i], load(x[i].data()));
    if (i > first) sum = sum + times(lower_[i], load(x[i - 1].data()));
    if (i + 1 < n) sum = sum + times(upper_[i], load(x[i + 1].data()));
    store(sum, y[i].data());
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
  Lanes6 pivot[6];  // by columns
  for (std::size_t i = first; i < n; ++i) {
    for (int j = 0; j < 6; ++j) {
      pivot[j] = load(diag_[i].data() + 6 * j);
      if (i > first) pivot[j] = pivot[j] - times(lower_[i], load(coupling_[i - 1].data() + 6 * j));
    }
    if (!invert_by_blocks(pivot, inverse_[i]) && !invert(pivot, inverse_[i])) return false;
    if (i + 1 < n) product(inverse_[i], upper_[i], coupling_[i]);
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
  if (n == 0) return;
  // Below `start` the right-hand side is zero, and so is the forward sweep's result: it starts at `start` as if
  // that row had no lower coupling.
  // Each node's result stays in registers for the next.
  Lanes6 previous{};
  for (std::size_t i = start; i < n; ++i) {
    Lanes6 rhs = load(b[i].data());
    if (i > start) rhs = rhs - times(lower_[i], previous);
    previous = times(inverse_[i], rhs);
    store(previous, b[i].data());
  }
  Lanes6 next = load(b[n - 1].data());
  for (std::size_t i = n - 1; i-- > low;) {
    next = load(b[i].data()) - times(coupling_[i], next);
    store(next, b[i].data());
  }
}

}  // namespace mcrsim
