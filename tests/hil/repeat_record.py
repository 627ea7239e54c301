#!/usr/bin/python3
"""repeat_record.py RECORD.csv DURATION_S OUT.csv: the record (time_s,accel_g at a uniform step)
repeated end to end, times continuing at the record's own step, up to DURATION_S (inclusive)."""
import csv
import sys


def main():
    src, duration, dst = sys.argv[1], float(sys.argv[2]), sys.argv[3]
    with open(src) as f:
        rows = [(float(r["time_s"]), r["accel_g"]) for r in csv.DictReader(f)]
    step = rows[1][0] - rows[0][0]
    if len(rows) < 2 or any(abs((b[0] - a[0]) - step) > 1e-9 for a, b in zip(rows, rows[1:])):
        sys.exit(f"{src}: not a uniform step")
    n = int(round(duration / step)) + 1
    with open(dst, "w") as f:
        f.write("time_s,accel_g\n")
        for k in range(n):
            f.write(f"{k * step:.6f},{rows[k % len(rows)][1]}\n")
    print(f"{dst}: {n} samples at {step} s ({(n - 1) * step:.2f} s), {src} ({len(rows)} samples) repeated")


if __name__ == "__main__":
    main()
