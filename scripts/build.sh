#!/usr/bin/env bash
# Configures and builds tilth in ./build (Release). CI=true turns warnings into errors.
set -euo pipefail
cd "$(dirname "$0")/.."
preset=release
if [ "${CI:-}" = "true" ]; then preset=ci; fi
# Paths inside the repo are hashed relative to it, so any clone reuses the compiler cache.
export CCACHE_BASEDIR="$PWD"
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset "$preset" >/dev/null
cmake --build build -j "$jobs"
