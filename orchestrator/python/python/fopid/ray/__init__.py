"""Tuning studies on a Ray cluster (``pip install fopid[ray]``).

- :func:`study` -- the general grid: scenarios x seeds x controllers (FOPID, PID) x plants,
  each tuning one Ray task;
- :func:`reproduce` -- the paper's five experiments, the same plan and the same report
  (``reproduction.md`` / ``reproduction.json``) as ``fopid reproduce``;
- :func:`cluster_evaluator` -- one tuning's PSO evaluations spread over the cluster (each
  iteration's particles become Ray tasks), for very long evaluations.

Connect first: ``ray.init(address=...)`` is yours to call (``ray.init()`` alone starts a
local cluster). Every function here takes what it needs from the running cluster.

Guarantees (tested on a 2-node cluster):

- **Persisted per task.** Each tuning writes into its own run directory
  ``OUT/runs/PLANT/SCENARIO/MODE/seedS/`` (``checkpoint.json`` after every iteration,
  ``convergence.csv``, ``gains.toml``, ``summary.json`` last, each atomically), so ``OUT``
  must be a path every node sees (a shared file system).
- **Resumable.** A run with a ``summary.json`` is done: a second call submits nothing for
  it. A run with only a checkpoint continues from it.
- **Retried without loss or duplication.** A worker killed mid-task, or its whole node, is
  retried by Ray (``max_retries``) on a node still alive; the retry continues from the last
  checkpoint, and a task that finds its summary already written returns it. Each run has one
  result.
- **Node-independent.** A tuning's result is a deterministic function of its scenario, seed
  and budget (the PSO's random streams are per particle, its reductions sequential), so it
  is bit-identical to a local ``fopid.tune`` / ``fopid tune`` whichever node ran it.

Each attempt appends ``{"node", "host", "pid", "started"}`` to the run's ``attempts.jsonl``:
that is how the progress line counts running tasks, and a record of who ran what.
"""

from __future__ import annotations

import json
import math
import os
import pathlib
import socket
import statistics
import sys
import time
from typing import Callable, Iterable, Optional, Sequence, Union

import fopid

try:
    import ray
except ImportError as e:  # pragma: no cover - depends on the install
    raise ImportError("fopid.ray needs Ray: pip install 'fopid[ray]'") from e

__all__ = ["study", "reproduce", "cluster_evaluator", "run_tuning", "StudyResult"]

#: Modes: the controller tuned and whether it is the integer-order PID (lambda = mu = 1).
CONTROLLERS = {"fopid": False, "pid": True}

#: Ray retries of a task whose worker died (the retry resumes from the checkpoint).
DEFAULT_MAX_RETRIES = 3

StudyResult = dict


def _write_atomic(path: pathlib.Path, text: str) -> None:
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp")
    with open(tmp, "w") as f:
        f.write(text)
        f.flush()
        os.fsync(f.fileno())
    os.replace(tmp, path)


def _node_id() -> str:
    try:
        return ray.get_runtime_context().get_node_id()
    except Exception:  # not inside Ray
        return "local"


def _result_of(spec: dict) -> dict:
    """The finished run of ``spec``, read back from its directory."""
    d = pathlib.Path(spec["dir"])
    summary = json.loads((d / "summary.json").read_text())
    attempts = [json.loads(line) for line in (d / "attempts.jsonl").read_text().splitlines()
                if line.strip()] if (d / "attempts.jsonl").exists() else []
    return {
        "plant": spec["plant_label"],
        "scenario": spec["label"],
        "mode": spec["mode"],
        "seed": spec["seed"],
        "best_cost": summary["best_cost"],
        "ise_v": summary["ise_v"],
        "ise_theta": summary["ise_theta"],
        "gains": summary["best_position"],
        "evaluations": summary["evaluations"],
        "wall_seconds": summary["wall_seconds"],
        "attempts": len(attempts),
        "nodes": sorted({a["node"] for a in attempts}),
        "dir": str(d),
    }


