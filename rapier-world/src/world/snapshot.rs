//! Saving a [`World`] as bytes and restoring it so that it continues bit for bit.
use rapier2d_f64::prelude::*;

use super::World;
use super::build::chassis_shape;
use crate::WorldError;

/// Stands in for the chassis shape while a snapshot is read (replaced by [`World::restore`]).
pub(super) fn placeholder_shape() -> SharedShape {
    SharedShape::ball(1.0)
}

/// First bytes of a [`World::snapshot`] (format 02: the body is followed by its
/// [`checksum`]).
pub const SNAPSHOT_MAGIC: [u8; 8] = *b"RWORLD02";

/// FNV-1a (64 bit) of a snapshot's body, stored after it. rapier's sets deserialise without
/// checking that their indices agree (a narrow-phase pair naming a collider that is not
/// there panics in the next step), so a snapshot cut or altered after it was written is
/// refused here, before rapier ever reads it.
fn checksum(body: &[u8]) -> u64 {
    body.iter().fold(0xcbf2_9ce4_8422_2325, |h, &b| {
        (h ^ u64::from(b)).wrapping_mul(0x0000_0100_0000_01b3)
    })
}

impl World {
    /// The whole world as bytes (MessagePack, after [`SNAPSHOT_MAGIC`] and before the body's
    /// 8-byte checksum): every physics set, the wheel states, sensors, noise generator, contact
    /// bookkeeping and the moving obstacles' motion states (legs, waypoint clocks, random-walk
    /// generators). [`World::restore`] reads it back into a world that continues bit for bit.
    pub fn snapshot(&self) -> Result<Vec<u8>, WorldError> {
        let mut bytes = SNAPSHOT_MAGIC.to_vec();
        rmp_serde::encode::write(&mut bytes, self)
            .map_err(|e| WorldError::Snapshot(format!("cannot serialise the world: {e}")))?;
        let sum = checksum(&bytes[SNAPSHOT_MAGIC.len()..]);
        bytes.extend_from_slice(&sum.to_le_bytes());
        Ok(bytes)
    }

    /// The world saved by [`World::snapshot`]; garbage, truncated, altered or foreign bytes
    /// are an error naming what was wrong, never a panic: bytes cut or altered after they were
    /// written fail the checksum before rapier reads them.
    pub fn restore(bytes: &[u8]) -> Result<World, WorldError> {
        let body = bytes
            .strip_prefix(&SNAPSHOT_MAGIC[..])
            .ok_or_else(|| WorldError::Snapshot("missing the world snapshot signature".into()))?;
        let Some((body, sum)) = body.split_last_chunk::<8>() else {
            return Err(WorldError::Snapshot(
                "truncated world snapshot (no checksum)".into(),
            ));
        };
        if checksum(body) != u64::from_le_bytes(*sum) {
            return Err(WorldError::Snapshot(
                "corrupt world snapshot: the checksum does not match (the bytes were cut or \
                 altered)"
                    .into(),
            ));
        }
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
