#!/usr/bin/env bash
# Work and cache misses per collision of the event-driven engine, under valgrind's
# cachegrind (a simulated cache, so the figures do not depend on what else the machine is
# doing): instructions, data references and misses of a 1 MB 8-way cache (a core's L2 on the
# machines granflow is measured on) per collision, for an elastic monodisperse gas at
# phi = 0.5 (as `granflow bench eddm`). Each figure is the difference of two runs (2 and 6
# collisions per disk after 2 of equilibration) divided by the 4 N collisions between them,
# so set-up and start-up cancel. Usage: bench/eddm-cache-profile.sh [GRANFLOW] [N ...]
# (defaults: build/apps/granflow, 4096 65536). Needs valgrind (Debian: apt-get install
# valgrind). N = 65536 takes about 15 s.
set -euo pipefail
if [ "${1:-}" = --help ] || [ "${1:-}" = -h ]; then
  sed -n '2,10p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
gf=${1:-build/apps/granflow}
shift || true
sizes=("$@")
[ ${#sizes[@]} -gt 0 ] || sizes=(4096 65536)
command -v valgrind >/dev/null || { echo "eddm-cache-profile: valgrind not found (apt-get install valgrind)" >&2; exit 2; }
[ -x "$gf" ] || { echo "eddm-cache-profile: $gf is not an executable granflow" >&2; exit 2; }
for n in "${sizes[@]}"; do
  case $n in '' | *[!0-9]*) echo "eddm-cache-profile: N must be a positive integer, got '$n'" >&2; exit 2 ;; esac
done

# Prints "instructions data_refs misses" of one run; the cache is simulated as D1.
counts() {
  valgrind --tool=cachegrind --cache-sim=yes --D1=1048576,8,64 --cachegrind-out-file=/dev/null \
    "$gf" hard-gas --n "$1" --phi 0.5 --equilibrate 2 --collisions-per-particle "$2" \
    --samples 4 --blocks 2 2>&1 >/dev/null |
    awk '/I +refs:/ {i = $4} /D +refs:/ {d = $4} /D1 +misses:/ {m = $4}
         END {gsub(",", "", i); gsub(",", "", d); gsub(",", "", m); print i, d, m}'
}

printf '%8s %16s %16s %22s\n' N instructions/coll "data refs/coll" "1 MB cache misses/coll"
for n in "${sizes[@]}"; do
  # A failed run (its exit status comes through valgrind and pipefail) stops the script.
  c0=$(counts "$n" 2) && c1=$(counts "$n" 6) ||
    { echo "eddm-cache-profile: $gf hard-gas --n $n failed under valgrind" >&2; exit 2; }
  read -r i0 d0 m0 <<<"$c0"
  read -r i1 d1 m1 <<<"$c1"
  awk -v n="$n" -v i0="$i0" -v d0="$d0" -v m0="$m0" -v i1="$i1" -v d1="$d1" -v m1="$m1" \
    'BEGIN {c = 4 * n; printf "%8d %16.0f %16.0f %22.2f\n", n, (i1 - i0) / c, (d1 - d0) / c, (m1 - m0) / c}'
done
