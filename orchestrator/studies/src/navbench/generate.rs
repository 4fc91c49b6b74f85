//! Seeded worlds for the navigation benchmark, in tiers, each labelled by the planner.
//!
//! A world is drawn for one robot class ([`RobotClass`]): its gaps, doorways and corridors
//! come from ranges that the class's planner footprint (chassis grown by its safety margin)
//! can pass with a little room but not with ease:
//!
//! | what | range |
//! |---|---|
//! | doorway, gap between structures | `pass + 0.2` to `pass + 0.5` m, `pass` the footprint's width |
//! | corridor (the robot turns inside) | `turn + 0.2` to `turn + 0.5` m, `turn` the footprint's turning diameter |
//!
//! (disc: pass = turn = 1.04 m; box: pass = 0.53 m, turn = 0.81 m). Every world is built in a
//! frame with the start on the left and the goal on the right, then mapped by one of the
//! rectangle's symmetries (mirror in x, in y, swap of the axes), drawn with the rest.
//!
//! Tiers ([`Tier`]):
//! - `pillars`: a pillar field grown by cellular automata as the BARN benchmark does: a coarse
//!   grid is filled at random, smoothed by the 4-5 rule (a cell is filled next if at least 5
//!   of its 8 neighbours are, or if it is filled and at least 4 are), and every filled coarse
//!   cell becomes pillars of radius 0.075 m on a 0.15 m lattice (one per cell for the box
//!   robot, BARN's scale; 2 × 2 per 0.3 m cell for the disc robot, twice as large). Bands at the
//!   start and goal ends stay free. Lattice points enclosed on all 8 sides are left out: the
//!   ring of touching pillars around them already seals them off.
//! - `corridor`: a corridor of box walls with 2 or 4 right-angle bends from wall to wall.
//! - `doorway`: a wall across the arena with a doorway away from the straight line.
//! - `trap`: a U of box walls across the straight line, open towards the start and closed
//!   towards the goal: driving straight at the goal leads into its pocket.
//! - `mixed`: circles, rotated boxes and convex polygons, one or two of them on the straight
//!   line.
//! - `unsolvable`: a goal walled in by a closed room, a wall fully across, a wall whose
//!   doorway is narrower than the footprint, or a goal ringed by pillars with too narrow gaps.
//!
//! Labels ([`label`]): the true map ([`OccupancyGrid::from_world`], resolution
//! [`LABEL_RESOLUTION`]) and the class's planner ([`DiscPlanner`] for radius + margin,
//! [`BoxPlanner`] for half-extents + margin with [`HEADING_BINS`] heading bins from the start
//! heading), without the clearance preference, so the optimal path is the shortest one on the
//! grid; its smoothed length is the world's optimal length. A solvable tier keeps drawing
//! until the world is solvable and not solved by a straight line (the smoothed path has a
//! bend); `unsolvable` until the planner finds start and goal free but unconnected. At most
//! [`MAX_ATTEMPTS`] draws per world.
//!
//! Reproducible: world `index` of a (class, tier) draws from its own ChaCha8 stream of the
//! seed, so it does not depend on which other worlds, tiers or classes are generated.
use std::f64::consts::{FRAC_PI_6, PI, TAU};
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::{Arena, Chassis, Obstacle, Pose, WorldDescription};
use serde::Serialize;

use super::{RobotClass, Tier};
use fopid_navigation::grid::{DEFAULT_RESOLUTION, GridError, OccupancyGrid};
use fopid_navigation::planner::{BoxPlanner, BoxShape, ClearanceCost, DiscPlanner, PlanError};
use fopid_navigation::planning_margin;

/// Cell size of the labelling map, m.
pub const LABEL_RESOLUTION: f64 = DEFAULT_RESOLUTION;

/// Heading bins of the box robot's labelling planner.
pub const HEADING_BINS: usize = 8;

/// Draws per world before generation gives up.
pub const MAX_ATTEMPTS: usize = 300;

/// Radius of a pillar of the `pillars` tier, m (BARN's).
pub const PILLAR_RADIUS: f64 = 0.075;

/// Spacing of the pillar lattice, m: touching pillars.
pub const PILLAR_SPACING: f64 = 2.0 * PILLAR_RADIUS;

/// Thickness of the arena walls, m.
const ARENA_WALL: f64 = 0.1;

/// What the planner says about a world on its true map.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Label {
    /// A path exists for the footprint.
    pub solvable: bool,
    /// The planner's verdict when it does not (`None` when solvable).
    #[serde(serialize_with = "serialize_verdict")]
    pub verdict: Option<PlanError>,
    /// The smoothed shortest path's length, m (solvable worlds only).
    pub optimal_length: Option<f64>,
    /// The smoothed shortest path, start first (empty when unsolvable).
    pub optimal_path: Vec<[f64; 2]>,
}

