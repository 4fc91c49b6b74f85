//! The planners' footprints: the disc's against a direct test of every cell, the box's at every
//! heading bin against polygon clipping.

use fopid_navigation::grid::{GridGeometry, OccupancyGrid};
use fopid_navigation::planner::{BoxPlanner, disc_footprint};

use super::{clipped_area, rect};
use crate::common::geometry::rectangle_corners;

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
            let poly = rectangle_corners([0.0, 0.0], half, planner.heading(k));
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
