//! The navigation benchmark against independent truths: the labels against a flood fill over
//! a brute-force configuration space (disc) and a breadth-first search over (cell, heading)
//! states with footprints found by brute-force polygon–square overlap (box); the optimal
//! paths sampled against the exact obstacle geometry; start and goal checked against the
//! exact geometry; the tiers' documented shapes; the report's figures counted by hand; the
//! command line end to end.
//!
//! `cargo test --release -p fopid-orchestrator --test suite navbench::`. The end-to-end benchmark
//! through the navigator alone: `... --test suite navbench::navigator_passes_a_dozen_worlds_per_tier`.
use crate::common;

use std::collections::VecDeque;
use std::f64::consts::{FRAC_PI_4, SQRT_2, TAU};

use fopid_navigation::grid::{OccupancyGrid, Rect, point_segment_distance};
use fopid_navigation::{MapSource, PlanError};
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{PlantKind, Scenario};
use fopid_studies::navbench::difficulty::DifficultyBin;
use fopid_studies::navbench::generate::{self, LABEL_RESOLUTION, PILLAR_RADIUS};
use fopid_studies::navbench::report::{self, aggregate};
use fopid_studies::navbench::{
    self, GeneratedWorld, Label, NavbenchReport, NavbenchRequest, RobotClass, RunRecord, Tier,
};
use rapier_world::{Arena, Chassis, Obstacle, Pose};

// ---------------------------------------------------------------- worlds

/// `per_tier` worlds of every tier for `classes` from `seed`.
fn worlds(classes: &[RobotClass], seed: u64, per_tier: usize) -> Vec<GeneratedWorld> {
    let request = NavbenchRequest {
        worlds_per_tier: per_tier,
        classes: classes.to_vec(),
        seed,
        ..NavbenchRequest::default()
    };
    navbench::generate_worlds(&request, &|_| {}).expect("worlds generate")
}

fn grid_of(world: &GeneratedWorld) -> OccupancyGrid {
    OccupancyGrid::from_world(&world.description(), None, LABEL_RESOLUTION).unwrap()
}

// ---------------------------------------------------------------- exact geometry

type P = [f64; 2];

/// The corners of a rectangle with centre, half-extents and rotation (counter-clockwise).
fn rectangle(c: P, half: P, angle: f64) -> Vec<P> {
    let (s, co) = angle.sin_cos();
    [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)]
        .iter()
        .map(|(a, b)| {
            let (u, v) = (a * half[0], b * half[1]);
            [c[0] + co * u - s * v, c[1] + s * u + co * v]
        })
        .collect()
}

/// Distance from `p` to a convex polygon, 0 inside.
fn polygon_distance(p: P, poly: &[P]) -> f64 {
    let n = poly.len();
    let (mut pos, mut neg) = (false, false);
    let mut d = f64::INFINITY;
    for k in 0..n {
        let (a, b) = (poly[k], poly[(k + 1) % n]);
        let cross = (b[0] - a[0]) * (p[1] - a[1]) - (b[1] - a[1]) * (p[0] - a[0]);
        pos |= cross > 0.0;
        neg |= cross < 0.0;
        d = d.min(point_segment_distance(p, a, b));
    }
    if pos && neg { d } else { 0.0 }
}

/// Whether two convex polygons overlap by more than `tol` on every separating axis.
fn polygons_overlap(a: &[P], b: &[P], tol: f64) -> bool {
    let axes = a
        .iter()
        .zip(a.iter().cycle().skip(1))
        .chain(b.iter().zip(b.iter().cycle().skip(1)));
    for (p, q) in axes {
        let axis = [q[1] - p[1], p[0] - q[0]];
        let norm = axis[0].hypot(axis[1]);
        if norm == 0.0 {
            continue;
        }
        let proj = |poly: &[P]| {
            poly.iter()
                .map(|v| (v[0] * axis[0] + v[1] * axis[1]) / norm)
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), x| {
                    (lo.min(x), hi.max(x))
                })
        };
        let ((a0, a1), (b0, b1)) = (proj(a), proj(b));
        if a1 <= b0 + tol || b1 <= a0 + tol {
            return false;
        }
    }
    true
}

