#include "mcrsim/contact/rod_contact.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mcrsim/contact/contact_jacobian.hpp"
#include "mcrsim/contact/field_proximity.hpp"
#include "mcrsim/contact/friction_solver.hpp"
#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {
constexpr double kIndefiniteTolerance = 1e-3;  // negative pivot of the Delassus matrix, relative to the largest
constexpr double kCrossingTolerance = 0.75;    // of the radius: how far behind a face's plane a step may start
constexpr double kRegularisation = 1e-6;       // each contact's added compliance, relative to its own
}  // namespace

ProximityOptions probe_options(const RodContactSettings& settings) {
  ProximityOptions options;
  options.alarm_distance = settings.alarm_distance + settings.distance;
  options.max_sample_spacing = settings.sample_spacing;
  options.max_penetration = settings.max_penetration;
  return options;
}

RodContactSolver::RodContactSolver(CollisionMesh mesh, RodContactSettings settings,
                                   std::shared_ptr<const WallField> field)
    : RodContactSolver(std::make_shared<const CollisionMesh>(std::move(mesh)), settings, std::move(field)) {}

RodContactSolver::RodContactSolver(std::shared_ptr<const CollisionMesh> mesh, RodContactSettings settings,
                                   std::shared_ptr<const WallField> field)
    : mesh_(std::move(mesh)), settings_(settings), field_(std::move(field)) {
  if (settings_.sheath_radius < 0.0) {
    const ClosestPoint c =
        settings_.port_axis.squaredNorm() > 0.0 ? mesh_->closest_point(settings_.port) : ClosestPoint{};
    settings_.sheath_radius = c.found && c.signed_distance > 0.0 ? c.signed_distance : 0.0;
  }
}

Eigen::VectorXd RodContactSolver::warm_start(const Rod& rod, const RodState& state,
                                             const std::vector<Constraint>& constraints,
                                             const std::vector<RodContact>& from) const {
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * constraints.size()));
  for (std::size_t c = 0; c < constraints.size(); ++c) {
    const RodContact& here = constraints[c].record;
    const auto a = static_cast<std::size_t>(here.segment);
    const double length = (state.position[a + 1] - state.position[a]).norm();
    const double reach = std::max(2.0 * settings_.sample_spacing, 2.0 * rod.elements[a].outer_radius);
    const RodContact* best = nullptr;  // the nearest contact of `from` that is this one
    for (const RodContact& p : from) {
      if (same_contact(p, here, length, reach) &&
          (best == nullptr || std::abs(p.parameter - here.parameter) < std::abs(best->parameter - here.parameter))) {
        best = &p;
      }
    }
    if (best != nullptr) impulse.segment<3>(static_cast<Eigen::Index>(3 * c)) = constraints[c].frame * best->force;
  }
  return impulse;
}

void RodContactSolver::measure_gaps(const Rod& rod, const RodState& state, std::vector<RodContact>& contacts) const {
  for (RodContact& c : contacts) {
    const auto a = static_cast<std::size_t>(c.segment);
    const Vector3d axis_point = state.position[a] + c.parameter * (state.position[a + 1] - state.position[a]);
    c.end_gap = (axis_point - c.point).dot(c.normal) - rod.elements[a].outer_radius - settings_.distance;
  }
}

std::string RodContactSolver::describe_conditioning() const {
  if (constraints_ < 2) return {};
  char text[400];
  const auto& a = dependent_a_;
  const auto& b = dependent_b_;
  std::snprintf(text, sizeof text,
                "%d contacts; the most nearly dependent are on elements %d and %d, at wall points (%.4g, %.4g, %.4g) "
                "and (%.4g, %.4g, %.4g) m with normals (%.3f, %.3f, %.3f) and (%.3f, %.3f, %.3f), normal "
                "constraints correlated %.9f",
                constraints_, a.segment, b.segment, a.point.x(), a.point.y(), a.point.z(), b.point.x(), b.point.y(),
                b.point.z(), a.normal.x(), a.normal.y(), a.normal.z(), b.normal.x(), b.normal.y(), b.normal.z(),
                dependence_);
  return text;
}

