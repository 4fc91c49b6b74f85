//! The per-tier world generators: pillar fields, corridors, doorways, traps, mixed obstacle
//! fields and unsolvable worlds, each drawn in the canonical frame (start left, goal right)
//! for a robot class's planning footprint, with the geometry helpers they share.
use std::f64::consts::{FRAC_PI_6, PI, TAU};

use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rapier_world::{Chassis, Obstacle, Pose};

use super::{Draft, PILLAR_RADIUS, PILLAR_SPACING, arena, wrap_pi};

/// An axis-aligned box wall covering `[x0, x1] × [y0, y1]`.
fn wall(name: &str, x0: f64, y0: f64, x1: f64, y1: f64) -> Obstacle {
    Obstacle::rectangle(
        [0.5 * (x0 + x1), 0.5 * (y0 + y1)],
        [0.5 * (x1 - x0).abs(), 0.5 * (y1 - y0).abs()],
        0.0,
    )
    .named(name)
}

/// The start pose at `p`, facing `goal` within ±30°.
pub(super) fn start_pose(rng: &mut ChaCha8Rng, p: [f64; 2], goal: [f64; 2]) -> Pose {
    let bearing = (goal[1] - p[1]).atan2(goal[0] - p[0]);
    Pose {
        x: p[0],
        y: p[1],
        theta: wrap_pi(bearing + rng.random_range(-FRAC_PI_6..FRAC_PI_6)),
    }
}

/// A doorway or gap width for the footprint (see the module doc), m.
fn gap_width(rng: &mut ChaCha8Rng, fp: &Chassis) -> f64 {
    fp.pass_width() + rng.random_range(0.2..0.5)
}

/// A corridor width for the footprint (see the module doc), m.
fn corridor_width(rng: &mut ChaCha8Rng, fp: &Chassis) -> f64 {
    fp.turn_diameter() + rng.random_range(0.2..0.5)
}

/// The arena scale of a class: 1 for the disc robot, smaller for a smaller turning circle.
fn scale(fp: &Chassis) -> f64 {
    (fp.turn_diameter() / 1.04).clamp(0.75, 1.0)
}

/// One step of the 4-5 rule on an `nx × ny` grid (cells outside count as empty).
pub fn smooth_4_5(filled: &[bool], nx: usize, ny: usize) -> Vec<bool> {
    super::barn::automaton_step(filled, (nx, ny), false, |f, n| n >= 5 || (f && n >= 4))
}

pub(super) fn pillars(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let s = scale(fp);
    // Pillars per coarse cell side: BARN's 0.15 m cell for the box robot (its size), 0.3 m
    // for the disc robot.
    let per = if fp.turn_diameter() > 0.95 { 2 } else { 1 };
    let coarse = per as f64 * PILLAR_SPACING;
    let (w, h) = (
        rng.random_range(8.0..10.0) * s,
        rng.random_range(6.0..8.0) * s,
    );
    let band = fp.turn_diameter() + 0.4;
    let (nx, ny) = ((w / coarse).floor() as usize, (h / coarse).floor() as usize);
    // Centre the coarse grid in the arena.
    let (ox, oy) = (
        0.5 * (w - nx as f64 * coarse),
        0.5 * (h - ny as f64 * coarse),
    );
    let centre_x = |i: usize| ox + (i as f64 + 0.5) * coarse;
    let free_band = |i: usize| {
        let x = centre_x(i);
        x < band + 0.5 * coarse || x > w - band - 0.5 * coarse
    };
    let fill = rng.random_range(0.4..0.55);
    let iterations = rng.random_range(2..=4);
    let mut cells: Vec<bool> = (0..nx * ny)
        .map(|k| !free_band(k % nx) && rng.random_bool(fill))
        .collect();
    for _ in 0..iterations {
        cells = smooth_4_5(&cells, nx, ny);
        for (k, c) in cells.iter_mut().enumerate() {
            *c &= !free_band(k % nx);
        }
    }
    // The pillar lattice: `per × per` points per filled coarse cell.
    let (lx, ly) = (nx * per, ny * per);
    let lattice: Vec<bool> = (0..lx * ly)
        .map(|k| {
            let (a, b) = (k % lx, k / lx);
            cells[(b / per) * nx + a / per]
        })
        .collect();
    let at = |a: i64, b: i64| {
        a >= 0
            && b >= 0
            && (a as usize) < lx
            && (b as usize) < ly
            && lattice[b as usize * lx + a as usize]
    };
    let mut obstacles = Vec::new();
    for b in 0..ly {
        for a in 0..lx {
            if !lattice[b * lx + a] {
                continue;
            }
            let enclosed = (-1..=1)
                .flat_map(|db| (-1..=1).map(move |da| (da, db)))
                .all(|(da, db)| at(a as i64 + da, b as i64 + db));
            if !enclosed {
                obstacles.push(Obstacle::circle(
                    [
                        ox + (a as f64 + 0.5) * PILLAR_SPACING,
                        oy + (b as f64 + 0.5) * PILLAR_SPACING,
                    ],
                    PILLAR_RADIUS,
                ));
            }
        }
    }
    let margin_y = 0.5 * fp.turn_diameter() + 0.3;
    let start = [0.5 * band, rng.random_range(margin_y..h - margin_y)];
    let goal = [w - 0.5 * band, rng.random_range(margin_y..h - margin_y)];
    Draft {
        variant: "cellular pillar field",
        arena: arena(w, h),
        obstacles,
        movers: Vec::new(),
        start: start_pose(rng, start, goal),
        goal,
    }
}

