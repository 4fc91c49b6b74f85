//! The difficulty of a navbench world along its optimal path.
//!
//! The five metrics of BARN, the Benchmark for Autonomous Robot Navigation (Perille, Truong,
//! Xiao and Stone, "Benchmarking Metric Ground Navigation", SSRR 2020; its dataset generator's
//! `DifficultyMetrics`): closest obstacle distance, average visibility, dispersion,
//! characteristic dimension and tortuosity. The first four are computed per grid cell and
//! averaged over the free cells the path passes through (the polyline sampled every half cell;
//! each distinct free cell counted once, occupied ones ignored). Cells outside the grid count as
//! occupied (a navbench grid holds the arena walls anyway), so every walk ends at a wall.
//! Lengths are in metres: cell counts times the grid resolution.
//!
//! [`difficulty_rank`] combines the five into one rank in [0, 1] across a set of worlds, and
//! [`bin`] cuts that rank into terciles to bin success by.

use std::collections::HashSet;
use std::f64::consts::SQRT_2;

use fopid_navigation::grid::OccupancyGrid;
use serde::Serialize;

/// Radius of the dispersion walk, m. BARN gives the radius in cells (10 cells of its 0.15 m
/// maps); here it is in metres and converted to whole cells of the grid.
pub const DISPERSION_RADIUS_M: f64 = 1.5;

/// The visibility directions: the 4 axes and the 4 diagonals, as cell steps.
#[rustfmt::skip]
const DIRECTIONS_8: [(i64, i64); 8] = [
    (1, 0), (1, 1), (0, 1), (-1, 1), (-1, 0), (-1, -1), (0, -1), (1, -1),
];

/// The dispersion directions, counter-clockwise from +x: the 8 above and the 8 at slopes ±1/2
/// and ±2 in between (those move 2 cells along one axis per step).
#[rustfmt::skip]
const DIRECTIONS_16: [(i64, i64); 16] = [
    (1, 0), (2, 1), (1, 1), (1, 2), (0, 1), (-1, 2), (-1, 1), (-2, 1),
    (-1, 0), (-2, -1), (-1, -1), (-1, -2), (0, -1), (1, -2), (1, -1), (2, -1),
];

/// The axes of the characteristic dimension: horizontal, vertical and both diagonals.
const AXES: [(i64, i64); 4] = [(1, 0), (0, 1), (1, 1), (1, -1)];

/// The BARN difficulty metrics of one world along its optimal path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Difficulty {
    /// BARN's closest obstacle distance, m: from each path cell's centre to the nearest
    /// occupied cell's centre (Euclidean), averaged over the path cells. Smaller is harder.
    pub closest_obstacle: f64,
    /// BARN's average visibility, m: the mean over the 8 axis and diagonal directions of the
    /// free cells passed before the first occupied one (a diagonal step is √2 cells), averaged
    /// over the path cells. Smaller is harder.
    pub visibility: f64,
    /// BARN's dispersion (a count, 0 … 16, even): along 16 directions walked up to
    /// [`DISPERSION_RADIUS_M`], the number of changes wall / no wall between consecutive
    /// directions, cyclically, averaged over the path cells. Larger is harder.
    pub dispersion: f64,
    /// BARN's characteristic dimension, m: the narrowest of the 4 axis widths (horizontal,
    /// vertical, both diagonals) through the cell, each the free run both ways plus the cell
    /// itself (a diagonal step is √2 cells), averaged over the path cells. Smaller is harder.
    pub characteristic_dimension: f64,
    /// BARN's tortuosity: the path's length over the straight distance start → goal (the
    /// arc–chord ratio, ≥ 1; 1 for a path that ends where it starts). Larger is harder.
    pub tortuosity: f64,
}

/// The BARN difficulty metrics of a world's grid along a path (a polyline in metres, start
/// first); `None` when the path is empty or passes through no free cell.
pub fn difficulty(grid: &OccupancyGrid, path: &[[f64; 2]]) -> Option<Difficulty> {
    let cells = path_cells(grid, path);
    if cells.is_empty() {
        return None;
    }
    let res = grid.geometry().resolution;
    let radius_cells = (DISPERSION_RADIUS_M / res + 1e-9).floor() as i64;
    let mean = |metric: &dyn Fn((i64, i64)) -> f64| {
        cells.iter().map(|&c| metric(c)).sum::<f64>() / cells.len() as f64
    };
    Some(Difficulty {
        closest_obstacle: res * mean(&|c| closest_obstacle_cells(grid, c)),
        visibility: res * mean(&|c| visibility_cells(grid, c)),
        dispersion: mean(&|c| dispersion_at(grid, c, radius_cells) as f64),
        characteristic_dimension: res * mean(&|c| characteristic_dimension_cells(grid, c)),
        tortuosity: tortuosity(path),
    })
}

