"""The ``fopid`` Python package against the ``fopid`` command line and fmpy.

Truths: ``fopid simulate`` and ``fopid tune`` (the CLI, a separate program over the same
library) write ``summary.json``, ``trajectory.csv``, ``gains.toml`` and ``convergence.csv``;
the package's numbers must equal them exactly. fmpy (an independent FMI importer) loads the
FMU the package writes. Two simulations in two threads finish faster than one after the other
only if the GIL is released while they run. ``FOPID_WHEEL`` (set by the cargo test that builds
it) is installed into a fresh venv, which must then simulate as the CLI does.
"""

from __future__ import annotations

import csv
import json
import os
import pathlib
import subprocess
import sys
import threading
import time

import numpy as np
import pytest

import fopid

FOPID = os.environ.get("FOPID_BIN", str(pathlib.Path(__file__).resolve().parents[3] / "target/release/fopid"))


def cli(*args: str) -> None:
    subprocess.run([FOPID, *args], check=True, capture_output=True,
                   env={**os.environ, "RUST_BACKTRACE": "0"})


def read_csv(path: pathlib.Path) -> dict:
    with open(path) as f:
        rows = list(csv.reader(f))
    return {h: np.array([float(r[i]) if r[i] else np.nan for r in rows[1:]])
            for i, h in enumerate(rows[0])}


def cli_run(tmp: pathlib.Path, name: str) -> tuple[dict, dict]:
    out = tmp / "cli"
    cli("simulate", "--scenario", name, "--out", str(out))
    return json.loads((out / "summary.json").read_text()), read_csv(out / "trajectory.csv")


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


# Stable gains for circular: the paper-scale tuning of docs/tuning.md (velocity Kp, Ki, lambda,
# Kd, mu, then azimuth), rounded.
CIRCULAR_GAINS = [588.2, 410.6, 0.878, 46.0, 0.270, 546.0, 325.7, 1.457, 68.0, 1.429]


def test_simulation_releases_the_gil():
    # While one thread simulates, another runs Python code: impossible with the GIL held.
    done = threading.Event()
    worker = threading.Thread(
        target=lambda: (fopid.simulate("sinusoidal", backend="in-process"), done.set()))
    spins = 0
    worker.start()
    while not done.is_set():
        spins += 1
    worker.join()
    assert spins > 10_000, spins

    # While another thread evaluates the objective (closed-loop runs, no files), this one keeps
    # running: were the GIL held through a call, this thread would stand still for the whole
    # call, once per call. So the time it spends in pauses longer than half the shortest call
    # would be about the calls' total; with the GIL released it is only what the OS takes for
    # other work now and then. (CPU against wall time is a busy machine's to decide: it failed
    # beside a benchmark on this 2-core VM.)
    objective = fopid.Objective("circular")
    assert np.isfinite(objective(CIRCULAR_GAINS))
    calls = []
    evaluated = threading.Event()

    def runs():
        for _ in range(16):
            start = time.perf_counter()
            objective(CIRCULAR_GAINS)
            calls.append(time.perf_counter() - start)
        evaluated.set()

    pauses = []
    worker = threading.Thread(target=runs)
    last = time.perf_counter()
    worker.start()
    while not evaluated.is_set():
        now = time.perf_counter()
        if now - last > 0.005:
            pauses.append(now - last)
        last = now
    worker.join()
    shortest = min(calls)
    stalled = sum(p for p in pauses if p > 0.5 * shortest)
    assert stalled < 0.25 * sum(calls), (stalled, sum(calls), sorted(pauses)[-5:])


def test_the_packaged_fmu_loads_in_fmpy(tmp_path):
    from fmpy import simulate_fmu
    from fmpy.validation import validate_fmu

    path = fopid.package_fmu(str(tmp_path))
    assert validate_fmu(str(path)) == []
    result = simulate_fmu(str(path), start_values={"setpoint": 1.0, "Kp": 2.0, "Ki": 0.0,
                                                         "Kd": 0.0}, stop_time=0.01)
    assert np.all(result["u"] == 2.0)  # P only: u = Kp·e with e = 1


