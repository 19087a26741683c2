#include "mcrsim/anatomy/anatomy.hpp"

#include "mcrsim/anatomy/dimensions.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <stdexcept>

#include "mcrsim/anatomy/implicit.hpp"
#include "mcrsim/anatomy/planar_mesh.hpp"
#include "mcrsim/anatomy/polygonise.hpp"

namespace mcrsim::anatomy {
namespace {

constexpr double mm = 1e-3;
// Centerline samples every 0.5 mm: far below any radius, so the polyline tube is smooth.
constexpr double kSpacing = 0.5 * mm;

ControlPoint cp(double x_mm, double y_mm, double z_mm, double radius_mm) {
  return {Eigen::Vector3d(x_mm, y_mm, z_mm) * mm, radius_mm * mm};
}

// A control point of a vessel of the given dimensions: position and radius scaled (exactly cp() at scale 1).
ControlPoint cp(const Dimensions& d, double x_mm, double y_mm, double z_mm, double radius_mm) {
  return {Eigen::Vector3d(x_mm, y_mm, z_mm) * mm * d.length_scale, radius_mm * mm * d.radius_scale};
}

Pose pose_along(const Eigen::Vector3d& position, const Eigen::Vector3d& direction) {
  Pose pose;
  pose.position = position;
  pose.orientation = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), direction.normalized());
  return pose;
}

Pose entry_on(const Centerline& c, double s) { return pose_along(c.position(s), c.tangent(s)); }

// The arc length where `branch` leaves the lumen of `parent`.
double ostium(const Centerline& branch, const Implicit& parent) {
  for (std::size_t i = 0; i < branch.size(); ++i) {
    if (parent.value(branch.points()[i]) > 0.0) return branch.arc_length()[i];
  }
  throw std::invalid_argument("branch '" + branch.name() + "' never leaves its parent");
}

double voxel(const GeneratorOptions& options, const std::string& name) {
  return options.voxel_size > 0.0 ? options.voxel_size : default_voxel_size(name);
}

// Largest spacing of floor and lid vertices, so that contact queries never meet a plate-sized triangle.
constexpr double kFloorSpacing = 10 * mm;

// The plate around an in-plane domain: floor at z = -2 mm, lid at +2 mm.
TriangleMesh plate(const std::vector<Loop2d>& loops) {
  return extrude_domain(loops, -kPlanarHeight / 2, kPlanarHeight / 2, kFloorSpacing);
}

// Polygons follow curved walls to a twentieth of the planar resolution.
double planar_tolerance(double spacing) { return spacing / 20.0; }

// In-plane clearance of each sample of a path: the distance to the nearest side wall of `plane`
// (evaluated at z = 0, where the top and bottom faces are 2 mm away and play no part).
Centerline with_clearance(const Centerline& path, const Implicit& plane) {
  std::vector<double> clearance;
  for (const auto& p : path.points()) clearance.push_back(-plane.value(Eigen::Vector3d(p.x(), p.y(), 0.0)));
  return Centerline(path.name(), path.points(), clearance);
}

// The in-plane extent of the plate as a z-extruded shape (the plate without top and bottom).
ImplicitPtr planar_square() {
  const Eigen::Vector3d half(kPlanarSide / 2, kPlanarSide / 2, 1.0);
  return box(-half, half);
}

}  // namespace

// The vessel generators with their dimensions (the public ones take the nominal dimensions).
Anatomy aortic_arch(const GeneratorOptions& options, const Dimensions& d);
Anatomy ica_aneurysm(const GeneratorOptions& options, const Dimensions& d);

// ---- Target -------------------------------------------------------------------------------------

Target Target::branch(std::string name, Centerline branch, double s_ostium) {
  Target t(std::move(name), Kind::branch);
  t.s_ostium_ = s_ostium;
  // A point a little past the ostium, where the tip has clearly entered the branch.
  const double s_ref = std::min(branch.length(), s_ostium + 2.0 * branch.radius(s_ostium));
  t.reference_ = branch.position(s_ref);
  t.centerline_ = std::move(branch);
  t.has_centerline_ = true;
  return t;
}

Target Target::ball(std::string name, const Eigen::Vector3d& centre, double radius, std::optional<Centerline> parent) {
  Target t(std::move(name), Kind::ball);
  t.centre_ = centre;
  t.radius_ = radius;
  t.reference_ = centre;
  if (parent) {
    t.centerline_ = std::move(*parent);
    t.has_centerline_ = true;
  }
  return t;
}

