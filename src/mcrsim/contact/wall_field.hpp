#pragma once
// The walls as a signed distance sampled on a narrow band around them: negative in the free space the instrument
// moves in, zero on the wall, with the gradient of a distance (length about one, pointing into the wall). A probe
// of the rod's axis then costs one interpolation instead of the closest points of every triangle within reach.
#include <Eigen/Core>

namespace mcrsim {

class WallField {
 public:
  virtual ~WallField() = default;
  // The value and its gradient at p; false where p is outside the band (farther than band() from every wall).
  virtual bool sample(const Eigen::Vector3d& p, double& value, Eigen::Vector3d& gradient) const = 0;
  // Half width of the band, m: every point within this distance of a wall is sampled.
  virtual double band() const = 0;
};

}  // namespace mcrsim
