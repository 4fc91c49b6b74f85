"""The FMI 3.0 FopidController.fmu in fmpy 0.3.32: its archive and model description pass fmpy's
validation, fmpy simulates it, and it computes the same numbers as the FMI 2.0 FMU to the bit.

Inputs from the environment (set by ``tests/tests/python_suite.rs``; without them every test
here fails):

* ``FOPID_FMU3``: the FMI 3.0 archive (``package::write_fmu3``);
* ``FOPID_SCENARIO_RUNS``: a directory with one sub-directory per scenario of the paper's five
  experiments (``circular``, ``linear``, ``sinusoidal``: path tracking, eq. 29-31; ``bending``,
  ``square``: path planning, eq. 20-21), each holding the ``trajectory.csv`` and
  ``summary.json`` of ``fopid simulate`` run with the FMI 2.0 FMU ``FOPID_FMU``.

Bit identity: for each scenario and each of its two loops (velocity: setpoint ``v_ref``,
measurement ``v``, output ``u_v``; azimuth: ``theta_ref``, ``theta``, ``u_phi``), one FMI 2.0
instance (``fmpy.fmi2.FMU2Slave``) and one FMI 3.0 instance (``fmpy.fmi3.FMU3Slave``) get the
loop's parameters from ``summary.json`` and, row by row, the closed-loop inputs of the CSV: set
both inputs, read ``u``, step by h. Every ``u`` of the two FMUs must have the same bits, and the
same bits as the CSV's ``u`` column (the master computed it with the FMI 2.0 FMU through the Rust
importer; the CSV prints shortest round-trip decimals, which parse back to the exact doubles).
The whole run of every scenario is used (215 s of simulated time, 215 005 rows); each scenario
takes about 1 s. The paper's gains use method 2 (Oustaloup); the other discretisations are
compared on the first 5 s of the ``circular`` inputs (full-memory Grünwald–Letnikov costs O(k)
per sample, so the whole minute would take long), FMI 2.0 against FMI 3.0 only, since the CSV was
computed with method 2.
"""

from __future__ import annotations

import csv
import ctypes
import functools
import json
import pathlib
import struct
import time
import zipfile
from array import array

import numpy as np
import pytest

import fmpy
from fmpy.fmi1 import FMICallException
from fmpy.fmi2 import fmi2True
from fmpy.fmi3 import FMU3Slave, fmi3Float64, fmi3ValueReference
from fmpy.validation import validate_fmu

from helpers import UnpackedFmu, env_path, fmu_under_test, freed_at_the_end

FMU3_ENV = "FOPID_FMU3"
RUNS_ENV = "FOPID_SCENARIO_RUNS"
PAPER_SCENARIOS = ["circular", "linear", "sinusoidal", "bending", "square"]
FMI3_ERROR = 3


# fmu3_path: the FMI 3.0 FopidController.fmu from $FOPID_FMU3 (required); fmu3: that FMU
# extracted once for the session.
fmu3_path, fmu3 = fmu_under_test(FMU3_ENV, "the FMI 3.0 FopidController.fmu", "fmu3")


class Fopid3:
    """One FopidController instance driven through fmpy's FMU3Slave (the real FMI 3.0 C ABI);
    ``log`` collects (status, category, message) of its logMessage callback."""

    def __init__(self, fmu: UnpackedFmu, name: str = "fopid3") -> None:
        self.fmu = fmu
        self.log: list[tuple[int, str, str]] = []

        def log_message(env, status, category, message):  # noqa: ANN001 (ctypes callback)
            self.log.append((int(status), category.decode(), message.decode()))

        self.slave = FMU3Slave(guid=fmu.md.guid, unzipDirectory=str(fmu.unzipdir),
                               modelIdentifier=fmu.model_identifier, instanceName=name)
        self.slave.instantiate(loggingOn=True, logMessage=log_message)

    def vr(self, name: str) -> int:
        return self.fmu.variables[name].vr

    def set(self, **values) -> None:
        for name, value in values.items():
            var = self.fmu.variables[name]
            if var.type == "Float64":
                self.slave.setFloat64([var.vr], [float(value)])
            elif var.type == "Int32":
                self.slave.setInt32([var.vr], [int(value)])
            elif var.type == "Boolean":
                self.slave.setBoolean([var.vr], [bool(value)])
            else:
                raise TypeError(f"{name}: unexpected type {var.type}")

    def initialize(self, start_time: float = 0.0, **params) -> None:
        self.set(**params)
        self.slave.enterInitializationMode(startTime=start_time)
        self.slave.exitInitializationMode()

    def errors(self) -> list[str]:
        return [m for s, _, m in self.log if s >= FMI3_ERROR]

    def free(self) -> None:
        self.slave.freeInstance()


