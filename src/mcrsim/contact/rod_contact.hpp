#pragma once
// Frictional contact of the rod with the environment meshes, as constraints on the free motion (paper Sec. II-B).
// correct() is these steps, each a member function below:
//   1. detect: capsules of the rod's outer radius between nodes against the meshes' AABB tree;
//   2. select: per segment the closest candidate of each distinct wall direction;
//   3. constrain: each contact's frame, Jacobian H, gap and tangential slide at the free motion;
//   4. delassus: the compliance W = H A^-1 H^T from the factorised Newton matrix A of the free motion (one O(n)
//      block-tridiagonal solve per contact direction), regularised;
//   5. solve_friction: Coulomb friction on gaps (normal) and step displacements (tangential), projected
//      Gauss-Seidel ended by an active-set refinement (friction_solver.hpp);
//   6. apply: dq = A^-1 H^T lambda, so the corrected state closes every gap to `distance`.
// A further pass on the corrected state solves for the forces that close what the earlier passes left open, from
// the corrected state's own gaps; each pass's forces are returned as their own contacts, each inside its cone.
#include <Eigen/Core>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/contact_jacobian.hpp"
#include "mcrsim/contact/wall_field.hpp"
#include "mcrsim/rod/backward_euler.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"

namespace mcrsim {

struct RodContactSettings {
  double friction = 0.01;
  double distance = 0.0;          // target gap between rod surface and wall, m
  double alarm_distance = 1e-3;   // candidates are gathered within this gap, m
  double sample_spacing = 1e-3;   // probe spacing along the rod's axis, m
  int max_per_segment = 3;        // distinct wall directions kept per segment
  double max_penetration = 2e-3;  // axis this far behind a wall still counts as penetrating it, m
  // The entry port: on a segment from a prescribed node, contacts behind the port (the part of the segment
  // still on the insertion line outside, passing through the port in the wall) are left out.
  Eigen::Vector3d port = Eigen::Vector3d::Zero();
  Eigen::Vector3d port_axis = Eigen::Vector3d::Zero();  // insertion direction; zero: no port
  // The entry's lumen: the segment through the port passes through the port's cross-section, within this radius
  // of the insertion axis (m; zero: unchecked; negative: the distance from the port to the nearest wall), so that
  // a nearly withdrawn instrument cannot swing its tip out through the entry. When the free motion takes the
  // segment's port point outside it, a contact there brings it back (wall point on the circle, normal towards the
  // axis).
  double sheath_radius = 0.0;
};

// What the probes of the rod's axis look for under `settings` (the alarm distance counted from the contact distance).
ProximityOptions probe_options(const RodContactSettings& settings);

struct RodContact {
  int segment = 0;                                   // element (nodes segment, segment + 1)
  double parameter = 0;                              // along the element
  Eigen::Vector3d point = Eigen::Vector3d::Zero();   // wall point, m
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  // into free space
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   // on the rod, world, N
  double normal_force = 0.0;                         // N, force . normal
  double gap = 0.0;                                  // at detection (before this pass's correction), m
  // At the end of the step: the rod surface's distance to the wall's plane (point, normal) less the contact
  // distance, m (set by RodContactSolver::measure_gaps). Zero for a closed contact.
  double end_gap = 0.0;
};

// Whether two contact records (ContactCandidate or RodContact) are the same contact: the same segment (of
// current length `length`), points at most `reach` apart along it, and the same wall direction (normals within
// half a radian).
template <class A, class B>
bool same_contact(const A& a, const B& b, double length, double reach) {
  return a.segment == b.segment && std::abs(a.parameter - b.parameter) * length <= reach &&
         a.normal.dot(b.normal) > std::cos(0.5);
}

class RodContactSolver {
 public:
  // With a field, the probes query it instead of the mesh's triangles (the mesh still serves the swept check).
  RodContactSolver(CollisionMesh mesh, RodContactSettings settings, std::shared_ptr<const WallField> field = nullptr);
  // The same on a mesh shared with its field (a mesh file's sampled distance resolves its samples on the mesh).
  RodContactSolver(std::shared_ptr<const CollisionMesh> mesh, RodContactSettings settings,
                   std::shared_ptr<const WallField> field);

  // The first correction of a step, or a further one on the state the earlier ones corrected.
  enum class Pass { first, further };
  // Corrects `state` (free motion from `start` over one step) for the contacts found at it. `matrix` is the
  // factorised Newton matrix of that free motion; `loads.prescribed` nodes do not move. Returns the contacts
  // with their forces (A is in force units, so the multipliers are forces, N), each projected exactly into its
  // friction cone; a further pass's forces act on top of the earlier passes' (the caller keeps them all).
  // The first pass probes every segment that can move, and its friction solve starts from the forces of the
  // contacts given to remember() that match the contacts found now (same segment, points at most a diameter
  // or two probes apart, the same wall direction). A further pass probes only the segments that met a wall in
  // the first pass or have moved by half the alarm distance since.
  std::vector<RodContact> correct(const Rod& rod, const RodState& start, RodState& state,
                                  const BlockTridiagonal& matrix, const StepLoads& loads, Pass pass = Pass::first);
  // The contacts of an accepted step: the next step's warm start.
  void remember(const std::vector<RodContact>& contacts) { previous_ = contacts; }
  const std::vector<RodContact>& remembered() const { return previous_; }

