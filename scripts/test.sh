#!/usr/bin/env bash
# Every test, from a fresh Debian 12 machine (as root): install, build with warnings as errors,
# run every test through ctest but the 10-minute soak (label soak: about 17 min of wall time here,
# more than CI's budget leaves; run it with `ctest --test-dir build-test -L soak`).
# .ci/run runs exactly this.
set -euo pipefail
cd "$(dirname "$0")/.."

bash scripts/setup.sh
cmake -S . -B build-test -DCMAKE_BUILD_TYPE=Release -DRTHS_WERROR=ON >/dev/null
cmake --build build-test -j"$(nproc)"
ctest --test-dir build-test --output-on-failure -LE soak