@pytest.fixture
def make_instance3(fmu3: UnpackedFmu):
    """Factory of Fopid3 instances, all freed at the end of the test."""
    yield from freed_at_the_end(functools.partial(Fopid3, fmu3))


# ------------------------------------------------------------------------ archive and validation
def test_archive_uses_the_fmi3_platform_tuple(fmu3_path: pathlib.Path, fmu3: UnpackedFmu,
                                              fmu: UnpackedFmu) -> None:
    with zipfile.ZipFile(fmu3_path) as zf:
        names = sorted(zf.namelist())
    assert names == ["binaries/x86_64-linux/FopidController.so", "modelDescription.xml"]
    assert fmu3.md.fmiVersion == "3.0"
    # instantiationToken is the FMI 2.0 FMU's GUID; the variables are the same table.
    assert fmu3.md.guid == fmu.md.guid
    assert {n: v.vr for n, v in fmu.variables.items()} == {
        n: v.vr for n, v in fmu3.variables.items() if n != "time"}
    assert fmu3.variables["time"].causality == "independent"
    types = {"Real": "Float64", "Integer": "Int32", "Boolean": "Boolean"}
    for name, v in fmu.variables.items():
        assert fmu3.variables[name].type == types[v.type], name
        assert fmu3.variables[name].start == v.start, name


def test_fmpy_validation_finds_no_problem(fmu3_path: pathlib.Path) -> None:
    problems = validate_fmu(str(fmu3_path))
    assert problems == [], "fmpy.validation.validate_fmu found problems:\n" + "\n".join(problems)


def test_fmpy_simulates_the_fmi3_fmu(fmu3_path: pathlib.Path) -> None:
    """simulate_fmu with an input table: a P controller (Kp = 2, Ki = Kd = 0) gives u = 2·error in
    every recorded row (both outputs come from the same sample and inputs; 2·x is exact)."""
    signals = [(0.0, 0.0, 0.0), (0.1, 0.0, 0.0), (0.1, 1.0, 0.25), (0.5, 1.0, 0.25)]
    dtype = [("time", "f8"), ("setpoint", "f8"), ("measurement", "f8")]
    table = np.array(signals, dtype=dtype)
    result = fmpy.simulate_fmu(str(fmu3_path), stop_time=0.5, output_interval=1e-3,
                               start_values={"Kp": 2.0}, input=table, output=["u", "error"])
    assert len(result) == 501
    assert all(r["u"] == 2.0 * r["error"] for r in result)
    # The step of the error (0 → 0.75 at t = 0.1) reached the output.
    assert result["error"][0] == 0.0 and result["error"][-1] == 0.75
    assert result["u"][-1] == 1.5


def test_illegal_call_sequence_and_nan_input_are_errors_with_a_message(make_instance3) -> None:
    inst = make_instance3("sequence")
    with pytest.raises(FMICallException) as info:
        inst.slave.doStep(currentCommunicationPoint=0.0, communicationStepSize=1e-3)
    assert info.value.status == FMI3_ERROR
    assert inst.errors() == ["Illegal call sequence: fmi3DoStep is not allowed in state Instantiated"]

    inst = make_instance3("nan")
    inst.initialize()
    with pytest.raises(FMICallException):
        inst.set(setpoint=float("nan"))
    assert "input setpoint = NaN is not a finite number" in inst.errors()[0]


# --------------------------------------------------------------- bit identity with the FMI 2.0 FMU
LOOPS = {
    # loop: (summary.json key, setpoint column, measurement column, output column)
    "velocity": ("velocity", "v_ref", "v", "u_v"),
    "azimuth": ("azimuth", "theta_ref", "theta", "u_phi"),
}


