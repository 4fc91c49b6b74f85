#!/usr/bin/env python3
"""Compare the paper's PSO tuner with optuna (TPE, CMA-ES) and pyswarms at the same budget.

What is compared
----------------
On each of the paper's five experiments (``circular``, ``linear``, ``sinusoidal``,
``bending``, ``square``; the scenario's own plant, the paper plant by default) every tuner
minimises the same cost, ``fopid.Objective(experiment)`` = ISE_v + ISE_theta (eq. 27-28) of one
closed-loop run, over the same ten coordinates and bounds (the defaults of ``fopid tune``), with
the same budget of cost evaluations per run (``--particles`` x ``--iterations``, 40 x 60 = 2400
by default, paper Table 1):

``pso``       the default tuner, ``fopid.tune`` with every default: its swarm
              (``fopid.DEFAULT_PARTICLES`` x ``fopid.DEFAULT_ITERATIONS`` = 80 x 30, the
              same 2400 evaluations; the study refuses another budget for it), Table 1's
              coefficients (c1 = 1.0, c2 = 1.3, inertia 0.9 -> 0.3), velocity clamp 0.5 of each
              range, exact pruning, the ``clamp`` boundary, failed particles ranked by
              infeasibility (Deb's rule); one thread. Its evaluations go through the
              ``evaluator`` hook so that every one is recorded in order (the result is
              bit-identical to a plain ``fopid.tune``; checked). A pruned evaluation stopped
              once its partial ISE exceeded the particle's own best (>= the swarm's best), so
              it cannot lower the best-so-far.
``pso-periodic`` the paper's PSO: Table 1's swarm (``--particles`` x ``--iterations``, 40 x
              60) with ``[pso] boundary = "periodic"``, the paper's rule (a particle leaving the
              box re-enters at the opposite face): the best gains lie on the box's faces
              (azimuth Kp at its upper bound 1000, for example), which it cannot hold.
``pso-clamp`` Table 1's swarm (40 x 60) with the ``clamp`` boundary: the default tuner of the
              second study, before the default swarm became 80 x 30.
``tpe``       ``optuna.samplers.TPESampler(seed=seed)``, optuna's defaults (multivariate TPE
              for one objective, 10 random start-up trials), 2400 trials.
``cmaes``     ``optuna.samplers.CmaEsSampler(seed=seed)``, optuna's defaults (mean at the box
              centre, sigma0 = 1/6 of the [0, 1]-normalised box, population 10, no restarts),
              2400 trials.
``cmaes-warm`` not a default of any library, added because ``cmaes`` starts at the divergent
              centre of the box and, in 3 seeds of 5, never finds a stable point: optuna's ``RandomSampler(seed)``
              for the first 10 % of the budget (240 trials), then
              ``CmaEsSampler(seed=seed, x0=best random point)`` (otherwise defaults) for the
              rest, in the same study.
``pyswarms``  ``pyswarms.single.GlobalBestPSO`` with the paper's swarm (40 x 60, c1 = 1.0,
              c2 = 1.3, w = 0.3 + 0.6 (T - i)/T through a replaced options handler as in
              benches/pyswarms_compare.py, periodic boundary, velocity clamp +-0.5, pyswarms'
              initial velocities U[-0.5, 0.5)) on the box normalised to [0, 1]^10 (so the clamp
              is 0.5 of each range, as in the paper's PSO); seeded through
              ``numpy.random.seed(seed)`` (pyswarms draws from numpy's global generator).
``random``    ``optuna.samplers.RandomSampler(seed=seed)``: uniform random search, the baseline.

A run that diverges or fails has cost +inf. ``fopid.tune`` handles that itself (Deb's rule on
the evaluations' infeasibility); optuna is given ``Objective.penalised(x)``: the cost when the
run completes, else ``PENALTY (1 + s/(1 + s))`` for its infeasibility s (for a divergence
2 - t*/T: how early it diverged), graded, in (1e12, 2e12]. ``--flat-penalty`` gives optuna
and pyswarms the first study's flat ``--penalty`` (1e12) for every failure instead (pyswarms
always gets it). All these samplers only compare or rank costs (TPE splits the trials by
sorted cost, CMA-ES weights by rank, pyswarms compares), so any flat penalty above every
finite cost gives the same run; the graded one orders the failures. 1e3 is not enough: a
run can stay finite with a large error (up to 1.2e4 seen); 1e12 is above anything a run that
does not diverge can reach (|v| <= 100 m/s and |omega| <= 1000 rad/s for at most 60 s bound
ISE_v by 6.1e5 and ISE_theta by about 2.2e11). The largest finite cost seen is recorded per run
and the report says whether the penalty stayed above it.

Outputs (all under ``--out DIR``, never into the repository)
------------------------------------------------------------
``runs/EXPERIMENT/TUNER/seedS.csv``   one row per evaluation, in order:
                                      ``evaluation,status,cost,best`` (status completed, failed or
                                      pruned; ``cost`` is the true cost, inf for a failure, the
                                      partial ISE for a pruned PSO evaluation; ``best`` the best
                                      cost so far, inf while nothing completed)
``runs/EXPERIMENT/TUNER/seedS.json``  the run's result: best cost, best position, wall seconds,
                                      seconds spent in the cost itself, counts, largest finite
                                      cost, settings, versions and the best-so-far curve
``results.json``, ``results.md``      the aggregate: per experiment and tuner the median
                                      [min-max] best cost over seeds, the evaluations needed to
                                      reach ``--target`` x the experiment's best cost (the lowest
                                      any tuner or seed found), how many seeds reached it, the
                                      median wall seconds

Resumable: a run whose ``.json`` exists is skipped (results are written atomically: temporary
file, fsync, rename); an existing result made with other settings (budget, penalty, tuner
options) is an error, not silently mixed in. Runs go in the order seed, experiment, tuner, so
an interrupted study holds complete seeds.

How to run
----------
::

    python3 -m venv /tmp/cmpvenv
    /tmp/cmpvenv/bin/pip install fopid-*.whl -r orchestrator/python/studies/requirements.txt
    nice -n 10 /tmp/cmpvenv/bin/python orchestrator/python/studies/compare_tuners.py \\
        --out /tmp/tuner-comparison --jobs 2 --target 1.1 1.01

The whole default study (5 experiments x 7 tuners x 5 seeds = 175 runs) took about 42 min on
2 shared cores (docs/tuning.md); most of it is ``tpe`` (optuna's sampler time), ``cmaes-warm``
and ``pso-clamp`` (their evaluations stay stable and run to the end).
``--seeds 0 1 2`` (default 0-4), ``--experiments``, ``--tuners`` select a subset;
``--report-only`` rewrites results.json and results.md from the runs already there;
``--table`` writes table.md: per experiment the default PSO's median over the seeds against
the best known cost (best_known.json next to this script, or lower if a run here found lower),
the ratio, whether it is within 1 %, and in how many seeds ``tpe`` and ``cmaes`` found a stable
point, at which trial the first one, and at what budget (``--cold-out DIR`` reads those two
from a study of their own, e.g. at a smaller budget: a stable point found within 600 trials
is found within 2400). Every run
uses one core (``--jobs`` runs at once, one process each).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import importlib.metadata
import json
import math
import multiprocessing
import os
import platform
import statistics
import sys
import tempfile
import time

EXPERIMENTS = ["circular", "linear", "sinusoidal", "bending", "square"]
TUNERS = ["pso", "pso-periodic", "pso-clamp", "tpe", "cmaes", "cmaes-warm", "pyswarms",
          "random"]
DEFAULT_BOUNDARY = "clamp"  # fopid.tune's default (fopid_robot::pso_settings::DEFAULT_BOUNDARY)
BEST_KNOWN = os.path.join(os.path.dirname(os.path.abspath(__file__)), "best_known.json")
WARM_FRACTION = 0.1  # cmaes-warm: share of the budget spent on the random start
# The paper's PSO (Table 1); pyswarms is given the same swarm.
C1, C2, W_START, W_END, VELOCITY_CLAMP = 1.0, 1.3, 0.9, 0.3, 0.5


# ----------------------------------------------------------------------------- utilities

def versions() -> dict:
    out = {"python": platform.python_version()}
    for name in ("fopid", "numpy", "optuna", "cmaes", "pyswarms"):
        try:
            out[name] = importlib.metadata.version(name)
        except importlib.metadata.PackageNotFoundError:
            out[name] = None
    return out


def atomic_write(path: str, text: str) -> None:
    """Write ``text`` to ``path`` atomically (temporary file, fsync, rename, fsync the dir)."""
    directory = os.path.dirname(os.path.abspath(path))
    os.makedirs(directory, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=".tmp-", dir=directory)
    try:
        with os.fdopen(fd, "w") as f:
            f.write(text)
            f.flush()
            os.fsync(f.fileno())
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise
    dfd = os.open(directory, os.O_RDONLY)
    try:
        os.fsync(dfd)
    finally:
        os.close(dfd)


def finite_or_none(x: float):
    return x if math.isfinite(x) else None


def run_paths(out: str, experiment: str, tuner: str, seed: int) -> tuple[str, str]:
    base = os.path.join(out, "runs", experiment, tuner, f"seed{seed}")
    return base + ".json", base + ".csv"


def settings_of(tuner: str, args) -> dict:
    """Everything besides (experiment, seed) that determines a run's result."""
    s = {"tuner": tuner, "budget": args.particles * args.iterations, "method": None}
    penalty = args.penalty if args.flat_penalty else "graded: Objective.penalised"
    if tuner == "pso":
        import fopid
        s.update(particles=fopid.DEFAULT_PARTICLES, iterations=fopid.DEFAULT_ITERATIONS,
                 prune=True, pso="fopid.tune defaults (its swarm, Table 1 coefficients, "
                 "clamp boundary, Deb's rule)")
    elif tuner in ("pso-clamp", "pso-periodic"):
        s.update(particles=args.particles, iterations=args.iterations, prune=True,
                 pso="fopid.tune, Table 1 swarm and coefficients, Deb's rule",
                 boundary=tuner.removeprefix("pso-"))
    elif tuner == "random":
        s.update(sampler="optuna RandomSampler(seed)", penalty=penalty)
    elif tuner == "tpe":
        s.update(sampler="optuna TPESampler(seed) defaults", penalty=penalty)
    elif tuner == "cmaes":
        s.update(sampler="optuna CmaEsSampler(seed) defaults", penalty=penalty)
    elif tuner == "cmaes-warm":
        s.update(sampler=f"optuna RandomSampler(seed) for {WARM_FRACTION:g} of the budget, "
                 "then CmaEsSampler(seed, x0 = best random point) defaults",
                 penalty=penalty)
    elif tuner == "pyswarms":
        s.update(particles=args.particles, iterations=args.iterations, penalty=args.penalty,
                 c1=C1, c2=C2, w_start=W_START, w_end=W_END,
                 boundary="periodic", velocity_clamp=VELOCITY_CLAMP, space="[0,1]^10")
    return s