fn serialize_verdict<S: serde::Serializer>(v: &Option<PlanError>, s: S) -> Result<S::Ok, S::Error> {
    match v {
        Some(e) => s.serialize_some(&e.to_string()),
        None => s.serialize_none(),
    }
}

/// One generated world: geometry, start and goal, and its label.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct GeneratedWorld {
    /// `CLASS-TIER-INDEX`, e.g. `disc-pillars-003`.
    pub id: String,
    /// The robot class it is sized for.
    pub class: RobotClass,
    /// Its tier.
    pub tier: Tier,
    /// Its index within (class, tier).
    pub index: usize,
    /// The benchmark seed it was drawn from.
    pub seed: u64,
    /// The draws it took (the last one kept).
    pub attempts: usize,
    /// Which kind of world of the tier (e.g. `walled-in goal`).
    pub variant: &'static str,
    /// The walls.
    pub arena: Arena,
    /// The obstacles.
    pub obstacles: Vec<Obstacle>,
    /// The robot's start pose.
    pub start: Pose,
    /// The goal position, m.
    pub goal: [f64; 2],
    /// The planner's label.
    pub label: Label,
}

impl GeneratedWorld {
    /// The world as the rapier plant and the map see it, with the class's robot at the start.
    pub fn description(&self) -> WorldDescription {
        WorldDescription {
            arena: Some(self.arena),
            obstacles: self.obstacles.clone(),
            robot: self.class.robot(),
            chassis: self.class.chassis(),
            sensors: self.class.sensors(),
            start: self.start,
            ..WorldDescription::default()
        }
    }

    /// Straight-line distance from start to goal, m.
    pub fn straight_distance(&self) -> f64 {
        (self.goal[0] - self.start.x).hypot(self.goal[1] - self.start.y)
    }
}

/// Why a world could not be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// No draw was labelled as the tier demands within [`MAX_ATTEMPTS`].
    #[error(
        "no {tier} world {index} for the {class} robot in {attempts} draws (seed {seed}); the \
         last draw: {last}"
    )]
    Exhausted {
        /// The robot class.
        class: RobotClass,
        /// The tier.
        tier: Tier,
        /// The world's index.
        index: usize,
        /// The seed.
        seed: u64,
        /// Draws made.
        attempts: usize,
        /// Why the last draw was rejected.
        last: String,
    },
    /// The map of a draw could not be built.
    #[error("the map of {id} cannot be built: {source}")]
    Grid {
        /// The world's id.
        id: String,
        /// The grid's error.
        #[source]
        source: GridError,
    },
}

/// The label of a world for `class` (see the module doc).
pub fn label(
    class: RobotClass,
    arena: &Arena,
    obstacles: &[Obstacle],
    start: Pose,
    goal: [f64; 2],
) -> Result<Label, GridError> {
    let desc = WorldDescription {
        arena: Some(*arena),
        obstacles: obstacles.to_vec(),
        ..WorldDescription::default()
    };
    let grid = OccupancyGrid::from_world(&desc, None, LABEL_RESOLUTION)?;
    let shortest = ClearanceCost {
        weight: 0.0,
        preferred: 0.0,
    };
    let margin = planning_margin(class.safety_margin(), LABEL_RESOLUTION);
    let result = match class.chassis() {
        Chassis::Disc { radius } => {
            let planner = DiscPlanner::new(&grid, radius, margin, shortest);
            planner
                .plan([start.x, start.y], goal)
                .map(|p| planner.smooth(&p))
        }
        Chassis::Box {
            half_length,
            half_width,
        } => {
            let shape = BoxShape::new(
                LABEL_RESOLUTION,
                half_length,
                half_width,
                margin,
                HEADING_BINS,
            );
            let planner = BoxPlanner::with_shape(&grid, Arc::new(shape), shortest);
            planner.plan(start, goal).map(|p| planner.smooth(&p))
        }
    };
    Ok(match result {
        Ok(path) => Label {
            solvable: true,
            verdict: None,
            optimal_length: Some(path.length),
            optimal_path: path.points,
        },
        Err(e) => Label {
            solvable: false,
            verdict: Some(e),
            optimal_length: None,
            optimal_path: Vec::new(),
        },
    })
}

/// The random stream of world `index` of (class, tier).
fn stream(class: RobotClass, tier: Tier, index: usize) -> u64 {
    ((class as u64) << 56) | ((tier as u64) << 48) | index as u64
}

