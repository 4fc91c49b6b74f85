//! Footprint-aware shortest paths on an [`OccupancyGrid`] by A* (the `pathfinding` crate).
//!
//! - [`DiscPlanner`]: a disc robot of radius r + margin m. The configuration space is exact on
//!   the grid: a cell is free iff the disc centred at the cell's centre overlaps no occupied
//!   cell (the test of [`disc_footprint`]). It is computed from an exact Euclidean distance
//!   transform (Felzenszwalb–Huttenlocher) of the occupied cells: with d the distance from a
//!   cell's centre to the nearest occupied cell's centre and h half a cell, the disc overlaps
//!   that cell if d − h < r + m and overlaps none if d − h√2 ≥ r + m; only the thin band in
//!   between is checked cell by cell. Moves are the 8 neighbours, length 1 or √2 cells (a
//!   diagonal also needs both side cells free); a move into cell c costs
//!   `length · (1 + w · max(0, d_pref − (d(c) − r − m)))`; the heuristic is the octile
//!   distance (admissible and consistent: every move costs at least its length).
//! - [`BoxPlanner`]: a rectangle (half-length along the heading, half-width, each grown by the
//!   margin) on a differential drive. States are (cell, heading bin), the bins a multiple of
//!   the 8 move directions; a state is free iff the rectangle at the cell's centre and the
//!   bin's heading overlaps no occupied cell. Moves: one step forward or (at twice the cost)
//!   backward along the heading (for the bins that are move directions), checked over the
//!   whole swept area (the convex hull of the rectangle at both ends) and costing its length
//!   times the clearance factor, and
//!   in-place turns to the adjacent bins, checked over a conservative cover of the swept area
//!   and costing the arc ρ·Δθ of the farthest corner (ρ the circumscribed radius): a small
//!   state lattice of the robot's own motions. The heuristic is the octile distance. The goal
//!   is a position, at any heading. Its smoothing takes any-angle shortcuts, each a turn in
//!   place and a straight translation, both checked against the map.
//!
//! Paths run through cell centres. Between two centres the robot's clearance can fall below
//! r + m by at most half a cell diagonal (res·√2/2) for the disc's shortcuts; the margin m
//! is meant to cover that.
use std::cmp::Ordering;
use std::ops::Add;

use pathfinding::num_traits::Zero;
use pathfinding::prelude::astar;
use thiserror::Error;

use super::grid::{GridGeometry, OccupancyGrid, Rect, box_corners, convex_polygon_overlaps_rect};

/// A path cost: an `f64` ordered by [`f64::total_cmp`] (A* needs a total order).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Cost(f64);

impl Eq for Cost {}
impl PartialOrd for Cost {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Cost {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}
impl Add for Cost {
    type Output = Cost;
    fn add(self, other: Cost) -> Cost {
        Cost(self.0 + other.0)
    }
}
impl Zero for Cost {
    fn zero() -> Self {
        Cost(0.0)
    }
    fn is_zero(&self) -> bool {
        self.0 == 0.0
    }
}

/// The 8 moves: (di, dj).
pub const MOVES: [(i64, i64); 8] = [
    (1, 0),
    (1, 1),
    (0, 1),
    (-1, 1),
    (-1, 0),
    (-1, -1),
    (0, -1),
    (1, -1),
];

/// Why no path was found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Error)]
pub enum PlanError {
    /// The start is outside the grid.
    #[error("start is outside the grid")]
    StartOutsideGrid,
    /// The goal is outside the grid.
    #[error("goal is outside the grid")]
    GoalOutsideGrid,
    /// The robot at the start overlaps an obstacle.
    #[error("start is in collision")]
    StartInCollision,
    /// The robot at the goal overlaps an obstacle (at every heading, for a box).
    #[error("goal is in collision")]
    GoalInCollision,
    /// Start and goal are free but not connected.
    #[error("no path from start to goal")]
    NoPath,
}

/// A planned path.
#[derive(Debug, Clone, PartialEq)]
pub struct Path {
    /// Way points (cell centres), m, start first.
    pub points: Vec<[f64; 2]>,
    /// Heading at each way point, rad (box robot only; empty for a disc).
    pub headings: Vec<f64>,
    /// Euclidean length of the polyline, m.
    pub length: f64,
    /// The planner's cost of the path (length plus clearance or turning cost), m.
    pub cost: f64,
}

fn distance_between(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

fn polyline_length(points: &[[f64; 2]]) -> f64 {
    points
        .windows(2)
        .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]))
        .sum()
}

/// Octile distance between two cells, in cells.
pub fn octile(a: (usize, usize), b: (usize, usize)) -> f64 {
    let dx = a.0.abs_diff(b.0) as f64;
    let dy = a.1.abs_diff(b.1) as f64;
    dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
}

