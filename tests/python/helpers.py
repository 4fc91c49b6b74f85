"""Helpers of the FopidController.fmu interop suite: logger channels and an instance wrapper.

The FMU under test comes from the environment variable ``FOPID_FMU`` (path to
``FopidController.fmu``); ``tests/tests/python_suite.rs`` packages the freshly built FMU and sets
it. Every tool is imported at module level: a missing tool is an ImportError, which pytest
reports as a collection error, i.e. a failure (conftest.py also turns skips into failures).

Instances are driven through fmpy's ``FMU2Slave`` (the real C ABI via ctypes). All instances
share one logger callback; fmpy's native logger proxy (``fmpy.logging.addLoggerProxy``) formats
the variadic message with the C library and forwards it to that callback, which files each
message under the instance's ``componentEnvironment`` (a distinct integer per instance), so each
test sees exactly the messages of its own instance — and also proves that the FMU hands the
caller's ``componentEnvironment`` back to the logger.
"""

from __future__ import annotations

import ctypes
import itertools
import os
import pathlib
import threading
from dataclasses import dataclass
from typing import Callable, Iterator

import numpy as np
import pytest

import fmpy
from fmpy import calloc, free
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import (
    FMU2Slave,
    fmi2CallbackAllocateMemoryTYPE,
    fmi2CallbackFreeMemoryTYPE,
    fmi2CallbackFunctions,
    fmi2CallbackLoggerTYPE,
)
from fmpy.logging import addLoggerProxy

FMI2_OK = 0
FMI2_WARNING = 1
FMI2_DISCARD = 2
FMI2_ERROR = 3
FMI2_FATAL = 4

FMU_ENV = "FOPID_FMU"


def env_path(name: str, what: str) -> pathlib.Path:
    """The existing path that the environment variable ``name`` gives (``what`` it must name);
    the test fails, never skips, when it is unset or names nothing."""
    value = os.environ.get(name)
    if not value:
        pytest.fail(f"environment variable {name} is not set: it must name {what} "
                    "(cargo test -p fopid-tests --release --test python_suite sets it)")
    path = pathlib.Path(value)
    if not path.exists():
        pytest.fail(f"{name}={value} does not exist")
    return path


def fmu_under_test(env: str, what: str, name: str) -> tuple[Callable, Callable]:
    """The two session fixtures of an FMU under test: ``NAME_path``, the path $``env`` gives
    (``what`` it must name; see env_path), and ``NAME``, that FMU extracted once for the session
    (see unpack). Assign them to those names in a conftest or test module."""

    @pytest.fixture(scope="session", name=f"{name}_path")
    def path_fixture() -> pathlib.Path:
        return env_path(env, what)

    @pytest.fixture(scope="session", name=name)
    def unpacked_fixture(request: pytest.FixtureRequest,
                         tmp_path_factory: pytest.TempPathFactory) -> UnpackedFmu:
        return unpack(request.getfixturevalue(f"{name}_path"), tmp_path_factory.mktemp(name))

    return path_fixture, unpacked_fixture


def freed_at_the_end(make: Callable) -> Iterator[Callable]:
    """The body of an instance-factory fixture: yields a factory that calls ``make`` and frees
    every instance it made when the test ends."""
    made = []

    def factory(*args, **kwargs):
        inst = make(*args, **kwargs)
        made.append(inst)
        return inst

    yield factory
    for inst in made:
        inst.free()


# --------------------------------------------------------------------------------------- logging
@dataclass(frozen=True)
class LogRecord:
    """One call of the FMU's logger callback."""

    instance_name: str
    status: int
    category: str
    message: str

    def __str__(self) -> str:
        return f"[{self.instance_name}|{self.category}|status {self.status}] {self.message}"


