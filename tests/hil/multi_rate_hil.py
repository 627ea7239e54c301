#!/usr/bin/python3
"""The multi-rate loop over vcan in the VM (issue 7, acceptance): the paper 2-DOF model with the
control tick dt = 1/2048 s and the integration step Delta t = 10 dt (rths-controller --substeps 10,
predictor-corrector order 3), rths-actuator as the rig.

1. One VM boot with the interlock on and the multi-rate limit (rths-analyze limit --substeps 10,
   margin 1 ms), El Centro N-S at 0.5 g for 8 s: at 2 ms and at tau_cr - margin - 0.1 ms the run
   completes; at tau_cr + 0.5 ms it trips delay_limit before |x1| or |x2| reaches 1.5 x the
   no-delay peak (rths-sim emulate --mode rig at zero delay). At 2 ms the commands rths-actuator
   received (its candump log, decoded by rths-log) are as smooth as the single-rate loop's at dt:
   largest increment and second difference against rths-sim's single-rate run, with room for the
   protocol's 2 um quantisation; holding each target would step 10 x.
2. The delay at which the loop goes unstable, interlock off: bisected over VM boots as in
   table5_hil.py (free vibration after a ground pulse, log-peak slope of x1), against the
   multi-rate tau_cr from rths-analyze critical-delay --substeps 10. Bar: 0.3 ms.
Usage: multi_rate_hil.py --bin BUILD --work DIR [--steps 7]
Writes DIR/multi_rate.json; exit 1 when a check fails."""
import argparse
import csv
import io
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import table5_hil  # noqa: E402  (the pulse, the growth rate, the bisection step)
from hil_common import DT, ROOT, SCALE, Checks, load_json, rig_pair, rths_analyze, run_vm  # noqa: E402

RATE = "--substeps 10 --command-order 3 --target-latency-ticks 0"
MODEL = os.path.join(ROOT, "examples", "paper_2dof.toml")
RECORD = os.path.join(ROOT, "data", "ground_motions", "elcentro_1940_ns_chopra.csv")
MARGIN = 0.001


def smoothness(values):
    inc = max(abs(b - a) for a, b in zip(values, values[1:]))
    second = max(abs(c - 2 * b + a) for a, b, c in zip(values, values[1:], values[2:]))
    return inc, second


def single_rate_smoothness(bin_dir, work, delay):
    """The commands of the single-rate loop at dt (rths-sim, rig mode) over the run: the reference."""
    out = os.path.join(work, "single_rate")
    subprocess.run([f"{bin_dir}/host_sim/rths-sim", "emulate", MODEL, "--excitation", RECORD, "--scale-g", "0.5",
                    "--delay-s", repr(delay), "--dt", repr(DT), "--mode", "rig", "--interlock", "off", "--out", out],
                   check=True, capture_output=True, text=True)
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))
    return smoothness([float(r["command1_m"]) for r in rows if float(r["time_s"]) <= 8.0])


def received_commands(bin_dir, log):
    """Displacement of every command frame rths-actuator received while the controller was RUNNING."""
    out = subprocess.run([f"{bin_dir}/host_sim/rths-log", "decode", log, "--message", "Command1", *SCALE.split()],
                         check=True, capture_output=True, text=True).stdout
    rows = list(csv.DictReader(io.StringIO(out)))
    running = [r for r in rows if r["direction"] == "R" and r["result"] == "ok" and r["ControllerState"] == "2"]
    counters = [int(r["Counter"]) for r in running]
    gaps = sum(1 for a, b in zip(counters, counters[1:]) if (b - a) % 16 != 1)
    return [float(r["Displacement1"]) for r in running], gaps


def no_delay_peaks(bin_dir, work):
    out = os.path.join(work, "no_delay")
    subprocess.run([f"{bin_dir}/host_sim/rths-sim", "emulate", MODEL, "--excitation", RECORD, "--scale-g", "0.5",
                    "--delay-s", "0", "--dt", repr(DT), "--mode", "rig", "--interlock", "off", *RATE.split(),
                    "--out", out, "--json"], check=True, capture_output=True, text=True)
    s = json.load(open(os.path.join(out, "summary.json")))
    return s["peak_abs_disp_m"]


