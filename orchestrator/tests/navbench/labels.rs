//! Labels: disc worlds against a flood fill over a brute-force configuration space, box
//! worlds against a breadth-first search over (cell, heading) states with brute-force
//! footprints; the optimal paths and the ends checked against the exact geometry.

use std::collections::VecDeque;
use std::f64::consts::{FRAC_PI_4, SQRT_2, TAU};

use fopid_navigation::PlanError;
use fopid_navigation::grid::OccupancyGrid;
use fopid_studies::navbench::generate::LABEL_RESOLUTION;
use fopid_studies::navbench::{GeneratedWorld, RobotClass};
use rapier_world::{Chassis, Pose, WorldDescription};

use super::{P, clearance, grown_half, polygons_overlap, reach, rectangle_free, worlds};
use crate::common::geometry::{disc_free, rectangle_corners};

/// The true map of the fixed obstacles (a label ignores the movers: they move away).
fn grid_of(world: &GeneratedWorld) -> OccupancyGrid {
    let fixed = WorldDescription {
        obstacles: world.obstacles.clone(),
        ..world.description()
    };
    OccupancyGrid::from_world(&fixed, None, LABEL_RESOLUTION).unwrap()
}

// ---------------------------------------------------------------- independent searches

/// 4-connected flood fill over the free cells (8 moves with both side cells free for a
/// diagonal reach exactly the same cells): whether `goal` is reached from `start`.
fn flood_fill(grid: &OccupancyGrid, free: &[bool], start: P, goal: P) -> bool {
    let g = *grid.geometry();
    let (s, t) = (g.cell_of(start).unwrap(), g.cell_of(goal).unwrap());
    let (s, t) = (g.index(s.0, s.1), g.index(t.0, t.1));
    if !free[s] || !free[t] {
        return false;
    }
    let mut seen = vec![false; g.len()];
    let mut queue = VecDeque::from([s]);
    seen[s] = true;
    while let Some(k) = queue.pop_front() {
        if k == t {
            return true;
        }
        let (i, j) = g.cell(k);
        for (di, dj) in [(1, 0), (-1, 0), (0, 1), (0, -1)] {
            let (a, b) = (i as i64 + di, j as i64 + dj);
            if g.contains(a, b) {
                let n = g.index(a as usize, b as usize);
                if free[n] && !seen[n] {
                    seen[n] = true;
                    queue.push_back(n);
                }
            }
        }
    }
    false
}

/// Dijkstra over 8 moves (a diagonal needs both side cells free): the shortest path length
/// between the cell centres of `start` and `goal`, m.
fn shortest_length(grid: &OccupancyGrid, free: &[bool], start: P, goal: P) -> Option<f64> {
    use std::cmp::Reverse;
    let g = *grid.geometry();
    let (s, t) = (g.cell_of(start).unwrap(), g.cell_of(goal).unwrap());
    let (s, t) = (g.index(s.0, s.1), g.index(t.0, t.1));
    let mut dist = vec![f64::INFINITY; g.len()];
    let mut heap = std::collections::BinaryHeap::new();
    dist[s] = 0.0;
    heap.push(Reverse((0u64, s)));
    let key = |d: f64| (d * 1e9) as u64;
    while let Some(Reverse((_, k))) = heap.pop() {
        if k == t {
            return Some(dist[t]);
        }
        let (i, j) = g.cell(k);
        let ok = |a: i64, b: i64| g.contains(a, b) && free[g.index(a as usize, b as usize)];
        for di in -1..=1i64 {
            for dj in -1..=1i64 {
                let (a, b) = (i as i64 + di, j as i64 + dj);
                if (di, dj) == (0, 0) || !ok(a, b) {
                    continue;
                }
                if di != 0
                    && dj != 0
                    && !(ok(i as i64 + di, j as i64) && ok(i as i64, j as i64 + dj))
                {
                    continue;
                }
                let step = if di != 0 && dj != 0 { SQRT_2 } else { 1.0 } * g.resolution;
                let n = g.index(a as usize, b as usize);
                if dist[k] + step < dist[n] - 1e-12 {
                    dist[n] = dist[k] + step;
                    heap.push(Reverse((key(dist[n]), n)));
                }
            }
        }
    }
    None
}

/// The cell offsets a polygon (relative to a cell's centre) overlaps with positive area, by
/// testing every square of a window (separating axes, 1 nm tolerance).
fn offsets(poly: &[P], res: f64) -> Vec<(i64, i64)> {
    let reach = poly
        .iter()
        .map(|p| p[0].abs().max(p[1].abs()))
        .fold(0.0, f64::max);
    let n = (reach / res).ceil() as i64 + 1;
    let h = 0.5 * res;
    let mut out = Vec::new();
    for dj in -n..=n {
        for di in -n..=n {
            let (x, y) = (di as f64 * res, dj as f64 * res);
            let square = [
                [x - h, y - h],
                [x + h, y - h],
                [x + h, y + h],
                [x - h, y + h],
            ];
            if polygons_overlap(poly, &square, 1e-9) {
                out.push((di, dj));
            }
        }
    }
    out
}

