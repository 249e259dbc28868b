#!/usr/bin/env bash
# Reliability of a work directory, measured on the smoke study (manifests/smoke.json):
#  1. TRIALS random kill -9 trials, cycling through four kinds: make alone, the task
#     processes alone, both, both while the report task runs. After each, one make (the
#     "first rerun") must succeed; the study is then finished and compared byte for byte
#     with an uninterrupted reference run (every task output and the published report),
#     and the finished directories are searched for temporaries and locks.
#  2. A corruption sweep: every file class of a finished work directory (records, states,
#     samples, summaries, aggregates, fits, the report, the published report) and of an
#     interrupted one (checkpoints) damaged in several ways, one at a time; make must detect
#     it, redo what depends on it and end with the reference's bytes.
# Prints the counts. Exit 0 when every count of failures is 0.
# Usage: bench/reliability.sh [path/to/granflow]
#   TRIALS=50 (kill trials), SWEEP=1 (0: no corruption sweep), SEED=1 (for $RANDOM).
set -uo pipefail
here=$(cd "$(dirname "$0")" && pwd)
gf=$(realpath "${1:-$here/../build/apps/granflow}")
[ -x "$gf" ] || { echo "reliability.sh: no granflow binary at $gf (build first)" >&2; exit 2; }
TRIALS=${TRIALS:-50}
RANDOM=${SEED:-1}
work=$(mktemp -d)
trap 'pkill -9 -f "granflow task $work" 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"
cp "$here/../manifests/smoke.json" study.json

"$gf" make study.json -j 2 --work ref --reports ref-report >ref.log 2>&1 ||
  { echo "the reference run failed:"; tail -5 ref.log; exit 1; }
study_seconds=$(sed -n 's/.*wall time \([0-9.]*\) s.*/\1/p' ref.log)

