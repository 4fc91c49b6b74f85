//! The admissibility check every command passes before it leaves the navigator: the
//! chassis' exact footprint (a box's corners included), grown by half the safety margin, swept
//! over the commanded motion until the robot could have stopped, must not close in on any
//! hit point of the newest scan or any occupied cell of the map.
//!
//! # The motion and its stopping horizon
//! A command (v_d, θ_d) is read as the unicycle motion (v, ω): v = v_d, and ω = the measured
//! yaw rate, or, when θ_d asks a turn of more than [`TURN_TOLERANCE`], that turn's sign times
//! max(|ω|, [`MIN_TURN_RATE`]). The robot keeps it for the reaction time t_r
//! ([`REACTION_TIME`]: the loops' lag and a scan period) and then brakes at most as hard as
//! the wheels' grip lets it ([`Braking`]): each wheel's ground force is at most μMg/2, so
//! the speed falls at most at a = μg and the yaw rate at most at α = μMg·l/I_v (both wheels'
//! forces opposed, lever arm l). With a `[robot.motor]` the wheel torque is at most the
//! motor's stall torque τ = G k_t min(V_max/R, i_max) (braking against the back-EMF drives
//! more current, never less), and the wheel's inertia I_w keeps back its share: a is at most
//! 2τr/(Mr² + 2I_w) and α at most 2τrl/(I_v r² + 2I_w l²), whichever is lower. Braking v to
//! rest covers v²/(2a), which at speed v takes v/(2a): the motion is swept at constant (v, ω) for T = t_r + |v|/(2a) + |ω|/(2α), which
//! covers the braking distance and the braking turn.
//!
//! # The check
//! The poses of the sweep are taken every [`SWEEP_STEP`] of travel of the footprint's
//! farthest point. An obstacle point (a hit of the newest scan; the centre of an occupied
//! map cell) vetoes the command when, at some pose of the sweep, its distance to the
//! footprint is below half the safety margin ([`VETO_SHARE`]) and below its
//! distance now (a point the robot already is that close to and is not nearing does not
//! freeze it: backing away stays allowed). Every hit point is treated as possibly moving:
//! only the newest scan's hits are used, never older ones.
//!
//! # Moving obstacles
//! With `predict_motion` on, each confirmed mover ([`crate::tracking`]) is predicted at
//! constant velocity from its last scan: at the pose of the sweep at time t the footprint
//! must not come within the same veto distance of its disc at t (its radius grown by
//! [`PREDICTION_SLACK`] per second predicted, for the velocity's error), wherever the two are
//! closer than now. A mover that would come that close to the robot standing still is one
//! that drives into it: a motion that keeps farther from it than standing does still passes
//! if it does not touch the predicted disc at all (the way out of a mover's lane); every other
//! one is vetoed, and the robot stands, its heading held. A robot that cannot get out of the
//! way meets the mover at rest, where the contact is the mover's (a passive contact,
//! `rapier_world::PASSIVE_SPEED`): a motion that only softens the blow would still be hit,
//! and hit moving. Without a confirmed mover the check is the static one, step for step.
//!
//! # What the robot does on a veto
//! It keeps turning but stops driving, if the turn alone is admissible; else it stands, its
//! heading held. Standing is always allowed: a robot at rest does not move into a static
//! obstacle.
use super::{Command, Navigator};
use crate::grid::OccupancyGrid;
use crate::signals::{PlantOutputs, wrap_angle};
use rapier_world::{Chassis, WorldDescription};

/// The loops' reaction time before braking takes hold, s.
pub const REACTION_TIME: f64 = 0.4;
/// A heading set point further than this from θ counts as a commanded turn, rad.
pub const TURN_TOLERANCE: f64 = 0.05;
/// The smallest yaw rate a commanded turn is swept at, rad/s.
pub const MIN_TURN_RATE: f64 = 1.0;
/// Largest travel of the footprint's farthest point between two poses of a sweep, m.
pub const SWEEP_STEP: f64 = 0.01;
/// The share of the safety margin a swept footprint may not enter.
pub const VETO_SHARE: f64 = 0.5;
/// How far ahead a box standing or turning in place looks for a mover that could reach it
/// whichever way the mover turns, s: the reaction time and a turn's braking with the azimuth
/// loop's overshoot.
pub const FREEZE_HORIZON: f64 = 1.0;
/// Beyond the footprint's reach, map cells are gathered this far ahead, m.
const GATHER_SLACK: f64 = 1.0;
/// How fast a mover's predicted disc grows with the time it is predicted ahead (for the
/// error of its estimated velocity), m/s.
pub const PREDICTION_SLACK: f64 = 0.1;

