#!/usr/bin/env bash
# The main job on its embedded default data: set-up, build, then run it.
set -euo pipefail
cd "$(dirname "$0")/.."
./scripts/setup.sh
./scripts/build.sh
./build/apps/tilth demo --out out/demo "$@"
