#include "mcrsim/field/currents.hpp"

#include <Eigen/QR>
#include <cmath>

namespace mcrsim {

namespace {
Eigen::VectorXd least_squares(const Eigen::MatrixXd& M, const Eigen::VectorXd& rhs) {
  if (M.cols() == 0) return Eigen::VectorXd();
  const Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(M);
  return cod.solve(rhs);
}
// min |M x - t| subject to |x_j| <= c_j: a primal active-set method (Stark & Parker's BVLS, simplified) started
// from a feasible point. Each round either solves the free coils exactly and releases the bound coil whose
// multiplier has the wrong sign, or steps to the first bound on the way and fixes that coil; the problem is convex,
// so the KKT point it stops at is the global optimum.
Eigen::VectorXd bounded_least_squares(const Eigen::MatrixXd& M, const Eigen::VectorXd& t, const Eigen::VectorXd& c,
                                      Eigen::VectorXd x) {
  const Eigen::Index n = M.cols();
  x = x.cwiseMax(-c).cwiseMin(c);
  std::vector<int> state(static_cast<std::size_t>(n), 0);  // -1 at lower bound, +1 at upper, 0 free
  auto at = [&](Eigen::Index j) -> int& { return state[static_cast<std::size_t>(j)]; };
  for (Eigen::Index j = 0; j < n; ++j) {
    if (x[j] >= c[j] * (1 - 1e-12)) at(j) = 1;
    if (x[j] <= -c[j] * (1 - 1e-12)) at(j) = -1;
  }
  const double scale = M.norm() * c.cwiseAbs().maxCoeff() + t.norm();
  for (Eigen::Index round = 0; round < 10 * n + 10; ++round) {
    std::vector<Eigen::Index> free;
    Eigen::VectorXd rhs = t;
    for (Eigen::Index j = 0; j < n; ++j) {
      if (at(j) != 0) {
        x[j] = at(j) * c[j];
        rhs -= M.col(j) * x[j];
      } else {
        free.push_back(j);
      }
    }
    Eigen::VectorXd target_free;
    if (!free.empty()) {
      Eigen::MatrixXd Mf(M.rows(), static_cast<Eigen::Index>(free.size()));
      for (std::size_t f = 0; f < free.size(); ++f) Mf.col(static_cast<Eigen::Index>(f)) = M.col(free[f]);
      target_free = least_squares(Mf, rhs);
    }
    // Longest step towards the free optimum that stays feasible.
    double step = 1.0;
    Eigen::Index blocking = -1;
    for (std::size_t f = 0; f < free.size(); ++f) {
      const Eigen::Index j = free[f];
      const double goal = target_free[static_cast<Eigen::Index>(f)];
      if (std::abs(goal) <= c[j]) continue;
      const double bound = std::copysign(c[j], goal);
      const double s = (bound - x[j]) / (goal - x[j]);
      if (s < step) {
        step = s;
        blocking = j;
      }
    }
    for (std::size_t f = 0; f < free.size(); ++f) {
      const Eigen::Index j = free[f];
      x[j] += step * (target_free[static_cast<Eigen::Index>(f)] - x[j]);
    }
    if (blocking >= 0) {
      at(blocking) = x[blocking] > 0 ? 1 : -1;
      continue;
    }
    // Free coils optimal: a bound coil may leave its bound if the objective decreases that way.
    const Eigen::VectorXd gradient = M.transpose() * (M * x - t);
    Eigen::Index release = -1;
    double most_negative = -1e-13 * scale * M.norm();
    for (Eigen::Index j = 0; j < n; ++j) {
      if (at(j) == 0) continue;
      const double multiplier = -at(j) * gradient[j];
      if (multiplier < most_negative) {
        most_negative = multiplier;
        release = j;
      }
    }
    if (release < 0) break;
    at(release) = 0;
  }
  return x;
}

}  // namespace

bool minimum_norm_within_limits(const Eigen::MatrixXd& M, const Eigen::VectorXd& t, const Eigen::VectorXd& c,
                                Eigen::VectorXd& x) {
  const Eigen::Index rows = M.rows();
  const Eigen::Index n = M.cols();
  if (n == 0 || rows == 0) return false;
  const double tolerance = 1e-12 * (t.norm() + M.norm() * c.cwiseAbs().maxCoeff());
  // Dual objective (maximised): phi(lambda) = t . lambda - sum_j h_j((M^T lambda)_j), with h_j the Huber function of
  // threshold c_j; its gradient is t - M clamp(M^T lambda), zero exactly at the primal optimum.
  const auto clamp = [&](const Eigen::VectorXd& y) { return Eigen::VectorXd(y.cwiseMax(-c).cwiseMin(c)); };
  const auto phi = [&](const Eigen::VectorXd& lambda) {
    const Eigen::VectorXd y = M.transpose() * lambda;
    double value = t.dot(lambda);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double a = std::abs(y[j]);
      value -= a <= c[j] ? 0.5 * a * a : c[j] * a - 0.5 * c[j] * c[j];
    }
    return value;
  };
  Eigen::VectorXd lambda = Eigen::VectorXd::Zero(rows);
  const double regularisation = 1e-14 * (M * M.transpose()).norm();
  for (int iteration = 0; iteration < 100; ++iteration) {
    const Eigen::VectorXd y = M.transpose() * lambda;
    const Eigen::VectorXd primal = clamp(y);
    const Eigen::VectorXd gradient = t - M * primal;
    if (gradient.norm() <= tolerance) {
      x = primal;
      return true;
    }
    // Generalised Hessian M D M^T, D the coils inside their limits; a tiny ridge where all of a direction's coils
    // are at their limits (then the step there is the gradient's, the dual rising without bound if infeasible).
    Eigen::MatrixXd H = regularisation * Eigen::MatrixXd::Identity(rows, rows);
    for (Eigen::Index j = 0; j < n; ++j) {
      if (std::abs(y[j]) < c[j]) H.noalias() += M.col(j) * M.col(j).transpose();
    }
    const Eigen::VectorXd step = H.ldlt().solve(gradient);
    const double now = phi(lambda);
    double length = 1.0;
    bool improved = false;
    for (int halving = 0; halving < 60; ++halving, length *= 0.5) {
      if (phi(lambda + length * step) >= now + 1e-4 * length * gradient.dot(step)) {
        improved = true;
        break;
      }
    }
    if (!improved || !step.allFinite()) break;
    lambda += length * step;
    if (!lambda.allFinite() || lambda.norm() > 1e30) break;
  }
  return false;
}

