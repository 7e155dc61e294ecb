#!/usr/bin/env bash
# Installs, with apt-get only, the Debian packages tilth needs that are missing. Safe to run twice:
# a machine that already has everything runs no apt-get at all.
set -euo pipefail

packages=(
  build-essential cmake pkg-config ccache
  libeigen3-dev libnlopt-dev libnlopt-cxx-dev libceres-dev libhdf5-dev nlohmann-json3-dev
  libcli11-dev libfmt-dev libgtest-dev libgmock-dev libbenchmark-dev libboost-dev libssl-dev
  libopenmpi-dev openmpi-bin gnuplot-nox libcmark-gfm-dev libcmark-gfm-extensions-dev
  chromium
)

missing=()
for p in "${packages[@]}"; do
  if ! dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed"; then
    missing+=("$p")
  fi
done

if [ ${#missing[@]} -eq 0 ]; then
  echo "setup: all ${#packages[@]} packages present"
  exit 0
fi

echo "setup: installing ${missing[*]}"
SUDO=""
if [ "$(id -u)" -ne 0 ]; then SUDO="sudo"; fi
export DEBIAN_FRONTEND=noninteractive
$SUDO apt-get update -qq
$SUDO apt-get install -y -qq --no-install-recommends "${missing[@]}"
