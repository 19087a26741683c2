#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <random>

#include "contact/mesh_fixtures.hpp"
#include "mcrsim/contact/collision_mesh.hpp"
#include "mcrsim/contact/mesh_io.hpp"

namespace mcrsim {
namespace {

// Exact signed distance to an axis-aligned box, positive outside.
double box_signed_distance(const Eigen::Vector3d& p, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  const Eigen::Vector3d c = 0.5 * (lo + hi), h = 0.5 * (hi - lo);
  const Eigen::Vector3d q = (p - c).cwiseAbs() - h;
  return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
}

double brute_force_distance(const TriangleMesh& m, const Eigen::Vector3d& p) {
  double best = std::numeric_limits<double>::infinity();
  for (const auto& t : m.triangles) {
    const TrianglePoint tp = closest_point_on_triangle(p, m.vertices[static_cast<std::size_t>(t[0])],
                                                       m.vertices[static_cast<std::size_t>(t[1])],
                                                       m.vertices[static_cast<std::size_t>(t[2])]);
    best = std::min(best, (tp.point - p).norm());
  }
  return best;
}

TEST(ClosestPoint, PlaneDistanceAndSideAreExact) {
  const CollisionMesh mesh(test::make_plane(1.0, 8));
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-0.9, 0.9), h(-0.5, 0.5);
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), h(rng));
    const ClosestPoint cp = mesh.closest_point(p);
    ASSERT_TRUE(cp.found);
    EXPECT_NEAR(cp.signed_distance, p.z(), 1e-14);
    EXPECT_NEAR((cp.point - Eigen::Vector3d(p.x(), p.y(), 0)).norm(), 0.0, 1e-14);
  }
  EXPECT_FALSE(mesh.closest_point(Eigen::Vector3d(0, 0, 0.5), 0.4).found);  // beyond max_distance
}

// Random points around a box cover face, edge and vertex regions inside and outside: the signed
// distance from the pseudo-normals must equal the exact one everywhere.
TEST(ClosestPoint, BoxSignedDistanceMatchesAnalyticAtFacesEdgesAndVertices) {
  const Eigen::Vector3d lo(-0.01, -0.02, -0.005), hi(0.02, 0.01, 0.015);
  const CollisionMesh mesh(test::make_box(lo, hi));
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> u(-0.04, 0.04);
  double worst = 0.0;
  int inside = 0;
  for (int i = 0; i < 5000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    const ClosestPoint cp = mesh.closest_point(p);
    const double exact = box_signed_distance(p, lo, hi);
    worst = std::max(worst, std::abs(cp.signed_distance - exact));
    inside += exact < 0.0;
  }
  EXPECT_LT(worst, 1e-15);
  EXPECT_GT(inside, 100);
}

TEST(ClosestPoint, PseudoNormalGivesTheSideJustOffEdgesAndVertices) {
  const Eigen::Vector3d lo(0, 0, 0), hi(1, 1, 1);
  const CollisionMesh mesh(test::make_box(lo, hi));
  for (double delta : {1e-9, 1e-4, 0.1}) {
    // Outside, nearest to an edge and to a vertex: the pseudo-normal is the bisector.
    const ClosestPoint edge_out = mesh.closest_point({1 + delta, 1 + delta, 0.5});
    EXPECT_EQ(edge_out.feature, MeshFeature::edge);
    EXPECT_NEAR(edge_out.signed_distance, std::sqrt(2.0) * delta, 1e-15);
    EXPECT_TRUE(edge_out.normal.isApprox(Eigen::Vector3d(1, 1, 0).normalized(), 1e-12));
    const ClosestPoint vertex_out = mesh.closest_point({1 + delta, 1 + delta, 1 + delta});
    EXPECT_EQ(vertex_out.feature, MeshFeature::vertex);
    EXPECT_NEAR(vertex_out.signed_distance, std::sqrt(3.0) * delta, 1e-15);
    EXPECT_TRUE(vertex_out.normal.isApprox(Eigen::Vector3d(1, 1, 1).normalized(), 1e-12));
    // Inside, on the diagonal towards the corner: equidistant to three faces, inside.
    EXPECT_NEAR(mesh.closest_point({1 - delta, 1 - delta, 1 - delta}).signed_distance, -delta, 1e-15);
    EXPECT_NEAR(mesh.closest_point({1 - delta, 1 - delta, 0.5}).signed_distance, -delta, 1e-15);
    // A point outside one face but near a diagonal edge of the face's triangulation.
    EXPECT_NEAR(mesh.closest_point({0.5, 0.5, 1 + delta}).signed_distance, delta, 1e-15);
    EXPECT_NEAR(mesh.closest_point({0.5, 0.5, 1 - delta}).signed_distance, -delta, 1e-15);
  }
}

