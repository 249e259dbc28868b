#!/usr/bin/env bash
# Command-line behaviour: exit codes, messages that name the option, nothing half-written,
# and a small prepare -> shear -> convert round trip.
# Usage: test_cli.sh path/to/granflow path/to/manifests
set -uo pipefail
gf=$(realpath "$1")
profile=$(realpath "$(dirname "$0")/../../bench/eddm-cache-profile.sh")
manifests=$(realpath "${2:-$(dirname "$0")/../../manifests}")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0
passes=0
check() {  # check NAME EXPECTED_CODE PATTERN -- command...
  local name=$1 code=$2 pattern=$3
  shift 4
  "$@" >out.txt 2>err.txt
  local got=$?
  if [ "$got" != "$code" ] || ! grep -qE -- "$pattern" out.txt err.txt; then
    echo "FAIL: $name: exit $got (want $code), output does not match '$pattern'"
    sed 's/^/  | /' err.txt | head -5
    failures=$((failures + 1))
  else
    passes=$((passes + 1))
  fi
}

check "usage without a command" 2 "Usage: granflow COMMAND" -- "$gf"
check "help" 0 "Commands:" -- "$gf" --help
check "version names the build" 0 "^git revision: ([0-9a-f]{40}|unknown)" -- "$gf" --version
check "version names the libraries" 0 "^GSL: [0-9]" -- "$gf" --version
check "unknown command" 2 "unknown command 'frobnicate'; allowed: .*hard-gas, crosscheck, .*report" -- "$gf" frobnicate
check "unknown option" 2 "unrecognised option|unrecognized option" -- "$gf" prepare --save x.gfc --bogus 1
check "restitution out of range" 2 "restitution" -- "$gf" prepare --save x.gfc --restitution 1.5 --kn 1e5
check "two stiffnesses" 2 "exclude each other" -- "$gf" prepare --save x.gfc --kn 1e5 --stiffness-number 10
check "negative pressure" 2 "--pressure" -- "$gf" prepare --save x.gfc --kn 1e5 --pressure -1
check "missing file named" 2 "/nonexistent.gfc" -- "$gf" shear --config /nonexistent.gfc --kn 1e5
check "bad diameters" 2 "--diameters" -- "$gf" prepare --save x.gfc --diameters gauss:1 --kn 1e5
check "dt too large" 2 "dt-fraction" -- "$gf" prepare --save x.gfc --kn 1e5 --dt-fraction 0.5
# The library's validation tables (prepare_rules, shear_rules, hard_gas_rules,
# collision_rules): the error names the field, its manifest key and its option.
check "wall speed limit" 2 "wall_speed_limit \(manifest /protocol/wall_speed_limit, option --wall-speed-limit\): 0 is out of range" -- \
  "$gf" prepare --save x.gfc --kn 1e5 --wall-speed-limit 0
check "pressure beyond the range" 2 "pressure \(manifest .*option --pressure\): 2e\+12 is out of range; allowed: 0 < P_e <= 1e12" -- \
  "$gf" prepare --save x.gfc --kn 1e5 --pressure 2e12
check "hard-gas phi" 2 "packing_fraction \(option --phi\): 0.9 is out of range; allowed: 0 < phi < 0.9" -- \
  "$gf" hard-gas --n 64 --phi 0.9
check "hard-gas beta_0" 2 "tangential_restitution \(option --tangential-restitution\): 2 is out of range" -- \
  "$gf" hard-gas --n 64 --phi 0.5 --tangential-restitution 2
check "hard-gas samples" 2 "collisions \(option --collisions or --collisions-per-particle\): 50 collisions cannot fill 100 samples" -- \
  "$gf" hard-gas --n 64 --phi 0.5 --collisions 50
# Counts are parsed signed and range-checked: no wrap to 2^64 (a crash or a huge run).
check "negative count" 2 "--n: -5 is negative" -- "$gf" prepare --save x.gfc --n -5 --kn 1e5
check "negative bins" 2 "--bins: -1 is negative" -- "$gf" shear --config x.gfc --bins -1
check "zero blocks" 2 "--blocks: 0 is out of range" -- "$gf" shear --config x.gfc --blocks 0
check "negative seed" 2 "--seed: -1 is negative" -- "$gf" prepare --save x.gfc --seed -1 --kn 1e5
check "not an integer" 2 "--n: '10x' is not an integer" -- "$gf" hard-gas --n 10x --phi 0.5
check "unknown wall model" 2 "--walls: unknown wall model 'rough' \(allowed: deposit, bulk\)" -- "$gf" prepare --save x.gfc --walls rough --kn 1e5
[ ! -e x.gfc ] || { echo "FAIL: a failed prepare left x.gfc"; failures=$((failures + 1)); }
# Bulk walls, without a terminal (no progress display): the summary has the bulk run.
check "bulk walls" 0 '"bulk_walls"' -- "$gf" prepare --walls bulk --n 60 --length 10 --pressure 50 --stiffness-number 1e4 --strain 20 --save bulk.gfc

# clean deletes only what granflow made, and only for a named study.
mkdir -p notours && echo keep > notours/mine.txt
check "clean needs the manifest" 2 "give the study's MANIFEST" -- "$gf" clean
check "clean refuses a foreign directory" 2 "was not made by granflow make" -- \
  "$gf" clean "$manifests/smoke.json" --work notours
[ -s notours/mine.txt ] || { echo "FAIL: clean deleted a foreign file"; failures=$((failures + 1)); }
"$gf" make "$manifests/smoke.json" --work ours prepare >/dev/null 2>&1
echo keep > ours/mine.txt
check "clean keeps a user's file" 0 "other files are in it" -- "$gf" clean "$manifests/smoke.json" --work ours
[ -s ours/mine.txt ] && [ ! -e ours/tasks ] || { echo "FAIL: clean of ours"; failures=$((failures + 1)); }

