"""Robustness: the FMU from a directory whose path contains spaces, and loggingOn.

Truth: FMI 2.0 §2.1.5 — fmuResourceLocation is a URI (spaces percent-encoded as %20) and the
FMU must work wherever it is unpacked; loggingOn only switches debug logging, it never changes
results. The reference numbers are the independent numpy GL law (reference.py), so each run is
checked against the formula and not only against another run.
"""

from __future__ import annotations

import math

import numpy as np
import pytest

import fmpy

import reference
from helpers import Fopid, fmpy_recorded, stepwise_input, unpack

TS = 1e-3
N = 200
PARAMS = dict(Kp=1.0, Ki=0.9, Kd=0.04, **{"lambda": 0.87}, mu=0.9, Ts=TS, method=1, memory_length=0)


def signals():
    t = np.arange(N) * TS
    return np.where(t >= 0.02, 1.0, 0.0), 0.2 * np.sin(2 * math.pi * 5 * t)


def expected_u(setpoint, measurement):
    a = reference.fopid_matrix(N, kp=PARAMS["Kp"], ki=PARAMS["Ki"], kd=PARAMS["Kd"],
                               lam=PARAMS["lambda"], mu=PARAMS["mu"], ts=TS)
    return a @ (setpoint - measurement)


@pytest.fixture(scope="module")
def spaced_fmu(fmu_path, tmp_path_factory):
    root = tmp_path_factory.mktemp("paths")
    return unpack(fmu_path, root / "dir with space" / "Fopid Controller unpacked")


@pytest.mark.parametrize("logging_on", [True, False], ids=["loggingOn", "loggingOff"])
def test_runs_from_a_path_with_spaces(spaced_fmu, logging_on):
    assert " " in str(spaced_fmu.unzipdir)
    setpoint, measurement = signals()
    inst = Fopid(spaced_fmu, name="spaced", logging_on=logging_on)
    try:
        inst.initialize(**PARAMS)
        u = inst.run(setpoint, measurement, TS)
        inst.slave.terminate()
        assert inst.errors() == [], [str(r) for r in inst.errors()]
        if not logging_on:
            # Debug logging is off: a successful run reports nothing at all.
            assert inst.log == [], [str(r) for r in inst.log]
    finally:
        inst.free()
    expected = expected_u(setpoint, measurement)
    assert np.max(np.abs(u - expected)) <= 1e-9 * np.max(np.abs(expected))


def test_fmpy_simulate_from_unpacked_directory_with_spaces(spaced_fmu):
    """fmpy.simulate_fmu on the unpacked directory itself (with FMU debug logging on)."""
    setpoint, measurement = signals()
    t = np.arange(N) * TS
    result = fmpy.simulate_fmu(str(spaced_fmu.unzipdir), start_time=0.0, stop_time=(N - 1) * TS,
                               output_interval=TS, input=stepwise_input(t, setpoint, measurement),
                               start_values=PARAMS, output=["u"], debug_logging=True)
    assert len(result) == N
    a = reference.fopid_matrix(N, kp=PARAMS["Kp"], ki=PARAMS["Ki"], kd=PARAMS["Kd"],
                               lam=PARAMS["lambda"], mu=PARAMS["mu"], ts=TS)
    expected = fmpy_recorded(a, setpoint - measurement)
    assert np.max(np.abs(result["u"] - expected)) <= 1e-9 * np.max(np.abs(expected))


def test_logging_on_reaches_the_logger_and_never_changes_results(fmu):
    """loggingOn = True reaches the logger (with this instance's name, through the caller's
    componentEnvironment); loggingOn = False keeps a successful run silent; fmi2SetDebugLogging
    switches it at run time; the numbers are bit-identical either way."""
    setpoint, measurement = signals()
    runs = {}
    for logging_on in (True, False):
        name = f"log-{logging_on}"
        inst = Fopid(fmu, name=name, logging_on=logging_on)
        try:
            inst.initialize(**PARAMS)
            half = N // 2
            first = inst.run(setpoint[:half], measurement[:half], TS)
            before_flip = list(inst.log)
            # Flip debug logging for every category for the second half, then flip it back.
            inst.slave.setDebugLogging(not logging_on, [])
            second = inst.run(setpoint[half:], measurement[half:], TS, k0=half)
            inst.slave.setDebugLogging(logging_on, [])
            inst.slave.terminate()
            runs[logging_on] = np.concatenate([first, second])
            assert inst.errors() == [], [str(r) for r in inst.errors()]
            if logging_on:
                assert inst.log, "loggingOn=True but the logger was never called"
                assert all(r.instance_name == name for r in inst.log), [str(r) for r in inst.log]
            else:
                assert before_flip == [], [str(r) for r in before_flip]
        finally:
            inst.free()
    np.testing.assert_array_equal(runs[True], runs[False])
    expected = expected_u(setpoint, measurement)
    assert np.max(np.abs(runs[True] - expected)) <= 1e-9 * np.max(np.abs(expected))
