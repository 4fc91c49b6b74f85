""""My controller, your world": a third party's pythonfmu controller drives RobotWorld.fmu.

The controller is ``tests/interop/ThirdPartyController.py``, a pythonfmu 0.7.0 ``Fmi2Slave``
written without any of the project's code (waypoint sequencer, free-corridor avoidance from
the 36 range rays, PI speed loop, PD heading loop; see its docstring). It is built here with
``pythonfmu build -f … --dest <tmp>``. The world is ``RobotWorld.fmu`` packaged for the
scenario ``square_obstacles`` (``$FOPID_ROBOT_WORLD_FMU``, conftest fixture
``robot_world_path``): a 4 m square path (4,0) → (4,4) → (0,4) → (0,0) from the origin with a
circle, a box and a triangle on it.

The closed loop is run once (module fixture) by a master written here on fmpy's low-level
``FMU2Slave`` (both FMUs extracted with ``fmpy.extract``), with a fixed communication step
h = 1 ms (the scenario's ``communication_step``) and the Gauss–Seidel order

    read world outputs → set controller inputs → read controller outputs → set world inputs
    → doStep(world) → doStep(controller).

A pythonfmu slave computes its outputs inside ``do_step``, so the ``u_v``, ``u_phi`` read at
t_k were computed from the world outputs at t_(k−1): the controller is a sampled controller
with one step (1 ms) of computational delay, held over the step. Measured cost on the 2-core
test machine: ≈ 50–70 µs per communication step for both FMUs, so the ≈ 65 s run (≈ 67 000
steps) takes ≈ 4–5 s of wall time; h = 1 ms is kept (no need for a coarser step).

Everything the third party needs to configure comes from the world's own published data: the
scenario file inside the world FMU (``resources/scenario.toml``) gives the waypoints, the ray
fan (count, fov, max_range), the chassis radius and the duration; the assertions compare the
run against physical truths of that scenario, never against the project's own controller.
"""

from __future__ import annotations

import math
import pathlib
import subprocess
import sys
import time
import tomllib
from dataclasses import dataclass

import numpy as np
import pytest

import fmpy
from fmpy.fmi2 import FMU2Slave

from helpers import FMI2_ERROR, LOGBOOK, LogRecord, make_callbacks

CONTROLLER_SOURCE = pathlib.Path(__file__).resolve().parents[1] / "interop" / "ThirdPartyController.py"
H = 1e-3
"""Communication step, s: the scenario's ``communication_step`` (checked below)."""
HOLD = 2.0
"""Simulated time the loop keeps running after the robot has come to rest at the goal, s."""
REST_SPEED = 1e-3
"""|v| below which the robot counts as at rest, m/s."""
GOAL_TOLERANCE = 0.15
"""Required final distance from the last waypoint, m (the brief's figure)."""
CORNER_TOLERANCE = 0.5
"""Every waypoint must be passed within this distance, m."""
RESIDUAL_LIMIT = 1e-3
"""Bound on the nonholonomic residual |ẋ sinθ − ẏ cosθ|, m/s."""


# ------------------------------------------------------------------------------- the two FMUs
class Slave:
    """An FMI 2.0 co-simulation instance on fmpy's ``FMU2Slave``, variables addressed by name.

    Its logger is the suite's (helpers.make_callbacks): messages land in ``self.log``.
    """

    def __init__(self, archive: pathlib.Path, unzipdir: pathlib.Path, name: str) -> None:
        fmpy.extract(str(archive), unzipdir=str(unzipdir))
        self.unzipdir = unzipdir
        self.md = fmpy.read_model_description(str(unzipdir / "modelDescription.xml"))
        self.vr = {v.name: v.valueReference for v in self.md.modelVariables}
        self.types = {v.name: v.type for v in self.md.modelVariables}
        self.env_id, self.log = LOGBOOK.channel()
        self.callbacks = make_callbacks(self.env_id)
        self.slave = FMU2Slave(guid=self.md.guid, unzipDirectory=str(unzipdir),
                               modelIdentifier=self.md.coSimulation.modelIdentifier,
                               instanceName=name)
        self.slave.instantiate(callbacks=self.callbacks, loggingOn=False)

    def refs(self, names: list[str]) -> list[int]:
        """Value references of ``names`` (KeyError for an undeclared variable)."""
        return [self.vr[n] for n in names]

    def set_reals(self, **values: float) -> None:
        """fmi2SetReal by name."""
        for name, value in values.items():
            assert self.types[name] == "Real", name
            self.slave.setReal([self.vr[name]], [float(value)])

    def get_real(self, name: str) -> float:
        """fmi2GetReal of one variable."""
        return self.slave.getReal([self.vr[name]])[0]

    def errors(self) -> list[LogRecord]:
        """Logged records with status fmi2Error or worse."""
        return [r for r in self.log if r.status >= FMI2_ERROR]

    def close(self) -> None:
        """fmi2Terminate and fmi2FreeInstance (the library stays loaded)."""
        self.slave.terminate()
        self.slave.freeInstance()


