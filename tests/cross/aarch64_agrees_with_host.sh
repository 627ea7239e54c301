#!/usr/bin/env bash
# The aarch64 programs (run under qemu-aarch64) give the host build's answers: rths-analyze's
# critical delays for every method, and rths-sim's rig-mode emulation (the controller firmware
# against the simulated specimen). Both are compared number by number within a relative 1e-9; the
# two builds differ only in the last bits of libm and of the instruction selection.
#   aarch64_agrees_with_host.sh SOURCE_DIR HOST_BINARY_DIR AARCH64_BINARY_DIR WORK_DIR
set -euo pipefail
src="$1" host="$2" a64="$3" work="$4"
rm -rf "$work"; mkdir -p "$work"
model="$src/examples/paper_2dof.toml"
compare="/usr/bin/python3 $src/tests/cross/compare_json.py --rel 1e-9"

"$host/analysis_tool/rths-analyze" critical-delay "$model" --json > "$work/analyze.host.json"
qemu-aarch64 "$a64/analysis_tool/rths-analyze" critical-delay "$model" --json > "$work/analyze.aarch64.json"
$compare "$work/analyze.host.json" "$work/analyze.aarch64.json"

for who in host aarch64; do
  exe="$host/host_sim/rths-sim"; run=()
  [ "$who" = aarch64 ] && { exe="$a64/host_sim/rths-sim"; run=(qemu-aarch64); }
  "${run[@]}" "$exe" emulate "$model" --excitation sine-sweep --delay-s 0.002 --mode rig \
    --interlock off --out "$work/sim.$who" >/dev/null
done
$compare "$work/sim.host/summary.json" "$work/sim.aarch64/summary.json"
/usr/bin/python3 "$src/tests/cross/compare_json.py" --rel 1e-9 --csv "$work/sim.host/history.csv" "$work/sim.aarch64/history.csv"
