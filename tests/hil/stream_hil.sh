#!/usr/bin/env bash
# rths-controller --stream against the preloaded record, over vcan0 in the qemu VM: the paper's 2-DOF
# model, El Centro at 0.5 g, 2 ms delay, interlock on, dt = 1/2048 s, 20 s (40960 ticks: the 16384-sample
# ring is refilled while the run goes on), run twice in one VM (the
# actuator restarted for each). The streamed record (a feeder thread resampling it to the tick into
# the firmware's StreamedGroundMotion ring) must give the same run as the preloaded one: the same
# ticks, each tick's ground sample equal (to 1e-12 of the peak: the two interpolations round alike but
# for the last bit), every sample fed, no underrun. x1 is compared too, loosely: the two runs are not
# bit-identical over the bus (the actuator samples the specimen by its own clock, and the feeder
# thread shifts the virtual time a little, so a 2 um feedback step can land one tick apart; the first
# try saw 1.4e-4 relative RMS), so within 1e-3 relative RMS (paper_hil's agree case allows 2 %).
#   stream_hil.sh --bin BUILD_DIR --work DIR
set -euo pipefail
. "$(dirname "$0")/lib.sh"
hil_args stream_hil.sh "" "$@"
[ ${#hil_rest[@]} -eq 0 ] || { echo "stream_hil.sh: unknown argument ${hil_rest[0]}" >&2; exit 2; }
duration=20
"$bin/analysis_tool/rths-analyze" limit "$model" --dt "$dt" --margin-s 0.001 --out "$work/limit.json" >/dev/null

cat > "$work/guest.sh" <<GUEST
cd "\$TMPDIR"
cp "\$RTHS_HIL_FILES/limit.json" .
for run in preloaded streamed; do
  opt=""; [ \$run = streamed ] && opt=--stream
  rths-actuator \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv --scale-g 0.5 \
    --delay-s 0.002 --dt $dt ${scale[*]} --idle-exit-s 0.5 --max-run-s 60 > \$RTHS_HIL_OUT/actuator-\$run.out 2>&1 &
  apid=\$!
  rths-controller \$RTHS_HIL_FILES/paper_2dof.toml --can vcan0 --excitation \$RTHS_HIL_FILES/elcentro.csv --scale-g 0.5 \
    --dt $dt --duration-s $duration ${scale[*]} --interlock on --limit limit.json \$opt \
    --json \$RTHS_HIL_OUT/controller-\$run.json --history \$RTHS_HIL_OUT/controller-\$run.csv > \$RTHS_HIL_OUT/controller-\$run.out 2>&1
  echo \$? > \$RTHS_HIL_OUT/controller-\$run.rc
  wait \$apid
done
exit 0
GUEST

hil_vm --timeout 900 -- "$work/limit.json"
out="$work/vm/files"
cat "$out"/controller-*.out || true
/usr/bin/python3 - "$out" "$duration" <<'PY' | tee "$work/result.txt"
import csv, json, math, sys
out, duration = sys.argv[1], float(sys.argv[2])
failures = []
def check(ok, what):
    print(("ok   " if ok else "FAIL ") + what)
    if not ok:
        failures.append(what)
def hist(run):
    with open(f"{out}/controller-{run}.csv") as f:
        return [(float(r["time_s"]), float(r["x1_m"]), float(r["command_m"]), int(r["state"]), float(r["ground_mps2"]))
                for r in csv.DictReader(f)]
j = {run: json.load(open(f"{out}/controller-{run}.json")) for run in ("preloaded", "streamed")}
rc = {run: open(f"{out}/controller-{run}.rc").read().strip() for run in j}
for run in j:
    print(f"{run}: exit {rc[run]}, {j[run]['state']}, {j[run]['ticks']} ticks, ground {j[run]['ground']}")
    check(rc[run] == "0" and j[run]["state"] == "COMPLETED", f"{run}: COMPLETED")
g = j["streamed"]["ground"]
check(g["source"] == "streamed" and j["preloaded"]["ground"]["source"] == "preloaded", "the two runs used the two sources")
check(g["pushed"] == g["stream_samples"] == round(duration / 4.8828125e-4) > g["stream_capacity"] and g["underruns"] == 0
      and g["overflows"] == 0,
      f"every sample of the {duration:.0f} s record fed ({g['pushed']} of {g['stream_samples']}), no underrun, no overflow")
a, b = hist("preloaded"), hist("streamed")
check(len(a) == len(b) and len(a) > 0, f"the same number of ticks ({len(a)}, {len(b)})")
n = min(len(a), len(b))
check(all(abs(a[i][0] - b[i][0]) < 1e-9 and a[i][3] == b[i][3] for i in range(n)), "the same tick times and states")
gpeak = max(abs(a[i][4]) for i in range(n))
gdiff = max(abs(a[i][4] - b[i][4]) for i in range(n))
print(f"ground: largest difference {gdiff:.3e} m/s^2 of a peak {gpeak:.4f} m/s^2 over {n} ticks")
check(gpeak > 4.0 and gdiff <= 1e-12 * gpeak, "every tick's ground sample is the same in both runs")
for col, name in ((1, "x1"), (2, "command")):
    se = sum((a[i][col] - b[i][col]) ** 2 for i in range(n))
    sr = sum(a[i][col] ** 2 for i in range(n))
    rel = math.sqrt(se / sr) if sr > 0 else float("inf")
    peak = max(abs(a[i][col] - b[i][col]) for i in range(n))
    print(f"{name}: relative RMS difference {rel:.3e}, largest difference {peak:.3e} m, peak |{name}| {math.sqrt(max(a[i][col] ** 2 for i in range(n))):.5f} m")
    check(sr > 0 and rel <= 1e-3, f"{name} of the streamed run agrees with the preloaded run's (relative RMS <= 1e-3)")
sys.exit(1 if failures else 0)
PY
