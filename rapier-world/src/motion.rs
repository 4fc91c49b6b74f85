//! How a moving obstacle moves: the `motion` table of an obstacle ([`Motion`]) and the
//! kinematics of each kind, free of the physics world (the world side is `world/movers.rs`).
//!
//! Three kinds:
//! - `constant_velocity`: a straight line at `velocity` until it touches an arena wall or another
//!   obstacle, then an elastic reflection about the contact normal n (v' = v − 2 (v·n) n: the
//!   speed is kept, the angle of incidence equals the angle of reflection), and on.
//! - `waypoints`: a closed polyline from the obstacle's start centre through `points` and back
//!   to the start, at `speed` along the path ([`WaypointLoop`]); it does not bounce: it follows
//!   its path whatever is in the way (its author keeps the path clear).
//! - `random_walk`: heading diffusion with a reflected speed (a seeded, bounded random walk,
//!   [`RandomWalk`]); it bounces as `constant_velocity` does.
//!
//! Moving obstacles do not rotate: a box keeps its `angle`, a polygon its vertices' orientation.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};

use crate::description::{finite, non_negative, positive};
use crate::{Obstacle, WorldError};

/// The default turn-rate intensity σ_ψ of a random walk, rad/√s: the heading's standard
/// deviation grows as σ_ψ √t, so after 1 s it has turned by about 1 rad (57°).
pub const DEFAULT_TURN_STD: f64 = 1.0;

/// The largest seed of a random walk, 2^63 − 1: the largest integer a TOML file holds, so
/// that every world can be written as a scenario and read back.
pub const MAX_SEED: u64 = i64::MAX as u64;

/// How a moving obstacle moves (the `motion` table of an obstacle, `kind = …`).
///
/// ```toml
/// [[world.obstacles]]
/// shape = "circle"
/// center = [1.0, 2.0]
/// radius = 0.3
/// motion = { kind = "constant_velocity", velocity = [0.4, 0.0] }
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Motion {
    /// A straight line at `velocity`, reflected elastically off the arena walls and the other
    /// obstacles (fixed or moving).
    ConstantVelocity {
        /// Velocity (ẋ, ẏ), m/s (finite; zero stands still).
        velocity: [f64; 2],
    },
    /// A loop from the start centre through `points` and back to the start, at `speed`; the
    /// loop's period is its perimeter / `speed`. Does not bounce.
    Waypoints {
        /// The points the centre passes through, m (at least one; no point equal to the one
        /// before it, the start counting as the point before the first).
        points: Vec<[f64; 2]>,
        /// Speed along the path, m/s (> 0).
        speed: f64,
    },
    /// A seeded random walk whose speed never exceeds `max_speed` ([`RandomWalk`]); bounces
    /// as [`Motion::ConstantVelocity`] does.
    RandomWalk {
        /// The largest speed, m/s (> 0).
        max_speed: f64,
        /// Seed of the walk's own ChaCha8 generator (the sensors' noise stream is not touched).
        seed: u64,
        /// Turn-rate intensity σ_ψ, rad/√s (≥ 0; default [`DEFAULT_TURN_STD`]).
        #[serde(default = "default_turn_std")]
        turn_std: f64,
        /// Speed intensity σ_s, m/s/√s (≥ 0; default `max_speed / 2`).
        #[serde(default, skip_serializing_if = "Option::is_none")]
        speed_std: Option<f64>,
    },
}

fn default_turn_std() -> f64 {
    DEFAULT_TURN_STD
}

impl Motion {
    /// A [`Motion::ConstantVelocity`] at `velocity` (m/s).
    pub fn constant_velocity(velocity: [f64; 2]) -> Self {
        Motion::ConstantVelocity { velocity }
    }

    /// A [`Motion::Waypoints`] loop through `points` at `speed` (m, m/s).
    pub fn waypoints(points: Vec<[f64; 2]>, speed: f64) -> Self {
        Motion::Waypoints { points, speed }
    }

    /// A [`Motion::RandomWalk`] with the default intensities.
    pub fn random_walk(max_speed: f64, seed: u64) -> Self {
        Motion::RandomWalk {
            max_speed,
            seed,
            turn_std: DEFAULT_TURN_STD,
            speed_std: None,
        }
    }

    /// Whether the obstacle bounces off walls and obstacles (constant velocity, random walk),
    /// rather than following a path (waypoints).
    pub fn bounces(&self) -> bool {
        !matches!(self, Motion::Waypoints { .. })
    }

