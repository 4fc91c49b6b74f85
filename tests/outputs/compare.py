#!/usr/bin/env python3
"""Compares two output trees of tests/outputs/fingerprint.sh file by file.

gains.toml must be byte-identical; a CSV (trajectory.csv, convergence.csv, signals.csv) must have
the same header and every field the same text or the same float bit for bit (so a number spelt
`0.000035` before and `3.5e-5` after is the same number); summary.json must be
equal as JSON apart from wall-time fields (wall_seconds, steps_per_second, and any key ending in
"_seconds") and the tree's own path (the FMU's path in "controllers"). Files present in only one tree are reported (a new output is listed, not a failure,
when --allow-new is given). Exit status 1 on any difference.

Usage: tests/outputs/compare.py BEFORE AFTER [--allow-new]
"""
import json
import struct
import sys
from pathlib import Path

WALL = ("wall_seconds", "steps_per_second", "seconds", "evaluations_per_second")


def strip_wall(v, root):
    """v without wall-time fields, with the tree's own path replaced by <root>."""
    if isinstance(v, dict):
        return {k: strip_wall(x, root) for k, x in v.items() if k not in WALL and not k.endswith("_seconds")}
    if isinstance(v, list):
        return [strip_wall(x, root) for x in v]
    if isinstance(v, str):
        return v.replace(str(root), "<root>")
    return v


def same_csv(a: Path, b: Path) -> bool:
    """Same header, same rows; fields equal as text or as the same float (struct-packed bits)."""
    la, lb = a.read_text().splitlines(), b.read_text().splitlines()
    if len(la) != len(lb) or la[:1] != lb[:1]:
        return False
    for ra, rb in zip(la[1:], lb[1:]):
        fa, fb = ra.split(","), rb.split(",")
        if len(fa) != len(fb):
            return False
        for x, y in zip(fa, fb):
            if x == y:
                continue
            try:
                if struct.pack("<d", float(x)) != struct.pack("<d", float(y)):
                    return False
            except ValueError:
                return False
    return True


def main():
    args = [a for a in sys.argv[1:] if not a.startswith("--")]
    allow_new = "--allow-new" in sys.argv
    before, after = Path(args[0]), Path(args[1])
    compared = {".csv": True, ".toml": True, ".json": True}
    files_b = {p.relative_to(before) for p in before.rglob("*") if p.is_file() and p.suffix in compared}
    files_a = {p.relative_to(after) for p in after.rglob("*") if p.is_file() and p.suffix in compared}
    bad = 0
    for rel in sorted(files_b - files_a):
        print(f"MISSING after: {rel}")
        bad += 1
    for rel in sorted(files_a - files_b):
        print(f"new after: {rel}")
        bad += 0 if allow_new else 1
    same = 0
    for rel in sorted(files_b & files_a):
        a, b = before / rel, after / rel
        if rel.name in ("summary.json", "checkpoint.json"):
            ja = strip_wall(json.loads(a.read_text()), before)
            jb = strip_wall(json.loads(b.read_text()), after)
            ok = ja == jb
        elif rel.suffix == ".csv":
            ok = same_csv(a, b)
        else:
            ok = a.read_bytes() == b.read_bytes()
        if ok:
            same += 1
        else:
            print(f"DIFFERS: {rel}")
            bad += 1
    print(f"{same} files identical, {bad} differences")
    sys.exit(1 if bad else 0)


if __name__ == "__main__":
    main()
