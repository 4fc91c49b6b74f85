#!/usr/bin/env python3
"""`kill -9` loop for the `fopid` CLI (docs/robustness.md, "Faults: killed runs, killed nodes,
full disks").

For each of `fopid tune`, `reproduce`, `navbench` and `simulate` (small budgets):

1. two uninterrupted reference runs, each into a fresh folder (`fresh-a/out`, `fresh-b/out`);
2. N times: start the command into one folder (`killed/out`; `tune` with `--resume` once a
   checkpoint exists, as a user resumes), SIGKILL it after a random delay drawn from a seeded
   RNG (the seed is printed; `--seed` replays a loop), then check the folder (below). The
   delays are uniform over the reference run's wall time for the commands that start over
   (`navbench`, `simulate`), and over its start-up and 1.5/N of it for those that resume
   (`tune`, `reproduce`), so that every start has work left to be killed in;
3. `tune` only: a start without `--resume` into the killed folder must refuse with a clear
   error and change nothing;
4. one last start, run to completion, and a comparison of its folder with the references.

Checks after every kill and at the end: every file is whole. JSON and JSON Lines parse, CSVs
have a header and whole rows (each with the header's field count, the file ending in a newline),
TOML parses, SVG parses as XML, HTML ends in `</html>`, FMU/zip archives pass `testzip`,
Markdown ends in a newline. The only other names allowed are the hidden `.tmp*` temporaries of
`fopid_output::AtomicFile` that a SIGKILLed process cannot delete (docs/robustness.md, case 54);
they are counted.

Final comparison: the same files as the references (temporaries aside). A file the two
references write byte for byte alike must be byte for byte alike; JSON files are compared as
values without the timing keys (`TIMING_KEYS`: wall-clock figures, and
`resumed_from_iteration` and the `*_this_invocation` counts, which record the resume itself),
after checking that this makes the two references equal; other text files line by line, with
the durations of wall-clock sentences masked, but for the lines in which the two references
themselves differ.

Plain python3 (3.11+, stdlib only). Exit status 0 when every check passed; each failure is
printed as `FAIL ...`.

    tests/faults/kill_loop.py                       # 20 kills per command, a fresh seed
    tests/faults/kill_loop.py --kills 50 --seed 7 --commands tune,reproduce
"""

from __future__ import annotations

import argparse
import csv
import io
import json
import os
import pathlib
import random
import re
import shutil
import signal
import subprocess
import sys
import tempfile
import time
import tomllib
import xml.etree.ElementTree as ET
import zipfile

ROOT = pathlib.Path(__file__).resolve().parents[2]

#: Each command's arguments; the output folder is always `out`, relative to the run's working
#: directory, so that paths written into the results (commands, run directories) are the same
#: in every folder compared.
COMMANDS = {
    "tune": ["tune", "--scenario", "circular", "--particles", "8", "--iterations", "12",
             "--threads", "1", "--out", "out"],
    "reproduce": ["reproduce", "--seeds", "1", "--plants", "paper", "--scenarios",
                  "linear,circular", "--particles", "8", "--iterations", "6", "--threads", "1",
                  "--out", "out"],
    "navbench": ["navbench", "--worlds", "1", "--tiers", "mixed,pillars,doorway", "--classes",
                 "disc", "--modes", "known", "--threads", "1", "--out", "out"],
    "simulate": ["simulate", "--scenario", "square_obstacles", "--out", "out"],
}

#: JSON keys whose values are wall-clock figures or record the resume itself (where it
#: started, the work of the last invocation alone), left out of the final comparison; so is
#: every key ending in `_this_invocation`.
TIMING_KEYS = {"wall_seconds", "evaluations_per_second", "steps_per_second",
               "generation_seconds", "run_seconds", "resumed_from_iteration"}


def is_timing(key: str) -> bool:
    return key in TIMING_KEYS or key.endswith("_this_invocation")


def is_temporary(name: str) -> bool:
    """A leftover temporary file of `AtomicFile` (tempfile's `.tmpXXXXXX`)."""
    return name.startswith(".tmp")


def check_whole(path: pathlib.Path) -> str | None:
    """None if the file at `path` is whole for its type, else what is wrong."""
    data = path.read_bytes()
    suffix = path.suffix
    try:
        if suffix == ".json":
            json.loads(data)
        elif suffix == ".jsonl":
            for line in data.decode().splitlines():
                json.loads(line)
            if data and not data.endswith(b"\n"):
                return "the last line has no newline"
        elif suffix == ".csv":
            text = data.decode()
            if not text.endswith("\n"):
                return "does not end with a newline (a partial row)"
            rows = list(csv.reader(io.StringIO(text)))
            if not rows or not rows[0] or not rows[0][0]:
                return "no header"
            bad = [i for i, r in enumerate(rows) if len(r) != len(rows[0])]
            if bad:
                return f"row {bad[0]} has {len(rows[bad[0]])} fields, the header {len(rows[0])}"
        elif suffix == ".toml":
            tomllib.loads(data.decode())
        elif suffix == ".svg":
            ET.fromstring(data)
        elif suffix == ".html":
            if not data.rstrip().endswith(b"</html>"):
                return "does not end with </html>"
        elif suffix in (".fmu", ".zip", ".ssp"):
            with zipfile.ZipFile(path) as z:
                broken = z.testzip()
            if broken is not None:
                return f"member {broken} is corrupt"
        elif suffix == ".md":
            if not data.endswith(b"\n"):
                return "does not end with a newline"
        else:
            return "a file of a type this loop does not know how to check"
    except Exception as e:  # any parse error is the finding
        return f"{type(e).__name__}: {e}"
    return None


