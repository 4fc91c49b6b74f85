//! Reachability: unreachable goals against a flood fill, collisions at the ends named, and
//! doorways whose passability follows from their widths.

use std::collections::VecDeque;
use std::f64::consts::PI;

use fopid_navigation::grid::{GridGeometry, OccupancyGrid};
use fopid_navigation::planner::{BoxPlanner, ClearanceCost, DiscPlanner, MOVES, PlanError};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rapier_world::{Obstacle, Pose, WorldDescription};

use super::{DiscCase, rect, square_arena};

// ---------------------------------------------------------------- reachability

/// Reachability against a flood fill over the brute-force configuration space with the same
/// moves (8 neighbours, no corner cutting).
#[test]
fn unreachable_detection_matches_flood_fill() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let (mut yes, mut no) = (0, 0);
    for trial in 0..15 {
        let case = DiscCase::random(&mut rng, (40, 0.05, 0.08 + 0.01 * trial as f64), 0.0..0.06);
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
        motion: None,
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
