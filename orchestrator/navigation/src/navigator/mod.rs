//! The navigator: map → planner → path follower → last safety check, in the reference layer.
//!
//! Each step the master hands the navigator the reference's sample (for a waypoint reference:
//! the current waypoint as (x_ref, y_ref), the cruise speed and the final slow-down as v_d;
//! eq. 20–21 give its θ_d), the plant's outputs and the newest range scan. The navigator
//! returns the (v_d, θ_d) the two FOPID loops follow. It never touches the plant.
//!
//! 1. **Map.** `known`: the world rasterised at the start ([`OccupancyGrid::from_world`]).
//!    `sensed`: each new scan is integrated into a log-odds grid ([`SensedGrid`]) from the pose
//!    at which it was cast; unknown cells are free.
//! 2. **Direct while clear.** While the straight segment from the robot to the waypoint keeps
//!    every occupied cell farther than the circumscribed radius plus the margin, the reference
//!    is passed through **unchanged** (only a turn of more than `turn_in_place_deg` is first
//!    made on the spot). An obstacle scenario whose obstacles never come near the straight
//!    line runs as it did without navigation.
//! 3. **Plan.** Otherwise a footprint-aware A* plans to the waypoint:
//!    [`DiscPlanner`](crate::planner::DiscPlanner) for a disc chassis (radius + margin),
//!    [`BoxPlanner`](crate::planner::BoxPlanner) (a forward-driving state lattice with turns in
//!    place) for a box, both with the inflation cost, then smoothed. The margin is `[avoidance]
//!    safety_margin` plus half a cell diagonal ([`planning_margin`]). A replan is made when a newly
//!    occupied cell lies within the footprint's reach of the remaining path ("blocked"), when
//!    progress stalls, and after a recovery; at most `replan_rate` per second.
//! 4. **Follow.** Pure pursuit on the smoothed path: the point `lookahead` ahead of the
//!    robot's projection on the path, but never beyond a vertex that turns by more than
//!    `turn_in_place_deg`: the robot drives to such a vertex, stops, turns in place, and goes
//!    on. θ_d = θ + wrap(bearing − θ) (the bearing to the pursuit point, as eq. 21 is to a
//!    waypoint; a box path's backward segment is driven in reverse, facing away from it, at
//!    most 0.12 m/s); v_d is the reference's v_d scaled by cos of the heading error, by the
//!    deceleration needed to stop at the next sharp vertex (v² ≤ 2·a·d, a = 0.3 m/s²), and by
//!    the free distance ahead in the newest scan (`[avoidance]` slow_distance, min_speed).
//!    When the last check (5.) refuses the drive toward the pursuit point, the pursuit keeps
//!    to 0.1 m ahead on that segment (`TIGHT_LOOKAHEAD`), at most 0.25 m/s (0.4 s to the
//!    pursuit point, `LOOKAHEAD_TIME`): the path's own line, planned clear with the margin, instead of the chord that
//!    cuts its corner (aiming at the chord, the robot already faced its set point, and a
//!    refused drive left it standing).
//! 5. **Last safety check** against the newest scan: if a hit point lies in the footprint
//!    (grown by the safety margin) swept ahead by the stopping distance v²/(2·0.5 m/s²) + 5 cm,
//!    v_d = 0 (turning stays allowed). A box robot's motion is also predicted 0.4 s ahead
//!    from the commanded speed and the measured yaw rate (or 1 rad/s for a turn in place, whose
//!    heading is swept to its set point + 0.05 rad, not beyond): if
//!    it would close in on a hit point to within the safety margin, it stops driving, and stops
//!    turning too when the turn alone would. Backing off checks the swept footprint behind. A
//!    path that a newly seen obstacle blocks is not followed until the replan.
//! 6. **Recovery.** When the remaining path has not shrunk by `progress_distance` within
//!    `stall_time`: rotate once on the spot to rescan (sensors narrower than 300° only), back
//!    off `backoff_distance` straight back the way it came (reversing on its heading, checked
//!    behind), wait 1 s at rest for fresh scans, clear the weakly believed occupied
//!    cells within the footprint's reach + 0.5 m (sensed map, log-odds below three hits:
//!    phantoms of noisy rays and stale cells that hold the robot go, obstacles confirmed by
//!    many scans and farther cells stay) and replan. A turn in place that the safety check
//!    refuses, with no progress for 1 s, starts a recovery at once.
//! 7. **Honesty.** On the known map a goal the planner proves unreachable for the footprint is
//!    reported at once (the run stops with [`fopid_cosim::master::Stop::Unreachable`] and the
//!    reason). Any later failed plan (and every one on a sensed map) first triggers a recovery
//!    (which clears stale cells); if the plan still fails, a plan from a pose of the robot's
//!    trail is tried ([`retrace`]: back the way it came, then on); only when no pose it has
//!    been at has a path is the goal reported unreachable; in a world where a mover has been
//!    seen, only after the weak cells of the whole map (a mover's trail) have been forgotten
//!    and the goal looked at again, up to three times; a goal found in collision there also
//!    has the cells around it forgotten that the latest scan does not hit, however strongly
//!    believed (a mover that lingered at the goal marks cells as a wall does; what blocks
//!    the goal now is what a scan sees now; three times a run at most), and the robot waits
//!    5 s at rest before it looks again instead of backing off (a mover may stand on the
//!    goal). A start in collision (the robot too close to an obstacle) is not a proof: it
//!    triggers recoveries, and only a robot still stuck after 3, with no way back along its
//!    trail, is reported.
//! 8. **Admissibility.** Every command passes [`admissible`]'s check before it leaves.
//! 9. **Movers.** Each scan also feeds the [`Tracker`] (clusters, tracks, movers:
//!    [`crate::tracking`]); a mover's hits are kept out of the sensed map, and the known map
//!    holds the fixed obstacles only. With `predict_motion` on, the robot gives way to the
//!    movers predicted at constant velocity ([`give_way`]: it waits, yields, and replans
//!    around a mover's swept region after a long wait), and the admissibility check predicts
//!    them over the stopping horizon. Without a confirmed mover (every static world) nothing
//!    of this changes a command.
mod admissible;
mod follow;
mod give_way;
mod map;
mod planning;
mod recovery;
mod retrace;
mod safety;

