#!/usr/bin/env bash
# The main job on its embedded default data: set-up, build, then the paper's calibration story on
# the DEM at reduced fidelity (`tilth reproduce`: static stage on the shear-box and triaxial data,
# undamped soil-bin baseline, diagnosis, its top-ranked effect (the damping line) added and refitted; each soil-bin
# prediction averages four DEM specimens: about 1,200 DEM runs; its time is in
# docs/measurements.md).
# The report lands in out/reproduce_reduced/report.{md,html,json}.
# A second run (or one after an interruption) resumes from the run store in that directory: no
# finished simulation is redone. Remove out/reproduce_reduced to start afresh.
# The quick settle-and-cut demonstration of the solver alone is `./build/apps/tilth demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
out=out/reproduce_reduced
resume=()
if [ -d "$out/store" ] && [[ " $* " != *" --resume "* ]]; then resume=(--resume); fi
./build/apps/tilth reproduce --fidelity reduced --out "$out" "${resume[@]}" "$@"
