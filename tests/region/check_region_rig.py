#!/usr/bin/env python3
"""rths-analyze region against rig emulation with one delay per actuator (issue 20): on the
two-column frame (examples/two_columns.toml, discrete-exact at its 1/2048 s tick), three delay
pairs inside the traced region and three outside, each at least 0.3 ms from the boundary (in
distance, hence along the nearer axis too), run in rths-sim's rig mode (the firmware controller, the specimen behind two
actuators with their own delays) after a 1 s pulse of ground motion. The verdict of a run is
read from its free vibration: the measured interface displacements' peak over 20-30 s against
their peak over 10-20 s (growing: unstable), or the divergence rths-sim reports; the command
envelope is opened wide so that no rate limit trips first. J1 of each
actuator (rths-log evaluate) recovers its own delay within one tick (J1 = delay + one tick).
Also the region's refusals: a frame with one actuator, and --delay-s lists that do not fit."""
import bisect
import csv
import json
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from script_checks import check, finish, fresh, run  # noqa: E402

analyze, sim, log, source, work = sys.argv[1:6]
fresh(work)
model = os.path.join(source, "examples", "two_columns.toml")
dt = 1 / 2048

region = json.loads(run(analyze, "region", model, "--json", "--out", os.path.join(work, "region")).stdout)
with open(os.path.join(work, "region", "region_boundary.csv")) as f:
    boundary = [(float(r["tau1_s"]), float(r["tau2_s"])) for r in csv.DictReader(f)]
angles = [math.atan2(t2, t1) for t1, t2 in boundary]


def boundary_radius(alpha):
    """The traced boundary's radius at angle alpha (linear between the rays)."""
    i = min(max(bisect.bisect_left(angles, alpha), 1), len(angles) - 1)
    a0, a1 = angles[i - 1], angles[i]
    r0, r1 = math.hypot(*boundary[i - 1]), math.hypot(*boundary[i])
    return r0 + (r1 - r0) * (alpha - a0) / (a1 - a0)


def boundary_distance(q):
    """The Euclidean distance from q to the traced boundary (no more than the distance along either
    axis, so at least 0.3 ms here is at least 0.3 ms along the nearer axis)."""
    best = math.inf
    for (x0, y0), (x1, y1) in zip(boundary, boundary[1:]):
        dx, dy = x1 - x0, y1 - y0
        u = 0.0 if dx == dy == 0 else max(0.0, min(1.0, ((q[0] - x0) * dx + (q[1] - y0) * dy) / (dx * dx + dy * dy)))
        best = min(best, math.hypot(q[0] - x0 - u * dx, q[1] - y0 - u * dy))
    return best


# The pulse: 1 s of 3 Hz ground motion at 0.05 g, then 29 s at rest.
pulse = os.path.join(work, "pulse.csv")
with open(pulse, "w") as f:
    f.write("time_s,accel_g\n")
    for i in range(1501):
        t = i * 0.02
        f.write(f"{t:.2f},{0.05 * math.sin(2 * math.pi * 3 * t) if t < 1.0 else 0.0:.6f}\n")

points = []
for deg, factor in ((15, 0.8), (45, 0.8), (75, 0.8), (15, 1.25), (45, 1.2), (75, 1.2)):
    alpha = math.radians(deg)
    rho = factor * boundary_radius(alpha)
    points.append((rho * math.cos(alpha), rho * math.sin(alpha)))

for q in points:
    predicted = "stable" if math.hypot(*q) < boundary_radius(math.atan2(q[1], q[0])) else "unstable"
    d = boundary_distance(q)
    check(d >= 0.3e-3, f"({q[0] * 1e3:.3f}, {q[1] * 1e3:.3f}) ms is {d * 1e3:.3f} ms from the boundary (0.3 ms at least)")
    out = os.path.join(work, f"rig_{q[0] * 1e3:.3f}_{q[1] * 1e3:.3f}")
    # The command envelope opened wide: an unstable run grows instead of tripping on a rate limit.
    run(sim, "emulate", model, "--excitation", pulse, "--delay-s", f"{q[0]:.9f},{q[1]:.9f}", "--mode", "rig", "--interlock", "off",
        "--stroke-limit-m", "100", "--velocity-limit-mps", "1e4", "--acceleration-limit-mps2", "1e7", "--out", out)
    summary = json.load(open(os.path.join(out, "summary.json")))
    with open(os.path.join(out, "history.csv")) as f:
        rows = list(csv.DictReader(f))

    def peak(lo, hi):
        return max((max(abs(float(r["measured1_m"])), abs(float(r["measured2_m"]))) for r in rows if lo <= float(r["time_s"]) < hi),
                   default=0.0)

    early, late = peak(10, 20), peak(20, 30)
    div = summary["divergence_time_s"]
    check(not summary["tripped"] or (div is not None and summary["trip_time_s"] >= div),
          f"no trip, or one after the divergence ({summary['trip_reason']} at {summary['trip_time_s']} s)")
    seen = "unstable" if not summary["stable"] or late > early else "stable"
    check(summary["delays_s"] == [float(f"{q[0]:.9f}"), float(f"{q[1]:.9f}")], f"the run had the two delays {summary['delays_s']}")
    check(seen == predicted, f"({q[0] * 1e3:.3f}, {q[1] * 1e3:.3f}) ms: the region says {predicted}, rig emulation {seen} "
                             f"(peak 10-20 s {early:.3g} m, 20-30 s {late:.3g} m, diverged at {summary['divergence_time_s']})")
    if predicted == "stable":
        e = json.loads(run(log, "evaluate", os.path.join(out, "history.csv"), "--model", model, "--json").stdout)
        j1 = e["metrics"]["J1_s"]
        check(all(abs(j1[i] - (q[i] + dt)) <= dt + 1e-12 for i in range(2)),
              f"J1 per actuator {[round(v * 1e3, 4) for v in j1]} ms: each its own delay plus one tick, within one tick")

