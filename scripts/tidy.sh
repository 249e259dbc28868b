#!/usr/bin/env bash
# clang-tidy (Debian 12's clang-tidy-14) over every granflow source in build/'s compilation
# database, with the checks of .clang-tidy; any finding fails (WarningsAsErrors). Generated
# sources (build/generated-src) and anything outside the project's directories are skipped;
# the project's own headers are checked through the sources that include them
# (HeaderFilterRegex). Configures build/ if it has no compile_commands.json yet.
#   TIDY_JOBS=N      parallel clang-tidy processes (default: nproc)
#   TIDY_BUILD=dir   the build directory whose compile_commands.json is used (default: build)
#   arguments        only the sources whose path from the top starts with one of these
#                    (regexes: engine/src/, tests/test_engine.cpp)
set -euo pipefail
cd "$(dirname "$0")/.."
WITH_TIDY=1 bash scripts/install-deps.sh
root=$PWD
build=${TIDY_BUILD:-build}
if [ ! -f "$build/compile_commands.json" ]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release >/dev/null
fi
# Only the project's own sources: not build/generated-src, not tests/cmake/consumer (its own project).
dirs='(geometry|engine|eddm|analysis|crosscheck|workflow|apps|python|tests)'
if [ $# -eq 0 ]; then
  files=("^$root/$dirs/")
else
  files=()
  for f in "$@"; do files+=("^$root/$f"); done
fi
# The compile commands are GCC's: clang does not know GCC-only warning options
# (-Wno-restrict), which is no finding.
log=$(mktemp /tmp/granflow-tidy.XXXXXX)
trap 'rm -f "$log"' EXIT
status=0
run-clang-tidy-14 -p "$build" -quiet -j "${TIDY_JOBS:-$(nproc)}" \
  -extra-arg=-Wno-unknown-warning-option "${files[@]}" >"$log" 2>&1 || status=$?
# run-clang-tidy prints every invocation, in colour; show the findings only.
sed 's/\x1b\[[0-9;]*m//g' "$log" |
  grep -v -e '^clang-tidy-14 ' -e '^[0-9]* warnings\? \(and [0-9]* errors\? \)\?generated\.$' \
    -e '^Suppressed [0-9]* warnings' -e '^Use -header-filter' || true
if [ "$status" -ne 0 ]; then
  echo "granflow: clang-tidy found the above (checks: .clang-tidy)" >&2
  exit 1
fi
echo "granflow: clang-tidy: no findings"
