"""Navigator.fmu (the reference layer of square_obstacles: waypoints, eq. 20-21, and the
navigator on a sensed map) in third-party tools.

Truths: fmpy 0.3.32's validator and fmu-manipulation-toolbox 2.0's ``fmutool -check`` (FMI 2.0
XSD and semantic rules), run as a user would; and the path-planning reference of eq. 20-21: with
the robot at rest at the start (0, 0) heading +x and every range reading at the sensors'
``max_range`` (nothing seen, so the sensed map is empty and the straight line to the first
waypoint (4, 0) is free), the navigator passes the reference through unchanged: the target
bearing theta_d = atan2(0 - 0, 4 - 0) = 0 and v_d = the scenario's ``cruise_speed`` 0.25 m/s
(the slow-down of eq. 21 starts only within ``slow_radius`` 0.5 m of the last waypoint).
"""

from __future__ import annotations

import pathlib
import re
import subprocess
import sys

import numpy as np
from fmpy import read_model_description, simulate_fmu
from fmpy.validation import validate_fmu

BIN = pathlib.Path(sys.executable).parent
RAYS = 36
MAX_RANGE = 4.0


def run(cmd: list[str]) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=120)


def test_fmpy_validate_reports_no_problem(navigator_path):
    problems = validate_fmu(str(navigator_path))
    assert problems == [], "\n".join(problems)
    proc = run([str(BIN / "fmpy"), "validate", str(navigator_path)])
    assert proc.returncode == 0 and "No problems found." in proc.stdout + proc.stderr


def test_fmutool_check_passes(navigator_path):
    proc = run([str(BIN / "fmutool"), "-input", str(navigator_path), "-check"])
    out = proc.stdout + proc.stderr
    assert proc.returncode == 0, out
    plain = re.sub(r"\x1b\[[0-9;]*m", "", out)
    assert not re.search(r"^\s*(ERROR|CRITICAL)\b", plain, re.MULTILINE), plain
    assert "compliant with FMI-2.0" in plain and "No semantic error against the FMI-2 standard" in plain


def test_interface_matches_the_world_and_the_controllers(navigator_path, robot_world_path):
    nav = {v.name: v for v in read_model_description(str(navigator_path)).modelVariables}
    world = {v.name: v for v in read_model_description(str(robot_world_path)).modelVariables}
    inputs = [n for n, v in nav.items() if v.causality == "input"]
    # Every navigator input is a world output of the same name and type (name-to-name wiring).
    for name in inputs:
        assert world[name].causality == "output" and world[name].type == nav[name].type, name
    assert sum(n.startswith("range_") for n in inputs) == RAYS
    for name in ("v_d", "theta_d"):
        assert nav[name].causality == "output" and nav[name].type == "Real"
    md = read_model_description(str(navigator_path))
    # Direct feedthrough: every output depends on the inputs at the same point.
    assert all(u.dependencies for u in md.outputs)


def test_fmpy_simulate_passes_the_waypoint_reference_through(navigator_path):
    start = {f"range_{i}": MAX_RANGE for i in range(RAYS)}
    result = simulate_fmu(str(navigator_path), start_values=start, stop_time=1.0, step_size=1e-3,
                          output_interval=1e-3, output=["v_d", "theta_d", "steering", "arrived"])
    assert len(result) == 1001
    np.testing.assert_array_equal(result["theta_d"], 0.0)
    np.testing.assert_array_equal(result["v_d"], 0.25)
    assert not result["steering"].any()
    # The goal is the last waypoint (0, 0), where the robot starts: by the master's goal rule
    # (position within the goal's 0.1 m tolerance) it counts as arrived, although the
    # waypoint reference still leads to (4, 0) first.
    assert result["arrived"].all()
