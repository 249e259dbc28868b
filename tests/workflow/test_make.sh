#!/usr/bin/env bash
# granflow make end to end on real processes: validation creates nothing, a second make
# runs nothing, kill -9 of the runner and its tasks followed by make gives outputs
# byte-identical to an uninterrupted run, damaged task directories are redone, a second
# make on a busy work directory is refused, a killed run's lock is taken over, an older
# code's checkpoint is resumed from with --accept-code; a study of two
# cells with half periods of their own runs to the joint report.
# Usage: test_make.sh path/to/granflow path/to/manifests
set -uo pipefail
gf=$(realpath "$1")
manifests=$(realpath "$2")
work=$(mktemp -d)
trap 'pkill -9 -f "granflow task $work" 2>/dev/null; rm -rf "$work"' EXIT
cd "$work"
failures=0
passes=0
ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; failures=$((failures + 1)); }

# The shipped CI study, end to end (every task, report included).
cp "$manifests/smoke.json" study.json
"$gf" validate "$manifests/smoke.json" >/dev/null && ok || bad "smoke.json does not validate"
# Every shipped manifest is valid and has a dry-run cost; the built-in default is quick.json.
for m in "$manifests"/*.json; do
  "$gf" validate "$m" >/dev/null 2>&1 && ok || bad "$(basename "$m") does not validate"
  "$gf" make "$m" -n --work "$work/dry" 2>&1 | grep -q "estimated" && ok ||
    bad "$(basename "$m"): no dry-run cost"
done
[ ! -e "$work/dry" ] && ok || bad "a dry run created a work directory"
"$gf" validate 2>&1 | grep -q "study 'quick'" && ok || bad "the built-in manifest is not quick.json"
# Cells with state points of their own: validate counts them per cell.
"$gf" validate "$manifests/two-cell.json" | grep -q "(H1: 6 + 2 steady-only, H2: 6 + 2 steady-only)" &&
  ok || bad "validate does not count a cell's own state points"
echo '{ "schema": 1, "study": "x", "cells": [], "state_points": { "P_e": [1] } }' > invalid.json
"$gf" make invalid.json >out.txt 2>err.txt
[ $? = 2 ] && grep -q "/cells" err.txt && ok || bad "an invalid manifest: want exit 2 naming /cells"
[ ! -e work ] && ok || bad "an invalid manifest created a work directory"
"$gf" make study.json -n >out.txt 2>&1 && grep -q "would run" out.txt && [ ! -e work ] && ok || bad "dry run"
# --speed sets the estimate (100x the speed, a 100x smaller total), --speed-from must be a
# work directory.
"$gf" make study.json -n --speed 1e6 2>&1 | grep -q "estimated .*costs from\|--speed 1e+06" && ok ||
  bad "--speed is not said in the dry run"
slow=$("$gf" make study.json -n --speed 1e6 2>&1 | sed -n 's/.*estimated \([0-9.]*\) \(core-[a-z]*\).*/\1 \2/p')
fast=$("$gf" make study.json -n --speed 1e8 2>&1 | sed -n 's/.*estimated \([0-9.]*\) \(core-[a-z]*\).*/\1 \2/p')
[ -n "$slow" ] && [ "$slow" != "$fast" ] && ok || bad "--speed does not change the estimate ($slow, $fast)"
"$gf" make study.json -n --speed 0 >/dev/null 2>err.txt; [ $? = 2 ] && grep -q -- "--speed" err.txt && ok ||
  bad "--speed 0 is not refused with exit 2"
"$gf" make study.json -n --speed-from nowhere >/dev/null 2>err.txt
[ $? = 2 ] && grep -q -- "--speed-from: nowhere" err.txt && ok || bad "--speed-from of no work directory"
"$gf" make study.json -n --order sideways >/dev/null 2>err.txt
[ $? = 2 ] && grep -q -- "--order: 'sideways' is not an order; allowed: critical-path, depth-first" err.txt &&
  ok || bad "--order of no order is not refused with exit 2"
