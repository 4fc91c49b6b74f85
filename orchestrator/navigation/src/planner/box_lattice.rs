//! The box robot's planner: a state lattice of (cell, heading bin) with forward and backward
//! steps and turns in place, any-angle shortcuts for a differential drive (see the module doc
//! of [`crate::planner`]).
use pathfinding::prelude::astar;

use super::{ClearanceCost, Cost, MOVES, PlanError, PlannedPath, Planner};
use super::{convex_hull, distance_transform, polygon_footprint};
use super::{distance_between, octile, polyline_length};
use crate::grid::{GridGeometry, OccupancyGrid, Rect, box_corners, convex_polygon_overlaps_rect};
use rapier_world::Pose;

/// Cost factor of a step backward against the same step forward: the box lattice reverses
/// only where that saves more than twice the distance (out of a dead end, typically).
pub const REVERSE_FACTOR: f64 = 2.0;

/// Sub-steps per heading bin in the cover of a turn's swept area.
const TURN_SUBSTEPS: usize = 8;

/// One translation of the box lattice: the index into [`MOVES`] and the cell offsets it
/// sweeps.
type Step = (usize, Vec<(i64, i64)>);

/// The map-independent tables of a box robot: per heading bin the cells the rectangle covers,
/// the cells each forward translation sweeps and the cover of each turn to an adjacent bin.
/// Built once per robot and shared by every replan ([`BoxPlanner::with_shape`]).
#[derive(Debug, Clone)]
pub struct BoxShape {
    resolution: f64,
    bins: usize,
    half_extents: [f64; 2],
    footprints: Vec<Vec<(i64, i64)>>,
    /// The forward move of each bin (index into [`MOVES`]) and the cells it sweeps; `None`
    /// for a bin whose heading is not one of the 8 move directions (a turn-only state).
    forward: Vec<Option<Step>>,
    /// The same for the step backward (reversing, the opposite move at the same heading).
    backward: Vec<Option<Step>>,
    turns: Vec<[Vec<(i64, i64)>; 2]>,
    turn_cost: f64,
    reach: f64,
}

impl BoxShape {
    /// The tables for a rectangle of `half_length` × `half_width`, each grown by `margin`, on
    /// cells of `resolution`, with `bins` heading bins (bin k is heading 2πk/bins; `bins` is
    /// a positive multiple of 8, so the 8 move directions are bins).
    pub fn new(
        resolution: f64,
        half_length: f64,
        half_width: f64,
        margin: f64,
        bins: usize,
    ) -> Self {
        assert!(
            bins >= 8 && bins.is_multiple_of(8),
            "heading bins must be a positive multiple of 8, got {bins}"
        );
        let res = resolution;
        let half = [half_length + margin, half_width + margin];
        let rho = half[0].hypot(half[1]);
        let dtheta = std::f64::consts::TAU / bins as f64;
        let heading = |k: usize| k as f64 * dtheta;
        let footprints: Vec<_> = (0..bins)
            .map(|k| polygon_footprint(&box_corners([0.0, 0.0], half, heading(k)), res))
            .collect();
        let per_move = bins / 8;
        let forward: Vec<_> = (0..bins)
            .map(|k| {
                k.is_multiple_of(per_move).then(|| {
                    let m = k / per_move;
                    let (di, dj) = MOVES[m];
                    let a = box_corners([0.0, 0.0], half, heading(k));
                    let b = box_corners([di as f64 * res, dj as f64 * res], half, heading(k));
                    (m, polygon_footprint(&convex_hull(&[a, b].concat()), res))
                })
            })
            .collect();
        let backward: Vec<_> = (0..bins)
            .map(|k| {
                k.is_multiple_of(per_move).then(|| {
                    let m = (k / per_move + 4) % 8;
                    let (di, dj) = MOVES[m];
                    let a = box_corners([0.0, 0.0], half, heading(k));
                    let b = box_corners([di as f64 * res, dj as f64 * res], half, heading(k));
                    (m, polygon_footprint(&convex_hull(&[a, b].concat()), res))
                })
            })
            .collect();
        // A rectangle at φ within δ/2 of a sample φ_s lies inside the sample's rectangle grown
        // by ρ·δ/2 on each side (no point moves farther than ρ·δ/2), so the grown samples
        // cover the whole turn.
        let delta = dtheta / TURN_SUBSTEPS as f64;
        let grow = rho * delta / 2.0;
        let grown = [half[0] + grow, half[1] + grow];
        let turns: Vec<[Vec<(i64, i64)>; 2]> = (0..bins)
            .map(|k| {
                [1.0, -1.0].map(|sign| {
                    let mut cells: Vec<(i64, i64)> = (0..=TURN_SUBSTEPS)
                        .flat_map(|s| {
                            let phi = heading(k) + sign * s as f64 * delta;
                            polygon_footprint(&box_corners([0.0, 0.0], grown, phi), res)
                        })
                        .collect();
                    cells.sort_unstable();
                    cells.dedup();
                    cells
                })
            })
            .collect();
        let farthest = footprints
            .iter()
            .chain(forward.iter().flatten().map(|(_, c)| c))
            .chain(backward.iter().flatten().map(|(_, c)| c))
            .chain(turns.iter().flatten())
            .flatten()
            .map(|&(di, dj)| res * (di as f64).hypot(dj as f64))
            .fold(0.0, f64::max);
        BoxShape {
            resolution,
            bins,
            half_extents: half,
            footprints,
            forward,
            backward,
            turns,
            turn_cost: rho * dtheta,
            reach: farthest,
        }
    }
}

