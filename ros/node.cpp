// The ROS node of `mcrsim ros`. C++17: Debian's ROS 1 message headers do not compile as C++20 (session.hpp).
#include "bridge.hpp"

#include <ros/ros.h>
#include <sensor_msgs/Joy.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <optional>
#include <thread>

#include <fmt/format.h>

#include "mcrsim/core/error.hpp"
#include "messages.hpp"
#include "session.hpp"
#include "teleop.hpp"

namespace mcrsim::ros_bridge {

std::map<std::string, std::string> ros_remappings(const std::vector<std::string>& args,
                                                  std::vector<std::string>& rest) {
  std::map<std::string, std::string> out;
  for (const std::string& a : args) {
    const auto split = a.find(":=");
    if (split == std::string::npos || split == 0) {
      rest.push_back(a);
    } else {
      out[a.substr(0, split)] = a.substr(split + 2);
    }
  }
  return out;
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::duration d) { return std::chrono::duration<double>(d).count(); }

Eigen::Vector3d vector_param(const ros::NodeHandle& nh, const std::string& name, const Eigen::Vector3d& fallback) {
  std::vector<double> v;
  if (!nh.getParam(name, v)) return fallback;
  if (v.size() != 3) throw InputError("ROS parameter", "~" + name, "expected a list of three numbers [x, y, z]");
  return {v[0], v[1], v[2]};
}

JoyMapping read_joy_mapping(const ros::NodeHandle& nh) {
  JoyMapping m;
  nh.param("joy/field_axis_up", m.field_axis_up, m.field_axis_up);
  nh.param("joy/field_axis_left", m.field_axis_left, m.field_axis_left);
  nh.param("joy/insert_axis", m.insert_axis, m.insert_axis);
  nh.param("joy/retract_axis", m.retract_axis, m.retract_axis);
  m.up_direction = vector_param(nh, "joy/up_direction", m.up_direction);
  m.left_direction = vector_param(nh, "joy/left_direction", m.left_direction);
  nh.param("joy/field_magnitude", m.field_magnitude, m.field_magnitude);
  nh.param("joy/max_speed", m.max_speed, m.max_speed);
  nh.param("joy/deadzone", m.deadzone, m.deadzone);
  if (const std::string why = check_joy_mapping(m); !why.empty()) {
    const auto colon = why.find(':');
    throw InputError("ROS parameter", "~" + why.substr(0, colon), why.substr(colon + 2));
  }
  return m;
}

class BridgeNode {
 public:
  explicit BridgeNode(const BridgeOptions& options)
      : options_(options), nh_(), pnh_("~"), mapping_(read_joy_mapping(pnh_)) {
    session_ = std::make_unique<Session>(options_.scene, options_.out);
    pnh_.param("field_grid/size", grid_.size, grid_.size);
    pnh_.param("field_grid/points", grid_.points, grid_.points);
    pnh_.param("field_grid/arrow_scale", grid_.arrow_scale, grid_.arrow_scale);
    if (!(grid_.size > 0.0 && grid_.size < 10.0))
      throw InputError("ROS parameter", "~field_grid/size", "expected an edge length in metres, 0 .. 10");
    if (grid_.points < 1 || grid_.points > 50)
      throw InputError("ROS parameter", "~field_grid/points", "expected 1 .. 50 arrows per edge");
    if (!(grid_.arrow_scale > 0.0 && grid_.arrow_scale < 1e3))
      throw InputError("ROS parameter", "~field_grid/arrow_scale", "expected metres of arrow per tesla, 0 .. 1000");
    grid_.u = mapping_.up_direction;
    grid_.v = mapping_.left_direction;
    reset_commands();

    tip_pub_ = pnh_.advertise<geometry_msgs::PoseStamped>("tip_pose", 10);
    shape_pub_ = pnh_.advertise<nav_msgs::Path>("shape", 10);
    marker_pub_ = pnh_.advertise<visualization_msgs::MarkerArray>(
        "markers", 10, [this](const ros::SingleSubscriberPublisher& p) { p.publish(static_markers_); });
    field_pub_ = pnh_.advertise<geometry_msgs::Vector3Stamped>("field", 10);
    currents_pub_ = pnh_.advertise<std_msgs::Float64MultiArray>("currents", 10);
    advancer_pub_ = pnh_.advertise<std_msgs::Float64MultiArray>("advancer", 10);
    contact_pub_ = pnh_.advertise<std_msgs::Float64>("contact_force", 10);
    subs_.push_back(pnh_.subscribe("field_command", 10, &BridgeNode::on_field, this));
    subs_.push_back(pnh_.subscribe("insertion_speed", 10, &BridgeNode::on_speed, this));
    subs_.push_back(nh_.subscribe("joy", 10, &BridgeNode::on_joy, this));
    services_.push_back(pnh_.advertiseService("reset", &BridgeNode::on_reset, this));
    services_.push_back(pnh_.advertiseService("pause", &BridgeNode::on_pause, this));
    session_changed();
  }

