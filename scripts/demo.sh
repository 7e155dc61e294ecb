#!/usr/bin/env bash
# The main job on its embedded default data: set-up, a build of the `tilth` binary alone (the tests
# are built by scripts/test.sh), then the paper's calibration story on the DEM at reduced fidelity
# (`tilth reproduce`: static stage on the shear-box and triaxial data, undamped soil-bin baseline,
# diagnosis, its top-ranked effect (the damping line) added and refitted; its runs and time are in
# docs/measurements.md).
# The report lands in out/reproduce_reduced/report.{md,html,json}.
# A second run (or one after an interruption) resumes from the run store in that directory: no
# finished simulation is redone. Remove out/reproduce_reduced to start afresh.
# The quick settle-and-cut demonstration of the solver alone is `./build/apps/tilth demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh tilth
out=out/reproduce_reduced
resume=()
if [ -d "$out/store" ] && [[ " $* " != *" --resume "* ]]; then resume=(--resume); fi
./build/apps/tilth reproduce --fidelity reduced --out "$out" "${resume[@]}" "$@"
