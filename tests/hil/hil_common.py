"""Shared by the HIL checkers and drivers (tests/hil/*.py): the checks' report, the one reader of our
candump -L logs, and the guest script that runs rths-actuator, then rths-controller, in the VM."""
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
DT = 1.0 / 2048
SCALE = "--force-lsb-n 0.002 --displacement-lsb-m 0.000002"  # the protocol's scaling for these models
COMMAND_ID, FEEDBACK_ID = 0x100, 0x101


class Checks:
    """Prints each check as "ok   WHAT" or "FAIL WHAT" and keeps the failures; `prefix` goes before
    the word and `context` before a failure's text in the list."""

    def __init__(self, prefix="", context=""):
        self.failures = []
        self.prefix = prefix
        self.context = context

    def __call__(self, ok, what):
        print(f"{self.prefix}{'ok   ' if ok else 'FAIL '}{what}", flush=True)
        if not ok:
            self.failures.append(f"{self.context}{what}")
        return ok

    def exit_code(self):
        return 1 if self.failures else 0


# A frame line as rths' log writers and can-utils' candump -L write it, with our direction suffix:
# (SECONDS.MICROS) IFACE ID#DATA or ID##FLAGS+DATA (CAN FD), then " R" or " T" when logged with it.
CANDUMP_FRAME = re.compile(r"^\((\d+\.\d+)\) (\S+) ([0-9A-Fa-f]+)#(#?)([0-9A-Fa-f]*)(?: ([RT]))?$")


def read_candump(path):
    """Yields ("frame", t, iface, id, direction or "?"), ("comment", line) for lines that do not
    start with '(' (the writers' drop records), or ("bad", line) for a frame line that does not parse."""
    with open(path) as f:
        for line in f:
            line = line.rstrip("\n")
            if not line.startswith("("):
                yield ("comment", line)
                continue
            m = CANDUMP_FRAME.match(line)
            if not m:
                yield ("bad", line)
                continue
            yield ("frame", float(m.group(1)), m.group(2), int(m.group(3), 16), m.group(6) or "?")


class LogCounts:
    """The frames of one log per (direction, id), its comment and malformed lines, its first and last
    timestamps and its last T timestamp; with `cut`, the T frames per id stamped after it (late)."""

    def __init__(self, path, cut=None):
        self.counts, self.late, self.comments, self.bad = {}, {}, 0, 0
        self.first = self.last = self.last_t = None
        for rec in read_candump(path):
            if rec[0] == "comment":
                self.comments += 1
                continue
            if rec[0] == "bad":
                self.bad += 1
                continue
            _, t, _, frame_id, direction = rec
            key = (direction, frame_id)
            self.counts[key] = self.counts.get(key, 0) + 1
            self.first = t if self.first is None else self.first
            self.last = t
            if direction == "T":
                self.last_t = t
                if cut is not None and t > cut:
                    self.late[frame_id] = self.late.get(frame_id, 0) + 1


def frame_times(path, frame_id, direction):
    """Timestamps of the frames with this identifier and direction."""
    for rec in read_candump(path):
        if rec[0] == "frame" and rec[3] == frame_id and rec[4] == direction:
            yield rec[1]


def first_time(path, frame_id, direction):
    return next(frame_times(path, frame_id, direction), float("inf"))


def sent_before(path, frame_id, t):
    return sum(1 for ts in frame_times(path, frame_id, "T") if ts < t)


def unrevealed_gap(act, fb):
    """Feedback frames the node meant to send after the last one the controller received (dropped,
    corrupted, or in flight when it stopped): no later frame revealed them to the sequence check."""
    return (act["next_feedback_counter"] - 1 - fb["last_counter"]) % 16


def load_json(path):
    with open(path) as f:
        return json.load(f)


def rig_pair(tag, model, excitation, actuator_args, controller_args):
    """Guest lines: rths-actuator in the background, rths-controller until its run ends (its summary
    in $O/TAG.json, its output in $O/TAG.out), then the actuator's end. `model` and `excitation` are
    guest paths; the script must set O=$RTHS_HIL_OUT first."""
    return [
        f"rths-actuator {model} --can vcan0 --excitation {excitation} {actuator_args} > $O/{tag}.actuator.out 2>&1 &",
        "apid=$!",
        f"rths-controller {model} --can vcan0 --excitation {excitation} {controller_args} --json $O/{tag}.json > $O/{tag}.out 2>&1",
        "wait $apid",
    ]


def run_vm(work_dir, lines, files, timeout=900):
    """Boots the VM (vm/run-in-vm.sh) on the guest script `lines` with `files`; the results are in
    WORK_DIR/vm/files. Raises on a harness or script failure."""
    os.makedirs(work_dir, exist_ok=True)
    script = os.path.join(work_dir, "guest.sh")
    with open(script, "w") as f:
        f.write("\n".join(["set +e", "O=$RTHS_HIL_OUT", "F=$RTHS_HIL_FILES", *lines]) + "\n")
    subprocess.run(["bash", os.path.join(HERE, "vm", "run-in-vm.sh"), "--timeout", str(timeout), "--out",
                    os.path.join(work_dir, "vm"), "--script", script, "--files", *files], check=True, stdout=subprocess.DEVNULL)
    return os.path.join(work_dir, "vm", "files")


def model_file(work, mass, servo_s=0.0):
    """The experiment frame with the numerical mass mN = `mass` (and, with `servo_s`, a first-order
    servo in its [actuator] table) as a file in `work`, for the programs in the VM."""
    src = open(os.path.join(ROOT, "examples", "experiment_frame.toml")).read()
    text = src.replace("mass_kg = 5.28                # mN", f"mass_kg = {mass}                # mN", 1)
    if text == src:
        sys.exit("examples/experiment_frame.toml has no 'mass_kg = 5.28 # mN' line")
    name = f"frame_mN{mass:g}.toml"
    if servo_s > 0.0:
        text += f'\n[actuator]\ndynamics = "first-order"\ntime_constant_s = {servo_s!r}\n'
        name = f"frame_mN{mass:g}_servo.toml"
    path = os.path.join(work, name)
    open(path, "w").write(text)
    return path


def hil_args():
    """The drivers' arguments, --bin BUILD --work DIR (made if missing), and a fresh Checks."""
    import argparse
    ap = argparse.ArgumentParser()
    ap.add_argument("--bin", required=True)
    ap.add_argument("--work", required=True)
    a = ap.parse_args()
    os.makedirs(a.work, exist_ok=True)
    return a, Checks()


def rths_analyze(bin_dir, *args):
    return subprocess.run([f"{bin_dir}/analysis_tool/rths-analyze", *args], check=True, capture_output=True, text=True).stdout


if __name__ == "__main__":
    sys.exit("hil_common.py is a module: the HIL scripts import it")