class Recorder:
    """Every evaluation of one run, in order, with the best cost so far."""

    def __init__(self, objective):
        self.objective = objective
        self.status: list[str] = []
        self.cost: list[float] = []
        self.best: list[float] = []
        self.best_cost = math.inf
        self.best_position = None
        self.max_finite = -math.inf
        self.eval_seconds = 0.0

    def add(self, status: str, cost: float, x) -> None:
        self.status.append(status)
        self.cost.append(cost)
        if status == "completed" and math.isfinite(cost):
            self.max_finite = max(self.max_finite, cost)
            if cost < self.best_cost:
                self.best_cost = cost
                self.best_position = [float(v) for v in x]
        self.best.append(self.best_cost)

    def full(self, x) -> float:
        """One full evaluation (no pruning)."""
        t = time.perf_counter()
        c = self.objective(list(x))
        self.eval_seconds += time.perf_counter() - t
        self.add("completed" if math.isfinite(c) else "failed", c, x)
        return c

    def penalised(self, x) -> float:
        """One full evaluation, as ``Objective.penalised``: the cost, or the graded penalty
        (>= PENALTY, above every finite cost) for a failure."""
        t = time.perf_counter()
        p = self.objective.penalised(list(x))
        self.eval_seconds += time.perf_counter() - t
        completed = p < self.objective.PENALTY
        self.add("completed" if completed else "failed", p if completed else math.inf, x)
        return p

    def many(self, positions):
        t = time.perf_counter()
        costs = self.objective.costs(positions, threads=1)
        self.eval_seconds += time.perf_counter() - t
        for x, c in zip(positions, costs):
            c = float(c)
            self.add("completed" if math.isfinite(c) else "failed", c, x)
        return costs