class LogBook:
    """Log records filed by componentEnvironment (one channel per instance)."""

    def __init__(self) -> None:
        self._lock = threading.Lock()
        self._channels: dict[int, list[LogRecord]] = {}
        self._ids = itertools.count(1000)
        # Messages whose componentEnvironment matches no channel (a wrong environment pointer,
        # or fmpy's own default callbacks, which share the proxy): kept for diagnosis.
        self.stray: list[tuple[object, LogRecord]] = []

    def channel(self) -> tuple[int, list[LogRecord]]:
        with self._lock:
            key = next(self._ids)
            records: list[LogRecord] = []
            self._channels[key] = records
            return key, records

    def file(self, env: object, record: LogRecord) -> None:
        with self._lock:
            records = self._channels.get(env) if isinstance(env, int) else None
            if records is None:
                self.stray.append((env, record))
            else:
                records.append(record)


LOGBOOK = LogBook()


def _decode(raw: bytes | None) -> str:
    return "<NULL>" if raw is None else raw.decode("utf-8", errors="replace")


@fmi2CallbackLoggerTYPE
def _logger(env, instance_name, status, category, message):  # noqa: ANN001 (ctypes callback)
    LOGBOOK.file(env, LogRecord(_decode(instance_name), int(status), _decode(category), _decode(message)))


_ALLOCATE = fmi2CallbackAllocateMemoryTYPE(calloc)
_FREE = fmi2CallbackFreeMemoryTYPE(free)


def make_callbacks(env_id: int | None, logger=_logger) -> fmi2CallbackFunctions:  # noqa: ANN001
    """fmi2CallbackFunctions with componentEnvironment ``env_id`` (None = NULL) whose logger is
    ``logger`` (by default: files messages under ``env_id`` in ``LOGBOOK``)."""
    callbacks = fmi2CallbackFunctions()
    callbacks.logger = logger
    callbacks.allocateMemory = _ALLOCATE
    callbacks.freeMemory = _FREE
    callbacks.componentEnvironment = env_id
    # Replace the logger by fmpy's native proxy, which formats the variadic message (vsnprintf)
    # and calls _logger with the finished text.
    addLoggerProxy(ctypes.byref(callbacks))
    return callbacks


# -------------------------------------------------------------------------------------- the FMU
@dataclass(frozen=True)
class Variable:
    """A model variable as declared in modelDescription.xml."""

    name: str
    vr: int
    type: str
    causality: str
    variability: str
    start: str | None


@dataclass
class UnpackedFmu:
    """An extracted FMU: its directory, model description and variable table."""

    path: pathlib.Path
    unzipdir: pathlib.Path
    md: object
    variables: dict[str, Variable]

    @property
    def model_identifier(self) -> str:
        return self.md.coSimulation.modelIdentifier

    @property
    def guid(self) -> str:
        return self.md.guid


def unpack(fmu_path: pathlib.Path, unzipdir: pathlib.Path) -> UnpackedFmu:
    """Extract ``fmu_path`` into ``unzipdir`` with fmpy and read its model description."""
    fmpy.extract(str(fmu_path), unzipdir=str(unzipdir))
    md = fmpy.read_model_description(str(unzipdir / "modelDescription.xml"))
    variables = {
        v.name: Variable(v.name, v.valueReference, v.type, v.causality, v.variability, v.start)
        for v in md.modelVariables
    }
    return UnpackedFmu(fmu_path, unzipdir, md, variables)


