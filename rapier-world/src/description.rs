//! The serde description of a world: arena, obstacles, robot, sensors and start pose.
//!
//! Every struct denies unknown fields, so a typo in a scenario file is an error naming the
//! field, not a silently ignored value. [`WorldDescription::validate`] checks every number
//! (finite, positive where a size) and that the robot's start pose is inside the arena and
//! clear of every obstacle; [`crate::World::new`] calls it.
use serde::{Deserialize, Serialize};

use crate::{Motion, RobotParameters, WorldError};

/// A planar pose: position (m) and heading θ (rad, counter-clockwise from the x axis, as the
/// azimuth of the paper's eq. 5).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Pose {
    /// x position of the robot's centre (the midpoint of the wheel axle), m.
    #[serde(default)]
    pub x: f64,
    /// y position of the robot's centre, m.
    #[serde(default)]
    pub y: f64,
    /// Heading θ, rad.
    #[serde(default)]
    pub theta: f64,
}

/// The rectangular arena: four thin fixed walls whose inner faces are the rectangle's sides.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Arena {
    /// Inner left edge, m.
    pub x_min: f64,
    /// Inner bottom edge, m.
    pub y_min: f64,
    /// Inner right edge, m.
    pub x_max: f64,
    /// Inner top edge, m.
    pub y_max: f64,
    /// Wall thickness, m (default 0.1).
    #[serde(default = "default_wall_thickness")]
    pub wall_thickness: f64,
}

impl Arena {
    /// The square arena from −`half` to `half` m on both axes, with walls of the default
    /// thickness (0.1 m).
    pub fn square(half: f64) -> Arena {
        Arena {
            x_min: -half,
            y_min: -half,
            x_max: half,
            y_max: half,
            wall_thickness: default_wall_thickness(),
        }
    }

    /// Whether the point `p` lies strictly inside the inner rectangle (where the robot's start
    /// position must be).
    pub fn contains(&self, p: [f64; 2]) -> bool {
        p[0] > self.x_min && p[0] < self.x_max && p[1] > self.y_min && p[1] < self.y_max
    }
}

fn default_wall_thickness() -> f64 {
    0.1
}

/// The four walls of the [`Arena`].
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum WallSide {
    /// The wall along y = y_min.
    South,
    /// The wall along x = x_max.
    East,
    /// The wall along y = y_max.
    North,
    /// The wall along x = x_min.
    West,
}

impl WallSide {
    /// All four sides, in the order their colliders are created.
    pub const ALL: [WallSide; 4] = [
        WallSide::South,
        WallSide::East,
        WallSide::North,
        WallSide::West,
    ];

    /// The wall's name in events and errors: `arena_south`, `arena_east`, ….
    pub fn name(self) -> &'static str {
        match self {
            WallSide::South => "arena_south",
            WallSide::East => "arena_east",
            WallSide::North => "arena_north",
            WallSide::West => "arena_west",
        }
    }
}

