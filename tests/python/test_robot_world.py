"""RobotWorld.fmu (the rapier world of the scenario square_obstacles) in other tools.

Truths:
- fmpy 0.3.32's validator and fmu-manipulation-toolbox 2.0's ``fmutool -check`` (the FMI 2.0
  XSD and semantic rules), run as a user would run them;
- the paper's robot model: a straight run from rest under u_v = U, u_phi = 0 (u_r = u_l = U by
  eq. 16-17) follows eq. 14's first row, v' = a1 v + 2 b1 U with a1 = -2c/(Mr^2 + 2Iw),
  b1 = kr/(Mr^2 + 2Iw): v(t) = v_inf (1 - e^{a1 t}), v_inf = -2 b1 U / a1 = k r U / c, and by
  eq. 5 with theta = 0, x(t) = x0 + v_inf (t - (1 - e^{a1 t}) / (-a1)); the robot parameters
  are read from the FMU's own start values;
- another master: libcosim (libcosimpy 0.0.6) steps the same FMU with the same input, and its
  numbers must equal fmpy's bit for bit (the world is deterministic; both masters only call
  fmi2SetReal / fmi2DoStep / fmi2GetReal).

RobotWorld.fmu of the example with moving obstacles (orchestrator/scenarios/examples/
moving_obstacles.toml, $FOPID_ROBOT_WORLD_MOVERS_FMU) against:
- the native world: the Rust side stepped the same scenario's rapier plant with the same input
  and fmpy's step sizes ($FOPID_MOVER_RUNS/native.json; simulate_fmu steps t_{n+1} - t_n with
  t_n = n h, which is not always h to the last bit); fmpy's ``<name>.x``, ``<name>.y`` must
  equal its mover centres bit for bit;
- straight-line kinematics: the constant-velocity ball is at x0 + v t (its centre and velocity
  as the scenario file gives them, passed on in native.json) until it first meets something
  (not in its first 3 s);
- rest: with ``obstacle_motion = false`` every mover stays at its start centre.
"""

from __future__ import annotations

import json
import math
import pathlib
import re
import subprocess
import sys

import numpy as np
import pytest
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave
from libcosimpy._internal import get_last_error_message

from helpers import env_path

BIN = pathlib.Path(sys.executable).parent
RAYS = 36  # [world.sensors] count of square_obstacles
U = 0.2  # straight-run input: v_inf = k r U / c = 0.122 m/s, clear of the first obstacle
DURATION = 5.0
H = 1e-3


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def variables(path: pathlib.Path) -> dict:
    return {v.name: v for v in read_model_description(str(path)).modelVariables}


def test_fmpy_validate_reports_no_problem(robot_world_path):
    problems = validate_fmu(str(robot_world_path))
    assert problems == [], "fmpy.validation.validate_fmu found problems:\n" + "\n".join(problems)
    proc = run([str(BIN / "fmpy"), "validate", str(robot_world_path)])
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0 and "No problems found." in out, out


def test_fmutool_check_passes(robot_world_path):
    proc = run([str(BIN / "fmutool"), "-input", str(robot_world_path), "-check"])
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, f"fmutool -check exited {proc.returncode}:\n{out}"
    plain = re.sub(r"\x1b\[[0-9;]*m", "", out)
    assert not re.search(r"^\s*(ERROR|CRITICAL)\b", plain, re.MULTILINE), plain
    assert "compliant with FMI-2.0" in plain, plain
    assert "No semantic error against the FMI-2 standard" in plain, plain


def test_model_description_declares_the_world_interface(robot_world_path):
    md = read_model_description(str(robot_world_path))
    v = {x.name: x for x in md.modelVariables}
    for name in ("u_v", "u_phi", "u_r", "u_l"):
        assert v[name].causality == "input" and v[name].type == "Real", name
    for name in ("x", "y", "theta", "v", "omega", "min_clearance", "goal_distance"):
        assert v[name].causality == "output" and v[name].type == "Real", name
    assert v["collisions"].type == "Integer" and v["scan_index"].type == "Integer"
    ranges = [x for x in md.modelVariables if x.name.startswith("range_")]
    assert [x.name for x in ranges] == [f"range_{i}" for i in range(RAYS)]
    assert [x.valueReference for x in ranges] == list(range(1000, 1000 + RAYS))
    assert v["scenario"].type == "String" and v["scenario"].start == "scenario.toml"
    # The outputs are states: no direct feedthrough from the inputs.
    assert all(not u.dependencies for u in md.outputs), [u.dependencies for u in md.outputs]
    assert md.defaultExperiment.stepSize == "0.001"