/// Squared Euclidean distance transform along one line (Felzenszwalb–Huttenlocher): `f` the
/// input (0 at sites, a large value elsewhere), the result written to `d`.
fn edt_1d(f: &[f64], d: &mut [f64], v: &mut [usize], z: &mut [f64]) {
    let n = f.len();
    let mut k = 0usize;
    v[0] = 0;
    z[0] = f64::NEG_INFINITY;
    z[1] = f64::INFINITY;
    for q in 1..n {
        // Drop the parabolas that the new one (from site q) hides; z[0] = −∞ stops the loop.
        loop {
            let p = v[k];
            let s = ((f[q] + (q * q) as f64) - (f[p] + (p * p) as f64)) / (2.0 * (q - p) as f64);
            if s > z[k] {
                k += 1;
                v[k] = q;
                z[k] = s;
                z[k + 1] = f64::INFINITY;
                break;
            }
            k -= 1;
        }
    }
    k = 0;
    for (q, out) in d.iter_mut().enumerate() {
        while z[k + 1] < q as f64 {
            k += 1;
        }
        let p = v[k];
        let diff = q as f64 - p as f64;
        *out = diff * diff + f[p];
    }
}

/// The exact Euclidean distance, m, from each cell's centre to the nearest occupied cell's
/// centre (`f64::INFINITY` if nothing is occupied), row-major.
pub fn distance_transform(grid: &OccupancyGrid) -> Vec<f64> {
    let g = grid.geometry();
    let (nx, ny) = (g.nx, g.ny);
    const FAR: f64 = 1e20;
    let n = nx.max(ny);
    let (mut f, mut d, mut v, mut z) = (
        vec![0.0; n],
        vec![0.0; n],
        vec![0usize; n],
        vec![0.0; n + 1],
    );
    let mut sq: Vec<f64> = grid
        .cells()
        .iter()
        .map(|&o| if o { 0.0 } else { FAR })
        .collect();
    for i in 0..nx {
        for j in 0..ny {
            f[j] = sq[j * nx + i];
        }
        edt_1d(&f[..ny], &mut d[..ny], &mut v[..ny], &mut z[..ny + 1]);
        for j in 0..ny {
            sq[j * nx + i] = d[j];
        }
    }
    for j in 0..ny {
        f[..nx].copy_from_slice(&sq[j * nx..(j + 1) * nx]);
        edt_1d(&f[..nx], &mut d[..nx], &mut v[..nx], &mut z[..nx + 1]);
        sq[j * nx..(j + 1) * nx].copy_from_slice(&d[..nx]);
    }
    sq.into_iter()
        .map(|s| {
            if s >= FAR * 0.5 {
                f64::INFINITY
            } else {
                s.sqrt() * g.resolution
            }
        })
        .collect()
}

/// The cell offsets `(di, dj)` a disc of `radius` centred at a cell's centre overlaps with
/// positive area: the distance from the centre to the square of cell `(di, dj)`,
/// `res · hypot(max(0, |di| − ½), max(0, |dj| − ½))`, is below the radius.
pub fn disc_footprint(radius: f64, resolution: f64) -> Vec<(i64, i64)> {
    let reach = (radius / resolution).ceil() as i64 + 1;
    let mut cells = Vec::new();
    for dj in -reach..=reach {
        for di in -reach..=reach {
            let gx = ((di.abs() as f64) - 0.5).max(0.0) * resolution;
            let gy = ((dj.abs() as f64) - 0.5).max(0.0) * resolution;
            if gx * gx + gy * gy < radius * radius {
                cells.push((di, dj));
            }
        }
    }
    cells
}

/// The cell offsets a convex polygon given relative to a cell's centre overlaps with positive
/// area (each cell tested exactly against the polygon).
pub fn polygon_footprint(poly: &[[f64; 2]], resolution: f64) -> Vec<(i64, i64)> {
    let h = 0.5 * resolution;
    let reach = poly
        .iter()
        .map(|p| p[0].abs().max(p[1].abs()))
        .fold(0.0, f64::max);
    let reach = (reach / resolution).ceil() as i64 + 1;
    let mut cells = Vec::new();
    for dj in -reach..=reach {
        for di in -reach..=reach {
            let (cx, cy) = (di as f64 * resolution, dj as f64 * resolution);
            let rect = Rect {
                x_min: cx - h,
                y_min: cy - h,
                x_max: cx + h,
                y_max: cy + h,
            };
            if convex_polygon_overlaps_rect(poly, &rect) {
                cells.push((di, dj));
            }
        }
    }
    cells
}

