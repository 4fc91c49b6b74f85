//! The `dynamic` tier: a few fixed obstacles of the `mixed` kinds and discs that move.
//!
//! In the canonical frame (start left, goal right), on a `mixed` course (a 7–10 × 6–9 m
//! arena times the class's scale, start and goal near the west and east walls):
//!
//! 1. **Fixed obstacles.** [`FIXED`] (2–5) circles, rotated boxes and convex polygons as the
//!    `mixed` tier draws them, the first centred on the straight start–goal line.
//! 2. **Movers.** [`MOVERS`] (1–8) discs, each of a radius drawn from [`MOVER_RADIUS`] and a
//!    speed from [`MOVER_SPEED`]; mover k moves by the k-th kind of the cycle
//!    `constant_velocity`, `waypoints`, `random_walk`:
//!    - `constant_velocity`: the speed in a uniform direction, bouncing off walls and obstacles;
//!    - `waypoints`: back and forth across the course along a segment at right angles to the
//!      course (x fixed in the canonical frame) that crosses the straight start–goal line, from
//!      one end to the other and back at the speed;
//!    - `random_walk`: a seeded walk of that maximum speed, its seed drawn from the world's
//!      stream.
//!
//!    Every mover starts inside the arena, at least [`GAP`] from the walls, from every fixed
//!    obstacle's bounding disc and from every other mover's start and `waypoints` segment, and
//!    at least [`END_CLEARANCE`] + its radius + the footprint's bounding radius (chassis +
//!    safety margin) from the start and from the goal; a `waypoints` mover's whole segment
//!    keeps the same distances. A mover that finds no place in [`PLACE_TRIES`] draws ends the
//!    list (a draft with none is drawn again).
//!
//! The label and the difficulty are those of the fixed obstacles alone: the movers move away.
use std::f64::consts::TAU;
use std::ops::{Range, RangeInclusive};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier_world::{Chassis, Motion, Obstacle};

use super::Draft;
use super::tiers::{Bounded, Course, mixed_course, mixed_obstacles};
use fopid_navigation::grid::point_segment_distance;

/// The number of fixed obstacles.
pub const FIXED: RangeInclusive<usize> = 2..=5;

/// The number of moving discs drawn (fewer when one finds no place).
pub const MOVERS: RangeInclusive<usize> = 1..=8;

/// The movers' radii, m.
pub const MOVER_RADIUS: Range<f64> = 0.1..0.25;

/// The movers' speeds, m/s (a random walk's maximum speed).
pub const MOVER_SPEED: Range<f64> = 0.2..0.8;

/// A mover's least distance from the start and the goal beyond its radius and the
/// footprint's bounding radius, m.
pub const END_CLEARANCE: f64 = 1.0;

/// A mover's least gap to the walls, the fixed obstacles' bounding discs and the other
/// movers, m.
pub const GAP: f64 = 0.05;

/// Draws of a place per mover.
pub const PLACE_TRIES: usize = 200;

/// The kinds of motion the movers cycle through, in order.
pub const KINDS: [&str; 3] = ["constant_velocity", "waypoints", "random_walk"];

/// A mover placed so far: its start centre, radius and, for `waypoints`, the segment's far end.
struct Placed {
    center: [f64; 2],
    radius: f64,
    far: Option<[f64; 2]>,
}

/// The least distance between segments a–b and c–d that are parallel (both at right angles to
/// the course) or points (a = b): the least of the four end-to-segment distances, exact for
/// parallel segments.
fn parallel_distance(a: [f64; 2], b: [f64; 2], c: [f64; 2], d: [f64; 2]) -> f64 {
    point_segment_distance(a, c, d)
        .min(point_segment_distance(b, c, d))
        .min(point_segment_distance(c, a, b))
        .min(point_segment_distance(d, a, b))
}

