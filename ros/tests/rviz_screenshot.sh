#!/usr/bin/env bash
# A manual check, not a CI test: the shipped launch file (the bridge and RViz with the shipped configuration)
# under Xvfb, and a screenshot of it. Needs `scripts/install-deps.sh --rviz` and a build in build/.
#   ros/tests/rviz_screenshot.sh [OUT.png] [SCENE.yaml]
# The instrument is inserted for 4 s at 1 cm/s, then the field turns to 45 degrees across it.
set -euo pipefail
cd "$(dirname "$0")/../.."
out=${1:-docs/images/rviz.png}
scene=${2:-scenes/planar_calibration.yaml}
work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  sleep 2
  for pid in "${pids[@]}"; do kill -KILL -- "-$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
wait_for() {  # a condition, within 60 s
  for _ in $(seq 120); do
    if eval "$1"; then return 0; fi
    sleep 0.5
  done
  echo "timed out waiting for: $1" >&2
  tail -n 20 "$work"/*.log >&2
  exit 1
}
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
display=:$((90 + RANDOM % 100))
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work ROS_LOG_DIR=$work/log DISPLAY=$display
unset ROS_HOSTNAME
setsid Xvfb "$display" -screen 0 1100x720x24 >"$work/xvfb.log" 2>&1 & pids+=($!)
setsid roscore -p "$port" >"$work/roscore.log" 2>&1 & pids+=($!)
wait_for "rostopic list >/dev/null 2>&1"
ROS_PACKAGE_PATH=$PWD/build/ros setsid roslaunch mcrsim mcrsim.launch scene:="$PWD/$scene" out:="$work/out" \
  >"$work/launch.log" 2>&1 & pids+=($!)
wait_for "rostopic list 2>/dev/null | grep -q /mcrsim/tip_pose"
sleep 8  # RViz starting
rostopic pub -1 /mcrsim/insertion_speed std_msgs/Float64 "data: 0.01" >/dev/null
sleep 4
rostopic pub -1 /mcrsim/insertion_speed std_msgs/Float64 "data: 0.0" >/dev/null
rostopic pub -1 /mcrsim/field_command geometry_msgs/Vector3 "{x: 0.01414, y: 0.01414, z: 0.0}" >/dev/null
sleep 6
mkdir -p "$(dirname "$out")"
import -display "$display" -window root "$out"
echo "wrote $out"