/// An obstacle, fixed or (with a `motion` table) moving. In TOML: `[[obstacles]]` with
/// `shape = "box" | "circle" | "polygon"`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "shape", rename_all = "snake_case", deny_unknown_fields)]
pub enum Obstacle {
    /// A rectangle.
    Box {
        /// Name used in events and errors (default `obstacle[i]`).
        #[serde(default)]
        name: Option<String>,
        /// Centre, m.
        center: [f64; 2],
        /// Half-extents along the box's own axes, m.
        half_extents: [f64; 2],
        /// Rotation of the box, rad (default 0).
        #[serde(default)]
        angle: f64,
        /// How it moves (`motion = { kind = … }`, [`Motion`]); none for a fixed obstacle.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A disc.
    Circle {
        /// Name used in events and errors (default `obstacle[i]`).
        #[serde(default)]
        name: Option<String>,
        /// Centre, m.
        center: [f64; 2],
        /// Radius, m.
        radius: f64,
        /// How it moves (`motion = { kind = … }`, [`Motion`]); none for a fixed obstacle.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
    /// A convex polygon given by its vertices in order (either winding).
    Polygon {
        /// Name used in events and errors (default `obstacle[i]`).
        #[serde(default)]
        name: Option<String>,
        /// Vertices, m, at least 3, strictly convex.
        vertices: Vec<[f64; 2]>,
        /// How it moves (`motion = { kind = … }`, [`Motion`]); none for a fixed obstacle.
        #[serde(default, skip_serializing_if = "Option::is_none")]
        motion: Option<Motion>,
    },
}

/// The (name, motion) of an obstacle, borrowed as the obstacle is (one match for every shape).
macro_rules! shared_fields {
    ($obstacle:expr) => {
        match $obstacle {
            Obstacle::Box { name, motion, .. }
            | Obstacle::Circle { name, motion, .. }
            | Obstacle::Polygon { name, motion, .. } => (name, motion),
        }
    };
}

impl Obstacle {
    /// An unnamed disc of `radius` about `center` (m); name it with [`Obstacle::named`].
    pub fn circle(center: [f64; 2], radius: f64) -> Self {
        Obstacle::Circle {
            name: None,
            center,
            radius,
            motion: None,
        }
    }

    /// An unnamed rectangle about `center` with `half_extents` along its own axes (m), rotated
    /// by `angle` (rad); name it with [`Obstacle::named`].
    pub fn rectangle(center: [f64; 2], half_extents: [f64; 2], angle: f64) -> Self {
        Obstacle::Box {
            name: None,
            center,
            half_extents,
            angle,
            motion: None,
        }
    }

    /// The fields every shape has: its name and its motion.
    pub(crate) fn shared_fields(&self) -> (&Option<String>, &Option<Motion>) {
        shared_fields!(self)
    }

    /// [`Obstacle::shared_fields`], to change.
    pub(crate) fn shared_fields_mut(&mut self) -> (&mut Option<String>, &mut Option<Motion>) {
        shared_fields!(self)
    }

    /// The same obstacle named `name` (in events and errors).
    pub fn named(mut self, name: &str) -> Self {
        *self.shared_fields_mut().0 = Some(name.to_owned());
        self
    }

    /// The name given in the description, if any.
    pub fn given_name(&self) -> Option<&str> {
        self.shared_fields().0.as_deref()
    }

    /// The name used in events and errors: the given name, else `obstacle[index]`.
    pub fn display_name(&self, index: usize) -> String {
        self.given_name()
            .map(str::to_owned)
            .unwrap_or_else(|| format!("obstacle[{index}]"))
    }
}

/// The chassis outline, the robot's collider.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum Chassis {
    /// A disc centred on the axle midpoint.
    Disc {
        /// Radius, m.
        radius: f64,
    },
    /// A rectangle centred on the axle midpoint, long side along the heading.
    Box {
        /// Half-length along the heading, m.
        half_length: f64,
        /// Half-width across the heading, m.
        half_width: f64,
    },
}

impl Chassis {
    /// Radius of the smallest circle about the chassis centre (the axle midpoint) that
    /// contains the chassis, m: the radius for a disc, the half-diagonal for a box.
    pub fn bounding_radius(&self) -> f64 {
        match *self {
            Chassis::Disc { radius } => radius,
            Chassis::Box {
                half_length,
                half_width,
            } => half_length.hypot(half_width),
        }
    }

    /// Half the chassis' width across its heading, m: the radius for a disc.
    pub fn half_width(&self) -> f64 {
        match *self {
            Chassis::Disc { radius } => radius,
            Chassis::Box { half_width, .. } => half_width,
        }
    }

    /// Distance from the centre to the front (or the back) of the chassis, m: the radius for a
    /// disc.
    pub fn half_length(&self) -> f64 {
        match *self {
            Chassis::Disc { radius } => radius,
            Chassis::Box { half_length, .. } => half_length,
        }
    }

    /// The chassis grown by `margin` on every side: a disc's radius, a box's half-extents.
    pub fn grown(&self, margin: f64) -> Chassis {
        match *self {
            Chassis::Disc { radius } => Chassis::Disc {
                radius: radius + margin,
            },
            Chassis::Box {
                half_length,
                half_width,
            } => Chassis::Box {
                half_length: half_length + margin,
                half_width: half_width + margin,
            },
        }
    }

    /// The width across the heading, m: the narrowest gap the chassis fits through going
    /// straight.
    pub fn pass_width(&self) -> f64 {
        2.0 * self.half_width()
    }

