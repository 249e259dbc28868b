#!/usr/bin/env bash
# Side-by-side benchmark of granflow against LAMMPS (gran/hooke/history) on the same 2D
# sheared granular cell (H1: N = 800 flowing disks, L = 45 d, k_n / P = 1e4), one core each.
# Prints particle-steps per second of both codes, their ratio, and a physics sanity check
# (wall pressure, shear stress and friction coefficient of both runs). See bench/README.md.
#
# Usage: bench/run-lammps-comparison.sh [GRANFLOW_BINARY]
#   GRANFLOW_BINARY defaults to build/apps/granflow of this repository.
# Environment (all optional):
#   LMP=lmp            the LAMMPS executable (Debian package `lammps`)
#   CPU=0              the core both codes are pinned to (taskset -c), one after the other
#   PRESSURE=400       P_e of the preparation, in m_p gamma_w^2 (phi_G ~ 0.79 for H1)
#   STIFFNESS_NUMBER=1e4  k_n / (P d)
#   N=800              flowing disks (1800: the paper's H2 cell)
#   LENGTH=45          cell length L, in d
#   PREP_STRAIN=10     shear strain of the preparation under P_e
#   STRAIN=15          strain of the constant-volume run timed in both codes
#   DISCARD=2          strain discarded before averaging the wall stresses
#   SAMPLE_EVERY=0.02  strain between two samples of the wall forces (granflow's default)
#   BLOCKS=10          blocks for the standard errors (granflow's default)
#   SEED=1             placement seed of the preparation
#   REPEAT=1           timed runs of each code (alternating); the best speed of each counts
#   WORKDIR=...        keep all files there (default: a temporary directory, removed)
# Exit codes: 0 done, 1 a run failed, 2 a missing tool or bad argument.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
input="$here/lammps/in.shear"

LMP="${LMP:-lmp}"
CPU="${CPU:-0}"
PRESSURE="${PRESSURE:-400}"
STIFFNESS_NUMBER="${STIFFNESS_NUMBER:-1e4}"
PREP_STRAIN="${PREP_STRAIN:-10}"
STRAIN="${STRAIN:-15}"
DISCARD="${DISCARD:-2}"
SAMPLE_EVERY="${SAMPLE_EVERY:-0.02}"
BLOCKS="${BLOCKS:-10}"
SEED="${SEED:-1}"
REPEAT="${REPEAT:-1}"
N="${N:-800}"
LENGTH="${LENGTH:-45}"

die() { echo "run-lammps-comparison: $1" >&2; exit "${2:-1}"; }

if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'
  exit 0
fi
[[ $# -le 1 ]] || die "at most one argument, the granflow binary (got $#)" 2
[[ "$REPEAT" =~ ^[1-9][0-9]*$ ]] || die "REPEAT must be a positive integer (got '$REPEAT')" 2
[[ "$N" =~ ^[1-9][0-9]*$ ]] || die "N must be a positive integer (got '$N')" 2
command -v "$LMP" > /dev/null 2>&1 || die "LAMMPS executable '$LMP' not found: install the
  Debian package (apt-get install lammps) or set LMP=/path/to/lmp" 2
granflow="${1:-$repo/build/apps/granflow}"
[[ -x "$granflow" ]] || die "granflow binary '$granflow' not found or not executable;
  build it (cmake -S . -B build -G Ninja && cmake --build build) or pass its path as \$1" 2
[[ -f "$input" ]] || die "LAMMPS input $input is missing" 2
command -v awk > /dev/null 2>&1 || die "awk is needed" 2
pin=()
if command -v taskset > /dev/null 2>&1; then
  pin=(taskset -c "$CPU")
else
  echo "run-lammps-comparison: warning: taskset not found, runs are not pinned to a core" >&2
fi
granflow="$(cd "$(dirname "$granflow")" && pwd)/$(basename "$granflow")"

if [[ -n "${WORKDIR:-}" ]]; then
  work="$WORKDIR"
  mkdir -p "$work"
else
  work="$(mktemp -d "${TMPDIR:-/tmp}/granflow-lammps.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
fi
cd "$work"

# json_get FILE KEY.PATH: one scalar of a JSON document printed by granflow (dump(2): one
# key per line), e.g. json_get out.json walls.P.mean. Fails if the key is absent.
json_get() {
  awk -v want="$2" '
    function path(key,   i, s) { s = ""; for (i = 1; i <= depth; i++) s = s stack[i] "."; return s key }
    function key_of(text) { return substr(text, 2, index(substr(text, 2), "\"") - 1) }
    {
      line = $0; sub(/^[ \t]+/, "", line); sub(/,$/, "", line)
      if (line ~ /^"[^"]*": [{[]$/) { stack[++depth] = key_of(line); next }
      if (line ~ /^[]}]$/) { if (depth > 0) depth--; next }
      if (line ~ /^"[^"]*": /) {
        key = key_of(line); value = substr(line, length(key) + 5)
        if (path(key) == want) { gsub(/^"|"$/, "", value); print value; found = 1; exit }
      }
    }
    END { if (!found) exit 1 }' "$1" || die "$1 has no key $2"
}
calc() { awk "BEGIN { printf \"%.17g\", $1 }"; }