/// A box robot's planner over a fixed map (see the module doc).
#[derive(Debug, Clone)]
pub struct BoxPlanner {
    grid: OccupancyGrid,
    distance: Vec<f64>,
    shape: std::sync::Arc<BoxShape>,
    cost: ClearanceCost,
}

impl BoxPlanner {
    /// The planner for a rectangle of `half_length` × `half_width`, each grown by `margin`,
    /// with `bins` heading bins (bin k is heading 2πk/bins, a positive multiple of 8) and the
    /// default clearance cost.
    pub fn new(
        grid: &OccupancyGrid,
        half_length: f64,
        half_width: f64,
        margin: f64,
        bins: usize,
    ) -> Self {
        let shape = BoxShape::new(
            grid.geometry().resolution,
            half_length,
            half_width,
            margin,
            bins,
        );
        Self::with_shape(grid, std::sync::Arc::new(shape), ClearanceCost::default())
    }

    /// The planner on `grid` for the precomputed `shape` (built for the grid's resolution)
    /// with clearance cost `cost` on the translations: a move of length ℓ into cell c costs
    /// `ℓ·(1 + w·max(0, d_pref − (d(c) − half_width)))`, d the distance transform and
    /// half_width the grown half-width.
    pub fn with_shape(
        grid: &OccupancyGrid,
        shape: std::sync::Arc<BoxShape>,
        cost: ClearanceCost,
    ) -> Self {
        assert!(
            (shape.resolution - grid.geometry().resolution).abs() <= 1e-12 * shape.resolution,
            "box shape built for another resolution"
        );
        BoxPlanner {
            grid: grid.clone(),
            distance: distance_transform(grid),
            shape,
            cost,
        }
    }

    /// Distance from cell `(i, j)`'s centre to the nearest occupied cell's centre, m.
    pub fn distance(&self, i: usize, j: usize) -> f64 {
        self.distance[self.grid.geometry().index(i, j)]
    }

    /// Number of heading bins.
    pub fn bins(&self) -> usize {
        self.shape.bins
    }

    /// The heading of bin `k`, rad.
    pub fn heading(&self, k: usize) -> f64 {
        k as f64 * std::f64::consts::TAU / self.shape.bins as f64
    }

    /// The heading bin nearest to `theta`.
    pub fn bin_of(&self, theta: f64) -> usize {
        let bins = self.shape.bins;
        (theta.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU * bins as f64).round()
            as usize
            % bins
    }

    /// The half-extents grown by the margin, m.
    pub fn half_extents(&self) -> [f64; 2] {
        self.shape.half_extents
    }

    /// The cost of a turn by one bin: ρ·Δθ, m.
    pub fn turn_cost(&self) -> f64 {
        self.shape.turn_cost
    }

    /// The offsets of the cells the rectangle at bin `k`, centred on a cell's centre, overlaps.
    pub fn footprint(&self, k: usize) -> &[(i64, i64)] {
        &self.shape.footprints[k]
    }

    fn clear(&self, i: usize, j: usize, cells: &[(i64, i64)]) -> bool {
        let g = self.grid.geometry();
        // Fast path, exact: the nearest occupied centre is farther than the farthest offset of
        // any footprint, sweep or turn cover, so no cell of the set is occupied.
        if self.distance[g.index(i, j)] > self.shape.reach {
            return true;
        }
        cells.iter().all(|&(di, dj)| {
            let (a, b) = (i as i64 + di, j as i64 + dj);
            !g.contains(a, b) || !self.grid.is_occupied(a as usize, b as usize)
        })
    }

    /// Whether the rectangle at cell `(i, j)`'s centre and bin `k` overlaps no occupied cell.
    pub fn is_free(&self, i: usize, j: usize, k: usize) -> bool {
        self.clear(i, j, &self.shape.footprints[k])
    }

