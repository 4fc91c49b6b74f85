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
//! 3. **Plan.** Otherwise a footprint-aware A* plans to the waypoint: [`DiscPlanner`] for a
//!    disc chassis (radius + margin), [`BoxPlanner`] (a forward-driving state lattice with
//!    turns in place) for a box, both with the inflation cost, then smoothed. The margin is
//!    `[avoidance] safety_margin` plus half a cell diagonal ([`planning_margin`]). A replan is made when a newly occupied cell lies within the
//!    footprint's reach of the remaining path ("blocked"), when progress stalls, and after a
//!    recovery; at most `replan_rate` per second.
//! 4. **Follow.** Pure pursuit on the smoothed path: the point `lookahead` ahead of the
//!    robot's projection on the path, but never beyond a vertex that turns by more than
//!    `turn_in_place_deg`: the robot drives to such a vertex, stops, turns in place, and goes
//!    on. θ_d = θ + wrap(bearing − θ) (the bearing to the pursuit point, as eq. 21 is to a
//!    waypoint; a box path's backward segment is driven in reverse, facing away from it, at
//!    most 0.12 m/s); v_d is the reference's v_d scaled by cos of the heading error, by the
//!    deceleration needed to stop at the next sharp vertex (v² ≤ 2·a·d, a = 0.3 m/s²), and by
//!    the free distance ahead in the newest scan (`[avoidance]` slow_distance, min_speed).
//! 5. **Last safety check** against the newest scan: if a hit point lies in the footprint
//!    (grown by the safety margin) swept ahead by the stopping distance v²/(2·0.5 m/s²) + 5 cm,
//!    v_d = 0 (turning stays allowed). A box robot's motion is also predicted 0.4 s ahead
//!    from the commanded speed and the measured yaw rate (or 1 rad/s for a turn in place): if
//!    it would close in on a hit point to within the safety margin, it stops driving, and stops
//!    turning too when the turn alone would. Backing off checks the swept footprint behind. A
//!    path that a newly seen obstacle blocks is not followed until the replan.
//! 6. **Recovery.** When the remaining path has not shrunk by `progress_distance` within
//!    `stall_time`: rotate once on the spot to rescan (sensors narrower than 300° only), back
//!    off `backoff_distance` straight back the way it came (reversing on its heading, checked
//!    behind), wait 1 s at rest for fresh scans, clear the weakly believed occupied
//!    cells in sensor range (sensed map, log-odds below three hits: phantoms of noisy rays and
//!    stale cells go, obstacles confirmed by many scans stay) and replan.
//! 7. **Honesty.** On the known map a goal the planner proves unreachable for the footprint is
//!    reported at once (the run stops with [`fopid_cosim::master::Stop::Unreachable`] and the
//!    reason). Any later failed plan (and every one on a sensed map) first triggers a recovery
//!    (which clears stale cells); if the plan still fails, the map so far leaves no path and
//!    that is reported. A start in collision (the robot too close to an obstacle) is not a
//!    proof: it triggers recoveries, and only a robot still stuck after 3 is reported.
use std::sync::Arc;

use super::grid::{GridGeometry, OccupancyGrid, Rect, SensedGrid, point_segment_distance};
use super::planner::{BoxPlanner, BoxShape, ClearanceCost, DiscPlanner, Path, PlanError};
use super::spec::{MapCells, MapSource, NavigationSpec, NavigationSummary, PlanRecord};
use crate::avoidance::AvoidanceParams;
use crate::signals::{PlantOutputs, Sensing};
use crate::signals::{ReferenceSample, wrap_angle};
use rapier_world::{Chassis, Pose, WorldDescription};

/// How far ahead the box robot's motion is predicted in the safety check, s.
const PREDICTION_HORIZON: f64 = 0.4;
/// Deceleration used to slow down before a sharp vertex, m/s².
const APPROACH_DECELERATION: f64 = 0.3;
/// Braking deceleration of the safety check's stopping distance, m/s².
const BRAKING_DECELERATION: f64 = 0.5;
/// Speed of a back-off, m/s.
const BACKOFF_SPEED: f64 = 0.12;
/// Longest a back-off may take, s.
const BACKOFF_TIME: f64 = 6.0;
/// A vertex counts as reached within this distance, m.
const VERTEX_REACHED: f64 = 0.05;
/// How often the direct segment and the stall clock are checked without new scans, s.
const TICK: f64 = 0.05;
/// Recoveries in a row from a start in collision before the robot is reported stuck.
const MAX_STUCK_RECOVERIES: u32 = 3;
/// How long a recovery waits at rest for fresh scans before it clears and replans, s.
const SETTLE_TIME: f64 = 1.0;
/// How far from the robot a free start state is searched when its cell is blocked, m.
const START_SEARCH: f64 = 0.5;

