//! Grid geometry: the cells a segment crosses against dense sampling, the known map's
//! rasterisation of each obstacle kind against point sampling, and the point–segment distance
//! against hand-worked cases.

use fopid_navigation::grid::{GridGeometry, OccupancyGrid, Rect, Shape, point_segment_distance};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::{Arena, Obstacle, WorldDescription};

use super::{inside_shape, rect};
use crate::common::geometry::point_rect_distance;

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
            motion: None,
        },
        Obstacle::Box {
            name: None,
            center: [-0.52, 0.41],
            half_extents: [0.61, 0.23],
            angle: 0.47,
            motion: None,
        },
        Obstacle::Box {
            name: None,
            center: [0.9, 1.1],
            half_extents: [0.3, 0.3],
            angle: 0.0,
            motion: None,
        },
        Obstacle::Polygon {
            name: None,
            vertices: vec![[1.0, -1.2], [1.9, -0.4], [1.5, 0.7], [0.6, 0.1]],
            motion: None,
        },
        Obstacle::Polygon {
            name: None,
            vertices: vec![[-1.0, -1.9], [-1.8, -0.5], [-0.3, -1.1]],
            motion: None,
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
