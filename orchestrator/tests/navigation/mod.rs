//! The navigation layer against independent truths: a brute-force Dijkstra over a graph built
//! here, a brute-force configuration space and distance transform, polygon clipping for
//! footprints, point sampling for rasterisation, analytic ray casting for mapping, a flood
//! fill for reachability, and doorways whose passability follows from their widths. A module
//! per part of the layer; the brute-force truths several of them use are here.
//!
//! `cargo test --release -p fopid-orchestrator --test suite navigation::`.

mod footprints;
mod grid;
mod mapping;
mod movers;
mod movers_world;
mod navigator;
mod noisy_map;
mod planner;
mod reachability;
mod smoothing;

use fopid_navigation::grid::{GridGeometry, OccupancyGrid, Rect, Shape};
use fopid_navigation::planner::{ClearanceCost, DiscPlanner, PlanError, PlannedPath};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier_world::Arena;

use crate::common::geometry::disc_free;

// ---------------------------------------------------------------- helpers

fn rect(x_min: f64, y_min: f64, x_max: f64, y_max: f64) -> Rect {
    Rect {
        x_min,
        y_min,
        x_max,
        y_max,
    }
}

/// A grid of `n × n` cells of `res` with each cell occupied with probability `p`.
fn random_grid(rng: &mut ChaCha8Rng, n: usize, res: f64, p: f64) -> OccupancyGrid {
    let g = GridGeometry::new(rect(0.0, 0.0, n as f64 * res, n as f64 * res), res).unwrap();
    let mut grid = OccupancyGrid::empty(g);
    for j in 0..g.ny {
        for i in 0..g.nx {
            if rng.random::<f64>() < p {
                grid.set(i, j, true);
            }
        }
    }
    grid
}

/// The squares of the occupied cells, in index order.
fn occupied_rects(grid: &OccupancyGrid) -> Vec<Rect> {
    occupied_cells(grid)
        .map(|(i, j)| grid.geometry().cell_rect(i, j))
        .collect()
}

/// The `(i, j)` of the occupied cells, in index order.
fn occupied_cells(grid: &OccupancyGrid) -> impl Iterator<Item = (usize, usize)> + '_ {
    let g = grid.geometry();
    (0..g.len()).filter(|&k| grid.cells()[k]).map(|k| g.cell(k))
}

/// `f` of each cell's centre, in index order.
fn at_centres<T>(g: &GridGeometry, f: impl Fn([f64; 2]) -> T) -> Vec<T> {
    (0..g.len())
        .map(|k| {
            let (i, j) = g.cell(k);
            f(g.center(i, j))
        })
        .collect()
}

/// The indices of the cells that `free` marks free.
fn free_cells(free: &[bool]) -> Vec<usize> {
    (0..free.len()).filter(|&k| free[k]).collect()
}
/// A random disc-planning case: an `n × n` grid of `res` (each cell occupied with probability
/// `p`), a radius drawn from `radii`, the planner under test and the brute-force truth.
struct DiscCase {
    grid: OccupancyGrid,
    radius: f64,
    planner: DiscPlanner,
    g: GridGeometry,
    /// The brute-force configuration space ([`disc_free`]).
    free: Vec<bool>,
    /// The indices of its free cells.
    free_cells: Vec<usize>,
}

impl DiscCase {
    /// [`DiscCase::random_with_cost`] with the default clearance cost.
    fn random(rng: &mut ChaCha8Rng, shape: (usize, f64, f64), radii: std::ops::Range<f64>) -> Self {
        Self::random_with_cost(rng, shape, radii, ClearanceCost::default())
    }

    /// A case drawn from `rng` whose planner has the clearance cost `cost`.
    fn random_with_cost(
        rng: &mut ChaCha8Rng,
        (n, res, p): (usize, f64, f64),
        radii: std::ops::Range<f64>,
        cost: ClearanceCost,
    ) -> Self {
        let grid = random_grid(rng, n, res, p);
        let radius = rng.random_range(radii);
        let planner = DiscPlanner::new(&grid, radius, 0.0, cost);
        let g = *grid.geometry();
        let free = disc_free(&grid, radius);
        let free_cells = free_cells(&free);
        DiscCase {
            grid,
            radius,
            planner,
            g,
            free,
            free_cells,
        }
    }

    /// A free cell (brute force) drawn at random.
    fn random_free_cell(&self, rng: &mut ChaCha8Rng) -> usize {
        self.free_cells[rng.random_range(0..self.free_cells.len())]
    }

    /// The planner's path from the centre of cell `s` to the centre of cell `t`.
    fn plan(&self, s: usize, t: usize) -> Result<PlannedPath, PlanError> {
        let (si, sj) = self.g.cell(s);
        let (ti, tj) = self.g.cell(t);
        self.planner
            .plan(self.g.center(si, sj), self.g.center(ti, tj))
    }
}

/// Sutherland–Hodgman: the area of `poly` (counter-clockwise, convex) clipped to `r`.
fn clipped_area(poly: &[[f64; 2]], r: &Rect) -> f64 {
    let mut pts = poly.to_vec();
    // Each clip keeps the half-plane a·x + b·y ≤ c.
    for (a, b, c) in [
        (-1.0, 0.0, -r.x_min),
        (1.0, 0.0, r.x_max),
        (0.0, -1.0, -r.y_min),
        (0.0, 1.0, r.y_max),
    ] {
        let inside = |p: [f64; 2]| a * p[0] + b * p[1] <= c;
        let mut out = Vec::new();
        for k in 0..pts.len() {
            let (p, q) = (pts[k], pts[(k + 1) % pts.len()]);
            let (fp, fq) = (a * p[0] + b * p[1] - c, a * q[0] + b * q[1] - c);
            if inside(p) {
                out.push(p);
            }
            if (fp < 0.0) != (fq < 0.0) && fp != fq {
                let t = fp / (fp - fq);
                out.push([p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])]);
            }
        }
        pts = out;
        if pts.is_empty() {
            return 0.0;
        }
    }
    let n = pts.len();
    0.5 * (0..n)
        .map(|k| pts[k][0] * pts[(k + 1) % n][1] - pts[(k + 1) % n][0] * pts[k][1])
        .sum::<f64>()
        .abs()
}

/// Whether `p` is strictly inside a convex counter-clockwise polygon.
fn inside_convex(poly: &[[f64; 2]], p: [f64; 2]) -> bool {
    (0..poly.len()).all(|k| {
        let (a, b) = (poly[k], poly[(k + 1) % poly.len()]);
        (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]) > 0.0
    })
}

fn inside_shape(shape: &Shape, p: [f64; 2]) -> bool {
    match shape {
        Shape::Disc { center, radius } => (p[0] - center[0]).hypot(p[1] - center[1]) < *radius,
        Shape::Convex(poly) => {
            let mut ccw = poly.clone();
            let area2: f64 = (0..ccw.len())
                .map(|k| {
                    let (a, b) = (ccw[k], ccw[(k + 1) % ccw.len()]);
                    a[0] * b[1] - b[0] * a[1]
                })
                .sum();
            if area2 < 0.0 {
                ccw.reverse();
            }
            inside_convex(&ccw, p)
        }
    }
}

/// The arena from −`half` to `half` m on both axes, with walls 0.1 m thick.
fn square_arena(half: f64) -> Arena {
    Arena::square(half)
}
