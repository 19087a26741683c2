#!/usr/bin/env bash
# Installs the dependencies, builds mcrsim with warnings as errors and runs the whole test suite.
#   scripts/test.sh              Release build in build/
#   scripts/test.sh --sanitize   AddressSanitizer + UndefinedBehaviorSanitizer build in build-sanitize/
set -euo pipefail
cd "$(dirname "$0")/.."
scripts/install-deps.sh
if [ "${1:-}" = "--sanitize" ]; then
  dir=build-sanitize
  flags=(-DCMAKE_BUILD_TYPE=Release -DMCRSIM_SANITIZE=ON -DMCRSIM_BUILD_BENCHMARKS=OFF)
  export ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1
else
  dir=build
  flags=(-DCMAKE_BUILD_TYPE=Release)
fi
cmake -S . -B "$dir" -G Ninja -DMCRSIM_WERROR=ON "${flags[@]}"
cmake --build "$dir" -j2
# One test at a time: several tests write fixture files under the system temp folder.
ctest --test-dir "$dir" --output-on-failure