/// Whether a disc of `radius` swept along a–b (a = b: standing) keeps the tier's distances
/// (see the module doc) on `course` from `fixed` and `placed`; `reach` is the footprint's
/// bounding radius.
fn clear(
    (a, b): ([f64; 2], [f64; 2]),
    radius: f64,
    course: &Course,
    reach: f64,
    fixed: &[Bounded],
    placed: &[Placed],
) -> bool {
    let wall = radius + GAP;
    let inside = |p: [f64; 2]| {
        p[0] >= wall && p[0] <= course.w - wall && p[1] >= wall && p[1] <= course.h - wall
    };
    let ends = END_CLEARANCE + radius + reach;
    inside(a)
        && inside(b)
        && point_segment_distance(course.start, a, b) >= ends
        && point_segment_distance(course.goal, a, b) >= ends
        && fixed
            .iter()
            .all(|(_, c, r)| point_segment_distance(*c, a, b) >= radius + r + GAP)
        && placed.iter().all(|m| {
            let (c, d) = (m.center, m.far.unwrap_or(m.center));
            parallel_distance(a, b, c, d) >= radius + m.radius + GAP
        })
}

/// Place mover number `k` (its kind `KINDS[k % 3]`); `None` when no place is found.
fn mover(
    rng: &mut ChaCha8Rng,
    k: usize,
    course: &Course,
    reach: f64,
    fixed: &[Bounded],
    placed: &[Placed],
) -> Option<(Obstacle, Placed)> {
    let radius = rng.random_range(MOVER_RADIUS);
    let speed = rng.random_range(MOVER_SPEED);
    let (w, h, wall) = (course.w, course.h, radius + GAP);
    let (start, goal) = (course.start, course.goal);
    for _ in 0..PLACE_TRIES {
        let (center, far) = if k % 3 == 1 {
            // Across the course at x, through the straight line's height there.
            let x = rng.random_range(start[0]..goal[0]);
            let yc = start[1] + (goal[1] - start[1]) * (x - start[0]) / (goal[0] - start[0]);
            if !(yc > wall && yc < h - wall) {
                continue;
            }
            let lo = rng.random_range(wall..yc);
            let hi = rng.random_range(yc..h - wall);
            if rng.random_bool(0.5) {
                ([x, lo], Some([x, hi]))
            } else {
                ([x, hi], Some([x, lo]))
            }
        } else {
            (
                [
                    rng.random_range(wall..w - wall),
                    rng.random_range(wall..h - wall),
                ],
                None,
            )
        };
        let span = (center, far.unwrap_or(center));
        if !clear(span, radius, course, reach, fixed, placed) {
            continue;
        }
        let motion = match k % 3 {
            0 => {
                let a = rng.random_range(0.0..TAU);
                Motion::constant_velocity([speed * a.cos(), speed * a.sin()])
            }
            1 => Motion::waypoints(vec![far.expect("a waypoints mover has a far end")], speed),
            _ => Motion::random_walk(speed, rng.random::<u64>() & rapier_world::motion::MAX_SEED),
        };
        let o = Obstacle::circle(center, radius)
            .named(&format!("mover_{k}"))
            .moving(motion);
        return Some((
            o,
            Placed {
                center,
                radius,
                far,
            },
        ));
    }
    None
}

pub(super) fn dynamic(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let course = mixed_course(fp, rng);
    let n = rng.random_range(FIXED);
    let fixed = mixed_obstacles(rng, fp, &course, n, 1);
    let count = rng.random_range(MOVERS);
    let reach = fp.bounding_radius();
    let mut placed = Vec::new();
    let mut movers = Vec::new();
    for k in 0..count {
        match mover(rng, k, &course, reach, &fixed, &placed) {
            Some((o, p)) => {
                movers.push(o);
                placed.push(p);
            }
            None => break,
        }
    }
    let fixed = fixed.into_iter().map(|b| b.0).collect();
    course.draft(rng, "mixed obstacles and movers", fixed, movers)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_distance_by_hand() {
        // Two vertical segments 1 m apart, overlapping in y: 1; offset in y by 3 beyond the
        // end: the ends' distance √(1 + 1) ; a point 0.5 m off a segment's middle: 0.5.
        let d = parallel_distance([0.0, 0.0], [0.0, 2.0], [1.0, 1.0], [1.0, 3.0]);
        assert!((d - 1.0).abs() < 1e-12);
        let d = parallel_distance([0.0, 0.0], [0.0, 2.0], [1.0, 3.0], [1.0, 5.0]);
        assert!((d - 2f64.sqrt()).abs() < 1e-12);
        let p = [0.5, 1.0];
        assert!((parallel_distance(p, p, [0.0, 0.0], [0.0, 2.0]) - 0.5).abs() < 1e-12);
    }
}
