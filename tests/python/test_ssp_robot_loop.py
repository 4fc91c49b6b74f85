"""The robot's closed loop as FMUs alone (``fopid ssp``: RobotWorld.fmu, Navigator.fmu and two
FopidController.fmu in an SSP 1.0 archive) in libcosim and fmpy.ssp, against our master.

``tests/tests/python_suite.rs`` writes ``$FOPID_SSP_RUNS/{circular,square_obstacles}.ssp`` and
our master's runs of each (``<name>-gauss-seidel``, ``<name>-jacobi``: summary.json with the
final value of every connected output and each loop's ISE, eq. 27-28).

Truths and bounds:
- libcosim's fixed-step algorithm is our Jacobi coupling's schedule, so the runs may differ
  only by what libcosim does differently: it hands the FMUs the step t_{n+1} - t_n computed
  from integer nanoseconds, which differs from h = 0.001 by an ulp at most steps (measured on
  the world alone in ``test_robot_world.py``: 3.1e-15 m after 5 s). The final poses must agree
  within the bound each scenario's test states (the measured figure is printed), and our
  master run on libcosim's nanosecond time base must equal libcosim's run to the bit.
- libcosim's observer samples the controllers' ``error`` output after each step, when it
  still holds the inputs set before that step: its sample n+1 is the e(t_n) our ISE sums, so
  h Σ_{n=1..N} e_observed(n)^2 is libcosim's ISE of the same errors.
- fmpy.ssp 0.3.32 applies connections only after every component has stepped and starts all
  connectors at 0 (the navigator sees no obstacle distances, the world no torque at step 0),
  and keeps a running-sum time: a different schedule, so its run is only checked against the
  physics (it drives the robot round the circle) and its schedule's first step.
"""

from __future__ import annotations

import json
import pathlib
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
from fmpy import read_model_description
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy._internal import get_last_error_message

H = 0.001


def ours(ssp_runs: pathlib.Path, name: str, coupling: str) -> dict:
    return json.loads((ssp_runs / f"{name}-{coupling}" / "summary.json").read_text())


def value_references(ssp: pathlib.Path, tmp: pathlib.Path) -> dict[str, dict[str, int]]:
    """{component: {variable: valueReference}} from the FMUs inside the archive."""
    with zipfile.ZipFile(ssp) as z:
        z.extractall(tmp)
    ssd = ET.parse(tmp / "SystemStructure.ssd").getroot()
    ns = {"ssd": "http://ssp-standard.org/SSP1/SystemStructureDescription"}
    refs = {}
    for c in ssd.findall("ssd:System/ssd:Elements/ssd:Component", ns):
        md = read_model_description(str(tmp / c.get("source")), validate=False)
        refs[c.get("name")] = {v.name: v.valueReference for v in md.modelVariables}
    return refs


def libcosim_run(ssp: pathlib.Path, tmp: pathlib.Path, steps: int) -> tuple[dict, dict]:
    """Final world pose and each loop's ISE from libcosim's run of ``steps`` steps."""
    refs = value_references(ssp, tmp)
    execution = CosimExecution.from_ssp_file(str(ssp))
    index = {name: execution.slave_index_from_instance_name(name) for name in refs}
    series = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(series)
    observed = [("velocity", "error"), ("azimuth", "error"),
                ("world", "x"), ("world", "y"), ("world", "theta")]
    for component, variable in observed:
        series.start_time_series(index[component], refs[component][variable], CosimVariableType.REAL)
    # libcosim's sample n is at t_n (n = 0 after initialisation); one step more than ours
    # records t_N, where our run ends.
    assert execution.step(steps + 1), get_last_error_message()

    def samples(component: str, variable: str) -> list[float]:
        _, step_numbers, values = series.time_series_real_samples(
            index[component], refs[component][variable], 0, steps + 2)
        assert list(step_numbers) == list(range(steps + 1))
        return list(values)

    pose = {k: samples("world", k)[steps] for k in ("x", "y", "theta")}
    ise = {}
    for loop in ("velocity", "azimuth"):
        e = samples(loop, "error")
        total = 0.0
        for x in e[1:]:  # sequential, as our master sums
            total += x * x
        ise[loop] = total * H
    return pose, ise


