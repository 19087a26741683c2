// mcrsim ros SCENE.yaml [--rate HZ] [--out DIR] [--duration S] [ROS arguments name:=value ...]
// Built only where Debian's ROS 1 packages are found (apps/mcrsim/CMakeLists.txt leaves it out otherwise).
#include <memory>

#include "bridge.hpp"
#include "commands.hpp"
#include "mcrsim/core/error.hpp"

namespace mcrsim::app {
namespace {

Command add_ros_command(CLI::App& parent) {
  auto options = std::make_shared<ros_bridge::BridgeOptions>();
  CLI::App* cmd = parent.add_subcommand(
      "ros", "Run a scene in real time as the ROS 1 node `mcrsim` (topics /mcrsim/*, see docs/ros.md)");
  cmd->add_option("scene", options->scene, "Scene file (YAML)")->required();
  cmd->add_option("--rate", options->rate, "Publishing rate, Hz")
      ->capture_default_str()
      ->check(CLI::Range(0.1, 1000.0));
  cmd->add_option("--out", options->out, "Recording folder (tip.csv, inputs_applied.csv, ...)")->capture_default_str();
  cmd->add_option("--duration", options->duration, "Stop after this simulated time, s (default: run until shut down)")
      ->check(CLI::Range(0.0, 1e6));
  cmd->allow_extras();  // ROS arguments (remappings, __name:=, __log:= from roslaunch)
  return {cmd, [options, cmd] {
            std::vector<std::string> rest;
            options->remappings = ros_bridge::ros_remappings(cmd->remaining(), rest);
            if (!rest.empty())
              throw InputError("mcrsim ros", rest.front(),
                               "expected an option of `mcrsim ros --help` or a ROS argument name:=value");
            return ros_bridge::run_bridge(*options);
          }};
}

}  // namespace

MCRSIM_REGISTER_COMMAND(95, add_ros_command);

}  // namespace mcrsim::app
