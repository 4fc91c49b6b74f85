//! The world: a rapier2d pipeline with the robot's chassis, fixed and moving obstacles, the
//! wheel–ground model of [`crate::drive`], range sensors and collision bookkeeping.
//!
//! This file holds the world's state, its step and its read-outs; the parts live in
//! [`build`] (construction from a description), [`movers`] (moving obstacles), [`sensors`]
//! (range scans), [`clearance`] (contact forces, collision events, clearance) and [`snapshot`]
//! (saving and restoring).
mod build;
mod clearance;
mod movers;
mod sensors;
mod snapshot;

use std::collections::HashMap;

use rand_chacha::ChaCha8Rng;
use rapier2d_f64::prelude::*;
use serde::{Deserialize, Serialize};

use crate::drive::{ChassisState, Traction, WheelStep, solve_traction};
use crate::{Chassis, RobotParameters, SensorParams, WallSide, WorldError};
pub use build::PointPlacement;
use clearance::NearTargets;
pub use movers::MAX_BOUNCES_PER_STEP;
use movers::Mover;
pub use sensors::SCAN_TOLERANCE;

/// Distance (m) below which the chassis counts as touching an obstacle (collision events).
/// rapier's solver keeps resting contacts at a penetration of the order of its allowed linear
/// error (5 mm × length unit) and speculative contacts act from 2 cm: a collision here means
/// the shapes actually touch or the contact solver pushed.
pub const TOUCH_TOLERANCE: f64 = 1e-3;

/// A contact with a moving obstacle is passive ([`crate::WorldEvent::CollisionStarted`]) when
/// the chassis' footprint moved slower than this at the start of the step in which the
/// contact began, m/s: |v| + |ω|·R for a box (R its circumscribed radius), |v| for a disc
/// (turning in place does not move a disc's footprint).
pub const PASSIVE_SPEED: f64 = 0.01;

/// A contact that begins while a passive one lasts, or within this time of its end, belongs
/// to that passive encounter and is passive too, s: a mover that drove into a standing robot
/// pushes it on, and the push alone parts and rejoins the two (the robot, shoved to the
/// mover's speed, brakes on its wheels and the mover catches up, every few tenths of a
/// second) or shoves the robot into a wall or another obstacle, each a new collision start
/// while the robot is moving.
pub const ENCOUNTER_GAP: f64 = 1.0;

/// What the chassis can collide with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
pub enum ObstacleRef {
    /// One of the arena walls.
    Wall(WallSide),
    /// `WorldDescription::obstacles[index]`.
    Obstacle(usize),
}

/// A collision event (drained with [`World::drain_events`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum WorldEvent {
    /// The chassis started touching an obstacle at the end of the step ending at `time`.
    CollisionStarted {
        /// Simulated time, s.
        time: f64,
        /// Which obstacle.
        obstacle: ObstacleRef,
        /// Its name (`arena_north`, the given name, or `obstacle[i]`).
        name: String,
        /// Contact force at that step, N.
        force: f64,
        /// A passive contact: the obstacle is a moving one and the robot stood still when the
        /// contact began (its footprint slower than [`PASSIVE_SPEED`] at the start of the
        /// step), or the contact belongs to a passive encounter ([`ENCOUNTER_GAP`]).
        #[serde(default)]
        passive: bool,
    },
    /// The chassis stopped touching an obstacle.
    CollisionStopped {
        /// Simulated time, s.
        time: f64,
        /// Which obstacle.
        obstacle: ObstacleRef,
        /// Its name.
        name: String,
        /// The largest contact force during the contact, N.
        peak_force: f64,
    },
}

/// The contact between the chassis and one obstacle during the last step.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    /// Which obstacle.
    pub obstacle: ObstacleRef,
    /// Magnitude of the contact force it exerts on the chassis (normal impulse / dt), N.
    pub force: f64,
}

#[derive(Clone, Serialize, Deserialize)]
struct Target {
    obstacle: ObstacleRef,
    name: String,
    collider: ColliderHandle,
    touching: bool,
    peak_force: f64,
    /// A moving obstacle.
    #[serde(default)]
    moving: bool,
    /// Whether the current contact with it is passive.
    #[serde(default)]
    passive_now: bool,
}