echo "granflow: $granflow"
lmp_version="$("$LMP" -h 2>/dev/null | awk '/Simulator - / { sub(/.*Simulator - /, ""); print; exit }')" || true
echo "LAMMPS:   $(command -v "$LMP") (${lmp_version:-version unknown})"
echo "work dir: $work"
echo

# 1. The H1 cell: built and compressed under P_e by granflow, saved, converted for LAMMPS.
echo "preparing the cell (N = $N, L = $LENGTH, P_e = $PRESSURE, k_n/P = $STIFFNESS_NUMBER) ..."
"${pin[@]}" "$granflow" prepare --n "$N" --length "$LENGTH" --pressure "$PRESSURE" \
  --stiffness-number "$STIFFNESS_NUMBER" --damping lammps --restitution 0.5 --friction 0.4 \
  --strain "$PREP_STRAIN" --seed "$SEED" --save cell.gfc --json prep.json > /dev/null \
  || die "granflow prepare failed"
H="$(json_get prep.json H)"
phi_G="$(json_get prep.json phi_G)"
kn="$(json_get prep.json model.kn)"
U="$(calc "$H / 2")"   # shear rate 2 U / H = 1, the unit of time
"$granflow" convert cell.gfc cell.data --to lammps > /dev/null 2>> convert.log || { cat convert.log >&2; die "granflow convert failed"; }

run_granflow() {  # constant-volume shear, timed by granflow itself (stepping only)
  "${pin[@]}" "$granflow" shear --config cell.gfc --kn "$kn" --damping lammps --restitution 0.5 \
    --friction 0.4 --wall-speed "$U" --strain "$STRAIN" --discard "$DISCARD" \
    --sample-every "$SAMPLE_EVERY" --blocks "$BLOCKS" --json granflow.json > /dev/null \
    || die "granflow shear failed"
}
run_lammps() {  # the same cell, model, time step and number of steps; timed by LAMMPS
  OMP_NUM_THREADS=1 "${pin[@]}" "$LMP" -in "$input" -log lammps.log -screen none -nocite \
    -var data cell.data -var kn "$kn" -var gamman "$gamma_n" -var dt "$dt" -var U "$U" \
    -var nsteps "$steps" -var sample "$sample" -var walls walls.dat \
    || { tail -n 20 lammps.log >&2 || true; die "LAMMPS failed (log above)"; }
}
busy() {  # warns when other processes compete for the cores (timings are then unreliable)
  local load cores
  load="$(awk '{print $1}' /proc/loadavg 2>/dev/null)" || return 0
  cores="$(getconf _NPROCESSORS_ONLN 2>/dev/null || echo 1)"
  awk -v l="$load" -v c="$cores" 'BEGIN { exit !(l > c - 0.5) }' \
    && echo "run-lammps-comparison: warning: load average $load on $cores cores before the $1 run: other processes compete, its timing is unreliable" >&2
  return 0
}

