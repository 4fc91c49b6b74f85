"""A third party's waypoint controller for a differential-drive robot, as a pythonfmu 0.7.0 FMU.

Written the way an outside user would: nothing of the fopid project is imported. All it
assumes about the robot world is its published interface: the pose ``x``, ``y``, ``theta``
(rad, not wrapped), the forward speed ``v`` and a ring of range rays ``range_0 … range_35``
cast from the robot's centre, ray i pointing at −fov/2 + i·fov/(N−1) from the heading. It
drives the world through the two mixed inputs ``u_v`` (common mode) and ``u_phi``
(differential mode: u_r = u_v + u_phi, u_l = u_v − u_phi).

Build: ``pythonfmu build -f ThirdPartyController.py --dest DIR`` → ``DIR/ThirdPartyController.fmu``.

Design (three layers, all in this file):

1. **Waypoint sequencer.** Targets ``wp0 … wp3`` in order; an intermediate waypoint counts as
   reached within ``switch_radius``. The last one is the goal: the robot slows down on the
   approach (v_ref ≤ approach_gain·distance), freezes its heading command inside
   ``freeze_radius`` (the bearing of a point under the robot is meaningless) and latches
   ``arrived`` within ``stop_radius`` or when the goal falls behind it while within
   ``freeze_radius``; from then on it only brakes.
2. **Reactive avoidance (free-corridor steering, every ``guidance_period``).** Each ray that
   hits something (range < max_range) is turned into a world point. A direction φ is *free*
   if no point lies in the corridor the robot's disc would sweep along φ over the lookahead
   L = min(lookahead, distance to the target): projection s ∈ (0, L + robot_radius] and
   perpendicular offset < robot_radius + margin. The command is the free direction closest
   to the target's bearing, searched in steps of ``heading_step``; once the robot has chosen
   a side to pass an obstacle it keeps that side unless the other one is better by more than
   ``side_hysteresis`` (no dithering in front of symmetric obstacles). If nothing is free the
   robot turns on the spot towards the direction away from the nearest point. The speed
   reference is cut when the heading error is large (turn first, then drive) and near
   obstacles in front.
3. **Loops (every step).** A PI on speed (with conditional integration against windup) gives
   ``u_v``; a PD on heading gives ``u_phi``: P on the heading error wrapped to (−π, π], D on
   the measured yaw rate (finite difference of θ, first-order filtered), so waypoint
   switches cause no derivative kick.

The outputs are computed in ``do_step`` from the inputs set before it and held until the next
step (a sampled controller: the master applies them over the following communication step).
"""

from __future__ import annotations

import math
from typing import Callable

from pythonfmu import Boolean, Fmi2Causality, Fmi2Slave, Fmi2Variability, Integer, Real

RAY_COUNT = 36
"""Number of range inputs (fixed: one FMU input per ray)."""

WAYPOINTS = ((4.0, 0.0), (4.0, 4.0), (0.0, 4.0), (0.0, 0.0))
"""Default waypoints: a 4 m square from the origin, counter-clockwise, back home."""


def wrap(angle: float) -> float:
    """``angle`` wrapped to (−π, π]."""
    wrapped = math.fmod(angle + math.pi, 2.0 * math.pi)
    if wrapped <= 0.0:
        wrapped += 2.0 * math.pi
    return wrapped - math.pi


def clamp(value: float, low: float, high: float) -> float:
    """``value`` limited to [low, high]."""
    return low if value < low else high if value > high else value