# ----------------------------------------------------------------------------- the tuners

def tune_pso(experiment, seed, args, rec, boundary=None):
    import fopid
    obj = rec.objective
    scenario = experiment
    if boundary is not None:
        text = fopid.Scenario.load(experiment).to_toml()
        if "[pso]" in text:
            raise RuntimeError(f"{experiment} has its own [pso] table; not supported here")
        scenario = fopid.Scenario.from_toml(text + f'\n[pso]\nboundary = "{boundary}"\n',
                                            origin=f"{experiment} with boundary {boundary}")

    def evaluator(points):
        t = time.perf_counter()
        out = [obj.evaluate(list(x), prune_above) for x, prune_above in points]
        rec.eval_seconds += time.perf_counter() - t
        for (x, _), (status, cost, _detail, _infeasibility) in zip(points, out):
            rec.add(status, cost, x)
        return out

    # The default tuner keeps fopid.tune's own swarm; the paper's variants get Table 1's.
    swarm = {} if boundary is None else {"particles": args.particles,
                                         "iterations": args.iterations}
    try:
        result = fopid.tune(scenario, seed=seed, threads=1, evaluator=evaluator, **swarm)
    except fopid.TuningError as e:  # every evaluation failed: a run without a stable point
        if math.isfinite(rec.best_cost) or len(rec.cost) != args.particles * args.iterations:
            raise
        return {"tune_error": str(e)}
    if result["best_cost"] != rec.best_cost:
        raise RuntimeError(f"fopid.tune's best cost {result['best_cost']!r} is not the best "
                           f"recorded evaluation {rec.best_cost!r}")
    if result["summary"]["pso"].get("boundary", "").lower() != (boundary or DEFAULT_BOUNDARY):
        raise RuntimeError(f"fopid.tune ran with boundary {result['summary']['pso']!r}")
    return {"fopid_tune_best_cost": result["best_cost"]}


