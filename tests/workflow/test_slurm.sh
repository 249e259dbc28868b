#!/usr/bin/env bash
# granflow make --executor slurm end to end on a real one-node Slurm: the smoke study's
# tasks all end up done, with outputs byte-identical to the local executor's; a second make
# while the jobs are queued submits nothing; a failing array element is shown by status with
# its log, its dependants are cancelled by Slurm, and a later make resubmits exactly those;
# --accept-code takes an older build's checkpoint over only once its job is no longer queued.
# Runs only with GRANFLOW_TEST_SLURM=1 (else exit 77: skipped). Uses the cluster of
# SLURM_CONF if it answers; otherwise starts one of its own (scripts/slurm-local/start.sh in
# a temporary directory) and stops it at exit.
# Usage: GRANFLOW_TEST_SLURM=1 test_slurm.sh path/to/granflow path/to/manifests
set -uo pipefail
if [ "${GRANFLOW_TEST_SLURM:-0}" != 1 ]; then
  echo "skipped: set GRANFLOW_TEST_SLURM=1 (needs root, or a running Slurm with SLURM_CONF)"
  exit 77
fi
gf=$(realpath "$1")
manifests=$(realpath "$2")
here=$(cd "$(dirname "$0")" && pwd)
work=$(mktemp -d)
started=0
cleanup() {
  # Cancel whatever this test submitted, then stop a cluster started here.
  ids=$(cat "$work"/*/partial/*/slurm.json 2>/dev/null | sed -n 's/.*"job": "\([0-9_]*\)".*/\1/p')
  [ -n "$ids" ] && scancel $ids 2>/dev/null
  [ $started = 1 ] && GRANFLOW_SLURM_DIR=$cluster GRANFLOW_SLURM_PURGE=1 \
    bash "$here/../../scripts/slurm-local/stop.sh"
  rm -rf "$work"
}
trap cleanup EXIT
if ! { [ -n "${SLURM_CONF:-}" ] && scontrol ping >/dev/null 2>&1; }; then
  cluster=$(mktemp -d /tmp/granflow-slurm-test.XXXXXX)
  started=1
  GRANFLOW_SLURM_DIR=$cluster bash "$here/../../scripts/slurm-local/start.sh" ||
    { echo "FAIL: cannot start Slurm"; exit 1; }
  source "$cluster/env.sh"
fi
cd "$work"
failures=0
passes=0
ok() { passes=$((passes + 1)); }
bad() { echo "FAIL: $*"; failures=$((failures + 1)); }
now() { date +%s.%N; }
since() { awk -v a="$1" -v b="$(now)" 'BEGIN { printf "%.1f", b - a }'; }