/// The hardest braking the wheels' grip allows (see the module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Braking {
    /// Largest deceleration of the forward speed, μg, m/s².
    pub linear: f64,
    /// Largest deceleration of the yaw rate, μMg·l/I_v, rad/s².
    pub angular: f64,
}

impl Braking {
    /// The braking of the world's robot on its ground: the grip's, or less where a
    /// `[robot.motor]` cannot reach it (see the module docs).
    pub fn of_world(world: &WorldDescription) -> Braking {
        let f = world.max_wheel_force();
        let p = &world.robot;
        let grip = Braking {
            linear: 2.0 * f / p.mass,
            angular: 2.0 * f * p.l / p.inertia_v,
        };
        let Some(motor) = &p.motor else {
            return grip;
        };
        // The motor's least braking torque at the wheel is its stall torque at V_max:
        // reversing the supply against the back-EMF only drives more current. Of a wheel
        // torque τ, the wheel's own inertia keeps back a share: M v̇/2 = τ/r − I_w v̇/r², so
        // v̇ = 2 τ r/(M r² + 2 I_w), and likewise ω̇ = 2 τ r l/(I_v r² + 2 I_w l²).
        let tau = motor.stall_torque(motor.v_max);
        let (r, l) = (p.r, p.l);
        Braking {
            linear: grip
                .linear
                .min(2.0 * tau * r / (p.mass * r * r + 2.0 * p.inertia_w)),
            angular: grip
                .angular
                .min(2.0 * tau * r * l / (p.inertia_v * r * r + 2.0 * p.inertia_w * l * l)),
        }
    }

    /// The sweep time of the motion (v, ω): t_r + |v|/(2a) + |ω|/(2α), s.
    pub fn horizon(&self, v: f64, omega: f64) -> f64 {
        REACTION_TIME + v.abs() / (2.0 * self.linear) + omega.abs() / (2.0 * self.angular)
    }
}

/// The occupied cells near the robot: their centres, gathered at a tick.
#[derive(Debug, Clone, Default)]
pub(super) struct NearCells {
    /// Where they were gathered, m.
    at: [f64; 2],
    /// Within this distance of `at`, m.
    radius: f64,
    /// The cell centres.
    pub(super) centres: Vec<[f64; 2]>,
}

impl NearCells {
    /// The occupied cells of `grid` within `radius` of `at`.
    pub(super) fn gather(grid: &OccupancyGrid, at: [f64; 2], radius: f64) -> NearCells {
        let g = grid.geometry();
        let r = g.resolution;
        let span = |lo: f64, c: f64, n: usize| {
            let a = ((c - radius - lo) / r).floor().max(0.0) as usize;
            let b = (((c + radius - lo) / r).ceil().max(0.0) as usize).min(n);
            a..b
        };
        let mut centres = Vec::new();
        for j in span(g.y_min, at[1], g.ny) {
            for i in span(g.x_min, at[0], g.nx) {
                if grid.is_occupied(i, j) {
                    let c = g.center(i, j);
                    if (c[0] - at[0]).hypot(c[1] - at[1]) <= radius + r {
                        centres.push(c);
                    }
                }
            }
        }
        NearCells {
            at,
            radius,
            centres,
        }
    }

    /// Whether every cell within `reach` of `p` is among these.
    fn covers(&self, p: [f64; 2], reach: f64) -> bool {
        (p[0] - self.at[0]).hypot(p[1] - self.at[1]) + reach <= self.radius
    }
}

/// Signed distance from a point (ahead f, left l, robot frame) to the chassis, m.
fn gap(chassis: &Chassis, f: f64, l: f64) -> f64 {
    match *chassis {
        Chassis::Disc { radius } => f.hypot(l) - radius,
        Chassis::Box {
            half_length,
            half_width,
        } => {
            let (dx, dy) = (f.abs() - half_length, l.abs() - half_width);
            if dx > 0.0 || dy > 0.0 {
                dx.max(0.0).hypot(dy.max(0.0))
            } else {
                dx.max(dy)
            }
        }
    }
}