std::vector<RodContact> RodContactSolver::correct(const Rod& rod, const RodState& start, RodState& state,
                                                  const BlockTridiagonal& matrix, const StepLoads& loads, Pass pass) {
  const bool first_pass = pass == Pass::first;
  prescribed_.assign(static_cast<std::size_t>(rod.nodes()), 0);
  for (const PrescribedNode& p : loads.prescribed) prescribed_[static_cast<std::size_t>(p.node)] = 1;
  indefinite_ = false;
  deepest_ = 0.0;
  deepest_relative_ = 0.0;

  detect(rod, state, first_pass);
  const std::vector<const ContactCandidate*> kept = select(rod, start);
  if (kept.empty()) return {};
  const std::vector<Constraint> constraints = constrain(rod, start, state, kept);
  const Compliance compliance = delassus(matrix, constraints);
  const Eigen::VectorXd impulse = solve_friction(rod, state, constraints, compliance, first_pass);
  return apply(rod, state, matrix, constraints, impulse);
}

// 1. Detection on the free motion, on the segments that can move (not both nodes prescribed: the part still outside
// the entry is not probed). A further pass re-probes only the segments that met a wall in the first pass or have
// since moved by half the alarm distance: any other is still farther than that from every wall.
void RodContactSolver::detect(const Rod& rod, const RodState& state, bool first_pass) {
  const int n = rod.nodes();
  if (first_pass) {
    first_positions_ = state.position;
    near_wall_.assign(static_cast<std::size_t>(n), 0);
  }
  const double settled = 0.5 * (settings_.alarm_distance + settings_.distance);
  probe_positions_ = state.position;
  segments_.clear();
  probed_.clear();
  for (int e = 0; e + 1 < n; ++e) {
    const auto u = static_cast<std::size_t>(e);
    if (prescribed_[u] && prescribed_[u + 1]) continue;
    if (!first_pass && !near_wall_[u] && (state.position[u] - first_positions_[u]).norm() < settled &&
        (state.position[u + 1] - first_positions_[u + 1]).norm() < settled)
      continue;
    segments_.push_back({state.position[u], state.position[u + 1], rod.elements[u].outer_radius});
    probed_.push_back(e);
  }
  const ProximityOptions options = probe_options(settings_);
  if (field_) {
    field_proximity(*field_, segments_, options, candidates_);
  } else {
    mesh_->proximity(segments_, options, candidates_);
  }
  for (ContactCandidate& c : candidates_) {
    c.segment = probed_[static_cast<std::size_t>(c.segment)];
    if (first_pass) near_wall_[static_cast<std::size_t>(c.segment)] = 1;
  }
  add_sheath_candidate(rod);
}

// The segment through the port (its first node prescribed outside, its second inside) passes through the entry's
// cross-section: its point at the port's distance from the prescribed node, along the segment, stays within
// sheath_radius of the axis. A candidate only once the free motion has taken that point beyond it (a segment that
// the field swings about its prescribed node, its tip out through the entry), so that runs which never do that
// are unchanged.
void RodContactSolver::add_sheath_candidate(const Rod& rod) {
  if (settings_.sheath_radius <= 0.0 || settings_.port_axis.squaredNorm() == 0.0) return;
  for (int e = 0; e + 1 < rod.nodes(); ++e) {
    const auto a = static_cast<std::size_t>(e);
    if (!prescribed_[a] || prescribed_[a + 1]) continue;
    const double port = port_fraction(a, false);
    if (port <= 0.0 || port >= 1.0) return;
    ContactCandidate c;
    c.segment = e;
    c.parameter = port;
    c.axis_point = probe_positions_[a] + port * (probe_positions_[a + 1] - probe_positions_[a]);
    const Vector3d from_port = c.axis_point - settings_.port;
    const Vector3d from_axis = from_port - from_port.dot(settings_.port_axis) * settings_.port_axis;
    const double offset = from_axis.norm();
    c.gap = settings_.sheath_radius - offset - rod.elements[a].outer_radius;
    if (offset < 1e-12 || c.gap >= 0.0) return;
    c.normal = -from_axis / offset;
    c.wall_point = c.axis_point - (settings_.sheath_radius - offset) * c.normal;
    c.triangle = kSheath;
    candidates_.push_back(c);
    near_wall_[a] = 1;
    return;
  }
}