# 2-3. Both codes on one core, one after the other, REPEAT times alternately; the best
# speed of each counts (the least disturbed run).
gf_best=0; lmp_best=0; gf_all=""; lmp_all=""
for ((r = 1; r <= REPEAT; r++)); do
  echo "granflow shear (strain $STRAIN), run $r/$REPEAT ..."
  busy granflow
  run_granflow
  if ((r == 1)); then
    steps="$(json_get granflow.json steps)"
    gf_samples="$(json_get granflow.json samples)"
    gamma_n="$(json_get granflow.json model.gamma_n)"
    dt="$(json_get granflow.json model.dt)"
    rate="$(json_get granflow.json shear_rate)"
    # The sampling granflow used: every `sample` steps from step `skip` on (protocols.cpp).
    sample="$(awk -v s="$SAMPLE_EVERY" -v r="$rate" -v dt="$dt" 'BEGIN { n = int(s / (r * dt) + 0.5); print (n < 1 ? 1 : n) }')"
    skip="$(awk -v s="$DISCARD" -v r="$rate" -v dt="$dt" 'BEGIN { print int(s / (r * dt) + 0.5) }')"
  fi
  psps="$(json_get granflow.json particle_steps_per_s)"
  gf_all+=" $(printf '%.4g' "$psps")"
  if awk -v a="$psps" -v b="$gf_best" 'BEGIN { exit !(a > b) }'; then
    gf_best="$psps"; gf_secs="$(json_get granflow.json stepping_seconds)"
  fi

  echo "LAMMPS shear ($steps steps), run $r/$REPEAT ..."
  busy LAMMPS
  run_lammps
  loop="$(grep '^Loop time of' lammps.log)" || die "no 'Loop time' line in lammps.log"
  secs="$(awk '{print $4}' <<< "$loop")"
  lmp_steps="$(awk '{print $9}' <<< "$loop")"
  nflow="$(awk '/^GFBENCH/ {print $3; exit}' lammps.log)"
  natoms="$(awk '/^GFBENCH/ {print $5; exit}' lammps.log)"
  [[ "$lmp_steps" == "$steps" ]] || die "LAMMPS ran $lmp_steps steps, granflow $steps"
  [[ "$nflow" == "$N" ]] || die "LAMMPS counts $nflow flowing disks, expected $N"
  psps="$(calc "$nflow * $lmp_steps / $secs")"
  lmp_all+=" $(printf '%.4g' "$psps")"
  if awk -v a="$psps" -v b="$lmp_best" 'BEGIN { exit !(a > b) }'; then
    lmp_best="$psps"; lmp_secs="$secs"
  fi
done
gf_psps="$gf_best"
lmp_psps="$lmp_best"

# Wall stresses of the LAMMPS run exactly as granflow computes them (measure.cpp,
# statistics.cpp): P = (F_top,y - F_bottom,y) / 2L, tau = (F_bottom,x - F_top,x) / 2L (the
# drag against each wall's motion; top wall at +U), samples from step `skip` on, standard
# errors from BLOCKS block means, mu = mean tau / mean P.
read -r lmp_samples lmp_P lmp_Psem lmp_tau lmp_tausem lmp_mu lmp_musem < <(
  awk -v L="$LENGTH" -v skip="$skip" -v nb="$BLOCKS" '
    !/^#/ && NF == 5 && $1 >= skip && $1 >= 1 {
      n++; p[n] = 0.5 * ($5 - $3) / L; t[n] = 0.5 * ($2 - $4) / L
    }
    function sem(v, m, k,   s, i) { s = 0; for (i = 1; i <= k; i++) s += (v[i] - m) ^ 2; return sqrt(s / (k - 1) / k) }
    END {
      if (n < 2) { print 0, 0, 0, 0, 0, 0, 0; exit }
      b = nb < n ? nb : n; len = int(n / b)
      for (i = 1; i <= n; i++) { sp += p[i]; st += t[i] }
      for (k = 1; k <= b; k++) {
        bp[k] = bt[k] = 0
        for (i = (k - 1) * len + 1; i <= k * len; i++) { bp[k] += p[i] / len; bt[k] += t[i] / len }
        bm[k] = (bp[k] != 0 ? bt[k] / bp[k] : 0); mp += bp[k] / b; mt += bt[k] / b; mm += bm[k] / b
      }
      printf "%d %.17g %.17g %.17g %.17g %.17g %.17g\n", n, sp / n, sem(bp, mp, b), st / n, sem(bt, mt, b), (sp != 0 ? st / sp : 0), sem(bm, mm, b)
    }' walls.dat)