/// The poses (x, y, sin θ, cos θ) of the unicycle motion (v, ω) from `o` over `horizon`, one
/// every `step` of travel of a point at distance `radius` from the centre (at least one).
pub(super) fn sweep(
    o: &PlantOutputs,
    v: f64,
    omega: f64,
    horizon: f64,
    radius: f64,
    step: f64,
) -> Vec<[f64; 4]> {
    let travel = (v.abs() + omega.abs() * radius) * horizon;
    let n = ((travel / step).ceil() as usize).clamp(1, 2000);
    (1..=n)
        .map(|k| {
            let t = horizon * k as f64 / n as f64;
            let theta = o.theta + omega * t;
            // The chord of the arc: exact for ω = 0, and within step of the arc otherwise.
            let mid = o.theta + 0.5 * omega * t;
            let (x, y) = (o.x + v * t * mid.cos(), o.y + v * t * mid.sin());
            let (s, c) = theta.sin_cos();
            [x, y, s, c]
        })
        .collect()
}

/// Whether the chassis grown by `grow`, at any of `poses`, comes closer than `grow` to a
/// point that it is now farther from (see the module docs).
pub(super) fn sweep_meets(
    chassis: &Chassis,
    o: &PlantOutputs,
    poses: &[[f64; 4]],
    grow: f64,
    reach: f64,
    points: impl Iterator<Item = [f64; 2]>,
) -> bool {
    let (s0, c0) = o.theta.sin_cos();
    let local = |p: [f64; 2], x: f64, y: f64, s: f64, c: f64| {
        let (dx, dy) = (p[0] - x, p[1] - y);
        gap(chassis, dx * c + dy * s, -dx * s + dy * c)
    };
    for p in points {
        let (dx, dy) = (p[0] - o.x, p[1] - o.y);
        if dx * dx + dy * dy > reach * reach {
            continue;
        }
        let now = local(p, o.x, o.y, s0, c0);
        let meets = poses.iter().any(|&[x, y, s, c]| {
            let later = local(p, x, y, s, c);
            later < grow && later < now - 1e-4
        });
        if meets {
            return true;
        }
    }
    false
}

impl Navigator {
    /// Whether the motion (v, ω) swept to its stopping horizon meets an obstacle point of the
    /// newest scan or the map (see the module docs).
    pub(super) fn stopping_sweep_meets(&mut self, o: &PlantOutputs, v: f64, omega: f64) -> bool {
        let horizon = self.braking.horizon(v, omega);
        let grow = VETO_SHARE * self.safety.safety_margin;
        let radius = self.footprint.bounding_radius();
        // A point farther than R + grow + |v|·T from the centre is farther than grow from
        // every pose (the centre moves by at most |v|·T); the slack covers rounding.
        let reach = (radius + grow + v.abs() * horizon) * (1.0 + 1e-9) + 1e-9;
        let here = [o.x, o.y];
        // A map cell counts at its centre. It is occupied when an obstacle overlaps it, so half
        // its diagonal would bound how much closer the obstacle may reach; counting that made
        // turns in place the planner had checked with that margin fail in pillar fields (box
        // pillars, sensed map: median time ratio 1.465 against 1.356). The newest scan's exact
        // hit points carry the guarantee.
        if !self.near_cells.covers(here, reach) {
            self.near_cells = NearCells::gather(self.map.occupancy(), here, reach + GATHER_SLACK);
        }
        let poses = sweep(o, v, omega, horizon, radius, SWEEP_STEP);
        let hits = self.hits.iter().copied();
        let cells = self.near_cells.centres.iter().copied();
        sweep_meets(&self.footprint, o, &poses, grow, reach, hits.chain(cells))
    }