    /// The diameter of the circle the chassis sweeps turning in place, m: twice
    /// [`Chassis::bounding_radius`].
    pub fn turn_diameter(&self) -> f64 {
        2.0 * self.bounding_radius()
    }
}

impl Default for Chassis {
    /// A disc of radius 0.42 m: it encloses the wheels at ±l = ±0.36 m (plus their half-width).
    fn default() -> Self {
        Chassis::Disc { radius: 0.42 }
    }
}

/// The range sensors: `count` rays spread evenly over `fov`, centred on the heading, cast from
/// the robot's centre; each reports the distance to the first obstacle, or `max_range`. All
/// rays are cast together (one scan) `rate` times a second, and the last scan is held between
/// scans (see [`crate::World::scan_index`]). Written out (serde), a human-readable format
/// such as TOML leaves out zero `dropout` and `spurious` rates, so a scenario without them
/// reads as before they existed; a binary one (the world snapshot) writes every field.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct SensorParams {
    /// Number of rays (0 disables the sensors). Default 9.
    pub count: usize,
    /// Field of view, rad, in [0, 2π]. Ray i points at −fov/2 + i·fov/(count−1) from the
    /// heading (i = 0 is the rightmost ray); a single ray points along the heading. Default π.
    pub fov: f64,
    /// Maximum range, m. Default 4.
    pub max_range: f64,
    /// Standard deviation of additive Gaussian noise, m (0: exact). Noisy readings are clamped
    /// to [0, max_range]. Default 0.
    pub noise_std: f64,
    /// Probability per ray and scan that the ray returns nothing (a dropout): the reading is
    /// `max_range`, whatever the ray would have hit. In [0, 1); default 0 (no dropouts).
    pub dropout: f64,
    /// Probability per ray and scan of a spurious return (dust, a reflection): the reading is
    /// uniform in [0, d), d the true range (`max_range` for a ray that hits nothing). It
    /// takes the place of a dropout or of the noisy true reading. In [0, 1); default 0.
    pub spurious: f64,
    /// Seed of the noise generator (ChaCha8) behind `noise_std`, `dropout` and `spurious`:
    /// the same seed gives the same readings.
    pub seed: u64,
    /// Scan rate, Hz: scan k is cast at the end of the first step ending at t ≥ k/rate − 1 ns
    /// (scan 0 when the world is built). A rate of at least 1/dt casts every step. Default 20
    /// (a typical 2D lidar turns at 10–40 Hz).
    pub rate: f64,
}

/// The most rays a scan may have (`sensors.count`). Each scan casts every ray against the
/// world and the navigator clusters the hits, so a step's work grows with the count; 1024 is
/// more than a 2D lidar's 0.36° resolution over a full turn (1000 rays) and is also the number
/// of range signals the RobotWorld and Navigator FMUs provide.
pub const MAX_RAYS: usize = 1024;

/// The most obstacles a world may have (`obstacles`, fixed and moving together). A scenario
/// costs about 3 KB per obstacle to read and build, most of it the TOML parse: 10⁵ obstacles
/// ran a 1 s scenario in 0.3 GB peak, 10⁶ in 3.0 GB. The limit keeps that, and each FMU state
/// that carries the world, well under a gigabyte.
pub const MAX_OBSTACLES: usize = 100_000;

/// The default scan rate of the range sensors, Hz.
pub const DEFAULT_SCAN_RATE: f64 = 20.0;

impl Default for SensorParams {
    /// 9 rays over 180°, 4 m range, no noise, seed 0, 20 scans a second.
    fn default() -> Self {
        SensorParams {
            count: 9,
            fov: std::f64::consts::PI,
            max_range: 4.0,
            noise_std: 0.0,
            dropout: 0.0,
            spurious: 0.0,
            seed: 0,
            rate: DEFAULT_SCAN_RATE,
        }
    }
}

impl SensorParams {
    /// The ray directions relative to the heading, rad.
    pub fn ray_angles(&self) -> Vec<f64> {
        match self.count {
            0 => Vec::new(),
            1 => vec![0.0],
            n => (0..n)
                .map(|i| -0.5 * self.fov + self.fov * i as f64 / (n - 1) as f64)
                .collect(),
        }
    }

    /// Check every parameter; the error names the first bad one.
    pub fn validate(&self) -> Result<(), WorldError> {
        non_negative("sensors.fov", self.fov)?;
        if self.fov > 2.0 * std::f64::consts::PI {
            return Err(WorldError::OutOfRange {
                field: "sensors.fov".into(),
                value: self.fov,
                expected: "at most 2π rad",
            });
        }
        positive("sensors.max_range", self.max_range)?;
        non_negative("sensors.noise_std", self.noise_std)?;
        probability("sensors.dropout", self.dropout)?;
        probability("sensors.spurious", self.spurious)?;
        positive("sensors.rate", self.rate)?;
        if self.count > MAX_RAYS {
            return Err(WorldError::TooMany {
                field: "sensors.count",
                count: self.count,
                limit: MAX_RAYS,
                why: "a scan casts every ray each time it is taken",
            });
        }
        Ok(())
    }
}

