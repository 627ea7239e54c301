#!/usr/bin/python3
"""rths-log evaluate against numpy, from history.csv and the benchmark's definitions (Silva et
al. 2020, F4_evaluation.m; docs/cli.md "rths-log evaluate"), per actuator j, with x_t the target,
x_c the command, x_m the measured displacement and ref the same excitation without delay:
  J1 = the lag k (0 .. K samples) maximising corr(x_c[0:n-k], x_m[k:n]), times dt;
  J2 = RMS(x_m - x_t) / RMS(x_t);  J3 = max|x_m - x_t| / max|x_t|;
  J4, J5 = the same of x_m against ref's displacement at the interface (floor, or drift);
  J6, J8 / J7, J9 = RMS and peak error of the first / second floor no actuator imposes.
Runs: rig mode at three delays (J1 within one tick of the delay), bus mode, a frame with two
tested columns (R = 2), and a paper-mode run that diverges (the growth frequency against
omega_cr). Then the refusals: a cut file, garbage, another model.
Usage: check_evaluation.py RTHS_SIM RTHS_LOG RTHS_ANALYZE SOURCE_DIR WORK_DIR"""
import csv
import json
import math
import os
import sys

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from script_checks import check, elcentro_head, finish, fresh, run  # noqa: E402

sim, log, analyze, source, work = sys.argv[1:6]
fresh(work)
paper = os.path.join(source, "examples", "paper_2dof.toml")
dt = 1 / 2048
record = elcentro_head(source, work)


def close(a, b, rel):
    if a is None or b is None:
        return a is None and b is None
    if isinstance(a, list):
        return isinstance(b, list) and len(a) == len(b) and all(close(x, y, rel) for x, y in zip(a, b))
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def recompute(history, stories_imposed, max_lag):
    """J1-J9 from the file alone. stories_imposed: per actuator (plus, minus) floors, 1-based."""
    with open(history) as f:
        rows = list(csv.reader(f))
    head, data = rows[0], rows[1:]
    col = {name: i for i, name in enumerate(head)}

    def series(name, empty=math.nan):
        return np.array([float(r[col[name]]) if r[col[name]] != "" else empty for r in data])

    floors = sum(1 for h in head if h.startswith("x") and h.endswith("_m"))
    x = [series(f"x{f}_m") for f in range(1, floors + 1)]
    ref = [series(f"no_delay_x{f}_m") for f in range(1, floors + 1)]
    ok = ~np.isnan(ref[0])

    def rms_ratio(a, b, mask=None):
        m = np.ones(len(a), bool) if mask is None else mask
        return float(np.sqrt(np.mean((a[m] - b[m]) ** 2)) / np.sqrt(np.mean(b[m] ** 2)))

    def peak_ratio(a, b, mask=None):
        m = np.ones(len(a), bool) if mask is None else mask
        return float(np.max(np.abs(a[m] - b[m])) / np.max(np.abs(b[m])))

    J = {k: [] for k in ("J1_s", "J2", "J3", "J4", "J5", "peak_displacement_error_ratio")}
    for j, (plus, minus) in enumerate(stories_imposed, start=1):
        if f"target{j}_m" not in col:
            break
        xt, xc, xm = series(f"target{j}_m"), series(f"command{j}_m"), series(f"measured{j}_m")
        n = len(xc)
        r = [np.corrcoef(xc[: n - k], xm[k:])[0, 1] for k in range(0, max_lag + 1)]
        J["J1_s"].append(int(np.argmax(r)) * dt)
        J["J2"].append(rms_ratio(xm, xt))
        J["J3"].append(peak_ratio(xm, xt))
        rif = ref[plus - 1] - (ref[minus - 1] if minus else 0.0)
        J["J4"].append(rms_ratio(xm, rif, ok))
        J["J5"].append(peak_ratio(xm, rif, ok))
        J["peak_displacement_error_ratio"].append(float((np.max(np.abs(xm)) - np.max(np.abs(rif[ok]))) / np.max(np.abs(rif[ok]))))
    out = {k: (None if not v else v[0] if len(v) == 1 else v) for k, v in J.items()}
    imposed = {p for p, m in stories_imposed if m == 0}
    others = [f for f in range(1, floors + 1) if f not in imposed][:2]
    for name_rms, name_peak, i in (("J6", "J8", 0), ("J7", "J9", 1)):
        if i < len(others):
            f = others[i]
            out[name_rms], out[name_peak] = rms_ratio(x[f - 1], ref[f - 1], ok), peak_ratio(x[f - 1], ref[f - 1], ok)
        else:
            out[name_rms] = out[name_peak] = None
    return out


def evaluate(name, model, imposed, sim_args, limit=None, max_lag=49):
    out = os.path.join(work, name)
    run(sim, "emulate", model, "--out", out, *sim_args)
    args = [log, "evaluate", os.path.join(out, "history.csv"), "--model", model, "--json"] + (["--limit", limit] if limit else [])
    ours = json.loads(run(*args).stdout)
    mine = recompute(os.path.join(out, "history.csv"), imposed, max_lag)
    for k in ("J1_s", "J2", "J3", "J4", "J5", "J6", "J7", "J8", "J9"):
        check(close(ours["metrics"][k], mine[k], 1e-9), f"{name}: {k} = {ours['metrics'][k]} (numpy {mine[k]})")
    k = "peak_displacement_error_ratio"
    check(close(ours[k], mine[k], 1e-9), f"{name}: {k} = {ours[k]} (numpy {mine[k]})")
    summary = json.load(open(os.path.join(out, "summary.json")))["evaluation"]
    # rths-sim computes from its doubles, history.csv holds 9 digits: the same to about 1e-7.
    check(all(close(summary["metrics"][k], ours["metrics"][k], 1e-5) for k in ours["metrics"] if k != "J1_s")
          and summary["metrics"]["J1_s"] == ours["metrics"]["J1_s"], f"{name}: rths-sim's summary has the same metrics")
    return ours


