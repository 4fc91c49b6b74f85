//! Mapping from range rays: the sensed map against analytic ray casting in a known world, with
//! exact and with noisy ranges, and the log-odds clamp.

use std::f64::consts::{PI, TAU};

use fopid_navigation::grid::{GridGeometry, OccupancyGrid, Rect, Shape};
use fopid_navigation::{CellState, LogOdds, SensedGrid};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::{Obstacle, Pose, WorldDescription};

use super::{inside_shape, rect, square_arena};

/// Distance along the unit ray `o + t·d` to a disc, if it is hit at t > 0 (from outside).
pub(super) fn ray_circle(o: [f64; 2], d: [f64; 2], c: [f64; 2], r: f64) -> Option<f64> {
    let (fx, fy) = (o[0] - c[0], o[1] - c[1]);
    let b = fx * d[0] + fy * d[1];
    let disc = b * b - (fx * fx + fy * fy - r * r);
    (disc >= 0.0).then(|| -b - disc.sqrt()).filter(|&t| t > 0.0)
}

/// Distance to a rotated box by the slab method in the box's frame (from outside).
fn ray_box(o: [f64; 2], d: [f64; 2], c: [f64; 2], half: [f64; 2], angle: f64) -> Option<f64> {
    let (s, co) = angle.sin_cos();
    let (px, py) = (o[0] - c[0], o[1] - c[1]);
    let lo = [co * px + s * py, -s * px + co * py];
    let ld = [co * d[0] + s * d[1], -s * d[0] + co * d[1]];
    let (mut t0, mut t1) = (f64::NEG_INFINITY, f64::INFINITY);
    for a in 0..2 {
        if ld[a].abs() < 1e-15 {
            if lo[a].abs() > half[a] {
                return None;
            }
        } else {
            let (ta, tb) = ((-half[a] - lo[a]) / ld[a], (half[a] - lo[a]) / ld[a]);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
    }
    (t0 <= t1 && t0 > 0.0).then_some(t0)
}

/// One standard normal draw (Box–Muller).
pub(super) fn standard_normal(rng: &mut ChaCha8Rng) -> f64 {
    let (u1, u2): (f64, f64) = (rng.random::<f64>().max(1e-300), rng.random());
    (-2.0 * u1.ln()).sqrt() * (TAU * u2).cos()
}

/// A 6 m × 6 m arena with a circle and two boxes; rays hit those and the walls.
pub(super) fn mapping_world() -> WorldDescription {
    WorldDescription {
        arena: Some(square_arena(3.0)),
        obstacles: vec![
            Obstacle::Circle {
                name: None,
                center: [1.2, 0.7],
                radius: 0.45,
                motion: None,
            },
            Obstacle::Box {
                name: None,
                center: [-1.1, -0.9],
                half_extents: [0.6, 0.25],
                angle: 0.6,
                motion: None,
            },
            Obstacle::Box {
                name: None,
                center: [0.4, -1.8],
                half_extents: [0.3, 0.3],
                angle: 0.0,
                motion: None,
            },
        ],
        ..WorldDescription::default()
    }
}

/// The range of the ray from `o` at `heading` in `world` (its obstacles and arena faces).
pub(super) fn cast(world: &WorldDescription, o: [f64; 2], heading: f64, max_range: f64) -> f64 {
    let d = [heading.cos(), heading.sin()];
    let mut best = max_range;
    for ob in &world.obstacles {
        let t = match ob {
            Obstacle::Circle { center, radius, .. } => ray_circle(o, d, *center, *radius),
            Obstacle::Box {
                center,
                half_extents,
                angle,
                ..
            } => ray_box(o, d, *center, *half_extents, *angle),
            Obstacle::Polygon { .. } => unreachable!("not in the mapping world"),
        };
        if let Some(t) = t {
            best = best.min(t);
        }
    }
    // The arena's inner faces, from inside.
    let a = world.arena.unwrap();
    for (axis, lo, hi) in [(0, a.x_min, a.x_max), (1, a.y_min, a.y_max)] {
        if d[axis] > 0.0 {
            best = best.min((hi - o[axis]) / d[axis]);
        } else if d[axis] < 0.0 {
            best = best.min((lo - o[axis]) / d[axis]);
        }
    }
    best
}

/// Whether the cell lies entirely inside one obstacle or wall (all four corners inside a
/// convex shape): a ray can never pass through such a cell.
fn fully_inside(shapes: &[Shape], r: &Rect) -> bool {
    let cs = [
        [r.x_min, r.y_min],
        [r.x_max, r.y_min],
        [r.x_max, r.y_max],
        [r.x_min, r.y_max],
    ];
    shapes
        .iter()
        .any(|s| cs.iter().all(|&c| inside_shape(s, c)))
}

struct MapScore {
    occupied_wrong: usize,
    /// Believed occupied, more than 5σ (two cells at σ = 0.02 m) from every known-occupied cell.
    occupied_far: usize,
    free_wrong: usize,
    /// Rays that saw nothing (exact reading = max range) but read below it with noise: the
    /// sensor clamps a noisy reading to [0, max_range], so they look like hits.
    phantom: usize,
    occupied: usize,
    free: usize,
}

fn map_world(noise_std: f64) -> (MapScore, SensedGrid) {
    let world = mapping_world();
    let known = OccupancyGrid::from_world(&world, None, 0.05).unwrap();
    let mut sensed = SensedGrid::new(*known.geometry(), LogOdds::default());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let max_range = 4.0;
    let mut phantom = 0;
    let angles: Vec<f64> = (0..360).map(|k| -PI + TAU * k as f64 / 360.0).collect();
    let poses = [
        [0.0, 0.0, 0.0],
        [-2.0, 1.5, 0.3],
        [2.1, -1.0, 2.0],
        [-0.5, -2.4, -1.0],
        [1.9, 2.2, 4.0],
        [-2.3, -0.2, 1.0],
    ];
    for [x, y, theta] in poses {
        let ranges: Vec<f64> = angles
            .iter()
            .map(|a| {
                let exact = cast(&world, [x, y], theta + a, max_range);
                let z = standard_normal(&mut rng);
                // As the world's sensors: a noisy reading is clamped to [0, max_range].
                let reading = (exact + noise_std * z).clamp(0.0, max_range);
                phantom += (exact >= max_range && reading < max_range) as usize;
                reading
            })
            .collect();
        sensed.integrate_scan(Pose { x, y, theta }, &angles, &ranges, max_range);
    }
    let mut shapes: Vec<Shape> = world.obstacles.iter().map(Shape::of_obstacle).collect();
    shapes.extend(Shape::of_arena(world.arena.as_ref().unwrap()));
    let g = *known.geometry();
    let mut score = MapScore {
        occupied_wrong: 0,
        occupied_far: 0,
        phantom,
        free_wrong: 0,
        occupied: 0,
        free: 0,
    };
    for j in 0..g.ny {
        for i in 0..g.nx {
            match sensed.state(i, j) {
                CellState::Occupied => {
                    score.occupied += 1;
                    score.occupied_wrong += !known.is_occupied(i, j) as usize;
                    // Square-to-square distance of cells (di, dj) apart:
                    // res · hypot(max(0, |di| − 1), max(0, |dj| − 1)).
                    let reach = 5.0 * noise_std;
                    let w = (reach / g.resolution).ceil() as i64 + 1;
                    let near = (-w..=w).any(|dj| {
                        (-w..=w).any(|di| {
                            let (a, b) = (i as i64 + di, j as i64 + dj);
                            let gap = g.resolution
                                * ((di.abs() - 1).max(0) as f64)
                                    .hypot((dj.abs() - 1).max(0) as f64);
                            g.contains(a, b)
                                && gap <= reach
                                && known.is_occupied(a as usize, b as usize)
                        })
                    });
                    score.occupied_far += !near as usize;
                }
                CellState::Free => {
                    score.free += 1;
                    score.free_wrong += fully_inside(&shapes, &g.cell_rect(i, j)) as usize;
                }
                CellState::Unknown => {}
            }
        }
    }
    (score, sensed)
}

/// Exact rays from six poses, 360 rays each, 4 m range. A cell believed occupied was hit by a
/// ray's end point on an obstacle surface, so the obstacle overlaps it: it must be occupied in
/// the known map. A cell believed free was passed through by a ray before its end, so it holds
/// free space: it cannot lie entirely inside an obstacle. (A free-believed cell may still be
/// partly occupied: rays graze surface cells.) Both hold without exception.
#[test]
fn mapping_from_exact_rays_is_right() {
    let (score, sensed) = map_world(0.0);
    assert_eq!(score.occupied_wrong, 0);
    assert_eq!(score.free_wrong, 0);
    assert!(
        score.occupied > 300 && score.free > 5000,
        "{} {}",
        score.occupied,
        score.free
    );
    // Unknown cells plan as free: the cell behind the circle's centre was never seen.
    let g = sensed.geometry();
    let (i, j) = g.cell_of([1.2, 0.7]).unwrap();
    assert_eq!(sensed.state(i, j), CellState::Unknown);
    assert!(!sensed.occupancy().is_occupied(i, j));
}

/// The same with Gaussian range noise of σ = 0.02 m (0.4 cell). An end point now lands off the
/// surface, in front of it (a free cell believed occupied) or behind it (cells inside believed
/// free). Bounds, each with its reason:
/// - no believed-occupied cell lies more than 5σ from a known-occupied cell (a ray's error
///   exceeds 5σ with probability 6·10⁻⁷; 2160 rays), except phantom hits: rays that saw
///   nothing but whose noisy max-range reading was clamped below the range (the world's sensor
///   does the same), at most one cell each;
/// - at most 40 % of the believed-occupied cells are known free. A surface at a uniform depth
///   u·res inside its cell puts a noisy end point in the cell in front with probability
///   E[Φ(−u·res/σ)] ≈ (σ/res)·φ(0) ≈ 0.16 per ray; each such miss tends to be a cell of its
///   own while the right cells collect many hits, so by cells the share is about twice that;
///   phantom hits add to it (32 % measured with this seed, phantoms included);
/// - at most 1 % of the believed-free cells lie entirely inside an obstacle (only overshoots
///   deeper than a cell reach one, and a later hit there outweighs a pass).
#[test]
fn mapping_with_noise_stays_within_bound() {
    let (exact, _) = map_world(0.0);
    let (noisy, _) = map_world(0.02);
    println!(
        "noise 0.02 m: {} of {} occupied-believed cells known free ({} beyond 5σ, {} phantom \
         hits), {} of {} \
         free-believed cells fully inside an obstacle (exact rays: {} occupied, {} free)",
        noisy.occupied_wrong,
        noisy.occupied,
        noisy.occupied_far,
        noisy.phantom,
        noisy.free_wrong,
        noisy.free,
        exact.occupied,
        exact.free
    );
    assert!(noisy.occupied_far <= noisy.phantom);
    assert!(noisy.occupied_wrong * 10 <= noisy.occupied * 4);
    assert!(noisy.free_wrong * 100 <= noisy.free);
}

#[test]
fn log_odds_clamp() {
    let g = GridGeometry::new(rect(0.0, 0.0, 1.0, 1.0), 0.1).unwrap();
    let mut sensed = SensedGrid::new(g, LogOdds::default());
    let pose = Pose {
        x: 0.05,
        y: 0.55,
        theta: 0.0,
    };
    // A hit at 0.5 m: cells 0..4 of row 5 pass, cell 5 is hit; repeated 10 times.
    for _ in 0..10 {
        sensed.integrate_scan(pose, &[0.0], &[0.5], 4.0);
    }
    // 10 × 0.85 = 8.5 clamps to 3.5; 10 × −0.4 = −4 clamps to −3.5.
    assert_eq!(sensed.log_odds(5, 5), 3.5);
    assert_eq!(sensed.log_odds(2, 5), -3.5);
    // A reading at max range is a free ray: no cell occupied.
    let mut open = SensedGrid::new(g, LogOdds::default());
    open.integrate_scan(pose, &[0.0], &[0.6], 0.6);
    assert!((0..10).all(|i| open.state(i, 5) != CellState::Occupied));
    assert_eq!(open.state(6, 5), CellState::Free);
}