# settle MANIFEST WORK [TARGET]: poll status until no job is queued or running (300 s at
# most); leaves the last summary line in $summary.
settle() {
  for _ in $(seq 1500); do
    summary=$("$gf" status "$1" --work "$2" | tail -n 1)
    case "$summary" in
      *"jobs: 0 queued, 0 running"* | *"tasks up to date") return 0 ;;
    esac
    sleep 0.2
  done
  return 1
}
# same_outputs A B: every result file (recursively) of every task directory of A is equal in
# B: state.gfc, samples.csv, summary.json, shear.json, ... (not the bookkeeping: record,
# timing, log, task.json, slurm.*).
same_outputs() {
  local differ=0 n=0 d f rel
  for d in "$1"/tasks/*; do
    [ -d "$2/tasks/$(basename "$d")" ] || { echo "  missing in $2: $(basename "$d")"; differ=1; continue; }
    while IFS= read -r f; do
      rel=${f#"$1"/tasks/}
      case "$(basename "$f")" in
        record.json | timing.json | log.txt | progress | task.json | slurm.json | slurm.sh) continue ;;
      esac
      n=$((n + 1))
      cmp -s "$f" "$2/tasks/$rel" || { echo "  differs: $rel"; differ=1; }
    done < <(find "$d" -type f)
  done
  echo "  compared $n files"
  [ $differ = 0 ] && [ $n -gt 0 ]
}

smoke=$manifests/smoke.json
total=$("$gf" status "$smoke" --work none | tail -n 1 | sed -n 's/.* of \([0-9]*\) tasks.*/\1/p')

# The reference: the local executor.
t0=$(now)
"$gf" make "$smoke" -j 2 --work local >local.log 2>&1 && ok || { bad "local make"; cat local.log; }
local_s=$(since "$t0")

# Slurm: submit and exit, then follow the jobs with status.
cat >profile.json <<'JSON'
// the test cluster's only partition; a time limit for every kind, a longer one for chunks
{ "partition": "debug", "time": { "default": "10:00", "reversal": "0-00:20:00" }, "mem": "500M",
  "sbatch_args": ["--nice=0"] }
JSON
t0=$(now)
"$gf" make "$smoke" --executor slurm --profile profile.json --work slurm >submit.log 2>&1
code=$?
submit_s=$(since "$t0")
[ $code = 0 ] && [ "$(grep -c '^submitted ' submit.log)" = "$total" ] && ok ||
  { bad "slurm make: exit $code, want $total submitted"; cat submit.log; }
"$gf" make "$smoke" --executor slurm --work slurm >again.log 2>&1
! grep -q '^submitted ' again.log && grep -Eq "queued|running|nothing to do" again.log && ok ||
  { bad "a second make resubmitted queued tasks"; cat again.log; }
"$gf" status "$smoke" --work slurm >status.log
grep -Eq '^  (queued|running|done) ' status.log && ok || { bad "status shows no job states"; cat status.log; }
grep -q -- '--time=0-00:20:00' slurm/partial/reversal-*/slurm.sh && ok || bad "the profile's time is not in the scripts"
settle "$smoke" slurm || bad "jobs still queued or running after 300 s"
slurm_s=$(since "$t0")
"$gf" status "$smoke" --work slurm | tail -n 1 | grep -q "$total of $total tasks up to date" && ok ||
  { bad "not every task is done through Slurm"; "$gf" status "$smoke" --work slurm; }
same_outputs local slurm && ok || bad "outputs through Slurm differ from the local executor's"
[ -z "$(ls slurm/partial 2>/dev/null)" ] && ok || bad "partial directories left: $(ls slurm/partial)"
"$gf" make "$smoke" --executor slurm --work slurm | grep -q "nothing to do" && ok || bad "make after all done"

# --accept-code and a job of an older build: an unfinished chunk of older code (its task
# under another code identity, a checkpoint) whose Slurm job is still queued is not taken
# over (the chunk would run twice at once): make is refused, naming the job, and submits
# nothing. Once that job is cancelled, make takes the checkpoint over and the study ends as
# the local executor's.
cp -a local acc
chunk=$(ls -d acc/tasks/reversal-S_P_e_20_r0_c1-* | head -1)
older=acc/partial/$(basename "${chunk%-*}")-000000000000
mkdir -p "$older"
python3 - "$chunk/task.json" "$older/task.json" <<'EOF2'
import json, sys
t = json.load(open(sys.argv[1]))
t["identity"]["code"] = t["id"] = "0" * 64
json.dump(t, open(sys.argv[2], "w"))
EOF2
echo '{"cycles_done": 1, "cpu_seconds": 1}' >"$older/checkpoint.json"
rm -rf "$chunk" acc/tasks/aggregate-S_P_e_20-* acc/tasks/fit-* acc/tasks/report-*
held=$(sbatch --parsable --hold -p debug --wrap true)
echo "{\"job\": \"$held\"}" >"$older/slurm.json"
"$gf" make "$smoke" --executor slurm --work acc --accept-code reversal >acc.log 2>&1
code=$?
[ $code = 2 ] && grep -q "reversal S/P_e=20/r0/c1: .*-000000000000 (its Slurm job $held, PENDING)" acc.log &&
  ! grep -q '^submitted ' acc.log && [ ! -e "$older/accepted_checkpoint.json" ] && ok ||
  { bad "a checkpoint whose older job is queued was not refused (exit $code)"; cat acc.log; }
scancel "$held"
for _ in $(seq 50); do
  squeue -h -j "$held" -t PENDING,RUNNING 2>/dev/null | grep -q . || break
  sleep 0.2
done
"$gf" make "$smoke" --executor slurm --work acc --accept-code reversal >acc.log 2>&1 &&
  grep -q "took over 1 checkpoint(s) of older code" acc.log && [ ! -e "$older" ] &&
  grep -q '^submitted reversal S/P_e=20/r0/c1 ' acc.log && ok ||
  { bad "the checkpoint was not taken over once the older job was cancelled"; cat acc.log; }
settle "$smoke" acc || bad "the --accept-code jobs still queued or running after 300 s"
same_outputs local acc && ok || bad "outputs of the study made on with --accept-code differ"

# Replicas and a failure: two replicas of one state point, the first chunks one array; the
# array element of replica 1 fails (a wrapper around granflow), Slurm cancels its dependants.
sed 's/"cycles_per_chunk": 2/"cycles_per_chunk": 2, "replicas": 2/; s/"study": "smoke"/"study": "rep"/' \
  "$smoke" >rep.json
cat >failing-granflow <<EOF
#!/bin/sh
case "\$2" in *reversal-S_P_e_60_r1_c0-*) echo "granflow test: injected failure" >&2; exit 3 ;; esac
exec "$gf" "\$@"
EOF
chmod +x failing-granflow
echo "{ \"granflow\": \"$work/failing-granflow\" }" >failing.json
"$gf" make rep.json --executor slurm --profile failing.json --work rep S/P_e=60 >rep.log 2>&1 && ok ||
  { bad "replica make"; cat rep.log; }
