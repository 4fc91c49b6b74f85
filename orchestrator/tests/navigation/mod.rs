//! The navigation layer against independent truths: a brute-force Dijkstra over a graph built
//! here, a brute-force configuration space and distance transform, polygon clipping for
//! footprints, point sampling for rasterisation, analytic ray casting for mapping, a flood
//! fill for reachability, and doorways whose passability follows from their widths.
//!
//! `cargo test --release -p fopid-orchestrator --test suite navigation::`.
use std::cmp::Reverse;
use std::collections::{BinaryHeap, VecDeque};
use std::f64::consts::{PI, SQRT_2, TAU};

use fopid_navigation::avoidance::AvoidanceParams;
use fopid_navigation::grid::{GridGeometry, OccupancyGrid, Rect, Shape, point_segment_distance};
use fopid_navigation::planner::{
    BoxPlanner, ClearanceCost, DiscPlanner, MOVES, PlanError, PlannedPath, disc_footprint,
    distance_transform,
};
use fopid_navigation::{CellState, LogOdds, MapSource, NavigationSpec, Navigator, SensedGrid};
use fopid_robot::plant::{PlantOutputs, Sensing};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::{Arena, Obstacle, Pose, WorldDescription};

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

/// Brute-force configuration space: the disc at each centre against every occupied cell's
/// square (closest point by clamping).
fn brute_free(grid: &OccupancyGrid, radius: f64) -> Vec<bool> {
    let occupied = occupied_rects(grid);
    at_centres(grid.geometry(), |c| {
        occupied.iter().all(|r| point_rect_distance(c, r) >= radius)
    })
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
    /// The brute-force configuration space ([`brute_free`]).
    free: Vec<bool>,
    /// The indices of its free cells.
    free_cells: Vec<usize>,
}

