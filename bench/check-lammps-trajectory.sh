#!/usr/bin/env bash
# Step-by-step check that granflow and LAMMPS (bench/lammps/in.shear) integrate the same
# model: both start from one LAMMPS data file (same positions and velocities, no contact
# history), shear for n steps, and the largest per-disk differences of x, y, vx, vy and
# omega are printed, with friction (mu_p = 0.4) and without (mu_p = 0).
# Expected (bench/README.md): without friction the two agree to round-off until chaos
# amplifies it; with friction they differ from step 2 on by the one model difference, the
# rotation of the tangential spring (LAMMPS projects it on the new tangent plane each step,
# so its length shrinks by cos(d theta); granflow rotates it rigidly).
#
# Usage: bench/check-lammps-trajectory.sh [GRANFLOW_BINARY]   (default build/apps/granflow)
# Environment: LMP=lmp, PRESSURE=400, STIFFNESS_NUMBER=1e4, PREP_STRAIN=10, SEED=1,
#   STEPS="2 10 100 1000", WORKDIR=... (keep the files; default a temporary directory).
# Exit codes: 0 done, 1 a run failed, 2 a missing tool or bad argument.
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
repo="$(cd "$here/.." && pwd)"
input="$here/lammps/in.shear"
LMP="${LMP:-lmp}"
PRESSURE="${PRESSURE:-400}"
STIFFNESS_NUMBER="${STIFFNESS_NUMBER:-1e4}"
PREP_STRAIN="${PREP_STRAIN:-10}"
SEED="${SEED:-1}"
STEPS="${STEPS:-2 10 100 1000}"

die() { echo "check-lammps-trajectory: $1" >&2; exit "${2:-1}"; }
if [[ "${1:-}" == "-h" || "${1:-}" == "--help" ]]; then
  sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//'
  exit 0
fi
command -v "$LMP" > /dev/null 2>&1 || die "LAMMPS executable '$LMP' not found: install the
  Debian package (apt-get install lammps) or set LMP=/path/to/lmp" 2
granflow="${1:-$repo/build/apps/granflow}"
[[ -x "$granflow" ]] || die "granflow binary '$granflow' not found or not executable" 2
granflow="$(cd "$(dirname "$granflow")" && pwd)/$(basename "$granflow")"
for n in $STEPS; do
  [[ "$n" =~ ^[0-9]+$ && "$n" -ge 2 ]] || die "STEPS: '$n' is not an integer >= 2" 2
done
if [[ -n "${WORKDIR:-}" ]]; then
  work="$WORKDIR"; mkdir -p "$work"
else
  work="$(mktemp -d "${TMPDIR:-/tmp}/granflow-trajectory.XXXXXX")"
  trap 'rm -rf "$work"' EXIT
fi
cd "$work"

json_get() {  # FILE KEY.PATH: a scalar of a granflow JSON document (dump(2) layout)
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

echo "preparing the cell (P_e = $PRESSURE, k_n/P = $STIFFNESS_NUMBER, strain $PREP_STRAIN) ..."
"$granflow" prepare --n 800 --length 45 --pressure "$PRESSURE" \
  --stiffness-number "$STIFFNESS_NUMBER" --damping lammps --restitution 0.5 --friction 0.4 \
  --strain "$PREP_STRAIN" --seed "$SEED" --save cell.gfc --json prep.json > /dev/null \
  || die "granflow prepare failed"
"$granflow" convert cell.gfc start.data --to lammps > /dev/null 2>> convert.log || { cat convert.log >&2; die "granflow convert failed"; }
H="$(json_get prep.json H)"
kn="$(json_get prep.json model.kn)"
dt="$(json_get prep.json model.dt)"
gamma_n="$(json_get prep.json model.gamma_n)"
U="$(awk -v h="$H" 'BEGIN { printf "%.17g", h / 2 }')"
L="$(awk '/xlo xhi/ { print $2 - $1; exit }' start.data)"

# compare GRANFLOW_DATA LAMMPS_DUMP: max |difference| of x (minimum image), y, vx, vy, omega.
compare() {
  awk -v L="$L" '
    FNR == 1 { file++ }
    file == 1 && /^Atoms/ { sec = "a"; next }
    file == 1 && /^Velocities/ { sec = "v"; next }
    file == 1 && /^[A-Za-z]/ { sec = "" }
    file == 1 && sec == "a" && NF >= 7 && $1 ~ /^[0-9]+$/ { x[$1] = $5; y[$1] = $6 }
    file == 1 && sec == "v" && NF >= 7 && $1 ~ /^[0-9]+$/ { vx[$1] = $2; vy[$1] = $3; w[$1] = $7 }
    file == 2 && /^ITEM: ATOMS/ { atoms = 1; next }
    file == 2 && atoms && NF == 6 {
      id = $1; if (!(id in x)) { missing++; next }
      d = $2 - x[id]; d -= L * int(d / L + (d >= 0 ? 0.5 : -0.5)); d = d < 0 ? -d : d; if (d > m1) m1 = d
      d = $3 - y[id]; d = d < 0 ? -d : d; if (d > m2) m2 = d
      d = $4 - vx[id]; d = d < 0 ? -d : d; if (d > m3) m3 = d
      d = $5 - vy[id]; d = d < 0 ? -d : d; if (d > m4) m4 = d
      d = $6 - w[id]; d = d < 0 ? -d : d; if (d > m5) m5 = d
      n++
    }
    END { if (missing || !n) { print "id mismatch"; exit 1 }
          printf "%10.2e %10.2e %10.2e %10.2e %10.2e\n", m1, m2, m3, m4, m5 }' "$1" "$2"
}

echo "model: k_n = $kn, gamma_n = $gamma_n, dt = $dt, U_w = $U; both start from start.data"
for mu in 0.4 0; do
  echo
  echo "mu_p = $mu: largest difference granflow - LAMMPS after n steps"
  printf '%7s %10s %10s %10s %10s %10s\n' n x y vx vy omega
  for n in $STEPS; do
    strain="$(awk -v n="$n" -v dt="$dt" 'BEGIN { printf "%.17g", n * dt }')"
    "$granflow" shear --config start.data --format lammps --kn "$kn" --damping lammps \
      --restitution 0.5 --friction "$mu" --wall-speed "$U" --strain "$strain" --discard 0 \
      --sample-every "$(awk -v s="$strain" 'BEGIN { printf "%.17g", s / 2 }')" \
      --save "gf.$mu.$n.gfc" --json "gf.$mu.$n.json" > /dev/null || die "granflow shear failed"
    gsteps="$(json_get "gf.$mu.$n.json" steps)"
    [[ "$gsteps" == "$n" ]] || die "granflow ran $gsteps steps instead of $n"
    "$granflow" convert "gf.$mu.$n.gfc" "gf.$mu.$n.data" --to lammps > /dev/null 2>> convert.log \
      || { cat convert.log >&2; die "granflow convert failed"; }
    "$LMP" -in "$input" -log none -screen none -nocite -var data start.data -var kn "$kn" \
      -var gamman "$gamma_n" -var dt "$dt" -var U "$U" -var nsteps "$n" -var mu "$mu" \
      -var walls "walls.$mu.$n.dat" -var dumpfinal 1 -var final "lmp.$mu.$n.dump" \
      || die "LAMMPS failed"
    printf '%7d %s\n' "$n" "$(compare "gf.$mu.$n.data" "lmp.$mu.$n.dump")"
  done
done