CurrentSolution solve_currents(const Eigen::MatrixXd& M, const Eigen::VectorXd& target, const Eigen::VectorXd& weights,
                               const Eigen::VectorXd& max_current, SaturationPolicy policy, Allocation allocation) {
  const Eigen::Index rows = M.rows();
  const Eigen::Index n = M.cols();
  const Eigen::VectorXd w = weights.size() == rows ? weights : Eigen::VectorXd::Ones(rows);
  const Eigen::MatrixXd WM = w.asDiagonal() * M;
  const Eigen::VectorXd Wt = w.cwiseProduct(target);

  CurrentSolution out;
  out.currents = least_squares(WM, Wt);
  const bool limited = max_current.size() == n;
  const bool over = limited && (out.currents.cwiseAbs().array() > max_current.array()).any();
  if (over && allocation == Allocation::minimum_norm && minimum_norm_within_limits(WM, Wt, max_current, out.currents)) {
    // Exact within the limits: coils at their limits are reported, the field is not compromised.
    for (Eigen::Index j = 0; j < n; ++j) {
      if (std::abs(out.currents[j]) >= max_current[j] * (1.0 - 1e-9)) out.at_limit.push_back(static_cast<int>(j));
    }
  } else if (limited) {
    if (policy == SaturationPolicy::scale) {
      double factor = 1.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        const double c = std::abs(out.currents[j]);
        if (c > max_current[j]) factor = std::min(factor, max_current[j] / c);
      }
      if (factor < 1.0) {
        out.currents *= factor;
        for (Eigen::Index j = 0; j < n; ++j) {
          if (std::abs(out.currents[j]) >= max_current[j] * (1.0 - 1e-12)) out.saturated.push_back(static_cast<int>(j));
        }
      }
    } else {
      double factor = 1.0;
      for (Eigen::Index j = 0; j < n; ++j) {
        const double c = std::abs(out.currents[j]);
        if (c > max_current[j]) factor = std::min(factor, max_current[j] / c);
      }
      out.currents = bounded_least_squares(WM, Wt, max_current, factor * out.currents);
      for (Eigen::Index j = 0; j < n; ++j) {
        if (std::abs(out.currents[j]) >= max_current[j] * (1.0 - 1e-12)) out.saturated.push_back(static_cast<int>(j));
      }
    }
  }

  out.achieved = M * out.currents;
  const Eigen::VectorXd residual = out.achieved - target;
  out.field_error = residual.head(std::min<Eigen::Index>(3, rows)).norm();
  out.gradient_error = rows > 3 ? residual.tail(rows - 3).norm() : 0.0;
  return out;
}

CurrentSolution currents_for_field(const FieldActuation& A, const Eigen::Vector3d& b,
                                   const Eigen::VectorXd& max_current, SaturationPolicy policy, Allocation allocation) {
  return solve_currents(A, b, Eigen::VectorXd(), max_current, policy, allocation);
}

CurrentSolution currents_for_field_and_gradient(const FieldActuation& A, const GradientActuation& G,
                                                const Eigen::Vector3d& b, const PackedGradient& gradient,
                                                double gradient_weight, const Eigen::VectorXd& max_current,
                                                SaturationPolicy policy) {
  Eigen::MatrixXd M(8, A.cols());
  M.topRows(3) = A;
  M.bottomRows(5) = G;
  Eigen::VectorXd target(8);
  target << b, gradient;
  Eigen::VectorXd w(8);
  w << Eigen::Vector3d::Ones(), Eigen::VectorXd::Constant(5, gradient_weight);
  return solve_currents(M, target, w, max_current, policy);
}

}  // namespace mcrsim