@dataclass
class Run:
    """The recorded closed loop: one row per communication point t_k = k·h."""

    scenario: dict
    t: np.ndarray
    x: np.ndarray
    y: np.ndarray
    theta: np.ndarray
    v: np.ndarray
    min_clearance: np.ndarray
    goal_distance: np.ndarray
    collisions: np.ndarray
    ranges: np.ndarray
    u: np.ndarray
    arrival_time: float
    rest_time: float
    wall_time: float
    world_errors: list[LogRecord]
    controller_errors: list[LogRecord]


@pytest.fixture(scope="module")
def controller_fmu(tmp_path_factory: pytest.TempPathFactory) -> pathlib.Path:
    """ThirdPartyController.fmu built by ``pythonfmu build -f … --dest <tmp>`` (the venv's
    ``pythonfmu``, next to the running interpreter)."""
    tool = pathlib.Path(sys.executable).parent / "pythonfmu"
    assert tool.is_file(), f"{tool} missing: the venv has no pythonfmu"
    dest = tmp_path_factory.mktemp("third_party")
    built = subprocess.run([str(tool), "build", "-f", str(CONTROLLER_SOURCE), "--dest", str(dest)],
                           capture_output=True, text=True, timeout=120)
    assert built.returncode == 0, f"pythonfmu build failed:\n{built.stdout}\n{built.stderr}"
    archive = dest / "ThirdPartyController.fmu"
    assert archive.is_file(), f"pythonfmu built no {archive.name}: {sorted(dest.iterdir())}"
    return archive


