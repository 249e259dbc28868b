#!/usr/bin/env bash
# Starts a throw-away one-node Slurm cluster on this machine (controller and compute node
# on 127.0.0.1) for `granflow make --executor slurm` in CI and local tests. Runs as root
# (slurmd must); installs Debian's slurm-wlm and munge when a binary is missing.
#
# Usage:  bash scripts/slurm-local/start.sh
#         source "${GRANFLOW_SLURM_DIR:-/tmp/granflow-slurm}/env.sh"   # exports SLURM_CONF
#         ... sbatch / squeue / scontrol / granflow make --executor slurm ...
#         bash scripts/slurm-local/stop.sh
#
# Environment:
#   GRANFLOW_SLURM_DIR      base directory: config, state, logs, pid files [/tmp/granflow-slurm]
#   GRANFLOW_SLURM_PORT     slurmctld port; slurmd uses PORT + 1 [the first free pair from
#                           16850 on: off Slurm's default 6817/6818, so that a system Slurm or
#                           another test cluster is never disturbed]
#   GRANFLOW_SLURM_INSTALL  0: never apt-get install, fail instead [1]
#   GRANFLOW_SLURM_TIMEOUT  seconds to wait for the controller and for an idle node [60]
#
# Everything lives under the base directory: munged has its own key and socket there
# (it never touches /etc/munge or a system munged), each daemon runs in the foreground
# under setsid and its pid goes to run/<daemon>.pid, which is all that stop.sh kills.
# Partition "debug" on node "localhost"; no slurmdbd (so no sacct): finished jobs stay in
# squeue --states=all / scontrol for MinJobAge, and jobcomp.log has one line per job.
set -euo pipefail

base=${GRANFLOW_SLURM_DIR:-/tmp/granflow-slurm}
port=${GRANFLOW_SLURM_PORT:-}
install=${GRANFLOW_SLURM_INSTALL:-1}
timeout=${GRANFLOW_SLURM_TIMEOUT:-60}
t0=$(date +%s.%N)

say() { echo "slurm-local: $*" >&2; }
die() { say "ERROR: $*"; exit 1; }
since() { awk -v a="$1" -v b="$(date +%s.%N)" 'BEGIN { printf "%.1f", b - a }'; }
# alive PID: the process exists and is not a zombie (PID 1 may reap late)
alive() {
  [ -n "${1:-}" ] && kill -0 "$1" 2>/dev/null && [ "$(ps -o stat= -p "$1" 2>/dev/null | cut -c1)" != Z ]
}

[ "$(id -u)" = 0 ] || die "run as root (slurmd starts job steps as the submitting user)"
case "$base" in
  /?*) ;;
  *) die "GRANFLOW_SLURM_DIR must be an absolute path below / (got '$base')" ;;
esac
# Only a directory of our own is ever cleaned: new, empty, or marked by an earlier start.
if [ -d "$base" ] && [ -n "$(ls -A "$base")" ] && [ ! -e "$base/.granflow-slurm" ]; then
  die "$base exists and was not made by this script; choose another GRANFLOW_SLURM_DIR"
fi

# --- packages ------------------------------------------------------------------------
missing=0
for b in munged munge unmunge slurmctld slurmd sbatch squeue scontrol sinfo scancel; do
  command -v "$b" >/dev/null 2>&1 || missing=1
done
if [ $missing = 1 ]; then
  [ "$install" = 1 ] || die "slurm-wlm or munge is not installed (GRANFLOW_SLURM_INSTALL=0)"
  say "installing slurm-wlm munge (apt-get)"
  # Keep the packages' init scripts from starting system daemons: a temporary policy-rc.d
  # (exit 101 = action forbidden) unless the machine already has one.
  made_policy=0
  if [ ! -e /usr/sbin/policy-rc.d ]; then
    printf '#!/bin/sh\nexit 101\n' >/usr/sbin/policy-rc.d && chmod 755 /usr/sbin/policy-rc.d
    made_policy=1
  fi
  aptlog=${TMPDIR:-/tmp}/granflow-slurm-apt.log
  apt_install() {
    DEBIAN_FRONTEND=noninteractive apt-get install -y -qq -o DPkg::Lock::Timeout=300 \
      --no-install-recommends slurm-wlm munge >"$aptlog" 2>&1
  }
  ok=1
  apt_install || { apt-get update -qq >>"$aptlog" 2>&1 && apt_install; } || ok=0
  [ $made_policy = 1 ] && rm -f /usr/sbin/policy-rc.d
  [ $ok = 1 ] || die "apt-get install slurm-wlm munge failed; see $aptlog"
  say "installed in $(since "$t0") s"
fi

# --- refuse a second start --------------------------------------------------------------
for d in munged slurmctld slurmd; do
  if [ -f "$base/run/$d.pid" ] && alive "$(cat "$base/run/$d.pid")"; then
    die "$d is already running (pid $(cat "$base/run/$d.pid")); run stop.sh first"
  fi
done

# munged refuses a socket below a directory that others cannot traverse (o+x).
d=$(dirname "$base")
while [ "$d" != / ]; do
  [ "$(( $(stat -c %a "$d") % 2 ))" = 1 ] ||
    die "munged needs o+x on every directory above its socket; $d is not (choose another GRANFLOW_SLURM_DIR)"
  d=$(dirname "$d")