def tune_pso_clamp(experiment, seed, args, rec):
    return tune_pso(experiment, seed, args, rec, boundary="clamp")


def tune_pso_periodic(experiment, seed, args, rec):
    return tune_pso(experiment, seed, args, rec, boundary="periodic")


def _quiet_optuna():
    import optuna
    import warnings
    optuna.logging.set_verbosity(optuna.logging.WARNING)
    warnings.filterwarnings("ignore", category=optuna.exceptions.ExperimentalWarning)
    return optuna


def trial_objective(args, rec):
    """The optuna objective over the box: the graded scalar `penalised`, or with
    --flat-penalty the cost with every failure at the same penalty (the first study's)."""
    obj = rec.objective
    names, lower, upper = obj.names, obj.lower, obj.upper

    def objective(trial):
        x = [trial.suggest_float(n, lo, hi) for n, lo, hi in zip(names, lower, upper)]
        if not args.flat_penalty:
            return rec.penalised(x)
        c = rec.full(x)
        return c if math.isfinite(c) else args.penalty

    return objective


def tune_optuna(sampler, experiment, seed, args, rec):
    optuna = _quiet_optuna()
    objective = trial_objective(args, rec)
    study = optuna.create_study(direction="minimize", sampler=sampler)
    study.optimize(objective, n_trials=args.particles * args.iterations,
                   gc_after_trial=False, show_progress_bar=False)
    return {"trials": len(study.trials)}


def tune_tpe(experiment, seed, args, rec):
    optuna = _quiet_optuna()
    return tune_optuna(optuna.samplers.TPESampler(seed=seed), experiment, seed, args, rec)


def tune_random(experiment, seed, args, rec):
    optuna = _quiet_optuna()
    return tune_optuna(optuna.samplers.RandomSampler(seed=seed), experiment, seed, args, rec)


def tune_cmaes(experiment, seed, args, rec):
    optuna = _quiet_optuna()
    return tune_optuna(optuna.samplers.CmaEsSampler(seed=seed), experiment, seed, args, rec)


def tune_cmaes_warm(experiment, seed, args, rec):
    optuna = _quiet_optuna()
    import warnings
    budget = args.particles * args.iterations
    n_random = max(1, int(round(WARM_FRACTION * budget)))
    study = {}

    def run(sampler, n):
        # one study for both phases, so optuna sees every trial
        if "study" not in study:
            study["study"] = optuna.create_study(direction="minimize", sampler=sampler)
        study["study"].sampler = sampler
        study["study"].optimize(trial_objective(args, rec), n_trials=n, gc_after_trial=False)

    run(optuna.samplers.RandomSampler(seed=seed), n_random)
    s = study["study"]
    x0 = s.best_params if s.best_value < rec.objective.PENALTY else None
    x0_cost = s.best_value if x0 is not None else None
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)  # x0 is deprecated since optuna 4.9
        sampler = optuna.samplers.CmaEsSampler(seed=seed, x0=x0)
    run(sampler, budget - n_random)
    return {"random_trials": n_random, "x0_found": x0 is not None, "x0_cost": x0_cost}


class LinearInertia:
    """pyswarms options handler: c1, c2 fixed, w = w_end + (w_start - w_end)(T - i)/T
    (pyswarms' own ``lin_variation`` ends at 0.4 and cannot be given the end value)."""

    def __call__(self, options, iternow, itermax):
        return {"c1": C1, "c2": C2,
                "w": W_END + (W_START - W_END) * (itermax - iternow) / itermax}


