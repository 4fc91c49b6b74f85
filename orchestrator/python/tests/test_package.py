"""The ``fopid`` Python package against the ``fopid`` command line and fmpy.

Truths: ``fopid simulate`` (the CLI, a separate program over the same library) writes
``summary.json`` and ``trajectory.csv``; the package's numbers must equal them exactly. fmpy
(an independent FMI importer) loads the FMU the package writes. Two simulations in two threads
finish faster than one after the other only if the GIL is released while they run.
"""

from __future__ import annotations

import csv
import json
import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import fopid

FOPID = os.environ.get("FOPID_BIN", str(pathlib.Path(__file__).resolve().parents[3] / "target/release/fopid"))


def cli_run(tmp: pathlib.Path, name: str) -> tuple[dict, dict]:
    out = tmp / "cli"
    subprocess.run([FOPID, "simulate", "--scenario", name, "--out", str(out)], check=True,
                   capture_output=True, env={**os.environ, "RUST_BACKTRACE": "0"})
    summary = json.loads((out / "summary.json").read_text())
    with open(out / "trajectory.csv") as f:
        rows = list(csv.reader(f))
    columns = {h: np.array([float(r[i]) for r in rows[1:]]) for i, h in enumerate(rows[0])}
    return summary, columns


def strip(summary: dict) -> dict:
    """The summary without what names the run's machine and files (wall time, speed, FMU
    path)."""
    return {k: v for k, v in summary.items()
            if k not in ("wall_seconds", "steps_per_second", "controllers")}


def test_simulate_equals_the_cli_to_the_bit(tmp_path):
    ours = fopid.simulate("circular")
    summary, columns = cli_run(tmp_path, "circular")
    assert strip(ours["summary"]) == strip(summary)
    assert ours["summary"]["ise_v"] == summary["ise_v"]
    assert set(ours["trajectory"]) == set(columns)
    for name, values in columns.items():
        assert np.array_equal(ours["trajectory"][name], values), name


def test_in_process_backend_equals_the_fmu(tmp_path):
    a = fopid.simulate("linear", backend="fmu")["summary"]
    b = fopid.simulate("linear", backend="in-process")["summary"]
    assert a["ise_v"] == b["ise_v"] and a["ise_theta"] == b["ise_theta"]


def test_scenarios_and_scenario_fields():
    names = [s["name"] for s in fopid.scenarios()]
    assert names[:5] == ["circular", "linear", "sinusoidal", "bending", "square"]
    s = fopid.Scenario.load("square_obstacles")
    assert (s.plant, s.duration, s.communication_step) == ("rapier", 200.0, 0.001)
    again = fopid.Scenario.from_toml(s.to_toml(), "copy")
    assert again.to_toml() == s.to_toml()


def test_errors_are_exceptions_with_the_library_message(tmp_path):
    with pytest.raises(fopid.ScenarioError, match="no built-in scenario named"):
        fopid.Scenario.load("no-such-scenario")
    with pytest.raises(fopid.ScenarioError, match="plant"):
        fopid.simulate("circular", plant="moon")
    with pytest.raises(fopid.ScenarioError, match="backend"):
        fopid.simulate("circular", backend="gpu")
    bad = tmp_path / "bad.toml"
    bad.write_text("name = 3\n")
    with pytest.raises(fopid.ScenarioError, match="bad.toml"):
        fopid.Scenario.load(str(bad))
    assert issubclass(fopid.SimulationError, fopid.FopidError)


def test_simulation_releases_the_gil():
    def run():
        fopid.simulate("sinusoidal", backend="in-process")

    start = time.perf_counter()
    run()
    run()
    sequential = time.perf_counter() - start
    threads = [threading.Thread(target=run) for _ in range(2)]
    start = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    concurrent = time.perf_counter() - start
    # Two cores: with the GIL held the threads would take as long as the sequential runs.
    assert concurrent < 0.8 * sequential, (concurrent, sequential)


def test_the_packaged_fmu_loads_in_fmpy(tmp_path):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    path = fopid.package_fmu(str(tmp_path))
    assert validate_fmu(str(path)) == []
    result = simulate_fmu(str(path), start_values={"setpoint": 1.0, "Kp": 2.0, "Ki": 0.0,
                                                         "Kd": 0.0}, stop_time=0.01)
    assert np.all(result["u"] == 2.0)  # P only: u = Kp·e with e = 1