"$gf" make study.json -n --order depth-first --executor slurm >/dev/null 2>err.txt
[ $? = 2 ] && grep -q -- "--order: the local executor's" err.txt && ok ||
  bad "--order with --executor slurm is not refused with exit 2"
"$gf" make study.json -n -j 2 --order depth-first 2>&1 | grep -q "at -j 2 (--order depth-first; critical-path: " &&
  ok || bad "the dry run does not give both orders' wall times"

"$gf" make study.json -j 2 --work ref >ref.log 2>&1 && ok || { bad "reference make"; cat ref.log; }
"$gf" make study.json -j 2 --work ref >again.log 2>&1
grep -q "nothing to do" again.log && ok || bad "a second make ran something: $(cat again.log)"
"$gf" status study.json --work ref | head -1 |
  grep -q "^smoke: prepare 4/4, steady 4/4, reversal 6/6, aggregate 4/4, fit 1/1, report 1/1$" &&
  ok || bad "status has no per-kind summary: $("$gf" status study.json --work ref | head -1)"
# status says what the study cost: the CPU time of its finished tasks' records, summed.
"$gf" status study.json --work ref | sed -n 2p | grep -q "^  CPU so far: .* in 20 finished tasks" && ok ||
  bad "status does not give the CPU so far: $("$gf" status study.json --work ref | sed -n 2p)"
"$gf" status study.json --work ref --json >cpu.json 2>&1
python3 - ref cpu.json <<'EOF2' && ok || bad "status --json cpu is not the records' sum"
import glob, json, sys
records = [json.load(open(f)) for f in glob.glob(sys.argv[1] + "/tasks/*/record.json")]
want = sum(r["cpu_seconds"] for r in records) / 3600.0
cpu = json.load(open(sys.argv[2]))["cpu"]
assert cpu["finished_tasks"] == len(records) == 20, cpu
assert abs(cpu["finished_core_hours"] - want) <= 1e-9 * max(want, 1e-9), (cpu, want)
assert cpu["checkpointed_tasks"] == 0 and cpu["checkpointed_core_hours"] == 0.0, cpu
EOF2
# A deleted or edited published report is put back by the next make, without rerunning.
cp reports/smoke/report.md published.md
rm -rf reports/smoke
"$gf" make study.json --work ref >restore.log 2>&1
grep -q "restored the published report" restore.log && grep -q "nothing to do" restore.log &&
  cmp -s published.md reports/smoke/report.md && ok || bad "a deleted report was not restored: $(cat restore.log)"
echo "edited" >> reports/smoke/report.html
"$gf" make study.json --work ref >restore.log 2>&1
grep -q "restored the published report" restore.log && ! grep -q "^edited" reports/smoke/report.html &&
  ok || bad "an edited report was not restored"

# Interrupted run: kill -9 the runner and its task processes twice, then finish.
interrupted=0
for delay in 0.8 1.8; do
  "$gf" make study.json -j 2 --work "$work/cut" >/dev/null 2>&1 &
  runner=$!
  sleep $delay
  kill -9 $runner 2>/dev/null
  pkill -9 -f "granflow task $work/cut/" 2>/dev/null  # this instance's tasks only
  wait $runner 2>/dev/null
  [ -n "$(ls cut/partial 2>/dev/null)" ] && interrupted=$((interrupted + 1))