    /// The moves from state `(i, j, k)` (assumed free) to free states, with their costs: the
    /// A* graph. A differential drive moves along its heading: one step forward (when bin k's
    /// heading is a move direction), costing its length times the clearance factor, one step
    /// backward at [`REVERSE_FACTOR`] times that (reversing out of a dead end), and the turns
    /// in place to the adjacent bins, costing ρ·Δθ.
    pub fn successors(&self, state: (usize, usize, usize)) -> Vec<((usize, usize, usize), f64)> {
        let (i, j, k) = state;
        let g = self.grid.geometry();
        let bins = self.shape.bins;
        let mut out = Vec::with_capacity(4);
        for (step, factor) in [
            (&self.shape.forward[k], 1.0),
            (&self.shape.backward[k], REVERSE_FACTOR),
        ] {
            let Some((m, sweep)) = step else { continue };
            let (di, dj) = MOVES[*m];
            let (a, b) = (i as i64 + di, j as i64 + dj);
            if g.contains(a, b) && self.clear(i, j, sweep) {
                let length = if di * dj != 0 {
                    std::f64::consts::SQRT_2
                } else {
                    1.0
                } * g.resolution;
                let spare =
                    self.distance[g.index(a as usize, b as usize)] - self.shape.half_extents[1];
                let clearance = 1.0 + self.cost.weight * (self.cost.preferred - spare).max(0.0);
                out.push(((a as usize, b as usize, k), length * clearance * factor));
            }
        }
        for (side, next) in [(0, (k + 1) % bins), (1, (k + bins - 1) % bins)] {
            if self.clear(i, j, &self.shape.turns[k][side]) {
                out.push(((i, j, next), self.shape.turn_cost));
            }
        }
        out
    }

    /// The cheapest path from `start` (position and heading, snapped to the nearest cell
    /// centre and heading bin) to `goal` (a position, any heading).
    pub fn plan(&self, start: Pose, goal: [f64; 2]) -> Result<PlannedPath, PlanError> {
        let g = *self.grid.geometry();
        let s = g
            .cell_of([start.x, start.y])
            .ok_or(PlanError::StartOutsideGrid)?;
        let t = g.cell_of(goal).ok_or(PlanError::GoalOutsideGrid)?;
        let bins = self.shape.bins;
        let bin = self.bin_of(start.theta);
        if !self.is_free(s.0, s.1, bin) {
            return Err(PlanError::StartInCollision);
        }
        if (0..bins).all(|k| !self.is_free(t.0, t.1, k)) {
            return Err(PlanError::GoalInCollision);
        }
        let res = g.resolution;
        let (states, cost) = astar(
            &(s.0, s.1, bin),
            |&st| self.successors(st).into_iter().map(|(to, c)| (to, Cost(c))),
            |&(i, j, _)| Cost(octile((i, j), t) * res),
            |&(i, j, _)| (i, j) == t,
        )
        .ok_or(PlanError::NoPath)?;
        let points: Vec<[f64; 2]> = states.iter().map(|&(i, j, _)| g.center(i, j)).collect();
        Ok(PlannedPath {
            length: polyline_length(&points),
            headings: states.iter().map(|&(_, _, k)| self.heading(k)).collect(),
            points,
            cost: cost.0,
        })
    }

    /// Whether the rectangle at `heading`, translated straight from `a` to `b`, overlaps no
    /// occupied cell: every cell in the bounding box of the swept area (the convex hull of
    /// the rectangle at both ends) is tested exactly against that hull.
    pub fn sweep_clear(&self, a: [f64; 2], b: [f64; 2], heading: f64) -> bool {
        let hull = convex_hull(
            &[
                box_corners(a, self.shape.half_extents, heading),
                box_corners(b, self.shape.half_extents, heading),
            ]
            .concat(),
        );
        self.polygon_clear(&hull)
    }

    /// Whether any occupied cell overlaps the convex polygon `poly` (exact per cell).
    fn polygon_clear(&self, poly: &[[f64; 2]]) -> bool {
        let g = self.grid.geometry();
        let b = Rect::bounding(poly.iter().copied());
        let (lo_x, hi_x, lo_y, hi_y) = (b.x_min, b.x_max, b.y_min, b.y_max);
        let col = |x: f64| ((x - g.x_min) / g.resolution).floor() as i64;
        let row = |y: f64| ((y - g.y_min) / g.resolution).floor() as i64;
        for j in row(lo_y).max(0)..=row(hi_y).min(g.ny as i64 - 1) {
            for i in col(lo_x).max(0)..=col(hi_x).min(g.nx as i64 - 1) {
                let (i, j) = (i as usize, j as usize);
                if self.grid.is_occupied(i, j)
                    && convex_polygon_overlaps_rect(poly, &g.cell_rect(i, j))
                {
                    return false;
                }
            }
        }
        true
    }

