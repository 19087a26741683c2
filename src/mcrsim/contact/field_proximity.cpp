#include "mcrsim/contact/field_proximity.hpp"

#include <cmath>

namespace mcrsim {

void field_proximity(const WallField& field, std::span<const RodSegment> segments, const ProximityOptions& options,
                     std::vector<ContactCandidate>& out) {
  out.clear();
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const RodSegment& s = segments[i];
    const auto [front, behind] = probe_reach(s.radius, options);
    const SegmentProbes probes = segment_probes(segments, i, options);
    for (int k = 0; k <= probes.last; ++k) {
      const double t = probes.at(k);
      const Eigen::Vector3d p = s.start + t * (s.end - s.start);
      double value = 0.0;
      Eigen::Vector3d gradient;
      if (!field.sample(p, value, gradient)) continue;  // farther than the band from every wall
      const double slope = gradient.norm();
      if (!(slope > 1e-6)) continue;  // no direction to a wall (a ridge of the distance)
      // To first order the distance to the zero level set; exact for a signed distance, and the better
      // estimate where the field is only a bound of one (a fillet's smooth minimum).
      const double distance = -value / slope;  // > 0 in the free space
      if (distance >= 0.0 ? distance > front : -distance > behind) continue;
      ContactCandidate c;
      c.segment = static_cast<int>(i);
      c.parameter = t;
      c.axis_point = p;
      c.normal = -gradient / slope;
      c.wall_point = p - distance * c.normal;
      c.gap = distance - s.radius;
      c.triangle = kFieldWall;
      c.feature = MeshFeature::face;
      out.push_back(c);
    }
  }
}

}  // namespace mcrsim