/// A top-down world with one differential-drive robot (see the crate docs for the model).
///
/// `Clone` copies every set of the physics world (bodies, colliders, broad and narrow phase
/// with their contact manifolds and warm-start impulses, islands) and starts fresh solver
/// pipelines, which hold only per-step workspace: a clone continues bit for bit as the
/// original would. [`World::snapshot`] / [`World::restore`] do the same through bytes.
#[derive(Serialize, Deserialize)]
pub struct World {
    physics: PhysicsWorld,
    chassis: RigidBodyHandle,
    chassis_collider: ColliderHandle,
    /// The chassis as described (its shape is rebuilt from it on restore).
    chassis_description: Chassis,
    #[serde(skip, default = "snapshot::placeholder_shape")]
    chassis_shape: SharedShape,
    robot: RobotParameters,
    max_wheel_force: f64,
    sensors: SensorParams,
    ray_angles: Vec<f64>,
    targets: Vec<Target>,
    target_of: HashMap<ColliderHandle, usize>,
    wheel_speeds: [f64; 2],
    /// Armature currents of the motors (`[robot.motor]`), A; 0 without motors.
    #[serde(default)]
    motor_currents: [f64; 2],
    /// The voltages the motor drivers applied over the last step, V (the commands without
    /// motors).
    #[serde(default)]
    applied_inputs: [f64; 2],
    traction: Traction,
    theta: f64,
    time: f64,
    time_compensation: f64,
    steps: u64,
    exact_ranges: Vec<f64>,
    ranges: Vec<f64>,
    /// Scans cast so far.
    scans: u64,
    /// The schedule index k of the next scan, due at k / rate.
    next_scan: u64,
    scan_pose: crate::Pose,
    scan_time: f64,
    rng: ChaCha8Rng,
    events: Vec<WorldEvent>,
    contacts: Vec<Contact>,
    clearance: f64,
    min_clearance: f64,
    /// Derived from the targets and the chassis pose; gathered again after a restore.
    #[serde(skip)]
    near: NearTargets,
    /// Indices of the targets touching the chassis after the last step (rebuilt on restore
    /// from their `touching` flags).
    #[serde(skip)]
    touching: Vec<usize>,
    /// Per-step workspace: (target, contact force) and the targets visited for events.
    #[serde(skip)]
    scratch_forces: Vec<(usize, f64)>,
    #[serde(skip)]
    scratch_visit: Vec<usize>,
    /// The moving obstacles, in description order.
    #[serde(default)]
    movers: Vec<Mover>,
    /// Whether the movers move ([`World::set_obstacle_motion`]).
    #[serde(default = "motion_default")]
    motion_enabled: bool,
    /// Collision starts with a mover while the robot stood still.
    #[serde(default)]
    passive_collisions: u64,
    /// The chassis' footprint speed at the start of the last step, m/s (kept only with
    /// movers: the passive-contact rule, [`PASSIVE_SPEED`]).
    #[serde(default)]
    start_speed: f64,
    /// When the last passive contact ended, s ([`ENCOUNTER_GAP`]).
    #[serde(default)]
    passive_ended: Option<f64>,
}

fn motion_default() -> bool {
    true
}

impl std::fmt::Debug for World {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("World")
            .field("time", &self.time)
            .field("pose", &self.pose())
            .field("wheel_speeds", &self.wheel_speeds)
            .finish_non_exhaustive()
    }
}