bool Target::contains(const Eigen::Vector3d& p) const {
  if (kind_ == Kind::branch) {
    const CenterlineProjection q = centerline_.project(p);
    return q.s > s_ostium_ && q.distance <= q.radius;
  }
  if ((p - centre_).norm() > radius_) return false;
  if (!has_centerline_) return true;
  const CenterlineProjection q = centerline_.project(p);
  return q.distance > q.radius;
}

const Centerline& Anatomy::centerline(const std::string& wanted) const {
  for (const auto& c : centerlines) {
    if (c.name() == wanted) return c;
  }
  throw std::out_of_range("anatomy '" + name + "' has no centerline '" + wanted + "'");
}

const Target& Anatomy::target(const std::string& wanted) const {
  for (const auto& t : targets) {
    if (t.name() == wanted) return t;
  }
  throw std::out_of_range("anatomy '" + name + "' has no target '" + wanted + "'");
}

// ---- Registry -----------------------------------------------------------------------------------

const std::vector<std::string>& anatomy_names() {
  static const std::vector<std::string> names{"planar_calibration", "planar_vasculature", "planar_freeform",
                                              "aortic_arch", "ica_aneurysm"};
  return names;
}

double default_voxel_size(const std::string& name) {
  // Planar phantoms: the contour spacing of curved walls (the walls are exact polygons, the floor flat).
  if (name == "planar_calibration" || name == "planar_vasculature" || name == "planar_freeform") return 0.25 * mm;
  // Vessels: about five voxels per radius of the smallest branch's radius or better keeps the wall within
  // a few hundredths of a millimetre of the tube, at tens of thousands of triangles.
  if (name == "aortic_arch") return 1.25 * mm;
  if (name == "ica_aneurysm") return 0.5 * mm;
  throw std::invalid_argument("unknown anatomy '" + name + "'");
}

double default_field_band(const std::string& name) {
  // The probes' reach: the rod's radius plus the alarm distance ahead (1 mm by default), two radii behind.
  if (name == "aortic_arch") return 3 * mm;     // catheters of up to 2 mm radius, or an alarm of up to 2.3 mm
  if (name == "ica_aneurysm") return 1.5 * mm;  // guidewires of up to 0.5 mm radius at the default alarm
  if (name == "planar_calibration" || name == "planar_vasculature" || name == "planar_freeform") return 0.0;
  throw std::invalid_argument("unknown anatomy '" + name + "'");
}

Anatomy generate(const std::string& name, const GeneratorOptions& options) {
  return generate(name, options, Dimensions{});
}

Anatomy generate(const std::string& name, const GeneratorOptions& options, const Dimensions& dimensions) {
  const DimensionRanges r = dimension_ranges(name);
  const double tiny = 1e-12;
  if (!(dimensions.radius_scale >= r.radius_min - tiny && dimensions.radius_scale <= r.radius_max + tiny &&
        dimensions.length_scale >= r.length_min - tiny && dimensions.length_scale <= r.length_max + tiny)) {
    throw std::invalid_argument("anatomy '" + name + "': dimensions outside the range of dimension_ranges");
  }
  if (name == "planar_calibration") return planar_calibration(options);
  if (name == "planar_vasculature") return planar_vasculature(options);
  if (name == "planar_freeform") return planar_freeform(options);
  if (name == "aortic_arch") return aortic_arch(options, dimensions);
  if (name == "ica_aneurysm") return ica_aneurysm(options, dimensions);
  throw std::invalid_argument("unknown anatomy '" + name + "'");
}

DimensionRanges dimension_ranges(const std::string& name) {
  if (name == "planar_calibration" || name == "planar_vasculature" || name == "planar_freeform") return {};
  // Radii: the intersection of every vessel's cited adult range over its model value (docs/anatomy.md):
  // ascending aorta 25-30 mm over 28, descending 20-25 over 24, BCA 11-13 over 12, LCC 7-8 over 7.5, LSA 9-10
  // over 9.5: 0.947 .. 1.042.
  if (name == "aortic_arch") return {0.95, 1.04, 0.9, 1.1};
  // Cervical ICA 4-5 mm over 4.6, intracranial 3.5-4 over 3.6: 0.972 .. 1.087.
  if (name == "ica_aneurysm") return {0.975, 1.085, 0.9, 1.1};
  throw std::invalid_argument("unknown anatomy '" + name + "'");
}