def read_run(name: str) -> tuple[dict, dict[str, array]]:
    """summary.json and the CSV columns (exact doubles) of one scenario run."""
    directory = env_path(RUNS_ENV, "the directory of the paper scenarios' runs") / name
    summary = json.loads((directory / "summary.json").read_text())
    columns: dict[str, array] = {}
    with open(directory / "trajectory.csv", newline="") as f:
        reader = csv.reader(f)
        header = next(reader)
        wanted = {c: header.index(c) for loop in LOOPS.values() for c in loop[1:]}
        wanted["time"] = header.index("time")
        for c in wanted:
            columns[c] = array("d")
        for row in reader:
            for c, i in wanted.items():
                columns[c].append(float(row[i]))
    return summary, columns


def drive_fmi2(inst, setpoint: array, measurement: array, h: float) -> array:
    """Set inputs, read u, fmi2DoStep(n·h, h) for every row (no step after the last row, which
    the master records at the final time without stepping)."""
    s = inst.slave
    c = s.component
    vrs = (ctypes.c_uint * 2)(inst.vr("setpoint"), inst.vr("measurement"))
    u_vr = (ctypes.c_uint * 1)(inst.vr("u"))
    values = (ctypes.c_double * 2)()
    u = (ctypes.c_double * 1)()
    out = array("d")
    last = len(setpoint) - 1
    for n in range(len(setpoint)):
        values[0] = setpoint[n]
        values[1] = measurement[n]
        s.fmi2SetReal(c, vrs, 2, values)
        s.fmi2GetReal(c, u_vr, 1, u)
        out.append(u[0])
        if n < last:
            s.fmi2DoStep(c, n * h, h, fmi2True)
    return out


def drive_fmi3(inst: Fopid3, setpoint: array, measurement: array, h: float) -> array:
    """The FMI 3.0 twin of ``drive_fmi2``; also checks fmi3DoStep's out-arguments."""
    s = inst.slave
    c = s.component
    vrs = (fmi3ValueReference * 2)(inst.vr("setpoint"), inst.vr("measurement"))
    u_vr = (fmi3ValueReference * 1)(inst.vr("u"))
    values = (fmi3Float64 * 2)()
    u = (fmi3Float64 * 1)()
    flags = [ctypes.c_bool(True) for _ in range(3)]
    last_time = fmi3Float64()
    refs = [ctypes.byref(f) for f in flags] + [ctypes.byref(last_time)]
    out = array("d")
    last = len(setpoint) - 1
    for n in range(len(setpoint)):
        values[0] = setpoint[n]
        values[1] = measurement[n]
        s.fmi3SetFloat64(c, vrs, 2, values, 2)
        s.fmi3GetFloat64(c, u_vr, 1, u, 1)
        out.append(u[0])
        if n < last:
            s.fmi3DoStep(c, n * h, h, True, *refs)
            if n == 0:
                assert [f.value for f in flags] == [False, False, False]
                assert last_time.value == h
    assert last_time.value == (last - 1) * h + h
    return out


@pytest.mark.parametrize("scenario", PAPER_SCENARIOS)
def test_fmi3_outputs_are_bit_identical_to_fmi2_on_the_papers_scenarios(
        scenario: str, make_instance, make_instance3) -> None:
    started = time.perf_counter()
    summary, columns = read_run(scenario)
    h = summary["communication_step"]
    rows = len(columns["time"])
    assert rows == summary["steps"] + 1  # every step plus the final row at T
    # Row n is at t_n = n·h (the master's time is a product, never a sum).
    assert all(columns["time"][n] == n * h for n in range(0, rows, 997))
    for loop, (key, setpoint_column, measurement_column, output_column) in LOOPS.items():
        params = summary[key]
        fmi2 = make_instance(name=f"{scenario}-{loop}-fmi2")
        fmi2.initialize(**params)
        fmi3 = make_instance3(f"{scenario}-{loop}-fmi3")
        fmi3.initialize(**params)
        setpoint, measurement = columns[setpoint_column], columns[measurement_column]
        u2 = drive_fmi2(fmi2, setpoint, measurement, h)
        u3 = drive_fmi3(fmi3, setpoint, measurement, h)
        expected = columns[output_column]
        if u2.tobytes() != u3.tobytes() or u2.tobytes() != expected.tobytes():
            n = next(i for i in range(rows)
                     if not (struct.pack("<d", u2[i]) == struct.pack("<d", u3[i])
                             == struct.pack("<d", expected[i])))
            pytest.fail(f"{scenario}/{loop}: first difference at row {n} (t = {n * h} s): "
                        f"FMI 2.0 {u2[n].hex()}, FMI 3.0 {u3[n].hex()}, CSV {expected[n].hex()}")
        assert fmi2.errors() == [] and fmi3.errors() == []
        # The loop really did something (a constant signal would make the check hollow).
        assert len(set(u3)) > rows // 10
    print(f"{scenario}: {rows} rows x 2 loops x 2 FMUs bit-identical in "
          f"{time.perf_counter() - started:.2f} s")


