"""Row 5 of docs/benchmarks.md: pyswarms 1.3.0 on the four benchmark functions.

10-D, 40 particles x 60 iterations (2400 evaluations, the budget of our PSO), paper Table 1
constants c1 = 1, c2 = 1.3, inertia linear 0.9 -> 0.3 (w = 0.3 + 0.6 (T - i)/T through a replaced
options handler: pyswarms' own ``lin_variation`` cannot take the end value from ``optimize``),
periodic boundaries (pyswarms' default), no velocity clamp, numpy seeds 0..29. This script is
the measurement behind the pyswarms reference medians that orchestrator/tests/pso/benchmarks.rs compares
our PSO with (Sphere 1.0e-2, Rosenbrock 43.6, Rastrigin 11.1, Ackley 1.16); it prints each
measured median next to that reference.

The functions are written here from their textbook definitions (vectorised over the swarm, as
pyswarms expects), not taken from pyswarms.utils.functions, so they are the same formulas as
``fopid_orchestrator::pso::benchmarks``:
  Sphere     sum x_i^2                                     bounds +-100
  Rosenbrock sum_{i<n-1} 100 (x_{i+1} - x_i^2)^2 + (1 - x_i)^2  bounds +-30
  Rastrigin  10 n + sum x_i^2 - 10 cos(2 pi x_i)          bounds +-5.12
  Ackley     -20 exp(-0.2 sqrt(mean x^2)) - exp(mean cos 2 pi x) + 20 + e   bounds +-32

Usage: pyswarms_compare.py --out FILE.json [--seeds 30] [--repeats 1]
Writes {"functions": {name: {"median_best", "best": [...], "wall_s_per_run": median,
"wall_s_all": [...]}}, "settings": {...}}.
"""

from __future__ import annotations

import argparse
import json
import logging
import math
import os
import statistics
import sys
import tempfile
import time

import numpy as np


def sphere(x: np.ndarray) -> np.ndarray:
    return np.sum(x * x, axis=1)


def rosenbrock(x: np.ndarray) -> np.ndarray:
    return np.sum(100.0 * (x[:, 1:] - x[:, :-1] ** 2) ** 2 + (1.0 - x[:, :-1]) ** 2, axis=1)


def rastrigin(x: np.ndarray) -> np.ndarray:
    n = x.shape[1]
    return 10.0 * n + np.sum(x * x - 10.0 * np.cos(2.0 * math.pi * x), axis=1)


def ackley(x: np.ndarray) -> np.ndarray:
    n = x.shape[1]
    a = -20.0 * np.exp(-0.2 * np.sqrt(np.sum(x * x, axis=1) / n))
    b = -np.exp(np.sum(np.cos(2.0 * math.pi * x), axis=1) / n)
    return a + b + 20.0 + math.e


FUNCTIONS = {
    "sphere": (sphere, 100.0, 1.0e-2),
    "rosenbrock": (rosenbrock, 30.0, 43.6),
    "rastrigin": (rastrigin, 5.12, 11.1),
    "ackley": (ackley, 32.0, 1.16),
}


class LinearInertia:
    """pyswarms options handler: c1, c2 fixed, w = w_end + (w_start - w_end)(T - i)/T."""

    def __init__(self, c1: float, c2: float, w_start: float, w_end: float) -> None:
        self.c1, self.c2, self.w_start, self.w_end = c1, c2, w_start, w_end

    def __call__(self, options: dict, iternow: int, itermax: int) -> dict:
        w = self.w_end + (self.w_start - self.w_end) * (itermax - iternow) / itermax
        return {"c1": self.c1, "c2": self.c2, "w": w}


def run_one(ps, f, bound: float, seed: int, dim: int, particles: int, iterations: int) -> float:
    np.random.seed(seed)
    lo, hi = np.full(dim, -bound), np.full(dim, bound)
    opt = ps.single.GlobalBestPSO(
        n_particles=particles,
        dimensions=dim,
        options={"c1": 1.0, "c2": 1.3, "w": 0.9},
        bounds=(lo, hi),
        bh_strategy="periodic",
    )
    opt.oh = LinearInertia(1.0, 1.3, 0.9, 0.3)
    cost, _ = opt.optimize(f, iters=iterations, verbose=False)
    return float(cost)


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("--seeds", type=int, default=30)
    ap.add_argument("--repeats", type=int, default=1, help="timed repetitions of the seed sweep")
    args = ap.parse_args()
    if args.seeds < 1 or args.repeats < 1:
        ap.error("--seeds and --repeats must be >= 1")
    out = os.path.abspath(args.out)
    # pyswarms' reporter writes report.log into the working directory: keep it out of the tree.
    os.chdir(tempfile.mkdtemp(prefix="pyswarms-"))
    import pyswarms as ps

    logging.getLogger("pyswarms").setLevel(logging.WARNING)
    dim, particles, iterations = 10, 40, 60
    result = {
        "tool": f"pyswarms {ps.__version__}",
        "numpy": np.__version__,
        "python": sys.version.split()[0],
        "settings": {
            "dimension": dim,
            "particles": particles,
            "iterations": iterations,
            "seeds": args.seeds,
            "repeats": args.repeats,
            "c1": 1.0,
            "c2": 1.3,
            "inertia": "0.3 + 0.6 (T - i)/T",
            "boundary": "periodic",
            "velocity_clamp": None,
        },
        "functions": {},
    }
    for name, (f, bound, reference) in FUNCTIONS.items():
        walls, best = [], []
        for _ in range(args.repeats):
            best = []
            for seed in range(args.seeds):
                t0 = time.perf_counter()
                best.append(run_one(ps, f, bound, seed, dim, particles, iterations))
                walls.append(time.perf_counter() - t0)
        med = statistics.median(best)
        result["functions"][name] = {
            "bound": bound,
            "median_best": med,
            "design_reference_median": reference,
            "best": best,
            "wall_s_per_run": statistics.median(walls),
            "wall_s_all": walls,
        }
        print(
            f"pyswarms {name}: median best {med:.4g} (reference in tests/pso/benchmarks.rs {reference}), "
            f"{1e3 * statistics.median(walls):.1f} ms per run",
            file=sys.stderr,
        )
    with open(out, "w") as fh:
        json.dump(result, fh, indent=1)
    return 0


if __name__ == "__main__":
    sys.exit(main())