    /// The motion's table name: `constant_velocity`, `waypoints` or `random_walk`.
    pub fn kind(&self) -> &'static str {
        match self {
            Motion::ConstantVelocity { .. } => "constant_velocity",
            Motion::Waypoints { .. } => "waypoints",
            Motion::RandomWalk { .. } => "random_walk",
        }
    }

    /// A random walk's seed must be a TOML integer (at most [`MAX_SEED`]), so that the world
    /// can be written as a scenario and read back.
    fn check_seed(&self, name: &str, field: &dyn Fn(&str) -> String) -> Result<(), WorldError> {
        match self {
            Motion::RandomWalk { seed, .. } if *seed > MAX_SEED => Err(WorldError::Motion {
                obstacle: name.to_owned(),
                reason: format!(
                    "{} = {seed} is above {MAX_SEED} (2^63 − 1), the largest integer a TOML \
                     scenario holds",
                    field("seed")
                ),
            }),
            _ => Ok(()),
        }
    }

    /// Check every number of the motion of an obstacle starting at `start` (its centre);
    /// `field("speed")` names a key in errors (`obstacles[2] (cart).motion.speed`), `name`
    /// the obstacle.
    pub(crate) fn validate(
        &self,
        start: [f64; 2],
        name: &str,
        field: &dyn Fn(&str) -> String,
    ) -> Result<(), WorldError> {
        match self {
            Motion::ConstantVelocity { velocity } => {
                finite(&field("velocity[0]"), velocity[0])?;
                finite(&field("velocity[1]"), velocity[1])?;
            }
            Motion::Waypoints { points, speed } => {
                positive(&field("speed"), *speed)?;
                if points.is_empty() {
                    return Err(WorldError::Motion {
                        obstacle: name.to_owned(),
                        reason: format!("{} needs at least one point", field("points")),
                    });
                }
                let mut before = start;
                for (j, p) in points.iter().enumerate() {
                    finite(&field(&format!("points[{j}][0]")), p[0])?;
                    finite(&field(&format!("points[{j}][1]")), p[1])?;
                    if *p == before {
                        let what = if j == 0 {
                            "the obstacle's start centre".to_owned()
                        } else {
                            format!("points[{}]", j - 1)
                        };
                        return Err(WorldError::Motion {
                            obstacle: name.to_owned(),
                            reason: format!(
                                "{} = {p:?} equals {what}: the path has a leg of length 0",
                                field(&format!("points[{j}]"))
                            ),
                        });
                    }
                    before = *p;
                }
            }
            Motion::RandomWalk {
                max_speed,
                turn_std,
                speed_std,
                ..
            } => {
                positive(&field("max_speed"), *max_speed)?;
                self.check_seed(name, field)?;
                non_negative(&field("turn_std"), *turn_std)?;
                if let Some(s) = speed_std {
                    non_negative(&field("speed_std"), *s)?;
                }
            }
        }
        Ok(())
    }
}

impl Obstacle {
    /// The same obstacle moving by `motion` ([`Motion`]).
    pub fn moving(mut self, motion: Motion) -> Self {
        *self.shared_fields_mut().1 = Some(motion);
        self
    }

    /// How the obstacle moves; `None` for a fixed obstacle.
    pub fn motion(&self) -> Option<&Motion> {
        self.shared_fields().1.as_ref()
    }

    /// The obstacle's centre, m: a box's or circle's `center`, a polygon's vertex mean (the
    /// point a moving polygon's `waypoints` are given for).
    pub fn center(&self) -> [f64; 2] {
        match self {
            Obstacle::Box { center, .. } | Obstacle::Circle { center, .. } => *center,
            Obstacle::Polygon { vertices, .. } => {
                let n = vertices.len().max(1) as f64;
                let (x, y) = vertices
                    .iter()
                    .fold((0.0, 0.0), |(x, y), v| (x + v[0], y + v[1]));
                [x / n, y / n]
            }
        }
    }
}

/// The mirror image of `v` about the line normal to the unit vector `n`: v − 2 (v·n) n (an
/// elastic bounce off a surface of normal n: |v'| = |v|, angle of incidence = angle of
/// reflection).
pub fn reflect(v: [f64; 2], n: [f64; 2]) -> [f64; 2] {
    let d = v[0] * n[0] + v[1] * n[1];
    [v[0] - 2.0 * d * n[0], v[1] - 2.0 * d * n[1]]
}

/// The closed path of a [`Motion::Waypoints`]: the start, the points, and back to the start,
/// run at constant speed from the start at t = 0.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WaypointLoop {
    /// The loop's corners: the start, then the points (the last leg returns to the start).
    corners: Vec<[f64; 2]>,
    /// Arc length at each corner, m (0 at the start); the perimeter after the last.
    arc: Vec<f64>,
    speed: f64,
}