impl Clone for World {
    fn clone(&self) -> Self {
        let p = &self.physics;
        World {
            physics: PhysicsWorld {
                gravity: p.gravity,
                integration_parameters: p.integration_parameters,
                physics_pipeline: PhysicsPipeline::new(),
                collision_pipeline: CollisionPipeline::new(),
                islands: p.islands.clone(),
                broad_phase: p.broad_phase.clone(),
                narrow_phase: p.narrow_phase.clone(),
                bodies: p.bodies.clone(),
                colliders: p.colliders.clone(),
                impulse_joints: p.impulse_joints.clone(),
                multibody_joints: p.multibody_joints.clone(),
                soft_bodies: p.soft_bodies.clone(),
                ccd_solver: p.ccd_solver.clone(),
            },
            chassis: self.chassis,
            chassis_collider: self.chassis_collider,
            chassis_description: self.chassis_description,
            chassis_shape: self.chassis_shape.clone(),
            robot: self.robot,
            max_wheel_force: self.max_wheel_force,
            sensors: self.sensors,
            ray_angles: self.ray_angles.clone(),
            targets: self.targets.clone(),
            target_of: self.target_of.clone(),
            wheel_speeds: self.wheel_speeds,
            motor_currents: self.motor_currents,
            applied_inputs: self.applied_inputs,
            traction: self.traction,
            theta: self.theta,
            time: self.time,
            time_compensation: self.time_compensation,
            steps: self.steps,
            exact_ranges: self.exact_ranges.clone(),
            ranges: self.ranges.clone(),
            scans: self.scans,
            next_scan: self.next_scan,
            scan_pose: self.scan_pose,
            scan_time: self.scan_time,
            rng: self.rng.clone(),
            events: self.events.clone(),
            contacts: self.contacts.clone(),
            clearance: self.clearance,
            min_clearance: self.min_clearance,
            near: self.near.clone(),
            touching: self.touching.clone(),
            scratch_forces: Vec::new(),
            scratch_visit: Vec::new(),
            movers: self.movers.clone(),
            motion_enabled: self.motion_enabled,
            passive_collisions: self.passive_collisions,
            start_speed: self.start_speed,
            passive_ended: self.passive_ended,
        }
    }
}

/// The rotation rapier reaches after `n` substeps of `dt/n` whose angular velocities ramp
/// linearly from ω (exclusive) to ω' (inclusive), each applied with rapier's linearised
/// rotation update (`RigidBodyVelocity::integrate_linearized`, 2D).
fn predict_rotation(rot: Rotation, omega0: f64, omega1: f64, n: usize, dt: f64) -> Rotation {
    let h = dt / n as f64;
    let mut r = rot;
    for j in 1..=n {
        let w = omega0 + (omega1 - omega0) * (j as f64 / n as f64);
        let dang = w * h;
        let (c, s) = (r.re - dang * r.im, r.im + dang * r.re);
        r = Rotation::from_cos_sin_unchecked(c, s);
        r.normalize_mut();
    }
    r
}

