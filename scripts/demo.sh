#!/usr/bin/env bash
# The main job on its embedded default data: set-up, build, then the paper's calibration story on
# the DEM at reduced fidelity (`tilth reproduce`: static stage on the shear-box and triaxial data,
# undamped soil-bin baseline, diagnosis, the top effect added and refitted; about 5-6 minutes on
# 2 cores). The report lands in out/reproduce_reduced/report.{md,html,json}.
# `./scripts/demo.sh --resume` continues an interrupted run from its run store.
# The quick settle-and-cut demonstration of the solver alone is `./build/apps/tilth demo`.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
./build/apps/tilth reproduce --fidelity reduced --out out/reproduce_reduced "$@"
