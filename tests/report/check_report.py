#!/usr/bin/python3
"""The test report of rths-log evaluate --out, as a lab opens it: report.html is self-contained
(no script, no external file, font or style: every reference inside the page), it renders in
headless Chromium (Debian's chromium) with no console message, and the screenshot is not blank.
A tripped run's report shows the trip (in its table, and marked on every time plot); a garbage
run gives exit 2 and no report. The screenshots stay in WORK_DIR to be looked at.
Usage: check_report.py RTHS_SIM RTHS_LOG RTHS_ANALYZE SOURCE_DIR WORK_DIR"""
import json
import os
import re
import shutil
import struct
import subprocess
import sys
import zlib

import numpy as np

sys.path.insert(0, os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
from script_checks import check, elcentro_head, finish, fresh, run  # noqa: E402

sim, log, analyze, source, work = sys.argv[1:6]
fresh(work)
paper = os.path.join(source, "examples", "paper_2dof.toml")


def png_pixels(path):
    """RGB(A) pixels of an 8-bit PNG, with the five scanline filters undone (no image library)."""
    data = open(path, "rb").read()
    assert data[:8] == b"\x89PNG\r\n\x1a\n", "not a PNG"
    pos, idat, width = 8, b"", 0
    while pos < len(data):
        length, kind = struct.unpack(">I4s", data[pos:pos + 8])
        body = data[pos + 8:pos + 8 + length]
        if kind == b"IHDR":
            width, height, depth, colour = struct.unpack(">IIBB", body[:10])
            assert depth == 8 and colour in (2, 6), f"PNG depth {depth}, colour type {colour}"
            channels = 3 if colour == 2 else 4
        elif kind == b"IDAT":
            idat += body
        pos += 12 + length
    raw = zlib.decompress(idat)
    stride = width * channels
    out = np.zeros((height, stride), dtype=np.int32)
    prev = np.zeros(stride, dtype=np.int32)
    for y in range(height):
        f, line = raw[y * (stride + 1)], np.frombuffer(raw, dtype=np.uint8, count=stride, offset=y * (stride + 1) + 1).astype(np.int32)
        if f == 0:
            cur = line
        elif f == 2:
            cur = (line + prev) & 255
        else:
            cur = np.zeros(stride, dtype=np.int32)
            for x in range(stride):
                a = cur[x - channels] if x >= channels else 0
                b, c = prev[x], (prev[x - channels] if x >= channels else 0)
                if f == 1:
                    p = a
                elif f == 3:
                    p = (a + b) // 2
                else:
                    pa, pb, pc = abs(b - c), abs(a - c), abs(a + b - 2 * c)
                    p = a if pa <= pb and pa <= pc else b if pb <= pc else c
                cur[x] = (line[x] + p) & 255
        out[y], prev = cur, cur
    return out.reshape(height, width, channels)[:, :, :3]


def screenshot(html, name):
    shot = os.path.join(work, name + ".png")
    # Half scale: a 640 x 1200 image, which the pure-Python PNG decoder below reads in a second.
    r = subprocess.run(["chromium", "--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars", "--window-size=1280,2400",
                        "--force-device-scale-factor=0.5",
                        "--enable-logging=stderr", "--v=0", f"--screenshot={shot}", "file://" + os.path.abspath(html)],
                       capture_output=True, text=True, timeout=180)
    check(r.returncode == 0 and os.path.exists(shot), f"{name}: chromium rendered it (exit {r.returncode})")
    console = [l for l in r.stderr.splitlines() if "CONSOLE" in l]
    check(not console, f"{name}: no console message" + ("".join("\n     " + l for l in console[:5])))
    return png_pixels(shot)


def self_contained(html, name):
    text = open(html, encoding="utf-8").read()
    check("<script" not in text.lower(), f"{name}: no script")
    external = re.findall(r"""(?:src|href)\s*=\s*["']([^"'#][^"']*)["']""", text)
    check(not external, f"{name}: every src and href inside the page (outside: {external[:3]})")
    check("@import" not in text and "url(" not in text and "<link" not in text, f"{name}: no external style or font")
    return text


limit = os.path.join(work, "limit.json")
run(analyze, "limit", paper, "--dt", str(1 / 2048), "--margin-s", "0.0005", "--out", limit)
record = elcentro_head(source, work)

# A run that trips (a delay past the limit's) and one that does not.
cases = {"tripped": ["--delay-s", "0.0075", "--limit", limit], "stable": ["--delay-s", "0.003", "--limit", limit]}
for name, extra in cases.items():
    out = os.path.join(work, name)
    run(sim, "emulate", paper, "--excitation", record, "--scale-g", "0.5", "--dt", str(1 / 2048), "--mode", "rig", "--out", out, *extra)
    rep = os.path.join(work, name + "_report")
    r = run(log, "evaluate", os.path.join(out, "history.csv"), "--model", paper, "--limit", limit, "--out", rep)
    check("report.html" in r.stdout, f"{name}: {r.stdout.strip().splitlines()[-1]}")
    for fig in ("time_history", "floors", "spectra", "synchronisation", "delay_estimates", "energy_indicator", "tracking_indicator"):
        check(os.path.getsize(os.path.join(rep, fig + ".png")) > 5000 and os.path.getsize(os.path.join(rep, fig + ".svg")) > 5000,
              f"{name}: {fig}.png and .svg")
    html = self_contained(os.path.join(rep, "report.html"), name)
    check(html.count("<svg") == 7, f"{name}: the seven figures inline ({html.count('<svg')})")
    px = screenshot(os.path.join(rep, "report.html"), name)
    ink = float(np.mean(np.any(px < 200, axis=2)))
    check(ink > 0.03, f"{name}: the screenshot is not blank ({ink * 100:.1f} % of its pixels are ink)")
    if name == "tripped":
        check("TRIPPED: delay_limit" in html, "tripped: the report's table names the trip")
        marked = [fig for fig in ("time_history", "floors", "delay_estimates", "energy_indicator", "tracking_indicator")
                  if "TRIPPED (delay_limit) at" in open(os.path.join(rep, fig + ".svg"), encoding="utf-8").read()]
        check(len(marked) == 5, f"tripped: every time plot marks the trip ({', '.join(marked)})")
    else:
        check("None: the run neither tripped nor diverged." in html, "stable: the report says there was no trip")

# The CAN log of a tripped bus-mode run, evaluated by replaying the controller on it: the report
# shows the trip. The same log cut in the middle of a line, and garbage: exit 2, no report.
bus_log = os.path.join(work, "tripped_bus", "controller.log")
os.makedirs(os.path.dirname(bus_log), exist_ok=True)
bench = ["--force-lsb-n", "0.002", "--displacement-lsb-m", "2e-6"]
run(sim, "emulate", paper, "--excitation", record, "--scale-g", "0.5", "--dt", str(1 / 2048), "--mode", "bus", "--delay-s", "0.0075",
    "--limit", limit, *bench, "--can-log", bus_log, "--out", os.path.join(work, "tripped_bus"))
replay = ["--model", paper, "--excitation", record, "--scale-g", "0.5", "--dt", str(1 / 2048), "--limit", limit]
rep = os.path.join(work, "tripped_log_report")
r = run(log, "evaluate", bus_log, *replay, "--out", rep)
html = self_contained(os.path.join(rep, "report.html"), "tripped_log")
check("TRIPPED: delay_limit" in html, "tripped log: the report's table names the trip")
ev = json.load(open(os.path.join(rep, "evaluation.json")))
check(ev["source"]["format"] == "candump" and ev["source"]["replay"]["equal"] == ev["source"]["replay"]["commands"],
      f"tripped log: every command replayed byte for byte ({ev['source']['replay']})")
px = screenshot(os.path.join(rep, "report.html"), "tripped_log")
check(float(np.mean(np.any(px < 200, axis=2))) > 0.03, "tripped log: the screenshot is not blank")
text = open(bus_log, "rb").read()
cut = os.path.join(work, "cut.log")
with open(cut, "wb") as f:
    f.write(text[: len(text) // 2 + 7])
shutil.copy(bus_log + ".json", cut + ".json")
rep = os.path.join(work, "cut_report")
r = run(log, "evaluate", cut, *replay, "--out", rep, expect=2)
check("cut.log" in r.stderr and not os.path.exists(rep), f"cut log: exit 2, no report: {r.stderr.strip()}")
noise = os.path.join(work, "noise.log")
with open(noise, "wb") as f:
    f.write(bytes((i * 37 + 11) % 256 for i in range(4096)))
shutil.copy(bus_log + ".json", noise + ".json")  # a sidecar, so that it is the lines that are refused
rep = os.path.join(work, "noise_report")
r = run(log, "evaluate", noise, *replay, "--out", rep, expect=2)
check("noise.log" in r.stderr and not os.path.exists(rep), f"garbage log: exit 2, no report: {r.stderr.strip()}")

# A garbage run: exit 2, a clear message, no report.
garbage = os.path.join(work, "garbage.csv")
with open(garbage, "wb") as f:
    f.write(b"time_s,ground_accel_mps2,x1_m,x2_m,no_delay_x1_m,no_delay_x2_m\n" + b"0,0,0,0,0,0\n" * 10 + b"1,\x00\xff,2,2,2,2\n")
rep = os.path.join(work, "garbage_report")
r = run(log, "evaluate", garbage, "--model", paper, "--out", rep, expect=2)
check("garbage.csv:12: column ground_accel_mps2: '\\x00\\xff' is not a finite number" in r.stderr and not os.path.exists(rep), f"garbage: exit 2, no report: {r.stderr.strip()}")

finish()