pub(super) fn corridor(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let s = scale(fp);
    let (w, h) = (
        rng.random_range(7.0..9.5) * s,
        rng.random_range(5.5..8.0) * s,
    );
    let width = corridor_width(rng, fp);
    let bends = if rng.random_bool(0.5) { 2 } else { 4 };
    let t = 0.1;
    let lo = 0.5 * width + t + 0.2;
    // The vertical legs (two bends each) at x_0 < x_1 < …: at least `step` apart and from
    // the west and east walls, the spare length spread at random.
    let step = 1.5 * width + 2.0 * t;
    let mut legs = bends / 2;
    if w - (legs + 1) as f64 * step < 0.0 {
        legs = 1;
    }
    let spare = (w - (legs + 1) as f64 * step).max(0.0);
    let mut cuts: Vec<f64> = (0..legs).map(|_| rng.random_range(0.0..spare)).collect();
    cuts.sort_by(f64::total_cmp);
    let xs: Vec<f64> = cuts
        .iter()
        .enumerate()
        .map(|(k, c)| (k + 1) as f64 * step + c)
        .collect();
    // y of each horizontal run: legs + 1 runs, consecutive runs at least `step` apart: drawn
    // from the part of [lo, h − lo] that far from the previous run (its farther end when
    // there is none).
    let mut ys = vec![rng.random_range(lo..h - lo)];
    for _ in 0..xs.len() {
        let prev = *ys.last().expect("one run");
        let below = (prev - step - lo).max(0.0);
        let above = (h - lo - (prev + step)).max(0.0);
        let y = if below + above == 0.0 {
            if prev - lo > h - lo - prev {
                lo
            } else {
                h - lo
            }
        } else {
            let u = rng.random_range(0.0..below + above);
            if u < below {
                lo + u
            } else {
                prev + step + (u - below)
            }
        };
        ys.push(y);
    }
    // The centre line from the west wall to the east wall.
    let mut line = vec![[0.0, ys[0]]];
    for (k, &x) in xs.iter().enumerate() {
        line.push([x, ys[k]]);
        line.push([x, ys[k + 1]]);
    }
    line.push([w, *ys.last().expect("one run")]);
    line.dedup();
    let mut obstacles = Vec::new();
    let half = 0.5 * width;
    for side in [1.0, -1.0] {
        // The boundary on this side: each vertex moved by half the width along the sum of
        // the side normals of its segments (exact for right angles).
        let normal = |a: [f64; 2], b: [f64; 2]| {
            let (dx, dy) = (b[0] - a[0], b[1] - a[1]);
            let n = dx.hypot(dy);
            [-dy / n * side, dx / n * side]
        };
        let n = line.len();
        let corners: Vec<[f64; 2]> = (0..n)
            .map(|k| {
                let n_in = (k > 0).then(|| normal(line[k - 1], line[k]));
                let n_out = (k + 1 < n).then(|| normal(line[k], line[k + 1]));
                let m = match (n_in, n_out) {
                    (Some(a), Some(b)) => [a[0] + b[0], a[1] + b[1]],
                    (Some(a), None) | (None, Some(a)) => a,
                    (None, None) => [0.0, 0.0],
                };
                [line[k][0] + half * m[0], line[k][1] + half * m[1]]
            })
            .collect();
        for k in 0..n - 1 {
            let (a, b) = (corners[k], corners[k + 1]);
            let o = normal(line[k], line[k + 1]);
            // The wall lies outside the boundary, t thick.
            let (x0, x1) = (a[0].min(b[0]), a[0].max(b[0]));
            let (y0, y1) = (a[1].min(b[1]), a[1].max(b[1]));
            let (x0, x1) = (x0.min(x0 + o[0] * t), x1.max(x1 + o[0] * t));
            let (y0, y1) = (y0.min(y0 + o[1] * t), y1.max(y1 + o[1] * t));
            obstacles.push(wall("corridor_wall", x0.max(0.0), y0, x1.min(w), y1));
        }
        // Outer corners: the square between the two walls' ends.
        for k in 1..n - 1 {
            let (a, b) = (normal(line[k - 1], line[k]), normal(line[k], line[k + 1]));
            let c = corners[k];
            let turn = (line[k][0] - line[k - 1][0]) * (line[k + 1][1] - line[k][1])
                - (line[k][1] - line[k - 1][1]) * (line[k + 1][0] - line[k][0]);
            // This side is outside the turn when the turn is away from it.
            if turn * side < 0.0 {
                let (dx, dy) = ((a[0] + b[0]) * t, (a[1] + b[1]) * t);
                obstacles.push(wall(
                    "corridor_wall",
                    c[0].min(c[0] + dx),
                    c[1].min(c[1] + dy),
                    c[0].max(c[0] + dx),
                    c[1].max(c[1] + dy),
                ));
            }
        }
    }
    let first = xs[0];
    let last = *xs.last().expect("one leg");
    let start = [0.5 * first, ys[0]];
    let goal = [0.5 * (last + w), *ys.last().expect("one run")];
    Draft {
        variant: if legs == 1 { "two bends" } else { "four bends" },
        arena: arena(w, h),
        obstacles,
        movers: Vec::new(),
        start: start_pose(rng, start, goal),
        goal,
    }
}