bool is_variable(const std::string& name) {
  const DimensionRanges r = dimension_ranges(name);
  return r.radius_min < r.radius_max || r.length_min < r.length_max;
}

Dimensions dimension_variant(const std::string& name, std::uint64_t k) {
  const DimensionRanges r = dimension_ranges(name);
  if (k == 0) return {};
  // SplitMix64 of k: two uniform numbers in [0, 1) from 53 bits each, the same on every platform.
  std::uint64_t state = k;
  auto next = [&state] {
    std::uint64_t z = (state += 0x9E3779B97F4A7C15ULL);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ULL;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBULL;
    return static_cast<double>((z ^ (z >> 31)) >> 11) * 0x1.0p-53;
  };
  const double u = next(), v = next();
  return {r.radius_min + u * (r.radius_max - r.radius_min), r.length_min + v * (r.length_max - r.length_min)};
}

// ---- Planar phantoms (Section III-C) ------------------------------------------------------------
// Plate frame: x, y in the plane, centred on p0; the channel is 4 mm high, z in [-2, 2] mm. The entry
// is 10 mm inside the wall at x = -100 mm, heading +x.

Anatomy planar_calibration(const GeneratorOptions& /*options: the plate is exact at any resolution*/) {
  Anatomy a;
  a.name = "planar_calibration";
  const ImplicitPtr plane = planar_square();
  a.mesh = plate({square_loop(kPlanarSide, kFloorSpacing)});
  const Centerline path("path", {cp(-90, 0, 0, 1), cp(90, 0, 0, 1)}, kSpacing);
  a.centerlines.push_back(with_clearance(path, *plane));
  a.entry = entry_on(a.centerlines[0], 0.0);
  // The calibration sequence bends the tip about the workspace centre p0.
  a.targets.push_back(Target::ball("p0", Eigen::Vector3d::Zero(), 10 * mm));
  return a;
}

Anatomy planar_vasculature(const GeneratorOptions& options) {
  Anatomy a;
  a.name = "planar_vasculature";
  // A trunk that bifurcates twice, channel widths 12, 10 and 8 mm: a vessel tree drawn in the plate.
  const Centerline trunk("trunk", {cp(-90, 0, 0, 6), cp(-60, 0, 0, 6), cp(-30, 3, 0, 6), cp(-10, 0, 0, 6)}, kSpacing);
  const Centerline upper(
      "upper", {cp(-10, 0, 0, 5), cp(15, 20, 0, 5), cp(45, 35, 0, 5), cp(70, 50, 0, 5), cp(90, 55, 0, 5)}, kSpacing);
  const Centerline lower("lower", {cp(-10, 0, 0, 5), cp(15, -20, 0, 5), cp(40, -35, 0, 5)}, kSpacing);
  const Centerline lower_a("lower_a", {cp(40, -35, 0, 4), cp(65, -30, 0, 4), cp(90, -22, 0, 4)}, kSpacing);
  const Centerline lower_b("lower_b", {cp(40, -35, 0, 4), cp(60, -55, 0, 4), cp(78, -80, 0, 4)}, kSpacing);
  const ImplicitPtr trunk_shape = planar_tube(trunk, TubeEnd::flat, TubeEnd::round);
  const ImplicitPtr lower_shape = planar_tube(lower, TubeEnd::round, TubeEnd::round);
  const ImplicitPtr plane = smooth_union(
      {trunk_shape, planar_tube(upper, TubeEnd::round, TubeEnd::flat), lower_shape,
       planar_tube(lower_a, TubeEnd::round, TubeEnd::flat), planar_tube(lower_b, TubeEnd::round, TubeEnd::flat)},
      3 * mm);
  const double spacing = voxel(options, a.name);
  const Eigen::AlignedBox2d square(Eigen::Vector2d::Constant(-kPlanarSide / 2),
                                   Eigen::Vector2d::Constant(kPlanarSide / 2));
  a.mesh = plate(contour_loops(*intersection({planar_square(), plane}), square, spacing, planar_tolerance(spacing)));
  a.centerlines = {trunk, upper, lower, lower_a, lower_b};
  // The entry sits 10 mm into the trunk from its closed end.
  a.entry = entry_on(trunk, 10 * mm);
  a.targets.push_back(Target::branch("upper", upper, ostium(upper, *trunk_shape)));
  a.targets.push_back(Target::branch("lower_a", lower_a, ostium(lower_a, *lower_shape)));
  a.targets.push_back(Target::branch("lower_b", lower_b, ostium(lower_b, *lower_shape)));
  return a;
}

