"""libcosim (libcosimpy 0.0.6) steps FopidController.fmu, from an OSP system structure file and
from an SSP 1.0 archive.

The system (``tests/interop/``, see ``loop_system.py``): a FOPID instance closed with a second
instance configured as an exact integrator plant. libcosim's numbers — both instances' u at
every one of 3000 steps — must equal, bit for bit, those of a master of our own
(``loop_system.libcosim_schedule``: fmpy's FMU2Slave calls written out with libcosim's
schedule, including its repeated set/get rounds in initialisation mode). The loop must also
behave like the physics says: with integral action the plant output settles at the setpoint.
"""

from __future__ import annotations

import pathlib
import shutil
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest

from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy._internal import get_last_error_message

INTEROP = pathlib.Path(__file__).resolve().parents[1] / "interop"
sys.path.insert(0, str(INTEROP))
import loop_system  # noqa: E402  (lives in tests/interop, next to the system files)

STEPS = 3000

log_output_level(CosimLogLevel.WARNING)


def make_ssp(fmu_path: pathlib.Path, directory: pathlib.Path) -> pathlib.Path:
    """``directory/FopidLoop.ssp``: SystemStructure.ssd + resources/FopidController.fmu."""
    ssp = directory / "FopidLoop.ssp"
    with zipfile.ZipFile(ssp, "w") as z:
        z.write(INTEROP / "SystemStructure.ssd", "SystemStructure.ssd")
        z.write(fmu_path, "resources/FopidController.fmu")
    return ssp


def run_libcosim(execution: CosimExecution, steps: int, u_vr: int) -> np.ndarray:
    """u of (controller, plant) at libcosim steps 0..steps−1 from its time series observer."""
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    index = {name: execution.slave_index_from_instance_name(name) for name in ("controller", "plant")}
    for i in index.values():
        observer.start_time_series(i, u_vr, CosimVariableType.REAL)
    assert execution.step(steps), get_last_error_message()
    cols = []
    for name in ("controller", "plant"):
        times, step_numbers, values = observer.time_series_real_samples(index[name], u_vr, 0, steps + 1)
        # libcosim's step(n) from the initial state records steps 0..n−1 (step 0: after
        # initialisation); its time stamps are integer nanoseconds, n·1 ms exactly.
        assert list(step_numbers) == list(range(steps)), f"{name}: steps {step_numbers[:3]}..{step_numbers[-3:]}"
        assert list(times) == [n * 1_000_000 for n in range(steps)]
        cols.append(values)
    return np.array(cols).T


def check_against_reference(got: np.ndarray, make_instance) -> None:
    want = loop_system.libcosim_schedule(make_instance, STEPS - 1)
    assert got.shape == want.shape
    diff = np.flatnonzero((got != want).any(axis=1))
    assert diff.size == 0, (
        f"libcosim and our master differ from step {diff[0]}: {got[diff[0]]} vs {want[diff[0]]}"
    )
    # The plant's defining law, independent of any master: an exact integrator of what it was
    # fed. libcosim fed it the controller's u of row n at doStep n, and after doStep n it
    # reports samples 0..n committed plus sample n+1 with that input held:
    # y(n+1) = Ts·(Σ_{j≤n} u_c(j) + u_c(n)).
    u_c, y = got[:, 0], got[:, 1]
    expected = loop_system.STEP * (np.cumsum(u_c)[:-1] + u_c[:-1])
    np.testing.assert_allclose(y[1:], expected, rtol=1e-12, atol=1e-12)
    # Integral action: the plant output approaches the setpoint 1 (fractional-order loops
    # settle slowly, with an overshoot of a few per cent here).
    assert abs(y[-1] - 1.0) < 0.1, y[-1]


def real_values(root: ET.Element, ns: dict, components: str, values: str, key: str, real: str) -> dict:
    """{component name: {variable: value}} of a system file: each element at ``components``
    (by its ``name``), the elements at ``values`` below it, named by their attribute ``key``,
    with the ``value`` of their ``real`` child."""
    return {
        comp.get("name"): {v.get(key): float(v.find(real, ns).get("value")) for v in comp.findall(values, ns)}
        for comp in root.findall(components, ns)
    }