grep -q 'submitted reversal S/P_e=60/r1/c0 as job [0-9]*_1 ' rep.log && ok ||
  { bad "the replicas' first chunks are not one array"; cat rep.log; }
settle rep.json rep || bad "replica jobs still queued or running after 300 s"
"$gf" status rep.json --work rep >rep-status.log
grep -E '^  FAILED  reversal S/P_e=60/r1/c0: job [0-9]+_1 FAILED .*exit 3; log: rep/partial/.*/log.txt' \
  rep-status.log >/dev/null && ok || { bad "status does not show the failed job with its log"; cat rep-status.log; }
grep -q "injected failure" rep/partial/reversal-S_P_e_60_r1_c0-*/log.txt && ok || bad "the failure is not in the task's log"
grep -Eq '^  FAILED  reversal S/P_e=60/r1/c1: job [0-9]+ CANCELLED' rep-status.log && ok ||
  { bad "the failed job's dependant was not cancelled"; cat rep-status.log; }
grep -Eq '^  done  reversal S/P_e=60/r0/c1' rep-status.log && ok || bad "replica 0 did not finish"
# The failed job as JSON, to a file and retried: once in CI on a loaded machine this check
# failed right after the text status had shown the job FAILED. Either cause is excluded here:
# `status | grep -q` can kill the writer by SIGPIPE (grep stops at the first match) and so
# fail under pipefail, and a transient squeue error makes status say "unknown". The JSON is
# printed if it still fails.
json_ok=0
for attempt in 1 2 3; do
  "$gf" status rep.json --work rep --json >rep-status.json 2>&1
  grep -q '"slurm_state": "FAILED"' rep-status.json && { json_ok=1; break; }
  sleep 1
done
[ $json_ok = 1 ] && ok || { bad "status --json"; cat rep-status.json; }
# Resubmit with the real granflow: only the failed task and its dependants.
"$gf" make rep.json --executor slurm --work rep S/P_e=60 >rep2.log 2>&1
grep -q 'submitted reversal S/P_e=60/r1/c0' rep2.log && grep -q 'submitted reversal S/P_e=60/r1/c1' rep2.log &&
  ! grep -Eq 'submitted (prepare|steady|reversal S/P_e=60/r0)' rep2.log && ok ||
  { bad "resubmission after the failure"; cat rep2.log; }
settle rep.json rep || bad "resubmitted jobs still queued or running after 300 s"
"$gf" make rep.json -j 2 --work rep-local S/P_e=60 >rep-local.log 2>&1 || bad "local replica make"
same_outputs rep-local rep && ok || bad "replica outputs through Slurm differ from the local executor's"

echo "timing: local make -j 2 $local_s s; slurm: submit $submit_s s, submit to all done $slurm_s s"
echo "workflow_slurm: $passes passed, $failures failed"
[ $failures = 0 ]