/// A wall across the arena at `x` (thickness `t`) with a doorway `[y_lo, y_hi]` (none when
/// `door` is `None`).
fn cross_wall(x: f64, t: f64, h: f64, door: Option<(f64, f64)>) -> Vec<Obstacle> {
    match door {
        None => vec![wall("wall", x - 0.5 * t, 0.0, x + 0.5 * t, h)],
        Some((lo, hi)) => vec![
            wall("wall_below_door", x - 0.5 * t, 0.0, x + 0.5 * t, lo),
            wall("wall_above_door", x - 0.5 * t, hi, x + 0.5 * t, h),
        ],
    }
}

/// Start and goal in the canonical frame: near the west and east walls, `y` in the middle
/// `spread` of the height.
fn ends(rng: &mut ChaCha8Rng, fp: &Chassis, w: f64, h: f64, spread: f64) -> ([f64; 2], [f64; 2]) {
    let x = 0.5 * fp.turn_diameter() + rng.random_range(0.3..0.8);
    let y = |rng: &mut ChaCha8Rng| h * (0.5 + spread * rng.random_range(-0.5..0.5));
    let start = [x, y(rng)];
    let goal = [
        w - 0.5 * fp.turn_diameter() - rng.random_range(0.3..0.8),
        y(rng),
    ];
    (start, goal)
}

