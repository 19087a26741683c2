#!/usr/bin/env bash
# Installs every Debian package mcrsim needs to build, test and plot.
# Used by the README's commands and by .ci/run; safe to run again.
set -euo pipefail
packages=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libyaml-cpp-dev libcli11-dev nlohmann-json3-dev libfmt-dev
  libgtest-dev libgmock-dev libbenchmark-dev
  libassimp-dev libceres-dev libopencv-dev
  libopenvdb-dev libboost-iostreams-dev libcgal-dev libtinyxml2-dev
  python3 python3-numpy python3-matplotlib
  libboost-dev libboost-system-dev nodejs npm chromium
)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
if [ ${#missing[@]} -gt 0 ]; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  $SUDO apt-get update
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y --no-install-recommends "${missing[@]}"
fi
