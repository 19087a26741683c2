// The soak invariants on states and records built by hand: each check passes a good case and fires on a
// planted fault (walls with flipped normals, a node pushed through a wall, friction above the cone, a pulling
// record), at the tolerance it states.
#include <gtest/gtest.h>

#include "contact/mesh_fixtures.hpp"
#include "mcrsim/rod/instrument.hpp"
#include "mcrsim/soak/checks.hpp"
#include "mcrsim/soak/random_inputs.hpp"

namespace mcrsim::soak {
namespace {

// A 100 mm rod of 1 mm outer diameter in 10 elements, straight along +x from `start`.
struct StraightRod {
  Rod rod;
  RodState state;
  explicit StraightRod(const Eigen::Vector3d& start) {
    SegmentSpec s;
    s.length = 0.1;
    s.outer_diameter = 1e-3;
    s.inner_diameter = 0.0;
    s.young_modulus = 1e8;
    s.elements = 10;
    rod = discretize({s}, {});
    Pose base;
    base.position = start;
    state = straight_state(rod, base);
  }
};

// A closed box 200 x 20 x 20 mm around the origin, normals into its inside (the free space).
CollisionMesh box_walls(bool flipped) {
  return CollisionMesh(
      test::make_box(Eigen::Vector3d(-0.1, -0.01, -0.01), Eigen::Vector3d(0.1, 0.01, 0.01), /*inward=*/!flipped));
}

TEST(WallEscape, QuietInsideTheFreeSpace) {
  const StraightRod r(Eigen::Vector3d(-0.05, 0, 0));
  EXPECT_FALSE(wall_escape(box_walls(false), r.rod, r.state, 0).has_value());
}

TEST(WallEscape, FiresOnWallsWithFlippedNormals) {
  const StraightRod r(Eigen::Vector3d(-0.05, 0, 0));
  const auto escaped = wall_escape(box_walls(true), r.rod, r.state, 0);
  ASSERT_TRUE(escaped.has_value());
  // Every node is 10 mm (20 radii) from the nearest wall, on its wrong side: the first such node is named.
  EXPECT_NE(escaped->find("node 0"), std::string::npos) << *escaped;
  EXPECT_NE(escaped->find("20 radii"), std::string::npos) << *escaped;
}

TEST(WallEscape, NamesTheNodePushedThroughTheWallAtItsTolerance) {
  StraightRod r(Eigen::Vector3d(-0.05, 0, 0));
  const CollisionMesh walls = box_walls(false);
  const double radius = 0.5e-3;
  // Node 7 just behind the wall y = 10 mm: 4 % of a radius is tolerated, 6 % is an escape.
  r.state.position[7].y() = 0.01 + 0.04 * radius;
  EXPECT_FALSE(wall_escape(walls, r.rod, r.state, 0).has_value());
  r.state.position[7].y() = 0.01 + 0.06 * radius;
  const auto escaped = wall_escape(walls, r.rod, r.state, 0);
  ASSERT_TRUE(escaped.has_value());
  EXPECT_NE(escaped->find("node 7"), std::string::npos) << *escaped;
  // Nodes before `first_node` (outside the body, on the insertion line) are not checked.
  EXPECT_FALSE(wall_escape(walls, r.rod, r.state, 8).has_value());
}

TEST(FirstInsideNode, CountsTheNodesBeyondTheOutsidePart) {
  const StraightRod r(Eigen::Vector3d::Zero());
  // 100 mm in 10 mm elements: with 35 mm inserted, 65 mm lie outside; node 7 (70 mm) is the first inside.
  EXPECT_EQ(first_inside_node(r.rod, 0.035), 7);
  EXPECT_EQ(first_inside_node(r.rod, 0.1), 1);
  EXPECT_EQ(first_inside_node(r.rod, 0.0), r.rod.nodes());
}

RodContact record(double normal, double tangential) {
  RodContact c;
  c.segment = 3;
  c.normal = Eigen::Vector3d(0, 0, 1);
  c.force = normal * c.normal + tangential * Eigen::Vector3d(0.6, 0.8, 0);
  c.normal_force = normal;
  return c;
}

TEST(Coulomb, InsideTheConeAndOnItsEdge) {
  EXPECT_FALSE(coulomb_violation(record(2.0, 0.5 * 0.3 * 2.0), 0.3).has_value());
  EXPECT_FALSE(coulomb_violation(record(2.0, 0.3 * 2.0 * (1 + 1e-10)), 0.3).has_value());
  EXPECT_FALSE(coulomb_violation(record(0.0, 0.0), 0.0).has_value());
}

TEST(Coulomb, FiresOutsideTheCone) {
  EXPECT_TRUE(coulomb_violation(record(2.0, 0.3 * 2.0 * (1 + 1e-8)), 0.3).has_value());
  // The records: tangential forces of 0.29 of the normal with mu = 0, 0.39 with mu = 0.02.
  EXPECT_TRUE(coulomb_violation(record(1.0, 0.29), 0.0).has_value());
  const auto v = coulomb_violation(record(1.0, 0.39), 0.02);
  ASSERT_TRUE(v.has_value());
  EXPECT_NE(v->find("ratio 0.39"), std::string::npos) << *v;
}

TEST(Complementarity, APullingRecordAndAWrongNormalForceFire) {
  EXPECT_FALSE(complementarity_violation(record(1.5, 0.01)).has_value());
  EXPECT_TRUE(complementarity_violation(record(-1e-3, 0.0)).has_value());
  // A pulling record with friction breaks Coulomb as well: its cone is empty.
  EXPECT_TRUE(coulomb_violation(record(-1.0, 0.01), 0.3).has_value());
  RodContact stale = record(1.0, 0.0);
  stale.normal_force = 0.8;  // a first pass's normal force left beside the summed force
  EXPECT_TRUE(complementarity_violation(stale).has_value());
}

TEST(NonFinite, FiresOnANaNPositionOrForce) {
  StraightRod r(Eigen::Vector3d::Zero());
  EXPECT_FALSE(non_finite(r.state, {record(1.0, 0.0)}).has_value());
  RodContact bad = record(1.0, 0.0);
  bad.force.x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(non_finite(r.state, {bad}).has_value());
  r.state.position[4].z() = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(non_finite(r.state, {}).has_value());
}

TEST(RandomInputs, StayWithinTheirBoundsAndRepeatFromTheSeed) {
  Random a(42), b(42);
  const InputRanges ranges;
  const std::vector<InputRow> rows = random_inputs(a, 30.0, ranges);
  const std::vector<InputRow> again = random_inputs(b, 30.0, ranges);
  ASSERT_EQ(rows.size(), again.size());
  int stalls = 0, retractions = 0, reversals = 0;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    EXPECT_EQ(rows[i].t, again[i].t);
    EXPECT_EQ(rows[i].field, again[i].field);
    EXPECT_LE(rows[i].field.norm(), ranges.max_field * (1 + 1e-15));
    EXPECT_GE(rows[i].insertion_speed, ranges.min_speed);
    EXPECT_LE(rows[i].insertion_speed, ranges.max_speed);
    if (i > 0) {
      const double gap = rows[i].t - rows[i - 1].t;
      EXPECT_GT(gap, 0.0);
      if (gap < 0.02) {
        ++reversals;
        EXPECT_LT(rows[i].insertion_speed * rows[i - 1].insertion_speed, 0.0);
      } else {
        EXPECT_LE(gap, ranges.max_spacing);
      }
    }
    stalls += rows[i].insertion_speed == 0.0 ? 1 : 0;
    retractions += rows[i].insertion_speed < 0.0 ? 1 : 0;
  }
  EXPECT_GE(rows.back().t, 30.0);
  // About 50 rows over 30 s: stalls, retractions and reversals all occur.
  EXPECT_GT(stalls, 0);
  EXPECT_GT(retractions, 0);
  EXPECT_GT(reversals, 0);
}

}  // namespace
}  // namespace mcrsim::soak