# A limit with a threshold per actuator (limit --per-actuator, the box along 1,3: actuator 1 below
# 1.66 ms, actuator 2 below 4.97 ms, margin 0.3 ms), armed in rig mode on a sine sweep: each
# actuator's estimate is held to its own threshold.
limit = os.path.join(work, "limit_1_3.json")
run(analyze, "limit", model, "--per-actuator", "--direction", "1,3", "--margin-s", "0.0003", "--out", limit)
lim = json.load(open(limit))
check(lim["format_version"] == 4 and len(lim["actuator_tau_s"]) == 2 and lim["tau_cr_s"] == min(lim["actuator_tau_s"]),
      f"limit --per-actuator: {lim['actuator_tau_s']}, tau_cr the smaller")
for (t1, t2), trips in (((0.001, 0.004), False), ((0.0008, 0.0042), False), ((0.0025, 0.001), True)):
    out = os.path.join(work, f"interlock_{t1 * 1e3:g}_{t2 * 1e3:g}")
    s = json.loads(run(sim, "emulate", model, "--excitation", "sine-sweep", "--delay-s", f"{t1},{t2}", "--mode", "rig", "--limit", limit,
                       "--out", out, "--json").stdout)
    check(s["tripped"] == trips and (not trips or s["trip_reason"] == "delay_limit"),
          f"({t1 * 1e3:g}, {t2 * 1e3:g}) ms against the box's (1.36, 4.67) ms trip edges: "
          f"{'trips' if trips else 'no trip'} ({s['final_state']} {s['trip_reason'] or ''})")
r = run(analyze, "limit", os.path.join(source, "examples", "paper_2dof.toml"), "--per-actuator", "--margin-s", "0.001",
        "--out", os.path.join(work, "x.json"), expect=2)
check("two actuators" in r.stderr and not os.path.exists(os.path.join(work, "x.json")), f"--per-actuator on one actuator: {r.stderr.strip()}")
r = run(analyze, "limit", model, "--direction", "1,2", "--margin-s", "0.001", "--out", os.path.join(work, "x.json"), expect=2)
check("--direction is read with --per-actuator only" in r.stderr, f"--direction alone: {r.stderr.strip()}")

# The intercepts are the single-actuator tau_cr (the JSON's own, from the frame with the other
# actuator undelayed).
for i, key in enumerate(("tau1_s", "tau2_s")):
    alone = region["actuators"][i]["tau_cr_alone_s"]
    check(abs(region["intercepts"][key] - alone) <= 1e-9 * alone, f"intercept {key} {region['intercepts'][key]} = tau_cr alone {alone}")

# Refusals, exit 2 and named.
r = run(analyze, "region", os.path.join(source, "examples", "paper_2dof.toml"), expect=2)
check("two actuators" in r.stderr and r.stdout == "", f"a frame with one actuator: {r.stderr.strip()}")
r = run(sim, "emulate", model, "--excitation", pulse, "--delay-s", "0.001,0.002,0.003", "--mode", "rig", "--out", os.path.join(work, "x"), expect=2)
check("3 delays, the model has 2 actuators" in r.stderr, f"three delays for two actuators: {r.stderr.strip()}")
r = run(sim, "emulate", model, "--excitation", pulse, "--delay-s", "0.001,0.002", "--out", os.path.join(work, "x"), expect=2)
check("needs --mode rig or bus" in r.stderr, f"a delay per actuator in paper mode: {r.stderr.strip()}")
r = run(sim, "emulate", model, "--excitation", pulse, "--delay-s", "0.001,x", "--mode", "rig", "--out", os.path.join(work, "x"), expect=2)
check("--delay-s" in r.stderr, f"a bad delay list: {r.stderr.strip()}")
finish()
