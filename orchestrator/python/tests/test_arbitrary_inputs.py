"""Every entry point of the ``fopid`` package given arbitrary Python objects.

Truth: the package's contract for bad input is an exception of a Python error class
(``Exception`` and below: ``TypeError``, ``OverflowError``, ``ValueError``, ``fopid.FopidError``),
with a message; never a Rust panic, which PyO3 raises as ``pyo3_runtime.PanicException``, a
``BaseException`` outside ``Exception`` (so ``except Exception`` would not catch it), and never
a crash of the interpreter. Each argument of each entry point is replaced, one at a time, by
every object of ``ODD`` while the others stay valid; a call either returns or raises an
``Exception`` whose message is not empty. Values that are valid but costly (a huge swarm,
millions of threads) are not in ``ODD``: every integer there is invalid or small.
"""

from __future__ import annotations

import math

import numpy as np

import fopid

ODD = [
    None, True, -1, 0, 2**64, 2**70, math.nan, math.inf, -math.inf, -0.0, 1e308,
    "", "linear", "\0", "x" * 10_000, b"bytes", [], [math.nan] * 10, [1e308] * 10,
    ["a"] * 10, [[1.0] * 10], {}, object(), np.zeros((2, 10)), np.zeros(10, dtype=np.int64),
    np.array([]), np.full(10, math.nan),
]

# Stable gains for linear from test_package.py's circular set (any finite ten numbers do).
GAINS = [588.2, 410.6, 0.878, 46.0, 0.270, 546.0, 325.7, 1.457, 68.0, 1.429]


def outcome(call):
    """'ok', or the exception's class name; fails on a BaseException outside Exception."""
    try:
        call()
    except Exception as e:  # noqa: BLE001 - every Exception is an accepted refusal
        assert str(e), f"{type(e).__name__} without a message"
        return type(e).__name__
    return "ok"


def calls(objective, tmp_path):
    """(label, argument name, call taking the odd value) for every argument."""
    out = str(tmp_path / "out")
    yield "Scenario.load", "name", lambda v: fopid.Scenario.load(v)
    yield "Scenario.from_toml", "text", lambda v: fopid.Scenario.from_toml(v)
    yield "Scenario.from_toml", "origin", lambda v: fopid.Scenario.from_toml("name = 3\n", v)
    yield "simulate", "scenario", lambda v: fopid.simulate(v, backend="in-process")
    yield "simulate", "gains", lambda v: fopid.simulate("linear", gains=v, backend="in-process")
    yield "simulate", "plant", lambda v: fopid.simulate("linear", plant=v, backend="in-process")
    yield "simulate", "backend", lambda v: fopid.simulate("linear", backend=v)
    yield "simulate", "output_interval", lambda v: fopid.simulate(
        "linear", backend="in-process", output_interval=v, out=out)
    yield "Objective", "scenario", lambda v: fopid.Objective(v)
    yield "Objective", "plant", lambda v: fopid.Objective("linear", plant=v)
    yield "Objective", "method", lambda v: fopid.Objective("linear", method=v)
    yield "Objective.evaluate", "x", lambda v: objective.evaluate(v)
    yield "Objective.evaluate", "prune_above", lambda v: objective.evaluate(GAINS, prune_above=v)
    yield "Objective.costs", "positions", lambda v: objective.costs(v)
    yield "Objective.costs", "threads", lambda v: objective.costs(np.array([GAINS]), threads=v)
    small = dict(particles=4, iterations=2, seed=0)
    for name in ("particles", "iterations", "seed", "plant", "method"):
        yield "tune", name, lambda v, name=name: fopid.tune("linear", **{**small, name: v})


def test_arbitrary_objects_are_refused_with_python_exceptions_never_a_panic(tmp_path):
    objective = fopid.Objective("linear")
    seen: dict[str, set[str]] = {}
    for label, argument, call in calls(objective, tmp_path):
        for value in ODD:
            kind = outcome(lambda: call(value))
            seen.setdefault(f"{label}({argument})", set()).add(kind)
    # Each argument was refused at least once (every list holds wrong types), so the calls
    # really reached the argument's conversion or check.
    never_refused = [k for k, kinds in seen.items() if kinds == {"ok"}]
    assert not never_refused, never_refused