def without_comments(toml: str) -> str:
    """gains.toml without its comment header (which names the run's directory)."""
    return "\n".join(line for line in toml.splitlines() if not line.startswith("#"))


# A budget that finds stable gains on these seeds (most of the default box diverges in the
# 1 ms loop) and runs in about a second.
BUDGET = dict(particles=48, iterations=5)


@pytest.mark.parametrize("pid", [False, True])
def test_tune_gives_the_gains_of_fopid_tune(tmp_path, pid):
    flags = ["--pid"] if pid else []
    cli("tune", "--scenario", "linear", "--particles", "48", "--iterations", "5", "--seed", "4",
        "--out", str(tmp_path / "cli"), *flags)
    seen = []
    ours = fopid.tune("linear", seed=4, pid=pid, out=tmp_path / "py", progress=seen.append,
                      **BUDGET)
    cli_summary = json.loads((tmp_path / "cli/summary.json").read_text())
    assert ours["gains"] == cli_summary["best_position"]
    assert ours["best_cost"] == cli_summary["best_cost"]
    assert ours["summary"]["ise_v"] == cli_summary["ise_v"]
    assert without_comments(ours["gains_toml"]) == without_comments(
        (tmp_path / "cli/gains.toml").read_text())
    assert (tmp_path / "py/convergence.csv").read_bytes() == (
        tmp_path / "cli/convergence.csv").read_bytes()
    cli_convergence = read_csv(tmp_path / "cli/convergence.csv")
    for name, values in cli_convergence.items():
        assert np.array_equal(ours["convergence"][name], values, equal_nan=True), name
    # One progress call per iteration, in order, ending at the run's best.
    assert [p["iteration"] for p in seen] == [1, 2, 3, 4, 5]
    assert seen[-1]["best"] == ours["best_cost"] and seen[-1]["evaluations"] == 240
    if pid:
        assert ours["gains"]["lambda_v"] == ours["gains"]["mu_theta"] == 1.0


def test_objective_is_the_cost_tune_minimises():
    tuned = fopid.tune("circular", seed=0, **BUDGET)
    objective = fopid.Objective("circular")
    x = [tuned["gains"][n] for n in objective.names]
    assert objective(x) == tuned["best_cost"]
    status, cost, detail, infeasibility = objective.evaluate(x)
    assert (status, cost, detail, infeasibility) == ("completed", tuned["best_cost"], None, 0.0)
    assert objective.penalised(x) == tuned["best_cost"]
    # With a bound below the cost the run stops early: the PSO's exact pruning.
    status, partial, saved, _ = objective.evaluate(x, prune_above=tuned["best_cost"] / 2)
    assert status == "pruned" and partial > tuned["best_cost"] / 2 and saved > 0
    costs = objective.costs(np.array([x, x]), threads=2)
    assert costs.tolist() == [tuned["best_cost"]] * 2
    pid = fopid.Objective("circular", pid=True)
    assert pid.fixed == [None, None, 1.0, None, 1.0, None, None, 1.0, None, 1.0]
    assert pid.position([1, 2, 3, 4, 5, 6]) == [1, 2, 1.0, 3, 1.0, 4, 5, 1.0, 6, 1.0]


def test_a_divergence_is_graded_by_how_early_it_crossed_its_limit():
    # The paper's Table 2 gains diverge in the 1 ms loop within 2-3 ms (docs/scenarios.md,
    # from the master's detection step): the infeasibility 2 - t*/T of the interpolated
    # crossing t* must put t* there, and a larger velocity Kp (a faster-growing instability)
    # must cross earlier. The penalised scalar is PENALTY (1 + s/(1 + s)).
    objective = fopid.Objective("circular")
    table2 = dict(kp_v=5789, ki_v=150, lambda_v=0.87, kd_v=56, mu_v=0.9, kp_theta=322.3,
                  ki_theta=583, lambda_theta=1.135, kd_theta=0.0001, mu_theta=0.8)
    x = [table2[n] for n in objective.names]
    status, cost, reason, s = objective.evaluate(x)
    assert status == "failed" and cost == float("inf") and "diverged" in reason
    crossing = (2 - s) * 60.0
    assert 0.002 <= crossing <= 0.003, crossing
    assert objective.penalised(x) == objective.PENALTY * (1 + s / (1 + s))
    faster = [9000.0 if n == "kp_v" else table2[n] for n in objective.names]
    assert objective.evaluate(faster)[3] > s