/// The distinct free cells the polyline passes through, in order, sampled every half cell.
fn path_cells(grid: &OccupancyGrid, path: &[[f64; 2]]) -> Vec<(i64, i64)> {
    let g = grid.geometry();
    let mut seen = HashSet::new();
    let mut cells = Vec::new();
    let mut visit = |p: [f64; 2]| {
        if let Some((i, j)) = g.cell_of(p)
            && !grid.is_occupied(i, j)
            && seen.insert((i, j))
        {
            cells.push((i as i64, j as i64));
        }
    };
    if let Some(&first) = path.first() {
        visit(first);
    }
    for w in path.windows(2) {
        let (a, b) = (w[0], w[1]);
        let length = (b[0] - a[0]).hypot(b[1] - a[1]);
        let samples = (length / (0.5 * g.resolution)).ceil().max(1.0) as usize;
        for k in 1..=samples {
            let t = k as f64 / samples as f64;
            visit([a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]);
        }
    }
    cells
}

/// Whether the signed cell is occupied; outside the grid counts as occupied.
fn occupied(grid: &OccupancyGrid, (i, j): (i64, i64)) -> bool {
    !grid.geometry().contains(i, j) || grid.is_occupied(i as usize, j as usize)
}

/// The free cells from `c` along the step `d` before the first occupied one.
fn free_run(grid: &OccupancyGrid, (i, j): (i64, i64), (di, dj): (i64, i64)) -> usize {
    let mut k = 1;
    while !occupied(grid, (i + k * di, j + k * dj)) {
        k += 1;
    }
    (k - 1) as usize
}

/// The length of one step `d`, cells: 1 along an axis, √2 along a diagonal.
fn step_length((di, dj): (i64, i64)) -> f64 {
    if di != 0 && dj != 0 { SQRT_2 } else { 1.0 }
}

/// Distance, cells, from the centre of `c` to the nearest occupied cell's centre: square rings
/// of growing radius r (whose cells are at least r away) until r reaches the best found.
fn closest_obstacle_cells(grid: &OccupancyGrid, (i, j): (i64, i64)) -> f64 {
    let mut best = f64::INFINITY;
    let mut r = 1_i64;
    while (r as f64) < best {
        for d in -r..=r {
            for (di, dj) in [(d, -r), (d, r), (-r, d), (r, d)] {
                if occupied(grid, (i + di, j + dj)) {
                    best = best.min((di as f64).hypot(dj as f64));
                }
            }
        }
        r += 1;
    }
    best
}

/// Mean free run, cells, over the 8 axis and diagonal directions.
fn visibility_cells(grid: &OccupancyGrid, c: (i64, i64)) -> f64 {
    let total: f64 = DIRECTIONS_8
        .iter()
        .map(|&d| free_run(grid, c, d) as f64 * step_length(d))
        .sum();
    total / DIRECTIONS_8.len() as f64
}

/// The number of wall / no-wall changes between consecutive directions of [`DIRECTIONS_16`],
/// cyclically. Along each direction the walk takes steps while their count (1 per axis or
/// diagonal step, 2 per in-between step, as in BARN) stays within `radius_cells`, and meets a
/// wall when a visited cell is occupied.
fn dispersion_at(grid: &OccupancyGrid, (i, j): (i64, i64), radius_cells: i64) -> usize {
    let walls = DIRECTIONS_16.map(|(di, dj)| {
        let count = if di.abs() == 2 || dj.abs() == 2 { 2 } else { 1 };
        (1..=radius_cells / count).any(|k| occupied(grid, (i + k * di, j + k * dj)))
    });
    (0..walls.len())
        .filter(|&n| walls[n] != walls[(n + 1) % walls.len()])
        .count()
}

/// The narrowest width, cells, of the 4 axes through `c`: both free runs plus the cell.
fn characteristic_dimension_cells(grid: &OccupancyGrid, c: (i64, i64)) -> f64 {
    AXES.iter()
        .map(|&(di, dj)| {
            let cells = free_run(grid, c, (di, dj)) + free_run(grid, c, (-di, -dj)) + 1;
            cells as f64 * step_length((di, dj))
        })
        .fold(f64::INFINITY, f64::min)
}