class ThirdPartyController(Fmi2Slave):
    """Waypoint follower with free-corridor obstacle avoidance, PI speed and PD heading loops."""

    author = "A. Third-Party"
    description = ("Waypoint follower for a differential-drive robot: free-corridor avoidance "
                   "from range rays, PI speed loop (u_v) and PD heading loop (u_phi)")

    def __init__(self, **kwargs) -> None:
        super().__init__(**kwargs)
        # Inputs.
        self.x = 0.0
        self.y = 0.0
        self.theta = 0.0
        self.v = 0.0
        self.ranges = [4.0] * RAY_COUNT
        # Outputs.
        self.u_v = 0.0
        self.u_phi = 0.0
        self.waypoint = 0
        self.arrived = False
        self.heading_ref = 0.0
        self.speed_ref = 0.0
        # Parameters: guidance.
        self.cruise_speed = 0.3
        self.switch_radius = 0.3
        self.stop_radius = 0.03
        self.freeze_radius = 0.2
        self.approach_gain = 0.6
        self.min_approach_speed = 0.04
        self.robot_radius = 0.42
        self.margin = 0.2
        self.lookahead = 0.8
        self.slow_distance = 0.6
        self.heading_step = math.radians(5.0)
        self.side_hysteresis = math.radians(25.0)
        self.turn_first = math.radians(50.0)
        self.guidance_period = 0.05
        self.fov = 6.1086523819801535
        self.max_range = 4.0
        # Parameters: loops.
        self.kp_v = 3.0
        self.ki_v = 6.0
        self.kp_h = 2.0
        self.kd_h = 0.3
        self.rate_filter = 0.02
        self.u_v_max = 2.0
        self.u_phi_max = 1.2
        # Waypoints (parameters wp<i>_x, wp<i>_y).
        for i, (wx, wy) in enumerate(WAYPOINTS):
            setattr(self, f"wp{i}_x", wx)
            setattr(self, f"wp{i}_y", wy)
        # Internal state.
        self._integral = 0.0
        self._rate = 0.0
        self._theta_prev: float | None = None
        self._next_guidance = 0.0
        self._side = 0
        self._frozen_heading: float | None = None

        real_in = dict(causality=Fmi2Causality.input)
        for name in ("x", "y", "theta", "v"):
            self.register_variable(Real(name, **real_in))
        for i in range(RAY_COUNT):
            self.register_variable(Real(f"range_{i}", **real_in,
                                        getter=self._range_getter(i), setter=self._range_setter(i)))
        out = dict(causality=Fmi2Causality.output)
        self.register_variable(Real("u_v", **out, description="Velocity loop output (common mode)"))
        self.register_variable(Real("u_phi", **out, description="Heading loop output (differential mode)"))
        self.register_variable(Real("heading_ref", **out, description="Commanded heading, rad (wrapped)"))
        self.register_variable(Real("speed_ref", **out, description="Speed reference, m/s"))
        discrete = dict(causality=Fmi2Causality.output, variability=Fmi2Variability.discrete)
        self.register_variable(Integer("waypoint", **discrete, description="Index of the current target"))
        self.register_variable(Boolean("arrived", **discrete, description="Latched at the last waypoint"))
        par = dict(causality=Fmi2Causality.parameter, variability=Fmi2Variability.tunable)
        for name in ("cruise_speed", "switch_radius", "stop_radius", "freeze_radius",
                     "approach_gain", "min_approach_speed", "robot_radius", "margin",
                     "lookahead", "slow_distance", "heading_step", "side_hysteresis",
                     "turn_first", "guidance_period", "fov", "max_range", "kp_v", "ki_v",
                     "kp_h", "kd_h", "rate_filter", "u_v_max", "u_phi_max"):
            self.register_variable(Real(name, **par))
        for i in range(len(WAYPOINTS)):
            self.register_variable(Real(f"wp{i}_x", **par))
            self.register_variable(Real(f"wp{i}_y", **par))

    # ------------------------------------------------------------------ variable accessors
    def _range_getter(self, i: int) -> Callable[[], float]:
        return lambda: self.ranges[i]

    def _range_setter(self, i: int) -> Callable[[float], None]:
        def setter(value: float) -> None:
            self.ranges[i] = value
        return setter

    def _waypoints(self) -> list[tuple[float, float]]:
        return [(getattr(self, f"wp{i}_x"), getattr(self, f"wp{i}_y")) for i in range(len(WAYPOINTS))]

    # ------------------------------------------------------------------------- guidance
    def _obstacle_points(self) -> list[tuple[float, float]]:
        """World coordinates of every ray hit (rays at max_range saw nothing)."""
        points = []
        last = RAY_COUNT - 1
        for i, d in enumerate(self.ranges):
            if d < self.max_range - 1e-6:
                a = self.theta - 0.5 * self.fov + self.fov * i / last
                points.append((self.x + d * math.cos(a), self.y + d * math.sin(a)))
        return points

    def _blocked(self, phi: float, points: list[tuple[float, float]], reach: float) -> bool:
        """True if a point lies in the corridor swept by the disc along ``phi`` over ``reach``."""
        c, s = math.cos(phi), math.sin(phi)
        half_width = self.robot_radius + self.margin
        for px, py in points:
            dx, dy = px - self.x, py - self.y
            along = dx * c + dy * s
            if 0.0 < along <= reach + self.robot_radius and abs(dy * c - dx * s) < half_width:
                return True
        return False

    def _steer(self, bearing: float, distance: float) -> tuple[float, float]:
        """(heading command, free distance ahead) from the target bearing and the last scan."""
        points = self._obstacle_points()
        reach = min(self.lookahead, distance)
        if not self._blocked(bearing, points, reach):
            self._side = 0
            return bearing, self._free_distance(bearing, points)
        steps = int(math.pi / self.heading_step)
        best: dict[int, float] = {}
        for side in (1, -1):
            for k in range(1, steps + 1):
                phi = bearing + side * k * self.heading_step
                if not self._blocked(phi, points, reach):
                    best[side] = k * self.heading_step
                    break
        if not best:
            # Boxed in: face away from the nearest point and creep (speed cut by turn_first).
            near = min(points, key=lambda p: math.hypot(p[0] - self.x, p[1] - self.y))
            phi = math.atan2(self.y - near[1], self.x - near[0])
            return phi, 0.0
        if self._side not in best:
            self._side = min(best, key=lambda side: best[side])
        other = -self._side
        if other in best and best[other] < best[self._side] - self.side_hysteresis:
            self._side = other
        phi = bearing + self._side * best[self._side]
        return phi, self._free_distance(phi, points)

    def _free_distance(self, phi: float, points: list[tuple[float, float]]) -> float:
        """Distance the disc can travel along ``phi`` before the corridor meets a point."""
        c, s = math.cos(phi), math.sin(phi)
        half_width = self.robot_radius + self.margin
        free = self.max_range
        for px, py in points:
            dx, dy = px - self.x, py - self.y
            along = dx * c + dy * s
            if along > 0.0 and abs(dy * c - dx * s) < half_width:
                free = min(free, along - self.robot_radius)
        return max(free, 0.0)

    def _guidance(self) -> None:
        """Update waypoint, heading command and speed reference from the pose and the scan."""
        waypoints = self._waypoints()
        last = len(waypoints) - 1
        tx, ty = waypoints[self.waypoint]
        distance = math.hypot(tx - self.x, ty - self.y)
        while self.waypoint < last and distance < self.switch_radius:
            self.waypoint += 1
            tx, ty = waypoints[self.waypoint]
            distance = math.hypot(tx - self.x, ty - self.y)
        bearing = math.atan2(ty - self.y, tx - self.x)
        final = self.waypoint == last
        if final and distance < self.freeze_radius:
            if self._frozen_heading is None:
                self._frozen_heading = self.heading_ref
            ahead = (tx - self.x) * math.cos(self.theta) + (ty - self.y) * math.sin(self.theta)
            if distance < self.stop_radius or ahead <= 0.0:
                self.arrived = True
            self.heading_ref = self._frozen_heading
            free = distance
        else:
            heading, free = self._steer(bearing, distance)
            self.heading_ref = wrap(heading)
        error = wrap(self.heading_ref - self.theta)
        speed = self.cruise_speed * max(0.0, 1.0 - abs(error) / self.turn_first)
        speed = min(speed, self.cruise_speed * clamp(free / self.slow_distance, 0.25, 1.0))
        if final:
            speed = min(speed, max(self.approach_gain * distance, self.min_approach_speed))
        self.speed_ref = 0.0 if self.arrived else speed

    # -------------------------------------------------------------------------- FMI hooks
    def exit_initialization_mode(self) -> None:
        self._theta_prev = self.theta
        self.heading_ref = self.theta

    def do_step(self, current_time: float, step_size: float) -> bool:
        if current_time + 1e-12 >= self._next_guidance and not self.arrived:
            self._guidance()
            self._next_guidance = current_time + self.guidance_period
        # Yaw rate: filtered finite difference of the (continuous) heading.
        prev = self.theta if self._theta_prev is None else self._theta_prev
        raw_rate = (self.theta - prev) / step_size
        alpha = step_size / (self.rate_filter + step_size)
        self._rate += alpha * (raw_rate - self._rate)
        self._theta_prev = self.theta
        # PD on heading (wrapped error), D on the measurement.
        error = wrap(self.heading_ref - self.theta)
        if self.arrived:
            error = 0.0
        self.u_phi = clamp(self.kp_h * error - self.kd_h * self._rate, -self.u_phi_max, self.u_phi_max)
        # PI on speed, integrating only while the output is not saturated the same way.
        speed_error = self.speed_ref - self.v
        if self.arrived:
            self._integral = 0.0
            self.u_v = clamp(-self.kp_v * self.v, -self.u_v_max, self.u_v_max)
            return True
        unsat = self.kp_v * speed_error + self.ki_v * (self._integral + speed_error * step_size)
        if abs(unsat) < self.u_v_max or unsat * speed_error < 0.0:
            self._integral += speed_error * step_size
        self.u_v = clamp(self.kp_v * speed_error + self.ki_v * self._integral, -self.u_v_max, self.u_v_max)
        return True