/// World `index` of `tier` for `class` from `seed` (see the module doc).
pub fn generate(
    class: RobotClass,
    tier: Tier,
    seed: u64,
    index: usize,
) -> Result<GeneratedWorld, GenerateError> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(stream(class, tier, index));
    let id = format!("{}-{}-{index:03}", class.name(), tier.name());
    let fp = class.footprint();
    let mut last = String::new();
    for attempt in 1..=MAX_ATTEMPTS {
        let draft = draw(tier, &fp, &mut rng).transformed(Symmetry::draw(&mut rng));
        let label = label(
            class,
            &draft.arena,
            &draft.obstacles,
            draft.start,
            draft.goal,
        )
        .map_err(|source| GenerateError::Grid {
            id: id.clone(),
            source,
        })?;
        let accepted = if tier.solvable() {
            match &label.verdict {
                Some(e) => Err(format!("unsolvable ({e})")),
                None if label.optimal_path.len() <= 2 => {
                    Err("solved by a straight line".to_owned())
                }
                None => Ok(()),
            }
        } else {
            match &label.verdict {
                Some(PlanError::NoPath) => Ok(()),
                Some(e) => Err(format!("rejected by the planner ({e})")),
                None => Err("solvable".to_owned()),
            }
        };
        match accepted {
            Ok(()) => {
                return Ok(GeneratedWorld {
                    id,
                    class,
                    tier,
                    index,
                    seed,
                    attempts: attempt,
                    variant: draft.variant,
                    arena: draft.arena,
                    obstacles: draft.obstacles,
                    start: draft.start,
                    goal: draft.goal,
                    label,
                });
            }
            Err(why) => last = format!("{} {why}", draft.variant),
        }
    }
    Err(GenerateError::Exhausted {
        class,
        tier,
        index,
        seed,
        attempts: MAX_ATTEMPTS,
        last,
    })
}

/// A world before labelling, in the canonical frame (start left, goal right).
#[derive(Debug, Clone)]
struct Draft {
    variant: &'static str,
    arena: Arena,
    obstacles: Vec<Obstacle>,
    start: Pose,
    goal: [f64; 2],
}

/// A symmetry of the arena rectangle: mirror x, mirror y, then swap the axes.
#[derive(Debug, Clone, Copy)]
struct Symmetry {
    flip_x: bool,
    flip_y: bool,
    swap: bool,
}

impl Symmetry {
    fn draw(rng: &mut ChaCha8Rng) -> Self {
        Symmetry {
            flip_x: rng.random_bool(0.5),
            flip_y: rng.random_bool(0.5),
            swap: rng.random_bool(0.5),
        }
    }

    /// The image of point `p` in an arena `[0, w] × [0, h]`.
    fn point(&self, p: [f64; 2], w: f64, h: f64) -> [f64; 2] {
        let x = if self.flip_x { w - p[0] } else { p[0] };
        let y = if self.flip_y { h - p[1] } else { p[1] };
        if self.swap { [y, x] } else { [x, y] }
    }

    /// The image of a direction (angle, rad).
    fn angle(&self, a: f64) -> f64 {
        let (s, c) = a.sin_cos();
        let (x, y) = (
            if self.flip_x { -c } else { c },
            if self.flip_y { -s } else { s },
        );
        let (x, y) = if self.swap { (y, x) } else { (x, y) };
        y.atan2(x).rem_euclid(TAU)
    }
}

impl Draft {
    fn transformed(self, t: Symmetry) -> Draft {
        let (w, h) = (self.arena.x_max, self.arena.y_max);
        let arena = if t.swap { arena(h, w) } else { arena(w, h) };
        let obstacles = self
            .obstacles
            .into_iter()
            .map(|o| match o {
                Obstacle::Circle {
                    name,
                    center,
                    radius,
                } => Obstacle::Circle {
                    name,
                    center: t.point(center, w, h),
                    radius,
                },
                Obstacle::Box {
                    name,
                    center,
                    half_extents,
                    angle,
                } => Obstacle::Box {
                    name,
                    center: t.point(center, w, h),
                    half_extents,
                    angle: normal_box_angle(t.angle(angle)),
                },
                Obstacle::Polygon { name, vertices } => Obstacle::Polygon {
                    name,
                    vertices: vertices.into_iter().map(|v| t.point(v, w, h)).collect(),
                },
            })
            .collect();
        let start = t.point([self.start.x, self.start.y], w, h);
        Draft {
            variant: self.variant,
            arena,
            obstacles,
            start: Pose {
                x: start[0],
                y: start[1],
                theta: wrap_pi(t.angle(self.start.theta)),
            },
            goal: t.point(self.goal, w, h),
        }
    }
}