def interlock_boot(bin_dir, work, limit, cases):
    lines = []
    for tag, delay in cases:
        lines += rig_pair(tag, "$F/paper_2dof.toml", "$F/record.csv",
                          f"--scale-g 0.5 --dt {DT!r} --delay-s {delay:.7f} {SCALE} --idle-exit-s 0.3 --stroke-limit-m 1 "
                          f"--force-limit-n 1e6 --json $O/{tag}.actuator.json --log $O/{tag}.actuator.log",
                          f"--scale-g 0.5 --dt {DT!r} --duration-s 8 {RATE} --limit $F/limit.json --stroke-limit-m 1 "
                          f"--force-limit-n 1e6 {SCALE}")
    files = [f"{bin_dir}/host_sim/rths-controller", f"{bin_dir}/host_sim/rths-actuator", MODEL, limit, f"{RECORD}=/hil/bin/record.csv"]
    out = run_vm(os.path.join(work, "interlock"), lines, files)
    return {tag: (load_json(os.path.join(out, f"{tag}.json")), load_json(os.path.join(out, f"{tag}.actuator.json")))
            for tag, _ in cases}


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--steps", type=int, default=7)
    ap.add_argument("--tolerance-ms", type=float, default=0.3)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    check = Checks()

    tau_cr = json.loads(rths_analyze(a.bin, "critical-delay", MODEL, "--dt", repr(DT), *RATE.split(), "--json"))["results"][0]["tau_cr_s"]
    limit = os.path.join(a.work, "limit.json")
    rths_analyze(a.bin, "limit", MODEL, "--dt", repr(DT), *RATE.split(), "--margin-s", repr(MARGIN), "--out", limit)
    print(f"multi-rate tau_cr {1e3 * tau_cr:.4f} ms (rths-analyze, {RATE}); limit trips at {1e3 * (tau_cr - MARGIN):.4f} ms")
    report = {"tau_cr_s": tau_cr, "margin_s": MARGIN}

    # 1. The interlock with the multi-rate limit.
    peak0 = no_delay_peaks(a.bin, a.work)
    # The rig adds to the actuator's delay: rths-actuator samples its feedback 0.1 ms before the
    # controller's tick (--sample-lead-s) and the answer crosses the bus, so the loop delay the
    # interlock sees is about 0.11 ms longer (docs/validation.md). "below" is 0.25 ms under the
    # threshold in actuator delay, hence about 0.14 ms under it in loop delay.
    cases = [("small", 0.002), ("below", tau_cr - MARGIN - 0.00025), ("above", tau_cr + 0.0005)]
    runs = interlock_boot(a.bin, a.work, limit, cases)
    report["interlock"] = {}
    for tag, delay in cases:
        c, act = runs[tag]
        x1 = c["peak_abs_numerical_disp_m"]
        x2 = max(act["peak_abs_physical_disp_m"])
        report["interlock"][tag] = {"delay_s": delay, "state": c["state"], "trip_reason": c["trip_reason"],
                                    "trip_time_s": c["trip_time_s"], "peak_x1_m": x1, "peak_x2_m": x2,
                                    "no_delay_peak_m": peak0, "loop": c["loop"]}
        print(f"{tag}: delay {1e3 * delay:.3f} ms -> {c['state']} {c['trip_reason'] or ''}; peak x1 {x1 / peak0[0]:.3f}, "
              f"x2 {x2 / peak0[1]:.3f} x the no-delay peak", flush=True)
        check(c["loop"]["substeps"] == 10 and c["loop"]["late_blocks"] == 0, f"{tag}: ran with 10 substeps, no late target")
        if tag == "above":
            check(c["state"] == "TRIPPED" and c["trip_reason"] == "delay_limit", f"{tag}: tripped delay_limit")
        else:
            check(c["state"] == "COMPLETED", f"{tag}: completed without a trip")
        check(x1 < 1.5 * peak0[0] and x2 < 1.5 * peak0[1], f"{tag}: |x1|, |x2| below 1.5 x the no-delay peaks")

    # The commands the actuator received at 2 ms, against the single-rate loop's.
    lsb = 2e-6
    ref_inc, ref_second = single_rate_smoothness(a.bin, a.work, 0.002)
    cmds, gaps = received_commands(a.bin, os.path.join(a.work, "interlock", "vm", "files", "small.actuator.log"))
    inc, second = smoothness(cmds)
    report["smoothness"] = {"frames": len(cmds), "counter_gaps": gaps, "largest_increment_m": inc, "largest_second_difference_m": second,
                            "single_rate_increment_m": ref_inc, "single_rate_second_difference_m": ref_second}
    print(f"received commands: {len(cmds)} frames, {gaps} counter gaps; largest increment {inc * 1e6:.1f} um "
          f"({inc / ref_inc:.3f} x the single-rate loop's), second difference {second * 1e6:.1f} um ({second / ref_second:.2f} x)")
    check(gaps == 0 and len(cmds) > 8 * 2048 - 100, "small: every command frame of the run received, in order")
    check(inc <= 1.1 * ref_inc + lsb, "small: no step: largest increment within 1.1 x the single-rate loop's + 1 LSB")
    check(second <= 2.0 * ref_second + 2 * lsb, "small: largest second difference within 2 x the single-rate loop's + 2 LSB")

    # 2. The instability delay, bisected.
    table5_hil.pulse_csv(a.work)
    lo, hi = 0.7 * tau_cr, 1.3 * tau_cr
    report["bisection"] = []
    for step in range(a.steps):
        mid = 0.5 * (lo + hi)
        unstable, info = table5_hil.run_step(a.bin, a.work, step, [("paper", MODEL, mid)], controller_args=RATE)["paper"]
        report["bisection"].append(info)
        print(f"step {step}: delay {1e3 * mid:.3f} ms -> {'unstable' if unstable else 'stable'} "
              f"(growth {info['growth_rate_per_s']})", flush=True)
        if unstable:
            hi = mid
        else:
            lo = mid
    hil = 0.5 * (lo + hi)
    report["hil_instability_delay_s"], report["bracket_s"] = hil, [lo, hi]
    print(f"HIL instability delay {1e3 * hil:.3f} ms (between {1e3 * lo:.3f} and {1e3 * hi:.3f}), "
          f"multi-rate tau_cr {1e3 * tau_cr:.3f} ms: {1e3 * (hil - tau_cr):+.3f} ms")
    check(abs(hil - tau_cr) <= 1e-3 * a.tolerance_ms, f"HIL instability delay within {a.tolerance_ms} ms of tau_cr")
    json.dump(report, open(os.path.join(a.work, "multi_rate.json"), "w"), indent=2)
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