// The fraction of segment a (nodes a, a + 1 of the latest detection) from its prescribed end (node a + 1 when
// `from_b`) to the port, measured along the segment: the part still behind the port.
double RodContactSolver::port_fraction(std::size_t a, bool from_b) const {
  const double length = (probe_positions_[a + 1] - probe_positions_[a]).norm();
  const double behind = (settings_.port - probe_positions_[from_b ? a + 1 : a]).dot(settings_.port_axis);
  return length > 0.0 ? behind / length : 1.0;
}

// 2. Per segment the closest candidate of each distinct wall direction (a channel's floor and ceiling are two), and on
// a segment from a prescribed node only candidates beyond the entry port, measured along the segment: the field may
// tilt the segment through the port so far that its free end sags behind the port's plane while it is inside.
std::vector<const ContactCandidate*> RodContactSolver::select(const Rod& rod, const RodState& start) const {
  std::vector<const ContactCandidate*> sorted;
  for (const ContactCandidate& c : candidates_) {
    const bool fixed_a = prescribed_[static_cast<std::size_t>(c.segment)];
    const bool fixed_b = prescribed_[static_cast<std::size_t>(c.segment + 1)];
    if ((fixed_a || fixed_b) && c.triangle != kSheath &&
        (fixed_a ? c.parameter : 1.0 - c.parameter) < port_fraction(static_cast<std::size_t>(c.segment), !fixed_a))
      continue;
    // An axis point behind a wall is inside a solid, and behind every face of it within reach: the post's side it
    // just crossed, but also the post's top and bottom caps a channel height away (one of them coincident with the
    // lid, facing the other way). A face counts as penetrated only if the same material point was in front of its
    // plane at the start of the step, or less than a radius behind it: an axis in contact with the lid is a radius
    // behind the plane of the post's top there.
    const double radius = rod.elements[static_cast<std::size_t>(c.segment)].outer_radius;
    if (c.gap < -radius) {
      const auto a = static_cast<std::size_t>(c.segment);
      const Vector3d before = start.position[a] + c.parameter * (start.position[a + 1] - start.position[a]);
      if ((c.wall_point - before).dot(c.normal) > kCrossingTolerance * radius) continue;
    }
    sorted.push_back(&c);
  }
  std::stable_sort(sorted.begin(), sorted.end(), [](const ContactCandidate* a, const ContactCandidate* b) {
    return a->segment != b->segment ? a->segment < b->segment : a->gap < b->gap;
  });
  std::vector<const ContactCandidate*> kept;
  for (std::size_t i = 0; i < sorted.size();) {
    std::size_t j = i;
    int count = 0;
    const std::size_t first = kept.size();
    for (; j < sorted.size() && sorted[j]->segment == sorted[i]->segment; ++j) {
      bool distinct = count < settings_.max_per_segment;
      for (std::size_t k = first; k < kept.size() && distinct; ++k) {
        if (kept[k]->normal.dot(sorted[j]->normal) > std::cos(0.5)) distinct = false;
      }
      if (distinct) {
        kept.push_back(sorted[j]);
        ++count;
      }
    }
    i = j;
  }
  return kept;
}

// 3. The contacts as constraints: frame, Jacobian, and gap and tangential slide at the free motion.
std::vector<RodContactSolver::Constraint> RodContactSolver::constrain(
    const Rod& rod, const RodState& start, const RodState& state,
    const std::vector<const ContactCandidate*>& kept) const {
  // Generalised displacement of each node over the step: (dx world, body rotation vector).
  std::vector<Vector6d> moved(state.position.size());
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved[i].head<3>() = state.position[i] - start.position[i];
    moved[i].tail<3>() = so3::log(start.orientation[i].conjugate() * state.orientation[i]);
  }
  std::vector<Constraint> constraints;
  constraints.reserve(kept.size());
  for (const ContactCandidate* cand : kept) {
    const auto a = static_cast<std::size_t>(cand->segment);
    Constraint c;
    c.frame = contact_frame(cand->normal, state.position[a + 1] - state.position[a]);
    c.jacobian =
        contact_jacobian(*cand, c.frame, rod.elements[a].outer_radius, state.orientation[a], state.orientation[a + 1]);
    const Vector3d slide = c.jacobian.block_a * moved[a] + c.jacobian.block_b * moved[a + 1];
    c.free_motion = Vector3d(cand->gap - settings_.distance, slide[1], slide[2]);
    c.record.segment = cand->segment;
    c.record.parameter = cand->parameter;
    c.record.point = cand->wall_point;
    c.record.normal = cand->normal;
    c.record.gap = cand->gap;
    constraints.push_back(c);
  }
  return constraints;
}

