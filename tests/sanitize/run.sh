#!/usr/bin/env bash
# Builds the whole tree with sanitizers and runs every unit-test group under them (the programs the
# CLI groups start are sanitized too, and inherit the options below).
#   run.sh SOURCE_DIR BINARY_DIR address,undefined|thread
# Any report fails the run: halt_on_error, and -fno-sanitize-recover=all for UBSan.
set -euo pipefail
src="$1" bin="$2" kind="$3"
case "$kind" in
  address,undefined|thread) ;;
  *) echo "run.sh: sanitizers must be address,undefined or thread, got '$kind'" >&2; exit 2 ;;
esac
# Debug (-O0, Eigen's assertions on): a sanitized -O2 build of the Eigen-heavy tests takes three times longer.
cmake -S "$src" -B "$bin" -DCMAKE_BUILD_TYPE=Debug -DRTHS_WERROR=ON -DRTHS_SANITIZE="$kind" \
  -DRTHS_HIL=OFF -DRTHS_BUILD_BENCHMARKS=OFF >/dev/null
cmake --build "$bin" --target rths_unit_tests rths-protocol-vectors -j2
export ASAN_OPTIONS=halt_on_error=1:detect_leaks=1:detect_stack_use_after_return=1:strict_string_checks=1
export UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1
export TSAN_OPTIONS=halt_on_error=1:second_deadlock_stack=1
# RigEmulation is left out: it runs the rig-mode emulation of the other groups (PaperEmulation,
# ActuatorNode, the CLI groups) over long delay sweeps, and takes over 10 minutes at -O0 under ASan.
# Under TSan FaultMatrix is left out too: it is single-threaded (the loop of ActuatorNode, which
# TSan does run, under 16 faults), so TSan has nothing to find there (it takes 134 s under ASan).
# MultiRateAcceptance and MultiRateRig are left out for the same reason as RigEmulation: bisections
# over rig-mode runs (215 + 109 s at -O0 under ASan) of the multi-rate loop and the lifted model that
# MultiRateLoop and MultiRateAnalysis run, sanitized, without the emulated rig.
exclude='^unit\.(RigEmulation|MultiRateAcceptance|MultiRateRig)$'
[ "$kind" = thread ] && exclude='^unit\.(RigEmulation|MultiRateAcceptance|MultiRateRig|FaultMatrix)$'
ctest --test-dir "$bin" -L unit -E "$exclude" --output-on-failure