def osp_system() -> tuple[dict, list]:
    """OspSystemStructure.xml: each simulator's initial values, and the connections."""
    osp = ET.parse(INTEROP / "OspSystemStructure.xml").getroot()
    ns = {"o": "http://opensimulationplatform.com/MSMI/OSPSystemStructure"}
    declared = real_values(
        osp, ns, "o:Simulators/o:Simulator", "o:InitialValues/o:InitialValue", "variable", "o:Real"
    )
    links = [
        tuple((v.get("simulator"), v.get("name")) for v in c.findall("o:Variable", ns))
        for c in osp.findall("o:Connections/o:VariableConnection", ns)
    ]
    return declared, links


def ssd_system() -> tuple[dict, list]:
    """SystemStructure.ssd: each component's parameter values, and the connections."""
    ssd = ET.parse(INTEROP / "SystemStructure.ssd").getroot()
    ns = {
        "ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription",
        "ssv": "http://ssp-standard.org/SSP1/SystemStructureParameterValues",
    }
    declared = real_values(
        ssd, ns, "ssd:System/ssd:Elements/ssd:Component", ".//ssv:Parameter", "name", "ssv:Real"
    )
    links = [
        ((c.get("startElement"), c.get("startConnector")), (c.get("endElement"), c.get("endConnector")))
        for c in ssd.findall("ssd:System/ssd:Connections/ssd:Connection", ns)
    ]
    return declared, links


@pytest.mark.parametrize("read", [osp_system, ssd_system], ids=["osp", "ssd"])
def test_declared_systems_match(read) -> None:
    """Both system files declare exactly loop_system.CONTROLLER / PLANT and its connections."""
    declared, links = read()
    assert declared == {"controller": loop_system.CONTROLLER, "plant": loop_system.PLANT}
    assert sorted(links) == sorted(tuple(c) for c in loop_system.CONNECTIONS)


def check_loaded_system(load, what: str, make_instance, u_vr: int) -> None:  # noqa: ANN001
    """Loads a two-slave system with ``load()`` (a libcosim failure fails the test, naming
    ``what``) and checks its u against our own master."""
    try:
        execution = load()
    except AssertionError as exc:
        pytest.fail(f"libcosim cannot load {what}: {get_last_error_message()} ({exc})")
    assert execution.num_slaves() == 2
    check_against_reference(run_libcosim(execution, STEPS, u_vr), make_instance)


def test_libcosim_osp_system_structure(fmu_path, tmp_path, make_instance, u_vr) -> None:
    """OspSystemStructure.xml + the FMU in one directory → libcosim → same u as our master."""
    shutil.copy(INTEROP / "OspSystemStructure.xml", tmp_path / "OspSystemStructure.xml")
    shutil.copy(fmu_path, tmp_path / "FopidController.fmu")
    load = lambda: CosimExecution.from_osp_config_file(str(tmp_path))  # noqa: E731
    check_loaded_system(load, "the OSP system", make_instance, u_vr)


def test_libcosim_ssp_archive(fmu_path, tmp_path, make_instance, u_vr) -> None:
    """FopidLoop.ssp (SSP 1.0 zip) → libcosim, step size from the SSD's OSP annotation."""
    ssp = make_ssp(fmu_path, tmp_path)
    check_loaded_system(lambda: CosimExecution.from_ssp_file(str(ssp)), ssp.name, make_instance, u_vr)


def test_libcosim_ssp_explicit_step_size(fmu_path, tmp_path, make_instance, u_vr) -> None:
    """The same archive with the step size given to libcosim (integer nanoseconds)."""
    ssp = make_ssp(fmu_path, tmp_path)
    execution = CosimExecution.from_ssp_file(str(ssp), step_size=1_000_000)
    check_against_reference(run_libcosim(execution, STEPS, u_vr), make_instance)