done

# From here on, a failed start stops whatever it had launched.
started=0
trap '[ $started = 1 ] || GRANFLOW_SLURM_DIR=$base bash "$(dirname "$0")/stop.sh"' EXIT

# --- ports: the first pair nobody listens on ---------------------------------------------
listening() { (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; }
if [ -z "$port" ]; then
  for p in $(seq 16850 2 16948); do
    if ! listening "$p" && ! listening $((p + 1)); then
      port=$p
      break
    fi
  done
  [ -n "$port" ] || die "no free port pair in 16850-16949; set GRANFLOW_SLURM_PORT"
fi

# --- a clean base directory -------------------------------------------------------------
mkdir -p "$base"
touch "$base/.granflow-slurm"
rm -rf "$base/spool" "$base/log" "$base/run"
mkdir -p "$base"/{run,log,spool/slurmctld,spool/slurmd,munge/socket,munge/key}
chmod 755 "$base" "$base/munge" "$base/munge/socket"  # munged: the socket dir must be o+x
chmod 700 "$base/munge/key"                           # munged: the key must be private
rm -f "$base/munge/socket/"*
if [ ! -s "$base/munge/key/munge.key" ]; then
  head -c 1024 /dev/urandom >"$base/munge/key/munge.key"
  chmod 600 "$base/munge/key/munge.key"
fi
socket=$base/munge/socket/munge.socket

# --- slurm.conf -------------------------------------------------------------------------
# The node's real layout from `slurmd -C` (CPUs, sockets, cores, threads, memory), under
# the name localhost, so that it works on any host name.
layout=$(slurmd -C | head -n 1 | tr ' ' '\n' |
  grep -E '^(CPUs|Boards|SocketsPerBoard|CoresPerSocket|ThreadsPerCore|RealMemory)=' | tr '\n' ' ')
[ -n "$layout" ] || die "slurmd -C printed no node layout"
cat >"$base/slurm.conf" <<CONF
# written by granflow's scripts/slurm-local/start.sh: a one-node test cluster
ClusterName=granflow
SlurmctldHost=localhost(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$base/spool/slurmctld
SlurmdSpoolDir=$base/spool/slurmd
SlurmctldPidFile=$base/run/slurmctld.daemon.pid
SlurmdPidFile=$base/run/slurmd.daemon.pid
SlurmctldLogFile=$base/log/slurmctld.log
SlurmdLogFile=$base/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
MailProg=/bin/true
# no cgroups needed: track job processes by their parent, no task containment
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
ReturnToService=2
SchedulerType=sched/backfill
# schedule at once on submission and on each job end (the default waits up to 3 s a level)
SchedulerParameters=batch_sched_delay=0
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# a job whose afterok dependency failed is cancelled, not left pending for ever
DependencyParameters=kill_invalid_depend
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/filetxt
JobCompLoc=$base/log/jobcomp.log
# finished jobs stay visible to squeue --states=all and scontrol for an hour
MinJobAge=3600
NodeName=localhost NodeAddr=127.0.0.1 $layout State=UNKNOWN
PartitionName=debug Nodes=localhost Default=YES MaxTime=INFINITE State=UP
CONF
echo "export SLURM_CONF=$base/slurm.conf" >"$base/env.sh"
export SLURM_CONF=$base/slurm.conf

# --- daemons ----------------------------------------------------------------------------
# launch NAME ARGV...: in the foreground of its own session; $! is the daemon itself.
launch() {
  local name=$1 pid
  shift
  (cd "$base" && exec setsid "$@" </dev/null >"$base/log/$name.out" 2>&1) &
  pid=$!
  echo "$pid" >"$base/run/$name.pid"
  sleep 0.3
  alive "$pid" || { cat "$base/log/$name.out" >&2; die "$name exited at start"; }
  [ "$(ps -o comm= -p "$pid")" = "$name" ] || die "pid $pid is not $name"
  say "$name started (pid $pid)"
}

launch munged munged -F -S "$socket" --key-file="$base/munge/key/munge.key" \
  --seed-file="$base/munge/key/munged.seed" --pid-file="$base/run/munged.daemon.pid" \
  --log-file="$base/log/munged.log"
for _ in $(seq 50); do [ -S "$socket" ] && break; sleep 0.1; done
munge -S "$socket" -n | unmunge -S "$socket" >/dev/null || die "munge credential round trip failed"

launch slurmctld slurmctld -D -f "$base/slurm.conf"
for _ in $(seq $((timeout * 5))); do scontrol ping >/dev/null 2>&1 && break; sleep 0.2; done
scontrol ping >/dev/null 2>&1 || { tail -n 20 "$base/log/slurmctld.log" >&2; die "slurmctld does not answer"; }

launch slurmd slurmd -D -N localhost -f "$base/slurm.conf"
state=
for _ in $(seq $((timeout * 5))); do
  state=$(sinfo -h -n localhost -o %T 2>/dev/null || true)
  [ "$state" = idle ] && break
  sleep 0.2
done
if [ "$state" != idle ]; then
  tail -n 20 "$base/log/slurmd.log" >&2 || true
  die "node localhost is '$state', not idle"
fi
started=1
say "cluster up in $(since "$t0") s (port $port, node localhost idle, partition debug); source $base/env.sh"
