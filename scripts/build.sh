#!/usr/bin/env bash
# Configures and builds tilth in ./build (Release). CI=true turns warnings into errors.
#   scripts/build.sh            everything: the libraries, the `tilth` binary and every test
#   scripts/build.sh TARGET...  only these CMake targets (and what they need), e.g. `tilth`
set -euo pipefail
cd "$(dirname "$0")/.."
preset=release
if [ "${CI:-}" = "true" ]; then preset=ci; fi
# Paths inside the repo are hashed relative to it, so any clone reuses the compiler cache.
export CCACHE_BASEDIR="$PWD"
jobs=$(nproc 2>/dev/null || echo 2)
cmake --preset "$preset" >/dev/null
targets=()
for t in "$@"; do targets+=(--target "$t"); done
cmake --build build -j "$jobs" "${targets[@]}"
