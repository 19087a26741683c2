#pragma once
// A session's snapshot as ROS messages: the tip pose, the instrument's shape, the field, the currents, the
// advancer and the contact force, and the RViz markers of the paper's Fig. 1 (anatomy, instrument, magnets, field
// arrows on a grid through p0, the desired field, the coils). Every pose and point is in the frame `world`, SI.
// C++17 (see session.hpp).
#include <geometry_msgs/PoseStamped.h>
#include <geometry_msgs/TransformStamped.h>
#include <geometry_msgs/Vector3Stamped.h>
#include <nav_msgs/Path.h>
#include <std_msgs/Float64.h>
#include <std_msgs/Float64MultiArray.h>
#include <visualization_msgs/MarkerArray.h>

#include "session.hpp"

namespace mcrsim::ros_bridge {

inline constexpr const char* world_frame = "world";

geometry_msgs::Pose pose_message(const Eigen::Vector3d& p, const Eigen::Quaterniond& q);
geometry_msgs::PoseStamped tip_pose_message(const Snapshot& s, const ros::Time& stamp);
nav_msgs::Path shape_message(const Snapshot& s, const ros::Time& stamp);
// The field the eMNS makes at p0 (T), after the last command.
geometry_msgs::Vector3Stamped field_message(const Snapshot& s, const ros::Time& stamp);
// Coil currents (A), one per coil.
std_msgs::Float64MultiArray currents_message(const Snapshot& s);
// [t (s, simulated), inserted length (m), advancer force (N, + pushes in), insertion speed (m/s)].
std_msgs::Float64MultiArray advancer_message(const Snapshot& s);
// Sum of the contact forces' magnitudes on the instrument, N.
std_msgs::Float64 contact_force_message(const Snapshot& s);
geometry_msgs::TransformStamped transform_message(const Placement& pose, const std::string& child,
                                                  const ros::Time& stamp);

// Markers that do not move: the anatomy (every triangle of the environment) and the coils of a coil system.
visualization_msgs::MarkerArray static_markers(const SceneView& view, const ros::Time& stamp);
// Markers of the current state: the instrument as a tube, its magnets, the field arrows, the desired field at p0.
// The grid's spacing sizes the arrows.
visualization_msgs::MarkerArray state_markers(const Snapshot& s, const FieldGrid& grid, const ros::Time& stamp);

}  // namespace mcrsim::ros_bridge
