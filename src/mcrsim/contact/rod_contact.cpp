#include "mcrsim/contact/rod_contact.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "mcrsim/contact/contact_jacobian.hpp"
#include "mcrsim/contact/friction_solver.hpp"
#include "mcrsim/core/so3.hpp"

namespace mcrsim {

using Eigen::Matrix3d;
using Eigen::Vector3d;

namespace {
constexpr double kIndefiniteTolerance = 1e-3;  // negative pivot of the Delassus matrix, relative to the largest
constexpr double kCrossingTolerance = 0.75;    // of the radius: how far behind a face's plane a step may start
}  // namespace

RodContactSolver::RodContactSolver(CollisionMesh mesh, RodContactSettings settings)
    : mesh_(std::move(mesh)), settings_(settings) {}

Eigen::VectorXd RodContactSolver::warm_start(const Rod& rod, const RodState& state,
                                             const std::vector<const ContactCandidate*>& kept) const {
  Eigen::VectorXd impulse = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * kept.size()));
  for (std::size_t c = 0; c < kept.size(); ++c) {
    const ContactCandidate& cand = *kept[c];
    const auto a = static_cast<std::size_t>(cand.segment);
    const Vector3d axis = state.position[a + 1] - state.position[a];
    const double reach = std::max(2.0 * settings_.sample_spacing, 2.0 * rod.elements[a].outer_radius);
    const RodContact* best = nullptr;  // the nearest remembered contact that is this one
    for (const RodContact& p : previous_) {
      if (same_contact(p, cand, axis.norm(), reach) &&
          (best == nullptr || std::abs(p.parameter - cand.parameter) < std::abs(best->parameter - cand.parameter))) {
        best = &p;
      }
    }
    if (best != nullptr) impulse.segment<3>(static_cast<Eigen::Index>(3 * c)) = contact_frame(cand.normal, axis) * best->force;
  }
  return impulse;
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
  std::vector<RodContact> contacts;
  indefinite_ = false;
  if (kept.empty()) return contacts;

  // 2. Contact frames, Jacobians (the rod surface point facing the wall) and the Delassus matrix.
  const std::size_t k = kept.size();
  std::vector<ContactJacobian> jacobians(k);
  Eigen::VectorXd free_motion(static_cast<Eigen::Index>(3 * k));
  std::vector<double> friction(k, settings_.friction);
  // Generalised displacement of each node over the step: (dx world, body rotation vector).
  std::vector<Vector6d> moved(static_cast<std::size_t>(n));
  for (std::size_t i = 0; i < moved.size(); ++i) {
    moved[i].head<3>() = state.position[i] - start.position[i];
    moved[i].tail<3>() = so3::log(start.orientation[i].conjugate() * state.orientation[i]);
  }
  for (std::size_t c = 0; c < k; ++c) {
    const ContactCandidate& cand = *kept[c];
    const auto a = static_cast<std::size_t>(cand.segment);
    const Matrix3d frame = contact_frame(cand.normal, state.position[a + 1] - state.position[a]);
    jacobians[c] = contact_jacobian(cand, frame, rod.elements[a].outer_radius, state.orientation[a],
                                    state.orientation[a + 1]);
    const Vector3d slide = jacobians[c].block_a * moved[a] + jacobians[c].block_b * moved[a + 1];
    const auto row = static_cast<Eigen::Index>(3 * c);
    free_motion[row] = cand.gap - settings_.distance;
    free_motion[row + 1] = slide[1];
    free_motion[row + 2] = slide[2];
  }
  std::vector<Vector6d> rhs(static_cast<std::size_t>(n));
  auto spread = [&](std::size_t c, const Vector3d& lambda) {  // H_c^T lambda into the node wrenches
    const auto a = static_cast<std::size_t>(jacobians[c].node_a);
    const auto b = static_cast<std::size_t>(jacobians[c].node_b);
    if (!prescribed[a]) rhs[a] += jacobians[c].block_a.transpose() * lambda;
    if (!prescribed[b]) rhs[b] += jacobians[c].block_b.transpose() * lambda;
  };
  Eigen::MatrixXd delassus(static_cast<Eigen::Index>(3 * k), static_cast<Eigen::Index>(3 * k));
  // The responses are read at the contacts' nodes only, from the first contact's element on: each solve sweeps
  // from its own contact forward and back to there.
  int needed = jacobians[0].node_a;
  for (const ContactJacobian& j : jacobians) needed = std::min(needed, j.node_a);
  for (std::size_t c = 0; c < k; ++c) {
    for (int j = 0; j < 3; ++j) {
      for (std::size_t i = static_cast<std::size_t>(needed); i < rhs.size(); ++i) rhs[i].setZero();
      spread(c, Vector3d::Unit(j));
      matrix.solve_from(rhs, needed, jacobians[c].node_a);  // displacement per unit contact force
      for (std::size_t d = 0; d < k; ++d) {
        const Vector3d response = jacobians[d].block_a * rhs[static_cast<std::size_t>(jacobians[d].node_a)] +
                                  jacobians[d].block_b * rhs[static_cast<std::size_t>(jacobians[d].node_b)];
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
  const Eigen::MatrixXd w = delassus(active, active);
  const Eigen::VectorXd b = free_motion(active);
  std::vector<double> mu;
  for (std::size_t a = 0; a < active.size(); a += 3) mu.push_back(friction[static_cast<std::size_t>(active[a] / 3)]);

  // An unstable free motion (a tip magnet turned against the field while pressed on a wall, a buckling
  // shaft) has an indefinite Newton matrix: the contact problem has no meaningful solution at this step size.
  if (!active.empty()) {
    const Eigen::LDLT<Eigen::MatrixXd> inertia(w);
    const double scale = inertia.vectorD().cwiseAbs().maxCoeff();
    indefinite_ = inertia.vectorD().minCoeff() < -kIndefiniteTolerance * scale;
  }

  // 3. Coulomb friction on gaps and step displacements.
  FrictionSolverOptions solver;
  solver.tolerance = 1e-9;
  solver.max_iterations = 5000;
  FrictionSolution solution;
  solution.impulse = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(3 * k));
  // Warm start: the last accepted step's force on the same contact.
  Eigen::VectorXd start_impulse;
  if (first_pass && !previous_.empty()) start_impulse = warm_start(rod, state, kept)(active);
  if (!active.empty()) {
    const FrictionSolution reduced = solve_coulomb_friction(w, b, mu, start_impulse, solver);
    solution.impulse(active) = reduced.impulse;
  }

  // 4. Correction dq = A^-1 H^T lambda.
  for (auto& r : rhs) r.setZero();
  for (std::size_t c = 0; c < k; ++c) {
    const Vector3d lambda = solution.impulse.segment<3>(static_cast<Eigen::Index>(3 * c));
    spread(c, lambda);
    const auto a = static_cast<std::size_t>(kept[c]->segment);
    const Vector3d force = contact_frame(kept[c]->normal, state.position[a + 1] - state.position[a]).transpose() * lambda;
    RodContact out;
    out.segment = kept[c]->segment;
    out.parameter = kept[c]->parameter;
    out.point = kept[c]->wall_point;
    out.normal = kept[c]->normal;
    out.force = force;
    out.normal_force = solution.impulse[static_cast<Eigen::Index>(3 * c)];
    out.gap = kept[c]->gap;
    if (out.normal_force > 0.0) contacts.push_back(out);
  }
  matrix.solve(rhs);
  for (int i = 0; i < n; ++i) {
    const auto u = static_cast<std::size_t>(i);
    if (prescribed[u]) continue;
    state.position[u] += rhs[u].head<3>();
    state.orientation[u] = (state.orientation[u] * so3::exp(rhs[u].tail<3>())).normalized();
  }
  return contacts;
}

}  // namespace mcrsim