/// Everything needed to build a [`crate::World`]. In a TOML file:
///
/// ```toml
/// start = { x = 0.0, y = 0.0, theta = 0.0 }
/// mu = 0.8
/// [arena]
/// x_min = -5.0
/// y_min = -5.0
/// x_max = 5.0
/// y_max = 5.0
/// [[obstacles]]
/// shape = "circle"
/// name = "pillar"
/// center = [2.0, 0.0]
/// radius = 0.3
/// [robot]
/// M = 24.0
/// [sensors]
/// count = 9
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WorldDescription {
    /// The walls around the world; `None` for an open plane.
    #[serde(default)]
    pub arena: Option<Arena>,
    /// Fixed obstacles.
    #[serde(default)]
    pub obstacles: Vec<Obstacle>,
    /// The robot's physical parameters of eq. 9–11 (defaults: the paper's).
    #[serde(default)]
    pub robot: RobotParameters,
    /// Tyre–ground friction coefficient μ: each wheel's ground force is limited to μ·N with
    /// N = M·g/2. 0 lifts the robot (wheels spin freely, no traction). Default 0.8.
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// Gravitational acceleration g for the wheel loads, m/s². Default 9.81.
    #[serde(default = "default_g")]
    pub g: f64,
    /// The chassis collider (default a disc of radius 0.42 m).
    #[serde(default)]
    pub chassis: Chassis,
    /// The range sensors.
    #[serde(default)]
    pub sensors: SensorParams,
    /// The robot's initial pose (at rest).
    #[serde(default)]
    pub start: Pose,
}

/// The default tyre–ground friction coefficient μ.
pub const DEFAULT_MU: f64 = 0.8;

/// The default gravitational acceleration g, m/s².
pub const DEFAULT_G: f64 = 9.81;

fn default_mu() -> f64 {
    DEFAULT_MU
}

fn default_g() -> f64 {
    DEFAULT_G
}

impl Default for WorldDescription {
    /// An open plane without obstacles, the paper's robot (§7) with μ = 0.8, g = 9.81 and a
    /// 0.42 m disc chassis, 9 range rays, at rest at the origin facing +x.
    fn default() -> Self {
        WorldDescription {
            arena: None,
            obstacles: Vec::new(),
            robot: RobotParameters::default(),
            mu: DEFAULT_MU,
            g: DEFAULT_G,
            chassis: Chassis::default(),
            sensors: SensorParams::default(),
            start: Pose::default(),
        }
    }
}

/// The surroundings of a robot: everything of a [`WorldDescription`] but the robot's
/// parameters and start pose. A scenario's `[world]` table is read straight into it (the robot
/// comes from `[robot]`, the start from `[initial]`); [`Environment::with_robot`] puts the two
/// together.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Environment {
    /// Walls around the world (`[world.arena]`); none for an open plane.
    #[serde(default)]
    pub arena: Option<Arena>,
    /// Obstacles (`[[world.obstacles]]`, `shape = "box" | "circle" | "polygon"`, fixed or with
    /// a `motion`); an entry with `centers` stands for one circle or box per centre
    /// ([`crate::obstacle_groups`]).
    #[serde(default, deserialize_with = "crate::obstacle_groups::deserialize")]
    pub obstacles: Vec<Obstacle>,
    /// Range sensors (`[world.sensors]`; default 9 rays over 180°, 4 m, 20 scans a second).
    #[serde(default)]
    pub sensors: SensorParams,
    /// Tyre–ground friction coefficient μ (default [`DEFAULT_MU`]).
    #[serde(default = "default_mu")]
    pub mu: f64,
    /// Gravitational acceleration for the wheel loads, m/s² (default [`DEFAULT_G`]).
    #[serde(default = "default_g")]
    pub g: f64,
    /// The chassis collider (default a disc of radius 0.42 m).
    #[serde(default)]
    pub chassis: Chassis,
}

