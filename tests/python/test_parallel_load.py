"""Load: 16 RobotWorld.fmu + FopidController.fmu loops in libcosim (libcosimpy 0.0.6), all at once.

Truth: an FMU instance owns all its state (FMI 2.0 §2.1.5: no global mutable state), and each
pair below is wired only to itself, so what other pairs run beside it, in the same execution or
in other executions on other threads, must not change a single bit of its samples.

Each pair is a velocity loop closed round the rapier world of square_obstacles: world.v →
controller.measurement, controller.u → world.u_v, with its own setpoint, its own constant
turning input u_phi and its own start pose (so the 16 runs differ, and a crossed wire would
show). Every step's x, y, theta, v of the world and u of the controller are observed.

1. ``test_sixteen_pairs_in_one_execution_equal_one_pair_per_execution``: the 16 pairs in one
   execution (libcosim's fixed-step algorithm, which steps the simulators of a step as tasks of
   its thread pool) give bit for bit the samples of each pair alone in an execution of its own.
2. ``test_sixteen_executions_on_threads_equal_the_executions_one_at_a_time``: the 16 one-pair
   executions stepped from 16 Python threads at once (ctypes releases the GIL for the whole
   ``cosim_execution_step`` call, so the FMUs run in parallel; the threads' step intervals are
   recorded and must overlap) give the same bits as the one-pair executions one at a time.

What could and could not be controlled (measured with libcosimc 0.11.2, the library in
libcosimpy 0.0.6):
- The worker thread count: not controllable. libcosimpy exposes no fixed-step algorithm
  object, and libcosimc's ``cosim_fixed_step_algorithm_create(stepSize)`` and
  ``cosim_execution_create`` build ``fixed_step_algorithm`` without a thread count, so libcosim
  sizes its pool itself (``std::thread::hardware_concurrency() - 1`` workers). Test 1 checks
  that size, measured as the threads an execution adds to the process: 1 on a 2-core
  machine, where test 1 therefore runs every step on one worker thread, in turn; test 2 is
  what puts FMU calls on several threads at the same time.
- Library sharing: libcosim unpacks each slave's FMU into a directory of its own and loads
  that copy of the binary, so its 16 world instances run in 16 copies of RobotWorld.so
  (checked here in /proc/self/maps). A global variable would not be shared between them:
  libcosim cannot reveal one, only interference through the process (allocator, threads,
  libcosim's own state). The Rust test ``concurrency::`` of the orchestrator runs its 16 loops
  on one loaded copy of each FMU.
"""

from __future__ import annotations

import os
import pathlib
import threading
import time

import numpy as np
import pytest
from fmpy import read_model_description
from libcosimpy.CosimEnums import CosimVariableType
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimLogging import CosimLogLevel, log_output_level
from libcosimpy.CosimObserver import CosimObserver
from libcosimpy.CosimSlave import CosimLocalSlave
from libcosimpy._internal import get_last_error_message

PAIRS = 16
H_NS = 1_000_000  # h = 1 ms in libcosim's integer nanoseconds
STEPS = 1000  # 1 s
WORLD_OUTPUTS = ("x", "y", "theta", "v")
# The built-in scenarios' velocity gains (orchestrator/scenarios/*.toml [velocity]).
GAINS = {"Kp": 28.3, "Ki": 133.0, "lambda": 0.58}


def value_references(path: pathlib.Path) -> dict[str, int]:
    return {v.name: v.valueReference for v in read_model_description(str(path)).modelVariables}


def thread_count() -> int:
    return len(os.listdir("/proc/self/task"))


class Pairs:
    """One libcosim execution holding the pairs ``ks``, observed every step."""

    def __init__(self, world: pathlib.Path, controller: pathlib.Path, ks: list[int]) -> None:
        self.wv, self.cv = value_references(world), value_references(controller)
        before = thread_count()
        self.execution = CosimExecution.from_step_size(step_size=H_NS)
        self.pool_threads = thread_count() - before
        self.observer = CosimObserver.create_time_series(buffer_size=STEPS + 10)
        assert self.execution.add_observer(self.observer)
        self.index = {}
        for k in ks:
            w = self.add(world, f"world{k}")
            c = self.add(controller, f"ctrl{k}")
            assert w >= 0 and c >= 0, get_last_error_message()
            self.index[k] = (w, c)
            self.configure(k, w, c)

    def add(self, path: pathlib.Path, name: str) -> int:
        return self.execution.add_local_slave(CosimLocalSlave(fmu_path=str(path), instance_name=name))

    def configure(self, k: int, w: int, c: int) -> None:
        ex, wv, cv = self.execution, self.wv, self.cv
        assert ex.connect_real_variables(w, wv["v"], c, cv["measurement"]) == 0, get_last_error_message()
        assert ex.connect_real_variables(c, cv["u"], w, wv["u_v"]) == 0, get_last_error_message()
        start = {"u_phi": 0.04 * (k - 7.5), "y0": 0.02 * k, "theta0": 0.03 * k}
        for name, value in start.items():
            assert ex.real_initial_value(w, wv[name], value), name
        for name, value in {**GAINS, "setpoint": 0.1 + 0.01 * k}.items():
            assert ex.real_initial_value(c, cv[name], value), name
        for name in WORLD_OUTPUTS:
            self.observer.start_time_series(w, wv[name], CosimVariableType.REAL)
        self.observer.start_time_series(c, cv["u"], CosimVariableType.REAL)

    def step(self) -> None:
        # The first step call initialises (sample 0 at t = 0) and then steps: STEPS + 1 calls
        # give samples 0..STEPS (as test_robot_world.py observes).
        assert self.execution.step(STEPS + 1), get_last_error_message()

    def samples(self) -> dict[int, np.ndarray]:
        """Per pair: the observed series (x, y, theta, v, u) over steps 0..STEPS, as raw bits."""
        out = {}
        for k, (w, c) in self.index.items():
            series = [(w, self.wv[n]) for n in WORLD_OUTPUTS] + [(c, self.cv["u"])]
            rows = []
            # Asked for one sample more than exist: libcosim returns the steps it recorded.
            for slave, vr in series:
                _, steps, values = self.observer.time_series_real_samples(slave, vr, 0, STEPS + 2)
                assert list(steps) == list(range(STEPS + 1)), (k, slave, vr)
                rows.append(np.asarray(values, dtype=np.float64))
            out[k] = np.array(rows).view(np.uint64)
        return out