    /// Whether the rectangle turning in place at `center` from heading `from` to heading `to`
    /// (the short way) overlaps no occupied cell: rectangles every δ ≤ 2° of the turn, each
    /// grown by ρ·δ/2, cover the swept area (no point of the turning rectangle is farther than
    /// that from a sample), and each is tested exactly against every cell it may touch.
    pub fn turn_clear(&self, center: [f64; 2], from: f64, to: f64) -> bool {
        let turn = crate::signals::wrap_angle(to - from);
        let half = self.shape.half_extents;
        let rho = half[0].hypot(half[1]);
        let samples = (turn.abs() / 2f64.to_radians()).ceil().max(1.0) as usize;
        let delta = turn.abs() / samples as f64;
        let grow = rho * delta / 2.0;
        let grown = [half[0] + grow, half[1] + grow];
        (0..=samples).all(|s| {
            let phi = from + turn * s as f64 / samples as f64;
            self.polygon_clear(&box_corners(center, grown, phi))
        })
    }

    /// Any-angle shortcuts for a differential drive: from each kept point (reached at heading
    /// h), jump to the farthest later point p such that the robot can turn in place from h to
    /// face p ([`BoxPlanner::turn_clear`]) and drive straight there
    /// ([`BoxPlanner::sweep_clear`]); the lattice's own step is kept (forward or backward) when
    /// no shortcut passes. `headings[i]` of the result is the robot's heading on segment i
    /// (pointing against the segment on a backward one; the last point keeps the last
    /// segment's). The cost is recomputed as length, plus (factor − 1) × the reversed length,
    /// plus the turns' arcs ρ·|Δθ|.
    pub fn smooth(&self, path: &PlannedPath) -> PlannedPath {
        let (pts, hs) = (&path.points, &path.headings);
        if pts.len() < 2 || hs.len() != pts.len() {
            return path.clone();
        }
        // Drop the turn-in-place states: keep distinct positions (a turn is re-checked by
        // the shortcut's own turn test).
        let mut stops: Vec<([f64; 2], f64)> = vec![(pts[0], hs[0])];
        for (p, h) in pts.iter().zip(hs).skip(1) {
            if stops.last().is_some_and(|(q, _)| q == p) {
                stops.last_mut().unwrap().1 = *h;
            } else {
                stops.push((*p, *h));
            }
        }
        let rho = self.shape.half_extents[0].hypot(self.shape.half_extents[1]);
        let direction = |a: [f64; 2], b: [f64; 2]| (b[1] - a[1]).atan2(b[0] - a[0]);
        let (mut points, mut headings) = (vec![stops[0].0], Vec::new());
        let mut heading = hs[0];
        let mut turned = 0.0;
        let mut reversed = 0.0;
        let mut i = 0;
        while i + 1 < stops.len() {
            // The lattice step i → i+1 translates at the heading held at stop i: forward when
            // that heading points along the step, else backward.
            let step_heading = stops[i].1;
            let step_backward =
                crate::signals::wrap_angle(direction(stops[i].0, stops[i + 1].0) - step_heading)
                    .abs()
                    > std::f64::consts::FRAC_PI_2;
            let mut next = None;
            for j in (i + 1..stops.len()).rev() {
                let (a, b) = (stops[i].0, stops[j].0);
                let d = direction(a, b);
                // Forward (facing d) or, as the lattice step does, backward (facing d + π).
                let facing = if j == i + 1 && step_backward {
                    crate::signals::wrap_angle(d + std::f64::consts::PI)
                } else {
                    d
                };
                if self.turn_clear(a, heading, facing) && self.sweep_clear(a, b, facing) {
                    next = Some((j, facing));
                    break;
                }
            }
            // The lattice step itself, already checked, if no shortcut passes.
            let (j, facing) = next.unwrap_or((i + 1, step_heading));
            turned += crate::signals::wrap_angle(facing - heading).abs();
            let backward = crate::signals::wrap_angle(direction(stops[i].0, stops[j].0) - facing)
                .abs()
                > std::f64::consts::FRAC_PI_2;
            if backward {
                reversed += distance_between(stops[i].0, stops[j].0);
            }
            heading = facing;
            headings.push(facing);
            points.push(stops[j].0);
            i = j;
        }
        headings.push(heading);
        let length = polyline_length(&points);
        PlannedPath {
            points,
            headings,
            length,
            cost: length + (REVERSE_FACTOR - 1.0) * reversed + rho * turned,
        }
    }
}

impl Planner for BoxPlanner {
    fn geometry(&self) -> &GridGeometry {
        self.grid.geometry()
    }

    fn plan_from(&self, start: Pose, goal: [f64; 2]) -> Result<PlannedPath, PlanError> {
        self.plan(start, goal)
    }

    fn smooth_path(&self, path: &PlannedPath) -> PlannedPath {
        self.smooth(path)
    }

    /// [`BoxPlanner::is_free`] at the heading bin nearest to `theta`.
    fn is_free_at(&self, i: usize, j: usize, theta: f64) -> bool {
        self.is_free(i, j, self.bin_of(theta))
    }
}
