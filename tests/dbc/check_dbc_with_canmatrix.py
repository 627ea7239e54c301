#!/usr/bin/python3
"""Loads firmware/protocol/rths.dbc with canmatrix (Debian's python3-canmatrix, a DBC tool that
shares no code with rths) and decodes every frame printed by protocol_vectors. Each signal our
decoders read must be there with the same value (to 1e-9 of its scale), and canmatrix must not
find signals our decoders do not carry (apart from Crc and the multiplexor).
Usage: check_dbc_with_canmatrix.py DBC VECTORS_JSONL"""
import json
import sys
import warnings

warnings.simplefilter("ignore")  # canmatrix 0.9.5 prints SyntaxWarnings on Python 3.11
import canmatrix  # noqa: E402
import canmatrix.formats  # noqa: E402


def main(dbc_path, vectors_path):
    db = canmatrix.formats.loadp_flat(dbc_path)
    failures, frames, signals = [], 0, 0
    with open(vectors_path) as f:
        for line_no, line in enumerate(f, 1):
            v = json.loads(line)
            frame = db.frame_by_id(canmatrix.ArbitrationId(v["id"]))
            where = f"line {line_no} ({v['message']}, id 0x{v['id']:x})"
            if frame is None:
                failures.append(f"{where}: the DBC has no message with this identifier")
                continue
            if frame.name != v["message"]:
                failures.append(f"{where}: the DBC calls it {frame.name}")
            if frame.is_fd != v["fd"]:
                failures.append(f"{where}: the DBC says fd={frame.is_fd}")
            data = bytes.fromhex(v["data"])
            if frame.size != len(data):
                failures.append(f"{where}: DBC length {frame.size}, frame length {len(data)}")
                continue
            decoded = {name: float(s.phys_value) for name, s in frame.decode(data).items()}
            frames += 1
            for name, want in v["signals"].items():
                signals += 1
                if name not in decoded:
                    failures.append(f"{where}: canmatrix did not decode {name}")
                    continue
                scale = float(frame.signal_by_name(name).factor)
                if abs(decoded[name] - want) > 1e-9 * max(1.0, scale):
                    failures.append(f"{where}: {name} is {decoded[name]!r} in canmatrix, {want!r} in rths")
            extra = set(decoded) - set(v["signals"]) - {"Crc", "Mux"}
            if extra:
                failures.append(f"{where}: canmatrix decoded signals rths does not carry: {sorted(extra)}")
    for msg in failures[:40]:
        print("FAIL", msg)
    print(f"canmatrix {getattr(canmatrix, '__version__', '?')}: {frames} frames, {signals} signals compared, "
          f"{len(failures)} mismatches")
    return 1 if failures or frames == 0 else 0


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit(__doc__)
    sys.exit(main(sys.argv[1], sys.argv[2]))