Anatomy planar_freeform(const GeneratorOptions& options) {
  Anatomy a;
  a.name = "planar_freeform";
  // Solid circular posts through the whole height (x, y, radius in mm), clear of each other and of the
  // side walls, leaving a winding passage from the entry to the goal.
  struct Post {
    double x, y, r;
  };
  const std::vector<Post> posts{{-55, 35, 15}, {-50, -40, 18}, {-10, 5, 14}, {25, 55, 16}, {30, -45, 15},
                                {65, 10, 13},  {-15, 70, 10},  {70, 70, 12}, {75, -75, 12}};
  ImplicitPtr plane = planar_square();
  std::vector<Loop2d> loops{square_loop(kPlanarSide, kFloorSpacing)};
  for (const auto& post : posts) {
    plane = difference(plane, z_cylinder(post.x * mm, post.y * mm, post.r * mm));
    loops.push_back(
        circle_loop(Eigen::Vector2d(post.x, post.y) * mm, post.r * mm, planar_tolerance(voxel(options, a.name))));
  }
  a.mesh = plate(loops);
  const Centerline path("path",
                        {cp(-90, 0, 0, 1), cp(-60, 0, 0, 1), cp(-35, -12, 0, 1), cp(-5, -22, 0, 1), cp(25, -18, 0, 1),
                         cp(50, -18, 0, 1), cp(70, -25, 0, 1), cp(88, -25, 0, 1)},
                        kSpacing);
  a.centerlines.push_back(with_clearance(path, *plane));
  a.entry = entry_on(a.centerlines[0], 0.0);
  a.targets.push_back(Target::ball("goal", Eigen::Vector3d(85, -25, 0) * mm, 8 * mm));
  return a;
}

// ---- Aortic arch, type I (Section IV-A) ---------------------------------------------------------
// Frame: z cranial, x to the patient's left, y anterior; origin at the centre of the aortic root.
// The aorta's centerline runs from the lower end of the descending aorta (s = 0, the femoral-side
// entry) up over the arch to the root.

Anatomy aortic_arch(const GeneratorOptions& options) { return aortic_arch(options, Dimensions{}); }

Anatomy aortic_arch(const GeneratorOptions& options, const Dimensions& d) {
  Anatomy a;
  a.name = "aortic_arch";
  // Diameters: ascending 28 mm, arch 26 mm, descending 24 mm tapering to 20 mm (typical adult values,
  // docs/anatomy.md).
  const Centerline aorta(
      "aorta",
      {cp(d, 42, -30, -260, 10), cp(d, 42, -32, -200, 10), cp(d, 43, -33, -130, 10.5), cp(d, 44, -33, -60, 11),
       cp(d, 45, -32, 0, 11.5), cp(d, 45, -30, 40, 12), cp(d, 42, -28, 60, 12), cp(d, 32, -22, 74, 12.5),
       cp(d, 15, -12, 78, 13), cp(d, 0, -3, 68, 13.5), cp(d, -4, 0, 50, 14), cp(d, -3, 2, 25, 14), cp(d, 0, 0, 0, 14)},
      kSpacing);
  // The great vessels leave the top of the arch (type I: their origins at the level of the outer
  // curvature), BCA most proximal (towards the root), then LCC, then LSA.
  std::size_t top = 0;
  for (std::size_t i = 0; i < aorta.size(); ++i) {
    if (aorta.points()[i].z() > aorta.points()[top].z()) top = i;
  }
  const double s_top = aorta.arc_length()[top];
  const auto branch = [&](const std::string& name, double s_root, const std::vector<Eigen::Vector3d>& offsets_mm,
                          double r0_mm, double r1_mm) {
    const Eigen::Vector3d root = aorta.position(s_root);
    std::vector<ControlPoint> control{{root, r0_mm * mm * d.radius_scale}};
    for (std::size_t i = 0; i < offsets_mm.size(); ++i) {
      const double f = static_cast<double>(i + 1) / static_cast<double>(offsets_mm.size());
      control.push_back(
          {root + offsets_mm[i] * mm * d.length_scale, ((1.0 - f) * r0_mm + f * r1_mm) * mm * d.radius_scale});
    }
    return Centerline(name, control, kSpacing);
  };
  // Along the aorta's s the root lies beyond the arch top, so the BCA is at larger s than the LSA.
  const Centerline bca =
      branch("BCA", s_top + 12 * mm * d.length_scale, {{-4, 2, 20}, {-10, 4, 40}, {-14, 5, 55}}, 6.0, 6.0);
  const Centerline lcc = branch("LCC", s_top, {{0, 1, 22}, {2, 2, 50}, {3, 2, 75}}, 3.75, 3.75);
  const Centerline lsa =
      branch("LSA", s_top - 11 * mm * d.length_scale, {{3, -1, 18}, {10, -2, 38}, {22, -3, 50}}, 4.75, 4.75);
  const ImplicitPtr aorta_shape = tube(aorta);
  const ImplicitPtr lumen =
      smooth_union({aorta_shape, tube(bca, TubeEnd::round), tube(lcc, TubeEnd::round), tube(lsa, TubeEnd::round)},
                   3 * mm * d.radius_scale);
  PolygonisedWall wall =
      polygonise_wall(*lumen, {voxel(options, a.name), std::max(options.field_band, default_field_band(a.name))});
  a.mesh = std::move(wall.mesh);
  a.field = std::move(wall.field);
  a.centerlines = {aorta, bca, lcc, lsa};
  // 20 mm above the closed lower end, heading up the descending aorta.
  a.entry = entry_on(aorta, 20 * mm * d.length_scale);
  for (const auto* c : {&bca, &lcc, &lsa}) a.targets.push_back(Target::branch(c->name(), *c, ostium(*c, *aorta_shape)));
  return a;
}

