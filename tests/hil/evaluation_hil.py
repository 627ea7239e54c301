#!/usr/bin/python3
"""Issue 19 over vcan in the VM: the evaluation of real HIL runs (rths-controller and rths-actuator
over vcan0), in one boot.

1. J1 on three delays: the paper's 2-DOF model at 1, 2.5 and 4 ms (El Centro 0.5 g, interlock on).
   J1, the lag of the peak of corr(x_c, x_m) in the controller's own summary, is the injected delay
   within one tick beyond the loop's own tick (the command of a tick reaches the node after that
   tick's feedback: docs/cli.md). rths-log evaluate replays each controller log through the
   controller: every command equal, and J1-J5 equal to the summary's.
2. A virtual Table 6 over vcan: the experiment frame's C-1, C-4, C-6 and C-10 (mN from the design
   table) with the actuator's delay at 22/2048 s, El Centro at 0.1 g cut to 12 s, interlock off
   (growth and the end of the run) and on (the trip); each run evaluated by rths-log evaluate from
   the controller's log. The same cut record in rig emulation on the host, beside it.
Usage: evaluation_hil.py --bin BUILD --work DIR. Writes DIR/evaluation.json and prints the tables."""
import json
import os
import subprocess
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hil_common import DT, ROOT, SCALE, hil_args, load_json, model_file, rig_pair, rths_analyze, run_vm  # noqa: E402

RECORD = os.path.join(ROOT, "data", "ground_motions", "elcentro_1940_ns_chopra.csv")
J1_DELAYS = (0.001, 0.0025, 0.004)
TABLE6 = [("C-1", 51.288), ("C-4", 34.522), ("C-6", 24.826), ("C-10", 9.617)]
TABLE6_DELAY = 22 * DT
NODE = f"--dt {DT!r} --idle-exit-s 0.3 --stroke-limit-m 1 --force-limit-n 1e6"
# Table 6's unstable case grows past the bench scale's +-65 N and +-65 mm: fields of +-655 N and
# +-164 mm (LSB 0.02 N, 5 um), so that it ends on the envelope as in rig emulation.
TABLE6_SCALE = "--force-lsb-n 0.02 --displacement-lsb-m 0.000005"


def cut_record(work, seconds):
    path = os.path.join(work, f"elcentro_{seconds:g}s.csv")
    with open(RECORD) as f, open(path, "w") as out:
        out.write(f.readline())
        for line in f:
            if float(line.split(",")[0]) > seconds + 1e-9:
                break
            out.write(line)
    return path


def evaluate_log(bin_dir, log, model, excitation, controller_args):
    r = subprocess.run([f"{bin_dir}/host_sim/rths-log", "evaluate", log, "--model", model, "--excitation", *excitation,
                        *controller_args, "--json"], capture_output=True, text=True)
    if r.returncode != 0:
        return {"error": r.stderr.strip()}
    return json.loads(r.stdout)


def rig_evaluation(bin_dir, work, r):
    """The same run in rig emulation on the host (rths-sim emulate --mode rig), evaluated."""
    d = os.path.join(work, "rig_" + r["tag"])
    limit = ["--limit", r["limit"]] if r["interlock"] == "on" else []
    subprocess.run([f"{bin_dir}/host_sim/rths-sim", "emulate", r["model"], "--excitation", *r["excitation"], "--dt", repr(DT),
                    "--delay-s", repr(r["delay_s"]), "--mode", "rig", "--interlock", r["interlock"], *limit, "--out", d],
                   check=True, capture_output=True)
    return json.loads(subprocess.run([f"{bin_dir}/host_sim/rths-log", "evaluate", os.path.join(d, "history.csv"), "--model", r["model"],
                                      "--limit", r["limit"], "--json"], check=True, capture_output=True, text=True).stdout)


def ending(e):
    if e["trips"]:
        return f"{e['trips'][0]['reason']} at {e['trips'][0]['time_s']:.3f} s"
    return f"diverged at {e['divergence_time_s']:.3f} s" if e.get("divergence_time_s") is not None else "ran to the end"


