#pragma once
// The operator's commands as the ROS bridge receives them: checks of a field command and an insertion speed, and
// the gamepad mapping (a DualShock 4 as the Linux joystick driver reports it through joy_node: the left stick turns
// the field, R2 inserts and L2 retracts, each trigger's travel scaling the speed).
#include <Eigen/Core>
#include <string>
#include <vector>

namespace mcrsim::ros_bridge {

// The largest commands accepted, the limits of an inputs file (so that every applied command replays).
inline constexpr double max_field_command = 1.0;    // T
inline constexpr double max_insertion_speed = 1.0;  // m/s

// Empty when `b` (T) is an acceptable desired field, else why not.
std::string check_field_command(const Eigen::Vector3d& b);
// Empty when `v` (m/s) is an acceptable insertion speed, else why not.
std::string check_insertion_speed(double v);

// Axis numbers of sensor_msgs/Joy and what they do. The defaults are a DualShock 4 on the Linux hid-sony
// driver: axes 0/1 the left stick (left +1, up +1), 2 L2 and 5 R2 (+1 released, -1 fully pressed).
struct JoyMapping {
  int field_axis_up = 1;                                      // stick forward: the field turns towards `up_direction`
  int field_axis_left = 0;                                    // stick left: the field turns towards `left_direction`
  int insert_axis = 5;                                        // R2
  int retract_axis = 2;                                       // L2
  Eigen::Vector3d up_direction = Eigen::Vector3d::UnitX();    // world, unit
  Eigen::Vector3d left_direction = Eigen::Vector3d::UnitY();  // world, unit, orthogonal to up_direction
  double field_magnitude = 0.02;                              // T
  double max_speed = 0.01;                                    // m/s at a fully pressed trigger
  double deadzone = 0.3;  // stick deflection below which the field keeps its direction
};

// Empty when the mapping is usable, else the name of the parameter at fault and what was expected.
std::string check_joy_mapping(const JoyMapping& mapping);

// Turns Joy messages into the desired field and the insertion speed. The field has the mapping's magnitude and
// the stick's direction in the plane of up_direction and left_direction; released, the stick leaves the field
// where it was. The speed is max_speed times (R2 travel - L2 travel).
class JoyTeleop {
 public:
  JoyTeleop(const JoyMapping& mapping, const Eigen::Vector3d& initial_field);

  // Reads one message's axes; returns empty when they were used, else why the message was ignored (too few
  // axes, a value that is not finite or outside [-1, 1]); an ignored message changes nothing.
  std::string update(const std::vector<float>& axes);
  const Eigen::Vector3d& field() const { return field_; }
  double speed() const { return speed_; }
  const JoyMapping& mapping() const { return mapping_; }

 private:
  // Travel of a trigger in [0, 1]. joy_node reports an axis as 0 until it first moves, which for a trigger
  // would read as half pressed, so a trigger counts as released until it has reported another value.
  double travel(float value, bool& moved) const;

  JoyMapping mapping_;
  Eigen::Vector3d field_;
  double speed_ = 0.0;
  bool insert_moved_ = false, retract_moved_ = false;
};

}  // namespace mcrsim::ros_bridge