def run_tuning(spec: dict, evaluate_on_cluster: bool = False) -> dict:
    """One tuning of a study into ``spec["dir"]``: what each Ray task runs.

    Idempotent: a finished run (``summary.json`` present) is returned as it is; a killed one
    (only ``checkpoint.json``) is resumed. ``spec``: ``scenario_file``, ``particles``,
    ``iterations``, ``seed``, ``pid``, ``plant`` (None: the scenario's), ``threads``,
    ``method`` (None: the scenario's), ``dir``, and the labels ``label``, ``plant_label``,
    ``mode``, ``seed``.
    """
    d = pathlib.Path(spec["dir"])
    if (d / "summary.json").exists():
        return _result_of(spec)
    d.mkdir(parents=True, exist_ok=True)
    attempt = {"node": _node_id(), "host": socket.gethostname(), "pid": os.getpid(),
               "started": time.time()}
    with open(d / "attempts.jsonl", "a") as f:
        f.write(json.dumps(attempt) + "\n")
        f.flush()
        os.fsync(f.fileno())
    evaluator = None
    if evaluate_on_cluster:
        evaluator = cluster_evaluator(spec["scenario_file"], plant=spec.get("plant"),
                                      pid=spec["pid"], method=spec.get("method"))
    fopid.tune(spec["scenario_file"], particles=spec["particles"],
               iterations=spec["iterations"], seed=spec["seed"], threads=spec["threads"],
               pid=spec["pid"], plant=spec.get("plant"), method=spec.get("method"),
               out=d, resume=(d / "checkpoint.json").exists(), evaluator=evaluator)
    return _result_of(spec)


# --- evaluations of one tuning on the cluster -----------------------------------------------

_OBJECTIVES: dict = {}


def _objective(key: tuple) -> "fopid.Objective":
    """The worker's cached objective for ``(scenario_toml, origin, plant, pid, method)``."""
    objective = _OBJECTIVES.get(key)
    if objective is None:
        text, origin, plant, pid, method = key
        objective = fopid.Objective(fopid.Scenario.from_toml(text, origin), plant=plant,
                                    pid=pid, method=method)
        _OBJECTIVES[key] = objective
    return objective


@ray.remote(num_cpus=1)
def _evaluate_chunk(key: tuple, points: list) -> list:
    objective = _objective(key)
    return [tuple(objective.evaluate(x, bound)) for x, bound in points]


def cluster_evaluator(scenario: Union["fopid.Scenario", str], plant: Optional[str] = None,
                      pid: bool = False, method: Optional[int] = None,
                      particles_per_task: int = 1) -> Callable[[list], list]:
    """An ``evaluator`` for :func:`fopid.tune`: each PSO iteration's particles become Ray
    tasks (``particles_per_task`` per task), each an ``Objective.evaluate`` on the worker.

    Bit-reproducible: an evaluation depends only on its position and bound, and the swarm
    updates run on the caller in particle order, so the tuning equals a local one exactly.
    Pass the same ``scenario``, ``plant``, ``pid`` and ``method`` as to ``fopid.tune``.
    """
    if particles_per_task < 1:
        raise ValueError(f"particles_per_task must be >= 1, not {particles_per_task}")
    if isinstance(scenario, str):
        origin, scenario = scenario, fopid.Scenario.load(scenario)
    else:
        origin = scenario.name
    key = (scenario.to_toml(), origin, plant, pid, method)
    key_ref = ray.put(key)

    def evaluate(points: list) -> list:
        chunks = [points[i:i + particles_per_task]
                  for i in range(0, len(points), particles_per_task)]
        results = ray.get([_evaluate_chunk.remote(key_ref, c) for c in chunks])
        return [e for chunk in results for e in chunk]

    return evaluate


# --- studies -----------------------------------------------------------------------------------

class _Progress:
    """``done/total, running, waiting, elapsed, ETA`` of a study, printed or passed on."""

    def __init__(self, total: int, skipped: int, slots: int,
                 report: Union[bool, Callable[[dict], None]]):
        self.total, self.skipped, self.slots, self.report = total, skipped, max(1, slots), report
        self.start = time.time()
        self.durations: list = []
        self.last_print = 0.0

    def update(self, in_flight: Sequence[dict], done: int, failed: int, force: bool = False):
        running = sum(1 for s in in_flight
                      if (pathlib.Path(s["dir"]) / "attempts.jsonl").exists())
        remaining = len(in_flight)
        elapsed = time.time() - self.start
        per_task = statistics.median(self.durations) if self.durations else None
        eta = None if per_task is None else per_task * math.ceil(remaining / self.slots)
        info = {"total": self.total, "skipped": self.skipped, "done": done, "failed": failed,
                "running": running, "waiting": remaining - running, "elapsed": elapsed,
                "eta": eta}
        if callable(self.report):
            self.report(info)
        elif self.report and (force or time.time() - self.last_print >= 2.0):
            self.last_print = time.time()
            eta_text = "?" if eta is None else f"{eta:.0f} s"
            print(f"[fopid.ray] {self.skipped + done}/{self.total} done ({self.skipped} earlier), "
                  f"{running} running, {remaining - running} waiting, {failed} failed, "
                  f"{elapsed:.0f} s elapsed, ETA {eta_text}", file=sys.stderr, flush=True)
        return info