TEST(ClosestPoint, SphereDistanceWithinTessellationError) {
  const double radius = 0.005;
  const Eigen::Vector3d center(0.01, -0.02, 0.03);
  const TriangleMesh sphere = test::make_sphere(center, radius, 4);
  ASSERT_GT(test::signed_volume(sphere), 0.0);
  const CollisionMesh mesh(sphere);
  // Vertices lie on the sphere; the flat triangles sag inwards by at most R (1 - cos(edge angle)).
  double longest = 0.0;
  for (const auto& t : sphere.triangles)
    longest = std::max(
        longest,
        (sphere.vertices[static_cast<std::size_t>(t[0])] - sphere.vertices[static_cast<std::size_t>(t[1])]).norm());
  const double sag = radius * (1.0 - std::cos(longest / radius));
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  std::uniform_real_distribution<double> r(0.2 * radius, 3.0 * radius);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d dir = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    const double rho = r(rng);
    const ClosestPoint cp = mesh.closest_point(center + rho * dir);
    EXPECT_LE(std::abs(cp.signed_distance - (rho - radius)), sag + 1e-15);
  }
}

TEST(ClosestPoint, TubeLumenIsPositiveAndWallDistanceExact) {
  const int sides = 16;
  const double radius = 0.002;
  const CollisionMesh mesh(test::make_tube(radius, 0.05, sides, 10));
  const double apothem = radius * std::cos(std::numbers::pi / sides);
  for (int i = 0; i < sides; ++i) {
    const double a = 2.0 * std::numbers::pi * (i + 0.5) / sides;  // towards a face's middle
    for (double rho : {0.0003, 0.0012, 0.0025}) {
      const Eigen::Vector3d p(rho * std::cos(a), rho * std::sin(a), 0.0213);
      const ClosestPoint cp = mesh.closest_point(p);
      EXPECT_NEAR(cp.signed_distance, apothem - rho, 1e-15) << rho;
    }
  }
}

// An open tube's rims are its open boundary: a point beyond an end has its closest point on a rim edge or vertex;
// a point in the lumen or behind the wall, within the tube's length, has it on a face or an inner edge.
TEST(ClosestPoint, AnOpenTubesRimsAreItsOpenBoundary) {
  const int sides = 8;
  const double radius = 0.004, length = 0.03;
  const CollisionMesh mesh(test::make_tube(radius, length, sides, 6));
  int open = 0, closed = 0;
  for (int i = 0; i < 4 * sides; ++i) {
    const double a = 2.0 * std::numbers::pi * (i + 0.3) / (4 * sides);  // faces' middles and their edges
    for (double rho : {0.001, 0.0035, 0.005}) {
      for (double z : {-0.002, 0.001, 0.015, 0.029, 0.0325}) {
        const ClosestPoint c = mesh.closest_point(Eigen::Vector3d(rho * std::cos(a), rho * std::sin(a), z));
        ASSERT_TRUE(c.found);
        const bool beyond = z < 0.0 || z > length;
        EXPECT_EQ(mesh.on_open_boundary(c.triangle, c.feature, c.feature_index), beyond)
            << "rho " << rho << " z " << z << " feature " << static_cast<int>(c.feature);
        (beyond ? open : closed) += 1;
      }
    }
  }
  EXPECT_EQ(open, 2 * 3 * 4 * sides);
  EXPECT_EQ(closed, 3 * 3 * 4 * sides);
  // Every edge of a closed surface has two triangles.
  const CollisionMesh box(test::make_box(Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones()));
  for (int t = 0; t < 12; ++t) {
    for (int k = 0; k < 3; ++k) {
      EXPECT_FALSE(box.on_open_boundary(t, MeshFeature::edge, k));
      EXPECT_FALSE(box.on_open_boundary(t, MeshFeature::vertex, k));
    }
  }
}