# same DIR REPORT: every output of the reference in DIR/tasks and the published report.
same() {
  local d f
  for d in ref/tasks/*; do
    for f in $(cd "$d" && find . -type f); do
      case "$f" in ./record.json | ./timing.json | ./log.txt | ./task.json | ./progress) continue ;; esac
      cmp -s "$d/$f" "$1/tasks/$(basename "$d")/$f" || return 1
    done
  done
  diff -rq ref-report "$2" >/dev/null
}
strays() { find "$1/tasks" "$2" \( -name '*.tmp.*' -o -name '*.lock' -o -name 'checkpoint*' \) 2>/dev/null | wc -l; }
finish() {  # finish DIR REPORT: make until it succeeds (at most 3 times)
  local k
  for k in 1 2 3; do "$gf" make study.json -j 2 --work "$1" --reports "$2" >>finish.log 2>&1 && return 0; done
  return 1
}

# 1. kill -9 trials
kinds=(make tasks both report)
declare -A trials=() first_failed=()
failed_first=0 different=0 stray=0 unfinished=0
for ((t = 0; t < TRIALS; t++)); do
  kind=${kinds[$((t % 4))]}
  rm -rf w rep
  "$gf" make study.json -j 2 --work "$work/w" --reports "$work/rep" >/dev/null 2>&1 &
  runner=$!
  if [ "$kind" = report ]; then
    for ((k = 0; k < 400; k++)); do
      ls -d w/partial/report-* >/dev/null 2>&1 && break
      sleep 0.05
    done
    sleep "0.$((RANDOM % 10))"
  else
    # anywhere in the run: up to the reference's wall time
    sleep "$(awk -v r=$RANDOM -v s="$study_seconds" 'BEGIN { printf "%.2f", 0.1 + r / 32768 * s }')"
  fi
  case $kind in
    make) kill -9 $runner 2>/dev/null ;;
    tasks) pkill -9 -f "granflow task $work/w/" 2>/dev/null ;;
    both | report)
      kill -9 $runner 2>/dev/null
      pkill -9 -f "granflow task $work/w/" 2>/dev/null ;;
  esac
  wait $runner 2>/dev/null
  trials[$kind]=$((${trials[$kind]:-0} + 1))
  if ! "$gf" make study.json -j 2 --work "$work/w" --reports "$work/rep" >rerun.log 2>&1; then
    failed_first=$((failed_first + 1))
    first_failed[$kind]=$((${first_failed[$kind]:-0} + 1))
    echo "  trial $t ($kind): the first rerun failed: $(grep -m1 -E 'FAILED|error' rerun.log)"
    finish w rep || { unfinished=$((unfinished + 1)); continue; }
  fi
  same w rep || { different=$((different + 1)); echo "  trial $t ($kind): results differ from the reference"; }
  n=$(strays w rep)
  [ "$n" = 0 ] || { stray=$((stray + n)); echo "  trial $t ($kind): $n temporaries or locks in finished directories"; }
done
echo "kill -9 trials: $TRIALS (make ${trials[make]:-0}, tasks ${trials[tasks]:-0}, both ${trials[both]:-0}, during the report ${trials[report]:-0})"
echo "  failed first reruns: $failed_first; not finished after 3 more: $unfinished; results differing: $different; stray files: $stray"

[ "${SWEEP:-1}" = 1 ] || { [ $failed_first = 0 ] && [ $different = 0 ] && [ $stray = 0 ] && [ $unfinished = 0 ]; exit; }

# 2. corruption sweep
damage() {  # damage FILE HOW
  case $2 in
    delete) rm -f "$1" ;;
    empty) : >"$1" ;;
    truncate-line) [ -s "$1" ] && sed -i '$d' "$1" ;;
    truncate-mid) [ -s "$1" ] && truncate -s $(($(stat -c %s "$1") / 2)) "$1" ;;
    append) echo "garbage" >>"$1" ;;
    flip) [ -s "$1" ] && printf 'X' | dd of="$1" bs=1 seek=$(($(stat -c %s "$1") / 3)) conv=notrunc status=none ;;
    not-json) echo '[1, 2' >"$1" ;;
    wrong-shape) echo '{"id": 1, "outputs": {"x": {}}}' >"$1" ;;
  esac
}
cases=0 missed=0
sweep() {  # sweep LABEL BASE_WORK FIND_PATTERN HOW...
  local label=$1 base=$2 pattern=$3 how file
  shift 3
  for how in "$@"; do
    rm -rf c crep
    cp -a "$base" c
    cp -a ref-report crep
    if [ "$label" = published ]; then file=crep/report.md; else file=$(find c -path "$pattern" | sort | head -1); fi
    [ -n "$file" ] || { echo "  no file for $label"; missed=$((missed + 1)); continue; }
    damage "$file" "$how"
    cases=$((cases + 1))
    if ! finish c crep || ! same c crep || [ "$(strays c crep)" != 0 ]; then
      missed=$((missed + 1))
      echo "  $label ($how): not repaired to the reference"
    fi
  done
}
sweep record ref '*/tasks/reversal-*/record.json' delete empty not-json wrong-shape truncate-mid
sweep state ref '*/tasks/steady-*/state.gfc' delete truncate-line truncate-mid flip append
sweep samples ref '*/tasks/reversal-*/samples.csv' delete truncate-line truncate-mid flip append
sweep summary ref '*/tasks/prepare-*/summary.json' delete truncate-mid flip
sweep shear ref '*/tasks/steady-*/shear.json' truncate-mid flip
sweep aggregate ref '*/tasks/aggregate-*/halves.csv' truncate-line flip
sweep fits ref '*/tasks/fit-*/fits.json' truncate-mid flip
sweep report ref '*/tasks/report-*/report/report.md' delete append
sweep published ref '' delete append
# Checkpoints: a run killed once a reversal chunk has one.
rm -rf cut
"$gf" make study.json -j 2 --work "$work/cut" --reports "$work/cut-report" >/dev/null 2>&1 &
runner=$!
for ((k = 0; k < 600; k++)); do
  ls cut/partial/reversal-*/checkpoint.json >/dev/null 2>&1 && break
  sleep 0.02
done
kill -9 $runner 2>/dev/null
pkill -9 -f "granflow task $work/cut/" 2>/dev/null
wait $runner 2>/dev/null
if ls cut/partial/reversal-*/checkpoint.json >/dev/null 2>&1; then
  sweep checkpoint-state cut '*/partial/reversal-*/checkpoint-*.gfc' delete truncate-mid flip
  sweep checkpoint-samples cut '*/partial/reversal-*/samples-*.csv' delete truncate-line truncate-mid append
  sweep checkpoint-pointer cut '*/partial/reversal-*/checkpoint.json' empty not-json truncate-mid
else
  echo "  no checkpoint caught (the machine is very fast?)"
  missed=$((missed + 1))
fi
echo "corruption sweep: $cases damaged files over every file class; not repaired to the reference: $missed"
[ $failed_first = 0 ] && [ $different = 0 ] && [ $stray = 0 ] && [ $unfinished = 0 ] && [ $missed = 0 ]
