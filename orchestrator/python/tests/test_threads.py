"""The ``fopid`` package's entry points called from 8 Python threads at once.

Truth: every call owns its run (the library keeps no mutable global state, and an FMU instance
owns all its state, FMI 2.0 §2.1.5), so 8 calls running together must give bit for bit what
the same 8 calls give one after the other from one thread. Each of the 8 threads gets other
input (another scenario, plant or controller backend; other gains; another seed), so a value
crossing from one call into another would show.

``simulate``, ``Objective.evaluate`` (one ``Objective`` shared by the 8 threads) and ``tune``
run their closed loops without the GIL (``py.detach``). That the threads really ran at the same
time is proven twice: the 8 calls' intervals overlap (all 8 in progress at one instant), and
meanwhile the main thread kept running Python, never pausing for half as long as the shortest
call took: were the GIL held through a call's run, it would stand still for the whole run
(as ``test_simulation_releases_the_gil`` in test_package.py measures it for one thread).
"""

from __future__ import annotations

import json
import re
import threading
import time
from typing import Callable

import numpy as np

import fopid
from test_package import strip

THREADS = 8

# The built-in scenarios' gains in the Objective's order [Kp, Ki, lambda, Kd, mu] of the
# velocity loop, then of the azimuth loop (orchestrator/scenarios/circular.toml).
BUILTIN_GAINS = [28.3, 133.0, 0.58, 0.34, 1.03, 13.2, 2.94, 0.855, 1.16, 0.8]


def at_once(calls: list[Callable[[], object]]) -> list[object]:
    """Run each call on a thread of its own, all released together; assert that the calls
    overlapped and that the main thread, running Python meanwhile, was never held up for as
    long as a call.
    Returns the calls' results (or the exceptions they raised), in order."""
    barrier = threading.Barrier(len(calls))
    results: list[object] = [None] * len(calls)
    intervals: list[tuple[float, float]] = [(0.0, 0.0)] * len(calls)

    def run(i: int) -> None:
        barrier.wait()
        start = time.perf_counter()
        try:
            results[i] = calls[i]()
        except Exception as e:  # noqa: BLE001 (an outcome to compare, as the sequential one)
            results[i] = e
        intervals[i] = (start, time.perf_counter())

    threads = [threading.Thread(target=run, args=(i,)) for i in range(len(calls))]
    for t in threads:
        t.start()
    pauses = []
    last = time.perf_counter()
    while any(t.is_alive() for t in threads):
        now = time.perf_counter()
        if now - last > 0.005:
            pauses.append(now - last)
        last = now
    for t in threads:
        t.join()
    durations = [end - start for start, end in intervals]
    last_start = max(start for start, _ in intervals)
    first_end = min(end for _, end in intervals)
    longest = max(pauses, default=0.0)
    print(f"{len(calls)} calls on threads: {max(e for _, e in intervals) - min(s for s, _ in intervals):.2f} s, "
          f"all in progress together for {first_end - last_start:.3f} s; the main thread's longest "
          f"pause {longest * 1e3:.1f} ms, the shortest call {min(durations):.3f} s")
    assert last_start < first_end, "the calls did not all run at one instant"
    # Were the GIL held through a call's run, the main thread would stand still for the
    # longest run at least, which is longer than the first call to finish took (it ran
    # before or beside the others); with the GIL released it waits only for the OS.
    assert longest < 0.5 * min(durations), (longest, min(durations), sorted(pauses)[-5:])
    return results


def one_thread(calls: list[Callable[[], object]]) -> list[object]:
    results = []
    started = time.perf_counter()
    for call in calls:
        try:
            results.append(call())
        except Exception as e:  # noqa: BLE001
            results.append(e)
    print(f"{len(calls)} calls one after the other: {time.perf_counter() - started:.2f} s")
    return results


def bits(value: object) -> object:
    """A comparable form of a result that tells every bit: floats by their IEEE bits, arrays by
    their bytes, an exception by its type and message."""
    if isinstance(value, BaseException):
        return (type(value).__name__, str(value))
    if isinstance(value, float):
        return ("float", np.float64(value).view(np.uint64).item())
    if isinstance(value, np.ndarray):
        return ("array", value.dtype.str, value.shape, value.tobytes())
    if isinstance(value, dict):
        return {k: bits(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [bits(v) for v in value]
    return value


def assert_same(threaded: list[object], alone: list[object]) -> None:
    for i, (a, b) in enumerate(zip(threaded, alone)):
        assert bits(a) == bits(b), f"call {i}: {a!r:.300} on a thread, {b!r:.300} alone"
    distinct = {json.dumps(bits(r), default=repr, sort_keys=True) for r in alone}
    assert len(distinct) == len(alone), "the calls' inputs must give different results"


def simulation(scenario: str, plant: str, backend: str) -> Callable[[], object]:
    def call() -> object:
        r = fopid.simulate(scenario, plant=plant, backend=backend)
        return {"summary": strip(r["summary"]), "trajectory": r["trajectory"]}
    return call


def test_simulate_from_eight_threads_equals_one_thread():
    # The paper's five scenarios on the paper's plant, three on the rapier world; the FMU
    # backend (an FMU packaged and loaded per call) on every other call.
    inputs = [(name, "paper") for name in ("circular", "linear", "sinusoidal", "bending", "square")]
    inputs += [(name, "rapier") for name in ("circular", "linear", "square")]
    calls = [simulation(name, plant, ("in-process", "fmu")[i % 2])
             for i, (name, plant) in enumerate(inputs)]
    assert len(calls) == THREADS
    assert_same(at_once(calls), one_thread(calls))


def test_one_objective_evaluated_from_eight_threads_equals_one_thread():
    objective = fopid.Objective("circular")

    def evaluations(i: int) -> Callable[[], object]:
        # Two positions per thread, each gain scaled by its own factor.
        points = [[g * (1 + 0.03 * i + 0.01 * j) for g in BUILTIN_GAINS] for j in range(2)]
        return lambda: [objective.evaluate(x) for x in points]

    calls = [evaluations(i) for i in range(THREADS)]
    assert_same(at_once(calls), one_thread(calls))


def test_tune_from_eight_threads_equals_one_thread():
    # A small swarm (16 x 3) per seed, one worker thread each: the outcome (the gains found, or
    # the error when every evaluation of the budget diverged) is a function of the seed alone.
    def tuning(seed: int) -> Callable[[], object]:
        def call() -> object:
            try:
                r = fopid.tune("linear", particles=16, iterations=3, seed=seed, threads=1)
            except fopid.TuningError as e:
                # Without the run's temporary directory, which the message names.
                return re.sub(r"\S*/checkpoint\.json", "checkpoint.json", str(e))
            return {k: r[k] for k in ("gains", "best_cost", "convergence", "gains_toml")}
        return call

    calls = [tuning(seed) for seed in range(THREADS)]
    threaded = at_once(calls)
    alone = one_thread(calls)
    for i, (a, b) in enumerate(zip(threaded, alone)):
        assert bits(a) == bits(b), f"seed {i}: {a!r:.300} on a thread, {b!r:.300} alone"
    found = [json.dumps(bits(r), default=repr, sort_keys=True) for r in alone if isinstance(r, dict)]
    assert found, "no seed found gains"
    assert len(set(found)) == len(found), "two seeds found the same swarm history"