done
[ $interrupted -ge 1 ] && ok || bad "no kill landed inside a task (the machine is very fast?)"
"$gf" make study.json -j 2 --work "$work/cut" >cut.log 2>&1 && ok || { bad "make after kills"; cat cut.log; }
differ=0
for d in ref/tasks/*; do
  for f in "$d"/state.gfc "$d"/samples.csv "$d"/summary.json "$d"/shear.json "$d"/central.csv "$d"/fits.json \
           "$d"/report/report.md; do
    [ -f "$f" ] || continue
    other="cut/tasks/$(basename "$d")/${f#"$d"/}"
    cmp -s "$f" "$other" || { differ=1; echo "  differs: $f"; diff "$f" "$other" | head -5; }
  done
done
[ $differ = 0 ] && ok || bad "outputs after kill -9 and resume differ from the uninterrupted run"

# kill -9 of make alone: its tasks die with it (or the next make stops them), so the make
# right after neither fails nor runs a task twice at once, and the results are the same.
# same_as_ref DIR [TASKDIR...]: every output of ref/tasks (or of the given task directories
# of ref/tasks) has the same bytes in DIR/tasks.
same_as_ref() {
  local into=$1 d f
  shift
  [ $# -gt 0 ] || set -- ref/tasks/*
  for d in "$@"; do
    for f in "$d"/*; do
      case "$f" in */record.json|*/timing.json|*/log.txt|*/task.json|*/progress) continue ;; esac
      [ -f "$f" ] || continue
      cmp -s "$f" "$into/tasks/$(basename "$d")/${f#"$d"/}" || { echo "  differs: $f"; return 1; }
    done
  done
}
for delay in 1.0 2.5; do
  rm -rf "$work/orphan"
  "$gf" make study.json -j 2 --work "$work/orphan" >/dev/null 2>&1 &
  runner=$!
  sleep $delay
  kill -9 $runner 2>/dev/null
  wait $runner 2>/dev/null
  "$gf" make study.json -j 2 --work "$work/orphan" >orphan.log 2>&1 && ok ||
    { bad "the make right after a kill -9 of make failed (after $delay s)"; tail -5 orphan.log; }
  same_as_ref orphan && ok || bad "results after a kill -9 of make alone differ (after $delay s)"
  stray=$(find orphan/tasks -name '*.lock' -o -name '*.tmp*' -o -name 'checkpoint*' | head -3)
  [ -z "$stray" ] && ok || bad "stray files in finished task directories: $stray"
done

# A checkpoint of older code (docs/manifest.md, Code changes): a reversal chunk stopped
# after a checkpoint, its partial directory then made to look as older code left it (another
# code identity, so another id and directory). Without --accept-code it is not taken (the
# chunk would start over); with it, status says where the chunk resumes from, make takes
# the directory over, and the chunk resumes to the same bytes as the uninterrupted run, its
# record naming the task it came from.
caught=""
for attempt in 1 2 3 4 5 6 7 8; do
  "$gf" make study.json -j 1 --work "$work/older" >/dev/null 2>&1 &
  runner=$!
  for k in $(seq 1 3000); do
    caught=$(ls older/partial/reversal-*/checkpoint.json 2>/dev/null | head -1)
    [ -n "$caught" ] && break
    sleep 0.01
  done
  pkill -9 -f "granflow task $work/older/" 2>/dev/null
  kill -9 $runner 2>/dev/null
  wait $runner 2>/dev/null
  pkill -9 -f "granflow task $work/older/" 2>/dev/null  # (one it started in between)
  caught=$(ls older/partial/reversal-*/checkpoint.json 2>/dev/null | head -1)
  [ -n "$caught" ] && break
