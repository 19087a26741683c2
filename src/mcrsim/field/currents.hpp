#pragma once
// The backward model (eq. 4): coil currents for a desired field, i = A(p)^+ b, as the minimum-norm least-squares
// solution of a rank-revealing decomposition (so an under-actuated or redundant system still gets the
// pseudo-inverse answer), optionally with the gradient as well (the 8 x n system [A; G5]) and row weights, and
// per-coil current limits.
#include <Eigen/Core>
#include <vector>

#include "mcrsim/field/actuation.hpp"

namespace mcrsim {

// What to do when a coil would exceed its limit. `scale`: shrink all currents by one factor (the field keeps its
// direction, loses magnitude). `clip`: the least-squares best field the limits allow (a bounded least-squares
// solve; some coils end at their limits, the direction may change).
enum class SaturationPolicy { scale, clip };

// Which currents among many: `pseudo_inverse` is i = M^+ t (the paper's eq. 4; already the minimum-norm solution when
// no limit is met), then the saturation policy if a coil exceeds its limit. `minimum_norm` first looks, in a
// redundant system (more coils than controlled components), for the least-norm currents that still make the target
// exactly within every coil's limit (a box-constrained minimum-norm problem); only when no such currents exist does
// the saturation policy apply.
enum class Allocation { pseudo_inverse, minimum_norm };

struct CurrentSolution {
  Eigen::VectorXd currents;     // A
  std::vector<int> saturated;   // coils at their limit when the limits cost the target (the field is not met)
  std::vector<int> at_limit;    // coils at their limit while the target is still met exactly (Allocation::minimum_norm)
  Eigen::VectorXd achieved;     // M i: the field (and gradient) these currents give
  double field_error = 0.0;     // |b_achieved - b_desired|, T (unweighted, field rows only)
  double gradient_error = 0.0;  // |g_achieved - g_desired|, T/m (packed rows; 0 without a gradient target)
  bool is_saturated() const { return !saturated.empty(); }
};

// General weighted problem: minimise |W (M i - target)| subject to the limits. M has 3 (field) or 8 (field and
// packed gradient) rows; `weights` (one per row) may be empty for all ones; `max_current` may be empty (no limits)
// or hold one positive limit per coil (+inf for none).
CurrentSolution solve_currents(const Eigen::MatrixXd& M, const Eigen::VectorXd& target, const Eigen::VectorXd& weights,
                               const Eigen::VectorXd& max_current, SaturationPolicy policy = SaturationPolicy::scale,
                               Allocation allocation = Allocation::pseudo_inverse);

// The least-norm x with M x = t and |x_j| <= c_j, by a semi-smooth Newton method on the dual
// (x = clamp(M^T lambda, -c, c)); false when no such x exists (the target is out of reach within the limits, or M
// has no exact solution at all), x then unchanged.
bool minimum_norm_within_limits(const Eigen::MatrixXd& M, const Eigen::VectorXd& t, const Eigen::VectorXd& c,
                                Eigen::VectorXd& x);

// Field only: i = A^+ b (then limits).
CurrentSolution currents_for_field(const FieldActuation& A, const Eigen::Vector3d& b,
                                   const Eigen::VectorXd& max_current = {},
                                   SaturationPolicy policy = SaturationPolicy::scale,
                                   Allocation allocation = Allocation::pseudo_inverse);

// Field and gradient together; `gradient_weight` (m) scales the gradient rows against the field rows, e.g. 0.01 makes
// 1 T/m count like 10 mT.
CurrentSolution currents_for_field_and_gradient(const FieldActuation& A, const GradientActuation& G,
                                                const Eigen::Vector3d& b, const PackedGradient& gradient,
                                                double gradient_weight, const Eigen::VectorXd& max_current = {},
                                                SaturationPolicy policy = SaturationPolicy::scale);

}  // namespace mcrsim
