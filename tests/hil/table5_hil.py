#!/usr/bin/python3
"""A virtual version of the paper's Table 5 (issue 4, section 6) over vcan in the VM.

For the experiment frame (mP = 5.28 kg, 5.8 Hz, 4.4 %) with several numerical masses mN, bisect the
actuator delay at which the HIL loop (rths-controller + rths-actuator over vcan0, interlock off,
stroke limit on) goes unstable, and set it beside rths-analyze's discrete tau_cr at dt = 1/2048 s.
Each bisection step boots the VM once and runs every mass in it. A run is unstable when the
stroke limit trips or the envelope of x1 grows (log-peak slope over the free vibration after a
ground pulse > 0).
With --servo-mass M (issue 17) one more case runs in each boot: the frame at mN = M behind a
first-order servo of --servo-time-constant-s, written into the model's [actuator] table, so that
rths-actuator emulates it and rths-analyze's rig-loop method analyses it; its delay is set beside
the rig-loop tau_cr.
Usage: table5_hil.py --bin BUILD --work DIR [--masses 15,25,35] [--steps 6] [--servo-mass M --servo-time-constant-s T]
Writes DIR/table5.json and prints the table; exit 1 when a HIL delay is off tau_cr by more than
--tolerance-ms (default 0.5 ms; the rig adds its 0.1 ms sample lead and the bus to the delay)."""
import argparse
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hil_common import DT, SCALE, load_json, model_file, rig_pair, rths_analyze, run_vm  # noqa: E402

DURATION = 6.0


def tau_cr(bin_dir, model):
    out = rths_analyze(bin_dir, "critical-delay", model, "--method", "discrete-exact", "--dt", repr(DT), "--json")
    r = json.loads(out)["results"][0]
    return r["tau_cr_s"] if "tau_cr_s" in r else r["first_crossings"][0]["tau_s"]


def rig_loop_tau_cr(bin_dir, model):
    """The rig-loop method's tau_cr (its first stable interval's upper edge): the model has [actuator]."""
    out = rths_analyze(bin_dir, "critical-delay", model, "--dt", repr(DT), "--json")
    r = json.loads(out)["results"][4]
    if r["method"] != "rig-loop" or r["tau_cr_s"] is None:
        sys.exit(f"table5_hil.py: no rig-loop tau_cr for {model}")
    return r["tau_cr_s"]


def pulse_csv(work):
    # A 50 ms half-sine ground pulse of 0.05 g, then 8 s at rest: free vibration of the loop.
    path = os.path.join(work, "pulse.csv")
    with open(path, "w") as f:
        f.write("time_s,accel_g\n")
        for i in range(int(8.0 / 0.001) + 1):
            t = i * 0.001
            f.write(f"{t:.3f},{0.05 * math.sin(math.pi * t / 0.05) if t < 0.05 else 0.0:.6f}\n")
    return path


def growth_rate(path, t0):
    t, x = [], []
    with open(path) as f:
        for row in csv.DictReader(f):
            t.append(float(row["time_s"]))
            x.append(abs(float(row["x1_m"])))
    pts = [(t[k], math.log(x[k])) for k in range(1, len(x) - 1)
           if t[k] >= t0 and x[k] > x[k - 1] and x[k] >= x[k + 1] and x[k] > 0]
    if len(pts) < 4:
        return None
    n = len(pts)
    st = sum(p[0] for p in pts); sl = sum(p[1] for p in pts)
    stt = sum(p[0] ** 2 for p in pts); stl = sum(p[0] * p[1] for p in pts)
    return (n * stl - st * sl) / (n * stt - st * st)