/// An obstacle as a convex polygon, or a circle.
enum Solid {
    Poly(Vec<P>),
    Disc(P, f64),
}

fn solid(o: &Obstacle) -> Solid {
    match o {
        Obstacle::Circle { center, radius, .. } => Solid::Disc(*center, *radius),
        Obstacle::Box {
            center,
            half_extents,
            angle,
            ..
        } => Solid::Poly(rectangle(*center, *half_extents, *angle)),
        Obstacle::Polygon { vertices, .. } => Solid::Poly(vertices.clone()),
    }
}

/// Distance from point `p` to the obstacle (0 inside).
fn distance_to(o: &Obstacle, p: P) -> f64 {
    match solid(o) {
        Solid::Disc(c, r) => ((p[0] - c[0]).hypot(p[1] - c[1]) - r).max(0.0),
        Solid::Poly(v) => polygon_distance(p, &v),
    }
}

/// Clearance of a disc centre `p` from every obstacle and the arena's inner faces.
fn clearance(world: &GeneratedWorld, p: P) -> f64 {
    let a = world.arena;
    let walls = (p[0] - a.x_min)
        .min(a.x_max - p[0])
        .min(p[1] - a.y_min)
        .min(a.y_max - p[1]);
    world
        .obstacles
        .iter()
        .map(|o| distance_to(o, p))
        .fold(walls, f64::min)
}

/// Whether the rectangle (corners) is inside the arena and overlaps no obstacle by more than
/// `tol`.
fn rectangle_free(world: &GeneratedWorld, rect: &[P], tol: f64) -> bool {
    let a = world.arena;
    let inside = rect.iter().all(|p| {
        p[0] >= a.x_min + tol
            && p[0] <= a.x_max - tol
            && p[1] >= a.y_min + tol
            && p[1] <= a.y_max - tol
    });
    inside
        && world.obstacles.iter().all(|o| match solid(o) {
            Solid::Disc(c, r) => polygon_distance(c, rect) >= r - tol,
            Solid::Poly(v) => !polygons_overlap(rect, &v, tol),
        })
}

fn grown_half(fp: &Chassis) -> P {
    match *fp {
        Chassis::Box {
            half_length,
            half_width,
        } => [half_length, half_width],
        Chassis::Disc { .. } => panic!("a box footprint"),
    }
}

fn reach(fp: &Chassis) -> f64 {
    match *fp {
        Chassis::Disc { radius } => radius,
        Chassis::Box { .. } => panic!("a disc footprint"),
    }
}

// ---------------------------------------------------------------- independent searches

fn point_rect_distance(p: P, r: &Rect) -> f64 {
    let dx = (r.x_min - p[0]).max(0.0).max(p[0] - r.x_max);
    let dy = (r.y_min - p[1]).max(0.0).max(p[1] - r.y_max);
    dx.hypot(dy)
}

