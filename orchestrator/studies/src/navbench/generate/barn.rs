//! The `barn` tier: pillar fields at the density and scale of the BARN benchmark (Perille et
//! al. 2020, "Benchmarking Metric Ground Navigation").
//!
//! In the canonical frame (start left, goal right) the arena is [`COURSE_LENGTH`] ×
//! [`FIELD_WIDTH`] m with walls on all sides. Its middle [`FIELD_COLUMNS`] columns of a
//! [`PILLAR_SPACING`] lattice (x from [`FIELD_START`]) × [`FIELD_ROWS`] rows hold the field:
//!
//! 1. **Fill.** Each lattice point is filled with probability p, p drawn from
//!    [`INITIAL_FILL`].
//! 2. **Smooth.** 2 to 4 steps of BARN's rule: a point with more than 4 filled neighbours of
//!    its 8 is filled, one with fewer than 2 is emptied, the others keep their state;
//!    neighbours beyond the long walls count as filled, those beyond the field's ends as empty.
//!    A field whose fill ends outside [`FILL_MIN`] … [`FILL_MAX`] (10 … 35 %, BARN's range) is
//!    drawn again.
//! 3. **Keep a path.** The footprint's free space is the set of lattice windows of k × k
//!    points that are all empty, k = ⌈pass width / spacing⌉ (BARN's "jackal space"). When no
//!    4-connected run of such windows joins the field's two ends, a channel is cleared along a
//!    random polyline from the start's side to the goal's (three interior vertices at random
//!    heights): every point within half the footprint's width plus a pillar radius and 5 cm of
//!    it is emptied, a lane just wide enough to drive. The planner's label then decides, as for
//!    every tier (a bend too tight to turn in is drawn again).
//! 4. **Pillars.** Every filled point becomes a cylinder of radius [`PILLAR_RADIUS`]: the
//!    field's fill is BARN's, not thinned as in the `pillars` tier.
//!
//! The start is 1 m from the west wall, the goal 1 m from the east wall, each at a random
//! height in the middle 60 % of the width: a course of about 9–10 m. The robot starts
//! **facing along the course** (+x), not towards the goal.
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier_world::{Chassis, Obstacle, Pose};

use super::{Draft, PILLAR_RADIUS, PILLAR_SPACING, arena};

/// Length of the arena along the course, m.
pub const COURSE_LENGTH: f64 = 11.0;
/// Width of the arena across the course: BARN's 30 lattice rows of 0.15 m, m.
pub const FIELD_WIDTH: f64 = FIELD_ROWS as f64 * PILLAR_SPACING;
/// Lattice rows across the course (BARN's 30).
pub const FIELD_ROWS: usize = 30;
/// Lattice columns along the course: 6 m of field.
pub const FIELD_COLUMNS: usize = 40;
/// x of the field's west edge, m (2.5 m of free lead-in).
pub const FIELD_START: f64 = 2.5;
/// Smallest fill of the smoothed field (filled lattice points / all).
pub const FILL_MIN: f64 = 0.10;
/// Largest fill of the smoothed field.
pub const FILL_MAX: f64 = 0.35;
/// The range of the initial fill p: around the smoothing rule's unstable density (≈ 0.35),
/// below which a field thins out and above which it fills up, so that the smoothed fills
/// spread over [`FILL_MIN`] … [`FILL_MAX`].
pub const INITIAL_FILL: std::ops::Range<f64> = 0.30..0.42;

/// The share of filled points of a field.
pub fn fill(cells: &[bool]) -> f64 {
    cells.iter().filter(|&&c| c).count() as f64 / cells.len() as f64
}

/// A field filled at random with p from [`INITIAL_FILL`], then smoothed 2 to 4 times.
fn field(rng: &mut ChaCha8Rng) -> Vec<bool> {
    let (nx, ny) = (FIELD_COLUMNS, FIELD_ROWS);
    let p = rng.random_range(INITIAL_FILL);
    let iterations = rng.random_range(2..=4);
    let mut cells: Vec<bool> = (0..nx * ny).map(|_| rng.random_bool(p)).collect();
    for _ in 0..iterations {
        cells = barn_smooth(&cells, nx, ny);
    }
    cells
}

