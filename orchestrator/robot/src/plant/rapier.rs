//! The rapier2d world as a [`Plant`]: the physical robot of the `rapier-world` crate (eq. 9–11
//! with a no-slip traction solve capped by friction, obstacles, range sensors, collision
//! events), driven by the same wheel inputs u_r, u_l (eq. 16–17) as the paper's model.
//!
//! One communication step of h seconds is one world step of h (the world's wheel states and
//! the chassis are integrated over the whole step with the inputs held). The outputs are the
//! chassis' forward speed v (along the heading), its continuous heading θ, yaw rate ω and
//! centre position (x, y): the quantities of the paper's eq. 5 and 14.
//!
//! Collision-start events are counted as they are raised; the first one is kept (time and
//! obstacle name) for the run summary. In a world with moving obstacles the summary also has
//! the world's count of passive collisions (a mover touched the robot standing still,
//! [`World::passive_collisions`]). The range readings are exposed through
//! [`Plant::sensing`] for the obstacle-avoidance layer ([`fopid_navigation::avoidance`]): the world's
//! last scan (cast at `[world.sensors] rate`, 20 Hz by default, and held in between) with the
//! pose it was cast from.
use rapier_world::{World, WorldDescription, WorldEvent};
use serde::{Deserialize, Serialize};

use super::{
    ContactSummary, InitialState, Plant, PlantError, PlantOutputs, Sensing,
    check_inputs_and_step_size,
};

/// The rapier world's robot behind the [`Plant`] trait (a clone continues bit for bit, as
/// [`World`]'s does).
#[derive(Debug, Clone)]
pub struct RapierRobot {
    world: World,
    max_range: f64,
    body_radius: f64,
    collisions: u64,
    first_collision: Option<(f64, String)>,
}

impl RapierRobot {
    /// The one check that `initial` can be the rapier world's start: the world starts at rest
    /// (it takes a pose, no velocity), so a non-zero `v` or `omega` is refused
    /// ([`PlantError::NotAtRest`], `v` first).
    pub fn check_at_rest(initial: &InitialState) -> Result<(), PlantError> {
        for (name, value) in [("v", initial.v), ("omega", initial.omega)] {
            if value != 0.0 {
                return Err(PlantError::NotAtRest { name, value });
            }
        }
        Ok(())
    }

    /// Build the world (validated by [`World::new`]: the error names the bad field, the
    /// malformed polygon or the obstacle the start pose overlaps). The robot starts at rest
    /// at `desc.start`.
    pub fn new(desc: &WorldDescription) -> Result<Self, PlantError> {
        let world = World::new(desc)?;
        let body_radius = desc.chassis.bounding_radius();
        Ok(RapierRobot {
            world,
            max_range: desc.sensors.max_range,
            body_radius,
            collisions: 0,
            first_collision: None,
        })
    }

    /// The underlying world (pose, wheel speeds, traction, contacts, clearance).
    pub fn world(&self) -> &World {
        &self.world
    }

    /// Switch the moving obstacles' motion on or off ([`World::set_obstacle_motion`]; off,
    /// they stand where they are).
    pub fn set_obstacle_motion(&mut self, enabled: bool) {
        self.world.set_obstacle_motion(enabled);
    }

    /// The plant as bytes (the world's [`World::snapshot`] and the collision bookkeeping);
    /// [`RapierRobot::restore`] continues from them bit for bit.
    pub fn snapshot(&self) -> Result<Vec<u8>, PlantError> {
        let saved = SavedRobot {
            world: self.world.snapshot()?,
            max_range: self.max_range,
            body_radius: self.body_radius,
            collisions: self.collisions,
            first_collision: self.first_collision.clone(),
        };
        postcard::to_stdvec(&saved)
            .map_err(|e| PlantError::Snapshot(format!("cannot serialise the plant: {e}")))
    }

    /// The plant saved by [`RapierRobot::snapshot`]; bad bytes are an error, never a panic.
    pub fn restore(bytes: &[u8]) -> Result<Self, PlantError> {
        let saved: SavedRobot = postcard::from_bytes(bytes)
            .map_err(|e| PlantError::Snapshot(format!("corrupt plant snapshot: {e}")))?;
        Ok(RapierRobot {
            world: World::restore(&saved.world)?,
            max_range: saved.max_range,
            body_radius: saved.body_radius,
            collisions: saved.collisions,
            first_collision: saved.first_collision,
        })
    }
}

#[derive(Serialize, Deserialize)]
struct SavedRobot {
    world: Vec<u8>,
    max_range: f64,
    body_radius: f64,
    collisions: u64,
    first_collision: Option<(f64, String)>,
}

impl Plant for RapierRobot {
    fn outputs(&self) -> PlantOutputs {
        let pose = self.world.pose();
        PlantOutputs {
            v: self.world.forward_speed(),
            theta: pose.theta,
            omega: self.world.omega(),
            x: pose.x,
            y: pose.y,
        }
    }

    fn advance(&mut self, u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError> {
        check_inputs_and_step_size(u_r, u_l, h)?;
        self.world.step(u_r, u_l, h)?;
        for event in self.world.drain_events() {
            if let WorldEvent::CollisionStarted { time, name, .. } = event {
                self.collisions += 1;
                if self.first_collision.is_none() {
                    self.first_collision = Some((time, name));
                }
            }
        }
        Ok(())
    }

    fn sensing(&self) -> Option<Sensing<'_>> {
        let ranges = self.world.ranges();
        (!ranges.is_empty()).then(|| Sensing {
            ranges,
            ray_angles: self.world.ray_angles(),
            scan_pose: self.world.scan_pose(),
            scan_index: self.world.scan_index(),
            max_range: self.max_range,
            body_radius: self.body_radius,
        })
    }

    fn input_limit(&self) -> Option<f64> {
        self.world.robot().motor.map(|m| m.v_max)
    }

    fn contacts(&self) -> Option<ContactSummary> {
        Some(ContactSummary {
            collisions: self.collisions,
            passive_collisions: (self.world.moving_obstacle_count() > 0)
                .then(|| self.world.passive_collisions()),
            first_collision: self.first_collision.clone(),
            min_clearance: self.world.min_clearance(),
        })
    }
}