impl Environment {
    /// An open plane without range sensors (count 0), default μ, g and chassis: the world of
    /// a scenario without a `[world]` table.
    pub fn open_plane() -> Self {
        Environment {
            arena: None,
            obstacles: Vec::new(),
            sensors: SensorParams {
                count: 0,
                ..SensorParams::default()
            },
            mu: DEFAULT_MU,
            g: DEFAULT_G,
            chassis: Chassis::default(),
        }
    }

    /// The world of this environment with `robot` at rest at `start`.
    pub fn with_robot(self, robot: RobotParameters, start: Pose) -> WorldDescription {
        WorldDescription {
            arena: self.arena,
            obstacles: self.obstacles,
            robot,
            mu: self.mu,
            g: self.g,
            chassis: self.chassis,
            sensors: self.sensors,
            start,
        }
    }
}

impl WorldDescription {
    /// The friction limit μ·N of one wheel's ground force, N = M g / 2 (N).
    pub fn max_wheel_force(&self) -> f64 {
        self.mu * self.robot.mass * self.g / 2.0
    }

    /// Whether any obstacle has a `motion` (a moving obstacle, [`Motion`]).
    pub fn has_movers(&self) -> bool {
        self.obstacles.iter().any(|o| o.motion().is_some())
    }

    /// The benchmark world: a 16 m × 16 m arena (walls 0.1 m thick) with four obstacles
    /// (a box, two discs, a quadrilateral) clear of a 1.8 m circle about (0, 1.8), the paper's
    /// robot at rest at the origin, 9 range rays; everything else default.
    pub fn benchmark() -> Self {
        WorldDescription {
            arena: Some(Arena {
                x_min: -8.0,
                y_min: -8.0,
                x_max: 8.0,
                y_max: 8.0,
                wall_thickness: 0.1,
            }),
            obstacles: vec![
                Obstacle::rectangle([5.0, 0.0], [0.5, 0.8], 0.3).named("crate"),
                Obstacle::circle([-4.5, 2.0], 0.4).named("pillar A"),
                Obstacle::circle([0.0, 6.0], 0.6).named("pillar B"),
                Obstacle::Polygon {
                    name: Some("rock".into()),
                    vertices: vec![[-1.0, -4.0], [1.0, -4.5], [1.5, -3.0], [-0.5, -2.8]],
                    motion: None,
                },
            ],
            ..WorldDescription::default()
        }
    }

    /// Check numbers and shapes (not the start overlap, which needs the colliders: see
    /// [`crate::World::new`]). The error names the offending field or obstacle.
    pub fn validate_numbers(&self) -> Result<(), WorldError> {
        self.robot.validate()?;
        positive("g", self.g)?;
        non_negative("mu", self.mu)?;
        match self.chassis {
            Chassis::Disc { radius } => positive("chassis.radius", radius)?,
            Chassis::Box {
                half_length,
                half_width,
            } => {
                positive("chassis.half_length", half_length)?;
                positive("chassis.half_width", half_width)?;
            }
        }
        self.sensors.validate()?;
        finite("start.x", self.start.x)?;
        finite("start.y", self.start.y)?;
        finite("start.theta", self.start.theta)?;
        if let Some(a) = &self.arena {
            for (name, v) in [
                ("arena.x_min", a.x_min),
                ("arena.y_min", a.y_min),
                ("arena.x_max", a.x_max),
                ("arena.y_max", a.y_max),
            ] {
                finite(name, v)?;
            }
            positive("arena.wall_thickness", a.wall_thickness)?;
            if a.x_max <= a.x_min {
                return Err(WorldError::OutOfRange {
                    field: "arena.x_max".into(),
                    value: a.x_max,
                    expected: "greater than arena.x_min",
                });
            }
            if a.y_max <= a.y_min {
                return Err(WorldError::OutOfRange {
                    field: "arena.y_max".into(),
                    value: a.y_max,
                    expected: "greater than arena.y_min",
                });
            }
        }
        if self.obstacles.len() > MAX_OBSTACLES {
            return Err(WorldError::TooMany {
                field: "obstacles",
                count: self.obstacles.len(),
                limit: MAX_OBSTACLES,
                why: "a scenario costs about 3 KB per obstacle to read and build",
            });
        }
        for (i, o) in self.obstacles.iter().enumerate() {
            let name = o.display_name(i);
            let field = |f: &str| format!("obstacles[{i}] ({name}).{f}");
            match o {
                Obstacle::Box {
                    center,
                    half_extents,
                    angle,
                    ..
                } => {
                    finite(&field("center[0]"), center[0])?;
                    finite(&field("center[1]"), center[1])?;
                    positive(&field("half_extents[0]"), half_extents[0])?;
                    positive(&field("half_extents[1]"), half_extents[1])?;
                    finite(&field("angle"), *angle)?;
                }
                Obstacle::Circle { center, radius, .. } => {
                    finite(&field("center[0]"), center[0])?;
                    finite(&field("center[1]"), center[1])?;
                    positive(&field("radius"), *radius)?;
                }
                Obstacle::Polygon { vertices, .. } => {
                    for (j, v) in vertices.iter().enumerate() {
                        finite(&field(&format!("vertices[{j}][0]")), v[0])?;
                        finite(&field(&format!("vertices[{j}][1]")), v[1])?;
                    }
                    check_convex(vertices).map_err(|reason| WorldError::Polygon {
                        obstacle: name.clone(),
                        reason,
                    })?;
                }
            }
            if let Some(m) = o.motion() {
                m.validate(o.center(), &name, &|f| field(&format!("motion.{f}")))?;
            }
        }
        Ok(())
    }
}

