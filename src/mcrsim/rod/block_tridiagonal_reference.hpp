#pragma once
// The plain twin of BlockTridiagonal's factorisation and solve (block_tridiagonal.hpp): the block Thomas algorithm
// written straight from its definition, with Eigen's partially pivoted LU for every pivot block. Not used by the
// solver; tests compare the fast kernels with it (tests/rod/test_reference_kernels.cpp).
#include <optional>
#include <vector>

#include "mcrsim/rod/block_tridiagonal.hpp"

namespace mcrsim {

// Solves A x = b for the nodes from A.first() on; the unknowns below A.first() are zero. Empty when a pivot
// block (a Schur complement S_i = D_i - L_i S_{i-1}^{-1} U_{i-1}) is singular or not finite.
std::optional<std::vector<Vector6d>> solve_block_tridiagonal_reference(const BlockTridiagonal& A,
                                                                       std::vector<Vector6d> b);

}  // namespace mcrsim
