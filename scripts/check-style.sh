#!/usr/bin/env bash
# Style checks: every C++ file formatted by .clang-format (run by CI), and with --tidy clang-tidy's curated checks
# (.clang-tidy) on the sources of the unit-tested subsystems, using the compile commands of a configured build
# folder (slow: about half a minute per file on the 2-core machine).
#   scripts/check-style.sh                       format check
#   scripts/check-style.sh --tidy [BUILD_DIR]    format check, then clang-tidy (default build folder: build-check)
set -euo pipefail
cd "$(dirname "$0")/.."
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
clang-format --dry-run -Werror "${files[@]}"
echo "clang-format: ${#files[@]} files formatted"
if [ "${1:-}" = "--tidy" ]; then
  dir="${2:-build-check}"
  mapfile -t sources < <(git ls-files 'src/mcrsim/core/*.cpp' 'src/mcrsim/field/*.cpp' 'src/mcrsim/rod/*.cpp' \
    'src/mcrsim/rod/forces/*.cpp' 'src/mcrsim/contact/*.cpp')
  printf '%s\n' "${sources[@]}" | xargs -P 2 -n 4 clang-tidy -p "$dir" --quiet
  echo "clang-tidy: ${#sources[@]} files checked"
fi
