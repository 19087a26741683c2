// The generated anatomies: closed oriented walls, centerlines inside the lumen at their radius, and
// dimensions against the anatomical values they are built from (docs/anatomy.md).
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <map>
#include <numbers>

#include "mcrsim/anatomy/anatomy.hpp"
#include "mcrsim/anatomy/dimensions.hpp"
#include "mesh_checks.hpp"

namespace mcrsim::anatomy {
namespace {

constexpr double mm = 1e-3;

// Coarse resolutions keep the suite fast; the checks scale their tolerances with them.
double test_resolution(const std::string& name) {
  if (name == "aortic_arch") return 1.5 * mm;
  if (name == "ica_aneurysm") return 0.5 * mm;
  return 0.5 * mm;
}

const Anatomy& cached(const std::string& name) {
  static std::map<std::string, Anatomy> cache;
  auto it = cache.find(name);
  if (it == cache.end()) it = cache.emplace(name, generate(name, {test_resolution(name)})).first;
  return it->second;
}

// ---- Every anatomy ------------------------------------------------------------------------------

class EveryAnatomy : public ::testing::TestWithParam<std::string> {};

// One test per anatomy: each test runs in its own process under ctest, and generating is the slow part.
TEST_P(EveryAnatomy, IsClosedOrientedAndNavigableFromItsEntry) {
  const Anatomy& a = cached(GetParam());
  const test::Topology topo = test::topology(a.mesh);
  EXPECT_EQ(topo.boundary_edges, 0u);
  EXPECT_EQ(topo.non_manifold_edges, 0u);
  EXPECT_EQ(topo.misoriented_edges, 0u);
  EXPECT_EQ(topo.non_manifold_vertices, 0u);
  EXPECT_EQ(topo.degenerate_triangles, 0u);
  // One lumen: a sphere-like surface, except the free-form plate whose nine posts are nine handles.
  EXPECT_EQ(topo.euler_characteristic, GetParam() == "planar_freeform" ? 2 - 2 * 9 : 2);
  // Normals into the lumen: the divergence theorem gives a negative enclosed volume.
  EXPECT_LT(test::signed_volume(a.mesh), 0.0);
  EXPECT_LT(a.mesh.triangles.size(), 100000u);

  // The entry is inside and points along the first centerline.
  EXPECT_TRUE(test::inside(a.mesh, a.entry.position));
  const Eigen::Vector3d heading = a.entry.orientation * Eigen::Vector3d::UnitX();
  const CenterlineProjection q = a.centerlines[0].project(a.entry.position);
  EXPECT_LT(q.distance, 1e-9);
  EXPECT_GT(heading.dot(a.centerlines[0].tangent(q.s)), 0.999);
  EXPECT_NEAR(a.entry.orientation.norm(), 1.0, 1e-12);
  // The wall ahead is seen from its normal side.
  Eigen::Vector3d normal;
  EXPECT_LT(test::ray_hit(a.mesh, a.entry.position, heading, &normal), 1.0);
  EXPECT_LT(normal.dot(heading), 0.0);

  // Centerlines lie inside the lumen.
  for (const auto& c : a.centerlines) {
    // Flat ends put the first and last samples on the wall itself: start a millimetre in.
    for (double s = 1 * mm; s < c.length() - 1 * mm; s += 10 * mm)
      EXPECT_TRUE(test::inside(a.mesh, c.position(s))) << c.name() << " s " << s;
  }

  // Targets hold their reference point but not the entry.
  ASSERT_FALSE(a.targets.empty());
  for (const auto& t : a.targets) {
    EXPECT_TRUE(t.contains(t.reference_point())) << t.name();
    EXPECT_TRUE(test::inside(a.mesh, t.reference_point())) << t.name();
    EXPECT_FALSE(t.contains(a.entry.position)) << t.name();
  }
}

INSTANTIATE_TEST_SUITE_P(Anatomy, EveryAnatomy, ::testing::ValuesIn(anatomy_names()));

TEST(Anatomy, GenerationIsDeterministic) {
  const Anatomy a = generate("ica_aneurysm", {1.0 * mm});
  const Anatomy b = generate("ica_aneurysm", {1.0 * mm});
  ASSERT_EQ(a.mesh.vertices.size(), b.mesh.vertices.size());
  ASSERT_EQ(a.mesh.triangles.size(), b.mesh.triangles.size());
  for (std::size_t i = 0; i < a.mesh.vertices.size(); ++i) EXPECT_EQ(a.mesh.vertices[i], b.mesh.vertices[i]);
  for (std::size_t i = 0; i < a.mesh.triangles.size(); ++i) EXPECT_EQ(a.mesh.triangles[i], b.mesh.triangles[i]);
}

TEST(Anatomy, UnknownNameIsRejected) { EXPECT_THROW(generate("liver"), std::invalid_argument); }

// ---- Planar phantoms (Section III-C: 200 x 200 x 4 mm, centred on p0) ---------------------------

TEST(Planar, PlateIs200By200By4MillimetresCentredOnTheOrigin) {
  for (const char* name : {"planar_calibration", "planar_vasculature", "planar_freeform"}) {
    const Anatomy& a = cached(name);
    Eigen::AlignedBox3d box;
    for (const auto& v : a.mesh.vertices) {
      box.extend(v);
      EXPECT_NEAR(std::abs(v.z()), 2 * mm, 1e-12);
    }
    EXPECT_NEAR(box.min().z(), -2 * mm, 1e-12);
    EXPECT_NEAR(box.max().z(), 2 * mm, 1e-12);
    EXPECT_LE(box.max().head<2>().cwiseAbs().maxCoeff(), 100 * mm + 1e-12) << name;
  }
  const Anatomy& calibration = cached("planar_calibration");
  EXPECT_NEAR(-test::signed_volume(calibration.mesh), 0.2 * 0.2 * 0.004, 1e-12);
}

TEST(Planar, FreeformVolumeIsThePlateLessItsPosts) {
  // Posts of radius 10..18 mm, polygons within h / 20 of the circle: the volume agrees with the
  // analytic one to 0.1 %.
  const Anatomy& a = cached("planar_freeform");
  const std::vector<double> radii{15, 18, 14, 16, 15, 13, 10, 12, 12};
  double posts = 0;
  for (double r : radii) posts += std::numbers::pi * r * r * mm * mm;
  const double expected = (0.2 * 0.2 - posts) * 0.004;
  EXPECT_NEAR(-test::signed_volume(a.mesh), expected, 1e-3 * expected);
}

TEST(Planar, ChannelWidthsAreAsSpecified) {
  // Across each channel at mid-height, perpendicular to its centerline, the two walls are 2 r apart
  // (away from junctions and ends, where neighbouring channels or the fillets widen it).
  const Anatomy& a = cached("planar_vasculature");
  const std::map<std::string, double> width{
      {"trunk", 12}, {"upper", 10}, {"lower", 10}, {"lower_a", 8}, {"lower_b", 8}};
  for (const auto& c : a.centerlines) {
    ASSERT_TRUE(width.count(c.name()));
    int checked = 0;
    for (double s = 12 * mm; s < c.length() - 12 * mm; s += 4 * mm) {
      const Eigen::Vector3d p = c.position(s), t = c.tangent(s);
      bool near_other = false;
      for (const auto& other : a.centerlines) {
        if (&other != &c && other.project(p).distance < 20 * mm) near_other = true;
      }
      if (near_other) continue;
      const Eigen::Vector3d n = Eigen::Vector3d::UnitZ().cross(t).normalized();
      Eigen::Vector3d n1, n2;
      const double across = test::ray_hit(a.mesh, p, n, &n1) + test::ray_hit(a.mesh, p, -n, &n2);
      // Each wall polygon is within h / 20 of the contour (0.025 mm at the test resolution).
      EXPECT_NEAR(across, width.at(c.name()) * mm, 2 * 0.025 * mm + 0.01 * mm) << c.name() << " s " << s;
      EXPECT_NEAR(c.radius(s), width.at(c.name()) * mm / 2, 1e-12);
      EXPECT_LT(n1.dot(n), -0.99);
      EXPECT_LT(n2.dot(-n), -0.99);
      ++checked;
    }
    EXPECT_GE(checked, 1) << c.name();
  }
}

TEST(Planar, PathClearanceIsTheDistanceToTheNearestSideWall) {
  for (const char* name : {"planar_calibration", "planar_freeform"}) {
    const Anatomy& a = cached(name);
    const Centerline& path = a.centerlines[0];
    for (std::size_t i = 0; i < path.size(); i += 40) {
      const Eigen::Vector3d p = path.points()[i];
      // The nearest side wall by rays fanned in the plane.
      double nearest = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 360; ++k) {
        const double angle = 2 * std::numbers::pi * (k + 0.5) / 360;
        nearest = std::min(nearest, test::ray_hit(a.mesh, p, Eigen::Vector3d(std::cos(angle), std::sin(angle), 0)));
      }
      EXPECT_NEAR(path.radii()[i], nearest, 0.05 * mm + 0.01 * nearest) << name << " sample " << i;
      EXPECT_GT(path.radii()[i], 8 * mm) << "the path leaves room for the instrument";
    }
  }
}

// ---- Aortic arch ----------------------------------------------------------------------------------

// Mean distance from the centerline to the wall over samples between s0 and s1: the measured lumen radius.
double measured_radius(const Anatomy& a, const Centerline& c, double s0, double s1) {
  double sum = 0;
  int n = 0;
  for (double s = s0; s <= s1; s += 5 * mm, ++n) sum += test::distance_to_mesh(a.mesh, c.position(s));
  return sum / n;
}

TEST(AorticArch, WallIsAtTheCenterlineRadiusAndDiametersAreAdultValues) {
  // Away from the branch roots and the closed ends, the distance from each centerline sample to the
  // wall equals its radius within the polygonisation tolerance (a quarter voxel).
  const Anatomy& a = cached("aortic_arch");
  const double h = test_resolution("aortic_arch");
  for (const auto& c : a.centerlines) {
    const double skip = c.name() == "aorta" ? 30 * mm : 25 * mm;  // branch roots lie inside the aorta
    for (double s = skip; s < c.length() - 10 * mm; s += 10 * mm) {
      const Eigen::Vector3d p = c.position(s);
      bool near_junction = false;
      for (const auto& other : a.centerlines) {
        if (&other == &c) continue;
        const CenterlineProjection q = other.project(p);
        if (q.distance < c.radius(s) + q.radius + 10 * mm) near_junction = true;
      }
      if (near_junction) continue;
      EXPECT_NEAR(test::distance_to_mesh(a.mesh, p), c.radius(s), 0.25 * h) << c.name() << " s " << s;
    }
  }

  // Typical adult diameters (docs/anatomy.md): ascending 25-30 mm, descending 20-25 mm, BCA about 12 mm,
  // LCC 7-8 mm, LSA 9-10 mm; measured on the mesh.
  const Centerline& aorta = a.centerline("aorta");
  const double L = aorta.length();
  const double ascending = 2 * measured_radius(a, aorta, L - 45 * mm, L - 20 * mm);
  const double descending = 2 * measured_radius(a, aorta, 60 * mm, 250 * mm);
  EXPECT_GE(ascending, 25 * mm);
  EXPECT_LE(ascending, 30 * mm);
  EXPECT_GE(descending, 20 * mm);
  EXPECT_LE(descending, 25 * mm);
  const auto branch = [&](const char* name) {
    const Centerline& c = a.centerline(name);
    return 2 * measured_radius(a, c, 25 * mm, c.length() - 10 * mm);
  };
  EXPECT_NEAR(branch("BCA"), 12 * mm, 1.0 * mm);
  EXPECT_GE(branch("LCC"), 6.9 * mm);
  EXPECT_LE(branch("LCC"), 8.1 * mm);
  EXPECT_GE(branch("LSA"), 8.9 * mm);
  EXPECT_LE(branch("LSA"), 10.1 * mm);
}

TEST(AorticArch, IsTypeOneAndOpenToInsertionFromBelow) {
  // Type I (Madhwal et al. 2008): the vertical distance from the top of the arch's outer curvature to
  // the origin of the BCA is less than one LCC diameter.
  const Anatomy& a = cached("aortic_arch");
  // The top of the arch: the highest wall vertex of the aorta itself (not of a branch or its fillet).
  double arch_top = -1, centerline_top = -1;
  for (const auto& p : a.centerline("aorta").points()) centerline_top = std::max(centerline_top, p.z());
  for (const auto& v : a.mesh.vertices) {
    if (v.z() < centerline_top) continue;  // the top of the wall lies above the top of the centerline
    const CenterlineProjection q = a.centerline("aorta").project(v);
    if (q.distance < q.radius + 0.5 * mm) arch_top = std::max(arch_top, v.z());
  }
  const double lcc_diameter = 2 * a.centerline("LCC").radius(30 * mm);
  for (const char* name : {"BCA", "LCC", "LSA"}) {
    const Centerline& c = a.centerline(name);
    // The origin: where the branch centerline crosses the wall of the aorta.
    double s = 0;
    for (CenterlineProjection q = a.centerline("aorta").project(c.position(s)); q.distance < q.radius;
         q = a.centerline("aorta").project(c.position(s)))
      s += 0.5 * mm;
    EXPECT_LT(arch_top - c.position(s).z(), lcc_diameter) << name;
  }
  // From the heart: BCA (to the patient's right, -x), then LCC, then LSA (left, +x).
  EXPECT_LT(a.centerline("BCA").points().back().x(), a.centerline("LCC").points().back().x());
  EXPECT_LT(a.centerline("LCC").points().back().x(), a.centerline("LSA").points().back().x());

  // Open to insertion from below, towards the arch.
  const Eigen::Vector3d heading = a.entry.orientation * Eigen::Vector3d::UnitX();
  EXPECT_GT(heading.z(), 0.99);  // up the descending aorta
  EXPECT_GT(test::ray_hit(a.mesh, a.entry.position, heading), 150 * mm);
  // Everything else of the aorta lies above the entry: it is the lowest part of the lumen.
  for (const auto& c : a.centerlines) {
    for (const auto& p : c.points()) EXPECT_GT(p.z(), a.entry.position.z() - 20.01 * mm);
  }
  const Target& bca = a.target("BCA");
  const Centerline& c = a.centerline("BCA");
  EXPECT_TRUE(bca.contains(c.position(c.length() - 5 * mm)));
  EXPECT_FALSE(bca.contains(a.centerline("LCC").position(30 * mm)));
  EXPECT_FALSE(bca.contains(a.centerline("aorta").position(a.centerline("aorta").length() - 30 * mm)));
}

// ---- Internal carotid artery and aneurysm --------------------------------------------------------

TEST(IcaAneurysm, VesselAndSacHaveTheirSizesAndTheSiphonItsTurns) {
  const Anatomy& a = cached("ica_aneurysm");
  const Centerline& ica = a.centerline("ICA");
  const double h = test_resolution("ica_aneurysm");
  // ICA diameter about 4 mm: measured on the cervical and petrous segments, away from the sac.
  const double d = 2 * measured_radius(a, ica, 10 * mm, 60 * mm);
  EXPECT_GE(d, 3.6 * mm);
  EXPECT_LE(d, 4.6 * mm);
  for (double s = 10 * mm; s < 60 * mm; s += 5 * mm)
    EXPECT_NEAR(test::distance_to_mesh(a.mesh, ica.position(s)), ica.radius(s), 0.25 * h) << s;
  // Giant aneurysm, 25 mm across: the wall of the sac is 12.5 mm from its centre.
  // Giant aneurysm, 25 mm across: every wall vertex of the sac away from the neck is 12.5 mm from its
  // centre.
  const Target& sac = a.target("aneurysm");
  const Eigen::Vector3d centre = sac.reference_point();
  int on_sac = 0;
  for (const auto& v : a.mesh.vertices) {
    if ((v - centre).norm() > 15 * mm || ica.project(v).distance < 5 * mm) continue;
    EXPECT_NEAR((v - centre).norm(), 12.5 * mm, 0.1 * h);
    ++on_sac;
  }
  EXPECT_GT(on_sac, 1000);
  EXPECT_NEAR(test::distance_to_mesh(a.mesh, centre), 12.5 * mm, 0.1 * h);
  EXPECT_FALSE(sac.contains(ica.position(ica.length() / 2)));

  // The siphon is tortuous, with a C-shaped genu.
  // Total turning of the centerline tangent, and the tightest hairpin: a turn of more than 150 degrees
  // within 25 mm of arc length (the anterior genu of the siphon).
  double total = 0, hairpin = 0;
  for (double s = 0; s + 1 * mm < ica.length(); s += 1 * mm)
    total += std::acos(std::clamp(ica.tangent(s).dot(ica.tangent(s + 1 * mm)), -1.0, 1.0));
  for (double s = 0; s + 25 * mm < ica.length(); s += 1 * mm)
    hairpin = std::max(hairpin, std::acos(std::clamp(ica.tangent(s).dot(ica.tangent(s + 25 * mm)), -1.0, 1.0)));
  EXPECT_GT(total, 2 * std::numbers::pi);
  EXPECT_GT(hairpin, 150.0 / 180.0 * std::numbers::pi);
}

// ---- Dimension variants (domain randomisation) ---------------------------------------------------

TEST(Dimensions, VariantsAreDrawnWithinTheCitedRangesAndTheNominalOneIsTheDefault) {
  EXPECT_EQ(dimension_variant("aortic_arch", 0), Dimensions{});
  for (const std::string name : {"aortic_arch", "ica_aneurysm"}) {
    const DimensionRanges r = dimension_ranges(name);
    EXPECT_TRUE(is_variable(name));
    double lo = 2.0, hi = 0.0;
    for (std::uint64_t k = 1; k <= 200; ++k) {
      const Dimensions d = dimension_variant(name, k);
      EXPECT_GE(d.radius_scale, r.radius_min);
      EXPECT_LE(d.radius_scale, r.radius_max);
      EXPECT_GE(d.length_scale, r.length_min);
      EXPECT_LE(d.length_scale, r.length_max);
      lo = std::min(lo, d.radius_scale);
      hi = std::max(hi, d.radius_scale);
      EXPECT_EQ(d, dimension_variant(name, k));  // from k alone
    }
    // 200 uniform draws cover the range to within a few per cent of its width.
    EXPECT_LT(lo - r.radius_min, 0.03 * (r.radius_max - r.radius_min));
    EXPECT_LT(r.radius_max - hi, 0.03 * (r.radius_max - r.radius_min));
  }
  // Every vessel of the arch stays within its adult range (docs/anatomy.md): the narrowest, the LSA (9-10 mm
  // over 9.5) and the descending aorta (20-25 mm over 24), bound the radius scale.
  const DimensionRanges arch = dimension_ranges("aortic_arch");
  EXPECT_GE(9.5 * arch.radius_min, 9.0 - 1e-12);
  EXPECT_LE(9.5 * arch.radius_max, 10.0);
  EXPECT_LE(24.0 * arch.radius_max, 25.0);
  EXPECT_FALSE(is_variable("planar_vasculature"));
  EXPECT_THROW(generate("ica_aneurysm", {}, Dimensions{1.5, 1.0}), std::invalid_argument);
}

TEST(Dimensions, AScaledIcaHasItsRadiiAndGeometryScaled) {
  const Anatomy& nominal = cached("ica_aneurysm");
  const Dimensions d{1.08, 0.92};
  const Anatomy a = generate("ica_aneurysm", {test_resolution("ica_aneurysm")}, d);
  const Centerline& ica = a.centerline("ICA");
  const Centerline& ica0 = nominal.centerline("ICA");
  // Control points scaled: the first sample is the first control point, its radius exactly scaled.
  EXPECT_NEAR(ica.radii().front(), 1.08 * ica0.radii().front(), 1e-15);
  EXPECT_LT((ica.points().back() - 0.92 * ica0.points().back()).norm(), 1e-15);
  EXPECT_NEAR(ica.length(), 0.92 * ica0.length(), 0.05 * mm);
  // The wall is at the scaled radius: the cervical diameter 4.6 mm x 1.08 = 4.97 mm, within the adult 4-5 mm.
  const double h = test_resolution("ica_aneurysm");
  for (double s = 10 * mm; s < 50 * mm; s += 5 * mm)
    EXPECT_NEAR(test::distance_to_mesh(a.mesh, ica.position(s)), ica.radius(s), 0.25 * h) << s;
  EXPECT_NEAR(2 * ica.radius(5 * mm), 4.6 * mm * 1.08, 1e-12);
  // The entry is 5 mm (scaled) up the vessel, and the mesh is still closed and encloses it.
  EXPECT_TRUE(test::inside(a.mesh, a.entry.position));
  EXPECT_EQ(test::topology(a.mesh).boundary_edges, 0u);
  EXPECT_LT((a.entry.position - ica.position(5 * mm * 0.92)).norm(), 1e-12);
}

}  // namespace
}  // namespace mcrsim::anatomy
