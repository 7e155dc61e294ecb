#!/usr/bin/env bash
# DEM twin test of issue 5 at reduced fidelity (a benchmark, not in ctest: ~10 min on 2 busy cores).
# Data: dem.shear_box at known E_c 2.2e6 Pa, pb_tau 1e4 Pa (pb_sigma = 2 pb_tau), mu 0.6, three
# normal stresses, peak + residual shear stress + shear stiffness, 2% noise (spec.json).
# Fit: job.json, LM from starts ~25% off, pb_sigma tied to 2 pb_tau. The job seed (7) equals the
# data's model seed: common random numbers (the same packing), stated here and in the report.
# Usage: tests/bench/dem_twin_shear_box/run.sh [TILTH] [OUT]   → prints truth vs fit vs interval.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
tilth="${1:-$here/../../../build/apps/tilth}"
out="${2:-$(mktemp -d /tmp/tilth_dem_twin.XXXXXX)}"
mkdir -p "$out"
cp "$here/spec.json" "$here/job.json" "$out/"
cd "$out"
"$tilth" synthesize spec.json --out data.json --quiet --threads 2
"$tilth" fit job.json --out fit --threads 2 --store none --quiet
python3 - <<'PY'
import json
f = json.load(open("fit/fit.json"))
truth = {"E_c": 2.2e6, "pb_tau": 1e4, "mu": 0.6}
for p in f["parameters"]:
    n = p["name"]
    if n not in truth:
        continue
    t = truth[n]
    lo, hi = p["interval"] if "interval" in p else (p.get("interval_lo"), p.get("interval_hi"))
    print(f"{n}: truth {t:.4g} fit {p['value']:.4g} ({100*(p['value']/t-1):+.1f}%) 95% [{lo:.4g}, {hi:.4g}] "
          f"inside={lo <= t <= hi} identified={p.get('identified')}")
print("simulations", f.get("simulations"), "wall_s", f.get("wall_s"), "chi2", f.get("chi2"), "p", f.get("p_value"))
PY
