#!/usr/bin/env bash
# Cost of rths-log evaluate on a long run (issue 19: a 10-minute 2048 Hz run in < 10 s and < 500 MB):
# a record of MINUTES (default 10) made by repeating El Centro 1940 N-S end to end, a rig-mode run of
# the paper model on it at 1/2048 s (history.csv, 1.2 million rows for 10 minutes), then
# `rths-log evaluate` with and without the report (--out) under /usr/bin/time: wall time and
# maximum resident set size. Then the same run in bus mode with the controller's CAN log
# (--can-log, 2.5 million frames for 10 minutes), and `rths-log evaluate` of the log: the
# controller replayed on it, tick by tick (log_replay.hpp). Not a test of the gate: run it by hand, in a Release tree
# (docs/performance.md has the figures and the command).
#   bash scripts/bench_evaluate.sh [BUILD_DIR] [MINUTES]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-test}"
minutes="${2:-10}"
for exe in rths-sim rths-log; do
  [ -x "$build/host_sim/$exe" ] || { echo "no $build/host_sim/$exe: cmake --build $build --target $exe" >&2; exit 2; }
done
work="$(mktemp -d /tmp/rths_bench_evaluate.XXXXXX)"
trap 'rm -rf "$work"' EXIT
/usr/bin/python3 - "$work/record.csv" "$minutes" data/ground_motions/elcentro_1940_ns_chopra.csv <<'PY'
import sys
out, minutes, src = sys.argv[1], float(sys.argv[2]), sys.argv[3]
rows = [l.strip().split(",") for l in open(src) if not l.startswith("time_s")]
step = float(rows[1][0]) - float(rows[0][0])
n = len(rows)
with open(out, "w") as f:
    f.write("time_s,accel_g\n")
    for k in range(int(minutes * 60 / step) + 1):
        f.write(f"{k * step:.2f},{rows[k % n][1]}\n")
PY
model=examples/paper_2dof.toml
/usr/bin/time -f "rths-sim rig run: %e s, max RSS %M kB" "$build/host_sim/rths-sim" emulate "$model" --excitation "$work/record.csv" \
  --scale-g 0.3 --dt 0.00048828125 --delay-s 0.003 --mode rig --interlock off --out "$work/run" > /dev/null
echo "history.csv: $(($(wc -l < "$work/run/history.csv") - 1)) rows, $(du -m "$work/run/history.csv" | cut -f1) MB"
/usr/bin/time -f "rths-log evaluate (text): %e s, max RSS %M kB" "$build/host_sim/rths-log" evaluate "$work/run/history.csv" \
  --model "$model" > /dev/null
/usr/bin/time -f "rths-log evaluate --out (the report): %e s, max RSS %M kB" "$build/host_sim/rths-log" evaluate \
  "$work/run/history.csv" --model "$model" --out "$work/report" > /dev/null
bench=(--force-lsb-n 0.002 --displacement-lsb-m 2e-6)  # the paper model's bench scale (docs/cli.md)
/usr/bin/time -f "rths-sim bus run with its CAN log: %e s, max RSS %M kB" "$build/host_sim/rths-sim" emulate "$model" \
  --excitation "$work/record.csv" --scale-g 0.3 --dt 0.00048828125 --delay-s 0.003 --mode bus --interlock off "${bench[@]}" \
  --can-log "$work/bus.log" --out "$work/bus" > /dev/null
echo "bus.log: $(wc -l < "$work/bus.log") frames, $(du -m "$work/bus.log" | cut -f1) MB"
replay=(--model "$model" --excitation "$work/record.csv" --scale-g 0.3 --dt 0.00048828125 --interlock off)
/usr/bin/time -f "rths-log evaluate LOG (the replay, text): %e s, max RSS %M kB" "$build/host_sim/rths-log" evaluate \
  "$work/bus.log" "${replay[@]}" > /dev/null
/usr/bin/time -f "rths-log evaluate LOG --out (the replay, the report): %e s, max RSS %M kB" "$build/host_sim/rths-log" evaluate \
  "$work/bus.log" "${replay[@]}" --out "$work/log_report" > /dev/null