/// A box's angle in [0, π) (a rectangle is symmetric under a half turn); exactly 0 for an
/// axis-aligned box whose image is axis-aligned along x.
fn normal_box_angle(a: f64) -> f64 {
    let a = a.rem_euclid(PI);
    if a.abs() < 1e-12 || (PI - a).abs() < 1e-12 {
        0.0
    } else if (a - 0.5 * PI).abs() < 1e-12 {
        0.5 * PI
    } else {
        a
    }
}

/// An angle wrapped to (−π, π].
fn wrap_pi(a: f64) -> f64 {
    fopid_robot::reference::wrap_angle(a)
}

fn arena(w: f64, h: f64) -> Arena {
    Arena {
        x_min: 0.0,
        y_min: 0.0,
        x_max: w,
        y_max: h,
        wall_thickness: ARENA_WALL,
    }
}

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
fn start_pose(rng: &mut ChaCha8Rng, p: [f64; 2], goal: [f64; 2]) -> Pose {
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

fn draw(tier: Tier, fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    match tier {
        Tier::Pillars => pillars(fp, rng),
        Tier::Corridor => corridor(fp, rng),
        Tier::Doorway => doorway(fp, rng),
        Tier::Trap => trap(fp, rng),
        Tier::Mixed => mixed(fp, rng),
        Tier::Unsolvable => unsolvable(fp, rng),
    }
}

/// One step of the 4-5 rule on an `nx × ny` grid (cells outside count as empty).
pub fn smooth_4_5(filled: &[bool], nx: usize, ny: usize) -> Vec<bool> {
    let at = |i: i64, j: i64| {
        i >= 0
            && j >= 0
            && (i as usize) < nx
            && (j as usize) < ny
            && filled[j as usize * nx + i as usize]
    };
    (0..nx * ny)
        .map(|k| {
            let (i, j) = ((k % nx) as i64, (k / nx) as i64);
            let n = (-1..=1)
                .flat_map(|dj| (-1..=1).map(move |di| (di, dj)))
                .filter(|&(di, dj)| (di, dj) != (0, 0) && at(i + di, j + dj))
                .count();
            n >= 5 || (filled[k] && n >= 4)
        })
        .collect()
}

fn pillars(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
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
        start: start_pose(rng, start, goal),
        goal,
    }
}

fn corridor(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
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

fn doorway(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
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
        start: start_pose(rng, start, goal),
        goal,
    }
}

fn trap(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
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
                },
                r,
            )
        }
    }
}

fn mixed(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    let s = scale(fp);
    let (w, h) = (
        rng.random_range(7.0..10.0) * s,
        rng.random_range(6.0..9.0) * s,
    );
    let (start, goal) = ends(rng, fp, w, h, 0.6);
    let keep_out = 0.5 * fp.turn_diameter() + 0.3;
    let n = rng.random_range(8..=14);
    let on_line = rng.random_range(1..=2);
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
            obstacles.push(o);
        }
    }
    Draft {
        variant: "circles, boxes, polygons",
        arena: arena(w, h),
        obstacles,
        start: start_pose(rng, start, goal),
        goal,
    }
}

fn unsolvable(fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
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

    #[test]
    fn symmetries_map_the_arena_onto_itself_and_keep_distances() {
        let (w, h) = (8.0, 5.0);
        for bits in 0..8 {
            let t = Symmetry {
                flip_x: bits & 1 != 0,
                flip_y: bits & 2 != 0,
                swap: bits & 4 != 0,
            };
            let (w2, h2) = if t.swap { (h, w) } else { (w, h) };
            for p in [[0.0, 0.0], [8.0, 5.0], [1.0, 4.0]] {
                let q = t.point(p, w, h);
                assert!(
                    q[0] >= 0.0 && q[0] <= w2 && q[1] >= 0.0 && q[1] <= h2,
                    "{q:?}"
                );
            }
            let (a, b) = ([1.0, 2.0], [4.0, 3.5]);
            let (qa, qb) = (t.point(a, w, h), t.point(b, w, h));
            let d = |p: [f64; 2], q: [f64; 2]| (p[0] - q[0]).hypot(p[1] - q[1]);
            assert!((d(a, b) - d(qa, qb)).abs() < 1e-12);
            // A direction maps like the difference of two points.
            let dir = (b[1] - a[1]).atan2(b[0] - a[0]);
            let mapped = (qb[1] - qa[1]).atan2(qb[0] - qa[0]);
            assert!(wrap_pi(t.angle(dir) - mapped).abs() < 1e-12);
        }
    }
}