use std::sync::Arc;

use crate::avoidance::AvoidanceParams;
use crate::grid::{GridGeometry, OccupancyGrid, Rect, SensedGrid};
use crate::planner::{BoxShape, ClearanceCost};
use crate::signals::{PlantOutputs, ReferenceSample, Sensing, wrap_angle};
use crate::spec::{MapCells, MapSource, NavigationSpec, NavigationSummary, PlanRecord};
use crate::tracking::Tracker;
use follow::ActivePath;
use map::{Map, occupied_indices};
use rapier_world::{Chassis, WorldDescription};
use recovery::Recovery;

pub use admissible::{
    Braking, MIN_TURN_RATE, PREDICTION_SLACK, REACTION_TIME, SWEEP_STEP, TURN_TOLERANCE,
};
pub use give_way::{SWEPT_HORIZON, SWEPT_SLACK, WAIT_TIMEOUT, WAY_HORIZON, YIELD_HORIZON};
pub use retrace::{RETRACE_STRIDE, RETRACE_TRIES, TRAIL_SPACING};

/// Speed of a back-off, m/s.
const BACKOFF_SPEED: f64 = 0.12;
/// How often the direct segment and the stall clock are checked without new scans, s.
const TICK: f64 = 0.05;
/// Recoveries in a row from a start in collision before the robot is reported stuck.
const MAX_STUCK_RECOVERIES: u32 = 3;
/// In a world where a mover has been seen, how many more times a goal found unreachable is
/// looked at again, the weak cells of the whole map forgotten, before it is reported.
const MOVER_VERIFICATIONS: u32 = 3;
/// How far from the robot a free start state is searched when its cell is blocked, m.
const START_SEARCH: f64 = 0.5;
/// How long a turn in place may make no progress while the safety check refuses it before a
/// recovery, s: against a static obstacle, waiting longer changes nothing.
const TURN_PATIENCE: f64 = 1.0;
/// Progress of a turn in place that resets [`TURN_PATIENCE`], rad.
const TURN_PROGRESS: f64 = 0.1;

