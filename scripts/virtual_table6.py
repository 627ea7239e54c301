#!/usr/bin/python3
"""A virtual Table 6 (issue 19; docs/validation.md): the experiment frame's cases C-1, C-4, C-6 and
C-10 (story 1's mass from the design table, docs/validation.md section 3) in rig emulation, with
the actuator's delay at the paper's inherent 22/2048 s, evaluated by rths-log evaluate.
Each case runs twice on the El Centro record scaled to PGA G (default 0.1 g):
  - interlock off, so that an unstable case shows its growth (the stroke limit, 1 m, stays on);
  - interlock on with the case's limit (rths-analyze limit, margin 0.5 ms), for the trip time.
Prints a Markdown table: tau_cr and omega_cr (the limit's, discrete-exact at 1/2048 s), the
peak-displacement error of the interface floor (the evaluation's peak_displacement_error_ratio,
(max|x_m| - max|ref|) / max|ref|), J4/J5, the
growth frequency against omega_cr, the trip. Not part of the gate: 15 s of CPU in a Release tree.
Usage: virtual_table6.py BUILD_DIR WORK_DIR [PGA_G]"""
import json
import os
import subprocess
import sys

build, work = sys.argv[1], sys.argv[2]
pga = sys.argv[3] if len(sys.argv) > 3 else "0.1"
root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
model = os.path.join(root, "examples", "experiment_frame.toml")
record = os.path.join(root, "data", "ground_motions", "elcentro_1940_ns_chopra.csv")
analyze = os.path.join(build, "analysis_tool", "rths-analyze")
sim = os.path.join(build, "host_sim", "rths-sim")
log = os.path.join(build, "host_sim", "rths-log")
cases = [("C-1", 51.288), ("C-4", 34.522), ("C-6", 24.826), ("C-10", 9.617)]
dt, delay = 1 / 2048, 22 / 2048
os.makedirs(work, exist_ok=True)


def run(*args):
    return subprocess.run(list(args), check=True, capture_output=True, text=True).stdout


rows = []
for name, mass in cases:
    setting = f"story[1].mass_kg={mass}"
    limit = os.path.join(work, f"{name}_limit.json")
    run(analyze, "limit", model, "--set", setting, "--dt", str(dt), "--margin-s", "0.0005", "--out", limit)
    lim = json.load(open(limit))
    out = {}
    for interlock in ("off", "on"):
        d = os.path.join(work, f"{name}_interlock_{interlock}")
        armed = ["--limit", limit] if interlock == "on" else []
        run(sim, "emulate", model, "--set", setting, "--excitation", record, "--scale-g", pga, "--dt", str(dt), "--delay-s", str(delay),
            "--mode", "rig", "--interlock", interlock, *armed, "--out", d)
        out[interlock] = json.loads(run(log, "evaluate", os.path.join(d, "history.csv"), "--model", model, "--set", setting,
                                        "--limit", limit, "--json"))
    off, on = out["off"], out["on"]
    growth = off["growth_frequency_rad_s"]
    trip = on["trips"][0] if on["trips"] else None
    end = (f"{off['trips'][0]['reason']} at {off['trips'][0]['time_s']:.3f} s" if off["trips"]
           else f"diverged at {off['divergence_time_s']:.3f} s" if off["divergence_time_s"] is not None else "ran to the end")
    rows.append((name, mass, lim["tau_cr_s"] * 1e3, lim["omega_cr_rad_s"], off["peak_displacement_error_ratio"] * 100, off["metrics"]["J4"] * 100,
                 off["metrics"]["J5"] * 100, end, growth, trip, off["metrics"]["J1_s"] * 1e3))

print(f"El Centro 1940 N-S at {pga} g, rig mode, actuator delay 22/2048 s = {delay * 1e3:.3f} ms, tick 1/2048 s\n")
print("| case | mN [kg] | τcr [ms] | ωcr [rad/s] | J1 [ms] | peak-displacement error | J4 / J5 | interlock off: end | growth frequency [rad/s] (÷ ωcr) | interlock on: trip |")
print("|---|---|---|---|---|---|---|---|---|---|")
for name, mass, tau, omega, pe, j4, j5, d, growth, trip, j1 in rows:
    g = f"{growth:.2f} ({growth / omega:.3f})" if growth is not None else "–"
    t = f"{trip['reason']} at {trip['time_s']:.4f} s" if trip else "none"
    print(f"| {name} | {mass} | {tau:.4f} | {omega:.3f} | {j1:.3f} | {pe:+.2f} % | {j4:.1f} % / {j5:.1f} % | {d} | {g} | {t} |")
