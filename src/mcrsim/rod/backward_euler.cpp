#include "mcrsim/rod/backward_euler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "mcrsim/core/error.hpp"
#include "mcrsim/core/kernel.hpp"
#include "mcrsim/core/lanes.hpp"
#include "mcrsim/core/so3.hpp"
#include "mcrsim/rod/forces/cosserat_element.hpp"
#include "mcrsim/rod/forces/magnetic_dipole.hpp"
#include "mcrsim/rod/forces/node_load.hpp"

namespace mcrsim {

using Eigen::Quaterniond;
using Eigen::Vector3d;

namespace {

// so3::exp for the update: below 0.02 rad (nearly every Newton increment) the half-angle cosine and sin(theta/2)/theta
// are their Taylor series, accurate to rounding there (the first omitted terms are below 1e-20 of the sum),
// instead of two calls into libm.
Quaterniond exp_update(const Vector3d& v) {
  const double t2 = v.squaredNorm();
  if (t2 < 4e-4) {
    const double x2 = 0.25 * t2;  // (theta/2)^2
    const double c = 1.0 - x2 * (0.5 - x2 * (1.0 / 24.0 - x2 * (1.0 / 720.0 - x2 * (1.0 / 40320.0))));
    const double s = 0.5 * (1.0 - x2 * (1.0 / 6.0 - x2 * (1.0 / 120.0 - x2 * (1.0 / 5040.0 - x2 * (1.0 / 362880.0)))));
    return Quaterniond(c, s * v.x(), s * v.y(), s * v.z());
  }
  return so3::exp(v);
}

// q / |q| by one division and four multiplications (Eigen's normalized() divides each coefficient).
Quaterniond unit(const Quaterniond& q) {
  Quaterniond out = q;
  out.coeffs() *= 1.0 / std::sqrt(q.squaredNorm());
  return out;
}

// Applies scale * increment to the state. Positions follow the rotation of each element chord to second order:
// node i+1 moves by its increment plus the accumulated difference between the chord rotated by the element's
// mean rotation increment and its linearisation, exp(w) d - d - w x d (zero at prescribed nodes, which stay
// where they are). To first order this is the plain update x += dx, so the Newton direction and the solution
// are unchanged; but a node chain that swings through a large angle keeps its element lengths instead of
// stretching along the tangent lines, the nonlinearity that otherwise forces damped steps.
MCRSIM_KERNEL void retract(RodState& s, const std::vector<Vector6d>& increment, double scale,
                           const std::vector<char>& prescribed, bool follow_chords) {
  const std::size_t n = s.position.size();
  if (!follow_chords) {
    for (std::size_t i = 0; i < n; ++i) {
      s.position[i] += scale * increment[i].head<3>();
      s.orientation[i] = unit(s.orientation[i] * exp_update(scale * increment[i].tail<3>()));
    }
    return;
  }
  Vector3d carry = Vector3d::Zero();
  Vector3d previous_x = Vector3d::Zero();  // position of node i-1 before the update
  Vector3d previous_w = Vector3d::Zero();  // world rotation increment of node i-1
  for (std::size_t i = 0; i < n; ++i) {
    const Vector3d delta = scale * increment[i].tail<3>();
    const Vector3d w = s.orientation[i] * delta;
    const Vector3d x = s.position[i];
    if (prescribed[i]) {
      carry.setZero();
    } else if (i > 0) {
      const Vector3d d = x - previous_x;
      const Vector3d we = 0.5 * (previous_w + w);
      carry += exp_update(we) * d - d - we.cross(d);
    }
    previous_x = x;
    previous_w = w;
    s.position[i] = x + scale * increment[i].head<3>() + carry;
    s.orientation[i] = unit(s.orientation[i] * exp_update(delta));
  }
}

// Largest Newton increment, translations in element lengths and rotations in radians.
double increment_norm(const std::vector<Vector6d>& increment, double length_scale) {
  // The largest square, and one square root at the end; infinite when an entry is not finite (std::max would
  // pass over a NaN).
  const double inverse_square = 1.0 / (length_scale * length_scale);
  double largest = 0.0;
  bool finite = true;
  for (const Vector6d& d : increment) {
    const double translation = d.head<3>().squaredNorm() * inverse_square;
    const double rotation = d.tail<3>().squaredNorm();
    finite = finite && std::isfinite(translation + rotation);
    largest = std::max({largest, translation, rotation});
  }
  return finite ? std::sqrt(largest) : std::numeric_limits<double>::infinity();
}

// Index of the last node of the leading run of prescribed nodes (0 when node 0 is free or alone).
int leading_prescribed(const StepLoads& loads, int nodes) {
  thread_local std::vector<char> prescribed;
  prescribed.assign(static_cast<std::size_t>(nodes), 0);
  for (const PrescribedNode& p : loads.prescribed) prescribed[static_cast<std::size_t>(p.node)] = 1;
  int first = 0;
  while (first + 1 < nodes && prescribed[static_cast<std::size_t>(first)] &&
         prescribed[static_cast<std::size_t>(first + 1)]) {
    ++first;
  }
  return first;
}

void add_element(BlockTridiagonal& m, int a, const ElementForces& ef) {
  m.diag(a) += ef.tangent_aa;
  m.upper(a) += ef.tangent_ab;
  m.lower(a + 1) += ef.tangent_ba;
  m.diag(a + 1) += ef.tangent_bb;
}

// The node loads, listed once: static_forces, assemble_into and energy go through this list (in this order), each
// with the part of RodEnergy its energy goes into. A new load is a NodeLoad and one line here.
struct ListedLoad {
  const NodeLoad& load;
  double RodEnergy::*energy;
};
const std::vector<ListedLoad>& node_loads() {
  static const GravityLoad gravity;
  static const DipoleLoad magnets;
  static const std::vector<ListedLoad> loads{{gravity, &RodEnergy::gravity}, {magnets, &RodEnergy::magnetic}};
  return loads;
}

}  // namespace

BackwardEulerStepper::BackwardEulerStepper(const Rod& rod, const StepperSettings& settings)
    : rod_(rod), settings_(settings), length_scale_(rod.total_length() / static_cast<double>(rod.elements.size())) {
  const int n = rod.nodes();
  matrix_.resize(n);
  trial_matrix_.resize(n);
  damping_.resize(n);
  const auto un = static_cast<std::size_t>(n);
  residual_.assign(un, Vector6d::Zero());
  trial_residual_.assign(un, Vector6d::Zero());
  increment_.assign(un, Vector6d::Zero());
  trial_increment_.assign(un, Vector6d::Zero());
  velocity_.assign(un, Vector6d::Zero());
  reaction_.assign(un, Vector6d::Zero());
  trial_ = straight_state(rod, Pose{});
  // One start state per halving depth, allocated once: a step copies into them without allocating.
  starts_.assign(static_cast<std::size_t>(std::max(settings.max_halvings, 0) + 1), trial_);
  last_iterate_ = trial_;
  scratch_residual_.assign(un, Vector6d::Zero());
}

void BackwardEulerStepper::static_forces(const RodState& state, const MagneticField& field,
                                         std::vector<Vector6d>& force, BlockTridiagonal* stiffness) const {
  // Accumulated as a residual (minus the force, plus the stiffness), as the Newton assembly does, then negated:
  // negation is exact, so the force has the bits of the sum of the negated terms.
  const int n = rod_.nodes();
  force.assign(static_cast<std::size_t>(n), Vector6d::Zero());
  if (stiffness) {
    stiffness->resize(n);
  }
  for (int e = 0; e + 1 < n; ++e) {
    const auto a = static_cast<std::size_t>(e);
    const ElementForces ef =
        cosserat_element(state.position[a], state.orientation[a], state.position[a + 1], state.orientation[a + 1],
                         rod_.elements[a], stiffness ? Tangent::full : Tangent::none);
    force[a] += ef.gradient_a;
    force[a + 1] += ef.gradient_b;
    if (stiffness) add_element(*stiffness, e, ef);
  }
  const LoadContext context{rod_, state, &field, settings_.gravity, 0, nullptr};
  for (const ListedLoad& l : node_loads()) l.load.add(context, force, stiffness);
  for (Vector6d& f : force) f = -f;
}

void BackwardEulerStepper::assemble(const RodState& start, const RodState& trial, double dt, const MagneticField& field,
                                    const StepLoads& loads, bool store_damping, std::vector<Vector6d>& residual,
                                    BlockTridiagonal& matrix) {
  assemble_into(start, trial, dt, &field, loads, store_damping, residual, &matrix);
}

MCRSIM_KERNEL void BackwardEulerStepper::assemble_into(const RodState& start, const RodState& trial, double dt,
                                                       const MagneticField* field, const StepLoads& loads,
                                                       bool store_damping, std::vector<Vector6d>& residual,
                                                       BlockTridiagonal* matrix_or_null) const {
  const int n = rod_.nodes();
  const auto un = static_cast<std::size_t>(n);
  residual.assign(un, Vector6d::Zero());
  // Nodes before `first` are prescribed together with their neighbours: they carry no unknowns and are skipped.
  const int first = leading_prescribed(loads, n);
  const auto ufirst = static_cast<std::size_t>(first);
  const bool with_matrix = matrix_or_null != nullptr;
  if (with_matrix) matrix_or_null->set_first(first);
  BlockTridiagonal& matrix = with_matrix ? *matrix_or_null : damping_;  // only dereferenced when with_matrix

  // 1. Elastic forces and their exact tangent, accumulated in place. Stiffness-proportional damping is viscous
  // damping of the strain rates: the material stiffness B^T C B at the step's first iterate, frozen for the
  // step. It is positive semi-definite (it never feeds energy in, even where the geometric stiffness is
  // indefinite), its derivative is exact, and it vanishes for rigid motions.
  const bool damping = store_damping && settings_.rayleigh_stiffness > 0.0;
  if (damping) damping_.set_first(first);
  // Element e is the first to contribute to blocks (e, e+1), (e+1, e) and (e+1, e+1): it writes them, and only
  // the first diagonal block is zeroed.
  if (with_matrix) matrix.diag(first).setZero();
  if (damping) damping_.diag(first).setZero();
  for (int e = first; e + 1 < n; ++e) {
    const auto a = static_cast<std::size_t>(e);
    const ElementBlocks full{&matrix.diag(e), &matrix.upper(e), &matrix.lower(e + 1), &matrix.diag(e + 1), true};
    const ElementBlocks material{&damping_.diag(e), &damping_.upper(e), &damping_.lower(e + 1), &damping_.diag(e + 1),
                                 true};
    add_cosserat_element(trial.position[a], trial.orientation[a], trial.position[a + 1], trial.orientation[a + 1],
                         rod_.elements[a], residual[a], residual[a + 1], with_matrix ? &full : nullptr,
                         damping ? &material : nullptr);
  }

  // 2. Inertia and mass-proportional damping; velocities of the backward Euler step. The blocks are formed in
  // four-lane 3x3 blocks (lanes.hpp).
  using lanes::M3;
  const double h = dt;
  const double inv_h = 1.0 / h;  // multiplications in the node loop, not divisions
  const double alpha = settings_.rayleigh_mass;
  thread_local std::vector<M3> velocity_jacobian;  // d omega / d delta, times h
  velocity_jacobian.resize(un);
  for (std::size_t i = 0; i < ufirst; ++i) velocity_[i].setZero();
  for (std::size_t i = ufirst; i < un; ++i) {
    const Vector3d v = (trial.position[i] - start.position[i]) * inv_h;
    // psi = log(q_n^* q) and the coefficient of J_r^{-1}(psi) from the relative quaternion together.
    const RelativeRotation relative = relative_rotation(start.orientation[i], trial.orientation[i], with_matrix);
    const Vector3d& psi = relative.psi;
    const Vector3d w = psi * inv_h;
    velocity_[i].head<3>() = v;
    velocity_[i].tail<3>() = w;

    const double m = rod_.node_mass[i];
    residual[i].head<3>() += m * ((v - start.velocity[i]) * inv_h + alpha * v);
    const Vector3d& J = rod_.node_inertia[i];
    const Vector3d Jw = J.cwiseProduct(w);
    residual[i].tail<3>() += J.cwiseProduct(w - start.angular_velocity[i]) * inv_h + w.cross(Jw) + alpha * Jw;
    if (!with_matrix) continue;

    const lanes::Lanes4 p4 = lanes::load3(psi);
    const M3 hp = lanes::hat(p4);
    const M3 hp2 = lanes::outer(p4, p4) - lanes::identity(psi.squaredNorm());
    velocity_jacobian[i] = lanes::identity(1.0) + 0.5 * hp + relative.coef.c * hp2;  // J_r^{-1}(psi)
    const lanes::Lanes4 J4 = lanes::load3(J);
    const M3 dres_dw = lanes::diagonal((inv_h + alpha) * J4) + lanes::scale_columns(lanes::hat(lanes::load3(w)), J4) -
                       lanes::hat(lanes::load3(Jw));
    const M3 zero = lanes::identity(0.0);
    lanes::add_blocks(matrix.diag(static_cast<int>(i)), lanes::identity(m * inv_h * (inv_h + alpha)), zero, zero,
                      inv_h * (dres_dw * velocity_jacobian[i]));
  }

  // 3. Stiffness-proportional damping: beta K u.
  if (settings_.rayleigh_stiffness > 0.0) {
    const double beta = settings_.rayleigh_stiffness;
    thread_local std::vector<Vector6d> ku;
    damping_.multiply(velocity_, ku);
    // d(beta K u)/dq: beta K / h on translations, beta K J_r^{-1} / h on rotation increments.
    const double bh = beta * inv_h;
    if (with_matrix) {
      for (std::size_t j = ufirst; j < un; ++j) velocity_jacobian[j] = bh * velocity_jacobian[j];
    }
    // out += [bh K_left, K_right V_j], column by column in four-lane vectors.
    auto add_scaled = [&](Matrix6d& out, const Matrix6d& k, std::size_t j) {
      const M3& v = velocity_jacobian[j];
      for (int c = 0; c < 3; ++c) {
        double* column = out.data() + 6 * c;
        lanes::store(lanes::load(column) + bh * lanes::load(k.data() + 6 * c), column);
      }
      for (int c = 0; c < 3; ++c) {
        double* column = out.data() + 18 + 6 * c;
        lanes::Lanes6 sum = lanes::load(column);
        for (int l = 0; l < 3; ++l) sum = sum + v.col[c][l] * lanes::load(k.data() + 18 + 6 * l);
        lanes::store(sum, column);
      }
    };
    for (std::size_t i = ufirst; i < un; ++i) {
      residual[i] += beta * ku[i];
      if (!with_matrix) continue;
      const int ii = static_cast<int>(i);
      add_scaled(matrix.diag(ii), damping_.diag(ii), i);
      if (i > ufirst) add_scaled(matrix.lower(ii), damping_.lower(ii), i - 1);
      if (i + 1 < un) add_scaled(matrix.upper(ii), damping_.upper(ii), i + 1);
    }
  }

  // 4. The node loads (gravity, the magnets' wrenches).
  const LoadContext context{rod_, trial, field, settings_.gravity, first, &last_dipole_jacobians_};
  for (const ListedLoad& l : node_loads()) l.load.add(context, residual, matrix_or_null);

  // 5. Loads held constant over the step.
  for (std::size_t i = ufirst; i < loads.node_wrench.size() && i < un; ++i) residual[i] -= loads.node_wrench[i];

  // 6. Prescribed nodes take no increment; their residual is kept: it is the support's reaction.
  if (with_matrix) {
    for (const PrescribedNode& p : loads.prescribed) matrix.fix_node(p.node);
  }
}

// A Newton solve of one (sub)step, as docs/architecture.md describes it: a Newton increment from a fresh
// factorisation; a damped step along it (Deuflhard's test); then either converged, or a chord step that keeps the
// factorisation while the simplified corrections contract fast, or a fresh Newton matrix at the new iterate.
bool BackwardEulerStepper::newton(const RodState& start, RodState& state, double dt, const MagneticField& field,
                                  const StepLoads& loads, bool follow_chords, StepStats& stats) {
  start_iterate(start, state, loads);
  NewtonRun run;
  assemble_into(start, state, dt, &field, loads, true, residual_, &matrix_);
  run.norm = newton_increment(loads, run, stats);
  for (;;) {
    stats.increment = run.norm;
    if (!run.chord) {
      if (!std::isfinite(run.norm)) return false;   // a singular or non-finite solve: the step is cut
      if (run.norm < settings_.newton_tolerance) {  // converged on a Newton increment
        retract(state, increment_, 1.0, prescribed_, follow_chords);
        return true;
      }
    }
    const DampedStep step = damped_step(start, state, dt, field, loads, follow_chords, run);
    if (step.too_small) return false;
    if (run.factorisations == 1 && !run.chord) first_trial_accepted_ = step.accepted && step.scale == 1.0;
    if (step.accepted) {
      state.position.swap(trial_.position);
      state.orientation.swap(trial_.orientation);
      std::swap(residual_, trial_residual_);
      if (converged_on_simplified(step, run)) {
        finish_on_simplified(start, state, dt, field, loads, follow_chords, step, stats);
        return true;
      }
      if (keeps_factorisation(step, run)) {  // chord Newton: the next correction from the same factorisation
        std::swap(increment_, trial_increment_);
        run.norm = step.simplified;
        run.chord = true;
        ++run.chord_steps;
        continue;
      }
    }
    if (run.factorisations >= settings_.max_iterations) return false;
    fresh_matrix(start, state, dt, field, loads, step);
    run.chord = false;
    run.norm = newton_increment(loads, run, stats);
  }
}

// The first iterate: the previous state (a constant-velocity predictor overshoots when a stiff rod whips), with the
// prescribed nodes at their targets.
void BackwardEulerStepper::start_iterate(const RodState& start, RodState& state, const StepLoads& loads) {
  const std::size_t n = state.position.size();
  state.position = start.position;
  state.orientation = start.orientation;
  prescribed_.assign(n, 0);
  for (const PrescribedNode& p : loads.prescribed) {
    state.position[static_cast<std::size_t>(p.node)] = p.position;
    state.orientation[static_cast<std::size_t>(p.node)] = p.orientation;
    prescribed_[static_cast<std::size_t>(p.node)] = 1;
  }
  pending_ = false;
  pending_assembly_ = false;
}

// -residual, zero at prescribed nodes (they take no increment).
void BackwardEulerStepper::right_hand_side(const std::vector<Vector6d>& residual, std::vector<Vector6d>& rhs,
                                           const StepLoads& loads) const {
  for (std::size_t i = 0; i < rhs.size(); ++i) rhs[i] = -residual[i];
  for (const PrescribedNode& p : loads.prescribed) rhs[static_cast<std::size_t>(p.node)].setZero();
}

// The Newton increment from residual_ and the freshly assembled matrix_: factorise, solve; its scaled norm (infinite
// when the matrix is singular or the increment not finite).
double BackwardEulerStepper::newton_increment(const StepLoads& loads, NewtonRun& run, StepStats& stats) {
  ++run.factorisations;
  ++stats.iterations;
  if (!matrix_.factor()) return std::numeric_limits<double>::infinity();
  right_hand_side(residual_, increment_, loads);
  matrix_.solve(increment_);
  const double norm = increment_norm(increment_, length_scale_);
  return std::isfinite(norm) ? norm : std::numeric_limits<double>::infinity();
}

// Damped Newton with Deuflhard's natural monotonicity test: a step is taken when the simplified Newton correction at
// the trial point (old factorisation, new residual) is smaller than this increment. Unlike a residual norm it does
// not depend on how forces and torques, or stiff stretching and soft bending, are weighted against each other.
// Trials are assembled with their residual only: the matrix of an accepted point is assembled only when a fresh
// factorisation is needed. The trial is left in trial_, its simplified correction in trial_increment_.
BackwardEulerStepper::DampedStep BackwardEulerStepper::damped_step(const RodState& start, const RodState& state,
                                                                   double dt, const MagneticField& field,
                                                                   const StepLoads& loads, bool follow_chords,
                                                                   const NewtonRun& run) {
  DampedStep step;
  for (;;) {
    trial_.position = state.position;
    trial_.orientation = state.orientation;
    retract(trial_, increment_, step.scale, prescribed_, follow_chords);
    // The first step from the start state rarely contracts fast enough for its factorisation to be kept: its trial
    // is assembled with its matrix, as the next iterate's, unless the last solve's first full step was rejected (a
    // snap-through under way, where that matrix is mostly thrown away).
    const bool with_matrix = run.factorisations == 1 && !run.chord && step.scale == 1.0 && first_trial_accepted_;
    step.speculated = with_matrix;
    assemble_into(start, trial_, dt, &field, loads, false, trial_residual_, with_matrix ? &trial_matrix_ : nullptr);
    right_hand_side(trial_residual_, trial_increment_, loads);
    matrix_.solve(trial_increment_);
    step.simplified = increment_norm(trial_increment_, length_scale_);
    if (std::isfinite(step.simplified) && step.simplified <= (1.0 - 0.25 * step.scale) * run.norm) {
      step.accepted = true;
      return step;
    }
    if (run.chord) return step;  // a simplified correction is not damped: a fresh Newton step from this state instead
    // The simplified correction grows about as the cube of the step where the stretching of a large rotation
    // increment dominates: the step is cut to where that model meets the test, by 2 to 4 at a time.
    const double ratio = step.simplified / run.norm;
    step.scale *= std::isfinite(ratio) ? std::clamp(std::cbrt(0.75 / ratio), 0.25, 0.5) : 0.25;
    // A step that must be damped below 1/64 is cut instead: half the time step is cheaper than the residuals of a
    // long search, and closer to the solution.
    if (step.scale < kSmallestDamping) {
      step.too_small = true;
      return step;
    }
  }
}

// Converged when a full step's simplified correction is below the tolerance and contracts (by 2 at least, so that
// what remains after it is smaller than the correction).
bool BackwardEulerStepper::converged_on_simplified(const DampedStep& step, const NewtonRun& run) const {
  return step.scale == 1.0 && step.simplified < settings_.newton_tolerance && step.simplified <= 0.5 * run.norm;
}

// While the simplified corrections contract fast, the factorisation is kept (chord Newton): each further iteration
// costs one residual and one solve instead of a matrix and its factorisation.
bool BackwardEulerStepper::keeps_factorisation(const DampedStep& step, const NewtonRun& run) const {
  return step.scale == 1.0 && run.factorisations > 1 && step.simplified <= kChordContraction * run.norm &&
         run.chord_steps < settings_.max_iterations;
}

// The state takes the last simplified correction; the matrix of the last iterate is assembled and factorised only
// if the contact solve asks for it (newton_matrix()).
void BackwardEulerStepper::finish_on_simplified(const RodState& start, RodState& state, double dt,
                                                const MagneticField& field, const StepLoads& loads, bool follow_chords,
                                                const DampedStep& step, StepStats& stats) {
  stats.increment = step.simplified;
  if (step.speculated) {
    pending_ = true;  // its matrix is in trial_matrix_
  } else {
    keep_last_iterate(start, state, dt, field, loads);
  }
  retract(state, trial_increment_, 1.0, prescribed_, follow_chords);
}

// A fresh Newton matrix at the current iterate: the accepted trial's, when it was assembled with it, else assembled
// now.
void BackwardEulerStepper::fresh_matrix(const RodState& start, const RodState& state, double dt,
                                        const MagneticField& field, const StepLoads& loads, const DampedStep& step) {
  if (step.speculated && step.accepted) {
    std::swap(matrix_, trial_matrix_);
  } else {
    assemble_into(start, state, dt, &field, loads, false, residual_, &matrix_);
  }
}

void BackwardEulerStepper::keep_last_iterate(const RodState& start, const RodState& state, double dt,
                                             const MagneticField& field, const StepLoads& loads) {
  pending_ = true;
  pending_assembly_ = true;
  last_start_ = &start;
  last_dt_ = dt;
  last_loads_.prescribed = loads.prescribed;
  last_iterate_.position = state.position;
  last_iterate_.orientation = state.orientation;
  last_dipole_jacobians_.resize(rod_.dipoles.size());
  for (std::size_t k = 0; k < rod_.dipoles.size(); ++k) {
    const NodeDipole& d = rod_.dipoles[k];
    const auto i = static_cast<std::size_t>(d.node);
    last_dipole_jacobians_[k] = dipole_wrench(d, state.position[i], state.orientation[i], field, true).jacobian;
  }
}

const BlockTridiagonal& BackwardEulerStepper::newton_matrix() const {
  if (pending_) {
    pending_ = false;
    // The matrix of the last iterate; should it be singular, the previous factorisation is kept.
    if (pending_assembly_) {
      pending_assembly_ = false;
      assemble_into(*last_start_, last_iterate_, last_dt_, nullptr, last_loads_, false, scratch_residual_,
                    &trial_matrix_);
    }
    if (trial_matrix_.factor()) std::swap(matrix_, trial_matrix_);
  }
  return matrix_;
}

void BackwardEulerStepper::substep(RodState& state, double dt, const MagneticField& field, const StepLoads& loads,
                                   int depth, StepStats& stats) {
  RodState& start = starts_[static_cast<std::size_t>(depth)];
  start = state;
  // The chord-following update first; should it fail (it can lead a quasi-static solve with large rotation
  // increments astray), the plain update x += dx, before the step is cut.
  if (newton(start, state, dt, field, loads, true, stats) || newton(start, state, dt, field, loads, false, stats)) {
    for (std::size_t i = 0; i < state.position.size(); ++i) {
      state.velocity[i] = (state.position[i] - start.position[i]) / dt;
      state.angular_velocity[i] = so3::log(start.orientation[i].conjugate() * state.orientation[i]) / dt;
    }
    return;
  }
  state = start;
  if (depth >= settings_.max_halvings) {
    std::ostringstream message;
    message << "Newton iterations did not converge even with the time step cut to " << dt
            << " s (last scaled increment " << stats.increment << ", tolerance " << settings_.newton_tolerance << ")";
    throw SimulationError(message.str());
  }
  // Two half steps; prescribed nodes pass through the midpoint of their motion.
  StepLoads half = loads;
  for (PrescribedNode& p : half.prescribed) {
    const auto i = static_cast<std::size_t>(p.node);
    p.position = 0.5 * (start.position[i] + p.position);
    p.orientation = start.orientation[i].slerp(0.5, p.orientation);
  }
  ++stats.substeps;
  substep(state, 0.5 * dt, field, half, depth + 1, stats);
  substep(state, 0.5 * dt, field, loads, depth + 1, stats);
}

StepStats BackwardEulerStepper::step(RodState& state, double dt, const MagneticField& field, const StepLoads& loads) {
  StepStats stats;
  stats.substeps = 1;
  substep(state, dt, field, loads, 0, stats);
  return stats;
}

const std::vector<Vector6d>& BackwardEulerStepper::residual_at(const RodState& start, const RodState& state, double dt,
                                                               const MagneticField& field, const StepLoads& loads) {
  assemble_into(start, state, dt, &field, loads, false, reaction_, nullptr);
  return reaction_;
}

RodEnergy BackwardEulerStepper::energy(const RodState& state, const MagneticField& field) const {
  RodEnergy e;
  for (std::size_t a = 0; a + 1 < state.position.size(); ++a) {
    e.elastic += cosserat_element(state.position[a], state.orientation[a], state.position[a + 1],
                                  state.orientation[a + 1], rod_.elements[a], Tangent::none)
                     .energy;
  }
  for (std::size_t i = 0; i < state.position.size(); ++i) {
    e.kinetic += 0.5 * rod_.node_mass[i] * state.velocity[i].squaredNorm();
    e.kinetic += 0.5 * state.angular_velocity[i].dot(rod_.node_inertia[i].cwiseProduct(state.angular_velocity[i]));
  }
  const LoadContext context{rod_, state, &field, settings_.gravity, 0, nullptr};
  for (const ListedLoad& l : node_loads()) e.*l.energy += l.load.energy(context);
  return e;
}

}  // namespace mcrsim
