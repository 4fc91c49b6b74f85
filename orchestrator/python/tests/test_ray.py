"""``fopid.ray`` on a local 2-node Ray cluster (two raylets on 127.0.0.1, one CPU each).

Truths: a tuning is a deterministic function of its scenario, seed and budget, so each study
result must equal, bit for bit, a local ``fopid.tune`` of the same run (itself tested equal to
``fopid tune``), whichever node ran it; ``fopid.ray.reproduce`` must write the report that
``fopid reproduce`` (the CLI) writes for the same plan. A worker killed with SIGKILL mid-task
must leave, after Ray's retry, each run exactly once (one summary, one convergence row per
iteration) and equal to the local run; a second study submits nothing. So must a whole node
removed abruptly mid-study: its running task is retried on the other node, from its checkpoint.
"""

from __future__ import annotations

import csv
import json
import os
import pathlib
import signal
import subprocess
import sys
import threading
import time

import pytest

os.environ["RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"] = "0"  # bind the cluster to 127.0.0.1 only
import ray  # noqa: E402
from ray.cluster_utils import Cluster  # noqa: E402

import fopid  # noqa: E402
import fopid.ray as fopid_ray  # noqa: E402

FOPID = os.environ.get("FOPID_BIN", str(pathlib.Path(__file__).resolve().parents[3] / "target/release/fopid"))

SCENARIOS = ["circular", "linear"]
# Seeds whose 48-particle swarms find stable gains in 5 iterations for both controllers.
SEEDS = [0, 4]
SMALL = (48, 5)
# Long enough (about 3 s a task on one CPU) to be killed in the middle.
KILLABLE = (16, 12)
STORE = 80 * 1024 * 1024
# The node-death study: four short linear tunings (two per node before the death).
NODE_KILL_SEEDS = [0, 1, 2, 4]
NODE_KILL = (12, 6)


@pytest.fixture(scope="module")
def cluster():
    c = Cluster(initialize_head=True,
                head_node_args={"num_cpus": 1, "object_store_memory": STORE,
                                "include_dashboard": False})
    c.add_node(num_cpus=1, object_store_memory=STORE)
    c.wait_for_nodes()
    ray.init(address=c.address, log_to_driver=False)
    assert c.address.startswith("127.0.0.1:"), c.address
    assert len([n for n in ray.nodes() if n["Alive"]]) == 2
    yield c
    ray.shutdown()
    c.shutdown()


def local_run(tmp: pathlib.Path, scenario_file: str, seed: int, pid: bool, budget) -> dict:
    out = tmp / f"local-{pathlib.Path(scenario_file).stem}-{seed}-{pid}-{budget[1]}"
    r = fopid.tune(scenario_file, particles=budget[0], iterations=budget[1], seed=seed,
                   pid=pid, threads=2, out=out)
    r["convergence_bytes"] = (out / "convergence.csv").read_bytes()
    return r


def assert_equal_to_local(run: dict, local: dict) -> None:
    assert run["best_cost"] == local["best_cost"], run["dir"]
    assert run["gains"] == local["gains"], run["dir"]
    assert run["ise_v"] == local["summary"]["ise_v"] and run["ise_theta"] == local["summary"]["ise_theta"]
    assert (pathlib.Path(run["dir"]) / "convergence.csv").read_bytes() == local["convergence_bytes"]