def tune_pyswarms(experiment, seed, args, rec):
    import logging
    import numpy as np
    import pyswarms
    logging.getLogger("pyswarms").setLevel(logging.WARNING)
    obj = rec.objective
    lower, upper = np.array(obj.lower), np.array(obj.upper)
    penalty = args.penalty

    def cost(unit):  # pyswarms works in [0, 1]^10
        c = np.array(rec.many(np.ascontiguousarray(lower + unit * (upper - lower))), dtype=float)
        return np.where(np.isfinite(c), c, penalty)

    np.random.seed(seed)
    dims = len(obj.names)
    optimizer = pyswarms.single.GlobalBestPSO(
        n_particles=args.particles, dimensions=dims,
        options={"c1": C1, "c2": C2, "w": W_START},
        bounds=(np.zeros(dims), np.ones(dims)), bh_strategy="periodic",
        velocity_clamp=(-VELOCITY_CLAMP, VELOCITY_CLAMP))
    optimizer.oh = LinearInertia()
    optimizer.optimize(cost, iters=args.iterations, verbose=False)
    return {}


TUNER_FUNCTIONS = {"pso": tune_pso, "pso-clamp": tune_pso_clamp,
                   "pso-periodic": tune_pso_periodic, "tpe": tune_tpe,
                   "cmaes": tune_cmaes, "cmaes-warm": tune_cmaes_warm,
                   "pyswarms": tune_pyswarms, "random": tune_random}


def run_one(experiment: str, tuner: str, seed: int, args) -> dict:
    """One (experiment, tuner, seed) run; writes its .csv and .json, returns the summary."""
    import fopid
    json_path, csv_path = run_paths(args.out, experiment, tuner, seed)
    obj = fopid.Objective(experiment)
    rec = Recorder(obj)
    load_before = os.getloadavg()[0]
    start = time.perf_counter()
    extra = TUNER_FUNCTIONS[tuner](experiment, seed, args, rec)
    wall = time.perf_counter() - start
    budget = args.particles * args.iterations
    if len(rec.cost) != budget:
        raise RuntimeError(f"{experiment}/{tuner}/seed{seed}: {len(rec.cost)} evaluations, "
                           f"expected {budget}")
    reproduced = None
    if rec.best_position is not None:
        reproduced = obj(rec.best_position) == rec.best_cost
    counts = {s: rec.status.count(s) for s in ("completed", "failed", "pruned")}
    rows = ["evaluation,status,cost,best"]
    rows += [f"{i + 1},{s},{c!r},{b!r}" for i, (s, c, b) in
             enumerate(zip(rec.status, rec.cost, rec.best))]
    atomic_write(csv_path, "\n".join(rows) + "\n")
    result = {
        "experiment": experiment, "tuner": tuner, "seed": seed,
        "settings": settings_of(tuner, args) | {"method": obj.method},
        "best_cost": finite_or_none(rec.best_cost),
        "best_position": None if rec.best_position is None
        else dict(zip(obj.names, rec.best_position)),
        "best_cost_reproduced": reproduced,
        "evaluations": len(rec.cost), "counts": counts,
        "max_finite_cost": finite_or_none(rec.max_finite),
        "wall_seconds": wall, "evaluation_seconds": rec.eval_seconds,
        "load_average_1min": [load_before, os.getloadavg()[0]],
        "bounds": {"lower": list(obj.lower), "upper": list(obj.upper)},
        "versions": versions(), "extra": extra,
        "best_curve": [finite_or_none(b) for b in rec.best],
    }
    atomic_write(json_path, json.dumps(result, indent=1) + "\n")
    return result


def _worker(job):
    experiment, tuner, seed, args = job
    r = run_one(experiment, tuner, seed, args)
    return (f"{experiment:<10} {tuner:<8} seed {seed}: best {r['best_cost']!r:<24} "
            f"{r['wall_seconds']:7.1f} s wall, {r['evaluation_seconds']:6.1f} s in the cost")


# ----------------------------------------------------------------------------- the report

def first_reach(curve, threshold):
    for i, b in enumerate(curve):
        if b is not None and b <= threshold:
            return i + 1
    return None


def fmt(x, digits=4):
    return "—" if x is None else f"{x:.{digits}g}"