fn union(sets: impl IntoIterator<Item = Vec<(i64, i64)>>) -> Vec<(i64, i64)> {
    let mut v: Vec<(i64, i64)> = sets.into_iter().flatten().collect();
    v.sort_unstable();
    v.dedup();
    v
}

/// Breadth-first search over (cell, heading k·45°) for the rectangle of `half` (grown
/// half-extents) on a differential drive: a state is free when the rectangle at the cell's
/// centre overlaps no occupied cell; a move goes one cell forward along the heading (the
/// rectangle sampled at 9 points of the way) or turns in place by 45° (sampled every
/// 45°/16). Samples are the robot's exact positions, so this search is at least as
/// permissive as a planner checking the swept areas. Whether a state at the goal's cell is
/// reached from the start's cell at its nearest heading.
fn box_search(grid: &OccupancyGrid, half: P, start: Pose, goal: P) -> bool {
    let g = *grid.geometry();
    let res = g.resolution;
    let heading = |k: usize| k as f64 * FRAC_PI_4;
    let at = |k: usize| offsets(&rectangle_corners([0.0, 0.0], half, heading(k)), res);
    let footprint: Vec<_> = (0..8).map(at).collect();
    let forward: Vec<_> = (0..8)
        .map(|k| {
            let (di, dj) = (heading(k).cos().round(), heading(k).sin().round());
            let sweep = union((0..=8).map(|s| {
                let f = s as f64 / 8.0 * res;
                offsets(&rectangle_corners([f * di, f * dj], half, heading(k)), res)
            }));
            ((di as i64, dj as i64), sweep)
        })
        .collect();
    let turn: Vec<[Vec<(i64, i64)>; 2]> = (0..8)
        .map(|k| {
            [1.0, -1.0].map(|sign| {
                union((0..=16).map(|s| {
                    let phi = heading(k) + sign * s as f64 * FRAC_PI_4 / 16.0;
                    offsets(&rectangle_corners([0.0, 0.0], half, phi), res)
                }))
            })
        })
        .collect();
    let clear = |i: usize, j: usize, cells: &[(i64, i64)]| {
        cells.iter().all(|&(di, dj)| {
            let (a, b) = (i as i64 + di, j as i64 + dj);
            !g.contains(a, b) || !grid.is_occupied(a as usize, b as usize)
        })
    };
    let s = g.cell_of([start.x, start.y]).unwrap();
    let t = g.cell_of(goal).unwrap();
    let k0 = (start.theta.rem_euclid(TAU) / FRAC_PI_4).round() as usize % 8;
    if !clear(s.0, s.1, &footprint[k0]) {
        return false;
    }
    let id = |i: usize, j: usize, k: usize| (j * g.nx + i) * 8 + k;
    let mut seen = vec![false; g.len() * 8];
    let mut queue = VecDeque::from([(s.0, s.1, k0)]);
    seen[id(s.0, s.1, k0)] = true;
    while let Some((i, j, k)) = queue.pop_front() {
        if (i, j) == t {
            return true;
        }
        let mut next = Vec::with_capacity(3);
        let ((di, dj), sweep) = &forward[k];
        let (a, b) = (i as i64 + di, j as i64 + dj);
        if g.contains(a, b) && clear(i, j, sweep) {
            next.push((a as usize, b as usize, k));
        }
        for (side, k2) in [(0, (k + 1) % 8), (1, (k + 7) % 8)] {
            if clear(i, j, &turn[k][side]) {
                next.push((i, j, k2));
            }
        }
        for (a, b, k2) in next {
            if !seen[id(a, b, k2)] {
                seen[id(a, b, k2)] = true;
                queue.push_back((a, b, k2));
            }
        }
    }
    false
}

// ---------------------------------------------------------------- labels

/// Disc worlds: the label is the flood fill's verdict; a solvable world's optimal length lies
/// between the distance of the end cells' centres and the brute-force shortest grid path.
#[test]
fn disc_labels_match_an_independent_flood_fill() {
    for w in worlds(&[RobotClass::Disc], 2024, 2) {
        let grid = grid_of(&w);
        let free = disc_free(&grid, reach(&w.class.footprint()));
        let start = [w.start.x, w.start.y];
        let reachable = flood_fill(&grid, &free, start, w.goal);
        assert_eq!(reachable, w.label.solvable, "{}", w.id);
        assert_eq!(w.tier.solvable(), w.label.solvable, "{}", w.id);
        if let Some(length) = w.label.optimal_length {
            let g = grid.geometry();
            let centre = |p: P| {
                let (i, j) = g.cell_of(p).unwrap();
                g.center(i, j)
            };
            let (a, b) = (centre(start), centre(w.goal));
            let shortest = shortest_length(&grid, &free, start, w.goal).unwrap();
            assert!(length <= shortest + 1e-9, "{}: {length} > {shortest}", w.id);
            assert!(
                length >= (a[0] - b[0]).hypot(a[1] - b[1]) - 1e-9,
                "{}",
                w.id
            );
            assert_eq!(w.label.optimal_path.first(), Some(&a), "{}", w.id);
            assert_eq!(w.label.optimal_path.last(), Some(&b), "{}", w.id);
        } else {
            assert_eq!(w.label.verdict, Some(PlanError::NoPath), "{}", w.id);
        }
    }
}