done
if [ -n "$caught" ]; then
  from=$(python3 - "$(dirname "$caught")" <<'EOF2'
import json, os, sys
d = sys.argv[1]
t = json.load(open(d + "/task.json"))
t["identity"]["code"] = t["id"] = "0" * 64
json.dump(t, open(d + "/task.json", "w"))
c = json.load(open(d + "/checkpoint.json"))  # as an older build wrote it
c["builds"] = [{"version": "granflow 0.1.0", "git_revision": "older"}]
json.dump(c, open(d + "/checkpoint.json", "w"))
os.rename(d, d[:-12] + "0" * 12)
print(os.path.basename(d[:-12] + "0" * 12))
EOF2
)
  "$gf" status study.json --work "$work/older" >plain.txt 2>&1
  "$gf" status study.json --work "$work/older" --accept-code reversal >accepted.txt 2>&1
  ! grep -q "checkpoint of older" plain.txt && grep -q "in the checkpoints of 0 unfinished" plain.txt &&
    ok || bad "a checkpoint of older code is taken without --accept-code: $(sed -n 2p plain.txt)"
  grep -q "incomplete: resumes from the checkpoint of older reversal code (accepted: 000000000000, in .*/$from)" accepted.txt &&
    grep -q "in the checkpoints of 1 unfinished" accepted.txt && ok ||
    bad "status --accept-code does not say (and count) the chunk resuming from older code's checkpoint"
  "$gf" make study.json -n --work "$work/older" --accept-code reversal >/dev/null 2>&1
  [ -d "older/partial/$from" ] && ok || bad "a dry run with --accept-code moved the older checkpoint"
  # A make of other targets (the steady-only state point) leaves it too.
  "$gf" make study.json --work "$work/older" --accept-code reversal S/P_e=400 >target.log 2>&1 &&
    [ -d "older/partial/$from" ] && ! grep -q "checkpoint(s) of older code" target.log && ok ||
    bad "a make of other targets took the older checkpoint over: $(tail -2 target.log)"
  "$gf" make study.json -j 2 --work "$work/older" --accept-code reversal >older.log 2>&1 &&
    grep -q "took over 1 checkpoint(s) of older code" older.log && [ ! -e "older/partial/$from" ] && ok ||
    { bad "make --accept-code did not take the older checkpoint over"; tail -3 older.log; }
  same_as_ref older && ok || bad "a chunk resumed from older code's checkpoint differs from the uninterrupted run"
  # It resumed (its record rests on the older build's work too; its log says no "starting
  # over"), and its record names the older task.
  python3 - older/tasks "$from" <<'EOF2' && ok || bad "the chunk did not resume from the older checkpoint, or its record does not say so"
import glob, json, os, sys
records = {f: json.load(open(f)) for f in glob.glob(sys.argv[1] + "/*/record.json")}
taken = [(f, r) for f, r in records.items() if "accepted_checkpoint" in r]
assert len(taken) == 1, len(taken)
f, r = taken[0]
e = r["accepted_checkpoint"]
assert [x["dir"] for x in e] == [sys.argv[2]] and e[0]["code"] == "0" * 64, e
assert r["builds"] == [{"version": "granflow 0.1.0", "git_revision": "older"}, r["build"]], r["builds"]
assert "starting over" not in open(os.path.dirname(f) + "/log.txt").read()
assert all(o["builds"] == [o["build"]] for o in records.values() if o is not r)  # one build
EOF2
else
  bad "no reversal chunk was stopped after a checkpoint (the machine is very fast?)"
fi

# Damaged task directories are detected and redone, giving the same bytes.
chunk=$(ls -d cut/tasks/reversal-S_P_e_60_r0_c1-* | head -1)
[ -d "$chunk" ] || bad "no finished chunk S/P_e=60/r0/c1 in cut/tasks"
cp "$chunk/samples.csv" saved.csv
echo "garbage" >> "$chunk/samples.csv"
rm "$(ls -d cut/tasks/steady-S_P_e_180-* | head -1)/record.json"
"$gf" status study.json --work "$work/cut" | grep -c "corrupt" | grep -q 2 && ok || bad "status does not show two corrupt tasks"
"$gf" make study.json --work "$work/cut" >redo.log 2>&1
grep -qE "[0-9]+ run" redo.log && cmp -s saved.csv "$chunk/samples.csv" && ok || bad "damaged tasks not redone identically: $(tail -1 redo.log)"

# clean --intermediates: the preparations' configurations and the reversal chunks' samples
# and configurations go, every result stays; make has nothing to do, the report
# regenerates to the same bytes, and a damaged aggregate reruns its pruned chunks to the
# same bytes as the uninterrupted run.
cp -a ref pruned
"$gf" clean study.json --work "$work/pruned" --intermediates >prune.log 2>&1 &&
  grep -q "pruned the intermediate outputs of 10 finished tasks" prune.log && ok ||
  bad "clean --intermediates: $(cat prune.log)"
[ -z "$(find pruned/tasks -name samples.csv)" ] && [ -z "$(find pruned/tasks/prepare-* -name state.gfc)" ] &&
  [ "$(find pruned/tasks/steady-* -name state.gfc | wc -l)" = 4 ] &&
  [ "$(find pruned/tasks -name steady.json | wc -l)" = 4 ] && [ -s "$(ls pruned/tasks/fit-*/fits.json)" ] &&
  ok || bad "clean --intermediates left configurations or removed results"
