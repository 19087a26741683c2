#!/usr/bin/env bash
# Installs the dependencies, builds mcrsim, runs the shipped main scenario (the aortic-arch task: the
# medium-tip catheter of Table I passed into the brachiocephalic artery) and draws its plots.
#   scripts/main-job.sh [SCENE] [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
scene=${1:-scenes/aortic_arch_medium.yaml}
out=${2:-out/$(basename "$scene" .yaml)}
scripts/install-deps.sh
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1
fi
cmake -S . -B build -G Ninja -DCMAKE_BUILD_TYPE=Release "${launcher[@]}"
cmake --build build -j2 --target mcrsim_cli
mcrsim=./build/apps/mcrsim/mcrsim
SECONDS=0
"$mcrsim" run "$scene" --out "$out"
# The anatomy of a task scene, for the pictures: its mesh and centerline beside the run.
anatomy=$(sed -n 's/^task: *{ *anatomy: *\([a-z_]*\).*/\1/p' "$scene")
plot_args=()
if [ -n "$anatomy" ]; then
  "$mcrsim" anatomy "$anatomy" --out "$out/anatomy" > /dev/null
  plot_args=(--centerline "$out/anatomy/${anatomy}_centerline.csv" --mesh "$out/anatomy/${anatomy}.stl")
fi
/usr/bin/python3 scripts/plot_run.py "$out" "${plot_args[@]}"
echo "results in $out: tip.csv shapes.csv contacts.csv advancer.csv summary.json tip_trajectory.png time_series.png"
echo "run, anatomy and plots took ${SECONDS} s"
