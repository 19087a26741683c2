#pragma once
// Coulomb frictional contact as constraints: given the contacts' compliance (Delassus) matrix W and
// their free relative velocity b, find the impulses lambda with v = W lambda + b and, per contact
// in its frame [normal, t1, t2]:
//   0 <= lambda_n  _|_  v_n >= 0,   |lambda_t| <= mu lambda_n,
//   stick: v_t = 0;  slip: lambda_t = -mu lambda_n v_t / |v_t|  (maximal dissipation).
// The same problem holds with b a free gap and W a compliance (lambda is then a force); the units
// only need to be consistent.
#include <Eigen/Core>
#include <span>

namespace mcrsim {

struct FrictionSolverOptions {
  // Stop when the Coulomb residual (below) is at most tolerance * max(|b|_inf, tiny).
  double tolerance = 1e-10;
  int max_iterations = 500;
  // Between sweeps (before the first, after 3 and 10, then every 30), try to end the solve with an active-set
  // refinement: the statuses (separated, stuck, sliding) read from the iterate, then semismooth Newton steps.
  bool active_set = true;
};

struct FrictionSolution {
  Eigen::VectorXd impulse;   // 3k, per contact [lambda_n, lambda_t1, lambda_t2]
  Eigen::VectorXd velocity;  // 3k, v = W lambda + b
  int iterations = 0;        // Gauss-Seidel sweeps
  bool refined = false;      // ended by the active-set refinement
  double residual = 0.0;     // coulomb_residual at the returned impulse, in units of b
  bool converged = false;
};

// Projected block Gauss-Seidel: each sweep solves every contact's 3x3 Coulomb problem exactly with
// the others' impulses fixed. `warm_start` (3k or empty) is projected onto the cones first. Gauss-Seidel
// converges slowly where the contacts are coupled through a stiff rod; an active-set refinement (semismooth
// Newton on the Alart-Curnier equations with the statuses read from the iterate) ends the solve as soon as
// it meets the tolerance, usually before the first sweep.
// Throws std::invalid_argument on inconsistent sizes, negative friction or a non-positive W_nn.
FrictionSolution solve_coulomb_friction(const Eigen::MatrixXd& delassus, const Eigen::VectorXd& free_velocity,
                                        std::span<const double> friction, const Eigen::VectorXd& warm_start = {},
                                        const FrictionSolverOptions& options = {});

// The exact single-contact problem v = W lambda + r: separation, stick, or slip on the cone boundary
// (the slip direction found by a one-dimensional root search). W must be symmetric positive definite.
Eigen::Vector3d solve_single_contact(const Eigen::Matrix3d& w, const Eigen::Vector3d& r, double mu);

// Projection onto the cone |lambda_t| <= mu lambda_n.
Eigen::Vector3d project_onto_friction_cone(const Eigen::Vector3d& lambda, double mu);

// A measure of how far lambda is from solving the problem, zero exactly at a Coulomb solution
// (De Saxce's modified velocity, natural map): max over contacts of
//   |lambda_i - P_K(lambda_i - rho_i (v_i + mu_i |v_t,i| e_n))| / rho_i,   rho_i = 1 / W_nn,i.
double coulomb_residual(const Eigen::MatrixXd& delassus, const Eigen::VectorXd& free_velocity,
                        std::span<const double> friction, const Eigen::VectorXd& impulse);

}  // namespace mcrsim
