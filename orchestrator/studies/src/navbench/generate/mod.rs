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
//! - `barn`: BARN-density pillar fields at full scale, the robot starting along the course
//!   ([`barn`]).
//! - `dynamic`: a few `mixed` obstacles, one on the straight line, and 1–8 moving discs
//!   ([`dynamic`]); the label is the fixed obstacles' (the movers move away).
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
pub mod barn;
pub mod dynamic;
mod tiers;

use std::f64::consts::{PI, TAU};
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::{Arena, Chassis, Motion, Obstacle, Pose, WorldDescription};
use serde::Serialize;

use super::difficulty::{Difficulty, difficulty};
use super::{RobotClass, Tier};
use fopid_navigation::grid::{DEFAULT_RESOLUTION, GridError, OccupancyGrid};
use fopid_navigation::planner::{BoxPlanner, BoxShape, ClearanceCost, DiscPlanner, PlanError};
use fopid_navigation::planning_margin;
pub use tiers::smooth_4_5;

/// One world draft of `tier` for the footprint `fp`, from the world's stream `rng`.
fn draw(tier: Tier, fp: &Chassis, rng: &mut ChaCha8Rng) -> Draft {
    match tier {
        Tier::Pillars => tiers::pillars(fp, rng),
        Tier::Corridor => tiers::corridor(fp, rng),
        Tier::Doorway => tiers::doorway(fp, rng),
        Tier::Trap => tiers::trap(fp, rng),
        Tier::Mixed => tiers::mixed(fp, rng),
        Tier::Unsolvable => tiers::unsolvable(fp, rng),
        Tier::Barn => barn::barn(fp, rng),
        Tier::Dynamic => dynamic::dynamic(fp, rng),
    }
}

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
    /// The fixed obstacles (the ones the label is computed on).
    pub obstacles: Vec<Obstacle>,
    /// The moving obstacles (each with a `motion`; only the `dynamic` tier has any).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub movers: Vec<Obstacle>,
    /// The robot's start pose.
    pub start: Pose,
    /// The goal position, m.
    pub goal: [f64; 2],
    /// The planner's label (on the fixed obstacles).
    pub label: Label,
    /// BARN's difficulty metrics along the optimal path on the labelling map (solvable
    /// worlds).
    pub difficulty: Option<Difficulty>,
}

impl GeneratedWorld {
    /// Every obstacle as the rapier plant sees it: the fixed ones, then the movers.
    pub fn all_obstacles(&self) -> Vec<Obstacle> {
        self.obstacles.iter().chain(&self.movers).cloned().collect()
    }