@pytest.fixture(scope="module")
def run(robot_world_path: pathlib.Path, controller_fmu: pathlib.Path,
        tmp_path_factory: pytest.TempPathFactory) -> Run:
    """The closed loop of the two FMUs, from t = 0 until the robot has rested at the goal for
    ``HOLD`` s (or the scenario's duration is over)."""
    root = tmp_path_factory.mktemp("loop")
    world = Slave(robot_world_path, root / "world", "world")
    ctrl = Slave(controller_fmu, root / "controller", "third_party")
    scenario = tomllib.loads((world.unzipdir / "resources" / "scenario.toml").read_text())
    duration = float(scenario["duration"])
    assert scenario["communication_step"] == H
    sensors = scenario["world"]["sensors"]
    count = int(sensors["count"])
    waypoints = scenario["reference"]["waypoints"]["waypoints"]
    assert len(waypoints) == 4, "the controller has four waypoint parameters"

    # Configure the third party's controller from the world's published scenario.
    ctrl.set_reals(fov=sensors["fov"], max_range=sensors["max_range"],
                   robot_radius=scenario["world"]["chassis"]["radius"],
                   **{f"wp{i}_{axis}": p[j] for i, p in enumerate(waypoints)
                      for j, axis in enumerate("xy")})
    pose = ["x", "y", "theta", "v"]
    rays = [f"range_{i}" for i in range(count)]
    w_out = world.refs(pose + rays)
    c_in = ctrl.refs(pose + rays)
    c_out = ctrl.refs(["u_v", "u_phi"])
    w_in = world.refs(["u_v", "u_phi"])
    w_mon = world.refs(["min_clearance", "goal_distance"])
    w_coll = world.refs(["collisions"])
    c_arrived = ctrl.refs(["arrived"])

    for inst in (world, ctrl):
        inst.slave.setupExperiment(startTime=0.0, stopTime=duration)
        inst.slave.enterInitializationMode()
    world.slave.exitInitializationMode()
    ctrl.slave.setReal(c_in, world.slave.getReal(w_out))
    ctrl.slave.exitInitializationMode()

    rows: list[list[float]] = []
    colls: list[int] = []
    arrival = rest = math.nan
    k = 0
    t = 0.0
    started = time.perf_counter()
    while True:
        outputs = world.slave.getReal(w_out)
        ctrl.slave.setReal(c_in, outputs)
        u = ctrl.slave.getReal(c_out)
        world.slave.setReal(w_in, u)
        rows.append([t, *outputs, *world.slave.getReal(w_mon), *u])
        colls.append(world.slave.getInteger(w_coll)[0])
        if math.isnan(arrival) and ctrl.slave.getBoolean(c_arrived)[0]:
            arrival = t
        if not math.isnan(arrival) and math.isnan(rest) and abs(outputs[3]) < REST_SPEED:
            rest = t
        if (not math.isnan(rest) and t >= rest + HOLD - 1e-9) or t >= duration - 1e-9:
            break
        world.slave.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        ctrl.slave.doStep(currentCommunicationPoint=t, communicationStepSize=H)
        k += 1
        t = k * H
    wall = time.perf_counter() - started
    world_errors, ctrl_errors = world.errors(), ctrl.errors()
    world.close()
    ctrl.close()

    a = np.array(rows)
    n = 1 + len(pose)
    return Run(scenario=scenario, t=a[:, 0], x=a[:, 1], y=a[:, 2], theta=a[:, 3], v=a[:, 4],
               ranges=a[:, 5:n + count], min_clearance=a[:, n + count],
               goal_distance=a[:, n + count + 1], u=a[:, n + count + 2:],
               collisions=np.array(colls), arrival_time=arrival, rest_time=rest,
               wall_time=wall, world_errors=world_errors, controller_errors=ctrl_errors)


# ------------------------------------------------------------------------ geometry of the world
def _polygon_distance(px: np.ndarray, py: np.ndarray, vertices: np.ndarray) -> np.ndarray:
    """Distance from the points (px, py) to a convex polygon (0 inside): the smallest
    distance to its edges, zeroed where the point is on the inner side of every edge."""
    best = np.full(px.shape, np.inf)
    inside = np.ones(px.shape, dtype=bool)
    n = len(vertices)
    orientation = np.sign(sum(vertices[i, 0] * vertices[(i + 1) % n, 1]
                              - vertices[(i + 1) % n, 0] * vertices[i, 1] for i in range(n)))
    for i in range(n):
        (ax, ay), (bx, by) = vertices[i], vertices[(i + 1) % n]
        ex, ey = bx - ax, by - ay
        s = np.clip(((px - ax) * ex + (py - ay) * ey) / (ex * ex + ey * ey), 0.0, 1.0)
        best = np.minimum(best, np.hypot(px - ax - s * ex, py - ay - s * ey))
        inside &= orientation * (ex * (py - ay) - ey * (px - ax)) >= 0.0
    return np.where(inside, 0.0, best)