def median_with_misses(values, n):
    """Median over n seeds where a missing value (not reached) counts as +inf."""
    vals = sorted(values) + [math.inf] * (n - len(values))
    if not vals:
        return None
    m = statistics.median(vals)
    return None if math.isinf(m) else m


def report(args) -> dict:
    runs = {}
    for experiment in args.experiments:
        for tuner in args.tuners:
            for seed in args.seeds:
                path, _ = run_paths(args.out, experiment, tuner, seed)
                if os.path.exists(path):
                    with open(path) as f:
                        runs[(experiment, tuner, seed)] = json.load(f)
    aggregate = {"targets": args.target, "penalty": args.penalty, "experiments": {},
                 "versions": versions(), "seeds": args.seeds,
                 "budget": args.particles * args.iterations, "penalty_check": {}}
    lines = [f"Budget {args.particles * args.iterations} evaluations per run; seeds "
             f"{' '.join(map(str, args.seeds))}; cost ISE_v + ISE_theta; failed runs = "
             f"{args.penalty:g} for optuna and pyswarms.", ""]
    target_cols = " | ".join(f"evals to {t:g}× best: median (reached)" for t in args.target)
    lines.append(f"| experiment | tuner | best cost: median [min–max] | {target_cols} "
                 f"| runs with no stable point | failed evals (median) | wall s (median) |")
    lines.append("|---|---|---|" + "---|" * len(args.target) + "---|---|---|")
    max_finite = -math.inf
    for experiment in args.experiments:
        exp_runs = [r for (e, _, _), r in runs.items() if e == experiment]
        bests = [r["best_cost"] for r in exp_runs if r["best_cost"] is not None]
        best = min(bests) if bests else None
        holder = next((f"{r['tuner']} seed {r['seed']}" for r in exp_runs
                       if best is not None and r["best_cost"] == best), None)
        ex = {"best_cost": best, "found_by": holder, "tuners": {}}
        for tuner in args.tuners:
            rs = [runs[(experiment, tuner, s)] for s in args.seeds
                  if (experiment, tuner, s) in runs]
            if not rs:
                continue
            for r in rs:
                if r["max_finite_cost"] is not None:
                    max_finite = max(max_finite, r["max_finite_cost"])
            costs = [r["best_cost"] if r["best_cost"] is not None else math.inf for r in rs]
            walls = [r["wall_seconds"] for r in rs]
            failed = [r["counts"]["failed"] for r in rs]
            t = {"seeds": [r["seed"] for r in rs], "best_costs": costs,
                 "median_best_cost": statistics.median(costs),
                 "min_best_cost": min(costs), "max_best_cost": max(costs),
                 "median_wall_seconds": statistics.median(walls), "wall_seconds": walls,
                 "median_failed": statistics.median(failed),
                 "runs_without_stable_point": sum(1 for c in costs if math.isinf(c)),
                 "reproduced": all(r["best_cost_reproduced"] is not False for r in rs),
                 "reach": {}}
            cells = []
            for target in args.target:
                reach = [first_reach(r["best_curve"], target * best) if best is not None
                         else None for r in rs]
                got = [v for v in reach if v is not None]
                med = median_with_misses(got, len(rs))
                t["reach"][str(target)] = {"evaluations": reach, "reached": len(got),
                                           "runs": len(rs), "median": med}
                cells.append(f"{'not reached' if med is None else f'{med:g}'} "
                             f"({len(got)}/{len(rs)})")
            ex["tuners"][tuner] = t
            lines.append(f"| {experiment} | {tuner} | {fmt(t['median_best_cost'])} "
                         f"[{fmt(t['min_best_cost'])}–{fmt(t['max_best_cost'])}] | "
                         + " | ".join(cells)
                         + f" | {t['runs_without_stable_point']}/{len(rs)}"
                         f" | {t['median_failed']:g} | {t['median_wall_seconds']:.1f} |")
        aggregate["experiments"][experiment] = ex
    lines.append("")
    for experiment, ex in aggregate["experiments"].items():
        lines.append(f"- {experiment}: best cost {fmt(ex['best_cost'], 6)} ({ex['found_by']})")
    ok = max_finite < args.penalty
    aggregate["penalty_check"] = {"max_finite_cost": finite_or_none(max_finite),
                                  "penalty_above_all_finite": ok}
    lines.append(f"- largest finite cost seen in any run: {fmt(finite_or_none(max_finite))}"
                 f" (penalty {args.penalty:g} {'above' if ok else 'NOT above'} it)")
    not_repro = [f"{e}/{t}/seed{s}" for (e, t, s), r in runs.items()
                 if r["best_cost_reproduced"] is False]
    lines.append("- every best cost re-evaluated bit for bit" if not not_repro
                 else f"- best cost NOT reproduced: {', '.join(not_repro)}")
    v = aggregate["versions"]
    lines.append("- versions: " + ", ".join(f"{k} {v[k]}" for k in v))
    missing = [(e, t, s) for e in args.experiments for t in args.tuners for s in args.seeds
               if (e, t, s) not in runs]
    aggregate["missing_runs"] = [f"{e}/{t}/seed{s}" for e, t, s in missing]
    if missing:
        lines.append(f"- {len(missing)} runs missing (not run yet)")
    atomic_write(os.path.join(args.out, "results.json"), json.dumps(aggregate, indent=1) + "\n")
    atomic_write(os.path.join(args.out, "results.md"), "\n".join(lines) + "\n")
    return aggregate


