#!/usr/bin/env python3
"""arm_logs_matches_csv_test.py --armlog BIN --python-types DIR LOG...

tools/python/arm_logs decodes each LOG (with lcm-gen's Python types) into per-channel tables;
`armlog csv --channel '.*' --output-dir` exports the same log from C++ (its decoder is driven by
the messages/*.lcm definitions). Every cell of every CSV column of every channel must equal the
Python value exactly: integers as integers, doubles bit for bit (17 significant digits read back
to the same double; NaN as nan, so only NaN-ness is compared), booleans as 0/1, strings as the
same text. No tolerance: both read the same bytes.

Then the same for damage: each LOG cut short and with a byte of an event header changed must
give the same damage lines from both (with and without --skip-damaged), and the same rows
before the damage.
Prints "N passed, M failed"; exit 0 only if all passed.
"""
import argparse
import csv
import math
import os
import shutil
import struct
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, "..", "..", "tools", "python"))

passed = 0
failed = 0


def check(ok, what):
    global passed, failed
    if ok:
        passed += 1
    else:
        failed += 1
        print("FAIL:", what)
    return ok


def same(cell, v):
    if v is None:
        return cell == ""
    if isinstance(v, bool):
        return cell == ("1" if v else "0")
    if isinstance(v, int):
        return cell == str(v)
    if isinstance(v, float):
        try:
            c = float(cell)
        except ValueError:
            return False
        if math.isnan(v) or math.isnan(c):
            return math.isnan(v) and math.isnan(c) and cell == "nan"
        return struct.pack(">d", c) == struct.pack(">d", v)
    return cell == v


def export(armlog, log, outdir, skip):
    if os.path.isdir(outdir):
        shutil.rmtree(outdir)
    argv = [armlog, "csv", log, "--channel", ".*", "--output-dir", outdir]
    if skip:
        argv.append("--skip-damaged")
    p = subprocess.run(argv, capture_output=True, text=True)
    files = {}
    for line in p.stdout.splitlines():
        path, _rows, channel = line.split("\t")
        with open(path, newline="") as f:
            files[channel] = list(csv.reader(f))
    damage = [l[len("armlog: "):] for l in p.stderr.splitlines() if l.startswith("armlog: damaged")]
    return p.returncode, files, damage


def compare(arm_logs, armlog, log, tmp, label, skip=False, expect_rc=0):
    rc, files, damage = export(armlog, log, os.path.join(tmp, "csv"), skip)
    check(rc == expect_rc, f"{label}: armlog csv exit {rc}, expected {expect_rc}")
    py = arm_logs.read(log, skip_damaged=skip)
    check(damage == py.damage_reports(),
          f"{label}: damage reports differ:\n  armlog: {damage}\n  python: {py.damage_reports()}")
    check(sorted(files) == sorted(py.channels),
          f"{label}: channels differ: csv {sorted(files)} python {sorted(py.channels)}")
    cells = 0
    for channel, rows in files.items():
        if channel not in py.tables:
            continue
        t = py.tables[channel]
        header, body = rows[0], rows[1:]
        if not check(len(body) == len(t), f"{label} {channel}: {len(body)} csv rows, {len(t)} python"):
            continue
        missing = [c for c in header if c not in t]
        if not check(not missing, f"{label} {channel}: python lacks columns {missing}"):
            continue
        # Every field of the first message is a CSV column (the CSV's columns come from it).
        first = [c for c in t._rows[0] if not c.startswith("@")]
        check(all(c in header for c in first),
              f"{label} {channel}: csv lacks {[c for c in first if c not in header]}")
        bad = []
        for r, cells_row in enumerate(body):
            for c, cell in zip(header, cells_row):
                v = t._rows[r].get(c)
                cells += 1
                if not same(cell, v):
                    bad.append(f"row {r} {c}: csv {cell!r} python {v!r}")
        check(not bad, f"{label} {channel}: {len(bad)} cells differ, first: {bad[:3]}")
    check(cells > 0, f"{label}: no cell compared")
    return cells


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--armlog", required=True)
    ap.add_argument("--python-types", required=True)
    ap.add_argument("logs", nargs="+")
    a = ap.parse_args()
    os.environ["ARM_MSGS_PYTHON"] = a.python_types
    sys.path.insert(0, a.python_types)
    import arm_logs
    try:
        import numpy  # noqa: F401
        print("numpy: tables are numpy arrays")
    except ImportError:
        print("numpy is not installed: tables are lists")
    tmp = tempfile.mkdtemp(prefix="arm_logs_test.")
    try:
        for log in a.logs:
            n = compare(arm_logs, a.armlog, log, tmp, os.path.basename(log))
            print(f"{os.path.basename(log)}: {n} cells equal")
            data = open(log, "rb").read()
            # Cut in the middle of an event, and a changed event number further on.
            cut = os.path.join(tmp, "cut.lcm")
            open(cut, "wb").write(data[:len(data) * 2 // 3])
            compare(arm_logs, a.armlog, cut, tmp, "cut", expect_rc=3)
            compare(arm_logs, a.armlog, cut, tmp, "cut --skip-damaged", skip=True)
            bad = bytearray(data)
            # The event header at about a third: find a magic there and break its number.
            at = bad.find(b"\xed\xa1\xda\x01", len(bad) // 3)
            bad[at + 11] ^= 0x40
            bad_path = os.path.join(tmp, "renumbered.lcm")
            open(bad_path, "wb").write(bytes(bad))
            compare(arm_logs, a.armlog, bad_path, tmp, "renumbered", expect_rc=3)
            compare(arm_logs, a.armlog, bad_path, tmp, "renumbered --skip-damaged", skip=True)
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    print(f"{passed} passed, {failed} failed")
    return 0 if failed == 0 else 1


if __name__ == "__main__":
    sys.exit(main())
