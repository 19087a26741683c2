#pragma once
// The invariants a soak episode checks after every step: a finite state, no node through a wall, and contact
// records that obey Coulomb's law and never pull. Each check returns what it found wrong, empty when all is well.
#include <optional>
#include <string>
#include <vector>

#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/rod_contact.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/rod/rod_state.hpp"

namespace mcrsim::soak {

struct CheckTolerances {
  // A node's axis may lie this far behind a wall (fraction of the local outer radius) before it counts as
  // escaped: the wall's polygonisation and the contact's round-off are well below it.
  double escape = 0.05;
  // |f_t| <= mu f_n (1 + coulomb) + rounding, with rounding = 1e-12 |f| (the split of f into f_n and f_t).
  double coulomb = 1e-9;
  double rounding = 1e-12;
};

// The first node inside the body: nodes whose arc length lies beyond the part still outside
// (total length - inserted length) have passed the entry; the rest lie on the insertion line outside.
int first_inside_node(const Rod& rod, double inserted_length);

// The node (from `first_node` on) deepest behind the mesh's walls, when its signed distance is below
// -tolerance times its outer radius; the message names the node, its arc length, position and depth.
std::optional<std::string> wall_escape(const CollisionMesh& mesh, const Rod& rod, const RodState& state, int first_node,
                                       const CheckTolerances& tolerances = {});

// Coulomb's law on one record with friction coefficient `friction`: the tangential part of the force is at most
// mu times its normal part f . n.
std::optional<std::string> coulomb_violation(const RodContact& contact, double friction,
                                             const CheckTolerances& tolerances = {});
// Complementarity: a record never pulls (f . n >= 0) and its stored normal force is f . n.
std::optional<std::string> complementarity_violation(const RodContact& contact, const CheckTolerances& tolerances = {});

// A NaN or infinity in the state (positions, orientations, velocities) or in a contact record.
std::optional<std::string> non_finite(const RodState& state, const std::vector<RodContact>& contacts);

}  // namespace mcrsim::soak