impl World {
    /// Advance the world by `dt` seconds with the wheel inputs `u_r`, `u_l` held (the paper's
    /// driving inputs u_i of eq. 11).
    ///
    /// One step: (1) the traction forces of [`crate::drive`] are solved against the predicted
    /// end-of-step heading and applied with `add_force_at_point` at the two wheel contact
    /// points (user forces persist in rapier, so they are reset first); (2) the wheel states
    /// advance by eq. 11; (3) the moving obstacles' next positions are set from their motion
    /// (bounces included, see the crate docs); (4) rapier steps (contacts, CCD); (5) contact
    /// forces, collision events and clearance are updated, and the range sensors scan if a
    /// scan is due ([`SensorParams::rate`]).
    pub fn step(&mut self, u_r: f64, u_l: f64, dt: f64) -> Result<(), WorldError> {
        if !(dt.is_finite() && dt > 0.0) {
            return Err(WorldError::TimeStep(dt));
        }
        for (name, value) in [("u_r", u_r), ("u_l", u_l)] {
            if !value.is_finite() {
                return Err(WorldError::Input { name, value });
            }
        }
        let p = self.robot;
        let body = &self.physics.bodies[self.chassis];
        let pos = body.translation();
        let rot = *body.rotation();
        let vel = body.linvel();
        let omega = body.angvel();
        if !self.movers.is_empty() {
            // A disc turning in place covers the same ground: only a box's turn moves it.
            let spin = match self.chassis_description {
                Chassis::Disc { .. } => 0.0,
                Chassis::Box { .. } => omega.abs() * self.chassis_description.bounding_radius(),
            };
            self.start_speed = vel.length() + spin;
        }
        let lateral_axis = Vector::new(-rot.im, rot.re);
        let heading = Vector::new(rot.re, rot.im);
        let arm_r = -p.l * lateral_axis; // right wheel contact point, relative to the centre
        let arm_l = p.l * lateral_axis;
        // Without motors the inputs are eq. 11's torque commands; with motors they are
        // voltages, shaped by the driver and turned into eq. 11's form (crate::motor).
        let (drive, inputs, applied) = match &p.motor {
            None => (p, [u_r, u_l], [u_r, u_l]),
            Some(m) => {
                let applied = [
                    m.applied_voltage(u_r, self.wheel_speeds[0]),
                    m.applied_voltage(u_l, self.wheel_speeds[1]),
                ];
                let (drive, inputs) = m.wheel_step(&p, dt, applied, self.motor_currents);
                (drive, inputs, applied)
            }
        };
        let wheel = WheelStep::new(&drive, dt, self.wheel_speeds, inputs);
        let substeps = self
            .physics
            .integration_parameters
            .num_solver_iterations
            .max(1)
            + body.additional_solver_iterations();

        // Fixed point on the end-of-step heading, which depends on ω' through the torque.
        let mut omega1 = omega;
        let mut traction = Traction::default();
        let mut forces = [Vector::ZERO; 2];
        for _ in 0..8 {
            let rot1 = predict_rotation(rot, omega, omega1, substeps, dt);
            let t1 = Vector::new(rot1.re, rot1.im);
            let n1 = Vector::new(-rot1.im, rot1.re);
            traction = solve_traction(
                &drive,
                self.max_wheel_force,
                dt,
                &wheel,
                &ChassisState {
                    v_forward: vel.dot(t1),
                    v_lateral: vel.dot(n1),
                    omega,
                    cos_delta: heading.dot(t1),
                },
            );
            forces = [
                t1 * traction.d[0] + n1 * traction.lateral[0],
                t1 * traction.d[1] + n1 * traction.lateral[1],
            ];
            let torque = arm_r.perp_dot(forces[0]) + arm_l.perp_dot(forces[1]);
            let next = omega + dt * torque / p.inertia_v;
            let converged = (next - omega1).abs() <= 1e-15 * (1.0 + next.abs());
            omega1 = next;
            if converged {
                break;
            }
        }

        let new_speeds = wheel.end_speeds(traction.d);
        let finite = forces[0].is_finite()
            && forces[1].is_finite()
            && new_speeds.iter().all(|s| s.is_finite());
        if !finite {
            // Only reachable with inputs so large that k·u overflows: refuse before rapier
            // sees a non-finite force.
            return Err(WorldError::Diverged { time: self.time });
        }
        let body = &mut self.physics.bodies[self.chassis];
        // User forces and torques persist across rapier steps: clear both.
        body.reset_forces(false);
        body.reset_torques(false);
        body.add_force_at_point(forces[0], pos + arm_r, true);
        body.add_force_at_point(forces[1], pos + arm_l, true);
        if let Some(m) = &p.motor {
            for i in 0..2 {
                self.motor_currents[i] = m.end_current(
                    dt,
                    applied[i],
                    self.motor_currents[i],
                    self.wheel_speeds[i],
                    new_speeds[i],
                );
            }
        }
        self.applied_inputs = applied;
        self.wheel_speeds = new_speeds;
        self.traction = traction;

        if !self.movers.is_empty() {
            self.advance_movers(dt);
        }
        self.physics.integration_parameters.dt = dt;
        self.physics.step();

        let body = &self.physics.bodies[self.chassis];
        let new_rot = *body.rotation();
        if !(body.translation().is_finite()
            && new_rot.is_finite()
            && body.linvel().is_finite()
            && body.angvel().is_finite())
        {
            return Err(WorldError::Diverged { time: self.time });
        }
        // Continuous heading: add the wrapped increment.
        let cross = rot.re * new_rot.im - rot.im * new_rot.re;
        let dot = rot.re * new_rot.re + rot.im * new_rot.im;
        self.theta += cross.atan2(dot);
        // Compensated time sum (many equal steps stay exact to rounding).
        let y = dt - self.time_compensation;
        let t = self.time + y;
        self.time_compensation = (t - self.time) - y;
        self.time = t;
        self.steps += 1;

        self.update_clearance_and_events(dt);
        if self.time >= self.scan_due_time(self.next_scan) {
            self.scan();
        }
        Ok(())
    }

    /// The robot's pose: centre position and continuous (unwrapped) heading θ.
    pub fn pose(&self) -> crate::Pose {
        let t = self.physics.bodies[self.chassis].translation();
        crate::Pose {
            x: t.x,
            y: t.y,
            theta: self.theta,
        }
    }

    /// Chassis velocity in the world frame (ẋ, ẏ), m/s.
    pub fn velocity(&self) -> [f64; 2] {
        let v = self.physics.bodies[self.chassis].linvel();
        [v.x, v.y]
    }