pub(super) fn doorway(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let s = scale(fp);
    let (w, h) = (
        rng.random_range(7.0..10.0) * s,
        rng.random_range(6.0..9.0) * s,
    );
    let (start, goal) = ends(rng, fp, w, h, 0.6);
    let x = w * rng.random_range(0.4..0.6);
    let t = rng.random_range(0.1..0.3);
    let gap = gap_width(rng, fp);
    // Where the straight line crosses the wall; the doorway keeps away from it by its half
    // width plus the footprint's and 0.3 m.
    let yc = start[1] + (goal[1] - start[1]) * (x - start[0]) / (goal[0] - start[0]);
    let away = 0.5 * gap + 0.5 * fp.pass_width() + 0.3;
    let edge = 0.5 * gap + 0.2;
    let centre = (0..100)
        .map(|_| rng.random_range(edge..h - edge))
        .find(|y| (y - yc).abs() >= away)
        .unwrap_or(edge);
    Draft {
        variant: "doorway off the line",
        arena: arena(w, h),
        obstacles: cross_wall(x, t, h, Some((centre - 0.5 * gap, centre + 0.5 * gap))),
        movers: Vec::new(),
        start: start_pose(rng, start, goal),
        goal,
    }
}

pub(super) fn trap(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let s = scale(fp);
    let turn = fp.turn_diameter();
    let (w, h) = (
        rng.random_range(8.0..11.0) * s,
        rng.random_range(7.0..10.0) * s,
    );
    let (start, goal) = ends(rng, fp, w, h, 0.15);
    let inner = turn + rng.random_range(0.4..1.0);
    let depth = turn * rng.random_range(1.2..2.0);
    let t = rng.random_range(0.1..0.2);
    let open = rng
        .random_range(0.3 * w..0.45 * w)
        .max(start[0] + 0.5 * turn + 0.5);
    let bottom = open + depth;
    let yc =
        start[1] + (goal[1] - start[1]) * (0.5 * (open + bottom) - start[0]) / (goal[0] - start[0]);
    let yu = yc + rng.random_range(-0.15..0.15) * inner;
    let (y_lo, y_hi) = (yu - 0.5 * inner, yu + 0.5 * inner);
    let obstacles = vec![
        wall("trap_bottom", bottom, y_lo - t, bottom + t, y_hi + t),
        wall("trap_south_arm", open, y_lo - t, bottom, y_lo),
        wall("trap_north_arm", open, y_hi, bottom, y_hi + t),
    ];
    Draft {
        variant: "U open towards the start",
        arena: arena(w, h),
        obstacles,
        movers: Vec::new(),
        start: start_pose(rng, start, goal),
        goal,
    }
}

/// A random convex polygon: `n` points on a circle of `radius` about `center`, at angles at
/// least 0.3 rad apart (distinct points on a circle are in strictly convex position).
fn convex_polygon(rng: &mut ChaCha8Rng, center: [f64; 2], radius: f64, n: usize) -> Vec<[f64; 2]> {
    let slot = TAU / n as f64;
    let phase = rng.random_range(0.0..TAU);
    (0..n)
        .map(|k| {
            let a = phase + slot * k as f64 + rng.random_range(0.0..(slot - 0.3).max(0.0));
            [center[0] + radius * a.cos(), center[1] + radius * a.sin()]
        })
        .collect()
}

/// A random obstacle of the `mixed` tier about `center` (bounding radius at most ~0.75 m
/// times the scale) and its bounding radius.
fn mixed_obstacle(rng: &mut ChaCha8Rng, center: [f64; 2], s: f64) -> (Obstacle, f64) {
    match rng.random_range(0..3) {
        0 => {
            let r = rng.random_range(0.15..0.5) * s;
            (Obstacle::circle(center, r), r)
        }
        1 => {
            let he = [
                rng.random_range(0.1..0.6) * s,
                rng.random_range(0.1..0.4) * s,
            ];
            (
                Obstacle::rectangle(center, he, rng.random_range(0.0..PI)),
                he[0].hypot(he[1]),
            )
        }
        _ => {
            let r = rng.random_range(0.25..0.6) * s;
            let n = rng.random_range(3..=6);
            (
                Obstacle::Polygon {
                    name: None,
                    vertices: convex_polygon(rng, center, r, n),
                    motion: None,
                },
                r,
            )
        }
    }
}