class Fopid:
    """One FopidController instance driven through fmpy's FMU2Slave (the real C ABI).

    ``log`` receives the records of this instance's logger channel.
    """

    def __init__(
        self,
        fmu: UnpackedFmu,
        name: str = "fopid",
        logging_on: bool = True,
        instantiate: bool = True,
    ) -> None:
        self.fmu = fmu
        self.env_id, self.log = LOGBOOK.channel()
        self.callbacks = make_callbacks(self.env_id)
        self.slave = FMU2Slave(
            guid=fmu.guid,
            unzipDirectory=str(fmu.unzipdir),
            modelIdentifier=fmu.model_identifier,
            instanceName=name,
        )
        self.name = name
        self.freed = False
        if instantiate:
            self.slave.instantiate(callbacks=self.callbacks, loggingOn=logging_on)

    # value access by variable name -------------------------------------------------------
    def vr(self, name: str) -> int:
        return self.fmu.variables[name].vr

    def set(self, **values: float | int | bool) -> None:
        """Set variables by name (fmi2SetReal/Integer/Boolean by declared type)."""
        for name, value in values.items():
            var = self.fmu.variables[name]
            if var.type == "Real":
                self.slave.setReal([var.vr], [float(value)])
            elif var.type in ("Integer", "Enumeration"):
                self.slave.setInteger([var.vr], [int(value)])
            elif var.type == "Boolean":
                self.slave.setBoolean([var.vr], [bool(value)])
            else:
                raise TypeError(f"{name}: unsupported type {var.type}")

    def get(self, name: str) -> float | int | bool:
        var = self.fmu.variables[name]
        if var.type == "Real":
            return self.slave.getReal([var.vr])[0]
        if var.type in ("Integer", "Enumeration"):
            return self.slave.getInteger([var.vr])[0]
        if var.type == "Boolean":
            return self.slave.getBoolean([var.vr])[0]
        raise TypeError(f"{name}: unsupported type {var.type}")

    # life cycle ----------------------------------------------------------------------------
    def initialize(self, start_time: float = 0.0, stop_time: float | None = None, **params) -> None:
        """setupExperiment, set ``params``, enter and exit initialisation mode."""
        self.slave.setupExperiment(startTime=start_time, stopTime=stop_time)
        self.set(**params)
        self.slave.enterInitializationMode()
        self.slave.exitInitializationMode()

    def run(self, setpoint: np.ndarray, measurement: np.ndarray, ts: float, k0: int = 0) -> np.ndarray:
        """Master-style loop, one sample per communication step: at t_k = (k0 + k)·Ts set the
        inputs, read u (the control for sample k, direct feedthrough), then doStep(t_k, Ts)."""
        u_vr = [self.vr("u")]
        in_vr = [self.vr("setpoint"), self.vr("measurement")]
        out = np.empty(len(setpoint))
        for k, (r, y) in enumerate(zip(setpoint, measurement)):
            self.slave.setReal(in_vr, [float(r), float(y)])
            out[k] = self.slave.getReal(u_vr)[0]
            self.slave.doStep(currentCommunicationPoint=(k0 + k) * ts, communicationStepSize=ts)
        return out

    def errors(self) -> list[LogRecord]:
        """Records logged with status fmi2Error or fmi2Fatal."""
        return [r for r in self.log if r.status >= FMI2_ERROR]

    def free(self) -> None:
        if not self.freed:
            self.freed = True
            if self.slave.component is not None:
                self.slave.fmi2FreeInstance(self.slave.component)
                self.slave.component = None
            self.slave.freeLibrary()


def call_status(function, *args) -> int:
    """Call one of fmpy's FMU2Slave methods and return the fmi2Status it raised (or fmi2OK)."""
    try:
        function(*args)
    except FMICallException as exc:
        return exc.status
    return FMI2_OK


def rel_err(a: float, b: float) -> float:
    return abs(a - b) / abs(b) if b != 0 else abs(a)


def stepwise_input(t: np.ndarray, setpoint: np.ndarray, measurement: np.ndarray) -> np.ndarray:
    """Zero-order-hold table: (t_k, v_k), (t_{k+1}, v_k), (t_{k+1}, v_{k+1}), ..."""
    rows = [(t[0], setpoint[0], measurement[0])]
    for k in range(1, len(t)):
        rows.append((t[k], setpoint[k - 1], measurement[k - 1]))
        rows.append((t[k], setpoint[k], measurement[k]))
    dtype = [("time", np.float64), ("setpoint", np.float64), ("measurement", np.float64)]
    return np.array(rows, dtype=dtype)


def fmpy_recorded(a: np.ndarray, e: np.ndarray) -> np.ndarray:
    """What fmpy 0.3.32's simulate_fmu records for u = A e with output_interval = Ts: row 0 is
    sample 0 with e(0); row k ≥ 1 is read right after doStep(t_{k−1}, Ts), i.e. sample k while
    the inputs still hold e(k−1) (details in test_simulate_gl.py)."""
    held = np.concatenate([e[:1], e[:-1]])  # current-sample value seen by row k
    strictly_lower = np.tril(a, -1)
    return strictly_lower @ e + np.diag(a) * held
