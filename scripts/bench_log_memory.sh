#!/usr/bin/env bash
# Memory benchmark of rths-log (issue 16, point 5): a realistic log of SIZE_MB (default 1024) in
# /tmp, a 2048 Hz rths bus (Command1 T and Feedback1 R every tick, real frames with their CRCs and
# counters, taken from the fuzz corpus), then `rths-log summary` and `decode` under
# /usr/bin/time -v; prints the maximum resident set size of each. Not a test of the gate: run it by
# hand, in a Release tree (docs/performance.md has the figures and the command).
#   bash scripts/bench_log_memory.sh [BUILD_DIR] [SIZE_MB]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-rel}"
size_mb="${2:-1024}"
exe="$build/host_sim/rths-log"
[ -x "$exe" ] || { echo "no $exe: cmake --build $build --target rths-log" >&2; exit 2; }
log="$(mktemp /tmp/rths_bench_log.XXXXXX)"
trap 'rm -f "$log" "$log.out"' EXIT

# 16 ticks of 0x100 (T) / 0x101 (R) frames with counters 0..15, repeated with the timestamps of a
# 2048 Hz tick: one second of text is built once and only its seconds field changes.
python3 - "$log" "$size_mb" tests/fuzz/corpus/candump_log/controller_start.log <<'PY'
import sys
out, size_mb, corpus = sys.argv[1], int(sys.argv[2]), sys.argv[3]
frames = [l.split()[2] for l in open(corpus) if l.split()[2][:4] in ("100#", "101#")]
cmd = [f for f in frames if f.startswith("100#")][:16]
fb = [f for f in frames if f.startswith("101#")][:16]
assert len(cmd) == 16 and len(fb) == 16
second = []
for k in range(2048):
    us = k * 1000000 // 2048
    second.append("(@.%06d) vcan0 %s T\n(@.%06d) vcan0 %s R\n" % (us, cmd[k % 16], us + 100, fb[k % 16]))
template = "".join(second)
target = size_mb * 1024 * 1024
written, s = 0, 1700000000
with open(out, "w") as f:
    while written < target:
        block = template.replace("@", "%010d" % s)
        f.write(block)
        written += len(block)
        s += 1
PY
echo "log: $(stat -c %s "$log") bytes, $(wc -l < "$log") lines"

measure() {
  local what="$1"; shift
  /usr/bin/time -v "$@" 2> "$log.time" > /dev/null || { cat "$log.time" >&2; exit 1; }
  local rss wall
  rss="$(awk -F': ' '/Maximum resident set size/ {print $2}' "$log.time")"
  wall="$(awk -F': ' '/Elapsed \(wall clock\)/ {print $2}' "$log.time")"
  printf '%-34s max RSS %6.1f MB, wall %s\n' "$what" "$(echo "$rss / 1024" | bc -l)" "$wall"
  rm -f "$log.time"
}
measure "rths-log summary" "$exe" summary "$log"
measure "rths-log decode (to stdout)" "$exe" decode "$log"
measure "rths-log decode --message --out" "$exe" decode "$log" --message Feedback1 --out "$log.out"