void expect_matches_brute_force(const TriangleMesh& m, int queries, unsigned seed) {
  const CollisionMesh mesh(m);
  std::mt19937 rng(seed);
  const Aabb b = mesh.bounds().inflated(0.01);
  std::uniform_real_distribution<double> ux(b.lower.x(), b.upper.x()), uy(b.lower.y(), b.upper.y()),
      uz(b.lower.z(), b.upper.z());
  double worst = 0.0;
  for (int i = 0; i < queries; ++i) {
    const Eigen::Vector3d p(ux(rng), uy(rng), uz(rng));
    const ClosestPoint cp = mesh.closest_point(p);
    worst = std::max(worst, std::abs(cp.distance - brute_force_distance(m, p)));
    ASSERT_NEAR((cp.point - p).norm(), cp.distance, 1e-15);
  }
  EXPECT_EQ(worst, 0.0);
}

TEST(ClosestPoint, SharedMeshesMatchBruteForce) {
  for (const char* name : {"J2-Naviworks.stl", "flat_model_circles.stl"}) {
    const auto file = test::shared_mesh(name);
    if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared mesh not found: " << file;
    MeshPlacement placement;
    placement.scale = 1e-3;
    expect_matches_brute_force(load_mesh(file, placement).mesh, 200, 4);
  }
}

// data/meshes/README.md: the aorta's normals face out of the lumen as stored and are flipped; the
// access point (-75, -1, -20) mm heading (1, 0, 1)/sqrt 2 lies in an iliac artery. The planar
// phantom's entry (-40, 10, 2) mm lies in free space as stored.
TEST(ClosestPoint, SharedMeshesPutTheReferenceEntryPointsInFreeSpace) {
  const auto aorta_file = test::shared_mesh("J2-Naviworks.stl");
  const auto phantom_file = test::shared_mesh("flat_model_circles.stl");
  if (!std::filesystem::exists(aorta_file)) GTEST_SKIP() << "shared mesh not found: " << aorta_file;
  if (!std::filesystem::exists(phantom_file)) GTEST_SKIP() << "shared mesh not found: " << phantom_file;
  MeshPlacement placement;
  placement.scale = 1e-3;
  placement.flip_normals = true;
  const CollisionMesh aorta(load_mesh(aorta_file, placement).mesh);
  const Eigen::Vector3d entry(-0.075, -0.001, -0.020), heading = Eigen::Vector3d(1, 0, 1).normalized();
  for (double s : {0.0, 0.01, 0.02}) EXPECT_GT(aorta.closest_point(entry + s * heading).signed_distance, 0.002) << s;
  placement.flip_normals = false;
  const CollisionMesh phantom(load_mesh(phantom_file, placement).mesh);
  EXPECT_GT(phantom.closest_point(Eigen::Vector3d(-0.040, 0.010, 0.002)).signed_distance, 0.001);
}

// ---- capsule proximity ----

TEST(Proximity, RodAboveAPlaneHasExactGapsAtProbesSpacedAsAsked) {
  const CollisionMesh mesh(test::make_plane(0.1, 10));
  const double radius = 0.0005, height = 0.0008, spacing = 0.002;
  std::vector<RodSegment> rod;
  for (int i = 0; i < 5; ++i)
    rod.push_back({Eigen::Vector3d(-0.03 + 0.0113 * i, 0.001, height),
                   Eigen::Vector3d(-0.03 + 0.0113 * (i + 1), 0.001, height), radius});
  ProximityOptions options;
  options.alarm_distance = 0.001;
  options.max_sample_spacing = spacing;
  const auto contacts = mesh.proximity(rod, options);
  // 0.0113 m per segment at <= 2 mm: 6 pieces each, shared nodes probed once, plus the last end.
  ASSERT_EQ(contacts.size(), 5u * 6u + 1u);
  for (std::size_t i = 0; i < contacts.size(); ++i) {
    const ContactCandidate& c = contacts[i];
    EXPECT_NEAR(c.gap, height - radius, 1e-15);
    EXPECT_TRUE(c.normal.isApprox(Eigen::Vector3d::UnitZ(), 1e-14));
    EXPECT_NEAR(c.wall_point.z(), 0.0, 1e-15);
    const RodSegment& s = rod[static_cast<std::size_t>(c.segment)];
    EXPECT_TRUE((s.start + c.parameter * (s.end - s.start)).isApprox(c.axis_point, 1e-14));
    if (i > 0) {
      EXPECT_LE((c.axis_point - contacts[i - 1].axis_point).norm(), spacing + 1e-15);
    }
  }
  options.alarm_distance = 0.0002;  // gap 0.3 mm > alarm: nothing
  EXPECT_TRUE(mesh.proximity(rod, options).empty());
}