def _run_specs(specs: list, threads: int, max_retries: int, evaluate_on_cluster: bool,
               progress, on_finished: Callable[[list, list], None]) -> tuple:
    """Submit every unfinished spec as a Ray task; ``on_finished(results, failures)`` after
    each task; returns (results, failures), the earlier finished runs included."""
    todo = [s for s in specs if not (pathlib.Path(s["dir"]) / "summary.json").exists()]
    finished = [_result_of(s) for s in specs
                if (pathlib.Path(s["dir"]) / "summary.json").exists()]
    cpus = 0 if evaluate_on_cluster else max(1, threads)
    task = ray.remote(num_cpus=cpus, max_retries=max_retries)(run_tuning)
    slots = int(ray.cluster_resources().get("CPU", 1) // max(1, cpus or 1))
    meter = _Progress(len(specs), len(finished), slots, progress)
    pending = {task.remote(s, evaluate_on_cluster): s for s in todo}
    results, failures = list(finished), []
    meter.update(list(pending.values()), 0, 0, force=True)
    while pending:
        ready, _ = ray.wait(list(pending), num_returns=1, timeout=2.0)
        for ref in ready:
            spec = pending.pop(ref)
            try:
                result = ray.get(ref)
            except Exception as e:  # a task error (not a worker death, which Ray retries)
                failures.append({"plant": spec["plant_label"], "scenario": spec["label"],
                                 "mode": spec["mode"], "seed": spec["seed"],
                                 "dir": spec["dir"], "error": str(e).strip().splitlines()[-1]})
                continue
            meter.durations.append(result["wall_seconds"])
            results.append(result)
            on_finished(results, failures)
        meter.update(list(pending.values()), len(results) - len(finished),
                     len(failures), force=bool(ready))
    return results, failures


def _budget(budget) -> tuple:
    particles, iterations = budget
    if particles < 1 or iterations < 1:
        raise ValueError(f"budget must be (particles >= 1, iterations >= 1), not {budget}")
    return int(particles), int(iterations)


def _cells(results: list) -> list:
    groups: dict = {}
    for r in results:
        groups.setdefault((r["plant"], r["scenario"], r["mode"]), []).append(r["best_cost"])
    return [{"plant": p, "scenario": s, "mode": m, "n": len(v), "median": statistics.median(v),
             "min": min(v), "max": max(v)} for (p, s, m), v in sorted(groups.items())]


def _write_study_report(out: pathlib.Path, plan: dict, results: list, failures: list) -> None:
    results = sorted(results, key=lambda r: (r["plant"], r["scenario"], r["mode"], r["seed"]))
    cells = _cells(results)
    _write_atomic(out / "study.json", json.dumps(
        {"plan": plan, "runs": results, "failed": failures, "cells": cells}, indent=2) + "\n")
    lines = ["# Tuning study", "",
             f"Budget per tuning: {plan['particles']} particles x {plan['iterations']} "
             f"iterations; seeds {plan['seeds']}; cost ISE_v + ISE_theta (eq. 27-28). "
             f"Cells: median [min - max] of the best cost over the finished seeds.", "",
             "| plant | scenario | controller | n | best cost |", "|---|---|---|---|---|"]
    for c in cells:
        lines.append(f"| {c['plant']} | {c['scenario']} | {c['mode'].upper()} | {c['n']} | "
                     f"{c['median']:.4e} [{c['min']:.4e} - {c['max']:.4e}] |")
    if failures:
        lines += ["", "Failed tunings (rerun the study to retry them):", ""]
        lines += [f"- {f['plant']} {f['scenario']} {f['mode']} seed {f['seed']}: {f['error']}"
                  for f in failures]
    _write_atomic(out / "study.md", "\n".join(lines) + "\n")


def study(scenarios: Iterable[str], seeds: Union[int, Iterable[int]],
          controllers: Iterable[str] = ("fopid", "pid"),
          plants: Iterable[Optional[str]] = (None,), budget: tuple = (40, 60), *,
          out: Union[str, os.PathLike], threads: int = 1, method: Optional[int] = None,
          max_retries: int = DEFAULT_MAX_RETRIES, evaluate_on_cluster: bool = False,
          progress: Union[bool, Callable[[dict], None]] = True) -> StudyResult:
    """Tune every (plant, scenario, controller, seed) of the grid, each as one Ray task.

    ``scenarios``: built-in names or TOML paths (copied to ``OUT/scenarios/``, which the
    tasks read). ``seeds``: a count N (seeds 0..N-1) or the seeds. ``controllers``:
    ``"fopid"`` and/or ``"pid"``. ``plants``: ``"paper"``, ``"rapier"``, or None for each
    scenario's own. ``budget``: (particles, iterations) per tuning (paper Table 1: 40 x 60).
    ``threads``: CPUs per task (the task's evaluation threads). ``evaluate_on_cluster``: each
    tuning's evaluations become tasks too (:func:`cluster_evaluator`).

    Writes ``OUT/study.json`` (every run, failures, medians) and ``OUT/study.md`` after each
    finished tuning; returns the same dict as ``study.json``.
    """
    out = pathlib.Path(out).resolve()
    particles, iterations = _budget(budget)
    seeds = list(range(seeds)) if isinstance(seeds, int) else [int(s) for s in seeds]
    controllers, plants, scenarios = list(controllers), list(plants), list(scenarios)
    for c in controllers:
        if c not in CONTROLLERS:
            raise ValueError(f"controller {c!r} is not 'fopid' or 'pid'")
    if not (seeds and controllers and plants and scenarios):
        raise ValueError("a study needs at least one scenario, seed, controller and plant")
    loaded_scenarios = [fopid.Scenario.load(s) for s in scenarios]
    for plant in plants:
        if plant not in (None, "paper", "rapier"):
            raise ValueError(f"plant {plant!r} is not 'paper', 'rapier' or None")
    (out / "scenarios").mkdir(parents=True, exist_ok=True)
    specs = []
    for plant in plants:
        for loaded in loaded_scenarios:
            plant_label = plant or loaded.plant
            file = out / "scenarios" / f"{loaded.name}_{plant_label}.toml"
            text = loaded.to_toml()
            if not file.exists() or file.read_text() != text:
                _write_atomic(file, text)
            for seed in seeds:
                for mode in controllers:
                    specs.append({
                        "scenario_file": str(file), "label": loaded.name,
                        "plant": plant, "plant_label": plant_label, "mode": mode,
                        "pid": CONTROLLERS[mode], "seed": seed, "particles": particles,
                        "iterations": iterations, "threads": threads, "method": method,
                        "dir": str(out / "runs" / plant_label / loaded.name / mode
                                   / f"seed{seed}"),
                    })
    plan = {"scenarios": scenarios, "seeds": seeds, "controllers": controllers,
            "plants": [p or "scenario's own" for p in plants], "particles": particles,
            "iterations": iterations, "threads": threads, "method": method}
    results, failures = _run_specs(
        specs, threads, max_retries, evaluate_on_cluster, progress,
        lambda results, failures: _write_study_report(out, plan, results, failures))
    _write_study_report(out, plan, results, failures)
    return json.loads((out / "study.json").read_text())


def reproduce(out: Union[str, os.PathLike], seeds: int = 5,
              plants: Iterable[str] = ("paper", "rapier"), experiments: Optional[Iterable[str]] = None,
              budget: tuple = (40, 60), *, threads: int = 1,
              max_retries: int = DEFAULT_MAX_RETRIES,
              progress: Union[bool, Callable[[dict], None]] = True,
              command: Optional[str] = None) -> dict:
    """The paper's five experiments on the cluster: ``fopid reproduce``'s plan (plants x
    experiments x seeds x {FOPID, PID}), its run directories and its report
    (``OUT/reproduction.md``, ``OUT/reproduction.json``, rewritten after each finished tuning).

    Returns ``reproduction.json`` as a dict.
    """
    out = pathlib.Path(out).resolve()
    particles, iterations = _budget(budget)
    plan = fopid.Reproduction(
        str(out), seeds=seeds, plants=list(plants),
        experiments=None if experiments is None else list(experiments),
        particles=particles, iterations=iterations, threads=threads,
        command=command or f"fopid.ray.reproduce(seeds={seeds}, plants={list(plants)}, "
                           f"budget=({particles}, {iterations}))")
    tunings = plan.prepare()
    specs = [{
        "scenario_file": t["scenario_file"], "label": t["scenario"], "plant": None,
        "plant_label": t["plant"], "mode": t["mode"], "pid": t["pid"], "seed": t["seed"],
        "particles": t["particles"], "iterations": t["iterations"], "threads": threads,
        "method": None, "dir": t["dir"],
    } for t in tunings]
    _run_specs(specs, threads, max_retries, False, progress, lambda *_: plan.write_report())
    plan.write_report()
    return json.loads((out / "reproduction.json").read_text())
