#include "mcrsim/contact/friction_solver.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

namespace mcrsim {
namespace {

// The slip equations for a direction angle theta: lambda = lambda_n (1, -mu cos, -mu sin), with
// lambda_n from v_n = 0. The direction is right when v_t is parallel to (cos, sin), i.e. f = 0.
struct SlipState {
  double lambda_n = 0.0;
  Eigen::Vector2d v_t = Eigen::Vector2d::Zero();
  double f = 0.0;
  double df = 0.0;     // d f / d theta
  bool valid = false;  // lambda_n > 0 and v_t along +direction (or zero)
};

SlipState slip_state(const Eigen::Matrix3d& w, const Eigen::Vector3d& r, double mu, double theta) {
  SlipState s;
  const double c = std::cos(theta), sn = std::sin(theta);
  const Eigen::Vector3d g(1.0, -mu * c, -mu * sn);
  const Eigen::Vector3d wg = w * g;
  if (!(wg[0] > 0.0)) return s;
  s.lambda_n = -r[0] / wg[0];
  s.v_t = s.lambda_n * wg.tail<2>() + r.tail<2>();
  s.f = s.v_t[0] * sn - s.v_t[1] * c;
  const Eigen::Vector3d wdg = w * Eigen::Vector3d(0.0, mu * sn, -mu * c);
  const double dlambda_n = -s.lambda_n * wdg[0] / wg[0];
  const Eigen::Vector2d dv_t = dlambda_n * wg.tail<2>() + s.lambda_n * wdg.tail<2>();
  s.df = dv_t[0] * sn + s.v_t[0] * c - dv_t[1] * c + s.v_t[1] * sn;
  s.valid = s.lambda_n >= 0.0 && s.v_t[0] * c + s.v_t[1] * sn >= -1e-12 * s.v_t.norm();
  return s;
}

Eigen::Vector3d slip_impulse(double mu, double theta, double lambda_n) {
  return {lambda_n, -mu * lambda_n * std::cos(theta), -mu * lambda_n * std::sin(theta)};
}

}  // namespace

Eigen::Vector3d project_onto_friction_cone(const Eigen::Vector3d& lambda, double mu) {
  const double n = lambda[0];
  const double t = lambda.tail<2>().norm();
  if (t <= mu * n) return lambda;
  if (mu * t <= -n) return Eigen::Vector3d::Zero();
  const double n_proj = (n + mu * t) / (1.0 + mu * mu);
  Eigen::Vector3d out(n_proj, 0.0, 0.0);
  if (t > 0.0) out.tail<2>() = (mu * n_proj / t) * lambda.tail<2>();
  return out;
}

Eigen::Vector3d solve_single_contact(const Eigen::Matrix3d& w, const Eigen::Vector3d& r, double mu) {
  // 1. Separation: nothing pushes the contact closed.
  if (r[0] >= 0.0) return Eigen::Vector3d::Zero();
  if (mu <= 0.0) {
    // Frictionless: lambda_t = 0, v_n = 0.
    return {-r[0] / w(0, 0), 0.0, 0.0};
  }
  // 2. Stick: v = 0.
  const Eigen::Vector3d stick = -w.ldlt().solve(r);
  const double stick_t = stick.tail<2>().norm();
  if (stick[0] >= 0.0 && stick_t <= mu * stick[0]) return stick;

  // 3. Slip on the cone boundary. Start from the stick impulse's direction (exact when W's
  //    tangential block is isotropic and uncoupled), then Newton on f(theta).
  const double scale = r.norm() + 1e-300;
  const double tolerance = 1e-14 * scale;
  //    Newton meets either root of f: the slip direction or its opposite (v_t against the friction force).
  //    It is restarted from the opposite direction when it met the wrong one, and from the free tangential
  //    velocity's direction when it did not converge; the bracketing search below is the last resort.
  const double starts[2] = {stick_t > 0.0 ? std::atan2(-stick[2], -stick[1]) : std::atan2(r[2], r[1]),
                            std::atan2(r[2], r[1])};
  for (const double first : starts) {
    for (const double turn : {0.0, std::numbers::pi}) {
      double theta = first + turn;
      SlipState s = slip_state(w, r, mu, theta);
      for (int it = 0; it < 30 && std::abs(s.f) > tolerance; ++it) {
        if (!(std::abs(s.df) > 0.0)) break;
        theta -= s.f / s.df;
        s = slip_state(w, r, mu, theta);
      }
      if (s.valid && std::abs(s.f) <= 1e3 * tolerance) return slip_impulse(mu, theta, s.lambda_n);
      if (std::abs(s.f) > 1e3 * tolerance) break;  // not converged: the opposite start will not help
    }
  }

  // Newton left the valid branch: bracket the valid roots on a grid and bisect; take the one whose
  // direction is nearest the stick guess.
  const double guess = starts[0];
  const int samples = 72;
  const double step = 2.0 * std::numbers::pi / samples;
  double best_theta = guess, best_distance = std::numeric_limits<double>::infinity();
  bool found = false;
  SlipState previous = slip_state(w, r, mu, 0.0);
  for (int k = 1; k <= samples; ++k) {
    double lo = (k - 1) * step, hi = k * step;
    const SlipState next = slip_state(w, r, mu, hi);
    if (previous.f * next.f <= 0.0) {
      double flo = previous.f;
      for (int it = 0; it < 80; ++it) {
        const double mid = 0.5 * (lo + hi);
        const double fm = slip_state(w, r, mu, mid).f;
        if ((fm <= 0.0) == (flo <= 0.0)) {
          lo = mid;
          flo = fm;
        } else {
          hi = mid;
        }
      }
      const double root = 0.5 * (lo + hi);
      const SlipState at = slip_state(w, r, mu, root);
      if (at.valid) {
        const double distance = std::abs(std::remainder(root - guess, 2.0 * std::numbers::pi));
        if (distance < best_distance) {
          best_distance = distance;
          best_theta = root;
          found = true;
        }
      }
    }
    previous = next;
  }
  if (found) return slip_impulse(mu, best_theta, slip_state(w, r, mu, best_theta).lambda_n);
  return project_onto_friction_cone(stick, mu);  // not reached for symmetric positive definite W
}

namespace {
double residual_at(const Eigen::MatrixXd& w, const Eigen::VectorXd& v, std::span<const double> friction,
                   const Eigen::VectorXd& impulse) {
  double residual = 0.0;
  for (std::size_t i = 0; i < friction.size(); ++i) {
    const Eigen::Index o = 3 * static_cast<Eigen::Index>(i);
    const double rho = 1.0 / w(o, o);
    const Eigen::Vector3d lambda = impulse.segment<3>(o);
    Eigen::Vector3d modified = v.segment<3>(o);
    modified[0] += friction[i] * modified.tail<2>().norm();
    const Eigen::Vector3d y = lambda - rho * modified;
    residual = std::max(residual, (lambda - project_onto_friction_cone(y, friction[i])).norm() / rho);
  }
  return residual;
}

// An active-set (semismooth Newton) refinement of a Gauss-Seidel iterate. Each contact's status is read from
// its augmented impulse lambda - rho v (Alart and Curnier 1991): separated where its normal part is not
// positive, stuck inside the cone, sliding on its boundary otherwise (friction along its tangential part). With the
// statuses and sliding directions held, the Coulomb conditions are linear in the impulses (stick: v = 0; slip:
// v_n = 0 and lambda_t = -mu lambda_n s; separated: lambda = 0). Their solution is taken only when it solves
// the whole problem (its residual meets the threshold); statuses and directions are re-read from it a few
// times. Gauss-Seidel converges slowly where contacts are coupled through a stiff rod; this ends it once the
// statuses are known.
bool refine_active_set(const Eigen::MatrixXd& w, const Eigen::VectorXd& b, std::span<const double> friction,
                       double threshold, FrictionSolution& out) {
  constexpr int kRounds = 8;
  const Eigen::Index n = b.size();
  Eigen::VectorXd lambda = out.impulse, v = out.velocity;
  std::vector<Eigen::Index> rows;  // the active contacts' components: separated contacts have lambda = 0
  for (int round = 0; round < kRounds; ++round) {
    rows.clear();
    for (Eigen::Index o = 0; o < n; o += 3) {
      if (lambda[o] - v[o] / w(o, o) > 0.0) rows.insert(rows.end(), {o, o + 1, o + 2});
    }
    const auto m = static_cast<Eigen::Index>(rows.size());
    Eigen::MatrixXd a(m, m);
    Eigen::VectorXd rhs(m);
    for (Eigen::Index q = 0; q < m; q += 3) {
      const Eigen::Index o = rows[static_cast<std::size_t>(q)];
      const double mu = friction[static_cast<std::size_t>(o / 3)], rho = 1.0 / w(o, o);
      const Eigen::Vector3d augmented = lambda.segment<3>(o) - rho * v.segment<3>(o);
      const double tangential = augmented.tail<2>().norm();
      a.middleRows<3>(q) = w(Eigen::seqN(o, 3), rows);
      rhs.segment<3>(q) = -b.segment<3>(o);
      if (tangential > mu * augmented[0]) {
        // Sliding: v_n = 0, and lambda_t = mu lambda_n s(x) with s(x) = x / |x| the direction of the augmented
        // tangential impulse x = lambda_t - rho v_t, linearised about the current x0 (ds = P dx / |x0|,
        // P = I - s s^T, and P x0 = 0): lambda_t - mu s lambda_n - c P (lambda_t - rho W_t lambda - rho b_t) = 0
        // with c = mu lambda_n / |x0|.
        const Eigen::Vector2d along = augmented.tail<2>() / tangential;
        const Eigen::Matrix2d p = Eigen::Matrix2d::Identity() - along * along.transpose();
        const double c = mu * std::max(lambda[o], 0.0) / tangential;
        a.middleRows<2>(q + 1) = ((c * rho) * p) * a.middleRows<2>(q + 1);
        a.block<2, 2>(q + 1, q + 1) += Eigen::Matrix2d::Identity() - c * p;
        a.block<2, 1>(q + 1, q) -= mu * along;
        rhs.segment<2>(q + 1) = ((c * rho) * p) * rhs.segment<2>(q + 1);
      }  // else stuck: v = 0
    }
    const Eigen::VectorXd active = m > 0 ? Eigen::VectorXd(a.partialPivLu().solve(rhs)) : Eigen::VectorXd();
    if (!active.allFinite()) return false;
    lambda.setZero();
    lambda(rows) = active;
    // A contact held active at the boundary of separation keeps a round-off force (1e-17 of the largest):
    // it is separated.
    const double largest = m > 0 ? active(Eigen::seq(0, m - 1, 3)).cwiseAbs().maxCoeff() : 0.0;
    for (const Eigen::Index o : rows) {
      if (o % 3 == 0 && std::abs(lambda[o]) <= 1e-12 * largest) lambda.segment<3>(o).setZero();
    }
    v = b;
    v.noalias() += w(Eigen::all, rows) * lambda(rows);
    const double residual = residual_at(w, v, friction, lambda);
    if (residual <= threshold) {
      out.impulse = lambda;
      out.velocity = v;
      out.residual = residual;
      out.converged = true;
      out.refined = true;
      return true;
    }
  }
  return false;
}

// Gauss-Seidel sweeps after which the active-set refinement is tried: a few early, then ever more rarely.
bool refine_after(int sweeps) {
  return sweeps == 0 || sweeps == 3 || sweeps == 10 || (sweeps >= 30 && sweeps % 30 == 0);
}

}  // namespace

double coulomb_residual(const Eigen::MatrixXd& delassus, const Eigen::VectorXd& free_velocity,
                        std::span<const double> friction, const Eigen::VectorXd& impulse) {
  return residual_at(delassus, delassus * impulse + free_velocity, friction, impulse);
}

FrictionSolution solve_coulomb_friction(const Eigen::MatrixXd& w, const Eigen::VectorXd& b,
                                        std::span<const double> friction, const Eigen::VectorXd& warm_start,
                                        const FrictionSolverOptions& options) {
  const Eigen::Index n = b.size();
  const auto k = static_cast<Eigen::Index>(friction.size());
  if (n != 3 * k || w.rows() != n || w.cols() != n)
    throw std::invalid_argument("solve_coulomb_friction: W must be 3k x 3k and b 3k for k friction coefficients");
  if (warm_start.size() != 0 && warm_start.size() != n)
    throw std::invalid_argument("solve_coulomb_friction: warm start must be empty or 3k long");
  for (Eigen::Index i = 0; i < k; ++i) {
    if (!(friction[static_cast<std::size_t>(i)] >= 0.0))
      throw std::invalid_argument("solve_coulomb_friction: friction coefficient of contact " + std::to_string(i) +
                                  " must be >= 0");
    if (!(w(3 * i, 3 * i) > 0.0))
      throw std::invalid_argument("solve_coulomb_friction: W_nn of contact " + std::to_string(i) + " must be > 0");
  }

  FrictionSolution out;
  out.impulse = Eigen::VectorXd::Zero(n);
  if (warm_start.size() == n)
    for (Eigen::Index i = 0; i < k; ++i)
      out.impulse.segment<3>(3 * i) =
          project_onto_friction_cone(warm_start.segment<3>(3 * i), friction[static_cast<std::size_t>(i)]);
  // 1. Velocities at the starting impulse; kept current through the sweeps.
  out.velocity = w * out.impulse + b;
  const double threshold = options.tolerance * std::max(b.cwiseAbs().maxCoeff(), 1e-300);
  out.residual = coulomb_residual(w, b, friction, out.impulse);
  if (k == 0 || out.residual <= threshold) {
    out.converged = true;
    return out;
  }
  if (options.active_set && refine_after(0) && refine_active_set(w, b, friction, threshold, out)) return out;
  for (out.iterations = 1; out.iterations <= options.max_iterations; ++out.iterations) {
    // 2. One sweep: each contact's exact local problem with the others' impulses fixed.
    for (Eigen::Index i = 0; i < k; ++i) {
      const Eigen::Index o = 3 * i;
      const Eigen::Matrix3d wii = w.block<3, 3>(o, o);
      const Eigen::Vector3d old = out.impulse.segment<3>(o);
      const Eigen::Vector3d r = out.velocity.segment<3>(o) - wii * old;
      const Eigen::Vector3d next = solve_single_contact(wii, r, friction[static_cast<std::size_t>(i)]);
      const Eigen::Vector3d delta = next - old;
      if (delta.isZero(0.0)) continue;
      out.impulse.segment<3>(o) = next;
      out.velocity.noalias() += w.middleCols<3>(o) * delta;
    }
    // 3. Convergence on the Coulomb residual, not on the change per sweep (which can stall).
    out.residual = residual_at(w, out.velocity, friction, out.impulse);
    if (out.residual <= threshold) {
      out.converged = true;
      return out;
    }
    if (options.active_set && refine_after(out.iterations) && refine_active_set(w, b, friction, threshold, out))
      return out;
  }
  out.iterations = options.max_iterations;
  return out;
}

}  // namespace mcrsim