/// One step of a cellular-automaton rule on an `nx × ny` grid: cell k's next state is
/// `rule(filled[k], n)`, n its filled neighbours among the 8; a neighbour beyond the grid's
/// rows (y) counts as filled when `rows_beyond_filled`, one beyond its columns as empty.
pub(super) fn automaton_step(
    filled: &[bool],
    (nx, ny): (usize, usize),
    rows_beyond_filled: bool,
    rule: impl Fn(bool, usize) -> bool,
) -> Vec<bool> {
    let at = |i: i64, j: i64| {
        if j < 0 || j >= ny as i64 {
            return rows_beyond_filled;
        }
        i >= 0 && (i as usize) < nx && filled[j as usize * nx + i as usize]
    };
    (0..nx * ny)
        .map(|k| {
            let (i, j) = ((k % nx) as i64, (k / nx) as i64);
            let n = (-1..=1)
                .flat_map(|dj| (-1..=1).map(move |di| (di, dj)))
                .filter(|&(di, dj)| (di, dj) != (0, 0) && at(i + di, j + dj))
                .count();
            rule(filled[k], n)
        })
        .collect()
}

/// One step of BARN's smoothing rule on the field (see the module doc).
pub fn barn_smooth(filled: &[bool], nx: usize, ny: usize) -> Vec<bool> {
    automaton_step(filled, (nx, ny), true, |f, n| match n {
        5.. => true,
        0 | 1 => false,
        _ => f,
    })
}

/// Whether windows of `k × k` empty lattice points join column 0 to the last column, through
/// 4-connected windows (see the module doc).
pub fn footprint_connected(filled: &[bool], nx: usize, ny: usize, k: usize) -> bool {
    if k > nx || k > ny {
        return false;
    }
    let (wx, wy) = (nx - k + 1, ny - k + 1);
    let open: Vec<bool> = (0..wx * wy)
        .map(|w| {
            let (a, b) = (w % wx, w / wx);
            (b..b + k).all(|j| (a..a + k).all(|i| !filled[j * nx + i]))
        })
        .collect();
    let mut seen = vec![false; wx * wy];
    let mut stack: Vec<usize> = (0..wy).map(|b| b * wx).filter(|&w| open[w]).collect();
    for &w in &stack {
        seen[w] = true;
    }
    while let Some(w) = stack.pop() {
        let (a, b) = (w % wx, w / wx);
        if a + 1 == wx {
            return true;
        }
        let mut push = |a: usize, b: usize| {
            let n = b * wx + a;
            if open[n] && !seen[n] {
                seen[n] = true;
                stack.push(n);
            }
        };
        if a > 0 {
            push(a - 1, b);
        }
        push(a + 1, b);
        if b > 0 {
            push(a, b - 1);
        }
        if b + 1 < wy {
            push(a, b + 1);
        }
    }
    false
}

