#!/usr/bin/env bash
# Style checks of CI: every C++ file formatted by .clang-format, and clang-tidy's curated checks (.clang-tidy) on
# the sources of the unit-tested subsystems, using the compile commands of a configured build folder.
#   scripts/check-style.sh [BUILD_DIR]     (default build-check)
set -euo pipefail
cd "$(dirname "$0")/.."
dir="${1:-build-check}"
mapfile -t files < <(git ls-files '*.cpp' '*.hpp')
clang-format --dry-run -Werror "${files[@]}"
echo "clang-format: ${#files[@]} files formatted"
mapfile -t sources < <(git ls-files 'src/mcrsim/core/*.cpp' 'src/mcrsim/field/*.cpp' 'src/mcrsim/rod/*.cpp' \
  'src/mcrsim/rod/forces/*.cpp' 'src/mcrsim/contact/*.cpp')
printf '%s\n' "${sources[@]}" | xargs -P 2 -n 4 clang-tidy -p "$dir" --quiet
echo "clang-tidy: ${#sources[@]} files checked"
