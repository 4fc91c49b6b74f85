#!/usr/bin/env python3
"""Full disk for the `fopid` CLI (docs/robustness.md, "Faults: killed runs, killed nodes, full
disks"). Needs root: it mounts a 256 KiB tmpfs at /tmp/fulldisk (and unmounts it at the end).

For each of `fopid simulate`, `tune`, `navbench` and `reproduce` (the kill loop's small
budgets, `--out` on the tmpfs), and for each amount of free space in `FREE_BYTES` (the rest of
the tmpfs taken by a filler file, so that the write that fails is a different file each time):
the command must exit non-zero without a panic, its stderr must say "No space left on device"
and name a file under the output folder by its final name (not only a temporary), and the
folder must hold no temporary file (`.tmp*`) and only whole files (the checks of
`kill_loop.py`). A run that fits in the free space must succeed. Prints one line per case and
exits 0 when every case passed.

    sudo tests/faults/full_disk.py
"""

from __future__ import annotations

import os
import pathlib
import re
import shutil
import subprocess
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parent))
from kill_loop import COMMANDS, ROOT, check_folder  # noqa: E402

MOUNT = pathlib.Path("/tmp/fulldisk")
SIZE = "256k"
#: Free bytes left beside the filler: none, a few pages, and enough for the small outputs.
FREE_BYTES = [0, 8192, 40960, 131072]
RUNS = {
    # The in-process controller: the FMU `simulate` packages would not fit in 256 KiB anyway.
    "simulate": ["simulate", "--scenario", "circular", "--in-process", "--out", "out"],
    "tune": COMMANDS["tune"],
    "navbench": COMMANDS["navbench"],
    "reproduce": COMMANDS["reproduce"],
}


def fill(free: int) -> None:
    for p in MOUNT.iterdir():
        shutil.rmtree(p) if p.is_dir() else p.unlink()
    st = os.statvfs(MOUNT)
    with open(MOUNT / "filler", "wb") as f:
        f.write(b"\0" * max(0, st.f_bavail * st.f_frsize - free))


def case(name: str, free: int, fopid: str) -> list:
    fill(free)
    out = MOUNT / "out"
    r = subprocess.run([fopid, *RUNS[name]], cwd=MOUNT, capture_output=True, text=True,
                       env={**os.environ, "RUST_BACKTRACE": "0"})
    problems, temporaries = check_folder(out) if out.exists() else ([], 0)
    if temporaries:
        problems.append(f"{temporaries} temporary file(s) left")
    if r.returncode == 0:
        outcome = "succeeded (the outputs fit)"
    else:
        error = r.stderr.strip().splitlines()
        first = next((line for line in error if line.startswith("Error")), error[-1:])
        outcome = f"exit {r.returncode}: {first}"
        if "panicked" in r.stderr:
            problems.append("panicked")
        if "No space left on device" not in r.stderr:
            problems.append("the error does not say 'No space left on device'")
        named = [m for m in re.findall(r"(?:/tmp/fulldisk/|\bout/)\S+", r.stderr)
                 if not pathlib.Path(m.strip('",:')).name.startswith(".tmp")]
        if not named:
            problems.append("the error names no output file by its final name")
    print(f"{name:9} free {free:6} B: {outcome}", flush=True)
    return [f"{name} free {free}: {p}" for p in problems]


def main() -> int:
    if os.geteuid() != 0:
        sys.exit("full_disk.py mounts a tmpfs: run it as root")
    fopid = sys.argv[1] if len(sys.argv) > 1 else str(ROOT / "target/release/fopid")
    MOUNT.mkdir(parents=True, exist_ok=True)
    subprocess.run(["mount", "-t", "tmpfs", "-o", f"size={SIZE}", "tmpfs", str(MOUNT)],
                   check=True)
    problems = []
    try:
        for name in RUNS:
            for free in FREE_BYTES:
                problems += case(name, free, fopid)
    finally:
        subprocess.run(["umount", str(MOUNT)], check=True)
    for p in problems:
        print(f"FAIL {p}")
    print("full_disk: " + ("FAILED" if problems else "all checks passed"))
    return 1 if problems else 0


if __name__ == "__main__":
    sys.exit(main())
