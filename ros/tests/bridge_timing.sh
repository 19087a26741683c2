#!/usr/bin/env bash
# Timing of `mcrsim ros` (not a CI test): the real-time factor, the stepping headroom and the topic rates.
#   ros/tests/bridge_timing.sh [SCENE.yaml] [RATE_HZ] [SECONDS]
# Runs roscore on a free loopback port and the bridge for SECONDS of simulated time while the advancer inserts at
# 1 cm/s, measures the rates of /mcrsim/tip_pose and /mcrsim/markers with `rostopic hz`, and prints the bridge's
# own summary (real-time factor with pauses left out, stepping time, publications).
set -euo pipefail
cd "$(dirname "$0")/../.."
scene=${1:-scenes/planar_calibration.yaml}
rate=${2:-30}
seconds=${3:-12}
work=$(mktemp -d)
pids=()
cleanup() {
  for pid in "${pids[@]}"; do kill -INT -- "-$pid" 2>/dev/null || true; done
  sleep 1
  for pid in "${pids[@]}"; do kill -KILL -- "-$pid" 2>/dev/null || true; done
  rm -rf "$work"
}
trap cleanup EXIT
port=$(/usr/bin/python3 -c 'import socket; s = socket.socket(); s.bind(("127.0.0.1", 0)); print(s.getsockname()[1])')
export ROS_MASTER_URI=http://127.0.0.1:$port ROS_IP=127.0.0.1 ROS_HOME=$work ROS_LOG_DIR=$work/log
unset ROS_HOSTNAME
setsid roscore -p "$port" >"$work/roscore.log" 2>&1 & pids+=($!)
for _ in $(seq 120); do rostopic list >/dev/null 2>&1 && break; sleep 0.5; done
setsid build/apps/mcrsim/mcrsim ros "$scene" --rate "$rate" --duration "$seconds" --out "$work/out" >"$work/bridge.log" 2>&1 &
bridge=$!
pids+=($bridge)
for _ in $(seq 120); do rostopic list 2>/dev/null | grep -q /mcrsim/tip_pose && break; sleep 0.5; done
rostopic pub -1 /mcrsim/insertion_speed std_msgs/Float64 "data: 0.01" >/dev/null
measure=$((seconds / 2))
for topic in /mcrsim/tip_pose /mcrsim/markers; do
  echo "$topic: $(timeout "$measure" rostopic hz "$topic" 2>&1 | grep "average rate" | tail -1)"
done
wait "$bridge" || true
grep -E "^mcrsim ros:" "$work/bridge.log"