/// Path length over the distance start → goal (1 when that distance is 0).
fn tortuosity(path: &[[f64; 2]]) -> f64 {
    let dist = |a: [f64; 2], b: [f64; 2]| (b[0] - a[0]).hypot(b[1] - a[1]);
    let length: f64 = path.windows(2).map(|w| dist(w[0], w[1])).sum();
    match (path.first(), path.last()) {
        (Some(&a), Some(&b)) if dist(a, b) > 0.0 => length / dist(a, b),
        _ => 1.0,
    }
}

/// A combined difficulty per world, in [0, 1]: the mean of its five percentile ranks among
/// `worlds` (rank / (n − 1), ties sharing their average rank; 0.5 for a single world), each
/// metric oriented so that higher is harder (smaller closest obstacle distance, visibility and
/// characteristic dimension; larger dispersion and tortuosity), after BARN's use of the five
/// metrics to order its worlds by difficulty.
pub fn difficulty_rank(worlds: &[Difficulty]) -> Vec<f64> {
    let harder: [fn(&Difficulty) -> f64; 5] = [
        |d| -d.closest_obstacle,
        |d| -d.visibility,
        |d| d.dispersion,
        |d| -d.characteristic_dimension,
        |d| d.tortuosity,
    ];
    let ranks: Vec<Vec<f64>> = harder
        .iter()
        .map(|f| percentile_ranks(&worlds.iter().map(f).collect::<Vec<_>>()))
        .collect();
    (0..worlds.len())
        .map(|w| ranks.iter().map(|r| r[w]).sum::<f64>() / ranks.len() as f64)
        .collect()
}

/// Each value's rank / (n − 1) in ascending order, ties sharing their average rank; 0.5 for
/// a single value.
fn percentile_ranks(values: &[f64]) -> Vec<f64> {
    let n = values.len();
    if n == 1 {
        return vec![0.5];
    }
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| values[a].total_cmp(&values[b]));
    let mut ranks = vec![0.0; n];
    let mut start = 0;
    while start < n {
        let mut end = start + 1;
        while end < n && values[order[end]] == values[order[start]] {
            end += 1;
        }
        let average = (start + end - 1) as f64 / 2.0;
        for &k in &order[start..end] {
            ranks[k] = average / (n - 1) as f64;
        }
        start = end;
    }
    ranks
}

/// A tercile of the combined difficulty rank.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum DifficultyBin {
    /// Rank below 1/3.
    Easy,
    /// Rank from 1/3 to below 2/3.
    Medium,
    /// Rank from 2/3.
    Hard,
}

impl DifficultyBin {
    /// The three terciles, easiest first.
    pub const ALL: [DifficultyBin; 3] = [
        DifficultyBin::Easy,
        DifficultyBin::Medium,
        DifficultyBin::Hard,
    ];

    /// The name in reports.
    pub fn name(self) -> &'static str {
        match self {
            DifficultyBin::Easy => "easy",
            DifficultyBin::Medium => "medium",
            DifficultyBin::Hard => "hard",
        }
    }
}

