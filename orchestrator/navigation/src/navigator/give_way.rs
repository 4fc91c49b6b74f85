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
//! (or on) at the back-off speed, if the check behind it is clear and the yield keeps it
//! clear of the mover over that horizon: farther than its circumscribed radius from the
//! mover's predicted disc. A yield that would only soften the blow (a mover faster than the
//! back-off) is not taken: the robot meets the mover at rest, where the contact is the
//! mover's (passive), not moving.
//!
//! # Replanning around a mover
//! A wait longer than [`WAIT_TIMEOUT`], or a mover that neither going on nor standing keeps
//! clear of (one that comes at the robot), replans with each mover's swept region over
//! [`SWEPT_HORIZON`] marked occupied: its disc grown by [`SWEPT_SLACK`] along its predicted
//! track, ending where it would reach the robot (so the robot can step aside out of its
//! lane), and not around the robot itself. The plan holds, and the straight segment to the
//! waypoint is not taken, for [`SWEPT_HORIZON`]; yielding waits for it; a failed plan only
//! waits on (a mover's region proves nothing about the map).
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
pub const WAIT_TIMEOUT: f64 = 10.0;
/// How far ahead a mover's swept region reaches, and how long a plan around it holds, s.
pub const SWEPT_HORIZON: f64 = 8.0;
/// How much wider than the mover's disc its swept region is, m: the growth of its predicted
/// disc over [`WAY_HORIZON`], so that a path around the region passes the check of the way.
pub const SWEPT_SLACK: f64 = PREDICTION_SLACK * WAY_HORIZON;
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

/// The end of a mover's swept segment from `a` towards `b`: `b`, or, when the segment comes
/// within `reach` of the robot at `here` (the mover would drive into it), the point where it
/// first does, so that the region ends in front of the robot and leaves it a way out.
fn swept_end(a: [f64; 2], b: [f64; 2], here: [f64; 2], reach: f64) -> [f64; 2] {
    let length = distance(a, b);
    if length == 0.0 {
        return b;
    }
    let u = [(b[0] - a[0]) / length, (b[1] - a[1]) / length];
    let (dx, dy) = (here[0] - a[0], here[1] - a[1]);
    let along = dx * u[0] + dy * u[1];
    let aside = (dx * u[1] - dy * u[0]).abs();
    if aside >= reach || along < 0.0 {
        return b;
    }
    let entry = (along - (reach * reach - aside * aside).sqrt()).clamp(0.0, length);
    [a[0] + entry * u[0], a[1] + entry * u[1]]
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
        let target = [base.x_ref, base.y_ref];
        let clearance = self.mover_clearance();
        if v.is_finite() && v > 0.0 && self.recovery.is_none() {
            let way = self.way_ahead(here, target);
            let going = self.movers_gap(WAY_HORIZON, |t| along(&way, v * t));
            let standing = self.movers_gap(WAY_HORIZON, |_| here);
            // Neither going on nor standing keeps clear: a mover comes at the robot. Plan
            // around its swept region at once (the robot steps aside).
            if going < clearance && standing < clearance {
                self.plan_around_movers(time, o, target);
            }
            if going < clearance && going < standing {
                let since = *self.waiting_since.get_or_insert_with(|| {
                    self.mover_waits += 1;
                    time
                });
                // The mover is what holds the robot: no stall, no refused turn.
                self.best_time = time;
                self.turn_refused_since = None;
                if time - since > WAIT_TIMEOUT {
                    self.waiting_since = None;
                    self.plan_around_movers(time, o, target);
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

    /// The smallest [`closest`] distance of a robot at `robot(t)` to any mover over `horizon`.
    fn movers_gap(&self, horizon: f64, robot: impl Fn(f64) -> [f64; 2] + Copy) -> f64 {
        self.movers()
            .map(|m| closest(m, self.now, horizon, robot))
            .fold(f64::INFINITY, f64::min)
    }

    /// A standing command, or a back-off when a mover comes at the robot and backing keeps
    /// clear of it (see the module docs).
    fn yield_to_movers(&mut self, stand: Command, o: &PlantOutputs) -> Command {
        let (now, clearance) = (self.now, self.mover_clearance());
        if self.avoiding_movers(now) {
            return stand;
        }
        let here = [o.x, o.y];
        let (s, c) = o.theta.sin_cos();
        let moving = |speed: f64| move |t: f64| [here[0] + speed * t * c, here[1] + speed * t * s];
        let standing = self.movers_gap(YIELD_HORIZON, |_| here);
        if standing >= clearance {
            return stand;
        }
        // Straight back or straight on, whichever keeps farther (and farther than standing);
        // backing only where the check behind the robot is clear.
        let back = if self.behind_blocked(o) {
            f64::NEG_INFINITY
        } else {
            self.movers_gap(YIELD_HORIZON, moving(-BACKOFF_SPEED))
        };
        let on = self.movers_gap(YIELD_HORIZON, moving(BACKOFF_SPEED));
        let v_d = if back >= on {
            -BACKOFF_SPEED
        } else {
            BACKOFF_SPEED
        };
        // A yield that does not keep clear of the mover is not taken (see the module docs).
        let clear = self.footprint.bounding_radius();
        if back.max(on) <= standing || back.max(on) <= clear {
            return stand;
        }
        self.stopping = true;
        let theta_d = *self.hold.get_or_insert(o.theta);
        Command {
            sample: ReferenceSample {
                v_d,
                theta_d,
                ..stand.sample
            },
            steering: true,
        }
    }

    /// Replan with the movers' swept regions occupied (see the module docs).
    fn plan_around_movers(&mut self, time: f64, o: &PlantOutputs, target: [f64; 2]) {
        if self.avoiding_movers(time) || time - self.last_plan < 1.0 / self.spec.replan_rate {
            return;
        }
        let mut grid = self.map.occupancy().clone();
        let g = *grid.geometry();
        let here = [o.x, o.y];
        let keep_free = self.footprint.bounding_radius() + self.margin + g.resolution;
        let pad = g.resolution * std::f64::consts::FRAC_1_SQRT_2;
        let mut cells = Vec::new();
        let reach = self.footprint.bounding_radius() + self.margin;
        for m in self.movers() {
            let a = m.predicted(time);
            let r = m.radius + SWEPT_SLACK + pad;
            let b = swept_end(a, m.predicted(time + SWEPT_HORIZON), here, r + reach);
            let span = |lo: f64, n: usize, a: f64, b: f64| {
                let from = ((a.min(b) - r - lo) / g.resolution).floor().max(0.0) as usize;
                let to = (((a.max(b) + r - lo) / g.resolution).ceil().max(0.0) as usize).min(n);
                from..to
            };
            for j in span(g.y_min, g.ny, a[1], b[1]) {
                for i in span(g.x_min, g.nx, a[0], b[0]) {
                    let centre = g.center(i, j);
                    if crate::grid::point_segment_distance(centre, a, b) <= r
                        && distance(centre, here) > keep_free
                    {
                        cells.push(g.index(i, j));
                    }
                }
            }
        }
        self.last_plan = time;
        for &k in &cells {
            let (i, j) = g.cell(k);
            grid.set(i, j, true);
        }
        if let Ok(path) = self.plan_on(&grid, o, target) {
            self.avoiding = Some((time + SWEPT_HORIZON, cells));
            self.direct = false;
            self.replan = None;
            self.adopt(time, "mover", path, &grid);
        }
    }
}