TEST(Proximity, RodOnTheTubeAxisTouchesEveryWall) {
  const int sides = 12;
  const double tube_radius = 0.002, rod_radius = 0.0015;
  const CollisionMesh mesh(test::make_tube(tube_radius, 0.05, sides, 10));
  const std::vector<RodSegment> rod{{Eigen::Vector3d(0, 0, 0.0113), Eigen::Vector3d(0, 0, 0.0213), rod_radius}};
  ProximityOptions options;
  options.alarm_distance = 0.001;
  options.max_sample_spacing = 0.005;
  const auto contacts = mesh.proximity(rod, options);
  ASSERT_EQ(contacts.size(), 3u * sides);  // three probes, one local minimum on each face
  const double apothem = tube_radius * std::cos(std::numbers::pi / sides);
  for (const auto& c : contacts) {
    EXPECT_EQ(c.feature, MeshFeature::face);
    EXPECT_NEAR(c.gap, apothem - rod_radius, 1e-15);
    EXPECT_NEAR(c.normal.dot(c.axis_point - c.wall_point), apothem, 1e-15);  // points into the lumen
  }
}

TEST(Proximity, ConcaveCornerGivesOneContactPerWallAndNoEdgeContact) {
  // Inside a hollow box (normals inward): a rod along the x-edge of the floor and a side wall.
  const CollisionMesh mesh(test::make_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.1, 0.1, 0.1), true));
  const double radius = 0.001;
  const std::vector<RodSegment> rod{
      {Eigen::Vector3d(0.03, 0.0012, 0.0015), Eigen::Vector3d(0.07, 0.0012, 0.0015), radius}};
  ProximityOptions options;
  options.alarm_distance = 0.001;
  options.max_sample_spacing = 0.01;
  const auto contacts = mesh.proximity(rod, options);
  ASSERT_EQ(contacts.size(), 2u * 5u);
  for (const auto& c : contacts) {
    EXPECT_EQ(c.feature, MeshFeature::face);
    const bool floor = std::abs(c.normal.z() - 1.0) < 1e-14;
    const bool wall = std::abs(c.normal.y() - 1.0) < 1e-14;
    EXPECT_TRUE(floor || wall);
    EXPECT_NEAR(c.gap, (floor ? 0.0015 : 0.0012) - radius, 1e-15);
  }
}

TEST(Proximity, PenetrationIntoABoxHasNegativeGapAndOutwardNormal) {
  const CollisionMesh mesh(test::make_box(Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.01, 0.01, 0.01)));
  const double radius = 0.0005, depth = 0.0002;  // axis 0.2 mm below the top face
  const std::vector<RodSegment> rod{
      {Eigen::Vector3d(0.003, 0.005, 0.01 - depth), Eigen::Vector3d(0.007, 0.005, 0.01 - depth), radius}};
  ProximityOptions options;
  options.alarm_distance = 0.0;
  options.max_sample_spacing = 0.001;
  const auto contacts = mesh.proximity(rod, options);
  ASSERT_EQ(contacts.size(), 5u);
  for (const auto& c : contacts) {
    EXPECT_NEAR(c.gap, -depth - radius, 1e-15);
    EXPECT_TRUE(c.normal.isApprox(Eigen::Vector3d::UnitZ(), 1e-14));
  }
}

