#include "mcrsim/soak/random_vessel.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/anatomy/polygonise.hpp"

namespace mcrsim::soak {
namespace {

constexpr double mm = 1e-3;
constexpr double kSpacing = 0.5e-3;  // centerline samples, as the shipped anatomies

// A unit vector perpendicular to `d`, in a random direction.
Eigen::Vector3d random_perpendicular(Random& random, const Eigen::Vector3d& d) {
  for (;;) {
    const Eigen::Vector3d v = random.direction();
    const Eigen::Vector3d p = v - v.dot(d) * d;
    if (p.norm() > 0.1) return p.normalized();
  }
}

// A random walk of control points from the origin heading +z: two straight steps (the entry), then each step
// turned by up to `max_turn` about a random perpendicular axis; radii linear from r0 to r1.
std::vector<anatomy::ControlPoint> tortuous_path(Random& random, int count, double step_lo, double step_hi,
                                                 double max_turn, double r0, double r1) {
  std::vector<anatomy::ControlPoint> control;
  Eigen::Vector3d p = Eigen::Vector3d::Zero();
  Eigen::Vector3d d = Eigen::Vector3d::UnitZ();
  for (int i = 0; i < count; ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(count - 1);
    control.push_back({p, (1.0 - f) * r0 + f * r1});
    if (i >= 2) {
      const Eigen::Vector3d axis = random_perpendicular(random, d);
      d = (Eigen::AngleAxisd(random.uniform(0.0, max_turn), axis) * d).normalized();
    }
    p += random.uniform(step_lo, step_hi) * d;
  }
  return control;
}

Pose entry_on(const anatomy::Centerline& c, double s) {
  Pose pose;
  pose.position = c.position(s);
  pose.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), c.tangent(s).normalized());
  return pose;
}

const char* size_name(int k) { return k == 0 ? "short" : (k == 1 ? "medium" : "long"); }

RandomVessel ica_like(Random& random) {
  RandomVessel v;
  const double r0 = random.uniform(2.0, 2.5) * mm, r1 = random.uniform(1.75, 2.0) * mm;
  const int count = 8 + random.below(5);
  const std::vector<anatomy::ControlPoint> control =
      tortuous_path(random, count, 7 * mm, 10 * mm, 50.0 * std::numbers::pi / 180.0, r0, r1);
  const anatomy::Centerline ica("ICA", control, kSpacing);
  std::vector<anatomy::ImplicitPtr> parts{anatomy::tube(ica)};
  std::ostringstream d;
  d << "ICA-like, diameter " << 2e3 * r0 << " -> " << 2e3 * r1 << " mm, " << 1e3 * ica.length() << " mm long";
  if (random.chance(0.5)) {
    const double sac = random.uniform(3.0, 12.5) * mm;
    const double s = random.uniform(0.5, 0.9) * ica.length();
    const Eigen::Vector3d side = random_perpendicular(random, ica.tangent(s));
    const Eigen::Vector3d centre = ica.position(s) + side * (sac + 0.5 * ica.radius(s));
    parts.push_back(anatomy::sphere(centre, sac));
    v.anatomy.targets.push_back(anatomy::Target::ball("aneurysm", centre, sac, ica));
    d << ", aneurysm " << 2e3 * sac << " mm";
  }
  v.anatomy.name = "random_ica";
  v.anatomy.mesh = anatomy::polygonise(*anatomy::smooth_union(parts, 1 * mm), {0.5 * mm});
  v.anatomy.centerlines = {ica};
  v.anatomy.entry = entry_on(ica, 5 * mm);
  v.preset = std::string("ica_") + size_name(random.below(3));
  // The straight instrument starts inside the straight entry: it ends at the third control point, and the
  // spline may start to turn a little before it (a 50 deg turn after a 7 mm entry would put a 20 mm insertion's
  // tip through the wall).
  const double straight = control[2].position.z() - 5 * mm - 3 * mm;
  v.insertion = std::min(random.uniform(0.005, 0.02), straight);
  v.alarm_distance = 0.5e-3;
  v.description = d.str();
  return v;
}

RandomVessel aorta_like(Random& random) {
  RandomVessel v;
  const double r0 = random.uniform(10.0, 12.5) * mm, r1 = random.uniform(12.5, 15.0) * mm;
  const int count = 6 + random.below(4);
  const anatomy::Centerline aorta(
      "aorta", tortuous_path(random, count, 25 * mm, 35 * mm, 35.0 * std::numbers::pi / 180.0, r0, r1), kSpacing);
  // One branch leaving the aorta's wall at a random point of its upper half.
  const double rb = random.uniform(3.5, 6.5) * mm;
  const double s = random.uniform(0.5, 0.85) * aorta.length();
  const Eigen::Vector3d root = aorta.position(s);
  const Eigen::Vector3d out = (random_perpendicular(random, aorta.tangent(s)) + 0.5 * aorta.tangent(s)).normalized();
  std::vector<anatomy::ControlPoint> branch_points{{root, rb}};
  Eigen::Vector3d p = root, dir = out;
  for (int i = 0; i < 3; ++i) {
    p += 20 * mm * dir;
    branch_points.push_back({p, rb});
    dir = (Eigen::AngleAxisd(random.uniform(0.0, 0.4), random_perpendicular(random, dir)) * dir).normalized();
  }
  const anatomy::Centerline branch("branch", branch_points, kSpacing);
  const anatomy::ImplicitPtr lumen =
      anatomy::smooth_union({anatomy::tube(aorta), anatomy::tube(branch, anatomy::TubeEnd::round)}, 3 * mm);
  v.anatomy.name = "random_aorta";
  v.anatomy.mesh = anatomy::polygonise(*lumen, {1.25 * mm});
  v.anatomy.centerlines = {aorta, branch};
  v.anatomy.entry = entry_on(aorta, 20 * mm);
  v.preset = std::string("aa_") + size_name(random.below(3));
  v.insertion = random.uniform(0.01, 0.03);
  v.alarm_distance = 1e-3;
  std::ostringstream d;
  d << "aorta-like, diameter " << 2e3 * r0 << " -> " << 2e3 * r1 << " mm, " << 1e3 * aorta.length()
    << " mm long, branch " << 2e3 * rb << " mm";
  v.description = d.str();
  return v;
}

}  // namespace

RandomVessel random_vessel(Random& random) { return random.chance(0.5) ? ica_like(random) : aorta_like(random); }

}  // namespace mcrsim::soak
