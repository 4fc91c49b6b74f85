//! Typed errors of the world: each names the offending field, obstacle or input.

/// Why a world could not be built or stepped.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum WorldError {
    /// A number is NaN or infinite.
    #[error("{field} = {value} is not a finite number")]
    NotFinite {
        /// The field, e.g. `start.x` or `obstacles[2] (pillar).radius`.
        field: String,
        /// The rejected value.
        value: f64,
    },
    /// A number is outside its accepted range.
    #[error("{field} = {value} is out of range: must be {expected}")]
    OutOfRange {
        /// The field.
        field: String,
        /// The rejected value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
    /// A list is longer than the world accepts ([`crate::MAX_RAYS`], [`crate::MAX_OBSTACLES`]).
    #[error("{field} = {count} is more than the limit of {limit}: {why}")]
    TooMany {
        /// The key, e.g. `sensors.count` or `obstacles`.
        field: &'static str,
        /// How many were given.
        count: usize,
        /// The most accepted.
        limit: usize,
        /// What the limit protects.
        why: &'static str,
    },
    /// A robot parameter of eq. 9–11 is out of range (see [`crate::RobotParameters::validate`]).
    #[error(transparent)]
    Robot(#[from] crate::ParameterError),
    /// A polygon obstacle is not a strictly convex simple polygon.
    #[error("polygon obstacle {obstacle}: {reason}")]
    Polygon {
        /// The obstacle's name.
        obstacle: String,
        /// What is wrong with it.
        reason: String,
    },
    /// A moving obstacle's motion cannot be run: a waypoint path with a leg of length 0 or
    /// leaving the arena, a moving obstacle starting outside the arena or overlapping a wall
    /// or another obstacle.
    #[error("moving obstacle {obstacle}: {reason}")]
    Motion {
        /// The obstacle's name.
        obstacle: String,
        /// What is wrong, naming the key.
        reason: String,
    },
    /// The robot's chassis at its start pose overlaps an obstacle or an arena wall.
    #[error("the robot's start pose overlaps {obstacle}")]
    StartOverlaps {
        /// The obstacle's (or wall's) name.
        obstacle: String,
    },
    /// The robot's start position is outside the arena.
    #[error("the robot's start position ({x}, {y}) is outside the arena")]
    StartOutsideArena {
        /// Start x, m.
        x: f64,
        /// Start y, m.
        y: f64,
    },
    /// The time step is not a positive finite number.
    #[error("time step dt = {0} must be a positive finite number of seconds")]
    TimeStep(f64),
    /// A wheel input is NaN or infinite.
    #[error("wheel input {name} = {value} is not finite")]
    Input {
        /// `u_r` or `u_l`.
        name: &'static str,
        /// The rejected value.
        value: f64,
    },
    /// The physics produced a non-finite state (never seen with finite inputs; reported
    /// rather than propagated).
    #[error("the physics state became non-finite at t = {time} s")]
    Diverged {
        /// Simulated time of the failing step, s.
        time: f64,
    },
    /// A world snapshot that cannot be written or read back ([`crate::World::snapshot`]).
    #[error("{0}")]
    Snapshot(String),
}