/// What the navigator asks of the loops at one step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// The reference for the two loops.
    pub sample: ReferenceSample,
    /// True when the navigator changed the reference (following a plan, turning, stopping or
    /// recovering).
    pub steering: bool,
}

/// The navigator of one run (see the module docs).
#[derive(Debug, Clone)]
pub struct Navigator {
    spec: NavigationSpec,
    safety: AvoidanceParams,
    /// The chassis (the footprint the planner and the safety check see).
    footprint: Chassis,
    margin: f64,
    cost: ClearanceCost,
    box_shape: Option<Arc<BoxShape>>,
    map: Map,
    occupied: Vec<usize>,
    rescan_by_rotating: bool,
    path: Option<ActivePath>,
    direct: bool,
    target: Option<[f64; 2]>,
    last_scan: Option<u64>,
    last_tick: f64,
    last_plan: f64,
    replan: Option<&'static str>,
    best_remaining: f64,
    best_time: f64,
    recovery: Option<Recovery>,
    verifying_unreachable: bool,
    /// Verifications of an unreachable goal after the movers' trails were forgotten.
    mover_verifications: u32,
    /// Times in this run the cells around a goal in collision that no scan hit were forgotten
    /// (at most [`MOVER_VERIFICATIONS`]; never reset, so a goal that truly cannot be stood
    /// on is reported).
    goal_clearings: u32,
    stuck: u32,
    turning_in_place: bool,
    /// Since when the turn in place the path or the waypoint asks for has made no progress
    /// while the safety check refused it, and the smallest turn left then, rad.
    turn_refused_since: Option<(f64, f64)>,
    hold: Option<f64>,
    /// The heading a box holds while a mover is within reach (`admissible`).
    freeze: Option<f64>,
    stopping: bool,
    last_position: Option<[f64; 2]>,
    travelled: f64,
    trail: Vec<rapier_world::Pose>,
    hits: Vec<[f64; 2]>,
    /// Which readings are hits (the sensor's spec).
    hit_filter: crate::grid::HitFilter,
    /// Half-width of the stretch of a ray around a reading where its surface may lie, m
    /// ([`crate::grid::range_window`]; 0 for exact readings).
    range_window: f64,
    /// The moving obstacles tracked in the scans.
    tracker: Tracker,
    /// t_n of the current command, s.
    now: f64,
    /// Since when the robot waits for a mover to pass, s.
    waiting_since: Option<f64>,
    /// A plan around the movers' swept region: until when it holds, s, and the cells.
    avoiding: Option<(f64, Vec<usize>)>,
    mover_waits: u64,
    braking: Braking,
    near_cells: admissible::NearCells,
    vetoes: u64,
    replans: u64,
    recoveries: u64,
    plans: Vec<PlanRecord>,
    first_length: Option<f64>,
    unreachable: Option<String>,
}

