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
}  // namespace

CurrentSolution solve_currents(const Eigen::MatrixXd& M, const Eigen::VectorXd& target, const Eigen::VectorXd& weights,
                               const Eigen::VectorXd& max_current, SaturationPolicy policy) {
  const Eigen::Index rows = M.rows();
  const Eigen::Index n = M.cols();
  const Eigen::VectorXd w = weights.size() == rows ? weights : Eigen::VectorXd::Ones(rows);
  const Eigen::MatrixXd WM = w.asDiagonal() * M;
  const Eigen::VectorXd Wt = w.cwiseProduct(target);

  CurrentSolution out;
  out.currents = least_squares(WM, Wt);
  const bool limited = max_current.size() == n;

  if (limited) {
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
      // Active set: fix the worst offender at its limit, re-solve the free coils for what is left; at most n rounds.
      std::vector<bool> fixed(static_cast<std::size_t>(n), false);
      Eigen::VectorXd i = out.currents;
      for (Eigen::Index round = 0; round < n; ++round) {
        Eigen::Index worst = -1;
        double worst_ratio = 1.0;
        for (Eigen::Index j = 0; j < n; ++j) {
          if (fixed[static_cast<std::size_t>(j)]) continue;
          const double ratio = std::abs(i[j]) / max_current[j];
          if (ratio > worst_ratio) {
            worst_ratio = ratio;
            worst = j;
          }
        }
        if (worst < 0) break;
        fixed[static_cast<std::size_t>(worst)] = true;
        i[worst] = std::copysign(max_current[worst], i[worst]);
        std::vector<Eigen::Index> free;
        Eigen::VectorXd rhs = Wt;
        for (Eigen::Index j = 0; j < n; ++j) {
          if (fixed[static_cast<std::size_t>(j)]) {
            rhs -= WM.col(j) * i[j];
          } else {
            free.push_back(j);
          }
        }
        if (free.empty()) break;
        Eigen::MatrixXd Mf(rows, static_cast<Eigen::Index>(free.size()));
        for (std::size_t f = 0; f < free.size(); ++f) Mf.col(static_cast<Eigen::Index>(f)) = WM.col(free[f]);
        const Eigen::VectorXd sol = least_squares(Mf, rhs);
        for (std::size_t f = 0; f < free.size(); ++f) i[free[f]] = sol[static_cast<Eigen::Index>(f)];
      }
      out.currents = i;
      for (Eigen::Index j = 0; j < n; ++j) {
        if (fixed[static_cast<std::size_t>(j)]) out.saturated.push_back(static_cast<int>(j));
      }
    }
  }

  out.achieved = M * out.currents;
  const Eigen::VectorXd residual = out.achieved - target;
  out.field_error = residual.head(std::min<Eigen::Index>(3, rows)).norm();
  out.gradient_error = rows > 3 ? residual.tail(rows - 3).norm() : 0.0;
  return out;
}

CurrentSolution currents_for_field(const FieldActuation& A, const Eigen::Vector3d& b, const Eigen::VectorXd& max_current,
                                   SaturationPolicy policy) {
  return solve_currents(A, b, Eigen::VectorXd(), max_current, policy);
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