/// A BARN-density world for the planning footprint `fp` (see the module doc).
pub(super) fn barn(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let (nx, ny) = (FIELD_COLUMNS, FIELD_ROWS);
    let mut cells = field(rng);
    while !(FILL_MIN..=FILL_MAX).contains(&fill(&cells)) {
        cells = field(rng);
    }
    let point = |i: usize, j: usize| {
        [
            FIELD_START + (i as f64 + 0.5) * PILLAR_SPACING,
            (j as f64 + 0.5) * PILLAR_SPACING,
        ]
    };
    let (w, h) = (COURSE_LENGTH, FIELD_WIDTH);
    let height = |rng: &mut ChaCha8Rng| rng.random_range(0.2 * h..0.8 * h);
    let start = [1.0, height(rng)];
    let goal = [w - 1.0, height(rng)];
    let k = (fp.pass_width() / PILLAR_SPACING).ceil() as usize;
    let mut variant = "BARN pillar field";
    if !footprint_connected(&cells, nx, ny, k) {
        variant = "BARN pillar field, channel cleared";
        let field_end = FIELD_START + nx as f64 * PILLAR_SPACING;
        let mut corners = vec![start, [FIELD_START - 0.5, start[1]]];
        for q in 1..=3 {
            let x = FIELD_START + (field_end - FIELD_START) * q as f64 / 4.0;
            corners.push([x, height(rng)]);
        }
        corners.extend([[field_end + 0.5, goal[1]], goal]);
        let clear = 0.5 * fp.pass_width() + PILLAR_RADIUS + 0.05;
        for (c, filled) in cells.iter_mut().enumerate() {
            let p = point(c % nx, c / nx);
            let near = corners
                .windows(2)
                .any(|s| fopid_navigation::grid::point_segment_distance(p, s[0], s[1]) < clear);
            if near {
                *filled = false;
            }
        }
    }
    let obstacles = (0..nx * ny)
        .filter(|&c| cells[c])
        .map(|c| Obstacle::circle(point(c % nx, c / nx), PILLAR_RADIUS))
        .collect();
    Draft {
        variant,
        arena: arena(w, h),
        obstacles,
        movers: Vec::new(),
        start: Pose {
            x: start[0],
            y: start[1],
            theta: 0.0,
        },
        goal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_smoothing_rule_is_barns() {
        // 7 × 7: a 3 × 3 block at i, j ∈ 2..=4 with its centre left empty, a lone point at
        // (6, 3) and one on the top row at (0, 6).
        let (nx, ny) = (7, 7);
        let mut f = vec![false; nx * ny];
        for j in 2..5 {
            for i in 2..5 {
                f[j * nx + i] = (i, j) != (3, 3);
            }
        }
        f[3 * nx + 6] = true;
        f[6 * nx] = true;
        let s = barn_smooth(&f, nx, ny);
        // (3, 3): 8 filled neighbours > 4: filled.
        assert!(s[3 * nx + 3]);
        // (2, 2), a corner of the block: (3, 2), (2, 3) filled, (3, 3) empty = 2: kept.
        assert!(s[2 * nx + 2]);
        // (1, 3): (2, 2), (2, 3), (2, 4) = 3: kept empty.
        assert!(!s[3 * nx + 1]);
        // (6, 3): no filled neighbour (x beyond the field's end counts empty): emptied.
        assert!(!s[3 * nx + 6]);
        // (0, 6): the 3 neighbours beyond the long wall count filled = 3: kept.
        assert!(s[6 * nx]);
        // (3, 0): 3 beyond the wall, none in the field: kept empty.
        assert!(!s[3]);
    }

    #[test]
    fn connectivity_sees_a_wall_across_and_a_gap_in_it() {
        let (nx, ny) = (10, 8);
        let mut f = vec![false; nx * ny];
        for j in 0..ny {
            f[j * nx + 5] = true;
        }
        assert!(!footprint_connected(&f, nx, ny, 1));
        // A gap of 2 points: a 2-window passes, a 3-window does not.
        f[3 * nx + 5] = false;
        f[4 * nx + 5] = false;
        assert!(footprint_connected(&f, nx, ny, 2));
        assert!(!footprint_connected(&f, nx, ny, 3));
    }

    #[test]
    fn a_drawn_world_starts_along_the_course_within_barns_fill() {
        // Every draw: the robot faces +x; at most FILL_MAX of the lattice filled; a world left
        // uncleared is connected for the footprint's windows (that is when no lane is
        // cleared). Whether a cleared world is solvable is the planner's label's to say.
        // The box class's planning footprint, whose lane is cleared in almost every draw, and
        // a 0.14 m wide one (k = 1), whose draws are mostly left as drawn.
        let mut uncleared = 0;
        for half_width in [0.265, 0.07] {
            let fp = Chassis::Box {
                half_length: 0.305,
                half_width,
            };
            let k = (fp.pass_width() / PILLAR_SPACING).ceil() as usize;
            for seed in 0..20u64 {
                let mut rng = <ChaCha8Rng as rand::SeedableRng>::seed_from_u64(seed);
                let d = barn(&fp, &mut rng);
                assert_eq!(d.start.theta, 0.0);
                let mut cells = vec![false; FIELD_COLUMNS * FIELD_ROWS];
                for o in &d.obstacles {
                    let Obstacle::Circle { center, .. } = o else {
                        panic!("pillars only")
                    };
                    let i = ((center[0] - FIELD_START) / PILLAR_SPACING).floor() as usize;
                    let j = (center[1] / PILLAR_SPACING).floor() as usize;
                    cells[j * FIELD_COLUMNS + i] = true;
                }
                assert!(fill(&cells) <= FILL_MAX, "seed {seed}");
                if d.variant == "BARN pillar field" {
                    uncleared += 1;
                    assert!(
                        footprint_connected(&cells, FIELD_COLUMNS, FIELD_ROWS, k),
                        "seed {seed}"
                    );
                }
            }
        }
        assert!(uncleared > 0, "no draw of 40 was left as drawn");
    }
}
