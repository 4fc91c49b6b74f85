"""Type stubs of the fopid package (the Rust library through PyO3)."""

import os
import pathlib
from typing import Callable, Optional, TypedDict, Union

import numpy as np

PathLike = Union[str, os.PathLike[str]]

DEFAULT_PARTICLES: int  # tune's swarm size when neither the call nor [pso] names one (80)
DEFAULT_ITERATIONS: int  # tune's iterations when neither names them (30)

class FopidError(Exception): ...
class ScenarioError(FopidError): ...
class SimulationError(FopidError): ...
class TuningError(FopidError): ...
class PackageError(FopidError): ...

class ScenarioInfo(TypedDict):
    name: str
    description: str
    plant: str

class Scenario:
    @staticmethod
    def load(name_or_path: str) -> Scenario: ...
    @staticmethod
    def from_toml(text: str, origin: str = "<string>") -> Scenario: ...
    @property
    def name(self) -> str: ...
    @property
    def description(self) -> str: ...
    @property
    def duration(self) -> float: ...
    @property
    def communication_step(self) -> float: ...
    @property
    def plant(self) -> str: ...
    def to_toml(self) -> str: ...

class SimulationResult(TypedDict):
    summary: dict
    trajectory: dict[str, np.ndarray]
    out: Optional[str]

class Progress(TypedDict):
    iteration: int
    iterations: int
    best: float
    mean: Optional[float]
    completed: int
    pruned: int
    failed: int
    evaluations: int
    elapsed: float

class TuneResult(TypedDict):
    gains: dict[str, float]
    best_cost: float
    convergence: dict[str, np.ndarray]
    summary: dict
    gains_toml: str
    out: Optional[str]

#: ``(status, cost, detail, infeasibility)``: ("completed", cost, None, 0.0), ("pruned", partial
#: cost, steps saved, 0.0) or ("failed", inf, reason, infeasibility > 0, larger = worse).
EvaluationTuple = tuple[str, float, Union[None, int, str], float]

class Objective:
    def __init__(self, scenario: Union[Scenario, str], plant: Optional[str] = None,
                 pid: bool = False, method: Optional[int] = None) -> None: ...
    @property
    def names(self) -> list[str]: ...
    @property
    def lower(self) -> list[float]: ...
    @property
    def upper(self) -> list[float]: ...
    @property
    def fixed(self) -> list[Optional[float]]: ...
    @property
    def method(self) -> int: ...
    def position(self, free: list[float]) -> list[float]: ...
    def evaluate(self, x: list[float], prune_above: float = ...) -> EvaluationTuple: ...
    def __call__(self, x: list[float]) -> float: ...
    PENALTY: float
    def penalised(self, x: list[float]) -> float: ...
    def costs(self, positions: np.ndarray, threads: int = 0) -> np.ndarray: ...

class PlannedTuning(TypedDict):
    plant: str
    scenario: str
    mode: str
    pid: bool
    seed: int
    dir: str
    scenario_file: str
    particles: int
    iterations: int
    threads: int
    finished: bool

class Reproduction:
    def __init__(self, out: str, seeds: int = 5, plants: list[str] = ...,
                 experiments: Optional[list[str]] = None, particles: int = 40,
                 iterations: int = 60, threads: int = 0, command: str = "") -> None: ...
    def prepare(self) -> list[PlannedTuning]: ...
    def write_report(self) -> None: ...
    @property
    def out(self) -> str: ...

def scenarios() -> list[ScenarioInfo]: ...
def simulate(scenario: Union[Scenario, str], gains: Optional[PathLike] = None,
             plant: Optional[str] = None, backend: str = "fmu",
             out: Optional[PathLike] = None,
             output_interval: Optional[float] = None) -> SimulationResult: ...
def tune(scenario: Union[Scenario, str], particles: Optional[int] = None,
         iterations: Optional[int] = None, seed: Optional[int] = None, threads: int = 0,
         pid: bool = False, out: Optional[PathLike] = None, plant: Optional[str] = None,
         method: Optional[int] = None, prune: bool = True, resume: bool = False,
         progress: Optional[Callable[[Progress], None]] = None,
         evaluator: Optional[Callable[[list[tuple[list[float], float]]], list[EvaluationTuple]]] = None,
         ) -> TuneResult: ...
def package_fmu(directory: PathLike) -> pathlib.Path: ...
def controller_library() -> pathlib.Path: ...
