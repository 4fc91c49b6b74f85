//! Exact planar geometry, the independent truth of the navigation and navigation-benchmark
//! tests: written out here rather than taken from the navigation crate, whose geometry those
//! tests check.

use fopid_navigation::grid::{OccupancyGrid, Rect};

/// The corners of a rectangle with centre, half-extents and rotation (counter-clockwise).
pub fn rectangle_corners(center: [f64; 2], half: [f64; 2], angle: f64) -> [[f64; 2]; 4] {
    let (s, c) = angle.sin_cos();
    [
        [-half[0], -half[1]],
        [half[0], -half[1]],
        [half[0], half[1]],
        [-half[0], half[1]],
    ]
    .map(|[u, v]| [center[0] + c * u - s * v, center[1] + s * u + c * v])
}

/// Distance from `p` to the rectangle `r`, 0 inside (the closest point by clamping).
pub fn point_rect_distance(p: [f64; 2], r: &Rect) -> f64 {
    let dx = (r.x_min - p[0]).max(p[0] - r.x_max).max(0.0);
    let dy = (r.y_min - p[1]).max(p[1] - r.y_max).max(0.0);
    dx.hypot(dy)
}

/// Brute-force disc configuration space, in index order: a cell is free when no occupied
/// cell's square lies within `radius` of its centre. Each cell measures the occupied squares of
/// a window of `ceil(radius / resolution) + 2` cells on each side: a square d ≥ 1 columns (or
/// rows) away lies at least (d − ½)·resolution from the centre, so every square outside the
/// window is more than a cell farther than `radius` and a scan of all of them would find the
/// same verdict (the window only leaves out distances that are certainly ≥ `radius`).
pub fn disc_free(grid: &OccupancyGrid, radius: f64) -> Vec<bool> {
    let g = *grid.geometry();
    let cells = grid.cells();
    let w = (radius / g.resolution).ceil() as i64 + 2;
    (0..g.len())
        .map(|k| {
            let (i, j) = g.cell(k);
            let c = g.center(i, j);
            let (i, j) = (i as i64, j as i64);
            (j - w..=j + w).all(|b| {
                (i - w..=i + w).all(|a| {
                    if !g.contains(a, b) {
                        return true;
                    }
                    let (a, b) = (a as usize, b as usize);
                    !cells[g.index(a, b)] || point_rect_distance(c, &g.cell_rect(a, b)) >= radius
                })
            })
        })
        .collect()
}
