#!/usr/bin/env bash
# Every test, from a fresh Debian 12 machine (as root): install, build with warnings as errors, run
# every test through ctest, two at a time, but the 10-minute soak (label soak: about 17 min of wall
# time here; run it with `ctest --test-dir build-test -L soak`). .ci/run runs exactly this.
#   bash scripts/test.sh           the whole gate (tree build-test)
#   bash scripts/test.sh --quick   everyday work: the unit tests alone (label unit), in a clang -O1
#                                  tree with Eigen's assertions on and no benchmarks (build-quick)
# ctest's own summary closes the run; docs/validation.md has the time per label.
set -euo pipefail
cd "$(dirname "$0")/.."
jobs="$(nproc)"

bash scripts/setup.sh
. scripts/ccache.sh

if [ "${1:-}" = --quick ]; then
  # clang: it compiles the Eigen-heavy files 20-27 % faster than g++ at -O1 (docs/validation.md),
  # and it is the compiler of the ASan tree, so its warnings show up here first. Precompiled
  # headers on, ccache or not: this tree stays where it is, so they are cache hits for it too.
  # A tree configured with another compiler (g++, before the quick tier was clang) starts afresh:
  # CMake would reset its cache for the new compiler and lose the options below.
  if [ -f build-quick/CMakeCache.txt ] && ! grep -q '^CMAKE_CXX_COMPILER:[A-Z]*=.*clang++$' build-quick/CMakeCache.txt; then
    rm -rf build-quick
  fi
  cmake -S . -B build-quick -G Ninja -DCMAKE_CXX_COMPILER=clang++ -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-O1 -DRTHS_WERROR=ON \
    -DRTHS_BUILD_BENCHMARKS=OFF -DRTHS_BUILD_CHECKS=OFF -DRTHS_HIL=OFF -DRTHS_PCH=ON >/dev/null
  cmake --build build-quick -j"$jobs"
  exec ctest --test-dir build-quick --output-on-failure -L '^unit$' -j"$jobs"
fi
[ $# -eq 0 ] || { echo "usage: bash scripts/test.sh [--quick]" >&2; exit 2; }
cmake -S . -B build-test -G Ninja -DCMAKE_BUILD_TYPE=Release -DRTHS_WERROR=ON >/dev/null
cmake --build build-test -j"$jobs"
# The long tests (the sanitizer, fuzz and cross trees' builds, the HIL VMs) carry a COST, so ctest
# starts them first; a build inside a test uses both cores, a HIL VM one.
ctest --test-dir build-test --output-on-failure -LE soak -j"$jobs"