/// Why a navigator cannot be built; the message names the setting.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum NavigatorError {
    /// A `[navigation]` value is out of range.
    #[error(transparent)]
    Spec(#[from] crate::spec::NavigationError),
    /// The map's grid cannot be laid out.
    #[error("[navigation] map grid: {0}")]
    Grid(#[from] crate::grid::GridError),
    /// A sensed map needs range sensors.
    #[error("[navigation] map = \"sensed\" needs range sensors ([world.sensors] count > 0)")]
    NoSensors,
}

/// The margin the planner grows the footprint by: the safety margin plus half a cell
/// diagonal, which is what a path between cell centres (and its shortcuts) can lose against
/// the exact geometry (see [`DiscPlanner::smooth`](crate::planner::DiscPlanner::smooth)). The
/// pass criterion stays the safety margin itself.
pub fn planning_margin(safety_margin: f64, resolution: f64) -> f64 {
    safety_margin + resolution * std::f64::consts::FRAC_1_SQRT_2
}

/// The rectangle a world's map covers: the arena with its walls, or, without an arena, the
/// box around the start, the waypoints and the obstacles grown by the sensor range plus 1 m.
pub fn map_rect(world: &WorldDescription, waypoints: &[[f64; 2]]) -> Rect {
    if let Some(a) = &world.arena {
        return Rect::of_arena(a);
    }
    let start = [world.start.x, world.start.y];
    let r = world.obstacles.iter().fold(
        Rect::bounding(std::iter::once(start).chain(waypoints.iter().copied())),
        |r, o| r.union(crate::grid::Shape::of_obstacle(o).bounds()),
    );
    let pad = world.sensors.max_range + 1.0;
    Rect {
        x_min: r.x_min - pad,
        y_min: r.y_min - pad,
        x_max: r.x_max + pad,
        y_max: r.y_max + pad,
    }
}

/// The world with its fixed obstacles only: the known map is the static world (a moving
/// obstacle is tracked in the scans, not mapped where it started).
fn without_movers(world: &WorldDescription) -> std::borrow::Cow<'_, WorldDescription> {
    if world.obstacles.iter().all(|o| o.motion().is_none()) {
        return std::borrow::Cow::Borrowed(world);
    }
    let mut fixed = world.clone();
    fixed.obstacles.retain(|o| o.motion().is_none());
    std::borrow::Cow::Owned(fixed)
}

/// The bearing from `from` to `to`, rad.
pub(super) fn bearing(from: [f64; 2], to: [f64; 2]) -> f64 {
    (to[1] - from[1]).atan2(to[0] - from[0])
}

/// The distance between two points, m.
pub(super) fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

impl Navigator {
    /// The navigator for a world (chassis, sensors, obstacles for the known map), the
    /// waypoints (to size a map without an arena) and the safety settings of `[avoidance]`.
    pub fn new(
        spec: NavigationSpec,
        safety: AvoidanceParams,
        world: &WorldDescription,
        waypoints: &[[f64; 2]],
    ) -> Result<Self, NavigatorError> {
        spec.validate()?;
        let footprint = world.chassis;
        let margin = planning_margin(safety.safety_margin, spec.resolution);
        let rect = map_rect(world, waypoints);
        let geometry = GridGeometry::new(rect, spec.resolution)?;
        let map = match spec.map {
            MapSource::Known => Map::Known(OccupancyGrid::from_world(
                &without_movers(world),
                Some(rect),
                spec.resolution,
            )?),
            MapSource::Sensed => {
                if world.sensors.count == 0 {
                    return Err(NavigatorError::NoSensors);
                }
                Map::Sensed(
                    SensedGrid::new(geometry, crate::grid::LogOdds::for_sensors(&world.sensors)),
                    OccupancyGrid::empty(geometry),
                )
            }
        };
        let box_shape = match footprint {
            Chassis::Box {
                half_length,
                half_width,
            } => Some(Arc::new(BoxShape::new(
                spec.resolution,
                half_length,
                half_width,
                margin,
                spec.heading_bins,
            ))),
            Chassis::Disc { .. } => None,
        };
        let occupied = occupied_indices(map.occupancy());
        let tracker = Tracker::new(map.evidence());
        Ok(Navigator {
            cost: ClearanceCost {
                weight: spec.inflation_weight,
                preferred: spec.inflation,
            },
            spec,
            safety,
            footprint,
            margin,
            box_shape,
            map,
            occupied,
            rescan_by_rotating: world.sensors.fov < 300f64.to_radians(),
            path: None,
            direct: false,
            target: None,
            last_scan: None,
            last_tick: f64::NEG_INFINITY,
            last_plan: f64::NEG_INFINITY,
            replan: None,
            best_remaining: f64::INFINITY,
            best_time: 0.0,
            recovery: None,
            verifying_unreachable: false,
            mover_verifications: 0,
            goal_clearings: 0,
            stuck: 0,
            turning_in_place: false,
            turn_refused_since: None,
            hold: None,
            freeze: None,
            stopping: false,
            last_position: None,
            travelled: 0.0,
            trail: Vec::new(),
            hits: Vec::new(),
            hit_filter: crate::grid::HitFilter::for_sensors(&world.sensors, world.chassis),
            range_window: crate::grid::range_window(&world.sensors),
            tracker,
            now: 0.0,
            waiting_since: None,
            avoiding: None,
            mover_waits: 0,
            braking: Braking::of_world(world),
            near_cells: Default::default(),
            vetoes: 0,
            replans: 0,
            recoveries: 0,
            plans: Vec::new(),
            first_length: None,
            unreachable: None,
        })
    }