def test_study_equals_local_runs_survives_a_killed_worker_and_resumes(cluster, tmp_path):
    out = tmp_path / "study"
    errors = []
    result = {}

    def run_study():
        try:
            result["first"] = fopid_ray.study(SCENARIOS, SEEDS, ("fopid", "pid"), (None,),
                                              KILLABLE, out=out, progress=False)
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    thread = threading.Thread(target=run_study)
    thread.start()
    # Kill the first worker seen past its first checkpoint: the retry must resume from it.
    killed = None
    deadline = time.time() + 120
    while killed is None and time.time() < deadline and thread.is_alive():
        for attempts in out.glob("runs/*/*/*/*/attempts.jsonl"):
            run_dir = attempts.parent
            if (run_dir / "checkpoint.json").exists() and not (run_dir / "summary.json").exists():
                pid = json.loads(attempts.read_text().splitlines()[0])["pid"]
                os.kill(pid, signal.SIGKILL)
                killed = run_dir
                break
        time.sleep(0.05)
    thread.join(timeout=600)
    assert not thread.is_alive(), "the study did not finish"
    assert not errors, errors
    assert killed is not None, "no task was seen running to kill"
    first = result["first"]
    assert first["failed"] == []

    # Every run once, each equal to a local tuning; the killed one ran twice and resumed.
    keys = [(r["scenario"], r["mode"], r["seed"]) for r in first["runs"]]
    assert sorted(keys) == sorted((s, m, seed) for s in SCENARIOS for m in ("fopid", "pid")
                                  for seed in SEEDS)
    for run in first["runs"]:
        d = pathlib.Path(run["dir"])
        assert len(list(d.glob("summary.json"))) == 1
        with (d / "convergence.csv").open(newline="") as f:
            header, *iterations = csv.reader(f)
        assert header[0] == "iteration" and len(iterations) == KILLABLE[1], run["dir"]
        scenario_file = str(out / "scenarios" / f"{run['scenario']}_paper.toml")
        local = local_run(tmp_path, scenario_file, run["seed"], run["mode"] == "pid", KILLABLE)
        assert_equal_to_local(run, local)
        summary = json.loads((d / "summary.json").read_text())
        if d == killed:
            assert run["attempts"] == 2, run
            assert summary["resumed_from_iteration"] >= 1, summary
        else:
            assert run["attempts"] == 1, run
    # Both nodes did work.
    assert len({n for r in first["runs"] for n in r["nodes"]}) == 2

    # Again: nothing to do, nothing rewritten.
    stamps = {p: p.stat().st_mtime_ns for p in out.glob("runs/**/*") if p.is_file()}
    seen = []
    again = fopid_ray.study(SCENARIOS, SEEDS, ("fopid", "pid"), (None,), KILLABLE, out=out,
                            progress=seen.append)
    assert seen[0]["skipped"] == seen[0]["total"] == 8 and seen[-1]["done"] == 0
    assert {p: p.stat().st_mtime_ns for p in out.glob("runs/**/*") if p.is_file()} == stamps
    assert sorted(again["runs"], key=lambda r: r["dir"]) == sorted(first["runs"], key=lambda r: r["dir"])
    assert (out / "study.md").read_text().count("| paper |") == 4  # 2 scenarios × 2 controllers


def test_cluster_evaluations_give_the_local_tuning_bit_for_bit(cluster, tmp_path):
    evaluator = fopid_ray.cluster_evaluator("linear", pid=False, particles_per_task=12)
    remote = fopid.tune("linear", particles=48, iterations=5, seed=4, out=tmp_path / "remote",
                        evaluator=evaluator)
    local = fopid.tune("linear", particles=48, iterations=5, seed=4, out=tmp_path / "local",
                       threads=2)
    assert remote["gains"] == local["gains"] and remote["best_cost"] == local["best_cost"]
    assert (tmp_path / "remote/convergence.csv").read_bytes() == (
        tmp_path / "local/convergence.csv").read_bytes()
    # The whole swarm state (positions, velocities, bests, random-stream positions), to the bit
    # (JSON floats round-trip); the configuration differs only in `threads`.
    remote_checkpoint = json.loads((tmp_path / "remote/checkpoint.json").read_text())
    local_checkpoint = json.loads((tmp_path / "local/checkpoint.json").read_text())
    assert remote_checkpoint["state"] == local_checkpoint["state"]
    assert remote_checkpoint["config"]["threads"] == 0 and local_checkpoint["config"]["threads"] == 2


def test_an_evaluator_that_raises_stops_the_tuning_with_its_exception(tmp_path):
    def broken(points):
        raise ConnectionError("cluster gone")

    with pytest.raises(ConnectionError, match="cluster gone"):
        fopid.tune("linear", particles=4, iterations=3, seed=4, out=tmp_path / "r",
                   evaluator=broken)
    with pytest.raises(fopid.TuningError, match="3 evaluations returned for 4 particles"):
        fopid.tune("linear", particles=4, iterations=3, seed=4,
                   evaluator=lambda points: [("failed", float("inf"), "x")] * 3)