/// The robot's footprint as the planner sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Footprint {
    Disc { radius: f64 },
    Box { half_length: f64, half_width: f64 },
}

impl Footprint {
    fn circumscribed(self) -> f64 {
        match self {
            Footprint::Disc { radius } => radius,
            Footprint::Box {
                half_length,
                half_width,
            } => half_length.hypot(half_width),
        }
    }

    /// Half the width the robot sweeps when driving straight.
    fn half_width(self) -> f64 {
        match self {
            Footprint::Disc { radius } => radius,
            Footprint::Box { half_width, .. } => half_width,
        }
    }

    /// Distance from the centre to the front (or back) of the footprint.
    fn half_length(self) -> f64 {
        match self {
            Footprint::Disc { radius } => radius,
            Footprint::Box { half_length, .. } => half_length,
        }
    }
}

#[derive(Debug, Clone)]
enum Map {
    Known(OccupancyGrid),
    Sensed(SensedGrid, OccupancyGrid),
}

impl Map {
    fn occupancy(&self) -> &OccupancyGrid {
        match self {
            Map::Known(g) | Map::Sensed(_, g) => g,
        }
    }
}

/// The path being followed.
#[derive(Debug, Clone)]
struct ActivePath {
    points: Vec<[f64; 2]>,
    /// Whether vertex i turns by more than the turn-in-place angle (or changes between
    /// driving forward and backward).
    sharp: Vec<bool>,
    /// Whether segment i is driven backward (box paths out of a dead end).
    reverse: Vec<bool>,
    /// Index of the segment being followed (points[k] → points[k+1]).
    segment: usize,
    /// The occupancy the path was planned on.
    planned_on: Vec<bool>,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Recovery {
    Rotate {
        start_theta: f64,
    },
    BackOff {
        since: f64,
        from: [f64; 2],
        heading: f64,
    },
    Settle {
        until: f64,
    },
}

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
    footprint: Footprint,
    margin: f64,
    cost: ClearanceCost,
    box_shape: Option<Arc<BoxShape>>,
    map: Map,
    occupied: Vec<usize>,
    max_range: f64,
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
    stuck: u32,
    turning_in_place: bool,
    hold: Option<f64>,
    stopping: bool,
    last_position: Option<[f64; 2]>,
    travelled: f64,
    hits: Vec<[f64; 2]>,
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
    Spec(#[from] super::spec::NavigationError),
    /// The map's grid cannot be laid out.
    #[error("[navigation] map grid: {0}")]
    Grid(#[from] super::grid::GridError),
    /// A sensed map needs range sensors.
    #[error("[navigation] map = \"sensed\" needs range sensors ([world.sensors] count > 0)")]
    NoSensors,
}

/// The margin the planner grows the footprint by: the safety margin plus half a cell
/// diagonal, which is what a path between cell centres (and its shortcuts) can lose against
/// the exact geometry (see [`DiscPlanner::smooth`]). The pass criterion stays the safety
/// margin itself.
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
        |r, o| r.union(super::grid::Shape::of_obstacle(o).bounds()),
    );
    let pad = world.sensors.max_range + 1.0;
    Rect {
        x_min: r.x_min - pad,
        y_min: r.y_min - pad,
        x_max: r.x_max + pad,
        y_max: r.y_max + pad,
    }
}

fn occupied_indices(grid: &OccupancyGrid) -> Vec<usize> {
    grid.cells()
        .iter()
        .enumerate()
        .filter_map(|(k, &o)| o.then_some(k))
        .collect()
}

fn bearing(from: [f64; 2], to: [f64; 2]) -> f64 {
    (to[1] - from[1]).atan2(to[0] - from[0])
}

