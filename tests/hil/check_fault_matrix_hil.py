#!/usr/bin/python3
"""Checks the runs of fault_matrix_hil.sh: each fault's reaction (docs/safety.md, "Fault matrix"),
and that the counters and both candump logs account for every frame. Prints the figures; exit 1
on a failed check.
  check_fault_matrix_hil.py --out DIR CASE..."""
import argparse
import json
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hil_common import COMMAND_ID, FEEDBACK_ID, Checks, LogCounts, first_time, sent_before, unrevealed_gap  # noqa: E402

# case: (controller state, trip reason or None)
EXPECTED = {
    "drop1": ("COMPLETED", None),
    "drop5": ("COMPLETED", None),
    "drop20": ("COMPLETED", None),
    "crc": ("COMPLETED", None),
    "jump": ("COMPLETED", None),
    "duplicate": ("COMPLETED", None),
    "frozen": ("TRIPPED", "stale_feedback"),
    "restart": ("TRIPPED", "stale_feedback"),
    "nan_force": ("TRIPPED", "node_fault"),
    "range_force": ("TRIPPED", "force_limit"),
    "bus_off": ("TRIPPED", "bus_off"),
    "stuck": ("TRIPPED", "frozen_sensor"),
    "velocity": ("TRIPPED", "velocity_limit"),
    "acceleration": ("TRIPPED", "acceleration_limit"),
    "chatter": ("TRIPPED", "instability"),
    "chatter16": ("TRIPPED", "instability"),
    "poly1_interlock": ("COMPLETED", None),
    "poly1_ramp": ("TRIPPED", "delay_limit"),
}
# poly1_ramp: the actuator delay ramps 8 -> 20 ms over 0.5-2.0 s of the node's run; the limit's
# upper trip edge (13.5767 - 1 ms) is crossed at 0.5 + 1.5 (12.5767 - 8) / 12 = 1.07 s.
RAMP_EDGE_CROSSED_S = 0.5 + 1.5 * (12.5767 - 8.0) / 12.0
# The controller's command envelope at its defaults (firmware command_envelope.hpp), the
# velocity and acceleration cases' own limits, the tick, and the no-delay peak of the floor the command drives
# (paper mode, El Centro 0.5 g: rths-sim emulate examples/paper_2dof.toml --mode paper --delay-s 0
# --dt 0.00048828125 ...: 0.02838 m).
VELOCITY_MPS = {"velocity": 0.3}
ACCELERATION_MPS2 = {"acceleration": 2.0}
DEFAULT_VELOCITY_MPS, DEFAULT_ACCELERATION_MPS2, STROKE_M, DT = 1.0, 200.0, 0.1, 1.0 / 2048
NO_DELAY_PEAK_M = 0.02838


def commands(path):
    """The command column of rths-controller's --history."""
    with open(path) as f:
        next(f)
        return [float(line.split(",")[2]) for line in f if line.strip()]


def check_envelope(check, case, out):
    """Every command sent stayed within the stroke, the velocity and the acceleration limit."""
    c = commands(f"{out}/{case}.history.csv")
    v = VELOCITY_MPS.get(case, DEFAULT_VELOCITY_MPS)
    acc = ACCELERATION_MPS2.get(case, DEFAULT_ACCELERATION_MPS2)
    worst_v = max(abs(c[i] - c[i - 1]) for i in range(1, len(c))) / DT
    worst_a = max(abs(c[i] - 2 * c[i - 1] + c[i - 2]) for i in range(2, len(c))) / DT**2
    check(max(map(abs, c)) <= STROKE_M and worst_v <= v * (1 + 1e-6) + 1e-6 and worst_a <= acc * (1 + 1e-6) + 1e-2,
          f"{len(c)} commands inside the envelope: |c| <= {max(map(abs, c)):.4g} m, rate <= {worst_v:.4g} m/s (limit {v}), "
          f"acceleration <= {worst_a:.4g} m/s^2 (limit {acc})")
    return c
DROP_RATES = {"drop1": 0.01, "drop5": 0.05, "drop20": 0.20}


