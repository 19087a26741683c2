#include "mcrsim/contact/field_proximity.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace mcrsim {

void field_proximity(const WallField& field, std::span<const RodSegment> segments, const ProximityOptions& options,
                     std::vector<ContactCandidate>& out) {
  out.clear();
  const double spacing =
      options.max_sample_spacing > 0.0 ? options.max_sample_spacing : std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < segments.size(); ++i) {
    const RodSegment& s = segments[i];
    const double front = s.radius + options.alarm_distance;
    const double behind = options.max_penetration < 0.0 ? s.radius : options.max_penetration;
    const double length = (s.end - s.start).norm();
    const int pieces = std::max(1, static_cast<int>(std::ceil(length / spacing * (1.0 - 1e-12))));
    const bool joined = i + 1 < segments.size() && segments[i + 1].start == s.end;
    const int last = joined ? pieces - 1 : pieces;
    for (int k = 0; k <= last; ++k) {
      const double t = static_cast<double>(k) / static_cast<double>(pieces);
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