/// The arena, start and goal of a `mixed` (or `dynamic`) world in the canonical frame, and
/// the class's arena scale.
pub(super) struct Course {
    /// The arena scale ([`scale`]).
    pub s: f64,
    /// Arena width (x), m.
    pub w: f64,
    /// Arena height (y), m.
    pub h: f64,
    /// The start position.
    pub start: [f64; 2],
    /// The goal.
    pub goal: [f64; 2],
}

impl Course {
    /// The draft of this course with `obstacles` and `movers`: its arena, a start pose facing
    /// roughly the goal ([`start_pose`]), and its goal.
    pub(super) fn draft(
        self,
        rng: &mut ChaCha8Rng,
        variant: &'static str,
        obstacles: Vec<Obstacle>,
        movers: Vec<Obstacle>,
    ) -> Draft {
        Draft {
            variant,
            arena: arena(self.w, self.h),
            obstacles,
            movers,
            start: start_pose(rng, self.start, self.goal),
            goal: self.goal,
        }
    }
}

/// A `mixed` course: a 7–10 × 6–9 m arena times the class's scale, start and goal near the
/// west and east walls in the middle 60 % of the height.
pub(super) fn mixed_course(fp: &Chassis, rng: &mut ChaCha8Rng) -> Course {
    let s = scale(fp);
    let (w, h) = (
        rng.random_range(7.0..10.0) * s,
        rng.random_range(6.0..9.0) * s,
    );
    let (start, goal) = ends(rng, fp, w, h, 0.6);
    Course {
        s,
        w,
        h,
        start,
        goal,
    }
}

/// A fixed obstacle with its bounding disc: the obstacle, the disc's centre and radius.
pub(super) type Bounded = (Obstacle, [f64; 2], f64);

/// Up to `n` obstacles of the `mixed` kinds ([`mixed_obstacle`]) on `course`, the first
/// `on_line` of them centred on the straight start–goal line (35–65 % of the way), each
/// inside the arena and its bounding disc at least half the footprint's turning diameter +
/// 0.3 m from the start and the goal (500 tries in all).
pub(super) fn mixed_obstacles(
    rng: &mut ChaCha8Rng,
    fp: &Chassis,
    course: &Course,
    n: usize,
    on_line: usize,
) -> Vec<Bounded> {
    let Course {
        s,
        w,
        h,
        start,
        goal,
    } = *course;
    let keep_out = 0.5 * fp.turn_diameter() + 0.3;
    let mut obstacles = Vec::new();
    let mut tries = 0;
    while obstacles.len() < n && tries < 500 {
        tries += 1;
        let center = if obstacles.len() < on_line {
            let f = rng.random_range(0.35..0.65);
            [
                start[0] + f * (goal[0] - start[0]),
                start[1] + f * (goal[1] - start[1]),
            ]
        } else {
            [rng.random_range(0.0..w), rng.random_range(0.0..h)]
        };
        let (o, r) = mixed_obstacle(rng, center, s);
        let clear = |p: [f64; 2]| (center[0] - p[0]).hypot(center[1] - p[1]) >= r + keep_out;
        let inside = center[0] - r > 0.05
            && center[0] + r < w - 0.05
            && center[1] - r > 0.05
            && center[1] + r < h - 0.05;
        if clear(start) && clear(goal) && inside {
            obstacles.push((o, center, r));
        }
    }
    obstacles
}

pub(super) fn mixed(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let course = mixed_course(fp, rng);
    let n = rng.random_range(8..=14);
    let on_line = rng.random_range(1..=2);
    let obstacles = mixed_obstacles(rng, fp, &course, n, on_line)
        .into_iter()
        .map(|b| b.0)
        .collect();
    course.draft(rng, "circles, boxes, polygons", obstacles, Vec::new())
}