def files(folder: pathlib.Path) -> dict:
    """Relative path -> path of every file under `folder`."""
    return {str(p.relative_to(folder)): p for p in sorted(folder.rglob("*")) if p.is_file()}


def check_folder(folder: pathlib.Path) -> tuple[list, int]:
    """(problems, temporaries) of the files under `folder`."""
    problems, temporaries = [], 0
    for rel, path in files(folder).items():
        if is_temporary(path.name):
            temporaries += 1
            continue
        wrong = check_whole(path)
        if wrong:
            problems.append(f"{rel}: {wrong}")
    return problems, temporaries


def strip_timing(value):
    if isinstance(value, dict):
        return {k: strip_timing(v) for k, v in value.items() if not is_timing(k)}
    if isinstance(value, list):
        return [strip_timing(v) for v in value]
    return value


def wall_clock_masked(line: str) -> str:
    """A line of a text report with the durations of its wall-clock sentences as `N s`
    (navbench.md: "generation 0.0 s, runs 0.9 s (wall clock)")."""
    return re.sub(r"\d+(\.\d+)? s\b", "N s", line) if "wall clock" in line else line


def first_difference(x, y, path="") -> str:
    """The path of the first value where the JSON values `x` and `y` differ, and both values."""
    if isinstance(x, dict) and isinstance(y, dict):
        for k in sorted(set(x) | set(y)):
            if x.get(k) != y.get(k):
                return first_difference(x.get(k), y.get(k), f"{path}/{k}")
    if isinstance(x, list) and isinstance(y, list) and len(x) == len(y):
        for i, (u, v) in enumerate(zip(x, y)):
            if u != v:
                return first_difference(u, v, f"{path}[{i}]")
    return f"{path or '/'}: {json.dumps(x)[:80]} vs {json.dumps(y)[:80]}"


def compare(result: pathlib.Path, a: pathlib.Path, b: pathlib.Path) -> list:
    """What differs between the `result` folder and the references `a`, `b`."""
    keep = lambda fs: {k: v for k, v in fs.items() if not is_temporary(pathlib.Path(k).name)}
    fr, fa, fb = keep(files(result)), keep(files(a)), keep(files(b))
    problems = []
    if set(fa) != set(fb):
        return [f"the two references hold different files: {sorted(set(fa) ^ set(fb))}"]
    if set(fr) != set(fa):
        problems.append(f"files differ from the references: missing {sorted(set(fa) - set(fr))},"
                        f" extra {sorted(set(fr) - set(fa))}")
    for rel in sorted(set(fr) & set(fa)):
        ra, rb, rr = fa[rel].read_bytes(), fb[rel].read_bytes(), fr[rel].read_bytes()
        if ra == rb:
            if rr != ra:
                problems.append(f"{rel}: not byte for byte the uninterrupted run's")
            continue
        if rel.endswith(".json"):
            ja, jb, jr = (strip_timing(json.loads(x)) for x in (ra, rb, rr))
            if ja != jb:
                problems.append(f"{rel}: the references differ beyond {sorted(TIMING_KEYS)}")
            elif jr != ja:
                problems.append(f"{rel}: differs from the uninterrupted run's (timing aside) at "
                                f"{first_difference(jr, ja)}")
            continue
        la, lb, lr = ([wall_clock_masked(line) for line in x.decode(errors="replace").splitlines()]
                      for x in (ra, rb, rr))
        if len(la) != len(lb) or len(lr) != len(la):
            problems.append(f"{rel}: line counts {len(lr)} vs {len(la)} / {len(lb)}")
            continue
        for i, (x, y, z) in enumerate(zip(la, lb, lr)):
            if x == y and z != x:
                problems.append(f"{rel}: line {i + 1} differs from the uninterrupted run's")
                break
    return problems


def run(fopid: str, args: list, cwd: pathlib.Path, env: dict) -> subprocess.CompletedProcess:
    return subprocess.run([fopid, *args], cwd=cwd, env=env, capture_output=True, text=True)


