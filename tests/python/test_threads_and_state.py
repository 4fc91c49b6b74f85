"""Concurrency and FMU state, through fmpy's FMU2Slave.

1. Two instances of the same loaded library, stepped at the same time from two Python threads
   (ctypes releases the GIL during each foreign call, so the FMU code really runs in parallel),
   give bit-identical numbers to the same two runs done one after the other. Truth: an instance
   owns all its state (FMI 2.0 §2.1.5; no global mutable state), so concurrency must not change
   a single bit. The threads' time intervals are recorded to prove that they overlapped.

2. fmi2GetFMUstate + fmi2SerializeFMUstate half-way, fmi2DeSerializeFMUstate + fmi2SetFMUstate
   into a fresh instance (created with default parameters only: the state must carry
   everything), then continue: the outputs are bit-identical to an uninterrupted run. Truth: an
   FMU state is the complete state of the instance (FMI 2.0 §2.1.8). Also rolling the same
   instance back to its own saved state reproduces the second half bit for bit.
"""

from __future__ import annotations

import math
import threading
import time

import numpy as np
import pytest

from helpers import Fopid

TS = 1e-3


def inputs(n: int, phase: float) -> tuple[np.ndarray, np.ndarray]:
    t = np.arange(n) * TS
    return np.where(t >= 0.01, 1.0, 0.0) + 0.1 * np.cos(7 * t + phase), 0.4 * np.sin(2 * math.pi * t + phase)


PARAMS = [
    dict(Kp=1.2, Ki=0.8, Kd=0.03, **{"lambda": 0.87}, mu=0.9, Ts=TS, method=1, memory_length=0),
    dict(Kp=0.5, Ki=2.0, Kd=0.01, **{"lambda": 1.135}, mu=0.6, Ts=TS, method=2),
]


def run_instance(fmu, name: str, params: dict, setpoint, measurement, span: list | None = None):
    inst = Fopid(fmu, name=name)
    try:
        inst.initialize(**params)
        start = time.perf_counter()
        u = inst.run(setpoint, measurement, TS)
        if span is not None:
            span.extend([start, time.perf_counter()])
        assert inst.errors() == [], [str(r) for r in inst.errors()]
        return u
    finally:
        inst.free()


def test_two_instances_in_two_threads_match_sequential_runs(fmu):
    n = 3000  # full-memory GL: O(k) per sample, long enough for the threads to overlap
    signals = [inputs(n, 0.0), inputs(n, 1.0)]
    sequential = [run_instance(fmu, f"seq{i}", PARAMS[i], *signals[i]) for i in range(2)]

    results: list = [None, None]
    spans: list[list[float]] = [[], []]
    errors: list[BaseException] = []
    barrier = threading.Barrier(2)

    def worker(i: int) -> None:
        try:
            barrier.wait(timeout=30)
            results[i] = run_instance(fmu, f"thread{i}", PARAMS[i], *signals[i], span=spans[i])
        except BaseException as exc:  # reported below, in the main thread
            errors.append(exc)

    threads = [threading.Thread(target=worker, args=(i,)) for i in range(2)]
    for th in threads:
        th.start()
    for th in threads:
        th.join(timeout=120)
    assert not any(th.is_alive() for th in threads), "a stepping thread hung"
    assert not errors, errors
    overlap = min(spans[0][1], spans[1][1]) - max(spans[0][0], spans[1][0])
    assert overlap > 0, f"the two runs did not overlap in time: {spans}"
    for i in range(2):
        np.testing.assert_array_equal(results[i], sequential[i], err_msg=f"instance {i}")


STATE_CASES = {
    "GL full memory": dict(Kp=1.5, Ki=0.7, Kd=0.02, **{"lambda": 0.87}, mu=0.9, Ts=TS, method=1,
                           memory_length=0, u_min=-5.0, u_max=5.0),
    "GL short memory": dict(Kp=1.5, Ki=0.7, Kd=0.02, **{"lambda": 1.135}, mu=0.9, Ts=TS, method=1,
                            memory_length=40, derivative_filter=0.01),
    "Oustaloup": dict(Kp=1.5, Ki=0.7, Kd=0.02, **{"lambda": 0.5}, mu=0.9, Ts=TS, method=2),
}


def restore(inst: Fopid, blob: bytes) -> None:
    """Restores a serialized FMU state into ``inst`` (deserialize, set, free the copy)."""
    state = inst.slave.deSerializeFMUstate(blob)
    inst.slave.setFMUstate(state)
    inst.slave.freeFMUstate(state)


@pytest.mark.parametrize("case", STATE_CASES)
def test_serialized_state_restored_into_fresh_instance_continues_bit_identically(fmu, case):
    params = STATE_CASES[case]
    n, half = 600, 300
    setpoint, measurement = inputs(n, 0.3)

    full = run_instance(fmu, "uninterrupted", params, setpoint, measurement)

    first = Fopid(fmu, name="first-half")
    try:
        first.initialize(**params)
        u_first = first.run(setpoint[:half], measurement[:half], TS)
        state = first.slave.getFMUstate()
        blob = first.slave.serializeFMUstate(state)
        first.slave.freeFMUstate(state)
        # Roll the same instance further, then back to the saved point.
        first.run(setpoint[half:], measurement[half:], TS, k0=half)
        restore(first, blob)
        u_rollback = first.run(setpoint[half:], measurement[half:], TS, k0=half)
        assert first.errors() == [], [str(r) for r in first.errors()]
    finally:
        first.free()
    assert len(blob) > 0

    second = Fopid(fmu, name="second-half")
    try:
        # Default parameters only: everything needed must come from the state.
        second.initialize()
        restore(second, blob)
        u_second = second.run(setpoint[half:], measurement[half:], TS, k0=half)
        assert second.errors() == [], [str(r) for r in second.errors()]
    finally:
        second.free()

    np.testing.assert_array_equal(u_first, full[:half])
    np.testing.assert_array_equal(u_second, full[half:], err_msg="restored into a fresh instance")
    np.testing.assert_array_equal(u_rollback, full[half:], err_msg="rolled back the same instance")
