#!/usr/bin/env bash
# granflow as a dependency: `cmake --install` gives the binary, the libraries, the headers
# and a CMake package that a separate project finds and links (it is built and run); the
# tree also configures inside another project (add_subdirectory).
# Usage: test_install.sh BUILD_DIR SOURCE_DIR
set -uo pipefail
build=$(realpath "$1")
src=$(realpath "$2")
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
failures=0
bad() { echo "FAIL: $*"; failures=$((failures + 1)); }
cmake --install "$build" --prefix "$tmp/prefix" >"$tmp/install.log" 2>&1 || { bad "cmake --install"; tail -5 "$tmp/install.log"; }
[ -x "$tmp/prefix/bin/granflow" ] && "$tmp/prefix/bin/granflow" --help >/dev/null || bad "no working bin/granflow"
[ -f "$tmp/prefix/include/granflow/engine/simulation.hpp" ] || bad "headers not installed"
[ -f "$tmp/prefix/include/granflow/version.hpp" ] || bad "generated headers not installed"
[ -f "$tmp/prefix/share/granflow/manifests/quick.json" ] || bad "manifests not installed"
cmake -S "$src/tests/cmake/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" \
  -DCMAKE_BUILD_TYPE=Release >"$tmp/consumer.log" 2>&1 &&
  cmake --build "$tmp/consumer" >>"$tmp/consumer.log" 2>&1 &&
  "$tmp/consumer/consumer" | grep -q "flowing 50" || { bad "a project using the installed package"; tail -8 "$tmp/consumer.log"; }
cmake -S "$src/tests/cmake/consumer" -B "$tmp/sub" -DGRANFLOW_SOURCE="$src" >"$tmp/sub.log" 2>&1 ||
  { bad "configuring granflow inside another project (add_subdirectory)"; tail -8 "$tmp/sub.log"; }
echo "install: $((failures == 0 ? 1 : 0)) of 1 passed"
exit $((failures > 0))
