//! Footprint-aware shortest paths on an [`OccupancyGrid`](crate::grid::OccupancyGrid) by A* (the `pathfinding` crate).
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
mod box_lattice;
mod cspace;
mod disc;

use std::cmp::Ordering;
use std::ops::Add;

use pathfinding::num_traits::Zero;
use thiserror::Error;

use crate::grid::GridGeometry;
pub use box_lattice::{BoxPlanner, BoxShape, REVERSE_FACTOR};
pub use cspace::{convex_hull, disc_footprint, distance_transform, polygon_footprint};
pub use disc::DiscPlanner;
use rapier_world::Pose;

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

/// A planned path (named apart from [`std::path::Path`]).
#[derive(Debug, Clone, PartialEq)]
pub struct PlannedPath {
    /// Way points (cell centres), m, start first.
    pub points: Vec<[f64; 2]>,
    /// Heading at each way point, rad (box robot only; empty for a disc).
    pub headings: Vec<f64>,
    /// Euclidean length of the polyline, m.
    pub length: f64,
    /// The planner's cost of the path (length plus clearance or turning cost), m.
    pub cost: f64,
}

/// The distance between two points, m.
fn distance_between(a: [f64; 2], b: [f64; 2]) -> f64 {
    (b[0] - a[0]).hypot(b[1] - a[1])
}

/// The length of a polyline, m.
fn polyline_length(points: &[[f64; 2]]) -> f64 {
    points
        .windows(2)
        .map(|w| distance_between(w[0], w[1]))
        .sum()
}

/// Octile distance between two cells, in cells.
pub fn octile(a: (usize, usize), b: (usize, usize)) -> f64 {
    let dx = a.0.abs_diff(b.0) as f64;
    let dy = a.1.abs_diff(b.1) as f64;
    dx.max(dy) + (std::f64::consts::SQRT_2 - 1.0) * dx.min(dy)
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

/// What the navigator asks of a planner on a fixed map: a new planner (another robot shape or
/// another search) is a type implementing this trait.
pub trait Planner {
    /// The cell layout of the map.
    fn geometry(&self) -> &GridGeometry;

    /// The cheapest path from the `start` pose to the position `goal`.
    fn plan_from(&self, start: Pose, goal: [f64; 2]) -> Result<PlannedPath, PlanError>;

    /// The path shortened by the planner's own shortcuts, each checked against the map.
    fn smooth_path(&self, path: &PlannedPath) -> PlannedPath;

    /// Whether the robot at cell `(i, j)`'s centre, heading `theta`, overlaps no occupied
    /// cell (the state a plan from that pose starts in).
    fn is_free_at(&self, i: usize, j: usize, theta: f64) -> bool;
}
