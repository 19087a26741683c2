// The bridge's command checks, the DualShock 4 mapping and the ROS arguments.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "bridge.hpp"
#include "teleop.hpp"

namespace mcrsim::ros_bridge {
namespace {

constexpr double nan = std::numeric_limits<double>::quiet_NaN();
constexpr double inf = std::numeric_limits<double>::infinity();

TEST(Commands, FiniteFieldsAndSpeedsWithinTheInputsLimitsAreAccepted) {
  EXPECT_EQ(check_field_command({0.0, 0.02, 0.0}), "");
  EXPECT_EQ(check_field_command({0.0, 0.0, 0.0}), "");
  EXPECT_NE(check_field_command({nan, 0.0, 0.0}).find("finite"), std::string::npos);
  EXPECT_NE(check_field_command({0.0, inf, 0.0}).find("finite"), std::string::npos);
  EXPECT_NE(check_field_command({0.0, 0.8, 0.8}).find("below 1 T"), std::string::npos);
  EXPECT_EQ(check_insertion_speed(-0.01), "");
  EXPECT_NE(check_insertion_speed(nan).find("finite"), std::string::npos);
  EXPECT_NE(check_insertion_speed(10.0).find("m/s"), std::string::npos);
}

std::vector<float> axes(float lx, float ly, float l2, float r2) { return {lx, ly, l2, 0.0f, 0.0f, r2, 0.0f, 0.0f}; }

TEST(Joy, TheLeftStickTurnsTheFieldInThePlaneOfTheMapping) {
  JoyMapping m;
  JoyTeleop joy(m, {0.0, 0.0, 0.01});
  ASSERT_EQ(joy.update(axes(0.0f, 1.0f, 1.0f, 1.0f)), "");
  EXPECT_EQ(joy.field(), m.field_magnitude * m.up_direction);
  ASSERT_EQ(joy.update(axes(1.0f, 0.0f, 1.0f, 1.0f)), "");
  EXPECT_EQ(joy.field(), m.field_magnitude * m.left_direction);
  ASSERT_EQ(joy.update(axes(-0.5f, -0.5f, 1.0f, 1.0f)), "");  // back right, 45 degrees
  EXPECT_NEAR(joy.field().x(), -m.field_magnitude / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(joy.field().y(), -m.field_magnitude / std::sqrt(2.0), 1e-15);
  EXPECT_NEAR(joy.field().norm(), m.field_magnitude, 1e-15);
  // Released (inside the dead zone), the stick leaves the field where it was.
  const Eigen::Vector3d held = joy.field();
  ASSERT_EQ(joy.update(axes(0.1f, -0.1f, 1.0f, 1.0f)), "");
  EXPECT_EQ(joy.field(), held);
}

TEST(Joy, TheStickStartsFromTheInitialFieldAndAConfiguredPlane) {
  JoyMapping m;
  m.up_direction = Eigen::Vector3d::UnitZ();
  m.left_direction = -Eigen::Vector3d::UnitX();
  m.field_magnitude = 0.015;
  ASSERT_EQ(check_joy_mapping(m), "");
  JoyTeleop joy(m, {0.0, 0.0, 0.01});
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, 1.0f, 1.0f)), "");
  EXPECT_EQ(joy.field(), Eigen::Vector3d(0.0, 0.0, 0.01));
  ASSERT_EQ(joy.update(axes(1.0f, 0.0f, 1.0f, 1.0f)), "");
  EXPECT_EQ(joy.field(), Eigen::Vector3d(-0.015, 0.0, 0.0));
}

TEST(Joy, TriggersInsertAndRetractInProportionToTheirTravel) {
  JoyMapping m;
  JoyTeleop joy(m, Eigen::Vector3d::Zero());
  // joy_node reports an untouched trigger as 0: released, not half pressed.
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, 0.0f, 0.0f)), "");
  EXPECT_EQ(joy.speed(), 0.0);
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, 1.0f, -1.0f)), "");  // R2 fully pressed
  EXPECT_DOUBLE_EQ(joy.speed(), m.max_speed);
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, 1.0f, 0.0f)), "");  // R2 half way, now that it has moved
  EXPECT_DOUBLE_EQ(joy.speed(), 0.5 * m.max_speed);
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, -1.0f, 1.0f)), "");  // L2 fully pressed
  EXPECT_DOUBLE_EQ(joy.speed(), -m.max_speed);
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, -1.0f, -1.0f)), "");  // both
  EXPECT_DOUBLE_EQ(joy.speed(), 0.0);
}

TEST(Joy, MalformedMessagesAreIgnoredAndChangeNothing) {
  JoyMapping m;
  JoyTeleop joy(m, {0.01, 0.0, 0.0});
  ASSERT_EQ(joy.update(axes(0.0f, 0.0f, 1.0f, -1.0f)), "");
  EXPECT_NE(joy.update({0.0f, 1.0f}).find("at least 6 axes"), std::string::npos);
  EXPECT_NE(joy.update(axes(0.0f, std::numeric_limits<float>::quiet_NaN(), 1.0f, 1.0f)).find("axis 1"),
            std::string::npos);
  EXPECT_NE(joy.update(axes(0.0f, 3.0f, 1.0f, 1.0f)).find("[-1, 1]"), std::string::npos);
  EXPECT_EQ(joy.field(), Eigen::Vector3d(0.01, 0.0, 0.0));
  EXPECT_DOUBLE_EQ(joy.speed(), m.max_speed);
}

TEST(Joy, MappingsAreChecked) {
  JoyMapping m;
  m.left_direction = Eigen::Vector3d(1.0, 1.0, 0.0).normalized();
  EXPECT_NE(check_joy_mapping(m).find("orthogonal"), std::string::npos);
  m = JoyMapping{};
  m.insert_axis = -1;
  EXPECT_NE(check_joy_mapping(m).find("joy/insert_axis"), std::string::npos);
  m = JoyMapping{};
  m.field_magnitude = 20.0;  // millitesla for tesla
  EXPECT_NE(check_joy_mapping(m).find("joy/field_magnitude"), std::string::npos);
}

TEST(Arguments, RosRemappingsAreSplitFromTheRest) {
  std::vector<std::string> rest;
  const auto remaps = ros_remappings({"__name:=sim", "joy:=/gamepad", "--verbose", ":=x"}, rest);
  EXPECT_EQ(remaps.at("__name"), "sim");
  EXPECT_EQ(remaps.at("joy"), "/gamepad");
  EXPECT_EQ(rest, (std::vector<std::string>{"--verbose", ":=x"}));
}

}  // namespace
}  // namespace mcrsim::ros_bridge