    /// The smallest gap between the footprint swept over the motion (v, ω) to its stopping
    /// horizon and a mover's predicted disc at the same time, among the poses at which the two
    /// are closer than now: +∞ when none closes in (see the module docs).
    fn mover_gap(&self, o: &PlantOutputs, v: f64, omega: f64) -> f64 {
        let horizon = self.braking.horizon(v, omega);
        let radius = self.footprint.bounding_radius();
        let poses = sweep(o, v, omega, horizon, radius, SWEEP_STEP);
        let n = poses.len() as f64;
        let (s0, c0) = o.theta.sin_cos();
        let gap_at = |m: &crate::tracking::Track, t: f64, [x, y, s, c]: [f64; 4]| {
            let p = m.predicted(self.now + t);
            let (dx, dy) = (p[0] - x, p[1] - y);
            let slack = PREDICTION_SLACK * (self.now + t - m.time).max(0.0);
            gap(&self.footprint, dx * c + dy * s, -dx * s + dy * c) - m.radius - slack
        };
        let mut worst = f64::INFINITY;
        for m in self.movers() {
            let now = gap_at(m, 0.0, [o.x, o.y, s0, c0]);
            for (k, &pose) in poses.iter().enumerate() {
                let later = gap_at(m, horizon * (k + 1) as f64 / n, pose);
                if later < now - 1e-4 {
                    worst = worst.min(later);
                }
            }
        }
        worst
    }

    /// Whether a mover vetoes the motion (v, ω): its predicted disc comes within the veto
    /// distance of the swept footprint. When even standing cannot keep clear of it, a motion
    /// that keeps farther than standing passes only if it does not touch the predicted disc
    /// at all; else the robot stands (see the module docs).
    fn mover_vetoes(&self, o: &PlantOutputs, v: f64, omega: f64) -> bool {
        let worst = self.mover_gap(o, v, omega);
        worst < VETO_SHARE * self.safety.safety_margin
            && (worst <= 0.0 || worst < self.mover_gap(o, 0.0, o.omega))
    }

    /// Whether turning in place moves the footprint (every chassis but a disc).
    fn turn_moves_footprint(&self) -> bool {
        !matches!(self.footprint, Chassis::Disc { .. })
    }

    /// Whether a mover could reach the footprint standing where it is within
    /// [`FREEZE_HORIZON`], whichever way it turns (a random walk or a bounce turns it): its
    /// disc, grown by the safety margin, is within (its speed + [`PREDICTION_SLACK`]) ·
    /// [`FREEZE_HORIZON`] of the footprint's bounding circle.
    fn mover_within_reach(&self, o: &PlantOutputs) -> bool {
        let radius = self.footprint.bounding_radius() + self.safety.safety_margin;
        self.movers().any(|m| {
            let p = m.predicted(self.now);
            let speed = m.velocity[0].hypot(m.velocity[1]) + PREDICTION_SLACK;
            (p[0] - o.x).hypot(p[1] - o.y) - radius - m.radius < speed * FREEZE_HORIZON
        })
    }

    /// Whether the static check, or with `movers` a mover, vetoes the motion (v, ω).
    fn refused(&mut self, o: &PlantOutputs, v: f64, omega: f64, movers: bool) -> bool {
        self.stopping_sweep_meets(o, v, omega) || (movers && self.mover_vetoes(o, v, omega))
    }

