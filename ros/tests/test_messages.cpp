// A session's state as ROS messages (C++17, as the node): the messages carry the simulation's own numbers, in the
// world frame; the markers show the anatomy, the instrument, its magnets and the field on the grid through p0.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "temp_folder.hpp"
#include "messages.hpp"
#include "session.hpp"

namespace mcrsim::ros_bridge {
namespace {

class Messages : public ::testing::Test {
 protected:
  Messages()
      : session(std::filesystem::path(MCRSIM_SOURCE_DIR) / "scenes" / "planar_calibration.yaml",
                test::fresh_folder("ros_messages")) {
    for (int k = 0; k < 10; ++k) session.step({0.0, 0.02, 0.0}, 0.01);
    grid.points = 5;
    grid.arrow_scale = 2.0;
    snapshot = session.snapshot(grid);
  }
  Session session;
  FieldGrid grid;
  Snapshot snapshot;
};

TEST_F(Messages, PoseShapeFieldAndAdvancerAreTheState) {
  const ros::Time stamp(12, 5);
  const geometry_msgs::PoseStamped tip = tip_pose_message(snapshot, stamp);
  EXPECT_EQ(tip.header.frame_id, "world");
  EXPECT_EQ(tip.header.stamp, stamp);
  EXPECT_EQ(tip.pose.position.x, snapshot.positions.back().x());
  EXPECT_EQ(tip.pose.position.y, snapshot.positions.back().y());
  EXPECT_EQ(tip.pose.orientation.w, snapshot.orientations.back().w());
  EXPECT_GT(tip.pose.position.y, 0.0);  // the field across the instrument has begun to turn it
  const nav_msgs::Path shape = shape_message(snapshot, stamp);
  ASSERT_EQ(shape.poses.size(), snapshot.positions.size());
  EXPECT_GT(shape.poses.size(), 50u);
  EXPECT_EQ(shape.poses[3].pose.position.z, snapshot.positions[3].z());
  const geometry_msgs::Vector3Stamped field = field_message(snapshot, stamp);
  EXPECT_EQ(field.vector.y, 0.02);  // an ideal field: the command, everywhere
  EXPECT_EQ(field.vector.x, 0.0);
  const std_msgs::Float64MultiArray advancer = advancer_message(snapshot);
  ASSERT_EQ(advancer.data.size(), 4u);
  EXPECT_EQ(advancer.data[0], session.time());
  EXPECT_NEAR(advancer.data[1], 0.02 + 10 * 0.02 * 0.01, 1e-12);  // 2 cm inserted at the start, then v t
  EXPECT_EQ(advancer.data[3], 0.01);
  EXPECT_TRUE(currents_message(snapshot).data.empty());  // an ideal field has no coils
}

TEST_F(Messages, MarkersShowTheAnatomyTheInstrumentTheMagnetsAndTheField) {
  const SceneView view = session.scene_view();
  const visualization_msgs::MarkerArray fixed = static_markers(view, ros::Time(1, 0));
  ASSERT_EQ(fixed.markers.size(), 1u);  // the phantom; an ideal field has no coils
  EXPECT_EQ(fixed.markers[0].ns, "anatomy");
  EXPECT_GT(view.triangles.size(), 100u);
  EXPECT_EQ(fixed.markers[0].points.size(), 3 * view.triangles.size());

  const visualization_msgs::MarkerArray state = state_markers(snapshot, grid, ros::Time(1, 0));
  int arrows = 0, magnets = 0, tubes = 0;
  for (const visualization_msgs::Marker& m : state.markers) {
    EXPECT_EQ(m.header.frame_id, "world");
    if (m.ns == "instrument") {
      ++tubes;
      EXPECT_EQ(m.points.size(), snapshot.positions.size());
      EXPECT_EQ(m.scale.x, 1.0e-3);  // the validation instrument's outer diameter
    }
    if (m.ns == "magnets") ++magnets;
    if (m.ns != "field") continue;
    ++arrows;
    ASSERT_EQ(m.points.size(), 2u);
    // An ideal field: every arrow is arrow_scale times the commanded field.
    EXPECT_NEAR(m.points[1].x - m.points[0].x, 0.0, 1e-15);
    EXPECT_NEAR(m.points[1].y - m.points[0].y, 2.0 * 0.02, 1e-15);
  }
  EXPECT_EQ(tubes, 1);
  EXPECT_EQ(arrows, 25);
  EXPECT_EQ(magnets, 3);  // the validation instrument's three ring magnets
}

TEST_F(Messages, TheGridIsCentredOnP0InTheChosenPlane) {
  ASSERT_EQ(snapshot.field_grid.size(), 25u);
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (const auto& [p, b] : snapshot.field_grid) {
    mean += p / 25.0;
    EXPECT_NEAR((p - snapshot.p0).z(), 0.0, 1e-15);  // the x-y plane of the default mapping
  }
  EXPECT_NEAR((mean - snapshot.p0).norm(), 0.0, 1e-15);
  EXPECT_NEAR((snapshot.field_grid.front().first - snapshot.field_grid.back().first).norm(), grid.size * std::sqrt(2.0),
              1e-15);
}

// A coil system: the currents are published, the coils drawn, and the arrows show the field of those currents,
// which at p0 is the commanded field (the currents are solved there) and elsewhere is not uniform.
TEST(CoilMessages, CurrentsCoilsAndTheNonUniformField) {
  const std::filesystem::path scene = test::temp_file("ros_coils.yaml");
  std::ofstream(scene)
      << "name: coils\n"
         "emns: {type: coils, system: default, field: [0.0, 0.01, 0.0]}\n"
         "instrument:\n"
         "  base: {position: [-0.03, 0, 0], orientation: [0, 0, 0, 1]}\n"
         "  segments: [{length: 0.03, outer_diameter: 1.0e-3, inner_diameter: 0.8e-3, young_modulus: 40e6, "
         "poisson_ratio: 0.45, density: 1100, elements: 6}]\n"
         "  magnets: [{at: 0.0, length: 4e-3, outer_diameter: 1.33e-3, inner_diameter: 0.86e-3, remanence: 1.45}]\n";
  Session session(scene, test::fresh_folder("ros_coils_out"));
  session.step({0.0, 0.01, 0.0}, 0.0);
  FieldGrid grid;
  grid.size = 0.08;
  const Snapshot snapshot = session.snapshot(grid);
  const std_msgs::Float64MultiArray currents = currents_message(snapshot);
  ASSERT_EQ(currents.data.size(), 3u);  // the default system's three coils
  EXPECT_GT(Eigen::Map<const Eigen::Vector3d>(currents.data.data()).norm(), 0.0);
  EXPECT_NEAR((snapshot.field_at_p0 - Eigen::Vector3d(0.0, 0.01, 0.0)).norm(), 0.0, 1e-9);
  const SceneView view = session.scene_view();
  const visualization_msgs::MarkerArray fixed = static_markers(view, ros::Time(1, 0));
  ASSERT_EQ(fixed.markers.size(), 3u);  // no environment; three coils
  for (const visualization_msgs::Marker& m : fixed.markers) EXPECT_EQ(m.ns, "coils");
  // The corner arrows differ from the centre's: the field of real coils varies over 8 cm.
  const Eigen::Vector3d corner = snapshot.field_grid.front().second;
  EXPECT_GT((corner - snapshot.field_at_p0).norm(), 1e-4);
}

}  // namespace
}  // namespace mcrsim::ros_bridge