# The default walls are cut from a bulk packing, which is refused while it still compresses
# (exit 3, nothing written); deposited walls run on and say that the preparation has not
# converged.
check "bulk walls of a packing still compressing" 3 "still compressing.*raise the preparation strain" -- \
  "$gf" prepare --n 100 --length 12 --pressure 20 --stiffness-number 1e4 --strain 4 --save cell.gfc
[ ! -e cell.gfc ] || { echo "FAIL: a refused prepare left cell.gfc"; failures=$((failures + 1)); }
check "prepare" 0 '"phi_G"' -- "$gf" prepare --n 100 --length 12 --pressure 20 --stiffness-number 1e4 \
  --walls deposit --strain 4 --save cell.gfc --json prep.json
[ -s cell.gfc ] && [ -s prep.json ] || { echo "FAIL: prepare wrote no outputs"; failures=$((failures + 1)); }
# 4 strain from a random start is not enough: said on stderr and in the JSON, not hidden.
grep -q '"converged": false' prep.json && grep -q "warning: .*raise --strain" err.txt ||
  { echo "FAIL: an unconverged prepare is not flagged"; failures=$((failures + 1)); }
check "shear" 0 '"particle_steps_per_s"' -- "$gf" shear --config cell.gfc --strain 2 --discard 0.5 \
  --save sheared.gfc --json shear.json
for key in '"walls"' '"central"' '"global"' '"phi_G"' '"I_G"' '"mu"' '"sem"' '"steps"'; do
  grep -q "$key" shear.json || { echo "FAIL: shear JSON lacks $key"; failures=$((failures + 1)); }
done
check "a guard stops the run, exit 3" 3 "run stopped: overlap" -- "$gf" shear --config cell.gfc --kn 30 \
  --dt-fraction 0.04 --strain 50 --save broken.gfc --json broken.json
[ ! -e broken.gfc ] && [ ! -e broken.json ] || { echo "FAIL: a stopped run left outputs"; failures=$((failures + 1)); }
ls ./*.tmp.* >/dev/null 2>&1 && { echo "FAIL: temporary files left behind"; failures=$((failures + 1)); }

check "to LAMMPS" 0 "granflow -> lammps" -- "$gf" convert sheared.gfc cell.data
check "from LAMMPS" 0 "lammps -> granflow" -- "$gf" convert cell.data back.gfc
check "discard beyond the strain" 2 "discard \(option --discard\): 3 is not below the strain 2" -- \
  "$gf" shear --config cell.gfc --strain 2 --discard 3
check "shear without moving walls" 2 "wall_speed \(option --wall-speed or --shear-rate\): 0 is out of range" -- \
  "$gf" shear --config cell.gfc --wall-speed 0
check "shear a LAMMPS file" 0 '"walls"' -- "$gf" shear --config cell.data --format lammps --strain 1 --discard 0.5
check "VTK" 0 "-> vtk" -- "$gf" convert sheared.gfc cell.vtk
grep -q "POINTS" cell.vtk || { echo "FAIL: VTK has no POINTS"; failures=$((failures + 1)); }
check "convert: unknown output ending" 2 "'cell.xyz': the format is not known from its name; give --to" -- "$gf" convert sheared.gfc cell.xyz
[ ! -e cell.xyz ] || { echo "FAIL: convert wrote a file of unknown format"; failures=$((failures + 1)); }
check "convert: explicit format" 0 "granflow -> granflow" -- "$gf" convert sheared.gfc copy.state --to granflow
check "bad LAMMPS file" 2 "bad.data" -- bash -c "echo garbage > bad.data; '$gf' convert bad.data x.gfc"
check "crosscheck: bad part" 2 "--part: 4 is not a part" -- "$gf" crosscheck --part 4
check "crosscheck: bad friction" 2 "--friction" -- "$gf" crosscheck --part 2 --friction -1
check "crosscheck: a tiny part 2" 0 '"conclusion"' -- "$gf" crosscheck --part 2 --cell-n 100 \
  --cell-length 10 --friction 0.4 --cell-stiffness 1e2 1e3 --equilibrate-strain 2 --cell-strain 2 \
  --discard 0.5 --json cc.json --markdown cc.md
grep -q "## Part 2" cc.md || { echo "FAIL: crosscheck Markdown lacks part 2"; failures=$((failures + 1)); }
check "crosscheck: --from joins results" 0 '"text"' -- "$gf" crosscheck --from cc.json cc.json

# bench/eddm-cache-profile.sh's settings: refused before valgrind is looked for; the
# simulated cache's size names the misses' column.
check "cache profile: bad CACHE_BYTES" 2 "CACHE_BYTES must be a power of two >= 32768, got '1000000'" -- \
  env CACHE_BYTES=1000000 bash "$profile" "$gf" 64
check "cache profile: bad EQUILIBRATE" 2 "EQUILIBRATE must be a whole number of collisions per disk, got '1.5'" -- \
  env EQUILIBRATE=1.5 bash "$profile" "$gf" 64
if command -v valgrind >/dev/null; then
  check "cache profile: a 512 KB cache" 0 "512 KB cache misses/coll" -- \
    env CACHE_BYTES=524288 EQUILIBRATE=1 bash "$profile" "$gf" 64
  grep -qE '^ +64 +[0-9]+ +[0-9]+ +[0-9.]+$' out.txt || { echo "FAIL: cache profile printed no row for N = 64"; failures=$((failures + 1)); }
else
  echo "cli: valgrind not found: the cache profile's runs are not tested"
fi

echo "cli: $passes passed, $failures failed"
[ "$failures" = 0 ]