/// The convex hull of points (monotone chain), counter-clockwise.
pub fn convex_hull(points: &[[f64; 2]]) -> Vec<[f64; 2]> {
    let mut pts = points.to_vec();
    pts.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    pts.dedup();
    if pts.len() < 3 {
        return pts;
    }
    let cross = |o: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        (a[0] - o[0]) * (b[1] - o[1]) - (a[1] - o[1]) * (b[0] - o[0])
    };
    let mut hull: Vec<[f64; 2]> = Vec::with_capacity(2 * pts.len());
    for pass in 0..2 {
        let start = hull.len();
        let iter: Box<dyn Iterator<Item = &[f64; 2]>> = if pass == 0 {
            Box::new(pts.iter())
        } else {
            Box::new(pts.iter().rev())
        };
        for &p in iter {
            while hull.len() >= start + 2
                && cross(hull[hull.len() - 2], hull[hull.len() - 1], p) <= 0.0
            {
                hull.pop();
            }
            hull.push(p);
        }
        hull.pop();
    }
    hull
}

/// The A* cost parameters of the disc planner.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ClearanceCost {
    /// Weight w of the clearance penalty, 1/m.
    pub weight: f64,
    /// Preferred extra clearance d_pref beyond r + m, m: closer than that, a move costs more.
    pub preferred: f64,
}

impl Default for ClearanceCost {
    /// w = 2 /m, d_pref = 0.3 m.
    fn default() -> Self {
        ClearanceCost {
            weight: 2.0,
            preferred: 0.3,
        }
    }
}

/// A disc robot's planner over a fixed map (see the module doc).
#[derive(Debug, Clone)]
pub struct DiscPlanner {
    geometry: GridGeometry,
    distance: Vec<f64>,
    free: Vec<bool>,
    component: Vec<usize>,
    radius: f64,
    cost: ClearanceCost,
}

impl DiscPlanner {
    /// The configuration space of a disc of `radius + margin` on `grid`.
    pub fn new(grid: &OccupancyGrid, radius: f64, margin: f64, cost: ClearanceCost) -> Self {
        let geometry = *grid.geometry();
        let reach = radius + margin;
        let h = 0.5 * geometry.resolution;
        let distance = distance_transform(grid);
        let footprint = disc_footprint(reach, geometry.resolution);
        let free = (0..geometry.len())
            .map(|k| {
                let d = distance[k];
                if d - h < reach {
                    false
                } else if d - h * std::f64::consts::SQRT_2 >= reach {
                    true
                } else {
                    let (i, j) = geometry.cell(k);
                    footprint.iter().all(|&(di, dj)| {
                        let (a, b) = (i as i64 + di, j as i64 + dj);
                        !geometry.contains(a, b) || !grid.is_occupied(a as usize, b as usize)
                    })
                }
            })
            .collect();
        let mut planner = DiscPlanner {
            geometry,
            distance,
            free,
            component: Vec::new(),
            radius: reach,
            cost,
        };
        planner.component = planner.components();
        planner
    }

    /// Connected components of the free cells under the planner's moves (a breadth-first
    /// flood fill from each unlabelled free cell); `usize::MAX` for a blocked cell.
    fn components(&self) -> Vec<usize> {
        let mut label = vec![usize::MAX; self.geometry.len()];
        let mut queue = std::collections::VecDeque::new();
        let mut next = 0;
        for seed in 0..self.geometry.len() {
            if !self.free[seed] || label[seed] != usize::MAX {
                continue;
            }
            label[seed] = next;
            queue.push_back(seed);
            while let Some(k) = queue.pop_front() {
                for (to, _) in self.successors(k) {
                    if label[to] == usize::MAX {
                        label[to] = next;
                        queue.push_back(to);
                    }
                }
            }
            next += 1;
        }
        label
    }

    /// The cell layout.
    pub fn geometry(&self) -> &GridGeometry {
        &self.geometry
    }

    /// The inflated radius r + m, m.
    pub fn radius(&self) -> f64 {
        self.radius
    }

    /// The clearance-cost parameters.
    pub fn cost_params(&self) -> ClearanceCost {
        self.cost
    }

    /// Whether the disc at cell `(i, j)`'s centre is clear of every occupied cell.
    pub fn is_free(&self, i: usize, j: usize) -> bool {
        self.free[self.geometry.index(i, j)]
    }

    /// Distance from cell `(i, j)`'s centre to the nearest occupied cell's centre, m.
    pub fn distance(&self, i: usize, j: usize) -> f64 {
        self.distance[self.geometry.index(i, j)]
    }

    fn step_cost(&self, to: usize, length: f64) -> f64 {
        let spare = self.distance[to] - self.radius;
        length * (1.0 + self.cost.weight * (self.cost.preferred - spare).max(0.0))
    }

