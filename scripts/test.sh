#!/usr/bin/env bash
# The test command: installs what is missing, builds, runs every test. Arguments go to the
# configure (e.g. -DGRANFLOW_WERROR=ON).
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh "$@"
ctest --test-dir build --output-on-failure -j "$(nproc)"