def test_objective_minimises_the_scenarios_pso_cost(tmp_path):
    # A scenario whose [pso] names another cost (ITAE with an effort weight): the CLI's tune
    # reports that cost as its best, and the Objective of the same file gives it back.
    circular = pathlib.Path(__file__).resolve().parents[2] / "scenarios" / "circular.toml"
    scenario = tmp_path / "itae.toml"
    scenario.write_text(circular.read_text() + '\n[pso]\ncost = "itae"\neffort_weight = 1e-6\n')
    cli("tune", "--scenario", str(scenario), "--particles", "48", "--iterations", "5",
        "--seed", "0", "--out", str(tmp_path / "cli"))
    summary = json.loads((tmp_path / "cli/summary.json").read_text())
    objective = fopid.Objective(str(scenario))
    x = [summary["best_position"][n] for n in objective.names]
    assert objective(x) == summary["best_cost"] == summary["cost"]["total"]
    assert objective(x) != summary["ise_v"] + summary["ise_theta"]
    assert fopid.Objective("circular")(x) != objective(x)


def test_a_raising_progress_callback_stops_the_run_and_resume_finishes_it(tmp_path):
    class Stop(Exception):
        pass

    def stop_after_two(info):
        if info["iteration"] == 2:
            raise Stop("enough")

    with pytest.raises(Stop, match="enough"):
        fopid.tune("linear", seed=4, out=tmp_path / "run", progress=stop_after_two, **BUDGET)
    assert json.loads((tmp_path / "run/checkpoint.json").read_text())["state"]["iteration"] == 2
    resumed = fopid.tune("linear", seed=4, out=tmp_path / "run", resume=True, **BUDGET)
    whole = fopid.tune("linear", seed=4, **BUDGET)
    assert resumed["gains"] == whole["gains"] and resumed["best_cost"] == whole["best_cost"]


def test_tuning_errors_are_exceptions_with_the_library_message(tmp_path):
    with pytest.raises(fopid.TuningError, match="every evaluation failed"):
        fopid.tune("circular", particles=4, iterations=2, seed=0)
    with pytest.raises(fopid.TuningError, match="particles"):
        fopid.tune("circular", particles=0, iterations=2)
    with pytest.raises(fopid.TuningError, match="checkpoint"):
        fopid.tune("circular", particles=4, iterations=2, resume=True, out=tmp_path / "none")
    with pytest.raises(fopid.TuningError, match="method"):
        fopid.tune("circular", method=99)
    with pytest.raises(fopid.TuningError, match="10 coordinates"):
        fopid.Objective("circular")([1.0, 2.0])
    with pytest.raises(fopid.ScenarioError, match="no built-in scenario named"):
        fopid.tune("no-such-scenario")


def test_the_wheel_installs_into_a_fresh_venv_and_simulates_as_the_cli(tmp_path):
    wheel = os.environ.get("FOPID_WHEEL")
    assert wheel, "FOPID_WHEEL names the wheel under test (set by tests/tests/python_package.rs)"
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin/python"
    numpy_pin = f"numpy=={np.__version__}"
    subprocess.run([str(python), "-m", "pip", "install", "--quiet", "--disable-pip-version-check",
                    wheel, numpy_pin], check=True)
    script = ("import json, fopid; r = fopid.simulate('circular'); "
              "print(json.dumps({'summary': r['summary'], "
              "'x': r['trajectory']['x'].tolist()}))")
    out = subprocess.run([str(python), "-c", script], check=True, capture_output=True,
                         text=True, cwd=tmp_path).stdout
    fresh = json.loads(out)
    summary, columns = cli_run(tmp_path, "circular")
    assert strip(fresh["summary"]) == strip(summary)
    assert np.array_equal(np.array(fresh["x"]), columns["x"])
