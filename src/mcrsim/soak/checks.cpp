#include "mcrsim/soak/checks.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

namespace mcrsim::soak {
namespace {

double node_radius(const Rod& rod, int node) {
  const auto n = static_cast<std::size_t>(node);
  double r = std::numeric_limits<double>::infinity();
  if (n > 0) r = std::min(r, rod.elements[n - 1].outer_radius);
  if (n < rod.elements.size()) r = std::min(r, rod.elements[n].outer_radius);
  return r;
}

std::string vector_text(const Eigen::Vector3d& v) {
  std::ostringstream s;
  s << "[" << v.x() << ", " << v.y() << ", " << v.z() << "]";
  return s.str();
}

}  // namespace

int first_inside_node(const Rod& rod, double inserted_length) {
  const double outside = rod.total_length() - inserted_length;
  for (int i = 0; i < rod.nodes(); ++i) {
    if (rod.arc_length[static_cast<std::size_t>(i)] > outside + 1e-12) return i;
  }
  return rod.nodes();
}

std::optional<std::string> wall_escape(const CollisionMesh& mesh, const Rod& rod, const RodState& state, int first_node,
                                       const CheckTolerances& tolerances) {
  int worst = -1;
  double worst_depth = 0.0;  // signed distance over radius, most negative
  double worst_distance = 0.0;
  for (int i = std::max(first_node, 0); i < state.nodes(); ++i) {
    const ClosestPoint c = mesh.closest_point(state.position[static_cast<std::size_t>(i)]);
    if (!c.found) continue;
    const double relative = c.signed_distance / node_radius(rod, i);
    if (relative < -tolerances.escape && relative < worst_depth) {
      worst = i;
      worst_depth = relative;
      worst_distance = c.signed_distance;
    }
  }
  if (worst < 0) return std::nullopt;
  const auto n = static_cast<std::size_t>(worst);
  std::ostringstream s;
  s << "node " << worst << " (s = " << rod.arc_length[n] << " m) at " << vector_text(state.position[n]) << " m is "
    << -worst_distance << " m behind the wall (" << -worst_depth << " radii)";
  return s.str();
}

std::optional<std::string> coulomb_violation(const RodContact& contact, double friction,
                                             const CheckTolerances& tolerances) {
  const Eigen::Vector3d n = contact.normal.normalized();
  const double normal = contact.force.dot(n);
  const double tangential = (contact.force - normal * n).norm();
  const double bound =
      friction * std::max(normal, 0.0) * (1.0 + tolerances.coulomb) + tolerances.rounding * contact.force.norm();
  if (tangential <= bound) return std::nullopt;
  std::ostringstream s;
  s << "contact on element " << contact.segment << " at " << vector_text(contact.point) << " m: |f_t| = " << tangential
    << " N > mu f_n = " << friction * normal << " N (ratio " << (normal > 0.0 ? tangential / normal : INFINITY);
  if (friction * normal > 0.0) s << ", " << tangential / (friction * normal) - 1.0 << " beyond the cone";
  s << ")";
  return s.str();
}

std::optional<std::string> complementarity_violation(const RodContact& contact, const CheckTolerances& tolerances) {
  const Eigen::Vector3d n = contact.normal.normalized();
  const double normal = contact.force.dot(n);
  const double slack = tolerances.rounding * contact.force.norm();
  std::ostringstream s;
  if (normal < -slack) {
    s << "contact on element " << contact.segment << " at " << vector_text(contact.point)
      << " m pulls: f . n = " << normal << " N";
    return s.str();
  }
  if (std::abs(contact.normal_force - normal) > slack + 1e-15) {
    s << "contact on element " << contact.segment << " at " << vector_text(contact.point)
      << " m records a normal force of " << contact.normal_force << " N, but f . n = " << normal << " N";
    return s.str();
  }
  return std::nullopt;
}

std::optional<std::string> non_finite(const RodState& state, const std::vector<RodContact>& contacts) {
  for (int i = 0; i < state.nodes(); ++i) {
    const auto n = static_cast<std::size_t>(i);
    if (!state.position[n].allFinite() || !state.orientation[n].coeffs().allFinite() ||
        !state.velocity[n].allFinite() || !state.angular_velocity[n].allFinite()) {
      return "node " + std::to_string(i) + " has a non-finite state";
    }
  }
  for (const RodContact& c : contacts) {
    if (!c.force.allFinite() || !c.normal.allFinite() || !c.point.allFinite() || !std::isfinite(c.normal_force)) {
      return "a contact record on element " + std::to_string(c.segment) + " is not finite";
    }
  }
  return std::nullopt;
}

}  // namespace mcrsim::soak
