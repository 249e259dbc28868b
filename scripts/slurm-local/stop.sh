#!/usr/bin/env bash
# Stops the cluster of start.sh: cancels the jobs still queued or running, then stops the
# daemons whose pids start.sh recorded (slurmd, slurmctld, munged), and nothing else:
# a pid is signalled only while /proc/PID/cmdline still names that daemon and the base
# directory. Safe to run twice, or after a failed start. Removes no package.
#
# Usage: bash scripts/slurm-local/stop.sh   (GRANFLOW_SLURM_DIR as for start.sh)
#        GRANFLOW_SLURM_PURGE=1 ...           also delete the base directory
set -uo pipefail

base=${GRANFLOW_SLURM_DIR:-/tmp/granflow-slurm}
say() { echo "slurm-local: $*" >&2; }
alive() {
  [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null && [ "$(ps -o stat= -p "$1" 2>/dev/null | cut -c1)" != Z ]
}
ours() {  # ours PID NAME: still the daemon start.sh launched (not a reused pid)?
  local cmd
  cmd=$(tr '\0' ' ' <"/proc/$1/cmdline" 2>/dev/null) || return 1
  case "$cmd" in "$2 "*"$base"*) return 0 ;; esac
  return 1
}

# 1. Cancel the jobs while the controller still answers, and wait for their processes.
if [ -f "$base/slurm.conf" ] && [ -f "$base/run/slurmctld.pid" ] &&
  alive "$(cat "$base/run/slurmctld.pid")"; then
  export SLURM_CONF=$base/slurm.conf
  jobs=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
  if [ -n "${jobs// /}" ]; then
    say "cancelling jobs $jobs"
    # shellcheck disable=SC2086
    scancel $jobs 2>/dev/null || true
    for _ in $(seq 100); do [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break; sleep 0.2; done
  fi
  for _ in $(seq 50); do  # slurmd reaps the steps of cancelled jobs
    used=$(scontrol -o show node localhost 2>/dev/null | grep -o 'CPUAlloc=[0-9]*' | cut -d= -f2)
    [ "${used:-0}" = 0 ] && break
    sleep 0.2
  done
fi

# 2. The daemons, compute node first.
rc=0
for d in slurmd slurmctld munged; do
  f=$base/run/$d.pid
  [ -f "$f" ] || continue
  pid=$(cat "$f")
  if ! alive "$pid"; then
    rm -f "$f"
    continue
  fi
  if ! ours "$pid" "$d"; then
    say "$d: pid $pid is no longer ours; left alone"
    rm -f "$f"
    continue
  fi
  kill -TERM "$pid"
  for _ in $(seq 100); do alive "$pid" || break; sleep 0.1; done
  if alive "$pid"; then
    say "$d: pid $pid ignored TERM; KILL"
    kill -KILL "$pid"
    sleep 0.2
  fi
  if alive "$pid"; then
    say "$d: pid $pid is still alive"
    rc=1
  else
    say "$d stopped (pid $pid)"
    rm -f "$f"
  fi
done
rm -f "$base/munge/socket/"*
if [ "${GRANFLOW_SLURM_PURGE:-0}" = 1 ] && [ $rc = 0 ] && [ -e "$base/.granflow-slurm" ]; then
  rm -rf "$base"
  say "removed $base"
fi
exit $rc
