#pragma once
// Implicit descriptions of free space (a vessel lumen, a phantom channel): a function that is negative
// inside the free space, positive in the wall, zero on the lumen wall, with gradient of length at most
// one (a signed distance or a lower bound of one), so that it can be sampled on a narrow band and
// polygonised. Shapes compose: smooth union joins branches with a fillet, intersection and difference
// cut phantoms out of a plate.
#include <Eigen/Core>
#include <Eigen/Geometry>
#include <memory>
#include <vector>

#include "mcrsim/anatomy/centerline.hpp"

namespace mcrsim::anatomy {

class Implicit {
 public:
  virtual ~Implicit() = default;
  // Signed distance to the wall, m: negative inside the free space.
  virtual double value(const Eigen::Vector3d& p) const = 0;
  // A box that holds every point where value() <= 0.
  virtual Eigen::AlignedBox3d bounds() const = 0;
};

using ImplicitPtr = std::shared_ptr<const Implicit>;

// How a tube ends: cut flat by the plane normal to the centerline (a vessel end), or rounded (a branch
// root hidden inside its parent).
enum class TubeEnd { flat, round };

// The lumen swept by a sphere of the centerline's radius along it.
ImplicitPtr tube(const Centerline& centerline, TubeEnd start = TubeEnd::flat, TubeEnd end = TubeEnd::flat);
// The same in the plane z = 0 and extruded along z without end (for planar channels; the centerline's z
// is ignored).
ImplicitPtr planar_tube(const Centerline& centerline, TubeEnd start = TubeEnd::flat, TubeEnd end = TubeEnd::flat);
ImplicitPtr sphere(const Eigen::Vector3d& centre, double radius);
ImplicitPtr box(const Eigen::Vector3d& min_corner, const Eigen::Vector3d& max_corner);
// An infinite cylinder along z through (x, y).
ImplicitPtr z_cylinder(double x, double y, double radius);

// Union with a fillet of about `blend_radius` where parts meet (polynomial smooth minimum); 0: sharp.
ImplicitPtr smooth_union(std::vector<ImplicitPtr> parts, double blend_radius);
ImplicitPtr intersection(std::vector<ImplicitPtr> parts);
// Points of `a` that are not in `b`.
ImplicitPtr difference(ImplicitPtr a, ImplicitPtr b);

// The polynomial smooth minimum: equals min(a, b) when |a - b| >= k, below it by at most k / 4.
double smooth_min(double a, double b, double k);

}  // namespace mcrsim::anatomy