    /// Why the goal cannot be reached, once the map proves it.
    pub fn unreachable(&self) -> Option<&str> {
        self.unreachable.as_deref()
    }

    /// The current map (planning occupancy: occupied cells; unknown cells are free).
    pub fn occupancy(&self) -> &OccupancyGrid {
        self.map.occupancy()
    }

    /// The tracks of moving obstacles (and of clusters that may be ones), newest scan's.
    pub fn tracks(&self) -> &[crate::tracking::Track] {
        self.tracker.tracks()
    }

    /// The path being followed, if any (the direct segment is not stored).
    pub fn path(&self) -> Option<&[[f64; 2]]> {
        self.path.as_ref().map(|p| p.points.as_slice())
    }

    /// What the navigator did so far.
    pub fn summary(&self) -> NavigationSummary {
        let explored_area = match &self.map {
            Map::Sensed(s, _) => {
                let r = s.geometry().resolution;
                Some(s.observed_cells() as f64 * r * r)
            }
            Map::Known(_) => None,
        };
        NavigationSummary {
            map: self.spec.map.name(),
            planned_length: self.first_length.unwrap_or(0.0),
            travelled_length: self.travelled,
            replans: self.replans,
            recoveries: self.recoveries,
            safety_vetoes: self.vetoes,
            movers: self.tracker.movers_seen(),
            mover_waits: self.mover_waits,
            explored_area,
            unreachable: self.unreachable.clone(),
            plans: self.plans.clone(),
            final_map: {
                let grid = self.map.occupancy();
                let g = grid.geometry();
                MapCells {
                    resolution: g.resolution,
                    occupied: self
                        .occupied
                        .iter()
                        .map(|&k| {
                            let (i, j) = g.cell(k);
                            g.center(i, j)
                        })
                        .collect(),
                }
            },
        }
    }

    /// The reference for the loops at t_n (see the module docs).
    pub fn command(
        &mut self,
        time: f64,
        base: &ReferenceSample,
        o: &PlantOutputs,
        sensing: Option<&Sensing<'_>>,
    ) -> Command {
        self.stopping = false;
        self.now = time;
        let here = [o.x, o.y];
        if let Some(last) = self.last_position {
            self.travelled += distance(last, here);
        }
        self.last_position = Some(here);
        self.extend_trail(o);
        let c = if self.unreachable.is_some() {
            self.stop(base, o)
        } else if base.v_d.is_nan() || base.v_d <= 0.0 {
            Command {
                sample: *base,
                steering: false,
            }
        } else {
            let tick = self.take_news(time, sensing);
            self.steer(time, base, o, tick)
        };
        let c = self.give_way(time, c, base, o);
        let c = self.admit(c, o);
        if !self.stopping {
            self.hold = None;
        }
        c
    }

    /// Take a scan not seen yet; whether the periodic checks (direct segment, stall clock)
    /// are due: every [`TICK`] and at each new scan.
    fn take_news(&mut self, time: f64, sensing: Option<&Sensing<'_>>) -> bool {
        let mut tick = time - self.last_tick >= TICK;
        if let Some(s) = sensing
            && self.last_scan != Some(s.scan_index)
        {
            self.last_scan = Some(s.scan_index);
            self.take_scan(time, s);
            tick = true;
        }
        if tick {
            self.last_tick = time;
        }
        tick
    }