def straight_run_truth(path: pathlib.Path, t: np.ndarray) -> tuple[np.ndarray, np.ndarray, float]:
    """v(t), x(t) of eq. 14 and 5 from the FMU's robot parameters (module docstring)."""
    v = variables(path)
    p = {name: float(v[name].start) for name in ("M", "Iw", "r", "c", "k", "x0")}
    inertia = p["M"] * p["r"] ** 2 + 2 * p["Iw"]
    a1 = -2 * p["c"] / inertia
    b1 = p["k"] * p["r"] / inertia
    v_inf = -2 * b1 * U / a1
    assert math.isclose(v_inf, p["k"] * p["r"] * U / p["c"], rel_tol=1e-12)
    speed = v_inf * (1 - np.exp(a1 * t))
    x = p["x0"] + v_inf * (t - (1 - np.exp(a1 * t)) / (-a1))
    return speed, x, v_inf


def fmpy_straight_run(path: pathlib.Path) -> np.ndarray:
    return simulate_fmu(
        str(path),
        start_values={"u_v": U, "u_phi": 0.0},
        stop_time=DURATION,
        step_size=H,
        output_interval=H,
        output=["x", "y", "theta", "v", "collisions"],
    )


def test_fmpy_straight_run_follows_eq_14(robot_world_path):
    result = fmpy_straight_run(robot_world_path)
    t = result["time"]
    speed, x, v_inf = straight_run_truth(robot_world_path, t)
    assert len(t) == round(DURATION / H) + 1
    # The wheels roll without slipping: eq. 14 holds to the solver's precision (the crate's
    # own tests measure <1e-5 v_inf; 1e-4 here leaves room for the chassis contact model).
    assert np.max(np.abs(result["v"] - speed)) < 1e-4 * v_inf
    assert np.max(np.abs(result["x"] - x)) < 1e-4 * v_inf * DURATION
    assert np.max(np.abs(result["y"])) < 1e-9 and np.max(np.abs(result["theta"])) < 1e-9
    assert result["collisions"][-1] == 0


def libcosim_schedule_run(path: pathlib.Path, steps: int, names: tuple[str, ...]) -> dict:
    """The straight run through fmpy's low-level FMU2Slave with libcosim's step sizes.

    libcosim keeps time in integer nanoseconds and hands the FMU t_n = n·10^6 / 10^9 s and the
    step t_{n+1} − t_n computed in double, which is not exactly 0.001 from step 8 on (4992 of
    5000 steps differ from 1e-3 by an ulp). The world integrates over the h it is given, so
    this master reproduces libcosim's numbers only with libcosim's h.
    """
    from fmpy import extract
    from fmpy.fmi2 import FMU2Slave

    md = read_model_description(str(path))
    v = {x.name: x for x in md.modelVariables}
    unzipped = extract(str(path))
    fmu = FMU2Slave(guid=md.guid, unzipDirectory=unzipped,
                    modelIdentifier=md.coSimulation.modelIdentifier, instanceName="world")
    fmu.instantiate()
    fmu.setupExperiment(startTime=0.0)
    fmu.enterInitializationMode()
    fmu.setReal([v["u_v"].valueReference], [U])
    fmu.exitInitializationMode()
    vrs = [v[n].valueReference for n in names]
    rows = [fmu.getReal(vrs)]
    for n in range(steps):
        t0, t1 = n * 1_000_000 / 1e9, (n + 1) * 1_000_000 / 1e9
        fmu.doStep(currentCommunicationPoint=t0, communicationStepSize=t1 - t0)
        rows.append(fmu.getReal(vrs))
    fmu.terminate()
    fmu.freeInstance()
    cols = np.array(rows).T
    return {name: cols[i] for i, name in enumerate(names)}


