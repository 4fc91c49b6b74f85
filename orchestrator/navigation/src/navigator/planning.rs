//! The navigator's planning: a footprint-aware plan from the robot to the waypoint on the
//! current map (from a nearby free start when the robot's own cell is blocked), what a failed
//! plan means (a recovery, or a goal reported unreachable), and the record of the plans.
use super::{
    ActivePath, MAX_STUCK_RECOVERIES, MOVER_VERIFICATIONS, Navigator, START_SEARCH, distance,
};
use crate::grid::{GridGeometry, OccupancyGrid};
use crate::planner::{BoxPlanner, DiscPlanner, PlanError, PlannedPath, Planner};
use crate::signals::PlantOutputs;
use crate::spec::{MapSource, PlanRecord};
use rapier_world::{Chassis, Pose};

/// How long the robot waits at rest, in a world where a mover has been seen, each time the
/// goal is found in collision by what the latest scan hits, before it looks again, s: a
/// mover may be standing on the goal.
const GOAL_WAIT: f64 = 5.0;

impl Navigator {
    /// Plan from the robot to `target` on the current map; `Err` with the reason when the map
    /// leaves no path.
    pub(super) fn plan(
        &mut self,
        time: f64,
        o: &PlantOutputs,
        target: [f64; 2],
        reason: &'static str,
    ) {
        self.last_plan = time;
        let grid = self.planning_grid();
        let result = self.plan_on(&grid, o, target);
        match result {
            Ok(path) => self.adopt(time, reason, path, &grid),
            Err(e) => {
                self.path = None;
                let why = format!(
                    "{} for the robot's footprint (circumscribed radius {:.3} m + margin {:.3} m) \
                     on the {} map",
                    e,
                    self.footprint.bounding_radius(),
                    self.margin,
                    self.spec.map.name()
                );
                let proven = matches!(e, PlanError::NoPath | PlanError::GoalInCollision);
                if !proven {
                    // The robot itself is too close to an obstacle (or off the map): back off
                    // and try again; only a robot that stays stuck is reported.
                    self.stuck += 1;
                    if self.stuck > MAX_STUCK_RECOVERIES {
                        if let Some(path) = self.retrace_plan(o, target) {
                            return self.adopt(time, "retrace", path, &grid);
                        }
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
                    if let Some(path) = self.retrace_plan(o, target) {
                        return self.adopt(time, "retrace", path, &grid);
                    }
                    if self.mover_verifications < MOVER_VERIFICATIONS
                        && self.tracker.movers_seen() > 0
                    {
                        // Movers leave a trail of weak cells anywhere they passed: forget
                        // them in the whole map, look again and plan again. One that
                        // lingered at the goal marked it strongly: there, only what the
                        // latest scan hits stays (three times a run at most), and what it
                        // hits may be a mover standing on the goal: wait at rest for it to
                        // leave, rather than back off.
                        self.mover_verifications += 1;
                        self.clear_weak_cells_everywhere();
                        if e == PlanError::GoalInCollision {
                            if self.goal_clearings < MOVER_VERIFICATIONS {
                                // Bounded in the run: cells forgotten out of view come back
                                // as the robot drives nearer, and a plan found resets the
                                // verifications.
                                self.goal_clearings += 1;
                                self.clear_unseen_goal_cells(target);
                            }
                            self.start_wait(time, GOAL_WAIT);
                        } else {
                            self.start_recovery(time, o);
                        }
                        return;
                    }
                    self.unreachable = Some(format!(
                        "the map so far leaves no path from anywhere the robot has been: {why}"
                    ));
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

    /// Follow `path`, planned on `grid`, from now on.
    pub(super) fn adopt(
        &mut self,
        time: f64,
        reason: &'static str,
        path: PlannedPath,
        grid: &OccupancyGrid,
    ) {
        self.verifying_unreachable = false;
        self.mover_verifications = 0;
        self.stuck = 0;
        self.record_plan(time, reason, &path.points, path.length);
        let limit = self.spec.turn_in_place_deg.to_radians();
        self.path = Some(ActivePath::new(path, limit, grid.cells().to_vec()));
        self.best_remaining = f64::INFINITY;
        self.best_time = time;
    }

    pub(super) fn record_plan(
        &mut self,
        time: f64,
        reason: &'static str,
        points: &[[f64; 2]],
        length: f64,
    ) {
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

    /// A plan on `grid` from the robot to `target` by the chassis' planner.
    pub(super) fn plan_on(
        &self,
        grid: &OccupancyGrid,
        o: &PlantOutputs,
        target: [f64; 2],
    ) -> Result<PlannedPath, PlanError> {
        match self.footprint {
            Chassis::Disc { radius } => {
                let planner = DiscPlanner::new(grid, radius, self.margin, self.cost);
                plan_from_robot(&planner, o, target)
            }
            Chassis::Box { .. } => {
                let shape = self.box_shape.clone().expect("a box robot has its shape");
                plan_from_robot(&BoxPlanner::with_shape(grid, shape, self.cost), o, target)
            }
        }
    }
}

/// A plan from the robot's pose to `target` (from the nearest free start within
/// [`START_SEARCH`] when the robot's own state is blocked), smoothed, starting at the robot.
fn plan_from_robot(
    planner: &impl Planner,
    o: &PlantOutputs,
    target: [f64; 2],
) -> Result<PlannedPath, PlanError> {
    let here = [o.x, o.y];
    let pose = Pose {
        x: o.x,
        y: o.y,
        theta: o.theta,
    };
    let path = match planner.plan_from(pose, target) {
        Err(PlanError::StartInCollision) => {
            let start = free_start(planner.geometry(), here, |i, j| {
                planner.is_free_at(i, j, o.theta)
            })
            .ok_or(PlanError::StartInCollision)?;
            let pose = Pose {
                x: start[0],
                y: start[1],
                theta: o.theta,
            };
            planner.plan_from(pose, target)?
        }
        other => other?,
    };
    Ok(with_start(planner.smooth_path(&path), here))
}

/// The nearest cell centre within [`START_SEARCH`] of `here` that `free` accepts.
fn free_start(
    g: &GridGeometry,
    here: [f64; 2],
    free: impl Fn(usize, usize) -> bool,
) -> Option<[f64; 2]> {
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

/// The path with the robot's own position as its first point (the planner starts from a
/// cell centre).
fn with_start(mut path: PlannedPath, here: [f64; 2]) -> PlannedPath {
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