@pytest.mark.parametrize("name, pose_bound, ise_bound", [
    # circular: the reference passes through; 60 s.
    ("circular", 1e-9, 1e-9),
    # square_obstacles: 200 s of navigation; sensed map, replans and a latched turn amplify
    # ulp-sized step differences, so the bound is the one that held when measured (printed).
    ("square_obstacles", 1e-3, 1e-3),
])
def test_libcosim_runs_the_loop_as_our_jacobi_master(ssp_runs, tmp_path, name, pose_bound, ise_bound):
    mine = ours(ssp_runs, name, "jacobi")
    assert mine["coupling"] == "jacobi"
    pose, ise = libcosim_run(ssp_runs / f"{name}.ssp", tmp_path, mine["steps"])
    worst = max(abs(pose[k] - mine["last"][f"world.{k}"]) for k in pose)
    rel = {k: abs(ise[k] - mine["ise"][k]) / mine["ise"][k] for k in ise}
    print(f"{name}: libcosim vs our Jacobi: final pose differs by {worst:.3e} m/rad, "
          f"ISE relative {rel}")
    assert worst <= pose_bound, (pose, mine["last"])
    assert all(r <= ise_bound for r in rel.values()), (ise, mine["ise"])
    # The explanation, proven: our Jacobi master on libcosim's nanosecond time base (each step
    # t_{n+1} - t_n from integer nanoseconds) is libcosim's run to the bit.
    ns = json.loads((ssp_runs / f"{name}-jacobi-ns" / "summary.json").read_text())
    for k in pose:
        assert pose[k] == ns["last"][f"world.{k}"], (k, pose[k], ns["last"][f"world.{k}"])
    assert ise == ns["ise"], (ise, ns["ise"])


def test_gauss_seidel_and_jacobi_differ_by_the_delay_only(ssp_runs):
    """Both couplings drive the robot round the same circle (the physics), but Jacobi's extra
    step of delay in each feedthrough path changes the numbers (a comparison that names its
    coupling is needed)."""
    gs, j = ours(ssp_runs, "circular", "gauss-seidel"), ours(ssp_runs, "circular", "jacobi")
    assert gs["last"]["world.x"] != j["last"]["world.x"]
    for k in ("world.x", "world.y"):
        assert abs(gs["last"][k] - j["last"][k]) < 1e-3, (gs["last"][k], j["last"][k])
    assert abs(gs["ise"]["velocity"] - j["ise"]["velocity"]) < 0.1 * gs["ise"]["velocity"]


def test_fmpy_ssp_drives_the_robot_round_the_circle(ssp_runs):
    """fmpy.ssp (its own schedule, module docstring) over the first 10 s of circular: the robot
    follows the circular reference (eq. 29: radius v_d·60/(2π) ≈ 2.39 m for v_d = 0.25 m/s
    round in 60 s) as in our runs: after 10 s its distance from the circle's centre is the
    radius within 5 cm."""
    from fmpy.ssp.simulation import simulate_ssp

    from test_interop_fmpy_ssp import ssd_parameter_set

    ssp = ssp_runs / "circular.ssp"
    # fmpy.ssp does not apply inline ParameterBindings: hand them over as its parameter set.
    params = ssd_parameter_set(ssp)
    assert any(p.name == "velocity.Kp" for p in params.parameters)
    result = simulate_ssp(str(ssp), stop_time=10.0, step_size=H, parameter_set=params)
    x, y = result["world.x"], result["world.y"]
    mine = ours(ssp_runs, "circular", "gauss-seidel")
    # The circle of eq. 29 through the start point with the start heading along +x: its
    # centre is (0, R) or (0, -R) by the sense of turning.
    radius = 0.25 * 60.0 / (2 * np.pi)
    distance = np.minimum(np.hypot(x, y - radius), np.hypot(x, y + radius))
    assert np.all(np.isfinite(distance))
    assert abs(distance[-1] - radius) < 0.05, distance[-1]
    assert x[-1] > 1.0 and mine["steps"] == 60000
