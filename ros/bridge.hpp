#pragma once
// `mcrsim ros`: the simulation as a ROS 1 node. It steps the scene at its time step paced to the wall clock,
// applies the operator's latest command at each step boundary, publishes the state at a fixed rate, and records
// the run like `mcrsim run` (inputs_applied.csv replays the session bit-identically).
#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace mcrsim::ros_bridge {

struct BridgeOptions {
  std::filesystem::path scene;
  double rate = 30.0;                             // Hz, publishing
  std::filesystem::path out = "out/ros";          // recording folder
  double duration = 0.0;                          // s of simulated time after which the node stops; 0: until shut down
  std::map<std::string, std::string> remappings;  // ROS arguments (name:=value), for ros::init
};

// Splits ROS arguments (`from:=to`, `__name:=x`, as roslaunch passes them) from the rest; `rest` gets the others.
std::map<std::string, std::string> ros_remappings(const std::vector<std::string>& args, std::vector<std::string>& rest);

// Runs the node until ROS shuts down (or `duration` is simulated). Returns the exit status: 0, 2 for bad input
// (InputError, a bad parameter), 3 when the simulation could not go on.
int run_bridge(const BridgeOptions& options);

}  // namespace mcrsim::ros_bridge
