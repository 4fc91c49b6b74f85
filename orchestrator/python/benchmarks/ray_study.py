"""Benchmark of ``fopid.ray`` on this machine: study speedup with 1 vs 2 worker processes,
per-task overhead and bytes moved, and one tuning's evaluations as Ray tasks against rayon.

    python orchestrator/python/benchmarks/ray_study.py --out RESULTS_DIR [--budget 40 60]

Needs the fopid wheel and Ray installed (``pip install fopid[ray]``). Run it on an idle
machine: it times wall clocks. Writes ``RESULTS_DIR/ray_study.json`` and prints a summary.

What it measures:

1. **Study speedup.** The same study (the paper's five experiments x seeds 0, 1 x FOPID, PID:
   20 tunings of ``--budget`` particles x iterations, one thread each, paper plant) on a local Ray cluster
   started with 1 CPU, then with 2 CPUs (one worker process per CPU), each into a fresh
   directory. Speedup = wall(1) / wall(2).
2. **Per-task overhead.** wall(1 CPU) minus the sum of the tunings' own wall times (each
   tuning's ``summary.json``), per task; and the round trip of an empty Ray task (median of
   200).
3. **Bytes moved per task.** The pickled task argument (the run's spec) and return value (its
   result record), and the bytes the run writes to the shared results directory.
4. **The machine's own scaling, without Ray.** One tuning (``square``, seed 0, one thread)
   alone, then two copies at once in two plain processes: how much one core's throughput drops
   when both cores work, the bound any 2-process speedup here is held to.
5. **Evaluations on the cluster.** One tuning (``circular``, seed 0) with rayon on 2 threads
   against :func:`fopid.ray.cluster_evaluator` on a 2-CPU local cluster (1 and 20 particles per
   task); the results are checked to be bit-identical.
"""

from __future__ import annotations

import argparse
import json
import os
import pathlib
import pickle
import shutil
import statistics
import time

import ray

import fopid
import fopid.ray as fopid_ray

SCENARIOS = ["circular", "linear", "sinusoidal", "bending", "square"]
SEEDS = [0, 1]


def study_run(out: pathlib.Path, cpus: int, budget) -> dict:
    if out.exists():
        shutil.rmtree(out)
    ray.init(num_cpus=cpus, include_dashboard=False, log_to_driver=False)
    try:
        start = time.perf_counter()
        result = fopid_ray.study(SCENARIOS, SEEDS, ("fopid", "pid"), (None,), budget, out=out,
                                 progress=False)
        wall = time.perf_counter() - start
        roundtrips = []
        if cpus == 1:
            noop = ray.remote(num_cpus=1)(lambda: None)
            ray.get(noop.remote())
            for _ in range(200):
                t = time.perf_counter()
                ray.get(noop.remote())
                roundtrips.append(time.perf_counter() - t)
    finally:
        ray.shutdown()
    assert not result["failed"], result["failed"]
    return {"cpus": cpus, "wall": wall, "runs": result["runs"],
            "tuning_seconds": sum(r["wall_seconds"] for r in result["runs"]),
            "empty_task_roundtrip_ms": statistics.median(roundtrips) * 1e3 if roundtrips else None}


def bytes_per_task(out: pathlib.Path, budget) -> dict:
    runs = json.loads((out / "study.json").read_text())["runs"]
    spec_sizes, result_sizes, file_sizes = [], [], []
    for r in runs:
        spec = {"scenario_file": str(out / "scenarios" / f"{r['scenario']}_paper.toml"),
                "label": r["scenario"], "plant": None, "plant_label": "paper",
                "mode": r["mode"], "pid": r["mode"] == "pid", "seed": r["seed"],
                "particles": budget[0], "iterations": budget[1], "threads": 1, "method": None,
                "dir": r["dir"]}
        spec_sizes.append(len(pickle.dumps(spec)))
        result_sizes.append(len(pickle.dumps(r)))
        file_sizes.append(sum(p.stat().st_size for p in pathlib.Path(r["dir"]).iterdir()))
    return {"argument_bytes": statistics.median(spec_sizes),
            "result_bytes": statistics.median(result_sizes),
            "files_bytes": statistics.median(file_sizes)}


def evaluations(out: pathlib.Path, budget) -> dict:
    particles, iterations = budget
    t = time.perf_counter()
    local = fopid.tune("circular", particles=particles, iterations=iterations, seed=0, threads=2)
    rayon_wall = time.perf_counter() - t
    rows = {"rayon_2_threads": rayon_wall}
    ray.init(num_cpus=2, include_dashboard=False, log_to_driver=False)
    try:
        for per_task in (1, 20):
            evaluator = fopid_ray.cluster_evaluator("circular", particles_per_task=per_task)
            evaluator([])  # ship the objective once before timing
            t = time.perf_counter()
            remote = fopid.tune("circular", particles=particles, iterations=iterations, seed=0,
                                evaluator=evaluator)
            rows[f"ray_{per_task}_particles_per_task"] = time.perf_counter() - t
            assert remote["gains"] == local["gains"] and remote["best_cost"] == local["best_cost"]
    finally:
        ray.shutdown()
    return rows


def _one_tuning(_: int) -> float:
    fopid.tune("square", seed=0, threads=1)
    start = time.perf_counter()
    fopid.tune("square", seed=0, threads=1)
    return time.perf_counter() - start


def machine_scaling() -> dict:
    import multiprocessing
    context = multiprocessing.get_context("spawn")
    with context.Pool(1) as pool:
        alone = pool.map(_one_tuning, [0])[0]
    with context.Pool(2) as pool:
        both = pool.map(_one_tuning, [0, 1])
    return {"alone_seconds": alone, "two_at_once_seconds": both,
            "slowdown_two_at_once": statistics.mean(both) / alone,
            "speedup_bound": 2 * alone / max(both)}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", required=True, type=pathlib.Path, help="results directory")
    parser.add_argument("--budget", nargs=2, type=int, default=[40, 60],
                        metavar=("PARTICLES", "ITERATIONS"), help="per tuning (default 40 60)")
    args = parser.parse_args()
    out = args.out.resolve()
    out.mkdir(parents=True, exist_ok=True)
    budget = tuple(args.budget)
    load_at_start = os.getloadavg()
    scaling = machine_scaling()
    one = study_run(out / "study-1cpu", 1, budget)
    two = study_run(out / "study-2cpu", 2, budget)
    for a, b in zip(sorted(one["runs"], key=lambda r: r["dir"][-30:]),
                    sorted(two["runs"], key=lambda r: r["dir"][-30:])):
        assert a["gains"] == b["gains"] and a["best_cost"] == b["best_cost"]
    tasks = len(one["runs"])
    report = {
        "budget": budget, "tasks": tasks, "load_average_at_start": load_at_start,
        "wall_1_cpu": one["wall"], "wall_2_cpus": two["wall"],
        "speedup": one["wall"] / two["wall"],
        "machine_scaling_without_ray": scaling,
        "tuning_seconds_sum_1_cpu": one["tuning_seconds"],
        "tuning_seconds_sum_2_cpus": two["tuning_seconds"],
        "overhead_per_task_ms": (one["wall"] - one["tuning_seconds"]) / tasks * 1e3,
        "empty_task_roundtrip_ms": one["empty_task_roundtrip_ms"],
        "bytes": bytes_per_task(out / "study-1cpu", budget),
        "evaluations_on_the_cluster_wall": evaluations(out, budget),
    }
    (out / "ray_study.json").write_text(json.dumps(report, indent=2) + "\n")
    print(json.dumps(report, indent=2))


if __name__ == "__main__":
    main()