fn distance(a: [f64; 2], b: [f64; 2]) -> f64 {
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
        let footprint = match world.chassis {
            Chassis::Disc { radius } => Footprint::Disc { radius },
            Chassis::Box {
                half_length,
                half_width,
            } => Footprint::Box {
                half_length,
                half_width,
            },
        };
        let margin = planning_margin(safety.safety_margin, spec.resolution);
        let rect = map_rect(world, waypoints);
        let geometry = GridGeometry::new(rect, spec.resolution)?;
        let map = match spec.map {
            MapSource::Known => Map::Known(OccupancyGrid::from_world(
                world,
                Some(rect),
                spec.resolution,
            )?),
            MapSource::Sensed => {
                if world.sensors.count == 0 {
                    return Err(NavigatorError::NoSensors);
                }
                Map::Sensed(
                    SensedGrid::new(geometry, Default::default()),
                    OccupancyGrid::empty(geometry),
                )
            }
        };
        let box_shape = match footprint {
            Footprint::Box {
                half_length,
                half_width,
            } => Some(Arc::new(BoxShape::new(
                spec.resolution,
                half_length,
                half_width,
                margin,
                spec.heading_bins,
            ))),
            Footprint::Disc { .. } => None,
        };
        let occupied = occupied_indices(map.occupancy());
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
            max_range: world.sensors.max_range,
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
            stuck: 0,
            turning_in_place: false,
            hold: None,
            stopping: false,
            last_position: None,
            travelled: 0.0,
            hits: Vec::new(),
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

    /// Integrate a new scan (sensed map), keep its hit points for the safety check, and flag
    /// a replan when a newly occupied cell blocks the remaining path.
    fn take_scan(&mut self, sensing: &Sensing<'_>) {
        let pose: Pose = sensing.scan_pose;
        self.hits.clear();
        for (&r, &a) in sensing.ranges.iter().zip(sensing.ray_angles) {
            if r < sensing.max_range {
                let (s, c) = (pose.theta + a).sin_cos();
                self.hits.push([pose.x + r * c, pose.y + r * s]);
            }
        }
        if let Map::Sensed(grid, occupancy) = &mut self.map {
            grid.integrate_scan(pose, sensing.ray_angles, sensing.ranges, sensing.max_range);
            *occupancy = grid.occupancy();
            self.occupied = occupied_indices(occupancy);
            if let Some(path) = &self.path
                && self.replan.is_none()
                && Self::blocks(self.footprint, self.margin, occupancy, &self.occupied, path)
            {
                self.replan = Some("blocked");
            }
        }
    }

    /// Whether a cell occupied now but free when the path was planned lies within the
    /// footprint's reach of the remaining path: half the width plus the margin from a
    /// segment, the circumscribed radius plus the margin from a sharp vertex (a turn in
    /// place), plus half a cell diagonal for the cell's extent.
    fn blocks(
        footprint: Footprint,
        margin: f64,
        occupancy: &OccupancyGrid,
        occupied: &[usize],
        path: &ActivePath,
    ) -> bool {
        let g = occupancy.geometry();
        let pad = g.resolution * std::f64::consts::FRAC_1_SQRT_2;
        let along = footprint.half_width() + margin + pad;
        let turning = footprint.circumscribed() + margin + pad;
        let rest = &path.points[path.segment..];
        occupied.iter().any(|&k| {
            if path.planned_on[k] {
                return false;
            }
            let (i, j) = g.cell(k);
            let c = g.center(i, j);
            rest.windows(2)
                .any(|w| point_segment_distance(c, w[0], w[1]) < along)
                || rest
                    .iter()
                    .enumerate()
                    .any(|(n, v)| path.sharp[path.segment + n] && distance(c, *v) < turning)
        })
    }

    /// Whether the straight segment from `from` to `to` keeps every occupied cell farther than
    /// the circumscribed radius plus the margin (plus half a cell diagonal).
    fn direct_clear(&self, from: [f64; 2], to: [f64; 2]) -> bool {
        let g = self.map.occupancy().geometry();
        let reach = self.footprint.circumscribed()
            + self.margin
            + g.resolution * std::f64::consts::FRAC_1_SQRT_2;
        self.occupied.iter().all(|&k| {
            let (i, j) = g.cell(k);
            point_segment_distance(g.center(i, j), from, to) >= reach
        })
    }

    /// Plan from the robot to `target` on the current map; `Err` with the reason when the map
    /// leaves no path.
    fn plan(&mut self, time: f64, o: &PlantOutputs, target: [f64; 2], reason: &'static str) {
        self.last_plan = time;
        let grid = self.map.occupancy().clone();
        let result = self.plan_on(&grid, o, target);
        match result {
            Ok(path) => {
                self.verifying_unreachable = false;
                self.stuck = 0;
                self.record_plan(time, reason, &path.points, path.length);
                let n = path.points.len();
                let limit = self.spec.turn_in_place_deg.to_radians();
                // Per segment: whether it is driven backward (a box path's heading points
                // against the segment), and the heading the robot faces on it.
                let facing: Vec<f64> = (0..n.saturating_sub(1))
                    .map(|i| {
                        let travel = bearing(path.points[i], path.points[i + 1]);
                        path.headings.get(i).copied().unwrap_or(travel)
                    })
                    .collect();
                let reverse: Vec<bool> = (0..n.saturating_sub(1))
                    .map(|i| {
                        let travel = bearing(path.points[i], path.points[i + 1]);
                        wrap_angle(travel - facing[i]).abs() > std::f64::consts::FRAC_PI_2
                    })
                    .collect();
                let sharp = (0..n)
                    .map(|i| {
                        i > 0
                            && i + 1 < n
                            && (wrap_angle(facing[i] - facing[i - 1]).abs() > limit
                                || reverse[i] != reverse[i - 1])
                    })
                    .collect();
                self.path = Some(ActivePath {
                    points: path.points,
                    sharp,
                    reverse,
                    segment: 0,
                    planned_on: grid.cells().to_vec(),
                });
                self.best_remaining = f64::INFINITY;
                self.best_time = time;
            }
            Err(e) => {
                self.path = None;
                let why = format!(
                    "{} for the robot's footprint (circumscribed radius {:.3} m + margin {:.3} m) \
                     on the {} map",
                    e,
                    self.footprint.circumscribed(),
                    self.margin,
                    self.spec.map.name()
                );
                let proven = matches!(e, PlanError::NoPath | PlanError::GoalInCollision);
                if !proven {
                    // The robot itself is too close to an obstacle (or off the map): back off
                    // and try again; only a robot that stays stuck is reported.
                    self.stuck += 1;
                    if self.stuck > MAX_STUCK_RECOVERIES {
                        self.unreachable = Some(format!(
                            "the robot cannot get clear of the obstacles around it after \
                             {MAX_STUCK_RECOVERIES} recoveries: {why}"
                        ));
                    } else {
                        self.start_recovery(time, o);
                    }
                } else if self.spec.map == MapSource::Known && self.first_length.is_none() {
                    // The true map, from the start: a proof.
                    self.unreachable = Some(why);
                } else if self.verifying_unreachable {
                    self.unreachable = Some(format!("the map so far leaves no path: {why}"));
                } else {
                    // Phantom or stale cells (or, on the known map, the robot's own place) may
                    // close the way: recover (which clears weak cells) and plan again before
                    // reporting.
                    self.verifying_unreachable = true;
                    self.start_recovery(time, o);
                }
            }
        }
    }

    fn record_plan(&mut self, time: f64, reason: &'static str, points: &[[f64; 2]], length: f64) {
        if self.first_length.is_none() {
            self.first_length = Some(length);
        } else {
            self.replans += 1;
        }
        self.plans.push(PlanRecord {
            time,
            reason: reason.to_string(),
            points: points.to_vec(),
            length,
        });
    }

    fn plan_on(
        &self,
        grid: &OccupancyGrid,
        o: &PlantOutputs,
        target: [f64; 2],
    ) -> Result<Path, PlanError> {
        let here = [o.x, o.y];
        match self.footprint {
            Footprint::Disc { radius } => {
                let planner = DiscPlanner::new(grid, radius, self.margin, self.cost);
                let start = match planner.plan(here, target) {
                    Err(PlanError::StartInCollision) => self
                        .free_start(grid, here, |i, j| planner.is_free(i, j))
                        .ok_or(PlanError::StartInCollision)?,
                    other => return other.map(|p| with_start(planner.smooth(&p), here)),
                };
                planner
                    .plan(start, target)
                    .map(|p| with_start(planner.smooth(&p), here))
            }
            Footprint::Box { .. } => {
                let shape = self.box_shape.clone().expect("a box robot has its shape");
                let planner = BoxPlanner::with_shape(grid, shape, self.cost);
                let pose = Pose {
                    x: o.x,
                    y: o.y,
                    theta: o.theta,
                };
                let bins = planner.bins();
                let bin = |theta: f64| {
                    (theta.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * bins as f64)
                        .round() as usize
                        % bins
                };
                match planner.plan(pose, target) {
                    Err(PlanError::StartInCollision) => {
                        let k = bin(o.theta);
                        let start = self
                            .free_start(grid, here, |i, j| planner.is_free(i, j, k))
                            .ok_or(PlanError::StartInCollision)?;
                        let p = planner.plan(
                            Pose {
                                x: start[0],
                                y: start[1],
                                theta: o.theta,
                            },
                            target,
                        )?;
                        Ok(with_start(planner.smooth(&p), here))
                    }
                    other => other.map(|p| with_start(planner.smooth(&p), here)),
                }
            }
        }
    }

    /// The nearest cell centre within [`START_SEARCH`] of `here` that `free` accepts.
    fn free_start(
        &self,
        grid: &OccupancyGrid,
        here: [f64; 2],
        free: impl Fn(usize, usize) -> bool,
    ) -> Option<[f64; 2]> {
        let g = grid.geometry();
        let (ci, cj) = g.cell_of(here)?;
        let reach = (START_SEARCH / g.resolution).ceil() as i64;
        let mut best: Option<(f64, [f64; 2])> = None;
        for dj in -reach..=reach {
            for di in -reach..=reach {
                let (i, j) = (ci as i64 + di, cj as i64 + dj);
                if !g.contains(i, j) || !free(i as usize, j as usize) {
                    continue;
                }
                let c = g.center(i as usize, j as usize);
                let d = distance(c, here);
                if d <= START_SEARCH && best.is_none_or(|(b, _)| d < b) {
                    best = Some((d, c));
                }
            }
        }
        best.map(|(_, c)| c)
    }

    fn start_recovery(&mut self, time: f64, o: &PlantOutputs) {
        self.recoveries += 1;
        self.path = None;
        self.turning_in_place = false;
        self.recovery = Some(if self.rescan_by_rotating {
            Recovery::Rotate {
                start_theta: o.theta,
            }
        } else {
            Recovery::BackOff {
                since: time,
                from: [o.x, o.y],
                heading: o.theta,
            }
        });
    }

    fn finish_recovery(&mut self, o: &PlantOutputs) {
        self.recovery = None;
        if let Map::Sensed(grid, occupancy) = &mut self.map {
            // Below three hits' worth of evidence counts as weak (l_occ = 0.85 per hit).
            let weak = 3.0 * grid.model().l_occ;
            grid.clear_occupied_within([o.x, o.y], self.max_range, weak);
            *occupancy = grid.occupancy();
            self.occupied = occupied_indices(occupancy);
        }
        self.replan = Some("recovery");
        self.last_plan = f64::NEG_INFINITY;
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
        let c = self.decide(time, base, o, sensing);
        if !self.stopping {
            self.hold = None;
        }
        c
    }

    fn decide(
        &mut self,
        time: f64,
        base: &ReferenceSample,
        o: &PlantOutputs,
        sensing: Option<&Sensing<'_>>,
    ) -> Command {
        let here = [o.x, o.y];
        if let Some(last) = self.last_position {
            self.travelled += distance(last, here);
        }
        self.last_position = Some(here);
        let pass = Command {
            sample: *base,
            steering: false,
        };
        if self.unreachable.is_some() {
            return self.stop(base, o);
        }
        if base.v_d.is_nan() || base.v_d <= 0.0 {
            return pass;
        }
        let mut tick = time - self.last_tick >= TICK;
        if let Some(s) = sensing
            && self.last_scan != Some(s.scan_index)
        {
            self.last_scan = Some(s.scan_index);
            self.take_scan(s);
            tick = true;
        }
        if tick {
            self.last_tick = time;
        }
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
            self.direct = self.direct_clear(here, target);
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
                return self.turn_to(base, o, turn);
            }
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
            true => self.follow(base, o),
            false => self.stop(base, o),
        }
    }

    /// Remaining length to the target along the path (or straight when direct).
    fn remaining(&self, here: [f64; 2], target: [f64; 2]) -> f64 {
        match &self.path {
            Some(p) if !self.direct => {
                let k = p.segment;
                distance(here, p.points[k + 1])
                    + p.points[k + 1..]
                        .windows(2)
                        .map(|w| distance(w[0], w[1]))
                        .sum::<f64>()
            }
            _ => distance(here, target),
        }
    }

    fn needs_turn_in_place(&mut self, turn: f64) -> bool {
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
    fn stop(&mut self, base: &ReferenceSample, o: &PlantOutputs) -> Command {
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

    fn turn_to(&self, base: &ReferenceSample, o: &PlantOutputs, turn: f64) -> Command {
        Command {
            sample: ReferenceSample {
                v_d: 0.0,
                theta_d: o.theta + turn,
                ..*base
            },
            steering: true,
        }
    }

    /// Pure pursuit on the active path (see the module docs).
    fn follow(&mut self, base: &ReferenceSample, o: &PlantOutputs) -> Command {
        let here = [o.x, o.y];
        let lookahead = self.spec.lookahead;
        let path = self.path.as_mut().expect("following a path");
        let last = path.points.len() - 1;
        // Advance the segment: past a smooth vertex once the projection passes it, past a
        // sharp one once the robot is at it.
        while path.segment + 1 < last {
            let (a, b) = (path.points[path.segment], path.points[path.segment + 1]);
            let len = distance(a, b);
            let along = if len > 0.0 {
                ((here[0] - a[0]) * (b[0] - a[0]) + (here[1] - a[1]) * (b[1] - a[1])) / len
            } else {
                0.0
            };
            let reached = if path.sharp[path.segment + 1] {
                distance(here, b) < VERTEX_REACHED || along >= len
            } else {
                along >= len
            };
            if !reached {
                break;
            }
            path.segment += 1;
        }
        let k = path.segment;
        let (a, b) = (path.points[k], path.points[k + 1]);
        // The pursuit point: `lookahead` ahead of the projection, stopping at a sharp vertex.
        let len = distance(a, b);
        let along = if len > 0.0 {
            (((here[0] - a[0]) * (b[0] - a[0]) + (here[1] - a[1]) * (b[1] - a[1])) / len)
                .clamp(0.0, len)
        } else {
            0.0
        };
        let mut budget = lookahead;
        let mut seg = k;
        let mut from_along = along;
        let mut covered = 0.0;
        let mut to_sharp = f64::INFINITY;
        let pursuit = loop {
            let (p, q) = (path.points[seg], path.points[seg + 1]);
            let l = distance(p, q);
            let left = (l - from_along).max(0.0);
            let sharp_end = seg + 1 < last && path.sharp[seg + 1];
            if sharp_end {
                to_sharp = covered + left;
            }
            if budget <= left || seg + 1 == last || sharp_end {
                let u = if l > 0.0 {
                    ((from_along + budget.min(left)) / l).clamp(0.0, 1.0)
                } else {
                    1.0
                };
                break [p[0] + u * (q[0] - p[0]), p[1] + u * (q[1] - p[1])];
            }
            budget -= left;
            covered += left;
            seg += 1;
            from_along = 0.0;
        };
        let backward = path.reverse[k];
        let segment_heading = bearing(a, b);
        let travel_bearing = if distance(here, pursuit) > 0.5 * VERTEX_REACHED {
            bearing(here, pursuit)
        } else {
            segment_heading
        };
        // Backward, the robot faces away from the pursuit point.
        let goal_bearing = if backward {
            travel_bearing + std::f64::consts::PI
        } else {
            travel_bearing
        };
        let turn = wrap_angle(goal_bearing - o.theta);
        if self.needs_turn_in_place(turn) {
            let rate = turn.signum() * o.omega.abs().max(1.0);
            if self.motion_hits(o, 0.0, rate) {
                return self.stop(base, o);
            }
            return self.turn_to(base, o, turn);
        }
        let mut v = base.v_d * turn.cos().max(0.0);
        if to_sharp.is_finite() {
            v = v.min((2.0 * APPROACH_DECELERATION * to_sharp).sqrt() + 0.02);
        }
        if backward {
            v = -v.min(BACKOFF_SPEED);
        }
        let command = Command {
            sample: ReferenceSample {
                v_d: v,
                theta_d: o.theta + turn,
                ..*base
            },
            steering: true,
        };
        self.safe(command, o)
    }

    /// The recovery's current phase.
    fn recover(
        &mut self,
        time: f64,
        phase: Recovery,
        base: &ReferenceSample,
        o: &PlantOutputs,
    ) -> Command {
        match phase {
            Recovery::Rotate { start_theta } => {
                let turned = o.theta - start_theta;
                if turned.abs() >= std::f64::consts::TAU {
                    self.recovery = Some(Recovery::BackOff {
                        since: time,
                        from: [o.x, o.y],
                        heading: o.theta,
                    });
                    return self.stop(base, o);
                }
                // Keep the heading set point a quarter turn ahead: a steady spin.
                self.turn_to(base, o, std::f64::consts::FRAC_PI_2)
            }
            Recovery::BackOff {
                since,
                from,
                heading,
            } => {
                let moved = distance(from, [o.x, o.y]);
                let settle = Recovery::Settle {
                    until: time + SETTLE_TIME,
                };
                if moved >= self.spec.backoff_distance
                    || time - since > BACKOFF_TIME
                    || self.spec.backoff_distance == 0.0
                {
                    self.recovery = Some(settle);
                    return self.stop(base, o);
                }
                // Straight back on the heading held from the start of the back-off: the
                // robot reverses the way it came in, without turning (a turn in place near
                // obstacles is only made where a plan checked it).
                if self.behind_blocked(o) {
                    self.recovery = Some(settle);
                    return self.stop(base, o);
                }
                Command {
                    sample: ReferenceSample {
                        v_d: -BACKOFF_SPEED,
                        theta_d: o.theta + wrap_angle(heading - o.theta),
                        ..*base
                    },
                    steering: true,
                }
            }
            Recovery::Settle { until } => {
                if time >= until {
                    self.finish_recovery(o);
                }
                self.stop(base, o)
            }
        }
    }

    /// The newest scan's hit points in the robot's frame: (ahead, left).
    fn local_hits<'a>(&'a self, o: &PlantOutputs) -> impl Iterator<Item = [f64; 2]> + 'a {
        let (s, c) = o.theta.sin_cos();
        let (x, y) = (o.x, o.y);
        self.hits.iter().map(move |h| {
            let (dx, dy) = (h[0] - x, h[1] - y);
            [dx * c + dy * s, -dx * s + dy * c]
        })
    }

    /// Whether a hit point lies in the footprint (grown by the safety margin) swept back by
    /// the back-off's stopping distance.
    fn behind_blocked(&self, o: &PlantOutputs) -> bool {
        let grow = self.safety.safety_margin;
        let (hl, hw) = (self.footprint.half_length(), self.footprint.half_width());
        let reach = BACKOFF_SPEED * BACKOFF_SPEED / (2.0 * BRAKING_DECELERATION) + 0.05;
        self.local_hits(o)
            .any(|[f, l]| f < 0.0 && -f < hl + grow + reach && l.abs() < hw + grow)
    }

    /// The last safety check against the newest scan, and the slow-down for the free distance
    /// ahead (see the module docs).
    fn safe(&mut self, mut command: Command, o: &PlantOutputs) -> Command {
        let v = command.sample.v_d;
        if v < 0.0 && self.behind_blocked(o) {
            command.sample.v_d = 0.0;
            return command;
        }
        if v.is_nan() || v <= 0.0 {
            return command;
        }
        let grow = self.safety.safety_margin;
        let (hl, hw) = (self.footprint.half_length(), self.footprint.half_width());
        let stopping = v * v / (2.0 * BRAKING_DECELERATION) + 0.05;
        let disc = matches!(self.footprint, Footprint::Disc { .. });
        let r = self.footprint.circumscribed() + grow;
        let mut free_ahead = f64::INFINITY;
        for [f, l] in self.local_hits(o) {
            let inside = if disc {
                // The disc swept ahead: a capsule from the centre to `stopping` ahead.
                let along = f.clamp(0.0, stopping);
                (f - along).hypot(l) < r
            } else {
                f > -hl - grow && f < hl + grow + stopping && l.abs() < hw + grow
            };
            if inside {
                command.sample.v_d = 0.0;
                command.steering = true;
                return command;
            }
            if f > 0.0 && l.abs() < hw + self.margin {
                free_ahead = free_ahead.min(f - hl);
            }
        }
        let p = &self.safety;
        let slow = ((free_ahead - p.safety_margin) / (p.slow_distance - p.safety_margin))
            .clamp(p.min_speed, 1.0);
        if slow < 1.0 {
            command.sample.v_d = v * slow;
            command.steering = true;
        }
        // A box sweeps its corners sideways while it turns: the motion predicted from the
        // commanded speed and the measured yaw rate must not close in on a hit point.
        if !disc && self.motion_hits(o, command.sample.v_d, o.omega) {
            command.sample.v_d = 0.0;
            command.steering = true;
            if self.motion_hits(o, 0.0, o.omega) {
                self.stopping = true;
                command.sample.theta_d = *self.hold.get_or_insert(o.theta);
            }
        }
        command
    }

    /// Whether the footprint (grown by the safety margin), moved for up to
    /// [`PREDICTION_HORIZON`] at forward speed `v` and yaw rate `omega` from the current pose,
    /// comes closer than that growth to a hit point of the newest scan that it is now farther
    /// from (points it already touches do not freeze it).
    fn motion_hits(&self, o: &PlantOutputs, v: f64, omega: f64) -> bool {
        let grow = self.safety.safety_margin;
        let (hl, hw) = (self.footprint.half_length(), self.footprint.half_width());
        let disc = matches!(self.footprint, Footprint::Disc { .. });
        // Signed distance from a point in the robot frame to the footprint.
        let gap = |f: f64, l: f64| {
            if disc {
                f.hypot(l) - hl
            } else {
                let (dx, dy) = (f.abs() - hl, l.abs() - hw);
                if dx > 0.0 || dy > 0.0 {
                    dx.max(0.0).hypot(dy.max(0.0))
                } else {
                    dx.max(dy)
                }
            }
        };
        // The predicted poses (x, y, sin θ, cos θ) at PREDICTION_HORIZON·k/5, k = 1…5: the
        // same for every hit point, so computed once.
        const STEPS: usize = 5;
        let poses: [[f64; 4]; STEPS] = std::array::from_fn(|j| {
            let t = PREDICTION_HORIZON * (j + 1) as f64 / STEPS as f64;
            let theta = o.theta + omega * t;
            let mid = o.theta + 0.5 * omega * t;
            let (x, y) = (o.x + v * t * mid.cos(), o.y + v * t * mid.sin());
            let (s, c) = theta.sin_cos();
            [x, y, s, c]
        });
        let (s0, c0) = o.theta.sin_cos();
        // A point farther than R + grow + |v|·T from the centre now (R the circumscribed
        // radius) is farther than `grow` from the footprint at every predicted pose, whose
        // centre moves by at most |v|·T: such points are skipped (the slack covers rounding).
        let reach = (self.footprint.circumscribed() + grow + v.abs() * PREDICTION_HORIZON)
            * (1.0 + 1e-9)
            + 1e-9;
        self.hits.iter().any(|h| {
            let (dx, dy) = (h[0] - o.x, h[1] - o.y);
            if dx * dx + dy * dy > reach * reach {
                return false;
            }
            let now = gap(dx * c0 + dy * s0, -dx * s0 + dy * c0);
            poses.iter().any(|&[x, y, s, c]| {
                let (dx, dy) = (h[0] - x, h[1] - y);
                let later = gap(dx * c + dy * s, -dx * s + dy * c);
                later < grow && later < now - 1e-4
            })
        })
    }
}

/// The path with the robot's own position as its first point (the planner starts from a
/// cell centre).
fn with_start(mut path: Path, here: [f64; 2]) -> Path {
    if path.points.first() != Some(&here) {
        if path.points.len() >= 2 && distance(path.points[0], here) < 1e-9 {
            path.points[0] = here;
        } else {
            path.points.insert(0, here);
            if !path.headings.is_empty() {
                path.headings.insert(0, path.headings[0]);
            }
        }
        path.length = path.points.windows(2).map(|w| distance(w[0], w[1])).sum();
    }
    if path.points.len() < 2 {
        path.points.push(here);
    }
    path
}
