#!/usr/bin/python3
"""Checks a soak_hil.sh run from the files the VM brought back: the controller COMPLETED the whole
record with no deadline miss, neither log lost or failed a record, and the two candump -L logs
account for every frame (each streamed line by line: about 2.5 M lines each). Prints the figures;
exit 1 on a failed check."""
import argparse
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from hil_common import COMMAND_ID as COMMAND, FEEDBACK_ID as FEEDBACK, Checks, LogCounts, load_json  # noqa: E402

def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--out", required=True)
    ap.add_argument("--duration", type=float, required=True)
    a = ap.parse_args()
    check = Checks()
    ctl = load_json(f"{a.out}/controller.json")
    act = load_json(f"{a.out}/actuator.json")
    rc_ctl = open(f"{a.out}/controller.rc").read().strip()
    rc_act = open(f"{a.out}/actuator.rc").read().strip()
    tm = ctl["timing"]
    lat, c2f = tm["lateness"], tm["command_to_feedback"]
    print(f"state {ctl['state']} trip {ctl['trip_reason']}; run ticks {ctl['ticks']} "
          f"({ctl['ticks'] * ctl['dt_s']:.3f} s of run at dt {ctl['dt_s']} s)")
    print(f"lateness p50/p99/max {lat['p50_us']:.1f}/{lat['p99_us']:.1f}/{lat['max_us']:.1f} us over {lat['count']} ticks; "
          f"deadline misses {tm['deadline_misses']}, missed periods {tm['missed_periods']}, "
          f"process overruns {tm['process_overruns']}, sleep errors {tm['sleep_errors']}")
    print(f"command-to-feedback p50/p99/max {c2f['p50_us']:.1f}/{c2f['p99_us']:.1f}/{c2f['max_us']:.1f} us; "
          f"realtime {ctl['realtime']}")
    rt = ctl["realtime"]
    check(rt["sched_fifo"] and rt["mlockall"] and rt["huge_pages_disabled"],
          "the controller ran with SCHED_FIFO, mlockall and transparent huge pages off (hal::RealtimeSetup)")
    try:  # the kernel's page work during the run (the guest's /proc/vmstat before and after)
        print("guest vmstat (start -> end): " + open(f"{a.out}/vmstat.txt").read().strip().replace("\n", "; "))
    except OSError:
        pass
    g = ctl.get("ground", {})
    print(f"ground source {g}")
    if g.get("source") == "streamed":
        check(g["underruns"] == 0 and g["overflows"] == 0 and g["pushed"] == g["stream_samples"] > 0,
              f"--stream: all {g['stream_samples']} samples fed, no underrun ({g['underruns']}), no overflow "
              f"({g['overflows']}); lowest fill at a top-up {g['min_fill']} of {g['stream_capacity']}")
    check(rc_ctl == "0" and ctl["state"] == "COMPLETED" and not ctl["tripped"], f"the controller COMPLETED (exit {rc_ctl})")
    check(rc_act == "0", f"the actuator exited 0 (exit {rc_act})")
    # The run covers the whole record: ticks >= duration / dt (plus the ramp home and the tail).
    check(ctl["ticks"] * ctl["dt_s"] >= a.duration, f"the run covered the whole {a.duration:.0f} s record")
    check(tm["deadline_misses"] == 0 and tm["missed_periods"] == 0, "no deadline miss, no missed period")
    fb = ctl["feedback"]
    check(fb["lost_frames"] == 0 and fb["bad_crc"] == 0 and fb["repeated"] == 0 and fb["send_failures"] == 0,
          f"feedback: {fb['frames']} frames, none lost ({fb['lost_frames']}), bad CRC {fb['bad_crc']}, "
          f"repeated {fb['repeated']}, send failures {fb['send_failures']}")
    # One command timeout is the end of the run: the controller has exited, the node keeps listening
    # for --idle-exit-s. Any other would be a gap in the commands.
    check(act["command_lost_frames"] == 0 and act["command_errors"] == 0 and act["command_timeouts"] <= 1
          and act["send_failures"] == 0 and act["feedback_dropped"] == 0,
          f"actuator: {act['commands']} commands, none lost ({act['command_lost_frames']}), errors "
          f"{act['command_errors']}, timeouts {act['command_timeouts']}, send failures {act['send_failures']}")
    check(ctl["bus"]["receive_dropped"] == 0 and act["can"]["receive_dropped"] == 0, "no socket receive drop on either side")
    for who, j in (("controller", ctl), ("actuator", act)):
        lg = j["log"]
        check(lg["dropped"] == 0 and lg.get("failed") is False,
              f"{who} log: {lg['written']} records written, dropped {lg['dropped']}, failed {lg.get('failed')}")

    # Both logs are stamped by the same guest clock. The controller's last T frame ends its last tick:
    # what the node sent after it (the answer to that last command, and the node's own heartbeats and
    # status frames while it waits --idle-exit-s) went out after the controller had stopped reading
    # the bus, so it is counted apart ("after the controller's end"), not as received or lost.
    cl = LogCounts(f"{a.out}/controller.log")
    nl = LogCounts(f"{a.out}/actuator.log", cl.last_t)
    c, ccom, cbad, c0, c1 = cl.counts, cl.comments, cl.bad, cl.first, cl.last
    n, late, ncom, nbad, n0, n1 = nl.counts, nl.late, nl.comments, nl.bad, nl.first, nl.last
    print(f"controller.log: {sum(c.values())} frames over {c1 - c0:.3f} s, {ccom} comment lines; "
          f"actuator.log: {sum(n.values())} frames over {n1 - n0:.3f} s, {ncom} comment lines")
    for k in sorted(set(c) | set(n), key=lambda k: (k[1], k[0])):
        extra = f" ({late[k[1]]} after the controller's end)" if k[0] == "T" and late.get(k[1]) else ""
        print(f"  0x{k[1]:03X} {k[0]}: controller.log {c.get(k, 0)}, actuator.log {n.get(k, 0)}{extra}")
    check(cbad == 0 and nbad == 0 and ccom == 0 and ncom == 0,
          "both logs parse as candump -L, with no comment (drop) line")
    check(sum(c.values()) == ctl["log"]["written"] and sum(n.values()) == act["log"]["written"],
          "each log holds as many frames as its writer says it wrote")
    cmd_sent, cmd_got = c.get(("T", COMMAND), 0), n.get(("R", COMMAND), 0)
    fb_sent, fb_got = n.get(("T", FEEDBACK), 0), c.get(("R", FEEDBACK), 0)
    print(f"command 0x{COMMAND:03X}: {cmd_sent} sent (controller.log), {cmd_got} received (actuator.log), "
          f"{act['commands']} decoded by the actuator")
    fb_late = late.get(FEEDBACK, 0)
    print(f"feedback 0x{FEEDBACK:03X}: {fb_sent} sent (actuator.log; {fb_late} after the controller's end), {fb_got} "
          f"received (controller.log), {act['feedback_sent']} counted sent by the actuator, {fb['frames']} counted "
          f"received by the controller")
    check(cmd_sent >= a.duration / ctl["dt_s"], "at least one command per tick of the record")
    check(cmd_sent == cmd_got == act["commands"], "every command frame sent was received (logs and counters)")
    check(fb_sent == act["feedback_sent"] and fb_got == fb["frames"] and fb_late <= 1 and fb_sent - fb_late == fb_got,
          "every feedback frame sent while the controller ran was received (logs and counters); at most the answer "
          "to its last command came after")
    # Every frame on the bus, whatever its id: what one side sent, the other received.
    sent_c = sum(v for k, v in c.items() if k[0] == "T")
    check(sent_c == ctl["bus"]["sent"] and sum(v for k, v in n.items() if k[0] == "T") == act["can"]["sent"],
          f"each log's T frames equal its port's sent counter (controller {ctl['bus']['sent']}, actuator {act['can']['sent']})")
    check(all(c.get(("T", i), 0) == n.get(("R", i), 0) for d, i in c if d == "T")
          and all(n.get(("T", i), 0) - late.get(i, 0) == c.get(("R", i), 0) for d, i in n if d == "T"),
          "for every identifier, the frames one side sent (while the other listened) the other received")
    return check.exit_code()


if __name__ == "__main__":
    sys.exit(main())
