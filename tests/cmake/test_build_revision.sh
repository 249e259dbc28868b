#!/usr/bin/env bash
# cmake/build_revision.cmake on a throw-away git repository: a clean tree is not dirty, a
# changed tracked source is, and what the pipeline writes into the tree (a published report
# under reports/, a carried work directory under runs/) is not a change of the source.
# Usage: test_build_revision.sh PROJECT_SOURCE_DIR
set -uo pipefail
script=$(realpath "$1")/cmake/build_revision.cmake
command -v git >/dev/null || { echo "no git: skipped"; exit 77; }
repo=$(mktemp -d)
trap 'rm -rf "$repo"' EXIT
failures=0
bad() { echo "FAIL: $*"; failures=$((failures + 1)); }
dirty() {  # prints the dirty flag build_revision.cmake writes for $repo
  cmake -DSOURCE_DIR="$repo" -DOUT="$repo.out" -P "$script" >/dev/null 2>&1 || echo "cmake failed"
  sed -n 's/.*git_dirty() { return "\([a-z]*\)"; }.*/\1/p' "$repo.out"
  rm -f "$repo.out"
}
cd "$repo" || exit 1
git init -q && mkdir -p src reports/quick runs/two-cell/tasks
echo "int main() {}" >src/main.cpp
echo "# report" >reports/quick/report.md
echo "{}" >runs/two-cell/tasks/record.json
echo "state" >runs/two-cell/tasks/state.gfc
git add -A && git -c user.name=t -c user.email=t@t commit -qm init
[ "$(dirty)" = false ] || bad "a clean tree is dirty: $(dirty)"
echo "# regenerated" >>reports/quick/report.md
rm runs/two-cell/tasks/state.gfc  # pruned
echo "untracked" >src/new.cpp
[ "$(dirty)" = false ] || bad "a rewritten report, a pruned run or an untracked file made the build dirty"
echo "// changed" >>src/main.cpp
[ "$(dirty)" = true ] || bad "a changed source is not dirty: $(dirty)"
[ $failures = 0 ] && echo "build_revision: all passed"
exit $((failures > 0))
