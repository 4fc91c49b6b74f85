"""`fopid fmu --gains FILE --loop velocity|azimuth`: a FopidController.fmu whose start values are
one loop's table of a gains file. fmpy reads those start values from its modelDescription.xml,
and an instance that is given no parameter at all computes exactly the u of the library's own
controller with that gains file (the Rust side runs it: ``library.csv``).

$FOPID_GAINS_RUNS holds, per loop (``velocity``, ``azimuth``), the FMU, ``start.json`` (every
parameter the gains file gives the loop, by FMU variable name) and ``library.csv``
(t, setpoint, measurement, u of `fopid_fmu::controller::model::Model` driven as a master drives
the FMU: inputs set at t_k, u read, then doStep(t_k, Ts)).
"""

from __future__ import annotations

import json
import pathlib
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi2 import FMU2Slave

from helpers import env_path

LOOPS = ["velocity", "azimuth"]


@pytest.fixture(scope="module")
def runs() -> pathlib.Path:
    return env_path("FOPID_GAINS_RUNS", "the directory of the --gains FMUs and library runs")


def start_values(md) -> dict[str, float | int | bool]:
    """Every parameter's start value as fmpy parsed it from modelDescription.xml."""
    cast = {"Real": float, "Integer": int, "Boolean": lambda s: s in ("true", "1", True)}
    return {
        v.name: cast[v.type](v.start)
        for v in md.modelVariables
        if v.causality == "parameter"
    }


@pytest.mark.parametrize("loop", LOOPS)
def test_the_model_description_starts_at_the_gains_files_values(runs: pathlib.Path, loop: str):
    md = read_model_description(str(runs / loop / "FopidController.fmu"))
    expected = json.loads((runs / loop / "start.json").read_text())
    assert start_values(md) == expected
    # The two loops' FMUs differ where the gains file's tables do (here Kp, and wrap_error,
    # which is on for the azimuth loop).
    other = json.loads((runs / LOOPS[1 - LOOPS.index(loop)] / "start.json").read_text())
    assert expected["Kp"] != other["Kp"]
    assert expected["wrap_error"] == (loop == "azimuth")


@pytest.mark.parametrize("loop", LOOPS)
def test_an_instance_given_no_parameter_runs_the_gains(runs: pathlib.Path, loop: str,
                                                       tmp_path: pathlib.Path):
    path = runs / loop / "FopidController.fmu"
    md = read_model_description(str(path))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    library = np.loadtxt(runs / loop / "library.csv", delimiter=",", skiprows=1)
    t, setpoint, measurement, u_library = library.T
    ts = float(md.defaultExperiment.stepSize)
    unzipdir = extract(str(path), str(tmp_path / "unpacked"))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipdir,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName=loop)
    try:
        fmu.instantiate()
        fmu.setupExperiment(startTime=0.0)
        fmu.enterInitializationMode()
        fmu.exitInitializationMode()
        # Nothing was set: the instance holds the start values of the model description.
        kp, lam = fmu.getReal([vr["Kp"], vr["lambda"]])
        expected = json.loads((runs / loop / "start.json").read_text())
        assert (kp, lam) == (expected["Kp"], expected["lambda"])
        u = []
        for k in range(len(t)):
            fmu.setReal([vr["setpoint"], vr["measurement"]], [setpoint[k], measurement[k]])
            u.append(fmu.getReal([vr["u"]])[0])
            fmu.doStep(currentCommunicationPoint=k * ts, communicationStepSize=ts)
        fmu.terminate()
    finally:
        fmu.freeInstance()
        shutil.rmtree(unzipdir, ignore_errors=True)
    u = np.array(u)
    # The same controller code in the FMU's binary and in the library: the same numbers.
    assert np.max(np.abs(u - u_library)) <= 1e-12 * np.max(np.abs(u_library))
    # And not the table's P-only start values (Kp = 1): the gains are what runs.
    assert np.max(np.abs(u - (setpoint - measurement))) > 0.1
