#!/usr/bin/env bash
# Installs the dependencies, builds mcrsim, runs the shipped main scenario and draws its plots.
#   scripts/main-job.sh [SCENE] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-scenes/free_rotating_field.yaml}
out=${2:-out/$(basename "$scene" .yaml)}
scripts/install-deps.sh
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release
cmake --build build -j2 --target mcrsim_cli
./build/apps/mcrsim/mcrsim run "$scene" --out "$out"
/usr/bin/python3 scripts/plot_run.py "$out"
echo "results in $out: tip.csv shapes.csv summary.json tip_trajectory.png field_and_tip.png"
