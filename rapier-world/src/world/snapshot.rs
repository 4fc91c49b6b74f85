//! Saving a [`World`] as bytes and restoring it so that it continues bit for bit.
use rapier2d_f64::prelude::*;

use super::World;
use super::build::chassis_shape;
use crate::WorldError;

/// Stands in for the chassis shape while a snapshot is read (replaced by [`World::restore`]).
pub(super) fn placeholder_shape() -> SharedShape {
    SharedShape::ball(1.0)
}

/// First bytes of a [`World::snapshot`].
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"RWORLD01";

impl World {
    /// The whole world as bytes (MessagePack, after [`SNAPSHOT_MAGIC`]): every physics set,
    /// the wheel states, sensors, noise generator, contact bookkeeping and the moving
    /// obstacles' motion states (legs, waypoint clocks, random-walk generators). [`World::restore`]
    /// reads it back into a world that continues bit for bit.
    pub fn snapshot(&self) -> Result<Vec<u8>, WorldError> {
        let mut bytes = SNAPSHOT_MAGIC.to_vec();
        rmp_serde::encode::write(&mut bytes, self)
            .map_err(|e| WorldError::Snapshot(format!("cannot serialise the world: {e}")))?;
        Ok(bytes)
    }

    /// The world saved by [`World::snapshot`]; garbage, truncated or foreign bytes are an
    /// error naming what was wrong, never a panic.
    pub fn restore(bytes: &[u8]) -> Result<World, WorldError> {
        let body = bytes
            .strip_prefix(&SNAPSHOT_MAGIC[..])
            .ok_or_else(|| WorldError::Snapshot("missing the world snapshot signature".into()))?;
        let mut reader = body;
        let mut world: World = rmp_serde::decode::from_read(&mut reader)
            .map_err(|e| WorldError::Snapshot(format!("corrupt world snapshot: {e}")))?;
        if !reader.is_empty() {
            return Err(WorldError::Snapshot(format!(
                "{} unexpected bytes after the world snapshot",
                reader.len()
            )));
        }
        world.chassis_shape = chassis_shape(&world.chassis_description);
        world.touching = (0..world.targets.len())
            .filter(|&i| world.targets[i].touching)
            .collect();
        let consistent = world.physics.bodies.get(world.chassis).is_some()
            && world
                .physics
                .colliders
                .get(world.chassis_collider)
                .is_some()
            && world
                .targets
                .iter()
                .all(|t| world.physics.colliders.get(t.collider).is_some())
            && world.movers.iter().all(|m| m.consistent(&world))
            && world.ranges.len() == world.ray_angles.len()
            && world.exact_ranges.len() == world.ray_angles.len();
        if !consistent {
            return Err(WorldError::Snapshot(
                "inconsistent world snapshot (missing bodies, colliders, movers or rays)".into(),
            ));
        }
        Ok(world)
    }
}