def loop(name: str, fopid: str, kills: int, rng: random.Random, work: pathlib.Path,
         env: dict) -> dict:
    args = COMMANDS[name]
    base = work / name
    refs = []
    started = time.monotonic()
    for label in ("fresh-a", "fresh-b"):
        d = base / label
        d.mkdir(parents=True)
        t0 = time.monotonic()
        r = run(fopid, args, d, env)
        if r.returncode != 0:
            sys.exit(f"{name}: the reference run failed:\n{r.stderr}")
        refs.append((d / "out", time.monotonic() - t0))
    wall = sum(t for _, t in refs) / len(refs)
    killed_dir = base / "killed"
    killed_dir.mkdir()
    out = killed_dir / "out"
    stats = {"command": name, "reference_s": round(wall, 2), "kills": 0,
             "finished_before_kill": 0, "failed_runs": 0, "temporaries_max": 0, "problems": []}

    def start_args():
        if name == "tune" and (out / "checkpoint.json").exists():
            return [*args, "--resume"]
        return args

    # A resumable command keeps the progress of each killed start: delays drawn over its
    # whole run would let the first few starts finish the work and the rest find nothing to
    # do. Its delays span the start-up (0.3 s) and 1.5 / N of the run, so that N starts
    # together cover about 3/4 of it and the final start still has work left.
    span = wall if name in ("navbench", "simulate") else min(wall, 0.3 + 1.5 * wall / kills)
    for i in range(kills):
        delay = rng.uniform(0.0, span)
        p = subprocess.Popen([fopid, *start_args()], cwd=killed_dir, env=env,
                             stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
        try:
            p.wait(timeout=delay)
        except subprocess.TimeoutExpired:
            p.send_signal(signal.SIGKILL)
        _, err = p.communicate()
        if p.returncode == -signal.SIGKILL:
            stats["kills"] += 1
        elif p.returncode == 0:
            stats["finished_before_kill"] += 1
        else:
            stats["failed_runs"] += 1
            stats["problems"].append(f"start {i + 1} failed on its own ({p.returncode}): "
                                     f"{err.strip().splitlines()[-1:]}")
        problems, temporaries = check_folder(out) if out.exists() else ([], 0)
        stats["temporaries_max"] = max(stats["temporaries_max"], temporaries)
        stats["problems"] += [f"after kill {i + 1} ({delay:.3f} s): {p}" for p in problems]

    if name == "tune" and (out / "checkpoint.json").exists():
        before = {k: v.read_bytes() for k, v in files(out).items()}
        r = run(fopid, args, killed_dir, env)
        clear = "already holds a tuning run's checkpoint" in r.stderr
        unchanged = {k: v.read_bytes() for k, v in files(out).items()} == before
        stats["refused_without_resume"] = r.returncode != 0 and clear and unchanged
        if not stats["refused_without_resume"]:
            stats["problems"].append(f"a start without --resume: exit {r.returncode}, "
                                     f"clear error {clear}, folder unchanged {unchanged}")

    r = run(fopid, start_args(), killed_dir, env)
    if r.returncode != 0:
        stats["problems"].append(f"the final run failed: {r.stderr.strip().splitlines()[-1:]}")
    else:
        problems, temporaries = check_folder(out)
        stats["temporaries_left"] = temporaries
        stats["problems"] += [f"final: {p}" for p in problems]
        stats["problems"] += [f"final: {p}" for p in compare(out, refs[0][0], refs[1][0])]
    stats["wall_s"] = round(time.monotonic() - started, 1)
    return stats


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--kills", type=int, default=20, help="starts killed per command")
    parser.add_argument("--seed", type=int, default=None, help="the RNG seed (default: fresh)")
    parser.add_argument("--commands", default=",".join(COMMANDS),
                        help="comma-separated, of " + ", ".join(COMMANDS))
    parser.add_argument("--fopid", default=str(ROOT / "target/release/fopid"))
    parser.add_argument("--keep", action="store_true", help="keep the work folder")
    a = parser.parse_args()
    seed = a.seed if a.seed is not None else random.SystemRandom().randrange(2**32)
    names = a.commands.split(",")
    unknown = [n for n in names if n not in COMMANDS]
    if unknown:
        parser.error(f"unknown command(s) {unknown}: use {', '.join(COMMANDS)}")
    print(f"kill_loop: seed {seed}, {a.kills} kills per command, {a.fopid}", flush=True)
    env = {**os.environ, "RUST_BACKTRACE": "0"}
    work = pathlib.Path(tempfile.mkdtemp(prefix="fopid-kill-loop-"))
    failed = False
    try:
        for name in names:
            # One RNG per command from the seed: a command's delays do not depend on the
            # others that ran before it.
            rng = random.Random(f"{seed}-{name}")
            s = loop(name, a.fopid, a.kills, rng, work, env)
            problems = s.pop("problems")
            print(json.dumps(s), flush=True)
            for p in problems:
                print(f"FAIL {name}: {p}", flush=True)
            failed |= bool(problems)
    finally:
        if a.keep:
            print(f"kept {work}")
        else:
            shutil.rmtree(work, ignore_errors=True)
    print("kill_loop: " + ("FAILED" if failed else "all checks passed"))
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
