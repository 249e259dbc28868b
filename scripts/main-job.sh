#!/usr/bin/env bash
# The main job: installs what is missing, builds, then runs the quick study
# (manifests/quick.json: the paper's H1 cell at four packing fractions, 24 reversal cycles
# each) end to end with the pipeline, one task per core, and publishes its report to
# reports/quick/. Simulations go to work/quick/; a second run finds everything up to date,
# an interrupted one resumes from its checkpoints. JOBS=N overrides the number of tasks at once.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
gf=build/apps/granflow
jobs=${JOBS:-$(nproc)}
"$gf" make manifests/quick.json -n | tail -n 1
"$gf" make manifests/quick.json -j "$jobs"
echo "report: reports/quick/report.md (and report.html, tables/, figures/)"