  // Whether the last correct() met an indefinite Delassus matrix (an unstable free motion): its correction
  // is then unreliable, and the step is better redone in smaller steps, whose inertia stabilises it.
  bool indefinite() const { return indefinite_; }
  // The deepest penetration among the pressed contacts the last correct() found (their gap at detection less the
  // contact distance; 0 when none), in m and relative to the rod's radius there.
  double deepest() const { return deepest_; }
  double deepest_relative() const { return deepest_relative_; }
  // The last correct()'s contact set where it was most nearly singular: the two contacts whose normal
  // constraints are the most nearly dependent (a tip wedged between two walls, two contacts on one element),
  // for error messages; empty with fewer than two contacts.
  std::string describe_conditioning() const;
  // Sets each contact's end_gap at `state` (the end of the step).
  void measure_gaps(const Rod& rod, const RodState& state, std::vector<RodContact>& contacts) const;

  const CollisionMesh& mesh() const { return *mesh_; }
  const RodContactSettings& settings() const { return settings_; }

 private:
  std::shared_ptr<const CollisionMesh> mesh_;
  RodContactSettings settings_;
  std::shared_ptr<const WallField> field_;
  std::vector<RodSegment> segments_;
  std::vector<ContactCandidate> candidates_;
  std::vector<int> probed_;                       // segment of each entry of segments_
  std::vector<Eigen::Vector3d> first_positions_;  // node positions at the step's first pass
  std::vector<Eigen::Vector3d> probe_positions_;  // node positions of the latest detection
  static constexpr int kSheath = -2;              // ContactCandidate::triangle of the entry lumen's contact
  std::vector<char> near_wall_;                   // per segment: candidates in the step's first pass
  // One contact of the step's problem: how it sees the rod, and its gap and slide at the free motion.
  struct Constraint {
    ContactJacobian jacobian;
    Eigen::Matrix3d frame;        // rows normal, t1, t2
    Eigen::Vector3d free_motion;  // gap less the contact distance, tangential slide; at the free motion, m
    RodContact record;
  };
  // The contacts' compliance: W and the free motion b of the contacts that can move (`active`: their rows in the
  // 3k-vector of all constraints).
  struct Compliance {
    Eigen::MatrixXd w;
    Eigen::VectorXd b;
    std::vector<Eigen::Index> active;
  };
  // The steps of correct(), in order (see the top of this file).
  void detect(const Rod& rod, const RodState& state, bool first_pass);
  void add_sheath_candidate(const Rod& rod);
  double port_fraction(std::size_t a, bool from_b) const;
  std::vector<const ContactCandidate*> select(const Rod& rod, const RodState& start) const;
  std::vector<Constraint> constrain(const Rod& rod, const RodState& start, const RodState& state,
                                    const std::vector<const ContactCandidate*>& kept) const;
  Compliance delassus(const BlockTridiagonal& matrix, const std::vector<Constraint>& constraints);
  Eigen::VectorXd solve_friction(const Rod& rod, const RodState& state, const std::vector<Constraint>& constraints,
                                 const Compliance& compliance, bool first_pass) const;
  std::vector<RodContact> apply(const Rod& rod, RodState& state, const BlockTridiagonal& matrix,
                                const std::vector<Constraint>& constraints, const Eigen::VectorXd& impulse);
  void spread(const Constraint& c, const Eigen::Vector3d& lambda, std::vector<Vector6d>& wrench) const;
  // The friction solve's starting forces, in each constraint's frame: the force of the same contact in `from`,
  // zero where there is none.
  Eigen::VectorXd warm_start(const Rod& rod, const RodState& state, const std::vector<Constraint>& constraints,
                             const std::vector<RodContact>& from) const;

  std::vector<char> prescribed_;  // per node, this correct()'s prescribed nodes

  bool indefinite_ = false;
  double deepest_ = 0.0, deepest_relative_ = 0.0;
  // The two most nearly dependent normal constraints of the last correct() and their correlation
  // |W_ij| / sqrt(W_ii W_jj) (1: dependent).
  RodContact dependent_a_, dependent_b_;
  double dependence_ = 0.0;
  int constraints_ = 0;
  std::vector<RodContact> previous_;
};

}  // namespace mcrsim