def run_step(bin_dir, work, step, cases, controller_args=""):
    """cases: list of (tag, model, delay); controller_args: more rths-controller options (e.g. the
    multi-rate loop's). Returns {tag: (unstable, summary)}."""
    lines = []
    files = [f"{bin_dir}/host_sim/rths-controller", f"{bin_dir}/host_sim/rths-actuator", os.path.join(work, "pulse.csv")]
    for tag, model, delay in cases:
        files.append(model)
        lines += rig_pair(tag, "$F/" + os.path.basename(model), "$F/pulse.csv",
                          f"--dt {DT!r} --delay-s {delay:.7f} {SCALE} --idle-exit-s 0.3 --stroke-limit-m 1 --force-limit-n 1e6",
                          f"--dt {DT!r} --duration-s {DURATION} --interlock off --stroke-limit-m 0.05 --force-limit-n 1e6 {SCALE} "
                          f"{controller_args} --history $O/{tag}.csv")
    out = run_vm(os.path.join(work, f"step{step}"), lines, files)
    res = {}
    for tag, _, delay in cases:
        s = load_json(os.path.join(out, f"{tag}.json"))
        g = growth_rate(os.path.join(out, f"{tag}.csv"), 1.5)
        unstable = (s["tripped"] and s["trip_reason"] == "stroke_limit") or (g is not None and g > 0.0)
        res[tag] = (unstable, {"delay_s": delay, "state": s["state"], "trip_reason": s["trip_reason"], "growth_rate_per_s": g,
                               "lateness_p99_us": s["timing"]["lateness"]["p99_us"],
                               "command_to_feedback_p50_us": s["timing"]["command_to_feedback"]["p50_us"]})
    return res


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    ap.add_argument("--masses", default="15,25,35")
    ap.add_argument("--steps", type=int, default=6)
    ap.add_argument("--tolerance-ms", type=float, default=0.5)
    ap.add_argument("--servo-mass", type=float, default=0.0)
    ap.add_argument("--servo-time-constant-s", type=float, default=0.005)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    pulse_csv(a.work)
    masses = [float(m) for m in a.masses.split(",")]
    cases = {}
    for m in masses:
        model = model_file(a.work, m)
        tc = tau_cr(a.bin, model)
        cases[f"mN{m:g}"] = {"mass_kg": m, "model": model, "tau_cr_s": tc, "lo": 0.7 * tc, "hi": 1.3 * tc, "runs": []}
    if a.servo_mass > 0.0:
        model = model_file(a.work, a.servo_mass, a.servo_time_constant_s)
        tc = rig_loop_tau_cr(a.bin, model)
        cases[f"mN{a.servo_mass:g}_servo"] = {"mass_kg": a.servo_mass, "servo_time_constant_s": a.servo_time_constant_s,
                                             "model": model, "tau_cr_s": tc, "lo": 0.7 * tc, "hi": 1.3 * tc, "runs": []}
    for step in range(a.steps):
        todo = [(tag, c["model"], 0.5 * (c["lo"] + c["hi"])) for tag, c in cases.items()]
        for tag, (unstable, info) in run_step(a.bin, a.work, step, todo).items():
            c = cases[tag]
            c["runs"].append(info)
            if unstable:
                c["hi"] = info["delay_s"]
            else:
                c["lo"] = info["delay_s"]
            print(f"step {step}: {tag} delay {1e3 * info['delay_s']:.3f} ms -> {'unstable' if unstable else 'stable'} "
                  f"(growth {info['growth_rate_per_s']}, {info['state']} {info['trip_reason']})", flush=True)
    failures = 0
    print("| mN [kg] | tau_cr [ms] (discrete-exact; rig-loop with a servo) | HIL instability delay [ms] | difference [ms] |")
    print("|---|---|---|---|")
    for tag, c in cases.items():
        hil = 0.5 * (c["lo"] + c["hi"])
        c["hil_instability_delay_s"] = hil
        c["bracket_s"] = [c["lo"], c["hi"]]
        diff = 1e3 * (hil - c["tau_cr_s"])
        servo = f", servo T = {1e3 * c['servo_time_constant_s']:g} ms" if "servo_time_constant_s" in c else ""
        print(f"| {c['mass_kg']:g}{servo} | {1e3 * c['tau_cr_s']:.3f} | {1e3 * hil:.3f} (between {1e3 * c['lo']:.3f} and "
              f"{1e3 * c['hi']:.3f}) | {diff:+.3f} |")
        if abs(diff) > a.tolerance_ms:
            failures += 1
    json.dump(cases, open(os.path.join(a.work, "table5.json"), "w"), indent=2)
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
