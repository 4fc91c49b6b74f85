"""FOPID control of wheeled mobile robots by co-simulation, from Python.

The functions are the Rust library's (``fopid._fopid``), not the command line's:

- :func:`scenarios`, :class:`Scenario` -- the built-in and user scenarios;
- :func:`simulate` -- one closed-loop run: the summary (as ``fopid simulate``'s
  ``summary.json``) and the trajectory columns as numpy arrays;
- :func:`tune` -- PSO tuning of the ten gains (paper Sec. 5, eq. 24-28), as ``fopid tune``;
- :class:`Objective` -- the tuning cost (ISE_v + ISE_theta, eq. 27-28, unless the scenario's
  ``[pso]`` names another: docs/realism.md) for other optimisers;
- :class:`Reproduction` -- the paper's five experiments as a list of tunings and a report;
- :func:`package_fmu` -- ``FopidController.fmu``, loadable in fmpy;
- :mod:`fopid.ray` -- studies on a Ray cluster (``pip install fopid[ray]``).

Simulation and tuning release the GIL. Errors are :class:`FopidError` subclasses carrying
the library's message.
"""

from __future__ import annotations

import os
import pathlib
from typing import Callable, Optional, Union

from ._fopid import (
    DEFAULT_ITERATIONS,
    DEFAULT_PARTICLES,
    FopidError,
    Objective,
    PackageError,
    Reproduction,
    Scenario,
    ScenarioError,
    SimulationError,
    TuningError,
    scenarios,
)
from . import _fopid

__all__ = [
    "FopidError", "PackageError", "ScenarioError", "SimulationError", "TuningError",
    "Scenario", "Objective", "Reproduction",
    "scenarios", "simulate", "tune", "package_fmu", "controller_library",
    "DEFAULT_PARTICLES", "DEFAULT_ITERATIONS",
]

_LIBRARY = "libfopid_controller_fmu.so"

PathLike = Union[str, "os.PathLike[str]"]


def controller_library() -> pathlib.Path:
    """The FopidController binary shipped in the wheel (``FopidController.so`` of the FMU)."""
    path = pathlib.Path(__file__).with_name(_LIBRARY)
    if not path.is_file():
        raise PackageError(f"{path} is missing: the wheel was built without the controller binary")
    return path


def _path(p: Optional[PathLike]) -> Optional[str]:
    return None if p is None else os.fspath(p)


def simulate(scenario: Union[Scenario, str], gains: Optional[PathLike] = None,
             plant: Optional[str] = None, backend: str = "fmu",
             out: Optional[PathLike] = None,
             output_interval: Optional[float] = None) -> dict:
    """Run ``scenario`` (a :class:`Scenario` or a built-in name / TOML path) in closed loop.

    ``gains``: a ``gains.toml`` (from :func:`tune` or ``fopid tune``). ``plant``: ``"paper"``
    or ``"rapier"`` instead of the scenario's. ``backend="fmu"`` drives the two loops through
    FopidController.fmu's C ABI, ``"in-process"`` through the controller core (the same
    numbers). ``out``: also keep the results directory (trajectory.csv, summary.json,
    scenario.toml). ``output_interval``: seconds between trajectory rows, a multiple of the
    communication step (None: 0.01 s, as ``fopid simulate``; the communication step gives
    every step). The summary's ISE sums every step whatever the interval.

    Returns ``{"summary": dict, "trajectory": {column: numpy.ndarray}, "out": str | None}``.
    """
    library = str(controller_library()) if backend == "fmu" else None
    return _fopid.simulate(scenario, gains=_path(gains), plant=plant, backend=backend,
                           fmu_library=library, out=_path(out),
                           output_interval=output_interval)


def tune(scenario: Union[Scenario, str], particles: Optional[int] = None,
         iterations: Optional[int] = None, seed: Optional[int] = None, threads: int = 0,
         pid: bool = False, out: Optional[PathLike] = None, plant: Optional[str] = None,
         method: Optional[int] = None, prune: bool = True, resume: bool = False,
         progress: Optional[Callable[[dict], None]] = None,
         evaluator: Optional[Callable[[list], list]] = None) -> dict:
    """Tune the ten FOPID gains of ``scenario`` by PSO, exactly as ``fopid tune``.

    ``particles``, ``iterations``, ``seed``: default to the scenario's ``[pso]`` table, then
    80 x 30 (Table 1's budget of 2400 evaluations; the paper's swarm is 40 x 60), seed 0. ``threads``: evaluation threads (0 = one per core; the
    result does not depend on it). ``pid=True``: integer-order PID (lambda = mu = 1).
    ``out``: the run directory (checkpoint.json, convergence.csv, gains.toml, summary.json;
    a temporary one when None); ``resume=True`` continues its checkpoint.

    ``progress(info)`` is called after every iteration with ``{"iteration", "iterations",
    "best", "mean", "completed", "pruned", "failed", "evaluations", "elapsed"}``; an exception
    it raises (or Ctrl-C) stops the run after that iteration's checkpoint.

    ``evaluator(points)``: evaluate each iteration's particles elsewhere; called with a list of
    ``(position, prune_above)``, it returns ``Objective.evaluate``'s tuple for each (see
    :func:`fopid.ray.cluster_evaluator`). The result is the same bit for bit.

    Returns ``{"gains": {name: value}, "best_cost": float, "convergence": {column:
    numpy.ndarray}, "summary": dict, "gains_toml": str, "out": str | None}``.
    """
    return _fopid.tune(scenario, particles=particles, iterations=iterations, seed=seed,
                       threads=threads, pid=pid, plant=plant, method=method, prune=prune,
                       resume=resume, out=_path(out), progress=progress, evaluator=evaluator)


def package_fmu(directory: PathLike) -> pathlib.Path:
    """Write ``directory/FopidController.fmu``; returns its path (fmpy loads it as it is)."""
    return pathlib.Path(_fopid.package_fmu(os.fspath(directory), str(controller_library())))