// H_c^T lambda added into the node wrenches (prescribed nodes take none).
void RodContactSolver::spread(const Constraint& c, const Vector3d& lambda, std::vector<Vector6d>& wrench) const {
  const ContactJacobian& j = c.jacobian;
  const auto a = static_cast<std::size_t>(j.node_a);
  const auto b = static_cast<std::size_t>(j.node_b);
  if (!prescribed_[a]) wrench[a] += j.block_a.transpose() * lambda;
  if (!prescribed_[b]) wrench[b] += j.block_b.transpose() * lambda;
}

// 4. The Delassus matrix W = H A^-1 H^T of the contacts that can move, its conditioning for the messages, its
// inertia (an indefinite W marks an unstable free motion) and its regularisation.
RodContactSolver::Compliance RodContactSolver::delassus(const BlockTridiagonal& matrix,
                                                        const std::vector<Constraint>& constraints) {
  const std::size_t k = constraints.size();
  std::vector<Vector6d> rhs(prescribed_.size());
  Eigen::VectorXd free_motion(static_cast<Eigen::Index>(3 * k));
  for (std::size_t c = 0; c < k; ++c)
    free_motion.segment<3>(static_cast<Eigen::Index>(3 * c)) = constraints[c].free_motion;
  Eigen::MatrixXd all(static_cast<Eigen::Index>(3 * k), static_cast<Eigen::Index>(3 * k));
  // The responses are read at the contacts' nodes only, from the first contact's element on: each solve sweeps
  // from its own contact forward and back to there.
  int needed = constraints[0].jacobian.node_a;
  for (const Constraint& c : constraints) needed = std::min(needed, c.jacobian.node_a);
  for (std::size_t c = 0; c < k; ++c) {
    for (int j = 0; j < 3; ++j) {
      for (std::size_t i = static_cast<std::size_t>(needed); i < rhs.size(); ++i) rhs[i].setZero();
      spread(constraints[c], Vector3d::Unit(j), rhs);
      matrix.solve_from(rhs, needed, constraints[c].jacobian.node_a);  // displacement per unit contact force
      for (std::size_t d = 0; d < k; ++d) {
        const ContactJacobian& jd = constraints[d].jacobian;
        const Vector3d response = jd.block_a * rhs[static_cast<std::size_t>(jd.node_a)] +
                                  jd.block_b * rhs[static_cast<std::size_t>(jd.node_b)];
        all.block<3, 1>(static_cast<Eigen::Index>(3 * d), static_cast<Eigen::Index>(3 * c + j)) = response;
      }
    }
  }
  // The Newton matrix is not exactly symmetric away from equilibrium; the contact problem uses its symmetric part.
  all = 0.5 * (all + all.transpose()).eval();

  // A contact that only touches prescribed nodes cannot be moved by its force: it is left out.
  Compliance out;
  const double largest = all.diagonal().cwiseAbs().maxCoeff();
  for (std::size_t c = 0; c < k; ++c) {
    const auto i = static_cast<Eigen::Index>(3 * c);
    if (all(i, i) > 1e-12 * largest) out.active.insert(out.active.end(), {i, i + 1, i + 2});
  }
  out.w = all(out.active, out.active);
  out.b = free_motion(out.active);

  // The most nearly dependent pair of normal constraints, for the messages of a step that cannot be solved.
  const std::vector<Eigen::Index>& active = out.active;
  Eigen::MatrixXd& w = out.w;
  constraints_ = static_cast<int>(active.size() / 3);
  dependence_ = 0.0;
  for (std::size_t p = 0; p < active.size(); p += 3) {
    for (std::size_t q = p + 3; q < active.size(); q += 3) {
      const auto i = static_cast<Eigen::Index>(p), j = static_cast<Eigen::Index>(q);
      const double correlation = std::abs(w(i, j)) / std::sqrt(w(i, i) * w(j, j));
      if (correlation > dependence_) {
        dependence_ = correlation;
        dependent_a_ = constraints[static_cast<std::size_t>(active[p] / 3)].record;
        dependent_b_ = constraints[static_cast<std::size_t>(active[q] / 3)].record;
      }
    }
  }

  // An unstable free motion (a tip magnet turned against the field while pressed on a wall, a buckling shaft) has an
  // indefinite Newton matrix: the contact problem has no meaningful solution at this step size.
  if (!active.empty()) {
    const Eigen::LDLT<Eigen::MatrixXd> inertia(w);
    const double scale = inertia.vectorD().cwiseAbs().maxCoeff();
    indefinite_ = inertia.vectorD().minCoeff() < -kIndefiniteTolerance * scale;
  }
  // Dependent contacts (two on one element facing nearly the same way, a tip wedged between two walls, a corner) make
  // W singular: their forces are not unique, and along the dependent direction a near-singular W turns round-off
  // into forces without bound. Each contact gets a compliance of a small fraction of its own (a gap error of that
  // fraction of the correction), which bounds the forces and picks the least-norm split.
  for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, i) += kRegularisation * w(i - i % 3, i - i % 3);
  return out;
}

