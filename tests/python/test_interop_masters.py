"""What other masters do to the FMU, beyond test_paths_and_logging.py.

* fmuResourceLocation given as a URI with ``%20`` (FMI 2.0 §2.1.5: a URI, spaces encoded),
  with raw spaces (seen in the wild), with ``%2520`` (a directory literally named ``a%20b``),
  and as NULL; and the FMU unpacked under a directory whose name contains ``%20`` and spaces.
  The FMU must copy the string exactly (it echoes it in its logEvents message) and compute the
  same u as the numpy GL law (reference.py) wherever it is.
* componentEnvironment NULL (the ``fmi`` crate, fmpy's default callbacks): the logger receives
  NULL back and the error message names the bad value reference; results unchanged.
* loggingOn true and false with NULL environment.
* fmi2SetupExperiment with stopTimeDefined = false and a garbage stopTime (−1): the stop time
  is ignored, the run goes on far past it.
* libcosim's repeated set/get in initialisation mode: many (set inputs, get u) rounds before
  exit; each read is the sample-0 law for the inputs just set, and nothing leaks into the run.
"""

from __future__ import annotations

import ctypes
import math
import pathlib

import numpy as np
import pytest

from fmpy.fmi2 import (
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
    fmi2CoSimulation,
)

import reference
from helpers import FMI2_ERROR, Fopid, make_callbacks, unpack

TS = 1e-3
N = 150
PARAMS = dict(Kp=1.2, Ki=0.7, Kd=0.03, **{"lambda": 0.8}, mu=0.7, Ts=TS, method=1, memory_length=0)


def signals(n: int = N):
    t = np.arange(n) * TS
    return np.ones(n), 0.25 * np.sin(2 * math.pi * 3 * t)


def law(setpoint, measurement):
    a = reference.fopid_matrix(len(setpoint), kp=PARAMS["Kp"], ki=PARAMS["Ki"], kd=PARAMS["Kd"],
                               lam=PARAMS["lambda"], mu=PARAMS["mu"], ts=TS)
    return a @ (setpoint - measurement)


def close(u, expected):
    return np.max(np.abs(u - expected)) <= 1e-9 * np.max(np.abs(expected))


# A logger that records (componentEnvironment, status, message): fmpy's native proxy formats
# the variadic message and calls it.
RECORDS: list[tuple[object, int, str]] = []


@fmi2CallbackLoggerTYPE
def _recording_logger(env, instance_name, status, category, message):  # noqa: ANN001
    RECORDS.append((env, int(status), message.decode("utf-8", "replace") if message else ""))


def null_env_callbacks() -> fmi2CallbackFunctions:
    return make_callbacks(None, _recording_logger)


def instantiate_raw(inst: Fopid, resource: bytes | None, callbacks, logging_on: bool = True) -> None:
    """fmi2Instantiate with exactly this resource location (fmpy's instantiate() computes its own)."""
    inst.callbacks = callbacks
    inst.slave.callbacks = callbacks
    inst.slave.component = inst.slave.fmi2Instantiate(
        inst.name.encode(), fmi2CoSimulation, inst.fmu.guid.encode(), resource,
        ctypes.byref(callbacks), 0, 1 if logging_on else 0)
    assert inst.slave.component, "fmi2Instantiate returned NULL"


@pytest.mark.parametrize(
    "resource",
    [
        "file:///tmp/fopid%20unpacked/resources",
        "file:///tmp/fopid unpacked/resources",
        "file:///tmp/a%2520b/resources",
        None,
    ],
    ids=["percent20", "raw-spaces", "percent2520", "NULL"],
)
def test_resource_location_is_copied_exactly_and_changes_nothing(fmu, make_instance, resource):
    inst = make_instance(name="res", instantiate=False)
    instantiate_raw(inst, None if resource is None else resource.encode(), inst.callbacks)
    created = [r.message for r in inst.log if "created" in r.message]
    assert created, [str(r) for r in inst.log]
    assert f"(resources: {resource if resource is not None else 'none'})" in created[0], created[0]
    inst.initialize(**PARAMS)
    setpoint, measurement = signals()
    assert close(inst.run(setpoint, measurement, TS), law(setpoint, measurement))
    assert inst.errors() == []


