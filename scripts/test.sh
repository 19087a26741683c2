#!/usr/bin/env bash
# Installs the dependencies, builds mcrsim with warnings as errors and runs the whole test suite.
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build in build-sanitize/
#   scripts/test.sh --check      the unit tests (core, field, rod, contact) with assertions on (Debug, -O1), the
#                                portable kernels only and the outside data hidden, in build-check/
#   MCRSIM_BUILD_ONLY=1 scripts/test.sh ...   configures and builds only
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
# ccache, keyed on paths relative to the checkout, so that a fresh clone elsewhere reuses an earlier build's objects.
launcher=()
if command -v ccache >/dev/null 2>&1; then
  launcher=(-DCMAKE_CXX_COMPILER_LAUNCHER=ccache)
  export CCACHE_BASEDIR="$PWD" CCACHE_NOHASHDIR=1 CCACHE_MAXSIZE="${CCACHE_MAXSIZE:-20G}"
fi
case "${1:-}" in
  --sanitize)
    dir=build-sanitize
    flags=(-DCMAKE_BUILD_TYPE=Release -DMCRSIM_SANITIZE=ON -DMCRSIM_BUILD_BENCHMARKS=OFF)
    export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
    ;;
  --check)
    dir=build-check
    flags=(-DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1" "-DCMAKE_CXX_FLAGS=-DMCRSIM_PORTABLE_KERNELS"
           "-DMCRSIM_ONLY=core;field;rod;contact" -DMCRSIM_BUILD_BENCHMARKS=OFF -DMCRSIM_BUILD_PYTHON=OFF
           -DMCRSIM_WITH_ROS=OFF)
    export MCRSIM_SHARED_DIR="$PWD/$dir/no-shared-data"
    ;;
  "")
    dir=build
    flags=(-DCMAKE_BUILD_TYPE=Release)
    ;;
  *)
    echo "usage: scripts/test.sh [--sanitize | --check]" >&2
    exit 2
    ;;
esac
cmake -S . -B "$dir" -G Ninja -DMCRSIM_WERROR=ON "${launcher[@]}" "${flags[@]}"
cmake --build "$dir" -j2
[ "${MCRSIM_BUILD_ONLY:-0}" = 1 ] && exit 0
# Two at a time (the machine's cores): every test process writes under a temporary folder of its own.
ctest --test-dir "$dir" --output-on-failure -j2

# Soak, CI size (the release build; MCRSIM_SOAK=0 skips it): 300 randomised 2 s episodes over every shipped scene
# and two random vessels, every step checked; exit status 3 and the reproducers in $dir/soak-ci/ when any episode
# fails.
if [ "$dir" = build ] && [ "${MCRSIM_SOAK:-1}" = 1 ]; then
  "$dir/apps/mcrsim/mcrsim" soak --episodes 300 --duration 2 --seed 1 --jobs 2 --random-vessels 2 --budget 30 --out "$dir/soak-ci"
fi
