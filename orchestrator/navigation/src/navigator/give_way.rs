//! Giving way to moving obstacles: the robot waits when its way ahead meets a mover's
//! predicted disc, yields when a mover comes at it while it stands, and replans around the
//! movers' swept region when the wait lasts.
//!
//! # Waiting
//! Each command that drives forward is checked against every confirmed mover
//! ([`crate::tracking`]) with its constant-velocity prediction over [`WAY_HORIZON`]: the robot,
//! moving at the commanded speed along its way (the path being followed, or the straight
//! segment to the waypoint), must keep its circumscribed radius plus the safety margin from
//! the mover's disc (grown by [`PREDICTION_SLACK`] per second of prediction) at each time,
//! wherever the two are closing in. If not, it waits (stands, its heading held, the stall clock
//! held too) and goes on as soon as going on passes the same check: when the mover has passed.
//!
//! # Yielding
//! A robot that stands (waiting, turning, recovering, at its goal) while a mover is predicted
//! to come within that distance of it in [`YIELD_HORIZON`] backs off straight on its heading
//! at the back-off speed, if the check behind it is clear and backing keeps it farther from
//! the mover than standing does. A mover faster than the back-off still reaches it: standing
//! cannot avoid a mover that drives into the robot, and yielding is best effort.
//!
//! # Replanning around a mover
//! A wait longer than [`WAIT_TIMEOUT`] replans with each mover's swept region over
//! [`SWEPT_HORIZON`] (its disc along its predicted track) marked occupied, except around the
//! robot itself. The plan holds, and the straight segment to the waypoint is not taken, for
//! [`SWEPT_HORIZON`]; a failed plan only waits on (a mover's region proves nothing about the
//! map).
use super::admissible::PREDICTION_SLACK;
use super::{BACKOFF_SPEED, Command, Navigator, distance};
use crate::grid::OccupancyGrid;
use crate::signals::{PlantOutputs, ReferenceSample};
use crate::tracking::Track;

/// How far ahead the way is checked against the movers, s.
pub const WAY_HORIZON: f64 = 3.0;
/// How far ahead a standing robot checks whether a mover comes at it, s.
pub const YIELD_HORIZON: f64 = 2.0;
/// How long the robot waits for a mover before it replans around its swept region, s.
pub const WAIT_TIMEOUT: f64 = 5.0;
/// How far ahead a mover's swept region reaches, and how long a plan around it holds, s.
pub const SWEPT_HORIZON: f64 = 4.0;
/// The step of the predictions in time, s.
const TIME_STEP: f64 = 0.05;
/// A mover not seen in a scan for this long is not predicted, s.
const STALE: f64 = 0.5;

/// The point `s` along the polyline `way` (its last point beyond its end).
fn along(way: &[[f64; 2]], mut s: f64) -> [f64; 2] {
    for w in way.windows(2) {
        let l = distance(w[0], w[1]);
        if s <= l && l > 0.0 {
            let u = s / l;
            return [
                w[0][0] + u * (w[1][0] - w[0][0]),
                w[0][1] + u * (w[1][1] - w[0][1]),
            ];
        }
        s -= l;
    }
    *way.last().expect("a way has a point")
}

/// The smallest distance between a robot at `robot(t)` and a mover's disc grown by
/// [`PREDICTION_SLACK`] per second, over `horizon`, among the times at which they are closer
/// than at t = 0: +∞ if they never close in.
fn closest(mover: &Track, now: f64, horizon: f64, robot: impl Fn(f64) -> [f64; 2]) -> f64 {
    let age = (now - mover.time).max(0.0);
    let gap = |t: f64| {
        let c = mover.predicted(now + t);
        distance(robot(t), c) - mover.radius - PREDICTION_SLACK * (age + t)
    };
    let start = gap(0.0);
    let steps = (horizon / TIME_STEP).ceil() as usize;
    (1..=steps)
        .map(|k| gap(horizon * k as f64 / steps as f64))
        .filter(|&g| g < start - 1e-6)
        .fold(f64::INFINITY, f64::min)
}

impl Navigator {
    /// Whether movers are predicted at all now: `predict_motion` on and a confirmed mover seen
    /// recently.
    pub(super) fn predicting(&self) -> bool {
        self.spec.predict_motion && self.movers().next().is_some()
    }