@pytest.mark.parametrize("method", [
    dict(method=1, memory_length=0),    # full-memory Grünwald–Letnikov
    dict(method=1, memory_length=200),  # short memory
    dict(method=3),                     # refined Oustaloup
    dict(method=4),                     # fast full-memory GL (kernel compression)
], ids=["gl_full", "gl_short", "refined_oustaloup", "fast_gl"])
def test_every_discretisation_is_bit_identical_between_the_two_fmus(
        method: dict, make_instance, make_instance3) -> None:
    summary, columns = read_run("circular")
    h = summary["communication_step"]
    rows = int(round(5.0 / h)) + 1  # the first 5 s
    for loop, (key, setpoint_column, measurement_column, _) in LOOPS.items():
        params = {**summary[key], **method}
        fmi2 = make_instance(name=f"{loop}-fmi2")
        fmi2.initialize(**params)
        fmi3 = make_instance3(f"{loop}-fmi3")
        fmi3.initialize(**params)
        setpoint = columns[setpoint_column][:rows]
        measurement = columns[measurement_column][:rows]
        u2 = drive_fmi2(fmi2, setpoint, measurement, h)
        u3 = drive_fmi3(fmi3, setpoint, measurement, h)
        assert u2.tobytes() == u3.tobytes(), f"{loop}: FMI 2.0 and FMI 3.0 differ"
        assert len(set(u3)) > rows // 10


def test_a_state_serialized_by_the_fmi2_fmu_continues_in_the_fmi3_fmu(make_instance,
                                                                       make_instance3) -> None:
    """The two FMUs share the FMU-state payload: bytes of fmi2SerializeFMUstate restored with
    fmi3DeserializeFMUState + fmi3SetFMUState continue bit-identically."""
    params = dict(Kp=1.2, Ki=0.8, Kd=0.05, mu=0.7, method=1, **{"lambda": 0.6})
    h = 1e-3
    n0, n1 = 300, 200
    t = [n * h for n in range(n0 + n1)]
    setpoint = array("d", (1.0 + 0.5 * ((k % 97) / 97.0) for k in range(n0 + n1)))
    measurement = array("d", (0.1 * x for x in t))
    fmi2 = make_instance(name="state-fmi2")
    fmi2.initialize(**params)
    drive_fmi2(fmi2, setpoint[:n0 + 1], measurement[:n0 + 1], h)  # steps 0..n0−1
    state = fmi2.slave.getFMUstate()
    serialized = fmi2.slave.serializeFMUstate(state)
    fmi2.slave.freeFMUstate(state)

    fmi3 = make_instance3("state-fmi3")
    restored = fmi3.slave.deserializeFMUState(serialized)
    fmi3.slave.setFMUState(restored)
    fmi3.slave.freeFMUState(restored)
    # Continue both from t = n0·h with the same inputs.
    expected, got = array("d"), array("d")
    for inst, out, get, step in [
        (fmi2, expected, lambda i: i.slave.getReal([i.vr("u")])[0],
         lambda i, tt: i.slave.doStep(tt, h)),
        (fmi3, got, lambda i: i.slave.getFloat64([i.vr("u")])[0],
         lambda i, tt: i.slave.doStep(tt, h)),
    ]:
        for n in range(n0, n0 + n1):
            inst.set(setpoint=setpoint[n], measurement=measurement[n])
            out.append(get(inst))
            step(inst, n * h)
    assert expected.tobytes() == got.tobytes()
    assert len(set(got)) > n1 // 2
