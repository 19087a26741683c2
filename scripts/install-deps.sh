#!/usr/bin/env bash
# Installs every Debian package mcrsim needs to build, test and plot.
# Used by the README's commands and by .ci/run; safe to run again.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config ccache clang-format clang-tidy
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libassimp-dev libceres-dev libopencv-dev
  libopenvdb-dev libboost-iostreams-dev libcgal-dev libtinyxml2-dev
  python3 python3-numpy python3-matplotlib
  libopenmpi-dev openmpi-bin
  python3-dev pybind11-dev python3-pytest
  libboost-dev libboost-system-dev chromium
)
# The ROS 1 bridge (`mcrsim ros`, built when these are found) and its test against a real roscore: roscpp and
# the message packages to build; roscore (python3-roslaunch), rosout, rospy and the Python messages for the test
# client; rosbag to record the topics, rostopic and rosservice to command by hand.
packages+=(
  libroscpp-dev libtf2-ros-dev libgeometry-msgs-dev libnav-msgs-dev libsensor-msgs-dev libvisualization-msgs-dev
  libstd-msgs-dev libstd-srvs-dev
  python3-roslaunch rosout python3-rospy python3-rosbag python3-rostopic python3-rosservice python3-pytest
  python3-geometry-msgs python3-nav-msgs python3-sensor-msgs python3-std-msgs python3-std-srvs python3-visualization-msgs
)
# `scripts/install-deps.sh --rviz`: RViz for the launch file's view (and Xvfb and ImageMagick for a screenshot
# without a display). Not needed to build or test.
if [ "${1:-}" = "--rviz" ]; then
  packages+=(rviz xvfb imagemagick)
fi
# Node.js and npm build the page of `mcrsim serve` (three.js and esbuild from web/package-lock.json). A machine that
# already has them (e.g. a Node.js distribution whose nodejs package carries its own npm, which conflicts with
# Debian's npm) keeps its own.
if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
  packages+=(nodejs npm)
fi
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