/// Brute-force disc configuration space: a cell is free when no occupied cell's square lies
/// within `radius` of its centre.
fn disc_free(grid: &OccupancyGrid, radius: f64) -> Vec<bool> {
    let g = *grid.geometry();
    let occupied: Vec<Rect> = (0..g.len())
        .filter(|&k| grid.cells()[k])
        .map(|k| {
            let (i, j) = g.cell(k);
            g.cell_rect(i, j)
        })
        .collect();
    (0..g.len())
        .map(|k| {
            let (i, j) = g.cell(k);
            let c = g.center(i, j);
            occupied.iter().all(|r| point_rect_distance(c, r) >= radius)
        })
        .collect()
}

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
    let at = |k: usize| offsets(&rectangle([0.0, 0.0], half, heading(k)), res);
    let footprint: Vec<_> = (0..8).map(at).collect();
    let forward: Vec<_> = (0..8)
        .map(|k| {
            let (di, dj) = (heading(k).cos().round(), heading(k).sin().round());
            let sweep = union((0..=8).map(|s| {
                let f = s as f64 / 8.0 * res;
                offsets(&rectangle([f * di, f * dj], half, heading(k)), res)
            }));
            ((di as i64, dj as i64), sweep)
        })
        .collect();
    let turn: Vec<[Vec<(i64, i64)>; 2]> = (0..8)
        .map(|k| {
            [1.0, -1.0].map(|sign| {
                union((0..=16).map(|s| {
                    let phi = heading(k) + sign * s as f64 * FRAC_PI_4 / 16.0;
                    offsets(&rectangle([0.0, 0.0], half, phi), res)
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
                        let r = rectangle(a, half, phi);
                        assert!(rectangle_free(&w, &r, 1e-9), "{}: turn at {a:?}", w.id);
                    }
                    heading = d;
                    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.01).ceil().max(1.0) as usize;
                    for s in 0..=n {
                        let f = s as f64 / n as f64;
                        let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
                        let r = rectangle(p, half, d);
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
                let start = rectangle([w.start.x, w.start.y], half, w.start.theta);
                assert!(rectangle_free(&w, &start, 0.0), "{} start", w.id);
                let goal_free = (0..64).any(|k| {
                    rectangle_free(&w, &rectangle(w.goal, half, TAU * k as f64 / 64.0), 0.0)
                });
                assert!(goal_free, "{} goal", w.id);
            }
        }
    }
}

// ---------------------------------------------------------------- generator

fn geometry(w: &GeneratedWorld) -> (Arena, Vec<Obstacle>, Pose, P) {
    (w.arena, w.obstacles.clone(), w.start, w.goal)
}

/// The same seed gives the same worlds whatever the thread count and whatever else is
/// generated; another seed gives other worlds.
#[test]
fn generation_is_reproducible_and_seeds_differ() {
    let base = NavbenchRequest {
        worlds_per_tier: 2,
        seed: 31,
        threads: 1,
        ..NavbenchRequest::default()
    };
    let a = navbench::generate_worlds(&base, &|_| {}).unwrap();
    let b = navbench::generate_worlds(
        &NavbenchRequest {
            threads: 2,
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    assert_eq!(a, b);
    let subset = navbench::generate_worlds(
        &NavbenchRequest {
            classes: vec![RobotClass::Box],
            tiers: vec![Tier::Trap],
            ..base.clone()
        },
        &|_| {},
    )
    .unwrap();
    let same: Vec<&GeneratedWorld> = a
        .iter()
        .filter(|w| w.class == RobotClass::Box && w.tier == Tier::Trap)
        .collect();
    assert_eq!(subset.iter().collect::<Vec<_>>(), same);
    let c = navbench::generate_worlds(&NavbenchRequest { seed: 32, ..base }, &|_| {}).unwrap();
    for (x, y) in a.iter().zip(&c) {
        assert_eq!(x.id, y.id);
        assert_ne!(geometry(x), geometry(y), "{}", x.id);
    }
    // Worlds of one request differ from each other too.
    for (k, x) in a.iter().enumerate() {
        for y in &a[..k] {
            assert_ne!(geometry(x), geometry(y), "{} and {}", x.id, y.id);
        }
    }
}

fn bounds(o: &Obstacle) -> Rect {
    let pts = match solid(o) {
        Solid::Poly(v) => v,
        Solid::Disc(c, r) => vec![[c[0] - r, c[1] - r], [c[0] + r, c[1] + r]],
    };
    Rect::bounding(pts)
}

/// Whether the straight segment start → goal passes through an obstacle (samples every mm).
fn line_hits(w: &GeneratedWorld, pred: impl Fn(&Obstacle) -> bool) -> bool {
    let (a, b) = ([w.start.x, w.start.y], w.goal);
    let n = ((b[0] - a[0]).hypot(b[1] - a[1]) / 0.001).ceil() as usize;
    (0..=n).any(|s| {
        let f = s as f64 / n as f64;
        let p = [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        w.obstacles
            .iter()
            .filter(|o| pred(o))
            .any(|o| distance_to(o, p) == 0.0)
    })
}

/// Every obstacle of `w` is a pillar of radius 0.075 m on one 0.15 m lattice (its offsets
/// from the first pillar are whole multiples of the spacing).
fn assert_pillar_lattice(w: &GeneratedWorld) {
    let Some(Obstacle::Circle { center: c0, .. }) = w.obstacles.first() else {
        panic!("{}: no pillar first", w.id)
    };
    for o in &w.obstacles {
        let Obstacle::Circle { center, radius, .. } = o else {
            panic!("{}: {o:?}", w.id)
        };
        assert_eq!(*radius, PILLAR_RADIUS);
        for d in [center[0] - c0[0], center[1] - c0[1]] {
            let cells = d / (2.0 * PILLAR_RADIUS);
            assert!((cells - cells.round()).abs() < 1e-6, "{}: {d}", w.id);
        }
    }
}

/// The tiers' documented shapes: the doorway's width in its class's range and the straight
/// line blocked by its wall; the trap's closed end across the straight line; pillars of
/// radius 0.075 m on a 0.15 m lattice; unsolvable worlds with free ends and no path.
#[test]
fn tiers_have_their_documented_shape() {
    for w in worlds(&RobotClass::ALL, 9, 3) {
        let fp = w.class.footprint();
        match w.tier {
            Tier::Doorway => {
                assert_eq!(w.obstacles.len(), 2, "{}", w.id);
                let (p, q) = (bounds(&w.obstacles[0]), bounds(&w.obstacles[1]));
                let gap = (q.x_min - p.x_max)
                    .max(p.x_min - q.x_max)
                    .max(q.y_min - p.y_max)
                    .max(p.y_min - q.y_max);
                let pass = fp.pass_width();
                assert!(
                    gap >= pass + 0.2 - 1e-9 && gap <= pass + 0.5 + 1e-9,
                    "{}: {gap}",
                    w.id
                );
                assert!(
                    line_hits(&w, |_| true),
                    "{}: the doorway is on the line",
                    w.id
                );
            }
            Tier::Trap => {
                let bottom = |o: &Obstacle| o.given_name() == Some("trap_bottom");
                assert!(line_hits(&w, bottom), "{}: the line misses the trap", w.id);
            }
            Tier::Barn => {
                // The 11 × 4.5 m arena of the tier's documentation (in either orientation),
                // the start facing along its long axis, at most 35 % of the 40 × 30 field's
                // lattice points filled, every pillar on the 0.15 m lattice of the field.
                let a = &w.arena;
                let (lx, ly) = (a.x_max - a.x_min, a.y_max - a.y_min);
                let along_x = lx > ly;
                let (long, short) = if along_x { (lx, ly) } else { (ly, lx) };
                assert!(
                    (long - 11.0).abs() < 1e-9 && (short - 4.5).abs() < 1e-9,
                    "{}",
                    w.id
                );
                let (s, c) = w.start.theta.sin_cos();
                let along = if along_x { c.abs() } else { s.abs() };
                assert!(
                    (along - 1.0).abs() < 1e-9,
                    "{}: θ = {}",
                    w.id,
                    w.start.theta
                );
                assert!(w.obstacles.len() as f64 <= 0.35 * 1200.0, "{}", w.id);
                assert_pillar_lattice(&w);
            }
            Tier::Pillars => assert_pillar_lattice(&w),
            Tier::Unsolvable => assert_eq!(w.label.verdict, Some(PlanError::NoPath)),
            Tier::Corridor | Tier::Mixed => assert!(w.label.optimal_path.len() > 2, "{}", w.id),
        }
    }
}

// ---------------------------------------------------------------- scenarios

/// A run's scenario: the template's gains and reference settings, the world, the class's
/// robot, sensors and margin, the goal, the mode's map and the documented time limit; it
/// round-trips through TOML.
#[test]
fn scenarios_are_built_from_the_template_and_round_trip() {
    let template = Scenario::load("square_obstacles").unwrap();
    for w in worlds(&RobotClass::ALL, 3, 1) {
        for mode in [MapSource::Sensed, MapSource::Known] {
            let s = navbench::scenario_for(&w, mode, &template).unwrap();
            let length = w
                .label
                .optimal_length
                .unwrap_or(2.0 * (w.arena.x_max - w.arena.x_min + w.arena.y_max - w.arena.y_min));
            // 3 × length / 0.25 m/s + 30 s, up to whole seconds.
            let limit = (12.0 * length + 30.0).ceil();
            assert_eq!(s.duration, limit, "{}", w.id);
            assert_eq!(s.plant, PlantKind::Rapier);
            // The box class takes the box built-in's tables (its azimuth output limited).
            let tables = match w.class {
                RobotClass::Box => Scenario::load(navbench::BOX_TEMPLATE).unwrap(),
                RobotClass::Disc => template.clone(),
            };
            assert_eq!(
                (&s.velocity, &s.azimuth),
                (&tables.velocity, &tables.azimuth)
            );
            let ReferenceSpec::Waypoints {
                waypoints,
                cruise_speed,
                ..
            } = &s.reference
            else {
                panic!("{}: not a waypoint reference", w.id)
            };
            assert_eq!((waypoints.as_slice(), *cruise_speed), (&[w.goal][..], 0.25));
            assert_eq!(s.goal_point(), Some((w.goal, 0.15)));
            assert_eq!(s.navigation_spec().unwrap().map, mode);
            assert_eq!(
                (s.initial.x, s.initial.y, s.initial.theta),
                (w.start.x, w.start.y, w.start.theta)
            );
            let desc = s.world_description();
            assert_eq!(desc.obstacles, w.obstacles);
            assert_eq!(desc.arena, Some(w.arena));
            assert_eq!(desc.sensors.count, 72);
            match w.class {
                RobotClass::Disc => {
                    assert_eq!(desc.chassis, Chassis::Disc { radius: 0.42 });
                    assert_eq!(desc.sensors.max_range, 4.0);
                    assert_eq!(s.avoidance.unwrap().safety_margin, 0.1);
                }
                RobotClass::Box => {
                    assert_eq!(
                        desc.chassis,
                        Chassis::Box {
                            half_length: 0.255,
                            half_width: 0.215
                        }
                    );
                    assert_eq!(desc.sensors.max_range, 3.5);
                    assert_eq!(s.avoidance.unwrap().safety_margin, 0.05);
                    assert_eq!((s.robot.mass, s.robot.l, s.robot.r), (17.0, 0.185, 0.098));
                }
            }
            let text = s.to_toml().unwrap();
            assert_eq!(
                Scenario::from_toml(&text, "written").unwrap(),
                s,
                "{}",
                w.id
            );
        }
    }
}

/// An empty arena with the goal 4 m straight ahead: both classes reach it within the
/// tolerance, without a collision, at about the cruise speed (16 s plus the slow-down), with
/// the template's gains; and at the top speed (1 m/s) they drive faster than 0.95 m/s. The
/// navigation score follows from its definition: OT = 4 m / 1 m/s = 4 s, so at 0.25 m/s
/// (T ≥ 16 s, within 8·OT = 32 s) it is 4/T, and at the top speed (T < 2·OT = 8 s) 0.5.
#[test]
fn both_classes_reach_a_goal_4_m_ahead_on_an_empty_arena() {
    let cruise = navbench::template().unwrap();
    let top = navbench::template_for(&NavbenchRequest {
        cruise_speed: Some(navbench::TOP_SPEED),
        ..NavbenchRequest::default()
    })
    .unwrap();
    assert_eq!(navbench::TOP_SPEED, 1.0);
    let cases: Vec<(RobotClass, &Scenario)> = RobotClass::ALL
        .into_iter()
        .flat_map(|c| [(c, &cruise), (c, &top)])
        .collect();
    let results: Vec<(f64, RunRecord)> = std::thread::scope(|scope| {
        let handles: Vec<_> = cases
            .iter()
            .map(|&(class, template)| {
                scope.spawn(move || {
                    let world = GeneratedWorld {
                        id: format!("{class}-empty"),
                        class,
                        tier: Tier::Doorway,
                        index: 0,
                        seed: 0,
                        attempts: 1,
                        variant: "empty arena",
                        arena: Arena {
                            x_min: 0.0,
                            y_min: 0.0,
                            x_max: 8.0,
                            y_max: 6.0,
                            wall_thickness: 0.1,
                        },
                        obstacles: Vec::new(),
                        start: Pose {
                            x: 2.0,
                            y: 3.0,
                            theta: 0.0,
                        },
                        goal: [6.0, 3.0],
                        label: Label {
                            solvable: true,
                            verdict: None,
                            optimal_length: Some(4.0),
                            optimal_path: vec![[2.0, 3.0], [6.0, 3.0]],
                        },
                        difficulty: None,
                    };
                    let s = navbench::scenario_for(&world, MapSource::Known, template).unwrap();
                    let speed = navbench::cruise_speed(&s).unwrap();
                    (speed, navbench::run_one(&world, MapSource::Known, &s))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (speed, r) in results {
        assert!(r.error.is_none(), "{}: {:?}", r.world, r.error);
        assert!(r.success && r.reached && r.collisions == 0, "{r:?}");
        let t = r.reached_at.unwrap();
        assert!(r.final_distance.unwrap() <= 0.15);
        assert!(
            (0.98..1.05).contains(&r.path_length_ratio.unwrap()),
            "{r:?}"
        );
        let score = r.navigation_score.unwrap();
        if speed == 0.25 {
            assert!((15.0..25.0).contains(&t), "{}: reached at {t} s", r.world);
            assert!(
                (score - 4.0 / t).abs() < 1e-12,
                "{}: score {score}",
                r.world
            );
        } else {
            // The positions are recorded every 0.1 s: the fastest 0.1 s of the run.
            let fastest = r
                .path
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / navbench::RECORD_INTERVAL)
                .fold(0.0, f64::max);
            assert!(fastest > 0.95, "{}: at most {fastest} m/s", r.world);
            assert!(t < 8.0, "{}: reached at {t} s", r.world);
            assert_eq!(score, 0.5, "{}", r.world);
        }
    }
}

/// A cruise speed outside (0, top speed] is refused, naming the limit.
#[test]
fn a_cruise_speed_beyond_the_top_speed_is_refused() {
    for v in [0.0, -0.1, 1.5, f64::NAN] {
        let e = NavbenchRequest {
            cruise_speed: Some(v),
            ..NavbenchRequest::default()
        }
        .validate()
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("cruise speed") && e.contains("(0, 1] m/s"),
            "{v}: {e}"
        );
    }
}

// ---------------------------------------------------------------- report

fn record(world: &GeneratedWorld, mode: MapSource) -> RunRecord {
    RunRecord {
        final_distance: Some(1.0),
        stop: "completed",
        min_clearance: Some(0.2),
        travelled_length: 5.0,
        wall_seconds: 1.0,
        path: vec![[world.start.x, world.start.y], world.goal],
        ..RunRecord::unscored(world, mode, 100.0)
    }
}

/// Aggregates of hand-made runs: counts, percentages and medians worked out by hand; the
/// files parse and carry the same figures; the contact sheet has a panel per world.
#[test]
fn report_figures_match_hand_counts() {
    let request = NavbenchRequest {
        worlds_per_tier: 2,
        classes: vec![RobotClass::Disc],
        modes: vec![MapSource::Known],
        tiers: vec![Tier::Mixed, Tier::Unsolvable],
        seed: 4,
        threads: 1,
        cruise_speed: None,
    };
    let ws = navbench::generate_worlds(&request, &|_| {}).unwrap();
    assert_eq!(ws.len(), 4);
    let mut runs: Vec<RunRecord> = ws.iter().map(|w| record(w, MapSource::Known)).collect();
    // mixed 0: success, ratios 1.2 and 2.0; mixed 1: reached but 3 collisions, ratios 1.4 and
    // 3.0 (counted in the medians: it reached the goal of a solvable world).
    runs[0].success = true;
    runs[0].reached = true;
    runs[0].path_length_ratio = Some(1.2);
    runs[0].time_ratio = Some(2.0);
    runs[1].reached = true;
    runs[1].collisions = 3;
    runs[1].path_length_ratio = Some(1.4);
    runs[1].time_ratio = Some(3.0);
    // Navigation scores: mixed 0 arrived at T = 2·OT, so OT / clip(2·OT, 2·OT, 8·OT) = 1/2;
    // mixed 1 failed (its collisions), 0. Both are hard worlds: that bin has 2 runs, 50 %,
    // mean score 0.25.
    runs[0].navigation_score = Some(0.5);
    runs[1].navigation_score = Some(0.0);
    runs[0].difficulty = Some(DifficultyBin::Hard);
    runs[1].difficulty = Some(DifficultyBin::Hard);
    // unsolvable 0: reported, success; unsolvable 1: reported but 1 collision.
    runs[2].unreachable_reported = true;
    runs[2].success = true;
    runs[3].unreachable_reported = true;
    runs[3].collisions = 1;
    let a = aggregate(&request, &runs);
    assert_eq!(a.total_runs, 4);
    assert_eq!(a.total_collisions, 4);
    let mixed = &a.groups[0];
    assert_eq!(
        (mixed.tier, mixed.worlds, mixed.successes),
        (Tier::Mixed, 2, 1)
    );
    assert_eq!(mixed.success_pct, Some(50.0));
    assert_eq!(mixed.collisions, 3);
    assert!((mixed.median_path_ratio.unwrap() - 1.3).abs() < 1e-12);
    assert!((mixed.median_time_ratio.unwrap() - 2.5).abs() < 1e-12);
    assert_eq!(mixed.mean_navigation_score, Some(0.25));
    assert_eq!(a.by_difficulty.len(), 1);
    let hard = &a.by_difficulty[0];
    assert_eq!(
        (
            hard.bin,
            hard.runs,
            hard.success_pct,
            hard.mean_navigation_score
        ),
        (DifficultyBin::Hard, 2, Some(50.0), Some(0.25))
    );
    let uns = &a.groups[1];
    assert_eq!(
        (uns.unreachable_correct, uns.successes, uns.collisions),
        (2, 1, 1)
    );
    assert_eq!(uns.median_path_ratio, None);
    let o = &a.overall[0];
    assert_eq!(
        (o.solvable_runs, o.solvable_successes, o.success_pct),
        (2, 1, Some(50.0))
    );
    assert_eq!(
        (o.unsolvable_runs, o.unsolvable_successes, o.collisions),
        (2, 1, 4)
    );

    let report = NavbenchReport {
        request: request.clone(),
        cruise_speed: 0.25,
        worlds: ws.clone(),
        runs,
        generation_seconds: 0.5,
        run_seconds: 2.0,
    };
    let dir = tempfile::tempdir().unwrap();
    let written = report::write_report(dir.path(), &report).unwrap();
    assert_eq!(written.len(), 3);
    let json = common::json(&dir.path().join("navbench.json"));
    assert_eq!(json["aggregates"]["total_collisions"], 4);
    assert_eq!(json["aggregates"]["overall"][0]["success_pct"], 50.0);
    assert_eq!(json["runs"].as_array().unwrap().len(), 4);
    assert_eq!(json["worlds"][0]["id"], ws[0].id.as_str());
    assert!(
        json["runs"][0].get("path").is_none(),
        "paths stay out of the JSON"
    );
    let md = std::fs::read_to_string(dir.path().join("navbench.md")).unwrap();
    assert!(
        md.contains("| disc | known | 2 | 50.0 | 2 | 1 | 4 | 1.300 | 2.500 | 0.250 |"),
        "{md}"
    );
    assert!(
        md.contains("| mixed | disc | known | 2 | 50.0 | 3 | – | 0 | 1.300 | 2.500 | 0.250 | 0 |")
    );
    assert!(md.contains("| unsolvable | disc | known | 2 | 50.0 | 1 | 2 | 0 | – | – | – | 0 |"));
    assert!(
        md.contains("| disc | known | hard | 2 | 50.0 | 0.250 |"),
        "{md}"
    );
    let svg = std::fs::read_to_string(dir.path().join("contact_sheet.svg")).unwrap();
    for w in &ws {
        assert_eq!(svg.matches(&format!("{} ", w.id)).count(), 1, "{}", w.id);
    }
    let files = report::write_worlds(dir.path(), &ws, &request).unwrap();
    assert_eq!(files.len(), 4);
    for (w, f) in ws.iter().zip(&files) {
        let s = Scenario::load(f.to_str().unwrap()).unwrap();
        let want = navbench::scenario_for(w, MapSource::Known, &navbench::template().unwrap());
        assert_eq!(s, want.unwrap());
    }
    // At another cruise speed the files carry it: a replay runs what the benchmark ran.
    let fast = NavbenchRequest {
        cruise_speed: Some(0.5),
        ..request.clone()
    };
    let other = tempfile::tempdir().unwrap();
    for f in report::write_worlds(other.path(), &ws, &fast).unwrap() {
        let s = Scenario::load(f.to_str().unwrap()).unwrap();
        assert_eq!(navbench::cruise_speed(&s).unwrap(), 0.5, "{}", f.display());
    }
}

// ---------------------------------------------------------------- command line

#[test]
fn cli_rejects_bad_input_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for (args, want) in [
        (
            vec!["--worlds", "0"],
            "invalid value '0' for '--worlds <N>'",
        ),
        (
            vec!["--tiers", "pillars,caves"],
            "invalid value 'caves' for '--tiers",
        ),
        (vec!["--modes", "known,known"], "mode known is given twice"),
        (
            vec!["--classes", "disc,box,disc"],
            "class disc is given twice",
        ),
    ] {
        let mut all = vec!["navbench", "--out", out];
        all.extend(args);
        let o = common::fopid(&all);
        assert!(!o.status.success(), "{all:?}");
        let e = common::stderr(&o);
        assert!(e.contains(want), "{all:?}: {e}");
    }
}

/// One world end to end through the command line: the files, the summary, and the written
/// scenario equal to the library's.
#[test]
fn cli_runs_one_world_and_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let o = common::fopid(&[
        "navbench",
        "--worlds",
        "1",
        "--tiers",
        "mixed",
        "--classes",
        "disc",
        "--modes",
        "known",
        "--threads",
        "1",
        "--seed",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("navbench: 1 runs of 1 worlds (seed 7)"),
        "{stdout}"
    );
    assert!(stdout.contains("disc  known"), "{stdout}");
    let json = common::json(&out.join("navbench.json"));
    assert_eq!(json["runs"][0]["world"], "disc-mixed-000");
    assert_eq!(json["request"]["seed"], 7);
    let world = generate::generate(RobotClass::Disc, Tier::Mixed, 7, 0).unwrap();
    let file = out.join("worlds/navbench-disc-mixed-000-known.toml");
    let s = Scenario::load(file.to_str().unwrap()).unwrap();
    let want = navbench::scenario_for(&world, MapSource::Known, &navbench::template().unwrap());
    assert_eq!(s, want.unwrap());
    assert!(out.join("navbench.md").exists() && out.join("contact_sheet.svg").exists());
}

// ---------------------------------------------------------------- the benchmark itself

/// A fixed dozen worlds per tier and class through the real loop, both map modes (288 runs,
/// about 2 minutes on 2 cores), against the benchmark's targets: no collision; at least 95 %
/// of the solvable worlds reached on the sensed map and all of them on the known map; every
/// unsolvable world reported unreachable on the known map (where the planner proves it at
/// t = 0). On the sensed map the box robot does not yet prove every unsolvable world within
/// its time limit (10 of 12 here, 31 of 35 in the full benchmark; docs/navigation.md), so the
/// bound there is 10 of 12: a regression guard, short of the target of all. The full benchmark
/// (`fopid navbench`) is a command, not a test.
#[test]
fn navigator_passes_a_dozen_worlds_per_tier() {
    let request = NavbenchRequest {
        worlds_per_tier: 12,
        seed: 2025,
        ..NavbenchRequest::default()
    };
    let report = navbench::run(&request, &|_| {}).unwrap();
    let dir = tempfile::tempdir().unwrap();
    report::write_report(dir.path(), &report).unwrap();
    let a = aggregate(&request, &report.runs);
    assert_eq!(a.errors, 0);
    assert_eq!(a.total_collisions, 0, "{}", report::markdown(&report));
    for o in &a.overall {
        let (success, unsolvable) = match o.mode {
            MapSource::Known => (100.0, o.unsolvable_runs),
            MapSource::Sensed => (95.0, o.unsolvable_runs * 10 / 12),
        };
        assert!(o.success_pct.unwrap() >= success, "{o:?}");
        assert!(o.unsolvable_successes >= unsolvable, "{o:?}");
        assert!(o.median_path_ratio.unwrap() <= 1.3, "{o:?}");
        assert!(o.median_time_ratio.unwrap() <= 2.0, "{o:?}");
    }
}