pub(super) fn unsolvable(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let s = scale(fp);
    let turn = fp.turn_diameter();
    let (w, h) = (
        rng.random_range(7.0..10.0) * s,
        rng.random_range(6.0..9.0) * s,
    );
    let (start, mut goal) = ends(rng, fp, w, h, 0.6);
    let t = rng.random_range(0.1..0.25);
    let x = w * rng.random_range(0.4..0.6);
    let (variant, obstacles) = match rng.random_range(0..4) {
        0 => {
            // A closed room in the east half; the goal inside it, clear of its walls.
            let (hx, hy) = (
                0.5 * turn + rng.random_range(0.3..1.0),
                0.5 * turn + rng.random_range(0.3..1.0),
            );
            let c = [
                rng.random_range(0.6 * w..(w - hx - t - 0.1).max(0.6 * w + 0.01)),
                rng.random_range(hy + t + 0.1..h - hy - t - 0.1),
            ];
            let (room_x, room_y) = (hx - 0.5 * turn - 0.05, hy - 0.5 * turn - 0.05);
            goal = [
                c[0] + rng.random_range(-room_x..room_x),
                c[1] + rng.random_range(-room_y..room_y),
            ];
            let (x0, x1, y0, y1) = (c[0] - hx, c[0] + hx, c[1] - hy, c[1] + hy);
            (
                "walled-in goal",
                vec![
                    wall("room_south", x0 - t, y0 - t, x1 + t, y0),
                    wall("room_north", x0 - t, y1, x1 + t, y1 + t),
                    wall("room_west", x0 - t, y0, x0, y1),
                    wall("room_east", x1, y0, x1 + t, y1),
                ],
            )
        }
        1 => ("wall fully across", cross_wall(x, t, h, None)),
        2 => {
            let gap = fp.pass_width() * rng.random_range(0.3..0.75);
            let centre = rng.random_range(0.2 * h..0.8 * h);
            (
                "doorway narrower than the footprint",
                cross_wall(x, t, h, Some((centre - 0.5 * gap, centre + 0.5 * gap))),
            )
        }
        _ => {
            // Pillars on a circle in the east half, the goal at its centre, the gaps between
            // neighbours (chord less two radii) at most 0.6 of the footprint's width.
            let r = rng.random_range(0.1..0.2) * s;
            let ring = 0.5 * turn + rng.random_range(0.3..0.8);
            let max_gap = 0.6 * fp.pass_width();
            let n = (PI / ((max_gap + 2.0 * r) / (2.0 * ring)).min(1.0).asin()).ceil() as usize;
            let phase = rng.random_range(0.0..TAU);
            let reach = ring + r + 0.1;
            goal = [
                rng.random_range(0.6 * w..(w - reach).max(0.6 * w + 0.01)),
                rng.random_range(reach..h - reach),
            ];
            (
                "goal ringed by pillars",
                (0..n)
                    .map(|k| {
                        let a = phase + TAU * k as f64 / n as f64;
                        Obstacle::circle([goal[0] + ring * a.cos(), goal[1] + ring * a.sin()], r)
                    })
                    .collect(),
            )
        }
    };
    Draft {
        variant,
        arena: arena(w, h),
        obstacles,
        movers: Vec::new(),
        start: start_pose(rng, start, goal),
        goal,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 4-5 rule on hand-made patterns: a lone cell dies, a 3 × 3 block keeps its corners
    /// (3 neighbours: die) … worked out cell by cell.
    #[test]
    fn four_five_rule_by_hand() {
        // 5 × 5, a full 3 × 3 block in the middle.
        let mut g = vec![false; 25];
        for j in 1..4 {
            for i in 1..4 {
                g[j * 5 + i] = true;
            }
        }
        let next = smooth_4_5(&g, 5, 5);
        // Corners of the block have 3 filled neighbours: emptied. Edge middles have 5: kept.
        // The centre has 8: kept. Cells outside next to an edge middle have 3: stay empty.
        let mut want = vec![false; 25];
        for (i, j) in [(2, 1), (1, 2), (2, 2), (3, 2), (2, 3)] {
            want[j * 5 + i] = true;
        }
        assert_eq!(next, want);
        // An empty cell with 5 filled neighbours fills.
        let mut g = vec![false; 9];
        for k in [0, 1, 2, 3, 5] {
            g[k] = true;
        }
        assert!(smooth_4_5(&g, 3, 3)[4]);
        // ... and with 4 it stays empty, while a filled one with 4 stays filled.
        g[5] = false;
        assert!(!smooth_4_5(&g, 3, 3)[4]);
        g[4] = true;
        assert!(smooth_4_5(&g, 3, 3)[4]);
    }
}