// 5. Coulomb friction on gaps and step displacements; the first pass starts from the last accepted step's forces on
// the same contacts. Returns the 3k impulses (zero for the contacts left out).
Eigen::VectorXd RodContactSolver::solve_friction(const Rod& rod, const RodState& state,
                                                 const std::vector<Constraint>& constraints, const Compliance& c,
                                                 bool first_pass) const {
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * constraints.size()));
  if (c.active.empty()) return impulse;
  FrictionSolverOptions solver;
  solver.tolerance = 1e-9;
  solver.max_iterations = 5000;
  Eigen::VectorXd start_impulse;
  if (first_pass && !previous_.empty()) start_impulse = warm_start(rod, state, constraints, previous_)(c.active);
  const std::vector<double> mu(c.active.size() / 3, settings_.friction);
  const FrictionSolution reduced = solve_coulomb_friction(c.w, c.b, mu, start_impulse, solver);
  impulse(c.active) = reduced.impulse;
  return impulse;
}

// 6. The step's correction A^-1 H^T lambda applied to the state. The forces are put exactly into their cones (the
// active-set solve meets the cone to its tolerance only): they are the forces whose correction the state then
// carries, to the solver's tolerance.
std::vector<RodContact> RodContactSolver::apply(const Rod& rod, RodState& state, const BlockTridiagonal& matrix,
                                                const std::vector<Constraint>& constraints,
                                                const Eigen::VectorXd& impulse) {
  const std::size_t found = constraints.size();
  std::vector<Vector6d> rhs(prescribed_.size(), Vector6d::Zero());
  std::vector<RodContact> contacts;
  for (std::size_t c = 0; c < constraints.size(); ++c) {
    const auto o = static_cast<Eigen::Index>(3 * c);
    const Vector3d lambda = project_onto_friction_cone(impulse.segment<3>(o), settings_.friction);
    if (!(lambda[0] > 0.0)) continue;
    spread(constraints[c], lambda, rhs);
    RodContact& out = contacts.emplace_back(constraints[c].record);
    out.force = constraints[c].frame.transpose() * lambda;
    out.normal_force = lambda[0];
    if (c < found) {  // how deep the state this pass corrected was in the wall
      const double radius = rod.elements[static_cast<std::size_t>(out.segment)].outer_radius;
      deepest_ = std::min(deepest_, out.gap - settings_.distance);
      deepest_relative_ = std::min(deepest_relative_, (out.gap - settings_.distance) / radius);
    }
  }
  matrix.solve(rhs);
  for (std::size_t u = 0; u < rhs.size(); ++u) {
    if (prescribed_[u]) continue;
    state.position[u] += rhs[u].head<3>();
    state.orientation[u] = (state.orientation[u] * so3::exp(rhs[u].tail<3>())).normalized();
  }
  return contacts;
}

}  // namespace mcrsim