def test_libcosim_steps_the_world_to_the_bits_of_its_schedule(robot_world_path):
    """libcosim's numbers equal, bit for bit, fmpy's low-level master given libcosim's step
    sizes; fmpy's simulate_fmu (h = 0.001 every step) differs from them by at most 1e-9 m
    (measured: 3.1e-15 m after 5 s): the step sizes differ by an ulp, nothing else."""
    steps = round(DURATION / H)
    execution = CosimExecution.from_step_size(step_size=round(H * 1e9))
    slave = CosimLocalSlave(fmu_path=str(robot_world_path), instance_name="world")
    index = execution.add_local_slave(slave)
    v = variables(robot_world_path)
    assert execution.real_initial_value(index, v["u_v"].valueReference, U)
    observer = CosimObserver.create_time_series(buffer_size=steps + 10)
    execution.add_observer(observer)
    names = ("x", "v", "theta")
    for name in names:
        observer.start_time_series(index, v[name].valueReference, CosimVariableType.REAL)
    assert execution.step(steps + 1), get_last_error_message()
    schedule = libcosim_schedule_run(robot_world_path, steps, names)
    plain = fmpy_straight_run(robot_world_path)
    for name in names:
        # Asked for one sample more than exist: libcosim returns the steps it recorded.
        times, step_numbers, values = observer.time_series_real_samples(
            index, v[name].valueReference, 0, steps + 2
        )
        # libcosim's sample n is after n steps, at time n·h (integer nanoseconds).
        assert list(step_numbers) == list(range(steps + 1))
        assert list(times) == [n * 1_000_000 for n in range(steps + 1)]
        values = np.asarray(values)
        assert np.array_equal(values, schedule[name]), name
        assert np.max(np.abs(values - plain[name])) < 1e-9, name
    _, x, _ = straight_run_truth(robot_world_path, plain["time"])
    assert np.max(np.abs(schedule["x"] - x)) < 1e-4


@pytest.fixture(scope="module")
def movers_fmu() -> pathlib.Path:
    """RobotWorld.fmu packaged for the moving-obstacles example ($FOPID_ROBOT_WORLD_MOVERS_FMU)."""
    return env_path("FOPID_ROBOT_WORLD_MOVERS_FMU", "RobotWorld.fmu of the moving-obstacles example")


@pytest.fixture(scope="module")
def native_movers() -> dict:
    """The native world's mover centres under a straight run ($FOPID_MOVER_RUNS/native.json)."""
    return json.loads((env_path("FOPID_MOVER_RUNS", "the native mover run") / "native.json").read_text())


def mover_run(path: pathlib.Path, native: dict, **start_values) -> np.ndarray:
    names = [f"{n}.{axis}" for n in native["names"] for axis in "xy"]
    return simulate_fmu(
        str(path),
        start_values={"u_v": native["u_v"], "u_phi": native["u_phi"], **start_values},
        stop_time=native["steps"] * native["h"],
        step_size=native["h"],
        output_interval=native["h"],
        output=names,
    )


def test_the_movers_fmu_validates_and_lists_each_movers_centre(movers_fmu, native_movers):
    problems = validate_fmu(str(movers_fmu))
    assert problems == [], "\n".join(problems)
    v = variables(movers_fmu)
    assert native_movers["names"] == ["ball", "cart", "walker"]
    for name in native_movers["names"]:
        for axis in "xy":
            x = v[f"{name}.{axis}"]
            assert x.causality == "output" and x.type == "Real" and x.unit == "m", x
        assert f"{name}.theta" not in v  # movers do not rotate
    assert v["obstacle_motion"].type == "Boolean" and v["obstacle_motion"].start == "true"


def test_fmpy_mover_poses_equal_the_native_worlds(movers_fmu, native_movers):
    result = mover_run(movers_fmu, native_movers)
    centres = np.array(native_movers["centres"])  # [step, mover, axis]
    assert len(result["time"]) == native_movers["steps"] + 1 == len(centres)
    for k, name in enumerate(native_movers["names"]):
        for a, axis in enumerate("xy"):
            assert np.array_equal(result[f"{name}.{axis}"], centres[:, k, a]), f"{name}.{axis}"
    # The ball on its straight line x0 + v t (the scenario's center and velocity).
    ball = native_movers["ball"]
    t = result["time"]
    early = t <= 3.0
    for a, axis in enumerate("xy"):
        line = ball["center"][a] + ball["velocity"][a] * t[early]
        assert np.max(np.abs(result[f"ball.{axis}"][early] - line)) < 1e-11, axis
    # And every mover does move.
    for name in native_movers["names"]:
        travelled = np.hypot(np.diff(result[f"{name}.x"]), np.diff(result[f"{name}.y"])).sum()
        assert travelled > 0.3, (name, travelled)


def test_obstacle_motion_false_keeps_the_movers_at_rest(movers_fmu, native_movers):
    result = mover_run(movers_fmu, native_movers, obstacle_motion=False)
    centres = np.array(native_movers["centres"])
    for k, name in enumerate(native_movers["names"]):
        for a, axis in enumerate("xy"):
            assert np.all(result[f"{name}.{axis}"] == centres[0, k, a]), f"{name}.{axis}"