def obstacle_clearance(scenario: dict, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Chassis-to-obstacle clearance at every sample, from the scenario's geometry alone:
    min over the obstacles of (distance from the chassis centre to the shape) − chassis radius.
    A circle's distance is |p − c| − r; a box is the polygon of its four corners
    c ± R(angle)·(±hx, ±hy); a polygon is its vertices."""
    radius = scenario["world"]["chassis"]["radius"]
    clearance = np.full(x.shape, np.inf)
    for ob in scenario["world"]["obstacles"]:
        if ob["shape"] == "circle":
            (cx, cy), r = ob["center"], ob["radius"]
            d = np.hypot(x - cx, y - cy) - r
        elif ob["shape"] == "box":
            (cx, cy), (hx, hy), ang = ob["center"], ob["half_extents"], ob.get("angle", 0.0)
            c, s = math.cos(ang), math.sin(ang)
            corners = np.array([[cx + c * ex - s * ey, cy + s * ex + c * ey]
                                for ex, ey in ((hx, hy), (-hx, hy), (-hx, -hy), (hx, -hy))])
            d = _polygon_distance(x, y, corners)
        else:
            assert ob["shape"] == "polygon", ob
            d = _polygon_distance(x, y, np.array(ob["vertices"], dtype=float))
        clearance = np.minimum(clearance, d - radius)
    return clearance


def wall_clearance(scenario: dict, x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Chassis-to-arena clearance: the walls' inner faces are the arena rectangle's sides."""
    arena, radius = scenario["world"]["arena"], scenario["world"]["chassis"]["radius"]
    return np.minimum.reduce([x - arena["x_min"], arena["x_max"] - x,
                              y - arena["y_min"], arena["y_max"] - y]) - radius


# ----------------------------------------------------------------------------------- the truths
def test_no_fmi_errors_and_loop_is_fast(run: Run) -> None:
    """Neither FMU logged an fmi2Error; the loop stayed within the suite's time budget (the
    whole run, ≈ 67 000 steps of both FMUs, in well under 60 s of wall time)."""
    assert not run.world_errors, run.world_errors[:5]
    assert not run.controller_errors, run.controller_errors[:5]
    assert run.wall_time < 45.0, f"closed loop took {run.wall_time:.1f} s of wall time"


def test_stops_at_the_last_waypoint_before_the_scenario_ends(run: Run) -> None:
    """The robot arrives and comes to rest within GOAL_TOLERANCE of the last waypoint, before
    the scenario's ``duration``, and then stays put.

    Derivation: the world's ``goal_distance`` output is |p − goal| with the goal at the last
    waypoint (0, 0), so it must equal hypot(x − 0, y − 0) computed from the pose outputs (to
    rounding) and both must be below 0.15 m. Resting means |v| < 1 mm/s; for HOLD = 2 s after
    that, a robot at rest with the controller braking moves less than a few millimetres
    (|v| < 1 mm/s decaying), so the displacement over the hold is bounded by 5 mm."""
    gx, gy = run.scenario["reference"]["waypoints"]["waypoints"][-1]
    assert (gx, gy) == (0.0, 0.0)
    distance = math.hypot(run.x[-1] - gx, run.y[-1] - gy)
    assert abs(run.goal_distance[-1] - distance) < 1e-9
    assert run.goal_distance[-1] < GOAL_TOLERANCE, f"final goal distance {run.goal_distance[-1]:.4f} m"
    assert distance < GOAL_TOLERANCE
    duration = run.scenario["duration"]
    assert run.arrival_time < duration, "the controller never reported arrival"
    assert run.rest_time < duration and run.t[-1] < duration
    hold = run.t >= run.rest_time
    assert np.max(np.abs(run.v[hold])) < REST_SPEED
    moved = np.hypot(run.x[hold] - run.x[hold][0], run.y[hold] - run.y[hold][0])
    assert moved.max() < 5e-3, f"moved {moved.max():.4f} m while at rest"


def test_touches_nothing(run: Run) -> None:
    """No contact at any time: ``collisions`` stays 0 at every step, the world's running
    minimum ``min_clearance`` stays > 0 throughout, and so does the clearance computed here
    from the scenario's shapes alone (obstacle_clearance, wall_clearance).

    The world's running minimum is the minimum over its steps of the distance from the chassis
    to the nearest fixed body (obstacles and arena walls), so it must agree with the minimum
    of our geometric clearance over the sampled poses (every step is sampled) to within 1 µm
    (rapier's f64 distance queries vs. the closed-form distances above; measured agreement
    ≈ 1e-16 m). A range ray starts at the chassis centre of the pose it was cast from, so its
    reading is at least the distance from there to the nearest body, i.e. chassis radius +
    clearance at that pose: min(range) − radius ≥ the run's minimum clearance > 0."""
    assert int(run.collisions.max()) == 0, f"{int(run.collisions.max())} collisions"
    assert np.all(run.min_clearance > 0.0), f"min_clearance {run.min_clearance.min():.4f} m"
    ours = obstacle_clearance(run.scenario, run.x, run.y)
    assert ours.min() > 0.0
    assert wall_clearance(run.scenario, run.x, run.y).min() > 0.0
    world_min = run.min_clearance[-1]
    expected = min(ours.min(), wall_clearance(run.scenario, run.x, run.y).min())
    assert abs(world_min - expected) < 1e-6, (world_min, expected)
    radius = run.scenario["world"]["chassis"]["radius"]
    assert run.ranges.min() - radius >= world_min - 1e-9, (run.ranges.min(), world_min)


def test_every_corner_passed_in_order(run: Run) -> None:
    """Each waypoint of the square is passed within CORNER_TOLERANCE = 0.5 m (the controller
    switches to the next one inside its 0.3 m switch radius), in the path's order: waypoint i
    is searched only after the passage of waypoint i − 1, so the last one, (0, 0), counts only
    on the way back (the start lies inside its circle too), and the closest approach within
    each passage is reported."""
    waypoints = run.scenario["reference"]["waypoints"]["waypoints"]
    start = 0
    for wx, wy in waypoints:
        d = np.hypot(run.x[start:] - wx, run.y[start:] - wy)
        near = np.flatnonzero(d < CORNER_TOLERANCE)
        assert near.size, f"waypoint ({wx}, {wy}) not passed after t = {run.t[start]:.2f} s " \
                          f"(closest {d.min():.3f} m)"
        first = int(near[0])
        leave = np.flatnonzero(d[first:] >= CORNER_TOLERANCE)
        end = first + (int(leave[0]) if leave.size else len(d) - first)
        assert d[first:end].min() < CORNER_TOLERANCE
        start += end


def test_world_obeys_the_rolling_constraint(run: Run) -> None:
    """The world's own physics with the third party's inputs: wheels that do not slip
    sideways keep the velocity along the heading, ẋ sinθ − ẏ cosθ = 0 (the nonholonomic
    constraint of a differential drive).

    Derivation of the check: with the forward differences ẋ ≈ Δx/h, ẏ ≈ Δy/h and θ taken at
    the middle of the step, (θ_k + θ_(k+1))/2, the residual of a circular arc (constant v, ω)
    is exactly zero (the chord bisects the heading change); what remains is O(h²·v·ω̇) plus
    any real lateral slip of rapier's contacts. Both are far below RESIDUAL_LIMIT = 1e-3 m/s
    (3 mrad of slip angle at 0.3 m/s). Samples in contact would be excluded, but there are none
    (test_touches_nothing): the mask keeps every step whose geometric clearance is positive."""
    dx = np.diff(run.x) / H
    dy = np.diff(run.y) / H
    mid = 0.5 * (run.theta[1:] + run.theta[:-1])
    residual = np.abs(dx * np.sin(mid) - dy * np.cos(mid))
    free = obstacle_clearance(run.scenario, run.x, run.y)[1:] > 0.0
    assert free.sum() == len(residual)
    assert residual[free].max() < RESIDUAL_LIMIT, f"max residual {residual[free].max():.2e} m/s"
    # The check has teeth: the robot really moved and turned (≈ 16 m of path, four corners).
    path = np.sum(np.hypot(np.diff(run.x), np.diff(run.y)))
    assert path > 16.0
    assert run.theta[-1] - run.theta[0] > math.pi


def test_heading_error_wrap() -> None:
    """The controller's heading-error wrap maps any angle to (−π, π] and keeps it congruent
    modulo 2π: both ends of the interval (±π → π) and a sweep of multiples of π/4 over
    ±6π, plus random angles, checked against the definition."""
    import importlib.util

    spec = importlib.util.spec_from_file_location("third_party_controller", CONTROLLER_SOURCE)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    wrap = module.wrap
    assert wrap(math.pi) == math.pi and wrap(-math.pi) == math.pi
    assert abs(wrap(1.5 * math.pi) + 0.5 * math.pi) < 1e-15
    angles = np.concatenate([np.arange(-24, 25) * math.pi / 4,
                             np.random.default_rng(7).uniform(-50.0, 50.0, 1000)])
    for a in angles:
        w = wrap(float(a))
        assert -math.pi < w <= math.pi, (a, w)
        turns = (a - w) / (2.0 * math.pi)
        assert abs(turns - round(turns)) < 1e-9, (a, w)