// ---- Internal carotid artery with a giant aneurysm (Section IV-B) -------------------------------
// Frame: z cranial, y anterior, x lateral; origin at the proximal (cervical) end of the ICA. The
// centerline climbs the cervical segment, turns forward through the petrous bend, up the posterior
// cavernous bend, forward along the horizontal cavernous segment and back over the anterior genu: the
// C-shaped siphon. The aneurysm sits on the outer curvature of the genu.

Anatomy ica_aneurysm(const GeneratorOptions& options) { return ica_aneurysm(options, Dimensions{}); }

Anatomy ica_aneurysm(const GeneratorOptions& options, const Dimensions& d) {
  Anatomy a;
  a.name = "ica_aneurysm";
  const Centerline ica("ICA",
                       {cp(d, 0, 0, 0, 2.3), cp(d, 0, 0, 20, 2.3), cp(d, 0, 1, 32, 2.2), cp(d, 1, 6, 40, 2.2),
                        cp(d, 3, 16, 43, 2.1), cp(d, 6, 26, 44, 2.1), cp(d, 8, 31, 49, 2.0), cp(d, 9, 31, 57, 2.0),
                        cp(d, 10, 35, 62, 2.0), cp(d, 10, 44, 63, 2.0), cp(d, 10, 52, 64, 1.9), cp(d, 10, 57, 68, 1.9),
                        cp(d, 10, 54, 75, 1.8), cp(d, 10, 46, 79, 1.8), cp(d, 10, 39, 82, 1.8)},
                       kSpacing);
  // Apex of the anterior genu: the most anterior centerline point; the sac bulges forward from it and
  // reaches to half a radius from the centerline, which opens a neck of about 10 mm.
  std::size_t apex = 0;
  for (std::size_t i = 0; i < ica.size(); ++i) {
    if (ica.points()[i].y() > ica.points()[apex].y()) apex = i;
  }
  const double sac_radius = 12.5 * mm;
  const double vessel_radius = ica.radii()[apex];
  const Eigen::Vector3d sac_centre = ica.points()[apex] + Eigen::Vector3d::UnitY() * (sac_radius + 0.5 * vessel_radius);
  const ImplicitPtr lumen = smooth_union({tube(ica), sphere(sac_centre, sac_radius)}, 1 * mm * d.radius_scale);
  PolygonisedWall wall =
      polygonise_wall(*lumen, {voxel(options, a.name), std::max(options.field_band, default_field_band(a.name))});
  a.mesh = std::move(wall.mesh);
  a.field = std::move(wall.field);
  a.centerlines = {ica};
  a.entry = entry_on(ica, 5 * mm * d.length_scale);
  a.targets.push_back(Target::ball("aneurysm", sac_centre, sac_radius, ica));
  return a;
}

}  // namespace mcrsim::anatomy
