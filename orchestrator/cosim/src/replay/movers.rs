//! The moving obstacles' centres at the replay's rows. The trajectory does not record them,
//! but a mover's motion does not depend on the robot (a kinematic body: it pushes the robot
//! and never bounces off it, `rapier_world`'s movers), so the scenario's world stepped on the
//! run's communication-step grid with the wheels idle moves every mover exactly as it moved in
//! the run: its centre after n steps is the run's at t_n = n·h.
use rapier_world::World;

use fopid_robot::scenario::{PlantKind, Scenario};

/// One moving obstacle's centre at each embedded row.
#[derive(Debug, Clone, PartialEq)]
pub struct MoverTrack {
    /// Its index in the scenario's obstacles.
    pub index: usize,
    /// Its display name.
    pub name: String,
    /// Centre x at each embedded row, m.
    pub x: Vec<f64>,
    /// Centre y at each embedded row, m.
    pub y: Vec<f64>,
}

/// The movers of `scenario` at `times` (ascending; each a multiple n·h of the communication
/// step h, as the trajectory's rows are), by stepping its world with zero wheel inputs; empty
/// for a world without movers or the paper's plant. The world's own error when it cannot be
/// built or stepped.
pub fn mover_tracks(
    scenario: &Scenario,
    times: &[f64],
) -> Result<Vec<MoverTrack>, rapier_world::WorldError> {
    let desc = scenario.world_description();
    if scenario.plant != PlantKind::Rapier || !desc.obstacles.iter().any(|o| o.motion().is_some()) {
        return Ok(Vec::new());
    }
    let mut world = World::new(&desc)?;
    let h = scenario.communication_step;
    let mut tracks: Vec<MoverTrack> = world
        .moving_obstacles()
        .map(|(index, _, _)| MoverTrack {
            index,
            name: desc.obstacles[index].display_name(index),
            x: Vec::with_capacity(times.len()),
            y: Vec::with_capacity(times.len()),
        })
        .collect();
    let mut steps: u64 = 0;
    for &t in times {
        let n = (t / h).round().max(0.0) as u64;
        while steps < n {
            world.step(0.0, 0.0, h)?;
            steps += 1;
        }
        for (track, (_, pose, _)) in tracks.iter_mut().zip(world.moving_obstacles()) {
            track.x.push(pose.x);
            track.y.push(pose.y);
        }
    }
    Ok(tracks)
}
