#include "mcrsim/sim/diagnosis.hpp"

#include <algorithm>
#include <sstream>

#include "mcrsim/sim/simulation.hpp"

namespace mcrsim {

std::string stop_diagnosis(const Simulation& sim) {
  std::ostringstream s;
  const long outside = sim.emns().workspace_warnings();
  if (outside > 0) {
    const long steps = std::max(sim.totals().steps, 1L);
    s << "; the field was sampled outside the eMNS's calibrated workspace " << outside << " times in " << steps
      << " steps (" << static_cast<double>(outside) / static_cast<double>(steps) << " per step)";
  }
  if (const CollisionMesh* walls = sim.walls()) {
    // Nodes on the insertion line outside the body are not in the free space by design: only those inside count.
    const Rod& rod = sim.rod();
    const double outside_length = rod.total_length() - sim.inserted_length();
    int behind = 0, deepest = -1;
    double depth = 0.0;
    for (int i = 0; i < rod.nodes(); ++i) {
      const auto n = static_cast<std::size_t>(i);
      if (rod.arc_length[n] <= outside_length + 1e-12 || !sim.state().position[n].allFinite()) continue;
      const double radius = rod.elements[std::min(n, rod.elements.size() - 1)].outer_radius;
      const ClosestPoint c = walls->closest_point(sim.state().position[n]);
      if (!c.found || c.signed_distance >= -0.05 * radius) continue;
      ++behind;
      if (c.signed_distance < depth) {
        depth = c.signed_distance;
        deepest = i;
      }
    }
    if (behind > 0) {
      const Eigen::Vector3d& p = sim.state().position[static_cast<std::size_t>(deepest)];
      s << "; " << behind << " node" << (behind == 1 ? " lies" : "s lie")
        << " out of the mesh (behind its walls), the deepest, node " << deepest << " at [" << p.x() << ", " << p.y()
        << ", " << p.z() << "] m, by " << -depth << " m";
    }
  }
  return s.str();
}

}  // namespace mcrsim
