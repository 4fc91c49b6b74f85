//! The navigation benchmark against independent truths: the labels against a flood fill over
//! a brute-force configuration space (disc) and a breadth-first search over (cell, heading)
//! states with footprints found by brute-force polygon–square overlap (box); the optimal
//! paths sampled against the exact obstacle geometry; start and goal checked against the
//! exact geometry; the tiers' documented shapes; the report's figures counted by hand; the
//! command line end to end. A module per part of the benchmark; the worlds and the exact
//! geometry several of them use are here, and so is the benchmark itself.
//!
//! `cargo test --release -p fopid-orchestrator --test suite navbench::`. The end-to-end benchmark
//! through the navigator alone: `... --test suite navbench::navigator_passes_a_dozen_worlds_per_tier`.

mod command_line;
mod dynamic;
mod generator;
mod labels;
mod noise;
mod report_figures;
mod scenarios;

use fopid_navigation::MapSource;
use fopid_navigation::grid::point_segment_distance;
use fopid_studies::navbench::report::{self, aggregate};
use fopid_studies::navbench::{self, GeneratedWorld, Label, NavbenchRequest, RobotClass, Tier};
use rapier_world::{Chassis, Obstacle};

use crate::common::geometry::rectangle_corners;

// ---------------------------------------------------------------- worlds

/// The request of `per_tier` worlds of every tier for `classes` from `seed` (both map modes,
/// the default thread count).
fn request(classes: &[RobotClass], seed: u64, per_tier: usize) -> NavbenchRequest {
    NavbenchRequest {
        worlds_per_tier: per_tier,
        classes: classes.to_vec(),
        seed,
        ..NavbenchRequest::default()
    }
}

/// `per_tier` worlds of every tier for `classes` from `seed`.
fn worlds(classes: &[RobotClass], seed: u64, per_tier: usize) -> Vec<GeneratedWorld> {
    navbench::generate_worlds(&request(classes, seed, per_tier), &|_| {}).expect("worlds generate")
}

/// A one-thread request for the disc robot on the `mode` map: `per_tier` worlds of each of
/// `tiers` from `seed`, the default cruise speed and exact sensors.
fn disc_request(per_tier: usize, mode: MapSource, tiers: &[Tier], seed: u64) -> NavbenchRequest {
    NavbenchRequest {
        worlds_per_tier: per_tier,
        classes: vec![RobotClass::Disc],
        modes: vec![mode],
        tiers: tiers.to_vec(),
        seed,
        threads: 1,
        ..NavbenchRequest::default()
    }
}

/// The label of a hand-made solvable world whose optimal path is the segment `from` → `to`.
fn straight_label(from: P, to: P) -> Label {
    Label {
        solvable: true,
        verdict: None,
        optimal_length: Some((to[0] - from[0]).hypot(to[1] - from[1])),
        optimal_path: vec![from, to],
    }
}

/// The error `request` is refused with by its validation, as text.
fn refusal(request: NavbenchRequest) -> String {
    request
        .validate()
        .expect_err("the request is refused")
        .to_string()
}

// ---------------------------------------------------------------- exact geometry

type P = [f64; 2];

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
        } => Solid::Poly(rectangle_corners(*center, *half_extents, *angle).to_vec()),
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

// ---------------------------------------------------------------- the benchmark itself

/// A fixed dozen worlds per tier and class through the real loop, both map modes (336 runs over the 7 static tiers,
/// about 2 minutes on 2 cores), against the benchmark's targets: no collision; at least 95 %
/// of the solvable worlds reached on the sensed map and all of them on the known map; every
/// unsolvable world reported unreachable on the known map (where the planner proves it at
/// t = 0). On the sensed map the box robot proved 10 of these 12 unsolvable worlds within its
/// time limit when the bound was set (it proves all 35 of the seed-0 benchmark now;
/// docs/navigation.md), so the bound there is 10 of 12: a regression guard. The full benchmark
/// (`fopid navbench`) is a command, not a test. The `dynamic` tier is left out: its movers can
/// push a robot into a contact it did not cause, and its figures are measured by the command
/// (docs/navbench.md).
#[test]
fn navigator_passes_a_dozen_worlds_per_tier() {
    let request = NavbenchRequest {
        worlds_per_tier: 12,
        seed: 2025,
        tiers: Tier::ALL
            .into_iter()
            .filter(|&t| t != Tier::Dynamic)
            .collect(),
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