/// Vertices of a strictly convex, simple polygon, counter-clockwise (reversed if given
/// clockwise). Errors say why the polygon is not acceptable.
pub(crate) fn check_convex(vertices: &[[f64; 2]]) -> Result<Vec<[f64; 2]>, String> {
    let n = vertices.len();
    if n < 3 {
        return Err(format!("needs at least 3 vertices, got {n}"));
    }
    let scale = vertices
        .iter()
        .flat_map(|v| [v[0].abs(), v[1].abs()])
        .fold(1.0_f64, f64::max);
    let eps = 1e-12 * scale * scale;
    let mut sign = 0.0_f64;
    let mut turning = 0.0_f64;
    for i in 0..n {
        let a = vertices[i];
        let b = vertices[(i + 1) % n];
        let c = vertices[(i + 2) % n];
        let e1 = [b[0] - a[0], b[1] - a[1]];
        let e2 = [c[0] - b[0], c[1] - b[1]];
        if e1[0].hypot(e1[1]) <= 1e-12 * scale {
            return Err(format!("vertices {i} and {} coincide", (i + 1) % n));
        }
        let cross = e1[0] * e2[1] - e1[1] * e2[0];
        if cross.abs() <= eps {
            return Err(format!(
                "vertices {}, {}, {} are collinear (not strictly convex)",
                i,
                (i + 1) % n,
                (i + 2) % n
            ));
        }
        if sign == 0.0 {
            sign = cross.signum();
        } else if cross.signum() != sign {
            return Err(format!("not convex at vertex {}", (i + 1) % n));
        }
        turning += cross.atan2(e1[0] * e2[0] + e1[1] * e2[1]);
    }
    // A simple convex polygon turns exactly once around; a star turns twice or more.
    if (turning.abs() - 2.0 * std::f64::consts::PI).abs() > 1e-6 {
        return Err("self-intersecting (winds more than once)".into());
    }
    let mut out = vertices.to_vec();
    if sign < 0.0 {
        out.reverse();
    }
    Ok(out)
}

pub(crate) fn finite(field: &str, value: f64) -> Result<(), WorldError> {
    if value.is_finite() {
        Ok(())
    } else {
        Err(WorldError::NotFinite {
            field: field.into(),
            value,
        })
    }
}

pub(crate) fn positive(field: &str, value: f64) -> Result<(), WorldError> {
    finite(field, value)?;
    if value > 0.0 {
        Ok(())
    } else {
        Err(WorldError::OutOfRange {
            field: field.into(),
            value,
            expected: "greater than 0",
        })
    }
}

/// A probability of a per-ray event: finite and in [0, 1) (a rate of 1 would leave no true
/// reading).
fn probability(field: &str, value: f64) -> Result<(), WorldError> {
    finite(field, value)?;
    if (0.0..1.0).contains(&value) {
        Ok(())
    } else {
        Err(WorldError::OutOfRange {
            field: field.into(),
            value,
            expected: "in [0, 1)",
        })
    }
}

pub(crate) fn non_negative(field: &str, value: f64) -> Result<(), WorldError> {
    finite(field, value)?;
    if value >= 0.0 {
        Ok(())
    } else {
        Err(WorldError::OutOfRange {
            field: field.into(),
            value,
            expected: "at least 0",
        })
    }
}