[ "$(du -s pruned | cut -f1)" -lt "$(du -s ref | cut -f1)" ] && ok || bad "pruning freed nothing"
"$gf" make study.json --work "$work/pruned" --reports pruned-reports >again.log 2>&1
grep -q "nothing to do" again.log && ok || bad "make after pruning ran something: $(cat again.log)"
"$gf" status study.json --work "$work/pruned" | grep -q "intermediate outputs pruned" && ok ||
  bad "status does not say which tasks are pruned"
rm -rf pruned-reports
"$gf" report study.json --work "$work/pruned" --reports pruned-reports >/dev/null 2>&1 &&
  cmp -s reports/smoke/report.md pruned-reports/report.md && ok ||
  bad "the report from a pruned work directory differs"
agg=$(ls -d pruned/tasks/aggregate-S_P_e_60-* | head -1)
echo "garbage" >> "$agg/central.csv"
"$gf" status study.json --work "$work/pruned" | grep -c "pruned: its intermediate" | grep -qx 2 && ok ||
  bad "a damaged aggregate does not mark its pruned chain as needed"
"$gf" make study.json --work "$work/pruned" >redo.log 2>&1 && grep -q "3 run" redo.log && ok ||
  bad "the pruned chain was not rerun: $(tail -2 redo.log)"
same_as_ref pruned ref/tasks/reversal-S_P_e_60_* ref/tasks/aggregate-S_P_e_60-* && ok ||
  bad "a pruned chain rerun differs from the uninterrupted run"
"$gf" clean study.json --work "$work/pruned" --intermediates --partial-only >/dev/null 2>err.txt
[ $? = 2 ] && grep -q -- "--partial-only and --intermediates" err.txt && ok ||
  bad "--partial-only with --intermediates is not refused"

# Carrying a study to another machine (docs/cli.md): runs/<study> committed under the
# project's .gitignore, cloned, and make goes on in the clone. The state point S/P_e=60
# stopped after its first chunk; every chunk's samples and configuration stayed behind (too
# large to carry). Only that state point's chain runs, to the same bytes as the
# uninterrupted run; the rest is up to date.
if command -v git >/dev/null && [ -f "$manifests/../.gitignore" ]; then
  rm -rf carry carry-clone
  mkdir -p carry/runs && cp -a ref carry/runs/smoke
  cp "$manifests/../.gitignore" "$manifests/../.gitattributes" carry/
  rm -rf carry/runs/smoke/tasks/reversal-S_P_e_60_r0_c1-* carry/runs/smoke/tasks/aggregate-S_P_e_60-*
  (cd carry && git init -q && git add -A && git -c user.name=t -c user.email=t@t commit -qm carry)
  git clone -q carry carry-clone
  left=$(find carry-clone/runs/smoke/tasks/reversal-* \( -name samples.csv -o -name state.gfc \) | wc -l)
  [ "$left" = 0 ] && [ "$(find carry-clone/runs/smoke/tasks/steady-* -name state.gfc | wc -l)" = 4 ] &&
    [ "$(find carry-clone/runs/smoke/tasks -name record.json | wc -l)" = "$(($(ls ref/tasks | wc -l) - 2))" ] &&
    [ -z "$(ls -A carry-clone/runs/smoke/partial 2>/dev/null)" ] && [ ! -e carry-clone/runs/smoke/lock ] &&
    ok || bad "the .gitignore does not carry exactly the records, results and steady configurations"
  "$gf" status study.json --work carry-clone/runs/smoke | grep -q "left behind" && ok ||
    bad "status does not say which intermediates were left behind"
  "$gf" make study.json --work carry-clone/runs/smoke --reports carry-reports >carry.log 2>&1 &&
    grep -q "^granflow make: 3 run, " carry.log && ok || bad "the carried study did not go on: $(tail -2 carry.log)"
  same_as_ref carry-clone/runs/smoke ref/tasks/reversal-S_P_e_60_* ref/tasks/aggregate-S_P_e_60-* &&
    ok || bad "the chain rerun in the carried study differs from the uninterrupted run"