@pytest.fixture(scope="module")
def one_at_a_time(robot_world_path, fmu_path) -> dict[int, np.ndarray]:
    """The truth of both tests: each pair alone in an execution of its own, one after the
    other."""
    log_output_level(CosimLogLevel.ERROR)
    world, controller = robot_world_path, fmu_path
    started = time.perf_counter()
    result = {}
    for k in range(PAIRS):
        alone = Pairs(world, controller, [k])
        alone.step()
        result.update(alone.samples())
    print(f"{PAIRS} one-pair executions one at a time: {time.perf_counter() - started:.2f} s")
    return result


def assert_same_bits(got: dict[int, np.ndarray], alone: dict[int, np.ndarray], what: str) -> None:
    names = WORLD_OUTPUTS + ("u",)
    for k in range(PAIRS):
        diff = np.argwhere(got[k] != alone[k])
        if diff.size:
            row, step = diff[0]
            a, b = (x[k].view(np.float64)[row, step] for x in (got, alone))
            raise AssertionError(f"pair {k}, {names[row]} at step {step}: {a!r} {what}, {b!r} alone")
    # The pairs differ from each other: a value crossing from one to another would show.
    finals = {tuple(alone[k][:, -1]) for k in range(PAIRS)}
    assert len(finals) == PAIRS


def loaded_copies(name: str) -> set[str]:
    with open("/proc/self/maps") as maps:
        return {line.split()[-1] for line in maps if line.rstrip().endswith(f"/{name}")}


def test_sixteen_pairs_in_one_execution_equal_one_pair_per_execution(robot_world_path, fmu_path,
                                                                    one_at_a_time):
    started = time.perf_counter()
    together = Pairs(robot_world_path, fmu_path, list(range(PAIRS)))
    copies = len(loaded_copies("RobotWorld.so"))
    together.step()
    joint = together.samples()
    print(f"{PAIRS} pairs x {STEPS} steps in one execution ({together.pool_threads} pool thread(s), "
          f"{copies} loaded copies of RobotWorld.so): {time.perf_counter() - started:.2f} s")
    assert copies >= PAIRS, "libcosim loads a copy of the binary per slave"
    # libcosim's pool: hardware_concurrency() - 1 workers (see the module docs).
    assert together.pool_threads == (os.cpu_count() or 1) - 1
    assert_same_bits(joint, one_at_a_time, "in the 16-pair execution")


def test_sixteen_executions_on_threads_equal_the_executions_one_at_a_time(robot_world_path, fmu_path,
                                                                         one_at_a_time):
    executions = [Pairs(robot_world_path, fmu_path, [k]) for k in range(PAIRS)]
    barrier = threading.Barrier(PAIRS)
    intervals: list[tuple[float, float] | None] = [None] * PAIRS
    errors: list[BaseException] = []

    def run(k: int) -> None:
        try:
            barrier.wait()
            start = time.perf_counter()
            executions[k].step()
            intervals[k] = (start, time.perf_counter())
        except BaseException as e:  # noqa: BLE001 (re-raised in the main thread)
            errors.append(e)

    threads = [threading.Thread(target=run, args=(k,)) for k in range(PAIRS)]
    started = time.perf_counter()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    threaded_time = time.perf_counter() - started
    assert not errors, errors
    concurrent = {}
    for e in executions:
        concurrent.update(e.samples())
    del executions
    last_start = max(i[0] for i in intervals)
    first_end = min(i[1] for i in intervals)
    print(f"{PAIRS} one-pair executions stepped on {PAIRS} threads: {threaded_time:.2f} s, all "
          f"stepping together for {first_end - last_start:.3f} s")
    assert last_start < first_end, "the 16 threads' step calls did not overlap"
    assert_same_bits(concurrent, one_at_a_time, "on a thread")