def test_reproduce_on_the_cluster_writes_the_cli_report(cluster, tmp_path):
    ours = fopid_ray.reproduce(tmp_path / "ray", seeds=1, plants=["paper"],
                               experiments=["linear"], budget=SMALL, progress=False)
    subprocess.run([FOPID, "reproduce", "--seeds", "1", "--plants", "paper", "--scenarios",
                    "linear", "--particles", str(SMALL[0]), "--iterations", str(SMALL[1]),
                    "--out", str(tmp_path / "cli")], check=True, capture_output=True,
                   env={**os.environ, "RUST_BACKTRACE": "0"})
    cli = json.loads((tmp_path / "cli/reproduction.json").read_text())

    def comparable(report: dict) -> dict:
        """The report without what names the machine, the directory or the command."""
        def clean(value):
            if isinstance(value, dict):
                return {k: clean(v) for k, v in value.items()
                        if k not in ("wall_seconds", "dir", "command", "out", "plot")}
            if isinstance(value, list):
                return [clean(v) for v in value]
            return value
        return clean(report)

    # The CLI's own door to the cluster: `fopid reproduce --ray` runs `python -m fopid.ray`.
    subprocess.run([FOPID, "reproduce", "--ray", cluster.address, "--python", sys.executable,
                    "--seeds", "1", "--plants", "paper", "--scenarios", "linear", "--particles",
                    str(SMALL[0]), "--iterations", str(SMALL[1]), "--out", str(tmp_path / "cli-ray")],
                   check=True, capture_output=True, env={**os.environ, "RUST_BACKTRACE": "0"})
    via_cli = json.loads((tmp_path / "cli-ray/reproduction.json").read_text())
    assert comparable(ours) == comparable(cli) == comparable(via_cli)
    assert len(ours["runs"]) == 2
    plot = "plots/paper_linear_convergence.svg"
    assert (tmp_path / "ray" / plot).read_bytes() == (tmp_path / "cli" / plot).read_bytes()
    md_ours = (tmp_path / "ray/reproduction.md").read_text().splitlines()
    md_cli = (tmp_path / "cli/reproduction.md").read_text().splitlines()
    # The same table, line for line, but for the command line that asked for it.
    assert [l for l in md_ours if not l.startswith("Command:")] == [
        l for l in md_cli if not l.startswith("Command:")]


def test_study_arguments_are_checked():
    with pytest.raises(ValueError, match="controller 'lqr'"):
        fopid_ray.study(["circular"], 1, ("lqr",), out="/nonexistent/never-written")
    with pytest.raises(ValueError, match="budget"):
        fopid_ray.study(["circular"], 1, budget=(0, 5), out="/nonexistent/never-written")
    with pytest.raises(fopid.ScenarioError, match="no built-in scenario named"):
        fopid_ray.study(["no-such-scenario"], 1, out="/tmp/fopid-never-used")


def ray_worker_pids(pids) -> list:
    """Those of ``pids`` that are still running Ray worker processes: ``default_worker.py``,
    or the title Ray gives a worker while it runs a task (``ray::run_tuning``, ``ray::IDLE``),
    which replaces its command line. A killed process (a zombie, or gone) is not one."""
    alive = []
    for pid in pids:
        try:
            cmdline = pathlib.Path(f"/proc/{pid}/cmdline").read_bytes()
        except OSError:
            continue
        if b"default_worker.py" in cmdline or cmdline.startswith(b"ray::"):
            alive.append(pid)
    return alive