[[ "$lmp_samples" == "$gf_samples" ]] \
  || echo "run-lammps-comparison: warning: $lmp_samples LAMMPS samples, $gf_samples granflow samples" >&2

# 4. Report.
ratio="$(calc "$gf_psps / $lmp_psps")"
echo
echo "cell: N = $N flowing disks (+ $((natoms - nflow)) wall disks), L = $LENGTH, H = $(printf '%.4f' "$H"), phi_G = $(printf '%.4f' "$phi_G")"
echo "model: k_n = $kn, k_t = k_n/2, gamma_n = $(printf '%.6g' "$gamma_n") (e_n = 0.5 with the clip), mu_p = 0.4, dt = $(printf '%.6g' "$dt"), U_w = $(printf '%.6g' "$U")"
echo "run: $steps steps (strain $STRAIN), pinned with: ${pin[*]:-none}"
echo
printf '%-10s %10s %10s %22s\n' code steps seconds particle-steps/s
printf '%-10s %10d %10.3f %22.4g\n' granflow "$steps" "$gf_secs" "$gf_psps"
printf '%-10s %10d %10.3f %22.4g\n' LAMMPS "$lmp_steps" "$lmp_secs" "$lmp_psps"
printf 'ratio granflow / LAMMPS: %.2f\n' "$ratio"
if ((REPEAT > 1)); then
  echo "(best of $REPEAT runs each; all runs, particle-steps/s: granflow$gf_all; LAMMPS$lmp_all)"
fi
for t in "$gf_secs" "$lmp_secs"; do
  awk -v t="$t" 'BEGIN { exit !(t < 5) }' \
    && echo "run-lammps-comparison: warning: a run took under 5 s; raise STRAIN for a steadier timing" >&2
done
echo
echo "physics (wall stresses after strain $DISCARD, mean +- standard error over $BLOCKS blocks):"
printf '%-10s %24s %24s %10s\n' quantity granflow LAMMPS 'diff/err'
row() {  # name gf_mean gf_sem lmp_mean lmp_sem
  awk -v n="$1" -v a="$2" -v sa="$3" -v b="$4" -v sb="$5" 'BEGIN {
    e = sqrt(sa * sa + sb * sb); printf "%-10s %13.5g +- %-8.2g %13.5g +- %-8.2g %10.2f\n", n, a, sa, b, sb, (e > 0 ? (a - b) / e : 0) }'
}
row P_wall "$(json_get granflow.json walls.P.mean)" "$(json_get granflow.json walls.P.sem)" "$lmp_P" "$lmp_Psem"
row tau_wall "$(json_get granflow.json walls.tau.mean)" "$(json_get granflow.json walls.tau.sem)" "$lmp_tau" "$lmp_tausem"
row mu_wall "$(json_get granflow.json walls.mu.mean)" "$(json_get granflow.json walls.mu.sem)" "$lmp_mu" "$lmp_musem"
echo "(samples: granflow $gf_samples, LAMMPS $lmp_samples; |diff/err| below ~2 means agreement within statistics)"