def test_unpacked_under_a_directory_named_with_percent20(fmu_path, tmp_path):
    """fmpy builds the URI itself: '%' becomes '%25', spaces '%20'."""
    odd = unpack(fmu_path, tmp_path / "odd%20name" / "and space")
    inst = Fopid(odd, name="odd")
    try:
        created = [r.message for r in inst.log if "created" in r.message]
        assert "odd%2520name/and%20space/resources" in created[0], created[0]
        inst.initialize(**PARAMS)
        setpoint, measurement = signals()
        assert close(inst.run(setpoint, measurement, TS), law(setpoint, measurement))
    finally:
        inst.free()


@pytest.mark.parametrize("logging_on", [True, False], ids=["loggingOn", "loggingOff"])
def test_null_component_environment(fmu, make_instance, logging_on):
    RECORDS.clear()
    inst = make_instance(name="nullenv", instantiate=False)
    instantiate_raw(inst, b"file:///tmp/x/resources", null_env_callbacks(), logging_on)
    inst.initialize(**PARAMS)
    setpoint, measurement = signals()
    assert close(inst.run(setpoint, measurement, TS), law(setpoint, measurement))
    # Every message came back with the NULL environment the master gave.
    assert all(env is None for env, _, _ in RECORDS), RECORDS[:3]
    if logging_on:
        assert any("created" in m for _, _, m in RECORDS)
    else:
        assert RECORDS == [], RECORDS[:3]
    # An error is reported through the same logger, naming the value reference.
    bad = (ctypes.c_uint * 1)(4242)
    value = (ctypes.c_double * 1)()
    # Straight into the library (fmpy's wrapper would raise instead of returning the status).
    assert inst.slave.dll.fmi2GetReal(inst.slave.component, bad, 1, value) == FMI2_ERROR
    errors = [m for env, s, m in RECORDS if s >= FMI2_ERROR]
    assert errors and "4242" in errors[-1], RECORDS[-3:]


def test_stop_time_not_defined_is_ignored(make_instance):
    """stopTimeDefined = false with stopTime = −1: no stop time; run to t = 3·N·Ts, start 0.5 s."""
    inst = make_instance(name="nostop")
    inst.slave.fmi2SetupExperiment(inst.slave.component, 0, 0.0, 0.5, 0, -1.0)
    inst.set(**PARAMS)
    inst.slave.enterInitializationMode()
    inst.slave.exitInitializationMode()
    setpoint, measurement = signals(3 * N)
    u = inst.run(setpoint, measurement, TS, k0=500)
    assert close(u, law(setpoint, measurement))
    assert inst.errors() == []


def test_repeated_set_get_in_initialization_mode(make_instance):
    """libcosim's initialisation: rounds of set inputs / get u in initialisation mode."""
    inst = make_instance(name="rounds")
    inst.slave.setupExperiment(startTime=0.0)
    inst.set(**PARAMS)
    inst.slave.enterInitializationMode()
    # Sample-0 gain of the law: u(0) = A[0, 0]·e(0).
    a00 = law(np.ones(1), np.zeros(1))[0]
    rng = np.random.default_rng(7)
    for _ in range(25):
        r, y = rng.uniform(-3, 3, 2)
        inst.set(setpoint=r, measurement=y)
        got = inst.get("u")
        assert got == pytest.approx(a00 * (r - y), rel=1e-12, abs=1e-15)
        assert inst.get("error") == pytest.approx(r - y, rel=1e-15, abs=1e-15)
    setpoint, measurement = signals()
    inst.set(setpoint=setpoint[0], measurement=measurement[0])
    inst.slave.exitInitializationMode()
    u = inst.run(setpoint, measurement, TS)
    # Nothing of the 25 rounds leaked into the history: the plain law, and bit-identical to an
    # instance that never saw them.
    assert close(u, law(setpoint, measurement))
    plain = make_instance(name="plain")
    plain.initialize(**PARAMS)
    np.testing.assert_array_equal(u, plain.run(setpoint, measurement, TS))