def test_a_node_killed_mid_study_loses_and_repeats_no_run(cluster, tmp_path):
    """The non-head node dies (raylet and its other processes SIGKILLed by
    ``remove_node(allow_graceful=False)``, then its workers) once it has finished a run and
    is in the middle of another: Ray retries that task on the head node, which resumes it from
    its checkpoint; the finished run is kept; every run once, equal to the local one.

    Last in this file: it leaves the module's cluster with its head node alone."""
    (node,) = cluster.worker_nodes
    victim = node.node_id
    out = tmp_path / "study"
    modes = ("fopid",)
    errors, result = [], {}

    def run_study():
        try:
            result["study"] = fopid_ray.study(["linear"], NODE_KILL_SEEDS, modes, (None,),
                                              NODE_KILL, out=out, progress=False)
        except BaseException as e:  # reported by the main thread
            errors.append(e)

    def records(attempts: pathlib.Path) -> list:
        """The attempts recorded so far (a line being appended is not one yet)."""
        found = []
        for line in attempts.read_text().splitlines():
            try:
                found.append(json.loads(line))
            except json.JSONDecodeError:
                pass
        return found

    thread = threading.Thread(target=run_study)
    thread.start()
    killed, at_kill, worker_pids = None, [], set()
    try:
        deadline = time.time() + 120
        while killed is None and time.time() < deadline and thread.is_alive():
            on_victim = {a.parent: records(a) for a in out.glob("runs/*/*/*/*/attempts.jsonl")}
            on_victim = {d: r for d, r in on_victim.items() if r and r[-1]["node"] == victim}
            finished = [d for d in on_victim if (d / "summary.json").exists()]
            running = [d for d in on_victim if (d / "checkpoint.json").exists()
                       and not (d / "summary.json").exists()]
            if finished and running:
                worker_pids = {r["pid"] for rs in on_victim.values() for r in rs
                               if r["node"] == victim}
                cluster.remove_node(node, allow_graceful=False)
                # A machine that dies takes its workers along (they exit with their raylet;
                # any still alive is killed here).
                for pid in ray_worker_pids(worker_pids):
                    os.kill(pid, signal.SIGKILL)
                # SIGKILL lands when the process next runs: wait until none of them does.
                gone = time.time() + 10
                while ray_worker_pids(worker_pids) and time.time() < gone:
                    time.sleep(0.01)
                # A run may finish in the moment between the look and the node's death (on a
                # loaded machine it did): the interrupted runs are those without a summary now
                # that nothing of the dead node can write any more.
                at_kill = running
                interrupted = [d for d in running if not (d / "summary.json").exists()]
                killed = interrupted[0] if interrupted else pathlib.Path()
                break
            time.sleep(0.05)
        thread.join(timeout=300)
    finally:
        if node in cluster.worker_nodes:
            cluster.remove_node(node, allow_graceful=False)
    assert not thread.is_alive(), "the study did not finish"
    assert not errors, errors
    assert killed is not None, "no run was seen on the non-head node to kill it in"
    study = result["study"]
    assert study["failed"] == []
    keys = sorted((r["scenario"], r["mode"], r["seed"]) for r in study["runs"])
    assert keys == sorted(("linear", m, seed) for m in modes for seed in NODE_KILL_SEEDS)
    head = cluster.head_node.node_id
    for run in study["runs"]:
        d = pathlib.Path(run["dir"])
        with (d / "convergence.csv").open(newline="") as f:
            header, *iterations = csv.reader(f)
        assert header[0] == "iteration" and len(iterations) == NODE_KILL[1], run["dir"]
        # Only the killed attempt may have left a temporary file (a SIGKILLed writer cannot
        # delete its own), never a file under a result's name.
        hidden = [p.name for p in d.iterdir() if p.name.startswith(".")]
        assert all(n.startswith(".tmp") for n in hidden) and (d == killed or not hidden), hidden
        scenario_file = str(out / "scenarios" / f"{run['scenario']}_paper.toml")
        assert_equal_to_local(run, local_run(tmp_path, scenario_file, run["seed"], False,
                                             NODE_KILL))
        summary = json.loads((d / "summary.json").read_text())
        if d == killed:
            # Started on the dead node, finished on the head node from its checkpoint.
            assert run["attempts"] == 2 and run["nodes"] == sorted({victim, head}), run
            assert summary["resumed_from_iteration"] >= 1, summary
        elif d in at_kill:
            # Finished on the dead node just before it died: kept as it ran there, or (if its
            # result had not reached the driver yet) run once more to the same numbers.
            assert run["attempts"] in (1, 2) and victim in run["nodes"], run
        else:
            assert run["attempts"] == 1 and summary["resumed_from_iteration"] is None, run
    # The dead node's finished run is in the result as it ran there.
    assert any(r["nodes"] == [victim] for r in study["runs"])