impl DiscCase {
    fn random(
        rng: &mut ChaCha8Rng,
        (n, res, p): (usize, f64, f64),
        radii: std::ops::Range<f64>,
        cost: ClearanceCost,
    ) -> Self {
        let grid = random_grid(rng, n, res, p);
        let radius = rng.random_range(radii);
        let planner = DiscPlanner::new(&grid, radius, 0.0, cost);
        let g = *grid.geometry();
        let free = brute_free(&grid, radius);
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

fn point_rect_distance(p: [f64; 2], r: &Rect) -> f64 {
    let dx = (r.x_min - p[0]).max(p[0] - r.x_max).max(0.0);
    let dy = (r.y_min - p[1]).max(p[1] - r.y_max).max(0.0);
    dx.hypot(dy)
}

/// Plain Dijkstra with a binary heap over `n` nodes; costs scaled into `u64`-free ordering by
/// sorting on the raw bits of non-negative `f64`s (their bit patterns order like the values).
fn dijkstra(
    n: usize,
    start: usize,
    goal: usize,
    succ: impl Fn(usize) -> Vec<(usize, f64)>,
) -> Option<f64> {
    let mut dist = vec![f64::INFINITY; n];
    dist[start] = 0.0;
    let mut heap = BinaryHeap::new();
    heap.push(Reverse((0f64.to_bits(), start)));
    while let Some(Reverse((bits, u))) = heap.pop() {
        let d = f64::from_bits(bits);
        if d > dist[u] {
            continue;
        }
        if u == goal {
            return Some(d);
        }
        for (v, c) in succ(u) {
            let nd = d + c;
            if nd < dist[v] {
                dist[v] = nd;
                heap.push(Reverse((nd.to_bits(), v)));
            }
        }
    }
    None
}

/// The disc graph written out from the documented rule: 8 neighbours that are free, a diagonal
/// only with both side cells free, cost `length · (1 + w · max(0, d_pref − (d − R)))` with d the
/// brute-force distance to the nearest occupied centre.
fn disc_graph(
    g: &GridGeometry,
    free: &[bool],
    dist: &[f64],
    radius: f64,
    cost: ClearanceCost,
) -> impl Fn(usize) -> Vec<(usize, f64)> {
    move |k| {
        let (i, j) = g.cell(k);
        let ok = |a: i64, b: i64| g.contains(a, b) && free[g.index(a as usize, b as usize)];
        let mut out = Vec::new();
        for (di, dj) in MOVES {
            let (a, b) = (i as i64 + di, j as i64 + dj);
            let diag = di != 0 && dj != 0;
            if !ok(a, b) || (diag && !(ok(i as i64 + di, j as i64) && ok(i as i64, j as i64 + dj)))
            {
                continue;
            }
            let to = g.index(a as usize, b as usize);
            let len = if diag { SQRT_2 } else { 1.0 } * g.resolution;
            let spare = dist[to] - radius;
            out.push((
                to,
                len * (1.0 + cost.weight * (cost.preferred - spare).max(0.0)),
            ));
        }
        out
    }
}

fn brute_distance(grid: &OccupancyGrid) -> Vec<f64> {
    let g = grid.geometry();
    let occ: Vec<[f64; 2]> = occupied_cells(grid).map(|(i, j)| g.center(i, j)).collect();
    at_centres(g, |c| {
        occ.iter()
            .map(|o| (o[0] - c[0]).hypot(o[1] - c[1]))
            .fold(f64::INFINITY, f64::min)
    })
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

fn corners(center: [f64; 2], half: [f64; 2], angle: f64) -> [[f64; 2]; 4] {
    let (s, c) = angle.sin_cos();
    [
        [-half[0], -half[1]],
        [half[0], -half[1]],
        [half[0], half[1]],
        [-half[0], half[1]],
    ]
    .map(|[u, v]| [center[0] + c * u - s * v, center[1] + s * u + c * v])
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

/// The ray/segment traversal against dense sampling: random segments (including vertical and
/// horizontal ones) on a 0.05 m grid; every cell a point sampled every 10 µm falls in is
/// returned, and every returned cell comes within 10 µm of the segment (a cell it grazes).
#[test]
fn segment_cells_match_dense_sampling() {
    let g = GridGeometry::new(rect(-1.0, -1.0, 1.0, 1.0), 0.05).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    // Exact distance from a segment to a square: 0 if the segment crosses the square (the
    // clipped parameter interval is non-empty), else the least of the endpoint-to-square and
    // corner-to-segment distances.
    let seg_to_rect = |a: [f64; 2], b: [f64; 2], r: &Rect| {
        let (mut t0, mut t1) = (0.0f64, 1.0f64);
        for (p, d, lo, hi) in [
            (a[0], b[0] - a[0], r.x_min, r.x_max),
            (a[1], b[1] - a[1], r.y_min, r.y_max),
        ] {
            if d == 0.0 {
                if p < lo || p > hi {
                    t0 = 2.0;
                }
            } else {
                let (u, v) = ((lo - p) / d, (hi - p) / d);
                t0 = t0.max(u.min(v));
                t1 = t1.min(u.max(v));
            }
        }
        if t0 <= t1 {
            return 0.0;
        }
        let seg = |p: [f64; 2]| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let t =
                (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
            (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
        };
        [
            [r.x_min, r.y_min],
            [r.x_max, r.y_min],
            [r.x_max, r.y_max],
            [r.x_min, r.y_max],
        ]
        .map(seg)
        .into_iter()
        .chain([point_rect_distance(a, r), point_rect_distance(b, r)])
        .fold(f64::INFINITY, f64::min)
    };
    for trial in 0..60 {
        let a = [rng.random_range(-0.9..0.9), rng.random_range(-0.9..0.9)];
        let mut b = [rng.random_range(-0.9..0.9), rng.random_range(-0.9..0.9)];
        match trial % 6 {
            0 => b[0] = a[0],
            1 => b[1] = a[1],
            _ => {}
        }
        let cells = g.segment_cells(a, b, 0.0);
        let len = (b[0] - a[0]).hypot(b[1] - a[1]);
        let steps = (len / 1e-5).ceil().max(1.0) as usize;
        let mut sampled = std::collections::HashSet::new();
        for k in 0..=steps {
            let u = k as f64 / steps as f64;
            sampled.insert(
                g.cell_of([a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1])])
                    .unwrap(),
            );
        }
        for c in &sampled {
            assert!(
                cells.contains(c),
                "trial {trial}: sampled cell {c:?} missing"
            );
        }
        for &(i, j) in &cells {
            if !sampled.contains(&(i, j)) {
                let d = seg_to_rect(a, b, &g.cell_rect(i, j));
                assert!(
                    d < 1e-5 + 1e-4,
                    "trial {trial}: cell {i},{j} is {d} m off the segment"
                );
            }
        }
        let padded = g.segment_cells(a, b, 1e-6);
        assert!(cells.iter().all(|c| padded.contains(c)));
    }
}

// ---------------------------------------------------------------- planner optimality

#[test]
fn distance_transform_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    for trial in 0..10 {
        let n = 8 + trial * 3;
        let grid = random_grid(&mut rng, n, 0.1, 0.05 + 0.03 * trial as f64);
        let fast = distance_transform(&grid);
        let slow = brute_distance(&grid);
        for (a, b) in fast.iter().zip(&slow) {
            assert!(
                (a == b) || (a - b).abs() < 1e-9,
                "EDT {a} vs brute force {b} (trial {trial})"
            );
        }
    }
}

#[test]
fn disc_configuration_space_matches_brute_force() {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    for trial in 0..12 {
        let case = DiscCase::random(
            &mut rng,
            (30, 0.05, 0.02 + 0.01 * trial as f64),
            0.02..0.4,
            ClearanceCost::default(),
        );
        for (k, &t) in case.free.iter().enumerate() {
            let (i, j) = case.g.cell(k);
            let radius = case.radius;
            assert_eq!(case.planner.is_free(i, j), t, "cell {i},{j}, r = {radius}");
        }
    }
}

/// Random 24 × 24 grids (0.1 m cells, 10–30 % occupied), random radii and start/goal pairs:
/// A* and a brute-force Dijkstra over the graph written out here from the documented rule
/// (brute-force configuration space and distances) agree on reachability and on the optimal
/// cost to 1e-9; the returned path's cost, re-summed edge by edge here, equals its reported
/// cost.
#[test]
fn disc_astar_is_optimal_against_brute_force_dijkstra() {
    let mut rng = ChaCha8Rng::seed_from_u64(3);
    let cost = ClearanceCost {
        weight: 3.0,
        preferred: 0.25,
    };
    let (mut found, mut unreachable) = (0, 0);
    for trial in 0..20 {
        let case = DiscCase::random(
            &mut rng,
            (24, 0.1, 0.1 + 0.01 * trial as f64),
            0.0..0.12,
            cost,
        );
        let g = case.g;
        let dist = brute_distance(&case.grid);
        let graph = disc_graph(&g, &case.free, &dist, case.radius, cost);
        for _ in 0..10 {
            let s = case.random_free_cell(&mut rng);
            let t = case.random_free_cell(&mut rng);
            let truth = dijkstra(g.len(), s, t, &graph);
            match (case.plan(s, t), truth) {
                (Ok(path), Some(best)) => {
                    found += 1;
                    assert!(
                        (path.cost - best).abs() < 1e-9,
                        "A* {} vs Dijkstra {best}",
                        path.cost
                    );
                    let mut resum = 0.0;
                    for w in path.points.windows(2) {
                        let a = g.index(g.cell_of(w[0]).unwrap().0, g.cell_of(w[0]).unwrap().1);
                        let (bi, bj) = g.cell_of(w[1]).unwrap();
                        let b = g.index(bi, bj);
                        let edge = graph(a).into_iter().find(|&(v, _)| v == b);
                        resum += edge.expect("path uses an edge of the graph").1;
                    }
                    assert!((resum - path.cost).abs() < 1e-9);
                }
                (Err(PlanError::NoPath), None) => unreachable += 1,
                (got, want) => panic!("planner {got:?}, Dijkstra {want:?}"),
            }
        }
    }
    assert!(
        found > 50 && unreachable > 5,
        "{found} found, {unreachable} unreachable"
    );
}

/// The box planner's A* against Dijkstra over the planner's own successor function (the search
/// is checked here; the graph's footprints and sweeps by the footprint tests).
#[test]
fn box_astar_is_optimal_against_brute_force_dijkstra() {
    let mut rng = ChaCha8Rng::seed_from_u64(4);
    let bins = 16;
    let (mut found, mut unreachable) = (0, 0);
    for trial in 0..8 {
        let grid = random_grid(&mut rng, 20, 0.1, 0.04 + 0.01 * trial as f64);
        let planner = BoxPlanner::new(&grid, 0.15, 0.08, 0.0, bins);
        let g = *grid.geometry();
        let id = |(i, j, k): (usize, usize, usize)| (j * g.nx + i) * bins + k;
        let state = |n: usize| {
            let (c, k) = (n / bins, n % bins);
            (c % g.nx, c / g.nx, k)
        };
        let n = g.len() * bins;
        for _ in 0..6 {
            let (si, sj, sk) = (
                rng.random_range(0..g.nx),
                rng.random_range(0..g.ny),
                rng.random_range(0..bins),
            );
            let (ti, tj) = (rng.random_range(0..g.nx), rng.random_range(0..g.ny));
            if !planner.is_free(si, sj, sk) || (0..bins).all(|k| !planner.is_free(ti, tj, k)) {
                continue;
            }
            // Many goal states: a virtual goal node n joined from every (ti, tj, k) at cost 0.
            let succ = |u: usize| {
                if u == n {
                    return Vec::new();
                }
                let (i, j, k) = state(u);
                let mut out: Vec<(usize, f64)> = planner
                    .successors((i, j, k))
                    .into_iter()
                    .map(|(s, c)| (id(s), c))
                    .collect();
                if (i, j) == (ti, tj) {
                    out.push((n, 0.0));
                }
                out
            };
            let truth = dijkstra(n + 1, id((si, sj, sk)), n, succ);
            let start = Pose {
                x: g.center(si, sj)[0],
                y: g.center(si, sj)[1],
                theta: planner.heading(sk),
            };
            match (planner.plan(start, g.center(ti, tj)), truth) {
                (Ok(path), Some(best)) => {
                    found += 1;
                    assert!((path.cost - best).abs() < 1e-9, "{} vs {best}", path.cost);
                }
                (Err(PlanError::NoPath), None) => unreachable += 1,
                (got, want) => panic!("planner {got:?}, Dijkstra {want:?}"),
            }
        }
    }
    assert!(found > 10, "{found} found, {unreachable} unreachable");
}

// ---------------------------------------------------------------- footprints

/// The disc footprint against a direct test of every cell in a window: the disc overlaps the
/// square iff its centre is inside the square or some edge of the square passes within the
/// radius (point-to-segment distance).
#[test]
fn disc_footprint_is_exact() {
    let seg_dist = |p: [f64; 2], a: [f64; 2], b: [f64; 2]| {
        let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
        let t = (((p[0] - a[0]) * dx + (p[1] - a[1]) * dy) / (dx * dx + dy * dy)).clamp(0.0, 1.0);
        (p[0] - a[0] - t * dx).hypot(p[1] - a[1] - t * dy)
    };
    let res = 0.05;
    for radius in [0.01, 0.024, 0.025, 0.026, 0.07, 0.1, 0.2634, 0.42, 0.52] {
        let mut cells = disc_footprint(radius, res);
        cells.sort_unstable();
        let w = (radius / res) as i64 + 3;
        let mut truth = Vec::new();
        for dj in -w..=w {
            for di in -w..=w {
                let (cx, cy, h) = (di as f64 * res, dj as f64 * res, res / 2.0);
                let sq = [
                    [cx - h, cy - h],
                    [cx + h, cy - h],
                    [cx + h, cy + h],
                    [cx - h, cy + h],
                ];
                let centre_in = (di, dj) == (0, 0);
                let edge_near =
                    (0..4).any(|k| seg_dist([0.0, 0.0], sq[k], sq[(k + 1) % 4]) < radius);
                if centre_in || edge_near {
                    truth.push((di, dj));
                }
            }
        }
        truth.sort_unstable();
        assert_eq!(cells, truth, "radius {radius}");
    }
}

/// The box footprint of every heading bin (16 and 32 bins, two sizes) against polygon
/// clipping: a cell is touched iff the rectangle clipped to the cell has positive area.
#[test]
fn box_footprint_is_exact_at_every_heading() {
    let res = 0.05;
    let grid = OccupancyGrid::empty(GridGeometry::new(rect(0.0, 0.0, 1.0, 1.0), res).unwrap());
    for (hl, hw, margin, bins) in [(0.255, 0.215, 0.05, 16), (0.3, 0.1, 0.013, 32)] {
        let planner = BoxPlanner::new(&grid, hl, hw, margin, bins);
        let half = [hl + margin, hw + margin];
        for k in 0..bins {
            let poly = corners([0.0, 0.0], half, planner.heading(k));
            let mut cells = planner.footprint(k).to_vec();
            cells.sort_unstable();
            let w = 12;
            let mut truth = Vec::new();
            for dj in -w..=w {
                for di in -w..=w {
                    let (cx, cy, h) = (di as f64 * res, dj as f64 * res, res / 2.0);
                    if clipped_area(&poly, &rect(cx - h, cy - h, cx + h, cy + h)) > 1e-12 {
                        truth.push((di, dj));
                    }
                }
            }
            truth.sort_unstable();
            assert_eq!(cells, truth, "bin {k} of {bins}");
        }
    }
}

// ---------------------------------------------------------------- rasterisation

/// Each obstacle kind and the arena walls, rasterised alone, against point sampling (16 × 16
/// interior points per cell): a sampled hit implies an occupied cell, always; an occupied cell
/// without a sampled hit is sampled again at 200 × 200 points, and those still without a hit
/// (slivers thinner than 1/200 of a cell, which sampling cannot confirm) are at most 4 per shape.
#[test]
fn known_map_rasterisation_matches_point_sampling() {
    let shapes = vec![
        Obstacle::Circle {
            name: None,
            center: [0.313, -0.871],
            radius: 0.737,
        },
        Obstacle::Box {
            name: None,
            center: [-0.52, 0.41],
            half_extents: [0.61, 0.23],
            angle: 0.47,
        },
        Obstacle::Box {
            name: None,
            center: [0.9, 1.1],
            half_extents: [0.3, 0.3],
            angle: 0.0,
        },
        Obstacle::Polygon {
            name: None,
            vertices: vec![[1.0, -1.2], [1.9, -0.4], [1.5, 0.7], [0.6, 0.1]],
        },
        Obstacle::Polygon {
            name: None,
            vertices: vec![[-1.0, -1.9], [-1.8, -0.5], [-0.3, -1.1]],
        },
    ];
    let arena = Arena {
        x_min: -2.03,
        y_min: -2.011,
        x_max: 2.07,
        y_max: 2.04,
        wall_thickness: 0.1,
    };
    let mut cases: Vec<(WorldDescription, Shape)> = shapes
        .into_iter()
        .map(|o| {
            let shape = Shape::of_obstacle(&o);
            (
                WorldDescription {
                    obstacles: vec![o],
                    ..WorldDescription::default()
                },
                shape,
            )
        })
        .collect();
    for wall in Shape::of_arena(&arena) {
        cases.push((
            WorldDescription {
                arena: Some(arena),
                ..WorldDescription::default()
            },
            wall,
        ));
    }
    let bounds = rect(-2.2, -2.2, 2.2, 2.2);
    for (n, (world, shape)) in cases.iter().enumerate() {
        let grid = OccupancyGrid::from_world(world, Some(bounds), 0.05).unwrap();
        let g = *grid.geometry();
        let walls: Vec<Shape> = world.arena.iter().flat_map(Shape::of_arena).collect();
        let all: Vec<&Shape> = if world.arena.is_some() {
            walls.iter().collect()
        } else {
            vec![shape]
        };
        let hit = |i: usize, j: usize, m: usize| {
            let r = g.cell_rect(i, j);
            (0..m).any(|a| {
                (0..m).any(|b| {
                    let p = [
                        r.x_min + (a as f64 + 0.5) / m as f64 * g.resolution,
                        r.y_min + (b as f64 + 0.5) / m as f64 * g.resolution,
                    ];
                    all.iter().any(|s| inside_shape(s, p))
                })
            })
        };
        let (mut occupied, mut slivers) = (0, 0);
        for j in 0..g.ny {
            for i in 0..g.nx {
                let sampled = hit(i, j, 16);
                let exact = grid.is_occupied(i, j);
                occupied += exact as usize;
                assert!(
                    !sampled || exact,
                    "case {n}: sampled hit in free cell {i},{j}"
                );
                if exact && !sampled && !hit(i, j, 200) {
                    slivers += 1;
                }
            }
        }
        assert!(
            occupied > 10 && slivers <= 4,
            "case {n}: {occupied} occupied, {slivers} slivers"
        );
    }
}

// ---------------------------------------------------------------- mapping

/// Distance along the unit ray `o + t·d` to a disc, if it is hit at t > 0 (from outside).
fn ray_circle(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let (fx, fy) = (o[0] - c[0], o[1] - c[1]);
    let b = fx * d[0] + fy * d[1];
    let disc = b * b - (fx * fx + fy * fy - r * r);
    (disc >= 0.0).then(|| -b - disc.sqrt()).filter(|&t| t > 0.0)
}

/// Distance to a rotated box by the slab method in the box's frame (from outside).
fn ray_box(o: [f64; 2], d: [f64; 2], c: [f64; 2], half: [f64; 2], angle: f64) -> Option<f64> {
    let (s, co) = angle.sin_cos();
    let (px, py) = (o[0] - c[0], o[1] - c[1]);
    let lo = [co * px + s * py, -s * px + co * py];
    let ld = [co * d[0] + s * d[1], -s * d[0] + co * d[1]];
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..2 {
        if ld[a].abs() < 1e-15 {
            if lo[a].abs() > half[a] {
                return None;
            }
        } else {
            let (ta, tb) = ((-half[a] - lo[a]) / ld[a], (half[a] - lo[a]) / ld[a]);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
    }
    (t0 <= t1 && t0 > 0.0).then_some(t0)
}

/// The arena from −`half` to `half` m on both axes, with walls 0.1 m thick.
fn square_arena(half: f64) -> Arena {
    Arena {
        x_min: -half,
        y_min: -half,
        x_max: half,
        y_max: half,
        wall_thickness: 0.1,
    }
}

/// A 6 m × 6 m arena with a circle and two boxes; rays hit those and the walls.
fn mapping_world() -> WorldDescription {
    WorldDescription {
        arena: Some(square_arena(3.0)),
        obstacles: vec![
            Obstacle::Circle {
                name: None,
                center: [1.2, 0.7],
                radius: 0.45,
            },
            Obstacle::Box {
                name: None,
                center: [-1.1, -0.9],
                half_extents: [0.6, 0.25],
                angle: 0.6,
            },
            Obstacle::Box {
                name: None,
                center: [0.4, -1.8],
                half_extents: [0.3, 0.3],
                angle: 0.0,
            },
        ],
        ..WorldDescription::default()
    }
}

fn cast(world: &WorldDescription, o: [f64; 2], heading: f64, max_range: f64) -> f64 {
    let d = [heading.cos(), heading.sin()];
    let mut best = max_range;
    for ob in &world.obstacles {
        let t = match ob {
            Obstacle::Circle { center, radius, .. } => ray_circle(o, d, *center, *radius),
            Obstacle::Box {
                center,
                half_extents,
                angle,
                ..
            } => ray_box(o, d, *center, *half_extents, *angle),
            Obstacle::Polygon { .. } => unreachable!("not in the mapping world"),
        };
        if let Some(t) = t {
            best = best.min(t);
        }
    }
    // The arena's inner faces, from inside.
    let a = world.arena.unwrap();
    for (axis, lo, hi) in [(0, a.x_min, a.x_max), (1, a.y_min, a.y_max)] {
        if d[axis] > 0.0 {
            best = best.min((hi - o[axis]) / d[axis]);
        } else if d[axis] < 0.0 {
            best = best.min((lo - o[axis]) / d[axis]);
        }
    }
    best
}

/// Whether the cell lies entirely inside one obstacle or wall (all four corners inside a
/// convex shape): a ray can never pass through such a cell.
fn fully_inside(shapes: &[Shape], r: &Rect) -> bool {
    let cs = [
        [r.x_min, r.y_min],
        [r.x_max, r.y_min],
        [r.x_max, r.y_max],
        [r.x_min, r.y_max],
    ];
    shapes
        .iter()
        .any(|s| cs.iter().all(|&c| inside_shape(s, c)))
}

struct MapScore {
    occupied_wrong: usize,
    /// Believed occupied, more than 5σ (two cells at σ = 0.02 m) from every known-occupied cell.
    occupied_far: usize,
    free_wrong: usize,
    /// Rays that saw nothing (exact reading = max range) but read below it with noise: the
    /// sensor clamps a noisy reading to [0, max_range], so they look like hits.
    phantom: usize,
    occupied: usize,
    free: usize,
}

fn map_world(noise_std: f64) -> (MapScore, SensedGrid) {
    let world = mapping_world();
    let known = OccupancyGrid::from_world(&world, None, 0.05).unwrap();
    let mut sensed = SensedGrid::new(*known.geometry(), LogOdds::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let max_range = 4.0;
    let mut phantom = 0;
    let angles: Vec<f64> = (0..360).map(|k| -PI + TAU * k as f64 / 360.0).collect();
    let poses = [
        [0.0, 0.0, 0.0],
        [-2.0, 1.5, 0.3],
        [2.1, -1.0, 2.0],
        [-0.5, -2.4, -1.0],
        [1.9, 2.2, 4.0],
        [-2.3, -0.2, 1.0],
    ];
    for [x, y, theta] in poses {
        let ranges: Vec<f64> = angles
            .iter()
            .map(|a| {
                let exact = cast(&world, [x, y], theta + a, max_range);
                // Box–Muller: one standard normal draw.
                let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
                let z = (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos();
                // As the world's sensors: a noisy reading is clamped to [0, max_range].
                let reading = (exact + noise_std * z).clamp(0.0, max_range);
                phantom += (exact >= max_range && reading < max_range) as usize;
                reading
            })
            .collect();
        sensed.integrate_scan(Pose { x, y, theta }, &angles, &ranges, max_range);
    }
    let mut shapes: Vec<Shape> = world.obstacles.iter().map(Shape::of_obstacle).collect();
    shapes.extend(Shape::of_arena(world.arena.as_ref().unwrap()));
    let g = *known.geometry();
    let mut score = MapScore {
        occupied_wrong: 0,
        occupied_far: 0,
        phantom,
        free_wrong: 0,
        occupied: 0,
        free: 0,
    };
    for j in 0..g.ny {
        for i in 0..g.nx {
            match sensed.state(i, j) {
                CellState::Occupied => {
                    score.occupied += 1;
                    score.occupied_wrong += !known.is_occupied(i, j) as usize;
                    // Square-to-square distance of cells (di, dj) apart:
                    // res · hypot(max(0, |di| − 1), max(0, |dj| − 1)).
                    let reach = 5.0 * noise_std;
                    let w = (reach / g.resolution).ceil() as i64 + 1;
                    let near = (-w..=w).any(|dj| {
                        (-w..=w).any(|di| {
                            let (a, b) = (i as i64 + di, j as i64 + dj);
                            let gap = g.resolution
                                * ((di.abs() - 1).max(0) as f64)
                                    .hypot((dj.abs() - 1).max(0) as f64);
                            g.contains(a, b)
                                && gap <= reach
                                && known.is_occupied(a as usize, b as usize)
                        })
                    });
                    score.occupied_far += !near as usize;
                }
                CellState::Free => {
                    score.free += 1;
                    score.free_wrong += fully_inside(&shapes, &g.cell_rect(i, j)) as usize;
                }
                CellState::Unknown => {}
            }
        }
    }
    (score, sensed)
}

/// Exact rays from six poses, 360 rays each, 4 m range. A cell believed occupied was hit by a
/// ray's end point on an obstacle surface, so the obstacle overlaps it: it must be occupied in
/// the known map. A cell believed free was passed through by a ray before its end, so it holds
/// free space: it cannot lie entirely inside an obstacle. (A free-believed cell may still be
/// partly occupied: rays graze surface cells.) Both hold without exception.
#[test]
fn mapping_from_exact_rays_is_right() {
    let (score, sensed) = map_world(0.0);
    assert_eq!(score.occupied_wrong, 0);
    assert_eq!(score.free_wrong, 0);
    assert!(
        score.occupied > 300 && score.free > 5000,
        "{} {}",
        score.occupied,
        score.free
    );
    // Unknown cells plan as free: the cell behind the circle's centre was never seen.
    let g = sensed.geometry();
    let (i, j) = g.cell_of([1.2, 0.7]).unwrap();
    assert_eq!(sensed.state(i, j), CellState::Unknown);
    assert!(!sensed.occupancy().is_occupied(i, j));
}

/// The same with Gaussian range noise of σ = 0.02 m (0.4 cell). An end point now lands off the
/// surface, in front of it (a free cell believed occupied) or behind it (cells inside believed
/// free). Bounds, each with its reason:
/// - no believed-occupied cell lies more than 5σ from a known-occupied cell (a ray's error
///   exceeds 5σ with probability 6·10⁻⁷; 2160 rays), except phantom hits: rays that saw
///   nothing but whose noisy max-range reading was clamped below the range (the world's sensor
///   does the same), at most one cell each;
/// - at most 40 % of the believed-occupied cells are known free. A surface at a uniform depth
///   u·res inside its cell puts a noisy end point in the cell in front with probability
///   E[Φ(−u·res/σ)] ≈ (σ/res)·φ(0) ≈ 0.16 per ray; each such miss tends to be a cell of its
///   own while the right cells collect many hits, so by cells the share is about twice that;
///   phantom hits add to it (32 % measured with this seed, phantoms included);
/// - at most 1 % of the believed-free cells lie entirely inside an obstacle (only overshoots
///   deeper than a cell reach one, and a later hit there outweighs a pass).
#[test]
fn mapping_with_noise_stays_within_bound() {
    let (exact, _) = map_world(0.0);
    let (noisy, _) = map_world(0.02);
    println!(
        "noise 0.02 m: {} of {} occupied-believed cells known free ({} beyond 5σ, {} phantom \
         hits), {} of {} \
         free-believed cells fully inside an obstacle (exact rays: {} occupied, {} free)",
        noisy.occupied_wrong,
        noisy.occupied,
        noisy.occupied_far,
        noisy.phantom,
        noisy.free_wrong,
        noisy.free,
        exact.occupied,
        exact.free
    );
    assert!(noisy.occupied_far <= noisy.phantom);
    assert!(noisy.occupied_wrong * 10 <= noisy.occupied * 4);
    assert!(noisy.free_wrong * 100 <= noisy.free);
}

#[test]
fn log_odds_clamp() {
    let g = GridGeometry::new(rect(0.0, 0.0, 1.0, 1.0), 0.1).unwrap();
    let mut sensed = SensedGrid::new(g, LogOdds::default());
    let pose = Pose {
        x: 0.05,
        y: 0.55,
        theta: 0.0,
    };
    // A hit at 0.5 m: cells 0..4 of row 5 pass, cell 5 is hit; repeated 10 times.
    for _ in 0..10 {
        sensed.integrate_scan(pose, &[0.0], &[0.5], 4.0);
    }
    // 10 × 0.85 = 8.5 clamps to 3.5; 10 × −0.4 = −4 clamps to −3.5.
    assert_eq!(sensed.log_odds(5, 5), 3.5);
    assert_eq!(sensed.log_odds(2, 5), -3.5);
    // A reading at max range is a free ray: no cell occupied.
    let mut open = SensedGrid::new(g, LogOdds::default());
    open.integrate_scan(pose, &[0.0], &[0.6], 0.6);
    assert!((0..10).all(|i| open.state(i, 5) != CellState::Occupied));
    assert_eq!(open.state(6, 5), CellState::Free);
}

/// The point–segment distance (the navbench test's exact geometry uses it) against cases
/// worked by hand on the segment (1, 1) → (4, 5), of length 5 along (0.6, 0.8) with normal
/// (−0.8, 0.6): a foot inside the segment, points beyond either end (3–4–5 triangles to that
/// end), a point on it, and a segment of zero length.
#[test]
fn point_segment_distance_matches_hand_worked_cases() {
    let (a, b) = ([1.0, 1.0], [4.0, 5.0]);
    for (p, want) in [
        ([0.9, 4.2], 2.0),  // a + 2.5·(0.6, 0.8) + 2·(−0.8, 0.6)
        ([2.6, 9.8], 5.0),  // b + 3·(0.6, 0.8) + 4·(−0.8, 0.6)
        ([2.4, -3.8], 5.0), // a − 3·(0.6, 0.8) − 4·(−0.8, 0.6)
        ([1.6, 1.8], 0.0),  // a + (0.6, 0.8)
    ] {
        let d = point_segment_distance(p, a, b);
        assert!((d - want).abs() < 1e-12, "{p:?}: {d} vs {want}");
    }
    assert_eq!(
        point_segment_distance([5.0, 7.0], [2.0, 3.0], [2.0, 3.0]),
        5.0
    );
}

// ---------------------------------------------------------------- reachability

/// Reachability against a flood fill over the brute-force configuration space with the same
/// moves (8 neighbours, no corner cutting).
#[test]
fn unreachable_detection_matches_flood_fill() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (mut yes, mut no) = (0, 0);
    for trial in 0..15 {
        let case = DiscCase::random(
            &mut rng,
            (40, 0.05, 0.08 + 0.01 * trial as f64),
            0.0..0.06,
            ClearanceCost::default(),
        );
        let (g, free) = (case.g, &case.free);
        let ok = |a: i64, b: i64| g.contains(a, b) && free[g.index(a as usize, b as usize)];
        for _ in 0..5 {
            let s = case.random_free_cell(&mut rng);
            let mut seen = vec![false; g.len()];
            seen[s] = true;
            let mut queue = VecDeque::from([s]);
            while let Some(u) = queue.pop_front() {
                let (i, j) = g.cell(u);
                for (di, dj) in MOVES {
                    let (a, b) = (i as i64 + di, j as i64 + dj);
                    let corner = di == 0
                        || dj == 0
                        || (ok(i as i64 + di, j as i64) && ok(i as i64, j as i64 + dj));
                    if ok(a, b) && corner {
                        let v = g.index(a as usize, b as usize);
                        if !seen[v] {
                            seen[v] = true;
                            queue.push_back(v);
                        }
                    }
                }
            }
            for _ in 0..4 {
                let t = case.random_free_cell(&mut rng);
                let result = case.plan(s, t);
                if seen[t] {
                    yes += 1;
                    assert!(result.is_ok(), "flood fill reaches {t}, planner {result:?}");
                } else {
                    no += 1;
                    assert_eq!(result, Err(PlanError::NoPath));
                }
            }
        }
    }
    assert!(yes > 30 && no > 30, "{yes} reachable, {no} unreachable");
}

#[test]
fn collisions_at_the_ends_are_named() {
    let mut grid = OccupancyGrid::empty(GridGeometry::new(rect(0.0, 0.0, 2.0, 2.0), 0.05).unwrap());
    grid.set(5, 5, true);
    let planner = DiscPlanner::new(&grid, 0.1, 0.0, ClearanceCost::default());
    let near = [0.26, 0.31]; // 0.01 m from cell (5, 5)'s square
    assert_eq!(
        planner.plan(near, [1.5, 1.5]),
        Err(PlanError::StartInCollision)
    );
    assert_eq!(
        planner.plan([1.5, 1.5], near),
        Err(PlanError::GoalInCollision)
    );
    assert_eq!(
        planner.plan([2.5, 1.5], near),
        Err(PlanError::StartOutsideGrid)
    );
    let boxes = BoxPlanner::new(&grid, 0.2, 0.1, 0.0, 16);
    let pose = Pose {
        x: near[0],
        y: near[1],
        theta: 0.0,
    };
    assert_eq!(
        boxes.plan(pose, [1.5, 1.5]),
        Err(PlanError::StartInCollision)
    );
}

// ---------------------------------------------------------------- smoothing

/// Smoothed paths on random grids: same ends, never longer, and collision-free as checked here
/// independently: points every 1 mm along each segment lie in cells free in the brute-force
/// configuration space, and their distance to every occupied cell's square is at least
/// R − res·√2/2 (a point is within half a cell diagonal of its cell's centre).
#[test]
fn smoothing_never_collides() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut shortened = 0;
    for trial in 0..10 {
        let case = DiscCase::random(
            &mut rng,
            (40, 0.05, 0.03 + 0.005 * trial as f64),
            0.03..0.1,
            ClearanceCost::default(),
        );
        let (g, free, radius) = (case.g, &case.free, case.radius);
        let occupied = occupied_rects(&case.grid);
        for _ in 0..5 {
            let (s, t) = (
                case.random_free_cell(&mut rng),
                case.random_free_cell(&mut rng),
            );
            let Ok(path) = case.plan(s, t) else {
                continue;
            };
            let smooth = case.planner.smooth(&path);
            assert_eq!(smooth.points.first(), path.points.first());
            assert_eq!(smooth.points.last(), path.points.last());
            assert!(smooth.length <= path.length + 1e-12);
            shortened += (smooth.length < path.length - 1e-9) as usize;
            for w in smooth.points.windows(2) {
                let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                let steps = (len / 0.001).ceil() as usize;
                for k in 0..=steps {
                    let u = k as f64 / steps as f64;
                    let p = [
                        w[0][0] + u * (w[1][0] - w[0][0]),
                        w[0][1] + u * (w[1][1] - w[0][1]),
                    ];
                    let (i, j) = g.cell_of(p).unwrap();
                    assert!(
                        free[g.index(i, j)],
                        "smoothed path leaves free space at {p:?}"
                    );
                    let clearance = occupied
                        .iter()
                        .map(|r| point_rect_distance(p, r))
                        .fold(f64::INFINITY, f64::min);
                    assert!(clearance >= radius - g.resolution * SQRT_2 / 2.0 - 1e-12);
                }
            }
        }
    }
    assert!(shortened > 10, "only {shortened} paths shortened");
}

/// Box paths smoothed on random grids: same ends, never longer, and collision-free as checked
/// here independently: the rectangle at poses every 2 mm along each straight segment, at the
/// segment's heading, clips to zero area against every occupied cell (polygon clipping).
#[test]
fn box_smoothing_never_collides() {
    let mut rng = ChaCha8Rng::seed_from_u64(9);
    let mut shortened = 0;
    for trial in 0..6 {
        let grid = random_grid(&mut rng, 30, 0.05, 0.01 + 0.003 * trial as f64);
        let planner = BoxPlanner::new(&grid, 0.12, 0.06, 0.01, 16);
        let g = *grid.geometry();
        let occupied = occupied_rects(&grid);
        for _ in 0..6 {
            let (si, sj) = (rng.random_range(0..g.nx), rng.random_range(0..g.ny));
            let (ti, tj) = (rng.random_range(0..g.nx), rng.random_range(0..g.ny));
            let start = Pose {
                x: g.center(si, sj)[0],
                y: g.center(si, sj)[1],
                theta: 0.0,
            };
            let Ok(path) = planner.plan(start, g.center(ti, tj)) else {
                continue;
            };
            let smooth = planner.smooth(&path);
            assert_eq!(smooth.points.first(), path.points.first());
            assert_eq!(smooth.points.last(), path.points.last());
            assert!(smooth.length <= path.length + 1e-12);
            assert!(smooth.cost <= path.cost + 1e-9);
            shortened += (smooth.length < path.length - 1e-9) as usize;
            for (w, h) in smooth.points.windows(2).zip(&smooth.headings) {
                let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
                let steps = (len / 0.002).ceil().max(1.0) as usize;
                for k in 0..=steps {
                    let u = k as f64 / steps as f64;
                    let p = [
                        w[0][0] + u * (w[1][0] - w[0][0]),
                        w[0][1] + u * (w[1][1] - w[0][1]),
                    ];
                    let poly = corners(p, planner.half_extents(), *h);
                    for r in &occupied {
                        assert!(
                            clipped_area(&poly, r) <= 1e-12,
                            "box at {p:?}, {h} overlaps {r:?}"
                        );
                    }
                }
            }
        }
    }
    assert!(shortened > 5, "only {shortened} paths shortened");
}

// ---------------------------------------------------------------- doorways

/// A 6 m × 6 m arena split by a wall at x ∈ [−0.1, 0.1] with a gap of `gap` centred on y = 0.
fn doorway(gap: f64) -> OccupancyGrid {
    let half = 0.5 * gap;
    let leg = 0.5 * (3.0 - half);
    let wall = |y: f64| Obstacle::Box {
        name: None,
        center: [0.0, y],
        half_extents: [0.1, leg],
        angle: 0.0,
    };
    let world = WorldDescription {
        arena: Some(square_arena(3.0)),
        obstacles: vec![wall(half + leg), wall(-half - leg)],
        ..WorldDescription::default()
    };
    OccupancyGrid::from_world(&world, None, 0.05).unwrap()
}

/// The paper's disc robot, radius 0.42 m plus a 0.1 m margin (1.04 m across): through a 1.3 m
/// gap it passes (0.13 m spare each side, over two cells), through a 0.9 m gap it cannot.
#[test]
fn disc_doorways() {
    let (start, goal) = ([-2.0, 0.3], [2.0, -0.4]);
    let wide = DiscPlanner::new(&doorway(1.3), 0.42, 0.1, ClearanceCost::default());
    let path = wide.plan(start, goal).expect("1.3 m gap is passable");
    // The wall is 0.2 m thick, so the path crosses x = 0 inside the gap.
    let crossing = path.points.iter().find(|p| p[0].abs() < 0.03).unwrap();
    assert!(
        crossing[1].abs() < 0.65 - 0.52 + 0.03,
        "crossing at {crossing:?}"
    );
    let smooth = wide.smooth(&path);
    assert!(smooth.length < path.length && smooth.length >= 4.0);
    let narrow = DiscPlanner::new(&doorway(0.9), 0.42, 0.1, ClearanceCost::default());
    assert_eq!(narrow.plan(start, goal), Err(PlanError::NoPath));
}

/// A 0.51 m × 0.43 m box with a 0.05 m margin (0.61 m × 0.53 m; circumscribed circle of the
/// bare box 0.667 m across) through a 0.62 m gap (edges at ±0.31 m, inside cells, so 12 cells
/// = 0.60 m stay free): the footprint at heading 0 spans 11 cells across (centre cell plus
/// ⌈(0.265 − 0.025)/0.05⌉ = 5 each side), so it passes lengthwise. A disc of the circumscribed
/// radius cannot, nor can the box turned across the gap.
#[test]
fn box_passes_gap_narrower_than_its_circumscribed_circle() {
    let grid = doorway(0.62);
    let planner = BoxPlanner::new(&grid, 0.255, 0.215, 0.05, 16);
    let start = Pose {
        x: -2.0,
        y: 0.5,
        theta: 1.0,
    };
    let path = planner
        .plan(start, [2.0, -0.6])
        .expect("the box passes lengthwise");
    let crossing = path
        .points
        .iter()
        .zip(&path.headings)
        .find(|(p, _)| p[0].abs() < 0.03)
        .unwrap();
    let heading = crossing.1.rem_euclid(PI);
    assert!(
        heading < 1e-9 || (PI - heading) < 1e-9,
        "crosses at heading {heading}"
    );
    let circumscribed = 0.255f64.hypot(0.215);
    let disc = DiscPlanner::new(&grid, circumscribed, 0.0, ClearanceCost::default());
    assert_eq!(disc.plan([-2.0, 0.5], [2.0, -0.6]), Err(PlanError::NoPath));
    // Across the gap (heading π/2) the box is 0.61 m long: it does not fit in 0.60 m.
    let (i, j) = grid.geometry().cell_of([0.0, 0.0]).unwrap();
    assert!(planner.is_free(i, j, 0) && !planner.is_free(i, j, 4));
}

// ---------------------------------------------------------------- the navigator

/// A 0.84 m disc robot at the origin facing +x in an empty 10 m arena, 72 rays all round.
fn open_world() -> WorldDescription {
    WorldDescription {
        arena: Some(square_arena(5.0)),
        sensors: rapier_world::SensorParams {
            count: 72,
            fov: TAU * 71.0 / 72.0,
            ..Default::default()
        },
        ..WorldDescription::default()
    }
}

fn towards(target: [f64; 2]) -> fopid_robot::reference::ReferenceSample {
    fopid_robot::reference::ReferenceSample {
        v_d: 0.25,
        theta_d: target[1].atan2(target[0]),
        x_ref: target[0],
        y_ref: target[1],
    }
}

fn navigator(world: &WorldDescription, map: MapSource, target: [f64; 2]) -> Navigator {
    Navigator::new(
        NavigationSpec {
            map,
            ..NavigationSpec::default()
        },
        AvoidanceParams::default(),
        world,
        &[target],
    )
    .unwrap()
}

/// With nothing near the straight line, the navigator returns the reference bit for bit on
/// either map, at every step (the property that keeps obstacle-free runs unchanged).
#[test]
fn a_clear_straight_line_passes_the_reference_through_bit_for_bit() {
    let world = open_world();
    let target = [3.0, 0.4];
    for map in [MapSource::Known, MapSource::Sensed] {
        let mut nav = navigator(&world, map, target);
        let angles = world.sensors.ray_angles();
        let ranges = vec![world.sensors.max_range; angles.len()];
        for n in 0..200 {
            let x = 0.01 * n as f64;
            let o = PlantOutputs {
                x,
                y: 0.0,
                theta: 0.1,
                v: 0.25,
                omega: 0.0,
            };
            let base = towards([target[0] - x, target[1]]);
            let base = fopid_robot::reference::ReferenceSample {
                x_ref: target[0],
                y_ref: target[1],
                ..base
            };
            let sensing = Sensing {
                ranges: &ranges,
                ray_angles: &angles,
                scan_pose: Pose {
                    x,
                    y: 0.0,
                    theta: 0.1,
                },
                scan_index: n / 50,
                max_range: world.sensors.max_range,
                body_radius: 0.42,
            };
            let c = nav.command(n as f64 * 1e-3, &base, &o, Some(&sensing));
            assert_eq!(c.sample, base, "{map:?} step {n}");
            assert!(!c.steering);
        }
    }
}

/// A robot that does not move while the reference asks it to: after `stall_time` without
/// `progress_distance` of progress (and not before) one recovery starts, and the robot is
/// told to stop or turn (never to drive on).
#[test]
fn the_recovery_starts_when_progress_stalls_for_stall_time() {
    let world = open_world();
    let target = [3.0, 0.0];
    let spec = NavigationSpec::default();
    let mut nav = navigator(&world, MapSource::Known, target);
    let o = PlantOutputs::default();
    let h = 1e-3;
    let mut started = None;
    for n in 0..((spec.stall_time + 2.0) / h) as u64 {
        let t = n as f64 * h;
        let c = nav.command(t, &towards(target), &o, None);
        if started.is_none() && nav.summary().recoveries == 1 {
            started = Some(t);
            assert_eq!(c.sample.v_d, 0.0);
        }
    }
    let t = started.expect("a recovery started");
    // The stall clock starts at t = 0 and is checked every 50 ms.
    assert!(
        t > spec.stall_time && t <= spec.stall_time + 0.05 + 1e-9,
        "recovery at {t} s"
    );
}

/// The sensed map starts empty: the robot heads straight for the goal. A scan showing a wall
/// across the straight line makes the navigator plan around it, and every point of the plan
/// (checked every 1 cm) keeps the disc plus the safety margin off every point the scan saw.
#[test]
fn a_wall_seen_across_the_line_is_planned_around() {
    let world = open_world();
    let target = [4.0, 0.0];
    let mut nav = navigator(&world, MapSource::Sensed, target);
    // A wall x ∈ [1.9, 2.1], y ∈ [−1.5, 1.5]; rays cast analytically against its west face.
    let angles = world.sensors.ray_angles();
    let ranges: Vec<f64> = angles
        .iter()
        .map(|&a| {
            let (s, c) = a.sin_cos();
            if c <= 0.0 {
                return world.sensors.max_range;
            }
            let r = 1.9 / c;
            if (r * s).abs() <= 1.5 && r < world.sensors.max_range {
                r
            } else {
                world.sensors.max_range
            }
        })
        .collect();
    let o = PlantOutputs::default();
    let sensing = Sensing {
        ranges: &ranges,
        ray_angles: &angles,
        scan_pose: Pose::default(),
        scan_index: 0,
        max_range: world.sensors.max_range,
        body_radius: 0.42,
    };
    let c = nav.command(0.0, &towards(target), &o, Some(&sensing));
    assert!(c.steering);
    let summary = nav.summary();
    let plan = summary.plans.last().expect("a plan");
    let path = nav.path().expect("following a plan");
    assert_eq!(path.first(), Some(&[0.0, 0.0]));
    let end = path.last().unwrap();
    assert!((end[0] - target[0]).hypot(end[1] - target[1]) < 0.05);
    // What the scan saw of the wall: its hit points (the map knows no more than these).
    let hits: Vec<[f64; 2]> = ranges
        .iter()
        .zip(&angles)
        .filter(|(r, _)| **r < world.sensors.max_range)
        .map(|(r, a)| [r * a.cos(), r * a.sin()])
        .collect();
    assert!(hits.len() > 10);
    let box_distance = |p: [f64; 2]| {
        hits.iter()
            .map(|h| (h[0] - p[0]).hypot(h[1] - p[1]))
            .fold(f64::INFINITY, f64::min)
    };
    let need = 0.42 + AvoidanceParams::default().safety_margin;
    for w in path.windows(2) {
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        for k in 0..=(len / 0.01).ceil() as usize {
            let u = (k as f64 * 0.01 / len).min(1.0);
            let p = [
                w[0][0] + u * (w[1][0] - w[0][0]),
                w[0][1] + u * (w[1][1] - w[0][1]),
            ];
            assert!(
                box_distance(p) >= need,
                "{p:?} is {} m off",
                box_distance(p)
            );
        }
    }
    assert!(
        plan.length > 4.0 + 0.5,
        "around the wall: {} m",
        plan.length
    );
}
