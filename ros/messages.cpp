#include "messages.hpp"

#include <algorithm>
#include <cmath>

namespace mcrsim::ros_bridge {

namespace {

geometry_msgs::Point point(const Eigen::Vector3d& p) {
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
  return out;
}

std_msgs::ColorRGBA color(float r, float g, float b, float a = 1.0f) {
  std_msgs::ColorRGBA c;
  c.r = r;
  c.g = g;
  c.b = b;
  c.a = a;
  return c;
}

visualization_msgs::Marker marker(const std::string& ns, int id, int type, const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = world_frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.type = type;
  m.action = visualization_msgs::Marker::ADD;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color = color(1, 1, 1);
  return m;
}

std_msgs::Float64MultiArray array(const std::string& label, std::vector<double> data) {
  std_msgs::Float64MultiArray out;
  out.layout.dim.resize(1);
  out.layout.dim[0].label = label;
  out.layout.dim[0].size = static_cast<std::uint32_t>(data.size());
  out.layout.dim[0].stride = static_cast<std::uint32_t>(data.size());
  out.data = std::move(data);
  return out;
}

// A marker cylinder's axis is its local z; the instrument's tangent is the node frame's local x.
Eigen::Quaterniond z_to_x() { return Eigen::Quaterniond(Eigen::AngleAxisd(0.5 * M_PI, Eigen::Vector3d::UnitY())); }

}  // namespace

geometry_msgs::Pose pose_message(const Eigen::Vector3d& p, const Eigen::Quaterniond& q) {
  geometry_msgs::Pose out;
  out.position = point(p);
  out.orientation.x = q.x();
  out.orientation.y = q.y();
  out.orientation.z = q.z();
  out.orientation.w = q.w();
  return out;
}

geometry_msgs::PoseStamped tip_pose_message(const Snapshot& s, const ros::Time& stamp) {
  geometry_msgs::PoseStamped out;
  out.header.frame_id = world_frame;
  out.header.stamp = stamp;
  out.pose = pose_message(s.positions.back(), s.orientations.back());
  return out;
}

nav_msgs::Path shape_message(const Snapshot& s, const ros::Time& stamp) {
  nav_msgs::Path out;
  out.header.frame_id = world_frame;
  out.header.stamp = stamp;
  out.poses.resize(s.positions.size());
  for (std::size_t i = 0; i < out.poses.size(); ++i) {
    out.poses[i].header = out.header;
    out.poses[i].pose = pose_message(s.positions[i], s.orientations[i]);
  }
  return out;
}

geometry_msgs::Vector3Stamped field_message(const Snapshot& s, const ros::Time& stamp) {
  geometry_msgs::Vector3Stamped out;
  out.header.frame_id = world_frame;
  out.header.stamp = stamp;
  out.vector.x = s.field_at_p0.x();
  out.vector.y = s.field_at_p0.y();
  out.vector.z = s.field_at_p0.z();
  return out;
}

std_msgs::Float64MultiArray currents_message(const Snapshot& s) {
  return array("coil", std::vector<double>(s.currents.data(), s.currents.data() + s.currents.size()));
}

std_msgs::Float64MultiArray advancer_message(const Snapshot& s) {
  return array("t,inserted_length,advancer_force,insertion_speed",
               {s.time, s.inserted_length, s.advancer_force, s.insertion_speed});
}

std_msgs::Float64 contact_force_message(const Snapshot& s) {
  std_msgs::Float64 out;
  out.data = s.contact_force;
  return out;
}

geometry_msgs::TransformStamped transform_message(const Placement& pose, const std::string& child,
                                                  const ros::Time& stamp) {
  geometry_msgs::TransformStamped out;
  out.header.frame_id = world_frame;
  out.header.stamp = stamp;
  out.child_frame_id = child;
  out.transform.translation.x = pose.position.x();
  out.transform.translation.y = pose.position.y();
  out.transform.translation.z = pose.position.z();
  out.transform.rotation.x = pose.orientation.x();
  out.transform.rotation.y = pose.orientation.y();
  out.transform.rotation.z = pose.orientation.z();
  out.transform.rotation.w = pose.orientation.w();
  return out;
}

visualization_msgs::MarkerArray static_markers(const SceneView& view, const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  if (!view.triangles.empty()) {
    visualization_msgs::Marker m = marker("anatomy", 0, visualization_msgs::Marker::TRIANGLE_LIST, stamp);
    m.color = color(0.85f, 0.5f, 0.5f, 0.25f);
    m.points.reserve(3 * view.triangles.size());
    for (const Eigen::Vector3i& t : view.triangles) {
      for (int k = 0; k < 3; ++k) m.points.push_back(point(view.vertices[static_cast<std::size_t>(t[k])]));
    }
    out.markers.push_back(std::move(m));
  }
  int id = 0;
  for (const SceneView::Coil& c : view.coils) {
    visualization_msgs::Marker m = marker("coils", id++, visualization_msgs::Marker::CYLINDER, stamp);
    m.pose = pose_message(c.center, Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), c.axis));
    m.scale.x = m.scale.y = 2.0 * c.radius;
    m.scale.z = std::max(c.length, 0.1 * c.radius);
    m.color = color(0.8f, 0.5f, 0.2f, 0.5f);
    out.markers.push_back(std::move(m));
  }
  return out;
}

visualization_msgs::MarkerArray state_markers(const Snapshot& s, const FieldGrid& grid, const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;

  // 1. The instrument: a line of the outer diameter through every node.
  visualization_msgs::Marker tube = marker("instrument", 0, visualization_msgs::Marker::LINE_STRIP, stamp);
  tube.scale.x = s.outer_diameter;
  tube.color = color(0.3f, 0.55f, 1.0f);
  for (const Eigen::Vector3d& p : s.positions) tube.points.push_back(point(p));
  out.markers.push_back(std::move(tube));

  // 2. The magnets, as cylinders along the tangent.
  int id = 0;
  for (const MagnetShape& magnet : s.magnets) {
    visualization_msgs::Marker m = marker("magnets", id++, visualization_msgs::Marker::CYLINDER, stamp);
    m.pose = pose_message(magnet.pose.position, magnet.pose.orientation * z_to_x());
    m.scale.x = m.scale.y = magnet.diameter;
    m.scale.z = magnet.length;
    m.color = color(0.9f, 0.25f, 0.2f);
    out.markers.push_back(std::move(m));
  }

  // 3. The field of the eMNS on the grid through p0.
  const double spacing = grid.points > 1 ? grid.size / (grid.points - 1) : grid.size;
  id = 0;
  for (const auto& [p, b] : s.field_grid) {
    visualization_msgs::Marker m = marker("field", id++, visualization_msgs::Marker::ARROW, stamp);
    m.points = {point(p), point(p + grid.arrow_scale * b)};
    m.scale.x = 0.06 * spacing;  // shaft diameter
    m.scale.y = 0.14 * spacing;  // head diameter
    m.scale.z = 0.0;             // RViz's default head length
    m.color = color(0.1f, 0.8f, 0.3f, 0.9f);
    out.markers.push_back(std::move(m));
  }

  // 4. The desired field (the operator's command) at p0.
  visualization_msgs::Marker desired = marker("desired_field", 0, visualization_msgs::Marker::ARROW, stamp);
  desired.points = {point(s.p0), point(s.p0 + 2.0 * grid.arrow_scale * s.desired_field)};
  desired.scale.x = 0.1 * spacing;
  desired.scale.y = 0.22 * spacing;
  desired.color = color(1.0f, 0.8f, 0.1f);
  out.markers.push_back(std::move(desired));
  return out;
}

}  // namespace mcrsim::ros_bridge
