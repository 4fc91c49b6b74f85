//! Path smoothing: smoothed disc and box paths keep their ends, are never longer and never
//! collide, checked independently.

use std::f64::consts::SQRT_2;

use fopid_navigation::planner::BoxPlanner;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::Pose;

use super::{DiscCase, clipped_area, occupied_rects, random_grid};
use crate::common::geometry::{point_rect_distance, rectangle_corners};

/// Smoothed paths on random grids: same ends, never longer, and collision-free as checked here
/// independently: points every 1 mm along each segment lie in cells free in the brute-force
/// configuration space, and their distance to every occupied cell's square is at least
/// R − res·√2/2 (a point is within half a cell diagonal of its cell's centre).
#[test]
fn smoothing_never_collides() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let mut shortened = 0;
    for trial in 0..10 {
        let case = DiscCase::random(&mut rng, (40, 0.05, 0.03 + 0.005 * trial as f64), 0.03..0.1);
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
                    let poly = rectangle_corners(p, planner.half_extents(), *h);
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