impl WaypointLoop {
    /// The loop from `start` through `points` at `speed` (validated: at least one point, no
    /// zero-length leg, speed > 0).
    pub fn new(start: [f64; 2], points: &[[f64; 2]], speed: f64) -> Self {
        let mut corners = Vec::with_capacity(points.len() + 1);
        corners.push(start);
        corners.extend_from_slice(points);
        let mut arc = Vec::with_capacity(corners.len() + 1);
        let mut s = 0.0;
        arc.push(s);
        for k in 0..corners.len() {
            let (a, b) = (corners[k], corners[(k + 1) % corners.len()]);
            s += (b[0] - a[0]).hypot(b[1] - a[1]);
            arc.push(s);
        }
        WaypointLoop {
            corners,
            arc,
            speed,
        }
    }

    /// The loop's length, m.
    pub fn perimeter(&self) -> f64 {
        self.arc[self.arc.len() - 1]
    }

    /// The time of one loop, perimeter / speed, s.
    pub fn period(&self) -> f64 {
        self.perimeter() / self.speed
    }

    /// Position (m) and velocity (m/s) `elapsed` seconds after the start: the arc length
    /// s = speed · elapsed modulo the perimeter, on the leg that holds it.
    pub fn at(&self, elapsed: f64) -> ([f64; 2], [f64; 2]) {
        let s = (self.speed * elapsed).rem_euclid(self.perimeter());
        // The leg k with arc[k] <= s < arc[k + 1].
        let k = self.arc[1..]
            .partition_point(|&end| end <= s)
            .min(self.corners.len() - 1);
        let (a, b) = (self.corners[k], self.corners[(k + 1) % self.corners.len()]);
        let length = self.arc[k + 1] - self.arc[k];
        let f = (s - self.arc[k]) / length;
        let dir = [(b[0] - a[0]) / length, (b[1] - a[1]) / length];
        (
            [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])],
            [self.speed * dir[0], self.speed * dir[1]],
        )
    }
}

/// The state of a [`Motion::RandomWalk`]: heading ψ and speed s, driven by the walk's own
/// ChaCha8 generator.
///
/// Model (one draw pair per world step of dt, Euler–Maruyama):
/// ψ ← ψ + σ_ψ √dt z₁ (heading diffusion) and s ← s + σ_s √dt z₂ reflected into
/// [0, max_speed] (a reflected random walk of the speed), z₁, z₂ independent standard normals
/// (Box–Muller); the velocity over the step is s (cos ψ, sin ψ), so its magnitude never
/// exceeds max_speed. It starts at s = max_speed / 2 with ψ uniform in [0, 2π) (the first draw
/// of the generator). A bounce mirrors the heading and keeps s.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RandomWalk {
    heading: f64,
    speed: f64,
    max_speed: f64,
    turn_std: f64,
    speed_std: f64,
    rng: ChaCha8Rng,
}

impl RandomWalk {
    /// The walk of `max_speed`, `seed` and intensities (validated numbers).
    pub fn new(max_speed: f64, seed: u64, turn_std: f64, speed_std: Option<f64>) -> Self {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let heading = std::f64::consts::TAU * rng.random::<f64>();
        RandomWalk {
            heading,
            speed: 0.5 * max_speed,
            max_speed,
            turn_std,
            speed_std: speed_std.unwrap_or(0.5 * max_speed),
            rng,
        }
    }

    /// The current velocity s (cos ψ, sin ψ), m/s.
    pub fn velocity(&self) -> [f64; 2] {
        let (sin, cos) = self.heading.sin_cos();
        [self.speed * cos, self.speed * sin]
    }

    /// Draw the next step of `dt` seconds (see the type's model) and return its velocity.
    pub fn advance(&mut self, dt: f64) -> [f64; 2] {
        // Box–Muller: two independent standard normals from two uniforms.
        let u1: f64 = 1.0 - self.rng.random::<f64>(); // (0, 1]
        let u2: f64 = self.rng.random::<f64>();
        let r = (-2.0 * u1.ln()).sqrt();
        let (sin, cos) = (std::f64::consts::TAU * u2).sin_cos();
        let root = dt.sqrt();
        self.heading += self.turn_std * root * r * cos;
        let mut s = self.speed + self.speed_std * root * r * sin;
        // Reflect into [0, max]; a huge draw that still lands outside is clamped.
        for _ in 0..4 {
            if s < 0.0 {
                s = -s;
            } else if s > self.max_speed {
                s = 2.0 * self.max_speed - s;
            } else {
                break;
            }
        }
        self.speed = s.clamp(0.0, self.max_speed);
        self.velocity()
    }

    /// After a bounce: head along `v` (its direction; the speed is kept).
    pub fn head_along(&mut self, v: [f64; 2]) {
        if v != [0.0, 0.0] {
            self.heading = v[1].atan2(v[0]);
        }
    }
}
