#!/usr/bin/env python3
"""Compares two JSON documents (or two CSV files with --csv) number by number.

Usage: compare_json.py [--rel R] [--csv] EXPECTED ACTUAL
Structure, strings and booleans must be equal; numbers within a relative R (default 1e-9) of
the larger magnitude, or both below 1e-300. Prints the worst relative difference; exit 1 with
every mismatch listed otherwise."""
import argparse
import csv
import json
import sys


def numbers_close(a, b, rel):
    scale = max(abs(a), abs(b))
    return scale < 1e-300 or abs(a - b) <= rel * scale, (abs(a - b) / scale if scale >= 1e-300 else 0.0)


def walk(a, b, path, rel, out):
    if isinstance(a, bool) or isinstance(b, bool) or not (isinstance(a, (int, float)) and isinstance(b, (int, float))):
        if type(a) is not type(b):
            out["bad"].append(f"{path}: {a!r} vs {b!r}")
        elif isinstance(a, dict):
            if a.keys() != b.keys():
                out["bad"].append(f"{path}: keys {sorted(a)} vs {sorted(b)}")
            for k in a.keys() & b.keys():
                walk(a[k], b[k], f"{path}.{k}", rel, out)
        elif isinstance(a, list):
            if len(a) != len(b):
                out["bad"].append(f"{path}: {len(a)} vs {len(b)} elements")
            for i, (x, y) in enumerate(zip(a, b)):
                walk(x, y, f"{path}[{i}]", rel, out)
        elif a != b:
            out["bad"].append(f"{path}: {a!r} vs {b!r}")
        return
    ok, d = numbers_close(float(a), float(b), rel)
    out["count"] += 1
    out["worst"] = max(out["worst"], d)
    if not ok:
        out["bad"].append(f"{path}: {a!r} vs {b!r} (relative {d:.3g})")


def read_csv(path):
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    def value(s):
        try:
            return float(s)
        except ValueError:
            return s
    return [[value(c) for c in row] for row in rows]


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--rel", type=float, default=1e-9)
    ap.add_argument("--csv", action="store_true")
    ap.add_argument("expected")
    ap.add_argument("actual")
    args = ap.parse_args()
    load = read_csv if args.csv else (lambda p: json.load(open(p)))
    out = {"count": 0, "worst": 0.0, "bad": []}
    walk(load(args.expected), load(args.actual), "$", args.rel, out)
    for line in out["bad"][:40]:
        print("MISMATCH", line)
    print(f"{args.actual}: {out['count']} numbers, worst relative difference {out['worst']:.3g} (bar {args.rel:g})"
          + ("" if not out["bad"] else f", {len(out['bad'])} mismatches"))
    if out["count"] == 0:
        print("FAIL: no numbers compared")
        return 1
    return 1 if out["bad"] else 0


if __name__ == "__main__":
    sys.exit(main())
