#!/usr/bin/env bash
# Work and cache misses per collision of the event-driven engine, under valgrind's
# cachegrind (a simulated cache, so the figures do not depend on what else the machine is
# doing): instructions, data references and misses of an 8-way cache with 64-byte lines
# (1 MB by default, a core's L2 on the machines granflow is measured on) per collision, for
# an elastic monodisperse gas at phi = 0.5 (as `granflow bench eddm`). Each figure is the
# difference of two runs (2 and 6 collisions per disk after EQUILIBRATE of equilibration)
# divided by the 4 N collisions between them, so set-up and start-up cancel. Usage:
# bench/eddm-cache-profile.sh [GRANFLOW] [N ...] (defaults: build/apps/granflow, 4096
# 65536). Needs valgrind (Debian: apt-get install valgrind). N = 65536 takes about 15 s.
# Environment:
#   CACHE_BYTES  the simulated cache's size in bytes, a power of two >= 32768 (1048576;
#                524288 for a core with 512 KB of L2)
#   EQUILIBRATE  collisions per disk before the measured ones (2): the disks are in cell
#                order when the run starts, and drift out of it as they diffuse; a large
#                value (100: about 3 min at N = 65536) measures the cache after the drift
set -euo pipefail
if [ "${1:-}" = --help ] || [ "${1:-}" = -h ]; then
  sed -n '2,16p' "$0" | sed 's/^# \{0,1\}//'
  exit 0
fi
cache=${CACHE_BYTES:-1048576}
equilibrate=${EQUILIBRATE:-2}
case $cache in '' | *[!0-9]*) cache=0 ;; esac
# A power of two (cachegrind needs a power-of-two number of sets) of at least 8 x 64 x 64.
if [ "$cache" -lt 32768 ] || [ $((cache & (cache - 1))) -ne 0 ]; then
  echo "eddm-cache-profile: CACHE_BYTES must be a power of two >= 32768, got '${CACHE_BYTES:-}'" >&2
  exit 2
fi
case $equilibrate in
  '' | *[!0-9]*)
    echo "eddm-cache-profile: EQUILIBRATE must be a whole number of collisions per disk, got '$equilibrate'" >&2
    exit 2
    ;;
esac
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
  valgrind --tool=cachegrind --cache-sim=yes --D1="$cache",8,64 --cachegrind-out-file=/dev/null \
    "$gf" hard-gas --n "$1" --phi 0.5 --equilibrate "$equilibrate" --collisions-per-particle "$2" \
    --samples 4 --blocks 2 2>&1 >/dev/null |
    awk '/I +refs:/ {i = $4} /D +refs:/ {d = $4} /D1 +misses:/ {m = $4}
         END {gsub(",", "", i); gsub(",", "", d); gsub(",", "", m); print i, d, m}'
}

if [ $((cache % 1048576)) -eq 0 ]; then label="$((cache / 1048576)) MB"; else label="$((cache / 1024)) KB"; fi
printf '%8s %16s %16s %22s\n' N instructions/coll "data refs/coll" "$label cache misses/coll"
for n in "${sizes[@]}"; do
  # A failed run (its exit status comes through valgrind and pipefail) stops the script.
  c0=$(counts "$n" 2) && c1=$(counts "$n" 6) ||
    { echo "eddm-cache-profile: $gf hard-gas --n $n failed under valgrind" >&2; exit 2; }
  read -r i0 d0 m0 <<<"$c0"
  read -r i1 d1 m1 <<<"$c1"
  awk -v n="$n" -v i0="$i0" -v d0="$d0" -v m0="$m0" -v i1="$i1" -v d1="$d1" -v m1="$m1" \
    'BEGIN {c = 4 * n; printf "%8d %16.0f %16.0f %22.2f\n", n, (i1 - i0) / c, (d1 - d0) / c, (m1 - m0) / c}'
done
