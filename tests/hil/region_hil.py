#!/usr/bin/python3
"""Issue 20 over vcan in the VM: two actuators with their own delays and a limit with a threshold per
actuator (rths-analyze limit --per-actuator), rths-controller and rths-actuator over vcan0, one boot.

The frame is examples/two_columns.toml (stories 1 and 3 tested, each on its own actuator). The limit
is the largest box of delays inside the stable region along 1,3 (actuator 1 below 1.66 ms, actuator 2
below 4.97 ms), margin 0.3 ms. Two delay pairs, both different per actuator:
- inside the box, (0.5, 3.5) ms: the run COMPLETES. Actuator 2's delay is beyond actuator 1's
  threshold, so one threshold for both would have tripped: the interlock checks each actuator
  against its own. Each actuator's delay estimate and J1 follow its own delay.
- outside the stable region, (6.0, 1.5) ms: the interlock trips delay_limit.
The same two pairs in bus emulation on the host (rths-sim --mode bus, the node's 100 us sample
lead) give the same verdicts.
Usage: region_hil.py --bin BUILD --work DIR."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hil_common import DT, ROOT, SCALE, hil_args, load_json, rig_pair, rths_analyze, run_vm  # noqa: E402

MODEL = os.path.join(ROOT, "examples", "two_columns.toml")
NODE = f"--dt {DT!r} --idle-exit-s 0.3 --stroke-limit-m 1 --force-limit-n 1e6"
POINTS = [("inside", (0.0005, 0.0035)), ("outside", (0.006, 0.0015))]


def main():
    a, check = hil_args()
    limit = os.path.join(a.work, "limit.json")
    rths_analyze(a.bin, "limit", MODEL, "--per-actuator", "--direction", "1,3", "--margin-s", "0.0003", "--out", limit)
    lim = load_json(limit)
    edges = lim["actuator_tau_s"]
    print(f"limit: actuator 1 below {edges[0] * 1e3:.4f} ms, actuator 2 below {edges[1] * 1e3:.4f} ms, margin {lim['margin_s'] * 1e3:g} ms")
    check(len(edges) == 2 and edges[0] < edges[1], "the limit holds a threshold per actuator, actuator 1's the smaller")

    lines = []
    for tag, (t1, t2) in POINTS:
        lines += rig_pair(tag, "$F/two_columns.toml", "sine-sweep", f"--delay-s {t1!r},{t2!r} {NODE} {SCALE}",
                          f"--dt {DT!r} --duration-s 6 --interlock on --limit $F/limit.json {SCALE} --log $O/{tag}.log")
    out = run_vm(os.path.join(a.work, "vm_run"), lines,
                 [f"{a.bin}/host_sim/rths-controller", f"{a.bin}/host_sim/rths-actuator", MODEL, limit], timeout=900)

    for tag, (t1, t2) in POINTS:
        s = load_json(os.path.join(out, f"{tag}.json"))
        est = s["final_actuator_delay_estimates_s"]
        thr = s.get("actuator_trip_thresholds_s")
        print(f"{tag} ({t1 * 1e3:g}, {t2 * 1e3:g}) ms over vcan: {s['state']} {s['trip_reason'] or ''} "
              f"at {s['trip_time_s']}; delay estimates {[round(e * 1e3, 3) for e in est]} ms, trip thresholds "
              f"{[round(x * 1e3, 4) for x in thr] if thr else thr} ms")
        check(thr is not None and len(thr) == 2 and abs(thr[0] - (edges[0] - lim["margin_s"])) < 1e-12
              and abs(thr[1] - (edges[1] - lim["margin_s"])) < 1e-12, f"{tag}: the controller armed with both thresholds")
        if tag == "inside":
            check(s["state"] == "COMPLETED" and not s["tripped"], f"{tag}: COMPLETED, no trip")
            check(est[1] > thr[0], f"{tag}: actuator 2's estimate {est[1] * 1e3:.3f} ms is beyond actuator 1's threshold "
                                   f"{thr[0] * 1e3:.4f} ms: each actuator is held to its own")
            # The estimate is command -> measured: the delay, the tick and the node's sample lead.
            check(all(d <= e <= d + 2 * DT for d, e in zip((t1, t2), est)),
                  f"{tag}: each estimate is its actuator's delay plus at most two ticks")
            j1 = s["evaluation"]["metrics"]["J1_s"]
            check(all(abs(j - (d + DT)) <= 2 * DT for d, j in zip((t1, t2), j1)),
                  f"{tag}: J1 per actuator {[round(j * 1e3, 4) for j in j1]} ms follows each actuator's own delay")
        else:
            check(s["state"] == "TRIPPED" and s["trip_reason"] == "delay_limit", f"{tag}: TRIPPED on delay_limit")
        # The same pair in bus emulation on the host.
        d = os.path.join(a.work, f"bus_{tag}")
        r = subprocess.run([f"{a.bin}/host_sim/rths-sim", "emulate", MODEL, "--excitation", "sine-sweep", "--delay-s", f"{t1!r},{t2!r}",
                            "--mode", "bus", "--sample-lead-s", "0.0001", *SCALE.split(), "--limit", limit, "--out", d, "--json"],
                           check=True, capture_output=True, text=True)
        e = json.loads(r.stdout[r.stdout.index("{"):])
        check(e["final_state"] == s["state"] and e["trip_reason"] == s["trip_reason"],
              f"{tag}: bus emulation ends the same way ({e['final_state']} {e['trip_reason'] or ''})")
    print(f"{len(check.failures)} failure(s)")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
