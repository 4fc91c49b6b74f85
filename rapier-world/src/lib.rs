//! A top-down rapier2d world with the paper's differential-drive robot, fixed and moving
//! obstacles, range sensors and collision events. Knows nothing of FMI or of the
//! co-simulation master.
//!
//! # Model
//! One dynamic chassis body of mass M and yaw inertia I_v (set as additional mass properties;
//! the chassis collider has density 0, so the totals are exactly M and I_v), gravity zero
//! (top-down). A 2D world cannot roll wheels as bodies, so each wheel is a 1-DOF motor state
//! φ̇_i with the paper's eq. 11, I_w φ̈_i + c φ̇_i = k u_i − r D_i, and the ground force D_i
//! comes from a no-slip solve capped by friction (see [`drive`] for the algebra).
//! The forces are applied with `add_force_at_point` at the two wheel contact points.
//!
//! # l is the half-track
//! The paper calls l "the distance between left and right wheel", but its equations need l
//! to be the **moment arm of each wheel force**, i.e. the half-track. Put the wheels at ∓l on
//! the lateral axis through the centre of gravity (right wheel at −l). A force D_i along the
//! heading at lateral offset ∓l has moment ±l D_i, so I_v φ̈ = l (D_r − D_l) — eq. 9 as printed.
//! Rolling without slip gives r φ̇_r = v + l ω, r φ̇_l = v − l ω. Eliminating D_i between
//! eq. 9–11 then gives
//!
//! ```text
//! (M r² + 2 I_w) v̇ = −2 c v + k r (u_r + u_l)                         → a1, b1 of eq. 14
//! (I_v r² + 2 I_w l²) ω̇ = −2 c l² ω + k r l (u_r − u_l)               → a2, b2 of eq. 14
//! ```
//!
//! which are exactly the paper's a1 = −2c/(Mr²+2Iw), a2 = −2cl²/(Ivr²+2Iwl²),
//! b1 = kr/(Mr²+2Iw), |b2| = krl/(Ivr²+2Iwl²). With l the full track the same derivation
//! would give l/2 everywhere instead, so the paper's formulas fix l as the half-track
//! (0.36 m, a 0.72 m track). The sign of b2 is positive (u_r > u_l turns counter-clockwise),
//! not the paper's printed minus.
//!
//! When grip is not saturated the world therefore follows eq. 14 — discretised by the
//! trapezoidal rule, so to O(dt²) — and eq. 5 (the lateral force removes the sideways
//! velocity in the predicted end-of-step frame). The tests check both against the analytic
//! solution of eq. 14.
//!
//! # Moving obstacles
//! An obstacle with a `motion` table ([`Motion`]: `constant_velocity`, `waypoints`,
//! `random_walk`) is a kinematic position-based body; before each physics step the world sets
//! its next position from its motion ([`motion`] holds the kinematics). The bouncing kinds are
//! reflected elastically (v' = v − 2 (v·n) n) off the walls and the other obstacles at the
//! contact time that parry's shape casts find inside the step, not at the step's end, so a
//! disc of radius r at speed v towards a wall at distance d touches it at t = (d − r)/v to
//! the solver's precision. Movers do not rotate, do not bounce off the robot (they push it)
//! and are seen by the rays, counted in the contacts and the clearance like any obstacle.
//! [`World::moving_obstacles`] and [`World::obstacle_pose`] read them,
//! [`World::set_obstacle_motion`] stops them where they are. A collision start is
//! `passive` ([`WorldEvent::CollisionStarted`], [`World::passive_collisions`]) when a mover
//! touched the robot while its footprint moved slower than [`PASSIVE_SPEED`], or when it
//! begins during a passive encounter (a passive contact lasting or ended within
//! [`ENCOUNTER_GAP`]: the mover's push). A world
//! without movers steps exactly as before (no extra work, the same bits).
//!
//! ```
//! use rapier_world::{Motion, Obstacle, World, WorldDescription};
//! let desc = WorldDescription {
//!     obstacles: vec![
//!         Obstacle::circle([2.0, 1.0], 0.3).moving(Motion::constant_velocity([0.4, 0.0])),
//!     ],
//!     ..WorldDescription::default()
//! };
//! let mut world = World::new(&desc).unwrap();
//! for _ in 0..1000 {
//!     world.step(0.0, 0.0, 1e-3).unwrap();
//! }
//! let (index, pose, velocity) = world.moving_obstacles().next().unwrap();
//! assert_eq!((index, velocity), (0, [0.4, 0.0]));
//! assert!((pose.x - 2.4).abs() < 1e-12);
//! ```
//!
//! # Quick start
//! ```
//! use rapier_world::{World, WorldDescription};
//! let mut world = World::new(&WorldDescription::default()).unwrap();
//! for _ in 0..1000 {
//!     world.step(1.0, 1.0, 1e-3).unwrap();
//! }
//! assert!(world.pose().x > 0.0);
//! ```
#![deny(unsafe_code)]
mod description;
pub mod drive;
mod error;
pub mod motion;
pub mod motor;
pub mod obstacle_groups;
mod robot;
mod world;

pub use description::{
    Arena, Chassis, DEFAULT_G, DEFAULT_MU, DEFAULT_SCAN_RATE, Environment, MAX_OBSTACLES, MAX_RAYS,
    Obstacle, Pose, SensorParams, WallSide, WorldDescription,
};
pub use drive::Traction;
pub use error::WorldError;
pub use motion::Motion;
pub use motor::DcMotor;
pub use robot::{ParameterError, Range, RobotField, RobotParameters};
pub use world::{
    Contact, ENCOUNTER_GAP, MAX_BOUNCES_PER_STEP, ObstacleRef, PASSIVE_SPEED, PointPlacement,
    SCAN_TOLERANCE, TOUCH_TOLERANCE, World, WorldEvent,
};