TEST(Proximity, ConvexObstacleGapWithinTheSamplingBound) {
  // A rod passing a sphere: the minimum gap over the probes is within spacing^2 / (8 R) (plus the
  // tessellation sag) of the exact capsule-sphere gap.
  const double R = 0.005, radius = 0.0004, spacing = 0.001;
  const Eigen::Vector3d center(0, 0, 0);
  const TriangleMesh sphere = test::make_sphere(center, R, 5);
  const CollisionMesh mesh(sphere);
  double longest = 0.0;
  for (const auto& t : sphere.triangles)
    longest = std::max(
        longest,
        (sphere.vertices[static_cast<std::size_t>(t[0])] - sphere.vertices[static_cast<std::size_t>(t[1])]).norm());
  const double sag = R * (1.0 - std::cos(longest / R));
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> offset(-0.0005, 0.0005);
  for (int trial = 0; trial < 20; ++trial) {
    const double d = R + radius + 0.0003;
    const Eigen::Vector3d a(-0.01, offset(rng), d), b(0.01, offset(rng), d);
    const std::vector<RodSegment> rod{{a, b, radius}};
    ProximityOptions options;
    options.alarm_distance = 0.002;
    options.max_sample_spacing = spacing;
    const auto contacts = mesh.proximity(rod, options);
    ASSERT_FALSE(contacts.empty());
    double min_gap = std::numeric_limits<double>::infinity();
    for (const auto& c : contacts) min_gap = std::min(min_gap, c.gap);
    // Exact: distance from the centre to the axis line, minus R and the rod radius.
    const Eigen::Vector3d dir = (b - a).normalized();
    const double axis_distance = ((center - a) - (center - a).dot(dir) * dir).norm();
    const double exact = axis_distance - R - radius;
    EXPECT_GE(min_gap, exact - sag - 1e-15);
    EXPECT_LE(min_gap, exact + spacing * spacing / (8.0 * R) + 1e-15);
  }
}

TEST(Proximity, SharedPhantomCandidatesAgreeWithBruteForceDistances) {
  const auto file = test::shared_mesh("flat_model_circles.stl");
  if (!std::filesystem::exists(file)) GTEST_SKIP() << "shared mesh not found: " << file;
  MeshPlacement placement;
  placement.scale = 1e-3;
  const TriangleMesh m = load_mesh(file, placement).mesh;
  const CollisionMesh mesh(m);
  std::mt19937 rng(6);
  std::uniform_real_distribution<double> u(-0.09, 0.09), heading(0.0, 2.0 * std::numbers::pi);
  int with_contacts = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const Eigen::Vector3d a(u(rng), u(rng), 0.002);
    const double h = heading(rng);
    const Eigen::Vector3d b = a + 0.005 * Eigen::Vector3d(std::cos(h), std::sin(h), 0.0);
    const std::vector<RodSegment> rod{{a, b, 0.0005}};
    ProximityOptions options;
    options.alarm_distance = 0.002;
    options.max_sample_spacing = 0.001;
    const auto contacts = mesh.proximity(rod, options);
    with_contacts += !contacts.empty();
    for (const auto& c : contacts) {
      // Each candidate lies on the mesh, at no less than the true nearest distance.
      EXPECT_GE((c.axis_point - c.wall_point).norm(), brute_force_distance(m, c.axis_point) - 1e-15);
      EXPECT_NEAR(c.normal.norm(), 1.0, 1e-14);
    }
    // The global nearest point of every probe within reach is among the candidates.
    for (int k = 0; k <= 5; ++k) {
      const Eigen::Vector3d p = a + (k / 5.0) * (b - a);
      const double nearest = brute_force_distance(m, p);
      const ClosestPoint cp = mesh.closest_point(p);
      if (cp.signed_distance < 0.0 || nearest > 0.0005 + 0.002) continue;
      const bool listed = std::any_of(contacts.begin(), contacts.end(), [&](const ContactCandidate& c) {
        return (c.axis_point - p).norm() < 1e-12 && std::abs((c.axis_point - c.wall_point).norm() - nearest) < 1e-12;
      });
      EXPECT_TRUE(listed) << "probe " << p.transpose() << " nearest " << nearest;
    }
  }
  EXPECT_GT(with_contacts, 5);
}

TEST(ContactFrame, IsOrthonormalRightHandedWithT1AlongTheRod) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.3, 0.9).normalized();
  const Eigen::Vector3d axis(1.0, 0.5, 0.1);
  const Eigen::Matrix3d f = contact_frame(n, axis);
  EXPECT_TRUE((f * f.transpose()).isIdentity(1e-14));
  EXPECT_NEAR(f.determinant(), 1.0, 1e-14);
  EXPECT_TRUE(Eigen::Vector3d(f.row(0)).isApprox(n, 1e-15));
  EXPECT_NEAR(Eigen::Vector3d(f.row(1)).dot(axis - axis.dot(n) * n), (axis - axis.dot(n) * n).norm(), 1e-14);
  const Eigen::Matrix3d along = contact_frame(Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitZ());
  EXPECT_TRUE((along * along.transpose()).isIdentity(1e-14));
  EXPECT_NEAR(along.determinant(), 1.0, 1e-14);
}

}  // namespace
}  // namespace mcrsim