def main():
    p = argparse.ArgumentParser()
    p.add_argument("--out", required=True)
    p.add_argument("cases", nargs="+")
    a = p.parse_args()
    failures = []

    for case in a.cases:
        check = Checks(prefix="  ", context=f"{case}: ")

        print(f"{case}:")
        if case == "arm_refused":
            # poly:3 at 8 ms with the uncompensated loop's limit: refused before the bus is opened.
            with open(f"{a.out}/{case}.controller.rc") as f:
                rc = int(f.read())
            with open(f"{a.out}/{case}.controller.out") as f:
                said = f.read().strip()
            print(f"  rths-controller exit {rc}: {said}")
            check(rc == 3 and "refused to arm" in said and "different delay compensation" in said,
                  "a poly:3 controller refused to arm with the uncompensated loop's limit (exit 3)")
            check(not os.path.exists(f"{a.out}/{case}.controller.log") and not os.path.exists(f"{a.out}/{case}.controller.json"),
                  "nothing was sent or logged")
            failures += check.failures
            continue
        try:
            with open(f"{a.out}/{case}.controller.json") as f:
                ctl = json.load(f)
            with open(f"{a.out}/{case}.actuator.json") as f:
                act = json.load(f)
        except (OSError, ValueError) as e:
            check(False, f"summaries readable ({e})")
            failures += check.failures
            continue
        state, reason = EXPECTED[case]
        fb = ctl["feedback"]
        print(f"  controller {ctl['state']} {ctl.get('trip_reason')} after {ctl.get('run_time_s', '?')} s; "
              f"feedback frames {fb['frames']}, lost {fb['lost_frames']}, repeated {fb['repeated']}, bad CRC {fb['bad_crc']}; "
              f"node sent {act['feedback_sent']}, dropped {act['feedback_dropped']}, corrupted {act['feedback_corrupted']}, "
              f"duplicated {act.get('feedback_duplicated')}, silenced {act['feedback_silenced']}")
        check(ctl["state"] == state and ctl.get("trip_reason") == reason,
              f"reaction {state}{'(' + reason + ')' if reason else ''}")

        # Counters: every feedback frame the node meant to send is a frame the controller
        # received, or a gap its sequence check counted; the last answer may be in flight.
        meant = act["feedback_sent"] + act["feedback_dropped"] + act["feedback_silenced"]
        seen = fb["frames"] - fb["repeated"] + fb["lost_frames"]
        end_gap = unrevealed_gap(act, fb)
        if case == "drop1" or case == "drop5" or case == "drop20":
            rate = act["feedback_dropped"] / max(act["commands"], 1)
            check(abs(rate - DROP_RATES[case]) < 0.3 * DROP_RATES[case], f"drop rate {rate:.4f}")
            check(meant - seen == end_gap,
                  f"lost {fb['lost_frames']} + {end_gap} after the last frame received = dropped {act['feedback_dropped']} (meant {meant}, seen {seen})")
        elif case == "crc":
            check(0 <= act["feedback_corrupted"] - fb["bad_crc"] <= 1, "every corrupted frame failed the CRC check")
            check(meant - seen == end_gap,
                  f"lost {fb['lost_frames']} + {end_gap} after the last frame received = corrupted (meant {meant}, seen {seen})")
        elif case == "jump":
            check(fb["lost_frames"] == 4, "the jump by 5 reads as one gap of 4 frames")
            check(0 <= act["feedback_sent"] - fb["frames"] <= 1, "every frame arrived and was used")
        elif case == "duplicate":
            dup = act["feedback_duplicated"]
            check(dup > 0 and 0 <= dup - fb["repeated"] <= 1, f"every copy ({dup}) is a repeated counter")
            check(fb["repeated_ignored"] == fb["repeated"], "and was not used")
            check(fb["lost_frames"] == 0, "nothing lost")
        elif case == "frozen":
            check(fb["repeated_ignored"] >= 8, f"{fb['repeated_ignored']} frames with a frozen counter ignored")
        elif case == "restart":
            check(act["restarts"] == 1, "the node restarted once")
            check(act["ignored_while_restarting"] > 0, f"{act['ignored_while_restarting']} commands came while it rebooted")
        elif case == "nan_force":
            check(act["sensor_faults"] > 0 and fb["node_fault_frames"] > 0,
                  f"the node flagged {act['sensor_faults']} sensor faults, the controller saw {fb['node_fault_frames']}")
        elif case == "range_force":
            check(act["feedback_clipped"] > 0 and fb["range_edge_frames"] > 0,
                  f"the node clipped {act['feedback_clipped']} frames, the controller saw {fb['range_edge_frames']} at the edge")
        elif case == "bus_off":
            # vcan delivers every frame whatever the ports believe, so here the node gets the
            # TRIPPED commands at once (on a real bus it would first time out: FaultMatrix).
            check(ctl["bus"]["bus_off_events"] == 1 and fb["bus_off_ticks"] > 0,
                  f"one bus-off event, {fb['bus_off_ticks']} ticks bus-off")
            check(act["can"]["bus_off_events"] == 1 and act["node_state"] == 3,
                  "the node saw the bus-off too, kept running, and holds after the TRIPPED commands")
        elif case == "stuck":
            t = ctl.get("trip_time_s") or 0.0
            check(1.1 <= t < 1.5, f"tripped {t:.3f} s into the run: the sensor froze at 1.0 s, the monitor's window is 0.1 s")
            check_envelope(check, case, a.out)
        elif case in ("velocity", "acceleration"):
            check_envelope(check, case, a.out)
        elif case == "poly1_ramp":
            t = ctl.get("trip_time_s") or 0.0
            c = check_envelope(check, case, a.out)
            check(RAMP_EDGE_CROSSED_S - 0.1 <= t <= RAMP_EDGE_CROSSED_S + 0.5 and max(map(abs, c)) <= 1.5 * NO_DELAY_PEAK_M,
                  f"the delay ramp out of the stable interval tripped at {t:.3f} s (trip edge crossed at {RAMP_EDGE_CROSSED_S:.3f} s), "
                  f"|command| <= {max(map(abs, c)):.3g} m <= 1.5 x the no-delay peak")
        elif case in ("chatter", "chatter16"):
            t = ctl.get("trip_time_s") or 0.0
            c = check_envelope(check, case, a.out)
            what = "poly:2 for 16 ms" if case == "chatter16" else "poly:3 for 8 ms"
            check(t < 0.5 and max(map(abs, c)) <= 1.5 * NO_DELAY_PEAK_M,
                  f"over-compensation ({what}) tripped at {t:.4f} s, |command| <= {max(map(abs, c)):.3g} m <= 1.5 x the no-delay peak")

        # The logs: every frame one program sent, the other received (but for one in flight at the end).
        # The controller starts sending (IDLE commands) while the node may still be opening its
        # socket: the commands before the node's first reception are counted as "before it listened".
        c, n = LogCounts(f"{a.out}/{case}.controller.log"), LogCounts(f"{a.out}/{case}.actuator.log")
        check(c.bad == 0 and n.bad == 0, "both logs parse as candump -L")
        early = sent_before(f"{a.out}/{case}.controller.log", COMMAND_ID, first_time(f"{a.out}/{case}.actuator.log", COMMAND_ID, "R"))
        for frame_id, sender, receiver, before in ((COMMAND_ID, c, n, early), (FEEDBACK_ID, n, c, 0)):
            sent, got = sender.counts.get(("T", frame_id), 0), receiver.counts.get(("R", frame_id), 0)
            check(sent > 0 and 0 <= sent - before - got <= 1,
                  f"0x{frame_id:03X}: {sent} sent, {got} received" + (f", {before} before the node listened" if before else ""))
        check(sent == act["feedback_sent"] + (act.get("feedback_duplicated") or 0), "the node's log has every feedback frame it counted")
        check(ctl["log"]["dropped"] == 0 and act["log"]["dropped"] == 0 and ctl["log"]["failed"] == 0 and act["log"]["failed"] == 0,
              "no log record lost")
        failures += check.failures

    print("FAILED: " + "; ".join(failures) if failures else f"all {len(a.cases)} fault cases as documented")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main())