def load_run(args, experiment, tuner, seed, out=None):
    path, _ = run_paths(out or args.out, experiment, tuner, seed)
    if not os.path.exists(path):
        return None
    with open(path) as f:
        return json.load(f)


def table(args) -> None:
    """table.md: the default tuner against the best known cost, and optuna's cold starts."""
    with open(BEST_KNOWN) as f:
        known = json.load(f)["experiments"]
    # A best known cost holds for one objective: an entry whose method is not the runs' is
    # ignored.
    lines = [f"| experiment | best known (source) | default PSO median of {len(args.seeds)} "
             f"seeds [min–max] | median / best known | within 1 % | tpe: seeds with a stable "
             f"point | cmaes: seeds with a stable point |", "|---|---|---|---|---|---|---|"]
    for experiment in args.experiments:
        runs = {"pso": [load_run(args, experiment, "pso", s) for s in args.seeds]}
        runs.update({t: [load_run(args, experiment, t, s, args.cold_out) for s in args.seeds]
                     for t in ("tpe", "cmaes")})
        entry = known.get(experiment, {})
        methods = {r["settings"]["method"] for r in runs["pso"] if r is not None}
        if methods and entry.get("method") not in methods:
            entry = {}  # the file's best is of another objective (another method)
        best = entry.get("cost")
        source = entry.get("source", "none")
        # A lower cost found by any run here (same objective and box) replaces the file's.
        found = [r for t in TUNERS for r in (load_run(args, experiment, t, s) for s in args.seeds)
                 if r is not None and r["best_cost"] is not None]
        for r in found:
            if best is None or r["best_cost"] < best:
                best, source = r["best_cost"], f"{r['tuner']} seed {r['seed']}, this study"
        pso = [r["best_cost"] if r["best_cost"] is not None else math.inf
               for r in runs["pso"] if r is not None]
        if len(pso) == len(args.seeds) and best is not None:
            median = statistics.median(pso)
            ratio = median / best
            cells = (f"{median:.6g} [{min(pso):.6g}–{max(pso):.6g}]", f"{ratio:.4f}",
                     "yes" if ratio <= 1.01 else "no")
        else:
            cells = (f"{len(pso)} of {len(args.seeds)} seeds run", "—", "—")

        def stable(tuner):
            rs = [r for r in runs[tuner] if r is not None]
            if not rs:
                return "not run"
            found = [r for r in rs if r["best_cost"] is not None]
            if not found:
                return f"0/{len(rs)}"
            # The first trial whose run completed: where the best-so-far curve becomes finite.
            first = [next(i + 1 for i, c in enumerate(r["best_curve"]) if c is not None)
                     for r in found]
            budgets = sorted({r["settings"]["budget"] for r in rs})
            return (f"{len(found)}/{len(rs)} (first at trial {min(first)}–{max(first)}; "
                    f"budget {', '.join(map(str, budgets))})")
        lines.append(f"| {experiment} | {fmt(best, 6)} ({source}) | " + " | ".join(cells)
                     + f" | {stable('tpe')} | {stable('cmaes')} |")
    atomic_write(os.path.join(args.out, "table.md"), "\n".join(lines) + "\n")


# ----------------------------------------------------------------------------- main