    /// The confirmed movers seen in a scan within [`STALE`].
    pub(super) fn movers(&self) -> impl Iterator<Item = &Track> + '_ {
        let now = self.now;
        self.tracker.movers().filter(move |t| now - t.time <= STALE)
    }

    /// Whether a plan around the movers' swept region holds at `time`.
    pub(super) fn avoiding_movers(&self, time: f64) -> bool {
        self.avoiding
            .as_ref()
            .is_some_and(|(until, _)| time < *until)
    }

    /// The occupancy to plan on: the map's, with the movers' swept region while a plan around
    /// it holds.
    pub(super) fn planning_grid(&self) -> OccupancyGrid {
        let mut grid = self.map.occupancy().clone();
        if let Some((until, cells)) = &self.avoiding
            && self.now < *until
        {
            let g = *grid.geometry();
            for &k in cells {
                let (i, j) = g.cell(k);
                grid.set(i, j, true);
            }
        }
        grid
    }

    /// The way the robot drives from `here`: the rest of the path, or the segment to the
    /// waypoint.
    fn way_ahead(&self, here: [f64; 2], target: [f64; 2]) -> Vec<[f64; 2]> {
        let mut way = vec![here];
        match &self.path {
            Some(p) if !self.direct => way.extend_from_slice(&p.points[p.segment + 1..]),
            _ => way.push(target),
        }
        way
    }

    /// The distance the robot keeps from a mover's disc: its circumscribed radius and the
    /// safety margin, m.
    fn mover_clearance(&self) -> f64 {
        self.footprint.bounding_radius() + self.safety.safety_margin
    }

    /// The command after giving way to the movers (see the module docs); unchanged when no
    /// mover is predicted.
    pub(super) fn give_way(
        &mut self,
        time: f64,
        command: Command,
        base: &ReferenceSample,
        o: &PlantOutputs,
    ) -> Command {
        if !self.predicting() {
            self.waiting_since = None;
            return command;
        }
        let v = command.sample.v_d;
        let here = [o.x, o.y];
        let clearance = self.mover_clearance();
        if v.is_finite() && v > 0.0 && self.recovery.is_none() {
            let way = self.way_ahead(here, [base.x_ref, base.y_ref]);
            let conflict = self
                .movers()
                .any(|m| closest(m, time, WAY_HORIZON, |t| along(&way, v * t)) < clearance);
            if conflict {
                let since = *self.waiting_since.get_or_insert_with(|| {
                    self.mover_waits += 1;
                    time
                });
                // The mover is what holds the robot: no stall, no refused turn.
                self.best_time = time;
                self.turn_refused_since = None;
                if time - since > WAIT_TIMEOUT {
                    self.waiting_since = None;
                    self.plan_around_movers(time, o, [base.x_ref, base.y_ref]);
                }
                let stand = self.stop(base, o);
                return self.yield_to_movers(stand, o);
            }
        }
        self.waiting_since = None;
        if v.is_finite() && v != 0.0 {
            return command;
        }
        self.yield_to_movers(command, o)
    }

    /// A standing command, or a back-off when a mover comes at the robot and backing keeps
    /// farther from it (see the module docs).
    fn yield_to_movers(&mut self, stand: Command, o: &PlantOutputs) -> Command {
        let (now, clearance) = (self.now, self.mover_clearance());
        let here = [o.x, o.y];
        let (s, c) = o.theta.sin_cos();
        let back = |t: f64| {
            [
                here[0] - BACKOFF_SPEED * t * c,
                here[1] - BACKOFF_SPEED * t * s,
            ]
        };
        let (mut standing, mut backing) = (f64::INFINITY, f64::INFINITY);
        for m in self.movers() {
            standing = standing.min(closest(m, now, YIELD_HORIZON, |_| here));
            backing = backing.min(closest(m, now, YIELD_HORIZON, back));
        }
        if standing >= clearance || backing <= standing || self.behind_blocked(o) {
            return stand;
        }
        self.stopping = true;
        let theta_d = *self.hold.get_or_insert(o.theta);
        Command {
            sample: ReferenceSample {
                v_d: -BACKOFF_SPEED,
                theta_d,
                ..stand.sample
            },
            steering: true,
        }
    }

    /// Replan with the movers' swept regions occupied (see the module docs).
    fn plan_around_movers(&mut self, time: f64, o: &PlantOutputs, target: [f64; 2]) {
        let mut grid = self.map.occupancy().clone();
        let g = *grid.geometry();
        let here = [o.x, o.y];
        let keep_free = self.footprint.bounding_radius() + self.margin + g.resolution;
        let pad = g.resolution * std::f64::consts::FRAC_1_SQRT_2;
        let mut cells = Vec::new();
        for m in self.movers() {
            let a = m.predicted(time);
            let b = m.predicted(time + SWEPT_HORIZON);
            let r = m.radius + PREDICTION_SLACK * SWEPT_HORIZON + pad;
            for k in 0..g.len() {
                let (i, j) = g.cell(k);
                let centre = g.center(i, j);
                if crate::grid::point_segment_distance(centre, a, b) <= r
                    && distance(centre, here) > keep_free
                {
                    cells.push(k);
                }
            }
        }
        for &k in &cells {
            let (i, j) = g.cell(k);
            grid.set(i, j, true);
        }
        if let Ok(path) = self.plan_on(&grid, o, target) {
            self.last_plan = time;
            self.avoiding = Some((time + SWEPT_HORIZON, cells));
            self.direct = false;
            self.replan = None;
            self.adopt(time, "mover", path, &grid);
        }
    }
}
