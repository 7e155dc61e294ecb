#!/usr/bin/env bash
# DEM twin test of issue 5 at reduced fidelity, by hand. The same spec.json and job.json are run by
# the ctest `apps_test_dem_twin_shear_box` (label "slow"); this script prints the figures and lets
# you try another noise seed.
# Data: dem.shear_box at known E_c 2.2e6 Pa, pb_tau 1e4 Pa (pb_sigma = 2 pb_tau), mu 0.6, three
# normal stresses, peak + residual shear stress + shear stiffness, 2% noise (spec.json, seed 11).
# Fit: job.json, LM from starts ~25% off, pb_sigma tied to 2 pb_tau. The job seed (7) equals the
# data's model seed: common random numbers (the same packing), stated here and in the report.
# Usage: tests/bench/dem_twin_shear_box/run.sh [TILTH] [OUT] [NOISE_SEED]
#        THREADS=1 ... to run on one core (default 2)   → prints truth vs fit vs interval.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
tilth="$(realpath "${1:-$here/../../../build/apps/tilth}")"
out="${2:-$(mktemp -d /tmp/tilth_dem_twin.XXXXXX)}"
noise_seed="${3:-}"
threads="${THREADS:-2}"
mkdir -p "$out"
cp "$here/spec.json" "$here/job.json" "$out/"
cd "$out"
if [ -n "$noise_seed" ]; then
  python3 - "$noise_seed" <<'PY'
import json, sys
s = json.load(open("spec.json"))
s["seed"] = int(sys.argv[1])
json.dump(s, open("spec.json", "w"), indent=2)
PY
fi
start=$(date +%s)
"$tilth" synthesize spec.json --out data.json --quiet --threads "$threads"
"$tilth" fit job.json --out fit --threads "$threads" --store none --quiet
echo "noise seed $(python3 -c 'import json; print(json.load(open("spec.json"))["seed"])'), threads $threads, total wall $(( $(date +%s) - start )) s"
python3 - <<'PY'
import json
f = json.load(open("fit/fit.json"))
truth = {"E_c": 2.2e6, "pb_tau": 1e4, "mu": 0.6}
for p in f["parameters"]:
    n = p["name"]
    if n not in truth:
        continue
    t = truth[n]
    lo, hi = p["interval"]
    print(f"{n}: truth {t:.4g} fit {p['value']:.4g} ({100*(p['value']/t-1):+.1f}%) 95% [{lo:.4g}, {hi:.4g}] "
          f"inside={lo <= t <= hi} identified={p.get('identified')}")
print("simulations", f.get("simulations"), "wall_s", f.get("wall_s"), "chi2", f.get("chi2"), "p", f.get("p_value"))
PY