  int spin() {
    const double dt = session_->time_step();
    const double period = 1.0 / options_.rate;
    const long max_steps = options_.duration > 0.0 ? std::lround(options_.duration / dt) : -1;
    const Clock::time_point start = Clock::now();
    session_start_ = start;
    Clock::time_point next_publish = start;
    std::string error;
    re_anchor();
    while (ros::ok()) {
      ros::spinOnce();
      if (!session_) break;  // a reset failed (failed_ says why)
      Clock::time_point now = Clock::now();
      // 1. The steps that are due: simulated time since the anchor catches up with wall time since the anchor.
      try {
        while (!paused_ && ros::ok() && session_ &&
               session_->time() - sim_anchor_ + dt <= seconds(now - wall_anchor_) + 1e-9) {
          if (max_steps >= 0 && session_->steps() >= max_steps) break;
          step();
          ros::spinOnce();  // commands that arrived during the step apply at the next boundary
          now = Clock::now();
        }
      } catch (const SimulationError& e) {
        error = e.what();
        ROS_ERROR("mcrsim: the simulation stopped: %s", e.what());
        break;
      }
      if (!session_) break;
      if (max_steps >= 0 && session_->steps() >= max_steps) break;
      // Behind by more than a quarter second: the machine cannot keep real time; go on from here.
      const double lag = seconds(now - wall_anchor_) - (session_->time() - sim_anchor_);
      if (!paused_ && lag > 0.25) {
        ROS_WARN_THROTTLE(5.0, "mcrsim: the simulation runs slower than real time (%.2f s behind)", lag);
        re_anchor();
      }
      // 2. Publishing at the rate.
      if (now >= next_publish) {
        publish();
        next_publish += std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(period));
        if (next_publish < now) next_publish = now;
      }
      // 3. Sleep until the next step or publication.
      const Clock::time_point next_step =
          wall_anchor_ + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(session_->time() - sim_anchor_ + dt));
      const Clock::time_point wake = paused_ ? next_publish : std::min(next_step, next_publish);
      const Clock::time_point limit = Clock::now() + std::chrono::milliseconds(5);  // callbacks stay responsive
      std::this_thread::sleep_until(std::min(wake, limit));
    }
    // Wall time while running (pauses left out), for the real-time factor.
    if (paused_) {
      paused_for_ += seconds(Clock::now() - paused_since_);
      paused_ = false;
    }
    const double total = seconds(Clock::now() - start);
    const double wall = total - paused_for_;
    if (!failed_.empty()) return 2;  // a reset could not start a session: nothing left to finish
    session_->finish(session_wall(), error);
    report(wall, total);
    return error.empty() ? 0 : 3;
  }

 private:
  void reset_commands() {
    field_ = session_->initial_field();
    speed_ = 0.0;
    joy_ = std::make_unique<JoyTeleop>(mapping_, field_);
  }

  void session_changed() {
    const SceneView view = session_->scene_view();
    const ros::Time now = ros::Time::now();
    static_markers_ = static_markers(view, now);
    marker_pub_.publish(static_markers_);
    statics_.sendTransform(std::vector<geometry_msgs::TransformStamped>{
        transform_message(view.emns, "emns", now), transform_message(view.instrument_base, "instrument_base", now)});
  }

  // Wall time of the current session while running (pauses left out), s.
  double session_wall() const {
    const double paused_now = paused_ ? seconds(Clock::now() - paused_since_) : 0.0;
    return seconds(Clock::now() - session_start_) - (paused_for_ - session_paused_from_) - paused_now;
  }

  void re_anchor() {
    wall_anchor_ = Clock::now();
    sim_anchor_ = session_->time();
  }

  void step() {
    const Clock::time_point t0 = Clock::now();
    session_->step(field_, speed_);
    compute_ += seconds(Clock::now() - t0);
    simulated_ += session_->time_step();
    ++steps_;
  }

  void publish() {
    const ros::Time stamp = ros::Time::now();
    const Snapshot s = session_->snapshot(grid_);
    tip_pub_.publish(tip_pose_message(s, stamp));
    shape_pub_.publish(shape_message(s, stamp));
    marker_pub_.publish(state_markers(s, grid_, stamp));
    field_pub_.publish(field_message(s, stamp));
    if (s.currents.size() > 0) currents_pub_.publish(currents_message(s));
    advancer_pub_.publish(advancer_message(s));
    contact_pub_.publish(contact_force_message(s));
    broadcaster_.sendTransform(transform_message({s.positions.back(), s.orientations.back()}, "tip", stamp));
    ++publications_;
  }

  void on_field(const geometry_msgs::Vector3& msg) {
    const Eigen::Vector3d b(msg.x, msg.y, msg.z);
    if (const std::string why = check_field_command(b); !why.empty()) {
      ROS_WARN("mcrsim: ignored a field_command: expected %s", why.c_str());
      return;
    }
    field_ = b;
  }

  void on_speed(const std_msgs::Float64& msg) {
    if (const std::string why = check_insertion_speed(msg.data); !why.empty()) {
      ROS_WARN("mcrsim: ignored an insertion_speed: expected %s", why.c_str());
      return;
    }
    speed_ = msg.data;
  }

  void on_joy(const sensor_msgs::Joy& msg) {
    if (const std::string why = joy_->update(msg.axes); !why.empty()) {
      ROS_WARN("mcrsim: ignored a joy message: expected %s", why.c_str());
      return;
    }
    field_ = joy_->field();
    speed_ = joy_->speed();
  }

  bool on_reset(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    // The scene is checked first, so that a file broken since the start leaves the running session alone; the
    // old session then writes its summary and closes its files before the new one opens them again.
    try {
      check_scene(options_.scene);
    } catch (const InputError& e) {
      res.success = false;
      res.message = e.what();
      return true;
    }
    session_->finish(session_wall(), "");
    session_.reset();
    try {
      session_ = std::make_unique<Session>(options_.scene, options_.out);
    } catch (const InputError& e) {
      ROS_ERROR("mcrsim: cannot start again: %s", e.what());
      failed_ = e.what();
      ros::shutdown();
      res.success = false;
      res.message = e.what();
      return true;
    }
    session_start_ = Clock::now();
    session_paused_from_ = paused_for_;
    reset_commands();
    session_changed();
    re_anchor();
    res.success = true;
    res.message = "reset to t = 0; the recording starts again";
    return true;
  }

  bool on_pause(std_srvs::Trigger::Request&, std_srvs::Trigger::Response& res) {
    paused_ = !paused_;
    if (paused_) {
      paused_since_ = Clock::now();
    } else {
      paused_for_ += seconds(Clock::now() - paused_since_);
      re_anchor();
    }
    res.success = true;
    res.message = paused_ ? "paused" : "running";
    return true;
  }

  void report(double wall, double total) {
    const double rtf_paced = wall > 0 ? simulated_ / wall : 0.0;
    const double rtf_compute = compute_ > 0 ? simulated_ / compute_ : 0.0;
    std::printf(
        "mcrsim ros: %ld steps, %.2f s simulated in %.2f s wall, pauses left out (real-time factor %.3f); stepping "
        "took %.3f s "
        "(%.1f times real time, %.0f steps/s); %ld publications (%.1f Hz)\n",
        steps_, simulated_, wall, rtf_paced, compute_, rtf_compute,
        compute_ > 0 ? static_cast<double>(steps_) / compute_ : 0.0, publications_,
        total > 0 ? static_cast<double>(publications_) / total : 0.0);
    std::printf("replay: mcrsim run %s --inputs %s --duration %s --out DIR\n", options_.scene.c_str(),
                (options_.out / "inputs_applied.csv").c_str(), fmt::format("{}", session_->time()).c_str());
    std::fflush(stdout);
  }

  BridgeOptions options_;
  ros::NodeHandle nh_, pnh_;
  JoyMapping mapping_;
  std::unique_ptr<Session> session_;
  FieldGrid grid_;
  visualization_msgs::MarkerArray static_markers_;
  Eigen::Vector3d field_ = Eigen::Vector3d::Zero();
  double speed_ = 0.0;
  std::unique_ptr<JoyTeleop> joy_;
  bool paused_ = false;
  Clock::time_point wall_anchor_, paused_since_;
  double paused_for_ = 0.0;  // s of wall time spent paused
  Clock::time_point session_start_;
  double session_paused_from_ = 0.0;  // paused_for_ when the session started
  std::string failed_;                // why a reset could not start a new session
  double sim_anchor_ = 0.0;
  double compute_ = 0.0, simulated_ = 0.0;
  long steps_ = 0, publications_ = 0;
  ros::Publisher tip_pub_, shape_pub_, marker_pub_, field_pub_, currents_pub_, advancer_pub_, contact_pub_;
  std::vector<ros::Subscriber> subs_;
  std::vector<ros::ServiceServer> services_;
  tf2_ros::TransformBroadcaster broadcaster_;
  tf2_ros::StaticTransformBroadcaster statics_;
};

}  // namespace

int run_bridge(const BridgeOptions& options) {
  check_scene(options.scene);  // a bad scene is reported before anything else
  ros::init(options.remappings, "mcrsim");
  if (!ros::master::check()) {
    std::fprintf(stderr, "error: no ROS master at %s (start roscore, or set ROS_MASTER_URI)\n",
                 ros::master::getURI().c_str());
    return 2;
  }
  BridgeNode node(options);
  return node.spin();
}

}  // namespace mcrsim::ros_bridge
