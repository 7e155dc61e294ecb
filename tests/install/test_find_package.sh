#!/usr/bin/env bash
# Installs the build tree into a fresh prefix, then configures, builds and runs a program outside
# the tree (consumer/) that finds the package with find_package(tilth REQUIRED) and links
# tilth::tilth_calibration. Checks what the installed binary and the program print against values
# computed here independently (awk's exp, the NIST SHA-256 vector of "abc").
#   test_find_package.sh BUILD_DIR CXX_COMPILER PROJECT_VERSION
set -euo pipefail
build="$1" cxx="$2" version="$3"
here="$(cd "$(dirname "$0")" && pwd)"
tmp="$(mktemp -d "${TMPDIR:-/tmp}/tilth_install_XXXXXX")"
fail() { echo "test_find_package: $*" >&2; echo "test_find_package: kept $tmp" >&2; exit 1; }

cmake --install "$build" --prefix "$tmp/prefix" > "$tmp/install.log" || fail "cmake --install failed (see $tmp/install.log)"
[ -x "$tmp/prefix/bin/tilth" ] || fail "no bin/tilth installed"
for h in tilth/solver/version.hpp tilth/calibration/diagnosis/distributions.hpp tilth/calibration/reproduce/sha256.hpp; do
  [ -f "$tmp/prefix/include/$h" ] || fail "header $h not installed"
done
config="$(find "$tmp/prefix" -name tilthConfig.cmake)"
[ -n "$config" ] && [ -f "$(dirname "$config")/tilthConfigVersion.cmake" ] || fail "no tilthConfig.cmake + tilthConfigVersion.cmake"

got="$("$tmp/prefix/bin/tilth" --version | head -n 1)"
[ "$got" = "tilth $version" ] || fail "installed tilth --version printed '$got', expected 'tilth $version'"

cmake -S "$here/consumer" -B "$tmp/consumer" -DCMAKE_PREFIX_PATH="$tmp/prefix" -DCMAKE_CXX_COMPILER="$cxx" \
  -DCMAKE_BUILD_TYPE=Release -DEXPECTED_VERSION="$version" > "$tmp/configure.log" 2>&1 ||
  fail "configuring the consumer failed (see $tmp/configure.log)"
cmake --build "$tmp/consumer" > "$tmp/build.log" 2>&1 || fail "building the consumer failed (see $tmp/build.log)"
out="$("$tmp/consumer/tilth_consumer")" || fail "the consumer failed"

want_p="$(awk 'BEGIN { printf "%.12g", exp(-10) }')"  # P(χ²₂ > x) = exp(−x/2)
expect_line() { grep -qxF "$1" <<< "$out" || fail "expected the line '$1' in:"$'\n'"$out"; }
expect_line "chi2_upper_tail(20, 2) = $want_p"
expect_line "sha256(abc) = ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad"
expect_line "solver version = $version"
echo "$out"
echo "test_find_package: installed into a temporary prefix; find_package(tilth) built and ran the consumer"
rm -rf "$tmp"