    /// Body-frame forward speed v (along the heading), m/s: the paper's v (eq. 5, 10).
    pub fn forward_speed(&self) -> f64 {
        let b = &self.physics.bodies[self.chassis];
        let r = b.rotation();
        b.linvel().dot(Vector::new(r.re, r.im))
    }

    /// Yaw rate ω = θ̇, rad/s.
    pub fn omega(&self) -> f64 {
        self.physics.bodies[self.chassis].angvel()
    }

    /// Wheel speeds [φ̇_r, φ̇_l], rad/s (the states of eq. 11).
    pub fn wheel_speeds(&self) -> [f64; 2] {
        self.wheel_speeds
    }

    /// Armature currents [i_r, i_l] of the motors, A (`[robot.motor]`; 0 without motors).
    pub fn motor_currents(&self) -> [f64; 2] {
        self.motor_currents
    }

    /// The wheel inputs applied over the last step [u_r, u_l]: the driver's voltages with
    /// motors (after the current limit and the supply, crate::motor), the commands without.
    pub fn applied_inputs(&self) -> [f64; 2] {
        self.applied_inputs
    }

    /// The ground forces applied during the last step.
    pub fn traction(&self) -> &Traction {
        &self.traction
    }

    /// Range readings of the last scan, m (noisy when `noise_std > 0`), in the order of
    /// [`World::ray_angles`]; held between scans. The rays were cast from
    /// [`World::scan_pose`].
    pub fn ranges(&self) -> &[f64] {
        &self.ranges
    }

    /// Range readings of the last scan without noise, m.
    pub fn exact_ranges(&self) -> &[f64] {
        &self.exact_ranges
    }

    /// The robot's pose when the last scan was cast: centre position and continuous heading θ
    /// (the rays left from there at θ + [`World::ray_angles`]).
    pub fn scan_pose(&self) -> crate::Pose {
        self.scan_pose
    }

    /// Simulated time of the last scan, s (0 for the scan cast at construction).
    pub fn scan_time(&self) -> f64 {
        self.scan_time
    }

    /// Index of the last scan: the number of scans cast so far minus 1 (0 after
    /// construction). It changes exactly when a new scan is cast.
    pub fn scan_index(&self) -> u64 {
        self.scans - 1
    }

    /// Ray directions relative to the heading, rad.
    pub fn ray_angles(&self) -> &[f64] {
        &self.ray_angles
    }

    /// Take the collision events raised since the last call.
    pub fn drain_events(&mut self) -> Vec<WorldEvent> {
        std::mem::take(&mut self.events)
    }

    /// The obstacles pushing on the chassis during the last step, with their force.
    pub fn contacts(&self) -> &[Contact] {
        &self.contacts
    }

    /// Total magnitude of the contact forces on the chassis during the last step, N.
    pub fn contact_force(&self) -> f64 {
        self.contacts.iter().map(|c| c.force).sum()
    }

    /// Distance from the chassis to the nearest obstacle now, m (∞ without obstacles,
    /// 0 when touching).
    pub fn clearance(&self) -> f64 {
        self.clearance
    }

    /// The smallest [`World::clearance`] seen so far (start included), m.
    pub fn min_clearance(&self) -> f64 {
        self.min_clearance
    }

    /// Simulated time, s.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// Number of steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The robot's parameters (eq. 9–11).
    pub fn robot(&self) -> &RobotParameters {
        &self.robot
    }

    /// The friction limit μ·N of one wheel's ground force, N = M g / 2 (N).
    pub fn max_wheel_force(&self) -> f64 {
        self.max_wheel_force
    }

    /// The name of an obstacle or wall, as in events.
    pub fn obstacle_name(&self, obstacle: ObstacleRef) -> Option<&str> {
        self.targets
            .iter()
            .find(|t| t.obstacle == obstacle)
            .map(|t| t.name.as_str())
    }

    /// The chassis' total mass and yaw inertia as rapier sees them (kg, kg m²).
    pub fn chassis_mass_properties(&self) -> (f64, f64) {
        let mp = self.physics.bodies[self.chassis].mass_properties();
        let local = mp.local_mprops;
        (local.mass(), local.principal_inertia())
    }
}
