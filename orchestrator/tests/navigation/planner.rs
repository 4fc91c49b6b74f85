//! Planner optimality: the distance transform and the disc's configuration space against brute
//! force, and both planners' A* against a brute-force Dijkstra.

use std::cmp::Reverse;
use std::collections::BinaryHeap;
use std::f64::consts::SQRT_2;

use fopid_navigation::grid::{GridGeometry, OccupancyGrid};
use fopid_navigation::planner::{BoxPlanner, ClearanceCost, MOVES, PlanError, distance_transform};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::Pose;

use super::{DiscCase, at_centres, occupied_cells, random_grid};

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
        let case = DiscCase::random(&mut rng, (30, 0.05, 0.02 + 0.01 * trial as f64), 0.02..0.4);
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
        let case = DiscCase::random_with_cost(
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