    /// The command made admissible (see the module docs).
    pub(super) fn admit(&mut self, mut command: Command, o: &PlantOutputs) -> Command {
        if !self.spec.safety_check {
            return command;
        }
        let v = if command.sample.v_d.is_finite() {
            command.sample.v_d
        } else {
            0.0
        };
        let turn = wrap_angle(command.sample.theta_d - o.theta);
        let omega = if turn.abs() > TURN_TOLERANCE {
            turn.signum() * o.omega.abs().max(MIN_TURN_RATE)
        } else {
            o.omega
        };
        let movers = self.predicting();
        if movers && v == 0.0 && self.turn_moves_footprint() && self.mover_within_reach(o) {
            // A box that turns moves its footprint: with a mover able to reach it, it stands,
            // its heading held where it was when the mover came within reach.
            self.vetoes += 1;
            self.stopping = true;
            command.sample.theta_d = *self.freeze.get_or_insert(o.theta);
            command.steering = true;
            return command;
        }
        self.freeze = None;
        if !self.refused(o, v, omega, movers) {
            return command;
        }
        self.vetoes += 1;
        if v != 0.0 && !self.refused(o, 0.0, omega, movers) {
            command.sample.v_d = 0.0;
            command.steering = true;
            return command;
        }
        self.stopping = true;
        command.sample.v_d = 0.0;
        command.sample.theta_d = *self.hold.get_or_insert(o.theta);
        command.steering = true;
        command
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn at(x: f64, y: f64, theta: f64, omega: f64) -> PlantOutputs {
        PlantOutputs {
            v: 0.0,
            theta,
            omega,
            x,
            y,
        }
    }

    #[test]
    fn braking_is_the_grip_limit() {
        // The paper's robot on μ = 0.8: a = μ g = 7.848 m/s²; α = μ M g l / I_v.
        let w = WorldDescription::default();
        let b = Braking::of_world(&w);
        assert!((b.linear - w.mu * w.g).abs() < 1e-12);
        let alpha = w.mu * w.robot.mass * w.g * w.robot.l / w.robot.inertia_v;
        assert!((b.angular - alpha).abs() < 1e-9 * alpha);
        // v = 0.5 m/s and ω = 2 rad/s: T = 0.4 + 0.5/(2a) + 2/(2α).
        let t = b.horizon(0.5, -2.0);
        assert!((t - (0.4 + 0.25 / b.linear + 1.0 / b.angular)).abs() < 1e-12);
    }

    /// The paper's robot with a current-limited motor whose stall torque (G k_t i_max =
    /// 10 · 0.03 · 3 = 0.9 N m) is below its grip, driven by rapier at ±V_max.
    fn motor_world() -> WorldDescription {
        let mut w = WorldDescription::default();
        w.robot.motor = Some(rapier_world::DcMotor {
            v_max: 12.0,
            resistance: 1.5,
            torque_constant: 0.03,
            gear_ratio: 10.0,
            current_limit: 3.0,
            inductance: 0.0,
        });
        w
    }

    /// Drive rapier's robot with (u_r, u_l) for `spin_up` s, then with the reverse until the
    /// `rate` (forward speed or yaw rate) changes sign: (the rate at the switch, how far it
    /// went after it: metres or radians).
    fn brake_in_rapier(
        w: &WorldDescription,
        u: [f64; 2],
        spin_up: f64,
        rate: impl Fn(&rapier_world::World) -> f64,
        travel: impl Fn(&rapier_world::World) -> f64,
    ) -> (f64, f64) {
        let dt = 1e-3;
        let mut world = rapier_world::World::new(w).unwrap();
        for _ in 0..(spin_up / dt) as usize {
            world.step(u[0], u[1], dt).unwrap();
        }
        let (rate0, from) = (rate(&world), travel(&world));
        let mut steps = 0;
        while rate(&world) * rate0 > 0.0 && steps < 100_000 {
            world.step(-u[0], -u[1], dt).unwrap();
            steps += 1;
        }
        (rate0, (travel(&world) - from).abs())
    }

    #[test]
    fn a_motor_weaker_than_the_grip_bounds_the_braking_and_rapier_stops_within_it() {
        let w = motor_world();
        let b = Braking::of_world(&w);
        // By hand, the paper's robot (M = 24, r = 0.057, l = 0.36, I_v = 0.4732, I_w = 0.0198)
        // and τ = 0.9 N m: a = 2·0.9·0.057/(24·0.057² + 2·0.0198) = 0.87263 m/s² against the
        // grip's μg = 7.848; α = 2·0.9·0.057·0.36/(0.4732·0.057² + 2·0.0198·0.36²) =
        // 5.53797 rad/s² against μMg·l/I_v = 143.29.
        assert!((b.linear - 0.872_627).abs() < 1e-6, "{}", b.linear);
        assert!((b.angular - 5.537_974).abs() < 1e-6, "{}", b.angular);
        // Physics: braking at −V_max from full speed stops within v²/(2a) (viscous friction
        // and the back-EMF only help), and the bound is not loose by more than a factor 2.
        let (v0, d) = brake_in_rapier(&w, [12.0, 12.0], 3.0, |r| r.forward_speed(), |r| r.pose().x);
        let bound = v0 * v0 / (2.0 * b.linear);
        assert!(v0 > 0.2, "spun up to {v0} m/s");
        assert!(
            d <= bound * 1.01 + 1e-3 && d > 0.5 * bound,
            "stopped in {d} m, bound {bound} m"
        );
        let (w0, turned) =
            brake_in_rapier(&w, [12.0, -12.0], 3.0, |r| r.omega(), |r| r.pose().theta);
        let bound = w0 * w0 / (2.0 * b.angular);
        assert!(w0.abs() > 0.5, "spun up to {w0} rad/s");
        assert!(
            turned <= bound * 1.01 + 1e-3 && turned > 0.5 * bound,
            "stopped turning in {turned} rad, bound {bound} rad"
        );
    }

    #[test]
    fn a_box_corner_sweeps_into_a_point_the_disc_would_miss() {
        // A 0.6 × 0.4 m box turning in place: its corners reach √(0.3² + 0.2²) = 0.3606 m,
        // the front-left one at atan(0.2/0.3) = 33.7°. A point 0.33 m out at 45° lies beside
        // the long side: 0.33 sin 45° − 0.2 = 0.0333 m from the box. Turning left brings that
        // corner across it; turning right takes it away.
        let chassis = Chassis::Box {
            half_length: 0.3,
            half_width: 0.2,
        };
        let o = at(0.0, 0.0, 0.0, 0.0);
        let (s, c) = std::f64::consts::FRAC_PI_4.sin_cos();
        let p = [0.33 * c, 0.33 * s];
        let now = gap(&chassis, p[0], p[1]);
        assert!((now - (0.33 * s - 0.2)).abs() < 1e-12, "{now}");
        let turning = sweep(&o, 0.0, 1.0, 0.5, 0.3606, 0.01);
        assert!(sweep_meets(
            &chassis,
            &o,
            &turning,
            0.0,
            1.0,
            [p].into_iter()
        ));
        // Turning the other way takes the corner at −33.7° away from it.
        let away = sweep(&o, 0.0, -1.0, 0.5, 0.3606, 0.01);
        assert!(!sweep_meets(&chassis, &o, &away, 0.0, 1.0, [p].into_iter()));
        // The inscribed disc of the same box (radius 0.2) misses it either way: rotation
        // does not move a disc.
        let disc = Chassis::Disc { radius: 0.2 };
        assert!(!sweep_meets(&disc, &o, &turning, 0.0, 1.0, [p].into_iter()));
    }

    #[test]
    fn a_point_behind_stops_a_reverse_not_a_forward_motion() {
        let chassis = Chassis::Disc { radius: 0.3 };
        let o = at(1.0, 1.0, 0.0, 0.0);
        let p = [0.5, 1.0];
        // Reversing at 0.2 m/s for 1 s closes the 0.2 m gap; driving forward opens it.
        let back = sweep(&o, -0.2, 0.0, 1.0, 0.3, 0.01);
        let ahead = sweep(&o, 0.2, 0.0, 1.0, 0.3, 0.01);
        let pts = || [p].into_iter();
        assert!(sweep_meets(&chassis, &o, &back, 0.05, 2.0, pts()));
        assert!(!sweep_meets(&chassis, &o, &ahead, 0.05, 2.0, pts()));
        // Within the margin already and not nearing: standing and driving away stay allowed.
        let close = at(0.85, 1.0, 0.0, 0.0);
        let still = sweep(&close, 0.0, 0.0, 1.0, 0.3, 0.01);
        assert!(!sweep_meets(&chassis, &close, &still, 0.1, 2.0, pts()));
    }

    #[test]
    fn gathered_cells_are_the_occupied_ones_in_range() {
        use crate::grid::{GridGeometry, Rect};
        let geometry = GridGeometry::new(
            Rect {
                x_min: 0.0,
                y_min: 0.0,
                x_max: 2.0,
                y_max: 2.0,
            },
            0.1,
        )
        .expect("a valid grid");
        let mut grid = OccupancyGrid::empty(geometry);
        grid.set(2, 2, true); // centre (0.25, 0.25)
        grid.set(15, 15, true); // centre (1.55, 1.55)
        let near = NearCells::gather(&grid, [0.3, 0.3], 0.5);
        assert_eq!(near.centres.len(), 1);
        assert!((near.centres[0][0] - 0.25).abs() < 1e-12);
        assert!(near.covers([0.3, 0.3], 0.4) && !near.covers([0.3, 0.3], 0.6));
        assert_eq!(NearCells::gather(&grid, [0.3, 0.3], 2.0).centres.len(), 2);
    }
}
