#!/usr/bin/env bash
# Everything cross-built for an aarch64 Linux rig computer (cmake/toolchains/aarch64-linux-gnu.cmake,
# the "aarch64-linux" preset) with warnings as errors; every program checked to be an AArch64 ELF
# that needs only libraries a Debian arm64 system has, and the sizes reported.
#   aarch64_build.sh SOURCE_DIR BINARY_DIR
set -euo pipefail
src="$1" bin="$2"
rm -rf "$bin"
# The programs and the unit tests: the benchmarks and the firmware's build checks are the host
# tree's (the benchmarks are run on the rig computer itself, from its own build).
cmake -S "$src" -B "$bin" -G Ninja --toolchain "$src/cmake/toolchains/aarch64-linux-gnu.cmake" \
  -DCMAKE_BUILD_TYPE=Release -DRTHS_WERROR=ON -DRTHS_BUILD_BENCHMARKS=OFF -DRTHS_BUILD_CHECKS=OFF >/dev/null
cmake --build "$bin" -j"$(nproc)"
programs=(host_sim/rths-controller host_sim/rths-actuator host_sim/rths-log host_sim/rths-sim
          analysis_tool/rths-analyze tests/rths_firmware_tests tests/rths_hal_tests tests/rths_analysis_tests
          tests/rths_host_tests)
fail=0
for p in "${programs[@]}"; do
  machine=$(LC_ALL=C readelf -h "$bin/$p" | sed -n 's/^ *Machine: *//p')
  needed=$(LC_ALL=C readelf -d "$bin/$p" | sed -n 's/.*Shared library: \[\(.*\)\]/\1/p' | tr '\n' ' ')
  if [ "$machine" != "AArch64" ]; then echo "FAIL $p: machine '$machine'"; fail=1; continue; fi
  for lib in $needed; do
    [ -e "/usr/lib/aarch64-linux-gnu/$lib" ] || { echo "FAIL $p needs $lib, which no arm64 package here provides"; fail=1; }
  done
  echo "ok   $p: $machine, needs $needed"
done
aarch64-linux-gnu-size "${programs[@]/#/$bin/}"
exit $fail