def parse_args(argv=None):
    p = argparse.ArgumentParser(
        description="Compare the paper's PSO (fopid.tune) with optuna TPE, optuna CMA-ES and "
        "pyswarms GlobalBestPSO at the same budget of cost evaluations on the paper's "
        "experiments; writes per-run curves and results.md/results.json into --out.")
    p.add_argument("--out", required=True,
                   help="results directory (created; existing runs in it are skipped)")
    p.add_argument("--experiments", nargs="+", default=EXPERIMENTS, choices=EXPERIMENTS,
                   metavar="NAME", help="experiments (default: %(default)s)")
    p.add_argument("--tuners", nargs="+", default=TUNERS, choices=TUNERS, metavar="TUNER",
                   help="tuners, from %(choices)s (default: all)")
    p.add_argument("--seeds", nargs="+", type=int, default=[0, 1, 2, 3, 4], metavar="S",
                   help="seeds, one run per seed (default: 0 1 2 3 4)")
    p.add_argument("--particles", type=int, default=40,
                   help="PSO swarm size (default 40); the budget of every tuner is "
                   "particles x iterations evaluations")
    p.add_argument("--iterations", type=int, default=60, help="PSO iterations (default 60)")
    p.add_argument("--penalty", type=float, default=1e12,
                   help="flat cost given to pyswarms (and with --flat-penalty to optuna) for "
                   "a failed (diverged) run (default 1e12, above any finite cost)")
    p.add_argument("--flat-penalty", action="store_true",
                   help="give optuna the flat --penalty for every failure, as the first "
                   "study did, instead of the graded Objective.penalised")
    p.add_argument("--table", action="store_true",
                   help="also write table.md: the default PSO's median against the best "
                   "known cost, and the seeds in which tpe and cmaes found a stable point")
    p.add_argument("--cold-out", metavar="DIR", default=None,
                   help="with --table: read the tpe and cmaes runs from DIR (a study at "
                   "another budget) instead of --out")
    p.add_argument("--target", nargs="+", type=float, default=[1.1], metavar="F",
                   help="report the evaluations needed to reach F x the best cost found on "
                   "the experiment (default 1.1; several allowed)")
    p.add_argument("--jobs", type=int, default=1,
                   help="runs at once, one process and one core each (default 1)")
    p.add_argument("--report-only", action="store_true",
                   help="only rewrite results.json and results.md from the existing runs")
    args = p.parse_args(argv)
    if args.jobs < 1:
        p.error("--jobs must be at least 1")
    if args.particles < 1 or args.iterations < 1:
        p.error("--particles and --iterations must be at least 1")
    if "pso" in args.tuners:
        import fopid
        default = fopid.DEFAULT_PARTICLES * fopid.DEFAULT_ITERATIONS
        if args.particles * args.iterations != default:
            p.error(f"tuner pso is fopid.tune's default swarm ({fopid.DEFAULT_PARTICLES} x "
                    f"{fopid.DEFAULT_ITERATIONS} = {default} evaluations), not the budget "
                    f"{args.particles} x {args.iterations}: leave pso out of --tuners or use "
                    f"a budget of {default}")
    return args


def check_existing(path, experiment, tuner, seed, args):
    with open(path) as f:
        old = json.load(f)
    want = settings_of(tuner, args)
    for key, value in want.items():
        if key != "method" and old["settings"].get(key) != value:
            raise SystemExit(f"{path}: made with {key} = {old['settings'].get(key)!r}, this "
                             f"study has {value!r}; use another --out")


def main(argv=None) -> int:
    args = parse_args(argv)
    args.out = os.path.abspath(args.out)
    os.makedirs(args.out, exist_ok=True)
    jobs = []
    for seed in args.seeds:
        for experiment in args.experiments:
            for tuner in args.tuners:
                path, _ = run_paths(args.out, experiment, tuner, seed)
                if os.path.exists(path):
                    check_existing(path, experiment, tuner, seed, args)
                    continue
                jobs.append((experiment, tuner, seed, args))
    if not args.report_only and jobs:
        total = len(args.seeds) * len(args.experiments) * len(args.tuners)
        print(f"{len(jobs)} of {total} runs to do ({total - len(jobs)} already in {args.out}),"
              f" {args.jobs} at once", flush=True)
        start = time.perf_counter()
        ctx = multiprocessing.get_context("spawn")
        with concurrent.futures.ProcessPoolExecutor(max_workers=args.jobs,
                                                    mp_context=ctx) as pool:
            futures = [pool.submit(_worker, job) for job in jobs]
            for i, future in enumerate(concurrent.futures.as_completed(futures), 1):
                print(f"[{i}/{len(jobs)} {time.perf_counter() - start:6.0f} s] "
                      f"{future.result()}", flush=True)
    report(args)
    print(open(os.path.join(args.out, "results.md")).read(), end="")
    if args.table:
        table(args)
        print(open(os.path.join(args.out, "table.md")).read(), end="")
    return 0


if __name__ == "__main__":
    sys.exit(main())
