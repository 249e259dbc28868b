#!/usr/bin/env bash
# The main job: installs what is missing, builds, then a steady-shear demonstration on the
# paper's H1 cell (N = 800, L = 45): preparation under P_e, constant-volume shear, and the
# wall pressure, mu and I it measures. Outputs go to work/demo/.
set -euo pipefail
cd "$(dirname "$0")/.."
bash scripts/build.sh
out=work/demo
mkdir -p "$out"
gf=build/apps/granflow
echo "== preparing the H1 cell under P_e = 300 (k_n / P = 1e4) ..."
"$gf" prepare --n 800 --length 45 --pressure 300 --stiffness-number 1e4 --strain 30 \
  --save "$out/h1.gfc" --json "$out/prepare.json" >/dev/null
echo "== shearing at constant volume, gamma_w = 1, strain 20 (first 5 discarded) ..."
"$gf" shear --config "$out/h1.gfc" --shear-rate 1 --strain 20 --discard 5 \
  --save "$out/h1-sheared.gfc" --json "$out/shear.json" >/dev/null
python3 - "$out/shear.json" <<'PY' 2>/dev/null || cat "$out/shear.json"
import json, sys
d = json.load(open(sys.argv[1]))
f = lambda k, q: "%.4g +- %.2g" % (d[k][q]["mean"], d[k][q]["sem"])
print("H1 cell: N = %d, L = %g, H = %.3f" % (d["cell"]["N"], d["cell"]["L"], d["cell"]["H"]))
print("wall pressure P      ", f("walls", "P"))
print("wall friction mu     ", f("walls", "mu"))
print("central mu           ", f("central", "mu"))
print("central phi          ", f("central", "phi"))
print("central I            ", f("central", "I"))
print("global phi_G         ", f("global", "phi_G"))
print("global I_G           ", f("global", "I_G"))
print("speed: %.3g particle-steps/s" % d["particle_steps_per_s"])
PY
echo "full results: $out/shear.json"