/// Box worlds: the label is the (cell, heading) search's verdict; an unsolvable world is also
/// unreachable for a disc of the box's half-width + margin (inscribed in the footprint, so
/// that alone proves the box cannot pass).
#[test]
fn box_labels_match_an_independent_state_lattice_search() {
    for w in worlds(&[RobotClass::Box], 2024, 2) {
        let grid = grid_of(&w);
        let fp = w.class.footprint();
        let half = grown_half(&fp);
        let reachable = box_search(&grid, half, w.start, w.goal);
        assert_eq!(reachable, w.label.solvable, "{}", w.id);
        assert_eq!(w.tier.solvable(), w.label.solvable, "{}", w.id);
        if !w.label.solvable {
            let free = disc_free(&grid, half[1]);
            assert!(
                !flood_fill(&grid, &free, [w.start.x, w.start.y], w.goal),
                "{}: the inscribed disc reaches the goal",
                w.id
            );
        }
    }
}

/// The optimal paths keep the footprint off every obstacle: samples every 1 cm along each
/// segment and every 1° of each turn in place (box), against the exact shapes. The disc may
/// lose up to half a cell diagonal of clearance on a shortcut (the planner's documented
/// bound).
#[test]
fn optimal_paths_are_collision_free_by_sampling() {
    for w in worlds(&RobotClass::ALL, 77, 1) {
        let path = &w.label.optimal_path;
        if path.is_empty() {
            continue;
        }
        let fp = w.class.footprint();
        let segments = path.windows(2).map(|s| (s[0], s[1]));
        match fp {
            Chassis::Disc { .. } => {
                let need = reach(&fp) - LABEL_RESOLUTION * SQRT_2 / 2.0 - 1e-9;
                for (a, b) in segments {
                    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.01).ceil().max(1.0) as usize;
                    for s in 0..=n {
                        let f = s as f64 / n as f64;
                        let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
                        let c = clearance(&w, p);
                        assert!(c >= need, "{}: clearance {c} < {need} at {p:?}", w.id);
                    }
                }
            }
            Chassis::Box { .. } => {
                let half = grown_half(&fp);
                // The planner starts from the start heading's nearest bin.
                let mut heading = (w.start.theta / FRAC_PI_4).round() * FRAC_PI_4;
                for (a, b) in segments {
                    let d = (b[1] - a[1]).atan2(b[0] - a[0]);
                    let turn =
                        (d - heading + std::f64::consts::PI).rem_euclid(TAU) - std::f64::consts::PI;
                    let steps = (turn.abs().to_degrees()).ceil().max(1.0) as usize;
                    for s in 0..=steps {
                        let phi = heading + turn * s as f64 / steps as f64;
                        let r = rectangle_corners(a, half, phi);
                        assert!(rectangle_free(&w, &r, 1e-9), "{}: turn at {a:?}", w.id);
                    }
                    heading = d;
                    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.01).ceil().max(1.0) as usize;
                    for s in 0..=n {
                        let f = s as f64 / n as f64;
                        let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
                        let r = rectangle_corners(p, half, d);
                        assert!(rectangle_free(&w, &r, 1e-9), "{}: at {p:?}", w.id);
                    }
                }
            }
        }
    }
}

/// Every world's start is free for the footprint at its heading and its goal at some heading
/// (64 tried for the box), against the exact shapes and the arena's faces.
#[test]
fn starts_and_goals_are_free_for_the_footprint() {
    for w in worlds(&RobotClass::ALL, 5, 2) {
        let fp = w.class.footprint();
        match fp {
            Chassis::Disc { .. } => {
                let r = reach(&fp);
                assert!(clearance(&w, [w.start.x, w.start.y]) >= r, "{} start", w.id);
                assert!(clearance(&w, w.goal) >= r, "{} goal", w.id);
            }
            Chassis::Box { .. } => {
                let half = grown_half(&fp);
                let start = rectangle_corners([w.start.x, w.start.y], half, w.start.theta);
                assert!(rectangle_free(&w, &start, 0.0), "{} start", w.id);
                let goal_free = (0..64).any(|k| {
                    rectangle_free(
                        &w,
                        &rectangle_corners(w.goal, half, TAU * k as f64 / 64.0),
                        0.0,
                    )
                });
                assert!(goal_free, "{} goal", w.id);
            }
        }
    }
}