    /// The free neighbours of cell index `k` with their move costs (the A* graph).
    pub fn successors(&self, k: usize) -> Vec<(usize, f64)> {
        let g = &self.geometry;
        let (i, j) = g.cell(k);
        let free = |a: i64, b: i64| g.contains(a, b) && self.is_free(a as usize, b as usize);
        let mut out = Vec::with_capacity(8);
        for (di, dj) in MOVES {
            let (a, b) = (i as i64 + di, j as i64 + dj);
            if !free(a, b) {
                continue;
            }
            let diagonal = di != 0 && dj != 0;
            if diagonal && !(free(i as i64 + di, j as i64) && free(i as i64, j as i64 + dj)) {
                continue;
            }
            let length = if diagonal {
                std::f64::consts::SQRT_2
            } else {
                1.0
            } * g.resolution;
            let to = g.index(a as usize, b as usize);
            out.push((to, self.step_cost(to, length)));
        }
        out
    }

    /// The cheapest path from `start` to `goal` (both snapped to their cells' centres). An
    /// unreachable goal is known at once from the free space's connected components, computed
    /// with the configuration space.
    pub fn plan(&self, start: [f64; 2], goal: [f64; 2]) -> Result<Path, PlanError> {
        let g = &self.geometry;
        let s = g.cell_of(start).ok_or(PlanError::StartOutsideGrid)?;
        let t = g.cell_of(goal).ok_or(PlanError::GoalOutsideGrid)?;
        if !self.is_free(s.0, s.1) {
            return Err(PlanError::StartInCollision);
        }
        if !self.is_free(t.0, t.1) {
            return Err(PlanError::GoalInCollision);
        }
        let goal_index = g.index(t.0, t.1);
        if self.component[g.index(s.0, s.1)] != self.component[goal_index] {
            return Err(PlanError::NoPath);
        }
        let res = g.resolution;
        let (cells, cost) = astar(
            &g.index(s.0, s.1),
            |&k| self.successors(k).into_iter().map(|(to, c)| (to, Cost(c))),
            |&k| Cost(octile(g.cell(k), t) * res),
            |&k| k == goal_index,
        )
        .ok_or(PlanError::NoPath)?;
        let points: Vec<[f64; 2]> = cells
            .iter()
            .map(|&k| {
                let (i, j) = g.cell(k);
                g.center(i, j)
            })
            .collect();
        Ok(Path {
            length: polyline_length(&points),
            points,
            headings: Vec::new(),
            cost: cost.0,
        })
    }

    /// Whether the straight segment `a → b` stays in free configuration space: every cell it
    /// passes through or touches is free.
    pub fn line_of_sight(&self, a: [f64; 2], b: [f64; 2]) -> bool {
        let g = &self.geometry;
        g.cell_of(a).is_some()
            && g.cell_of(b).is_some()
            && g.segment_cells(a, b, 1e-9 * g.resolution)
                .into_iter()
                .all(|(i, j)| self.is_free(i, j))
    }

    /// Shortcut a path: from each kept point, jump to the farthest later point in line of
    /// sight. Never adds a segment that fails [`DiscPlanner::line_of_sight`] (consecutive
    /// points of a planned path always pass it), and never lengthens the path. The cost is
    /// recomputed as the length (the clearance term is not evaluated off the grid).
    pub fn smooth(&self, path: &Path) -> Path {
        let pts = &path.points;
        if pts.len() < 3 {
            return path.clone();
        }
        let mut out = vec![pts[0]];
        let mut i = 0;
        while i + 1 < pts.len() {
            let mut next = i + 1;
            for j in (i + 2..pts.len()).rev() {
                if self.line_of_sight(pts[i], pts[j]) {
                    next = j;
                    break;
                }
            }
            out.push(pts[next]);
            i = next;
        }
        let length = polyline_length(&out);
        Path {
            points: out,
            headings: Vec::new(),
            length,
            cost: length,
        }
    }
}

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
    pub fn plan(&self, start: rapier_world::Pose, goal: [f64; 2]) -> Result<Path, PlanError> {
        let g = *self.grid.geometry();
        let s = g
            .cell_of([start.x, start.y])
            .ok_or(PlanError::StartOutsideGrid)?;
        let t = g.cell_of(goal).ok_or(PlanError::GoalOutsideGrid)?;
        let bins = self.shape.bins;
        let bin = (start.theta.rem_euclid(std::f64::consts::TAU) / std::f64::consts::TAU
            * bins as f64)
            .round() as usize
            % bins;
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
        Ok(Path {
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
    pub fn smooth(&self, path: &Path) -> Path {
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
        Path {
            points,
            headings,
            length,
            cost: length + (REVERSE_FACTOR - 1.0) * reversed + rho * turned,
        }
    }
}
