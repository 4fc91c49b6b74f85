"""FOPID control of wheeled mobile robots by co-simulation, from Python.

The functions are the Rust library's (``fopid._fopid``), not the command line's:

- :func:`scenarios`, :class:`Scenario` -- the built-in and user scenarios;
- :func:`simulate` -- one closed-loop run: the summary (as ``fopid simulate``'s
  ``summary.json``) and the trajectory columns as numpy arrays;
- :func:`package_fmu` -- ``FopidController.fmu``, loadable in fmpy.

Errors are :class:`FopidError` subclasses carrying the library's message.
"""

from __future__ import annotations

import pathlib
from typing import Optional, Union

from ._fopid import (
    FopidError,
    PackageError,
    Scenario,
    ScenarioError,
    SimulationError,
    scenarios,
)
from . import _fopid

__all__ = [
    "FopidError", "PackageError", "Scenario", "ScenarioError", "SimulationError",
    "scenarios", "simulate", "package_fmu", "controller_library",
]

_LIBRARY = "libfopid_controller_fmu.so"


def controller_library() -> pathlib.Path:
    """The FopidController binary shipped in the wheel (``FopidController.so`` of the FMU)."""
    path = pathlib.Path(__file__).with_name(_LIBRARY)
    if not path.is_file():
        raise PackageError(f"{path} is missing: the wheel was built without the controller binary")
    return path


def simulate(scenario: Union[Scenario, str], gains: Optional[str] = None, plant: Optional[str] = None,
             backend: str = "fmu", out: Optional[str] = None) -> dict:
    """Run ``scenario`` (a :class:`Scenario` or a built-in name / TOML path) in closed loop.

    ``backend="fmu"`` drives the two loops through FopidController.fmu's C ABI,
    ``"in-process"`` through the controller core. ``out``: also keep the results directory
    (trajectory.csv, summary.json, scenario.toml). The GIL is released while it runs.
    """
    library = str(controller_library()) if backend == "fmu" else None
    return _fopid.simulate(scenario, gains=gains, plant=plant, backend=backend,
                           fmu_library=library, out=out)


def package_fmu(directory: str) -> pathlib.Path:
    """Write ``directory/FopidController.fmu``; returns its path (fmpy loads it as it is)."""
    return pathlib.Path(_fopid.package_fmu(directory, str(controller_library())))