def close(a, b, rel=1e-9):
    if a is None or b is None:
        return a is None and b is None
    return abs(a - b) <= rel * max(abs(a), abs(b), 1e-300)


def main():
    a, check = hil_args()
    paper = os.path.join(ROOT, "examples", "paper_2dof.toml")
    paper_limit = os.path.join(a.work, "paper_limit.json")
    rths_analyze(a.bin, "limit", paper, "--dt", repr(DT), "--margin-s", "0.001", "--out", paper_limit)
    record12 = cut_record(a.work, 12.0)
    files = [f"{a.bin}/host_sim/rths-controller", f"{a.bin}/host_sim/rths-actuator", paper, paper_limit, RECORD, record12]
    lines, runs = [], []
    for d in J1_DELAYS:
        tag = f"paper_{d * 1e3:g}ms"
        ctl = ["--dt", repr(DT), "--duration-s", "4", "--interlock", "on", "--limit", paper_limit]
        runs.append({"tag": tag, "kind": "J1", "model": paper, "delay_s": d, "excitation": [RECORD, "--scale-g", "0.5"], "ctl": ctl})
        lines += rig_pair(tag, "$F/paper_2dof.toml", f"$F/{os.path.basename(RECORD)} --scale-g 0.5", f"--delay-s {d!r} {NODE} {SCALE}",
                          f"--dt {DT!r} --duration-s 4 --interlock on --limit $F/paper_limit.json {SCALE} --log $O/{tag}.log")
    for name, mass in TABLE6:
        model = model_file(a.work, mass)
        limit = os.path.join(a.work, f"{name}_limit.json")
        rths_analyze(a.bin, "limit", model, "--dt", repr(DT), "--margin-s", "0.0005", "--out", limit)
        files += [model, limit]
        for interlock in ("off", "on"):
            tag = f"{name}_interlock_{interlock}"
            ctl = ["--dt", repr(DT), "--interlock", interlock] + (["--limit", limit] if interlock == "on" else [])
            guest_limit = f"--limit $F/{os.path.basename(limit)}" if interlock == "on" else ""
            runs.append({"tag": tag, "kind": "table6", "case": name, "mass_kg": mass, "interlock": interlock, "model": model,
                         "limit": limit, "delay_s": TABLE6_DELAY, "excitation": [record12, "--scale-g", "0.1"], "ctl": ctl})
            lines += rig_pair(tag, f"$F/{os.path.basename(model)}", f"$F/{os.path.basename(record12)} --scale-g 0.1",
                              f"--delay-s {TABLE6_DELAY!r} {NODE} {TABLE6_SCALE}",
                              f"--dt {DT!r} --interlock {interlock} {guest_limit} {TABLE6_SCALE} --log $O/{tag}.log")
    out = run_vm(os.path.join(a.work, "vm_run"), lines, files, timeout=1500)

    for r in runs:
        summary = load_json(os.path.join(out, f"{r['tag']}.json"))
        r["summary_evaluation"] = summary.get("evaluation", {"error": "no evaluation in the summary"})
        r["state"], r["trip_reason"] = summary["state"], summary["trip_reason"]
        r["log_evaluation"] = evaluate_log(a.bin, os.path.join(out, f"{r['tag']}.log"), r["model"], r["excitation"], r["ctl"])
        s, e = r["summary_evaluation"], r["log_evaluation"]
        if not check("error" not in s and "error" not in e, f"{r['tag']}: evaluated by the controller and from its log "
                     f"({s.get('error', '')}{e.get('error', '')})"):
            continue
        rep = e["source"]["replay"]
        check(rep["equal"] + rep["within_one_lsb"] == rep["commands"] and rep["equal"] >= 0.999 * rep["commands"],
              f"{r['tag']}: the replay sends the logged commands ({rep['equal']} of {rep['commands']} byte for byte, "
              f"{rep['within_one_lsb']} within one LSB)")
        same = all(close(s["metrics"][k], e["metrics"][k]) for k in ("J1_s", "J2", "J3", "J4", "J5"))
        check(same, f"{r['tag']}: J1-J5 from the log equal the controller's ({s['metrics']} / {e['metrics']})")

    print("\nJ1 on three delays (paper 2-DOF model, El Centro 0.5 g, 4 s, tick 1/2048 s):")
    print("| injected delay [ms] | J1 [ms] | J1 - delay [ticks] | J2 | J3 |")
    print("|---|---|---|---|---|")
    for r in (r for r in runs if r["kind"] == "J1" and "error" not in r["summary_evaluation"]):
        m = r["summary_evaluation"]["metrics"]
        excess = (m["J1_s"] - r["delay_s"]) / DT
        print(f"| {r['delay_s'] * 1e3:g} | {m['J1_s'] * 1e3:.3f} | {excess:+.2f} | {m['J2']:.4f} | {m['J3']:.4f} |")
        # The loop's own tick comes on top of the actuator's delay (rig emulation: 23 ticks for 22).
        check(abs(excess - 1.0) <= 1.0,
              f"{r['tag']}: J1 is the injected delay plus the loop's tick, within one tick ({excess:+.2f} ticks)")

    print(f"\nA virtual Table 6 over vcan (El Centro 0.1 g, the first 12 s, actuator delay 22/2048 s = {TABLE6_DELAY * 1e3:.3f} ms);"
          " rig: the same in rig emulation:")
    print("| case | mN [kg] | τcr [ms] | ωcr [rad/s] | J1 [ms] | peak-displacement error | J4 / J5 | interlock off: end "
          "| growth frequency [rad/s] (÷ ωcr) | interlock on: trip | rig: peak error | rig: J4 / J5 | rig: end | rig: growth (÷ ωcr) "
          "| rig: trip |")
    print("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|")

    def growth_text(g, omega):
        return f"{g:.2f} ({g / omega:.3f})" if g is not None else "–"

    for name, mass in TABLE6:
        off = next(r for r in runs if r["kind"] == "table6" and r["case"] == name and r["interlock"] == "off")
        on = next(r for r in runs if r["kind"] == "table6" and r["case"] == name and r["interlock"] == "on")
        lim = load_json(off["limit"])
        e, eo = off["log_evaluation"], on["log_evaluation"]
        if "error" in e or "error" in eo:
            continue
        rig, rig_on = rig_evaluation(a.bin, a.work, off), rig_evaluation(a.bin, a.work, on)
        omega = lim["omega_cr_rad_s"]
        growth = e["growth_frequency_rad_s"]
        m, rm = e["metrics"], rig["metrics"]
        pe, rpe = e["peak_displacement_error_ratio"], rig["peak_displacement_error_ratio"]
        print(f"| {name} | {mass} | {lim['tau_cr_s'] * 1e3:.4f} | {omega:.3f} | {m['J1_s'] * 1e3:.3f} | {pe * 100:+.2f} % | "
              f"{m['J4'] * 100:.1f} % / {m['J5'] * 100:.1f} % | {ending(e)} | {growth_text(growth, omega)} | {ending(eo)} | "
              f"{rpe * 100:+.2f} % | {rm['J4'] * 100:.1f} % / {rm['J5'] * 100:.1f} % | {ending(rig)} | "
              f"{growth_text(rig['growth_frequency_rad_s'], omega)} | {ending(rig_on)} |")
        off["table6_row"] = {"tau_cr_s": lim["tau_cr_s"], "omega_cr_rad_s": omega, "growth_frequency_rad_s": growth,
                             "end": ending(e), "interlock_on": ending(eo), "rig": {"evaluation": rig, "interlock_on": rig_on}}
        if lim["tau_cr_s"] < TABLE6_DELAY:
            check(growth is not None and abs(growth / omega - 1.0) < 0.05,
                  f"{name} (tau_cr {lim['tau_cr_s'] * 1e3:.3f} ms < the delay): it grows at omega_cr within 5 % ({growth_text(growth, omega)})")
            check(bool(eo["trips"]), f"{name}: with the interlock on, it trips ({ending(eo)})")
        else:
            check(not e["trips"] and growth is None, f"{name} (tau_cr {lim['tau_cr_s'] * 1e3:.3f} ms > the delay): it runs to the end")
    json.dump(runs, open(os.path.join(a.work, "evaluation.json"), "w"), indent=2)
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