/// The tercile of a [`difficulty_rank`]: < 1/3 easy, < 2/3 medium, else hard.
pub fn bin(rank: f64) -> DifficultyBin {
    if rank < 1.0 / 3.0 {
        DifficultyBin::Easy
    } else if rank < 2.0 / 3.0 {
        DifficultyBin::Medium
    } else {
        DifficultyBin::Hard
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use fopid_navigation::grid::{GridGeometry, Rect};

    const RES: f64 = 0.15;

    /// An all-free grid of nx × ny cells of `RES` with its lower-left corner at the origin.
    fn open_grid(nx: usize, ny: usize) -> OccupancyGrid {
        let rect = Rect {
            x_min: 0.0,
            y_min: 0.0,
            x_max: nx as f64 * RES,
            y_max: ny as f64 * RES,
        };
        let grid = OccupancyGrid::empty(GridGeometry::new(rect, RES).unwrap());
        assert_eq!((grid.geometry().nx, grid.geometry().ny), (nx, ny));
        grid
    }

    #[test]
    fn corridor_metrics_match_the_hand_counts() {
        // 40 × 7 cells, walls in rows 0 and 6: a corridor of free width w = 5 (rows 1..=5).
        // The path runs along the centre row 3 from column 10 to column 30.
        let mut grid = open_grid(40, 7);
        for i in 0..40 {
            grid.set(i, 0, true);
            grid.set(i, 6, true);
        }
        let g = *grid.geometry();
        let d = difficulty(&grid, &[g.center(10, 3), g.center(30, 3)]).unwrap();
        // Narrowest width: vertical, 2 free cells each way + the cell = 5 cells (the
        // diagonals are 5·√2, the horizontal the whole row of 40).
        assert_eq!(d.characteristic_dimension, 5.0 * RES);
        // Nearest wall centres: 3 rows up or down; the grid's ends are ≥ 10 columns away.
        assert_eq!(d.closest_obstacle, 3.0 * RES);
        // Runs from (i, 3): +x 39 − i and −x i free cells (to the grid's ends), ±y 2 each,
        // each diagonal 2 steps of √2 before row 0 or 6: (39 + 4 + 8·√2) / 8 cells, for all i.
        let visibility = (43.0 + 8.0 * SQRT_2) / 8.0 * RES;
        assert!(
            (d.visibility - visibility).abs() < 1e-12,
            "{}",
            d.visibility
        );
        // A straight path is its own chord.
        assert_eq!(d.tortuosity, 1.0);
    }

    #[test]
    fn an_l_path_has_the_arc_chord_ratio_of_its_legs() {
        // Legs a = 0.3 m and b = 0.4 m: (a + b) / √(a² + b²) = 0.7 / 0.5 = 1.4.
        let grid = open_grid(20, 20);
        let d = difficulty(&grid, &[[0.5, 0.5], [0.8, 0.5], [0.8, 0.9]]).unwrap();
        assert!((d.tortuosity - 1.4).abs() < 1e-12, "{}", d.tortuosity);
    }

    #[test]
    fn dispersion_is_zero_in_the_open_and_two_beside_one_wall() {
        // 41 × 41 cells: from the middle cell (20, 20) every walk of 10 cells (1.5 m / 0.15 m)
        // ends at most at column or row 10 or 30, inside the grid, all free: no wall, 0 changes.
        let mut grid = open_grid(41, 41);
        let g = *grid.geometry();
        assert_eq!(
            difficulty(&grid, &[g.center(20, 20)]).unwrap().dispersion,
            0.0
        );
        // A wall 3 rows thick (rows 0..=2) under the cell (20, 3): the 7 directions pointing
        // down all meet it at their first step (the slope-2 ones land in row 1), the other 9
        // stay free within 10 cells; one arc of walls, so 2 changes.
        for i in 0..41 {
            for j in 0..3 {
                grid.set(i, j, true);
            }
        }
        assert_eq!(
            difficulty(&grid, &[g.center(20, 3)]).unwrap().dispersion,
            2.0
        );
    }

    #[test]
    fn no_free_cell_gives_none() {
        let mut grid = open_grid(10, 10);
        assert_eq!(difficulty(&grid, &[]), None);
        grid.set(2, 2, true);
        let p = grid.geometry().center(2, 2);
        assert_eq!(difficulty(&grid, &[p, p]), None);
        // Outside the grid: no cell at all.
        assert_eq!(difficulty(&grid, &[[-1.0, -1.0], [-2.0, -1.0]]), None);
    }

    #[test]
    fn a_world_worse_in_every_metric_ranks_higher() {
        let world = |c, v, disp, cd, t| Difficulty {
            closest_obstacle: c,
            visibility: v,
            dispersion: disp,
            characteristic_dimension: cd,
            tortuosity: t,
        };
        let easy = world(1.0, 2.0, 0.0, 2.0, 1.0);
        let medium = world(0.5, 1.0, 4.0, 1.0, 1.2);
        let hard = world(0.2, 0.5, 8.0, 0.5, 2.0);
        // Each metric ranks easy 0, medium 1, hard 2 of n − 1 = 2: 0, 0.5, 1 in each, and so
        // in the mean.
        assert_eq!(difficulty_rank(&[medium, hard, easy]), vec![0.5, 1.0, 0.0]);
        // One world: the middle. Two equal worlds share ranks 0 and 1: 0.5 each.
        assert_eq!(difficulty_rank(&[easy]), vec![0.5]);
        assert_eq!(difficulty_rank(&[hard, hard]), vec![0.5, 0.5]);
        assert!(difficulty_rank(&[]).is_empty());
    }

    #[test]
    fn bins_are_the_terciles() {
        assert_eq!(bin(0.0), DifficultyBin::Easy);
        assert_eq!(bin(0.33), DifficultyBin::Easy);
        assert_eq!(bin(1.0 / 3.0), DifficultyBin::Medium);
        assert_eq!(bin(0.5), DifficultyBin::Medium);
        assert_eq!(bin(2.0 / 3.0), DifficultyBin::Hard);
        assert_eq!(bin(1.0), DifficultyBin::Hard);
        assert_eq!(DifficultyBin::Medium.name(), "medium");
        let json = serde_json::to_string(&DifficultyBin::Hard).unwrap();
        assert_eq!(json, "\"hard\"");
    }
}