    /// The world as the rapier plant sees it (movers included), with the class's robot at the
    /// start.
    pub fn description(&self) -> WorldDescription {
        WorldDescription {
            arena: Some(self.arena),
            obstacles: self.all_obstacles(),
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
    let grid = label_grid(arena, obstacles)?;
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

/// The labelling map of a world: its arena and obstacles at [`LABEL_RESOLUTION`].
fn label_grid(arena: &Arena, obstacles: &[Obstacle]) -> Result<OccupancyGrid, GridError> {
    let desc = WorldDescription {
        arena: Some(*arena),
        obstacles: obstacles.to_vec(),
        ..WorldDescription::default()
    };
    OccupancyGrid::from_world(&desc, None, LABEL_RESOLUTION)
}

/// BARN's difficulty metrics of a world along `path` on its labelling map (`None` without
/// a path).
fn difficulty_of(
    arena: &Arena,
    obstacles: &[Obstacle],
    path: &[[f64; 2]],
) -> Result<Option<Difficulty>, GridError> {
    if path.is_empty() {
        return Ok(None);
    }
    Ok(difficulty(&label_grid(arena, obstacles)?, path))
}

/// The random stream of world `index` of (class, tier).
pub(crate) fn stream(class: RobotClass, tier: Tier, index: usize) -> u64 {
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
        if tier == Tier::Dynamic && draft.movers.is_empty() {
            last = format!("{} with no mover placed", draft.variant);
            continue;
        }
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
                let difficulty = difficulty_of(&draft.arena, &draft.obstacles, &label.optimal_path)
                    .map_err(|source| GenerateError::Grid {
                        id: id.clone(),
                        source,
                    })?;
                return Ok(GeneratedWorld {
                    difficulty,
                    id,
                    class,
                    tier,
                    index,
                    seed,
                    attempts: attempt,
                    variant: draft.variant,
                    arena: draft.arena,
                    obstacles: draft.obstacles,
                    movers: draft.movers,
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
    /// The fixed obstacles.
    obstacles: Vec<Obstacle>,
    /// The moving obstacles.
    movers: Vec<Obstacle>,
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

impl Symmetry {
    /// The image of a vector (a velocity): the point map's linear part, the rotation or
    /// reflection without the translation (`point` in a 0 × 0 arena).
    fn vector(&self, v: [f64; 2]) -> [f64; 2] {
        self.point(v, 0.0, 0.0)
    }

    /// The image of a motion in an arena `[0, w] × [0, h]`: a velocity as a vector, waypoints
    /// as points; a random walk is unchanged (its heading is drawn from its own seed).
    fn motion(&self, m: Motion, w: f64, h: f64) -> Motion {
        match m {
            Motion::ConstantVelocity { velocity } => Motion::ConstantVelocity {
                velocity: self.vector(velocity),
            },
            Motion::Waypoints { points, speed } => Motion::Waypoints {
                points: points.into_iter().map(|p| self.point(p, w, h)).collect(),
                speed,
            },
            walk @ Motion::RandomWalk { .. } => walk,
        }
    }

    /// The image of an obstacle (and its motion) in an arena `[0, w] × [0, h]`.
    fn obstacle(&self, o: Obstacle, w: f64, h: f64) -> Obstacle {
        let motion = |m: Option<Motion>| m.map(|m| self.motion(m, w, h));
        match o {
            Obstacle::Circle {
                name,
                center,
                radius,
                motion: m,
            } => Obstacle::Circle {
                name,
                center: self.point(center, w, h),
                radius,
                motion: motion(m),
            },
            Obstacle::Box {
                name,
                center,
                half_extents,
                angle,
                motion: m,
            } => Obstacle::Box {
                name,
                center: self.point(center, w, h),
                half_extents,
                angle: normal_box_angle(self.angle(angle)),
                motion: motion(m),
            },
            Obstacle::Polygon {
                name,
                vertices,
                motion: m,
            } => Obstacle::Polygon {
                name,
                vertices: vertices.into_iter().map(|v| self.point(v, w, h)).collect(),
                motion: motion(m),
            },
        }
    }
}

impl Draft {
    fn transformed(self, t: Symmetry) -> Draft {
        let (w, h) = (self.arena.x_max, self.arena.y_max);
        let arena = if t.swap { arena(h, w) } else { arena(w, h) };
        let map = |v: Vec<Obstacle>| -> Vec<Obstacle> {
            v.into_iter().map(|o| t.obstacle(o, w, h)).collect()
        };
        let start = t.point([self.start.x, self.start.y], w, h);
        Draft {
            variant: self.variant,
            arena,
            obstacles: map(self.obstacles),
            movers: map(self.movers),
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

#[cfg(test)]
mod tests {
    use super::*;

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
            // A velocity maps like the difference of two points a time apart, a waypoint as
            // a point; a random walk keeps its seed.
            let v = [0.3, -0.4];
            let moved = [a[0] + v[0], a[1] + v[1]];
            let q = t.point(moved, w, h);
            let mover = Obstacle::circle(a, 0.2)
                .moving(Motion::constant_velocity(v))
                .named("m");
            let image = t.obstacle(mover, w, h);
            let Some(Motion::ConstantVelocity { velocity }) = image.motion() else {
                panic!("a constant velocity stays one")
            };
            assert!((velocity[0] - (q[0] - qa[0])).abs() < 1e-12);
            assert!((velocity[1] - (q[1] - qa[1])).abs() < 1e-12);
            let looped = Obstacle::circle(a, 0.2).moving(Motion::waypoints(vec![b], 0.5));
            assert_eq!(
                t.obstacle(looped, w, h).motion(),
                Some(&Motion::waypoints(vec![qb], 0.5))
            );
            let walk = Obstacle::circle(a, 0.2).moving(Motion::random_walk(0.5, 9));
            let image = t.obstacle(walk, w, h);
            assert_eq!(image.motion(), Some(&Motion::random_walk(0.5, 9)));
            assert_eq!(image.center(), qa);
        }
    }
}