else
  echo "skipped: carrying a study (no git, or no .gitignore beside the manifests)"
fi

# A second make on a busy work directory is refused; a dead run's lock is taken over.
"$gf" make study.json --work "$work/busy" >/dev/null 2>&1 &
first=$!
sleep 0.5
"$gf" make study.json --work "$work/busy" >out.txt 2>err.txt
code=$?
"$gf" status study.json --work "$work/busy" >status.txt 2>&1
grep -q "running (pid " status.txt && ok || bad "status does not show the running tasks: $(head -3 status.txt)"
kill -9 $first 2>/dev/null
pkill -9 -f "granflow task $work/busy/" 2>/dev/null
wait $first 2>/dev/null
[ $code = 2 ] && grep -q "in use by another granflow make" err.txt && ok || bad "concurrent make not refused (exit $code)"
"$gf" make study.json --work "$work/busy" >out.txt 2>&1
grep -q "took over the lock" out.txt && ok || bad "a killed run's lock was not taken over"

# A cross-check study (a miniature hard-limit.json): its parts as tasks, then the report
# section with the tables and the conclusion line.
cat > hard.json <<'EOF2'
{ "schema": 1, "study": "hard",
  "crosscheck": { "parts": [1, 2],
    "gas": { "N": 64, "phi": [0.5], "stiffness": [1e3, 3e3, 1e4], "duration": 5, "collisions": 50 },
    "cell": { "N": 60, "L": 10, "phi_binary": [0.7], "friction": [0], "stiffness": [1e3, 1e4],
              "equilibrate": 2, "strain": 2 } } }
EOF2
"$gf" make hard.json -j 2 >hard.log 2>&1 && ok || { bad "cross-check make"; cat hard.log; }
grep -q "^## Stiff-limit" reports/hard/report.md && grep -q "^### Part 2" reports/hard/report.md &&
  grep -q "^Conclusion:" reports/hard/report.md && [ -s reports/hard/tables/crosscheck.json ] && ok ||
  bad "the cross-check report lacks its section, part 2 or the conclusion"

# Two cells of different heights, the taller with a half period of its own (the shape of
# two-cell.json, at the smoke study's size): every task to the report, whose cells-together
# section, per-cell second-phase tables and tidy data show both cells with their own
# half periods.
sed -e 's/"cells": \[{ "name": "S", "N": 150, "L": 15 }\]/"cells": [{ "name": "S", "N": 150, "L": 15 }, { "name": "T", "N": 220, "L": 15, "protocol": { "half_period": 5 } }]/' \
  -e 's/"study": "smoke"/"study": "pair"/' "$manifests/smoke.json" >pair.json
grep -q '"name": "T"' pair.json && ok || bad "the two-cell study was not derived from smoke.json"
"$gf" make pair.json -j 2 >pair.log 2>&1 && ok || { bad "two-cell make"; cat pair.log; }
grep -q "^### The cells together" reports/pair/report.md &&
  head -1 reports/pair/tables/joint_cells.csv | grep -q "^quantity,S,T,all cells,cells apart (sigma)$" &&
  [ -s reports/pair/tables/second_phase_S.csv ] && [ -s reports/pair/tables/second_phase_T.csv ] && ok ||
  bad "the two-cell report lacks the cells together or a cell's second-phase table"
halves=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "half_period") c = i; next }
                  { print $2 "=" $c }' reports/pair/data/state_points.csv | sort -u | tr '\n' ' ')
[ "$halves" = "S=4 T=5 " ] && ok || bad "each cell's half period in the tidy data: want S=4 T=5, got $halves"
if command -v gnuplot >/dev/null; then
  [ -s reports/pair/figures/tau_cells.svg ] && [ -s reports/pair/figures/collapse_cells.svg ] && ok ||
    bad "the two-cell figures are missing"
fi

echo "workflow: $passes passed, $failures failed"
[ $failures = 0 ]