# Rig mode at three delays: J1 within one tick of the injected delay.
for delay in (0.002, 0.004, 0.006):
    e = evaluate(f"rig_{delay}", paper, [(1, 0)], ["--excitation", record, "--scale-g", "0.3", "--dt", str(dt), "--delay-s", str(delay),
                                                 "--mode", "rig", "--interlock", "off"])
    check(abs(e["metrics"]["J1_s"] - delay) <= dt + 1e-12, f"rig {delay * 1e3} ms: J1 = {e['metrics']['J1_s'] * 1e3:.4f} ms, within one tick")
    check(e["trips"] == [] and e["growth_frequency_rad_s"] is None, f"rig {delay * 1e3} ms: no trip, no growth")

# Bus mode: the frames' quantisation in x_c and x_m.
evaluate("bus", paper, [(1, 0)], ["--excitation", "sine-sweep", "--dt", str(dt), "--delay-s", "0.003", "--mode", "bus", "--interlock", "off",
                                  "--force-lsb-n", "0.002", "--displacement-lsb-m", "0.000002"])

# Two tested columns: a list per actuator; story 3 imposes the drift of floors 3 and 2.
two = os.path.join(work, "two_columns.toml")
with open(two, "w") as f:
    f.write('[integration]\ndt_s = 0.00048828125\n'
            '[[story]]\nmass_kg = 1.0\nfrequency_hz = 4.0\ndamping_ratio = 0.05\nsubstructure = "physical"\nfloor = "numerical"\n'
            '[[story]]\nmass_kg = 1.0\nfrequency_hz = 5.0\ndamping_ratio = 0.05\nsubstructure = "numerical"\n'
            '[[story]]\nmass_kg = 0.8\nfrequency_hz = 6.0\ndamping_ratio = 0.05\nsubstructure = "physical"\nfloor = "numerical"\n')
e = evaluate("two_columns", two, [(1, 0), (3, 2)], ["--excitation", "sine-sweep", "--delay-s", "0.002", "--mode", "rig", "--interlock", "off"])
check(isinstance(e["metrics"]["J2"], list) and len(e["metrics"]["J2"]) == 2, "two actuators: J2 per actuator")
check(e["j6_j9_floors"] == {"J6_J8": 2, "J7_J9": 3}, f"J6-J9 on floors 2 and 3: {e['j6_j9_floors']}")

# Paper mode past tau_cr: it diverges; the growth frequency beside omega_cr; J1-J5 have no actuator.
limit = os.path.join(work, "limit.json")
run(analyze, "limit", paper, "--margin-s", "0.0005", "--out", limit)
e = evaluate("paper_diverged", paper, [(1, 0)], ["--excitation", "sine-sweep", "--delay-s", "0.0098"], limit=limit, max_lag=0)
omega_cr = json.load(open(limit))["omega_cr_rad_s"]
check(e["metrics"]["J2"] is None and e["metrics"]["J6"] is not None, "paper mode: J1-J5 null, the floors' J6 and J8")
check(e["divergence_time_s"] is not None and e["growth_frequency_rad_s"] is not None
      and abs(e["growth_frequency_rad_s"] / omega_cr - 1) < 0.05,
      f"diverged at {e['divergence_time_s']} s, growth at {e['growth_frequency_rad_s']:.2f} rad/s, omega_cr {omega_cr:.2f} rad/s")

# Refusals: exit 2, the file and the line named, nothing on standard output.
cut = os.path.join(work, "cut", "history.csv")
os.makedirs(os.path.dirname(cut))
lines = open(os.path.join(work, "bus", "history.csv")).read().splitlines(True)
with open(cut, "w") as f:
    f.writelines(lines[:500] + [lines[500][:20] + "\n"])
r = run(log, "evaluate", cut, "--model", paper, expect=2)
check(f"history.csv:501:" in r.stderr and "cells, the header has" in r.stderr and r.stdout == "", f"a cut file: {r.stderr.strip()}")
garbage = os.path.join(work, "garbage.csv")
with open(garbage, "wb") as f:
    f.write(os.urandom(4096))
r = run(log, "evaluate", garbage, "--model", paper, expect=2)
check("not an rths-sim history.csv" in r.stderr and r.stdout == "", f"garbage: {r.stderr.strip()}")
r = run(log, "evaluate", os.path.join(work, "bus", "history.csv"), "--model", two, expect=2)
check("a run of another model" in r.stderr, f"another model: {r.stderr.strip()}")
r = run(log, "evaluate", os.path.join(work, "bus", "history.csv"), "--model", paper, "--set", "story[2].mass_kg=2", expect=2)
check("summary is of another model" in r.stderr, f"another model's hash: {r.stderr.strip()}")
# A loop option (the controller's list, a rate option among them) is for a log's replay; --limit is not.
for opt in (["--dt", "0.001"], ["--substeps", "2"], ["--scale-g", "0.5"]):
    r = run(log, "evaluate", os.path.join(work, "bus", "history.csv"), "--model", paper, *opt, expect=2)
    check(f"{opt[0]} is for a CAN log's replay" in r.stderr and r.stdout == "", f"{opt[0]} on a history.csv: {r.stderr.strip()}")

finish()
