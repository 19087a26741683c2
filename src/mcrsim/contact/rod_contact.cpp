#include "mcrsim/contact/rod_contact.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "mcrsim/contact/contact_jacobian.hpp"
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

RodContactSolver::RodContactSolver(CollisionMesh mesh, RodContactSettings settings)
    : mesh_(std::move(mesh)), settings_(settings) {}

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
  const int n = rod.nodes();
  std::vector<bool> prescribed(static_cast<std::size_t>(n), false);
  for (const PrescribedNode& p : loads.prescribed) prescribed[static_cast<std::size_t>(p.node)] = true;

  // 1. Detection on the free motion, on the segments that can move (not both nodes prescribed: the part still
  // outside the entry is not probed). A further pass re-probes only the segments that met a wall in the first
  // pass or have since moved by half the alarm distance: any other is still farther than that from every wall.
  if (first_pass) {
    first_positions_ = state.position;
    near_wall_.assign(static_cast<std::size_t>(n), 0);
  }
  const double settled = 0.5 * (settings_.alarm_distance + settings_.distance);
  segments_.clear();
  probed_.clear();
  for (int e = 0; e + 1 < n; ++e) {
    const auto u = static_cast<std::size_t>(e);
    if (prescribed[u] && prescribed[u + 1]) continue;
    if (!first_pass && !near_wall_[u] && (state.position[u] - first_positions_[u]).norm() < settled &&
        (state.position[u + 1] - first_positions_[u + 1]).norm() < settled)
      continue;
    segments_.push_back({state.position[u], state.position[u + 1], rod.elements[u].outer_radius});
    probed_.push_back(e);
  }
  ProximityOptions options;
  options.alarm_distance = settings_.alarm_distance + settings_.distance;
  options.max_sample_spacing = settings_.sample_spacing;
  options.max_penetration = settings_.max_penetration;
  mesh_.proximity(segments_, options, candidates_);
  for (ContactCandidate& c : candidates_) {
    c.segment = probed_[static_cast<std::size_t>(c.segment)];
    if (first_pass) near_wall_[static_cast<std::size_t>(c.segment)] = 1;
  }

  // Keep per segment the closest candidate of each distinct wall direction (a channel's floor and ceiling are
  // two), and on a segment from a prescribed node only candidates beyond the entry port.
  std::vector<const ContactCandidate*> kept;
  {
    std::vector<const ContactCandidate*> sorted;
    for (const ContactCandidate& c : candidates_) {
      const bool fixed_a = prescribed[static_cast<std::size_t>(c.segment)];
      const bool fixed_b = prescribed[static_cast<std::size_t>(c.segment + 1)];
      if ((fixed_a || fixed_b) && (c.axis_point - settings_.port).dot(settings_.port_axis) < 0.0) continue;
      // An axis point behind a wall is inside a solid, and behind every face of it within reach: the post's
      // side it just crossed, but also the post's top and bottom caps a channel height away (one of them
      // coincident with the lid, facing the other way). A face counts as penetrated only if the same material
      // point was in front of its plane at the start of the step, or less than a radius behind it: an axis in
      // contact with the lid is a radius behind the plane of the post's top there.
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
  }
  indefinite_ = false;
  deepest_ = 0.0;
  deepest_relative_ = 0.0;
  // Each pass solves for the forces that close the gaps found now, on top of the earlier passes' forces (which
  // keep acting at their points, in their own cones): the correction so far is the origin of this pass.
  acting_.clear();
  correction_.assign(static_cast<std::size_t>(n), Vector6d::Zero());
  if (kept.empty()) return {};

  // 2. The contacts found now, their gaps and slides.
  // Generalised displacement of each node over the step: (dx world, body rotation vector).
  std::vector<Vector6d> moved(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved[i].head<3>() = state.position[i] - start.position[i];
    moved[i].tail<3>() = so3::log(start.orientation[i].conjugate() * state.orientation[i]);
  }
  std::vector<Constraint> constraints;
  constraints.reserve(kept.size() + acting_.size());
  for (const ContactCandidate* cand : kept) {
    const auto a = static_cast<std::size_t>(cand->segment);
    Constraint c;
    c.frame = contact_frame(cand->normal, state.position[a + 1] - state.position[a]);
    c.jacobian =
        contact_jacobian(*cand, c.frame, rod.elements[a].outer_radius, state.orientation[a], state.orientation[a + 1]);
    const Vector3d slide = c.jacobian.block_a * moved[a] + c.jacobian.block_b * moved[a + 1];
    const Vector3d back = c.jacobian.block_a * correction_[a] + c.jacobian.block_b * correction_[a + 1];
    c.free_motion = Vector3d(cand->gap - settings_.distance, slide[1], slide[2]) - back;
    c.record.segment = cand->segment;
    c.record.parameter = cand->parameter;
    c.record.point = cand->wall_point;
    c.record.normal = cand->normal;
    c.record.gap = cand->gap;
    constraints.push_back(c);
  }
  const std::size_t found = constraints.size();
  // 3. The Delassus matrix W = H A^-1 H^T.
  const std::size_t k = constraints.size();
  std::vector<Vector6d> rhs(static_cast<std::size_t>(n));
  auto spread = [&](std::size_t c, const Vector3d& lambda) {  // H_c^T lambda into the node wrenches
    const ContactJacobian& j = constraints[c].jacobian;
    const auto a = static_cast<std::size_t>(j.node_a);
    const auto b = static_cast<std::size_t>(j.node_b);
    if (!prescribed[a]) rhs[a] += j.block_a.transpose() * lambda;
    if (!prescribed[b]) rhs[b] += j.block_b.transpose() * lambda;
  };
  Eigen::VectorXd free_motion(static_cast<Eigen::Index>(3 * k));
  for (std::size_t c = 0; c < k; ++c)
    free_motion.segment<3>(static_cast<Eigen::Index>(3 * c)) = constraints[c].free_motion;
  Eigen::MatrixXd delassus(static_cast<Eigen::Index>(3 * k), static_cast<Eigen::Index>(3 * k));
  // The responses are read at the contacts' nodes only, from the first contact's element on: each solve sweeps
  // from its own contact forward and back to there.
  int needed = constraints[0].jacobian.node_a;
  for (const Constraint& c : constraints) needed = std::min(needed, c.jacobian.node_a);
  for (std::size_t c = 0; c < k; ++c) {
    for (int j = 0; j < 3; ++j) {
      for (std::size_t i = static_cast<std::size_t>(needed); i < rhs.size(); ++i) rhs[i].setZero();
      spread(c, Vector3d::Unit(j));
      matrix.solve_from(rhs, needed, constraints[c].jacobian.node_a);  // displacement per unit contact force
      for (std::size_t d = 0; d < k; ++d) {
        const ContactJacobian& jd = constraints[d].jacobian;
        const Vector3d response = jd.block_a * rhs[static_cast<std::size_t>(jd.node_a)] +
                                  jd.block_b * rhs[static_cast<std::size_t>(jd.node_b)];
        delassus.block<3, 1>(static_cast<Eigen::Index>(3 * d), static_cast<Eigen::Index>(3 * c + j)) = response;
      }
    }
  }
  // The Newton matrix is not exactly symmetric away from equilibrium; the contact problem uses its symmetric part.
  delassus = 0.5 * (delassus + delassus.transpose()).eval();

  // A contact that only touches prescribed nodes cannot be moved by its force: it is left out.
  const double largest = delassus.diagonal().cwiseAbs().maxCoeff();
  std::vector<Eigen::Index> active;
  for (std::size_t c = 0; c < k; ++c) {
    const auto i = static_cast<Eigen::Index>(3 * c);
    if (delassus(i, i) > 1e-12 * largest) active.insert(active.end(), {i, i + 1, i + 2});
  }
  Eigen::MatrixXd w = delassus(active, active);
  const Eigen::VectorXd b = free_motion(active);
  std::vector<double> mu(active.size() / 3, settings_.friction);

  // The most nearly dependent pair of normal constraints, for the messages of a step that cannot be solved.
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

  // An unstable free motion (a tip magnet turned against the field while pressed on a wall, a buckling
  // shaft) has an indefinite Newton matrix: the contact problem has no meaningful solution at this step size.
  if (!active.empty()) {
    const Eigen::LDLT<Eigen::MatrixXd> inertia(w);
    const double scale = inertia.vectorD().cwiseAbs().maxCoeff();
    indefinite_ = inertia.vectorD().minCoeff() < -kIndefiniteTolerance * scale;
  }
  // Dependent contacts (two on one element facing nearly the same way, a tip wedged between two walls, a corner)
  // make W singular: their forces are not unique, and along the dependent direction a near-singular W turns
  // round-off into forces without bound. Each contact gets a compliance of a small fraction of its own
  // (a gap error of that fraction of the correction), which bounds the forces and picks the least-norm split.
  for (Eigen::Index i = 0; i < w.rows(); ++i) w(i, i) += kRegularisation * w(i - i % 3, i - i % 3);

  // 4. Coulomb friction on gaps and step displacements.
  FrictionSolverOptions solver;
  solver.tolerance = 1e-9;
  solver.max_iterations = 5000;
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * k));
  // Warm start (first pass): the last accepted step's force on the same contact.
  Eigen::VectorXd start_impulse;
  std::vector<RodContact> earlier;
  for (const Constraint& c : acting_) earlier.push_back(c.record);
  const std::vector<RodContact>& guess = first_pass ? previous_ : earlier;
  if (!guess.empty() && !active.empty()) start_impulse = warm_start(rod, state, constraints, guess)(active);
  if (!active.empty()) {
    const FrictionSolution reduced = solve_coulomb_friction(w, b, mu, start_impulse, solver);
    impulse(active) = reduced.impulse;
  }

  // 5. The step's correction A^-1 H^T lambda; the state moves by its change since the last pass. The forces are
  // put exactly into their cones (the active-set solve meets the cone to its tolerance only): they are the forces
  // whose correction the state then carries, to the solver's tolerance.
  std::vector<Constraint> acting;
  for (auto& r : rhs) r.setZero();
  for (std::size_t c = 0; c < k; ++c) {
    const auto o = static_cast<Eigen::Index>(3 * c);
    const Vector3d lambda = project_onto_friction_cone(impulse.segment<3>(o), settings_.friction);
    if (!(lambda[0] > 0.0)) continue;
    spread(c, lambda);
    Constraint& out = acting.emplace_back(constraints[c]);
    out.record.force = out.frame.transpose() * lambda;
    out.record.normal_force = lambda[0];
    if (c < found) {  // a pressed contact found now: how deep the state this pass corrected was in the wall
      const double radius = rod.elements[static_cast<std::size_t>(out.record.segment)].outer_radius;
      deepest_ = std::min(deepest_, out.record.gap - settings_.distance);
      deepest_relative_ = std::min(deepest_relative_, (out.record.gap - settings_.distance) / radius);
    }
  }
  matrix.solve(rhs);
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (prescribed[u]) continue;
    const Vector6d change = rhs[u] - correction_[u];
    state.position[u] += change.head<3>();
    state.orientation[u] = (state.orientation[u] * so3::exp(change.tail<3>())).normalized();
  }
  correction_ = std::move(rhs);
  acting_ = std::move(acting);
  std::vector<RodContact> contacts;
  contacts.reserve(acting_.size());
  for (const Constraint& c : acting_) contacts.push_back(c.record);
  return contacts;
}

}  // namespace mcrsim