    /// The command while the reference drives on: direct, planned, recovering or stopped.
    fn steer(
        &mut self,
        time: f64,
        base: &ReferenceSample,
        o: &PlantOutputs,
        mut tick: bool,
    ) -> Command {
        let here = [o.x, o.y];
        let pass = Command {
            sample: *base,
            steering: false,
        };
        let target = [base.x_ref, base.y_ref];
        if self.target != Some(target) {
            self.target = Some(target);
            self.path = None;
            self.direct = false;
            self.best_remaining = f64::INFINITY;
            self.best_time = time;
            tick = true;
        }
        if let Some(r) = self.recovery {
            return self.recover(time, r, base, o);
        }
        if tick {
            let was_direct = self.direct;
            self.direct = self.direct_clear(here, target) && !self.avoiding_movers(time);
            if self.direct && !was_direct {
                if self.first_length.is_none() {
                    self.record_plan(time, "start", &[here, target], distance(here, target));
                }
                self.path = None;
                self.replan = None;
            }
            let remaining = self.remaining(here, target);
            if remaining < self.best_remaining - self.spec.progress_distance {
                self.best_remaining = remaining;
                self.best_time = time;
            } else if time - self.best_time > self.spec.stall_time {
                self.best_remaining = f64::INFINITY;
                self.best_time = time;
                self.start_recovery(time, o);
                return self.stop(base, o);
            }
        }
        if self.direct {
            let turn = wrap_angle(base.theta_d - o.theta);
            if self.needs_turn_in_place(turn) {
                return self.turn_in_place(time, base, o, turn);
            }
            self.turn_refused_since = None;
            return self.safe(pass, o);
        }
        let want = if self.path.is_none() {
            Some(self.replan.unwrap_or("start"))
        } else {
            self.replan
        };
        if let Some(reason) = want
            && time - self.last_plan >= 1.0 / self.spec.replan_rate
        {
            self.replan = None;
            self.plan(time, o, target, reason);
            if self.unreachable.is_some() || self.recovery.is_some() {
                return self.stop(base, o);
            }
        }
        // A path a newly seen obstacle blocks is not followed while the replan waits for
        // its slot.
        if self.replan == Some("blocked") {
            return self.stop(base, o);
        }
        match self.path.is_some() {
            true => self.follow(time, base, o),
            false => self.stop(base, o),
        }
    }

    pub(super) fn needs_turn_in_place(&mut self, turn: f64) -> bool {
        let limit = self.spec.turn_in_place_deg.to_radians();
        self.turning_in_place = if self.turning_in_place {
            turn.abs() > limit / 3.0
        } else {
            turn.abs() > limit
        };
        self.turning_in_place
    }

    /// Stand still: v_d = 0 and θ_d held at the heading the robot had when it began to stand
    /// (a set point that followed θ would let the azimuth loop's integral keep it turning).
    pub(super) fn stop(&mut self, base: &ReferenceSample, o: &PlantOutputs) -> Command {
        self.stopping = true;
        let theta_d = *self.hold.get_or_insert(o.theta);
        Command {
            sample: ReferenceSample {
                v_d: 0.0,
                theta_d,
                ..*base
            },
            steering: true,
        }
    }

    /// A turn in place by `turn`, if the safety check admits it; else stand. When the turn
    /// has not come [`TURN_PROGRESS`] closer within [`TURN_PATIENCE`] and is refused, start a
    /// recovery (backing off gives the corners room).
    pub(super) fn turn_in_place(
        &mut self,
        time: f64,
        base: &ReferenceSample,
        o: &PlantOutputs,
        turn: f64,
    ) -> Command {
        let left = turn.abs();
        let refused = self.turn_hits(o, turn);
        let (since, best) = match self.turn_refused_since {
            Some((_, best)) if left < best - TURN_PROGRESS => (time, left),
            Some(entry) => entry,
            None => (time, left),
        };
        self.turn_refused_since = Some((since, best));
        if !refused {
            return self.turn_to(base, o, turn);
        }
        if time - since > TURN_PATIENCE {
            self.turn_refused_since = None;
            self.best_remaining = f64::INFINITY;
            self.best_time = time;
            self.start_recovery(time, o);
        }
        self.stop(base, o)
    }

    pub(super) fn turn_to(&self, base: &ReferenceSample, o: &PlantOutputs, turn: f64) -> Command {
        Command {
            sample: ReferenceSample {
                v_d: 0.0,
                theta_d: o.theta + turn,
                ..*base
            },
            steering: true,
        }
    }
}
