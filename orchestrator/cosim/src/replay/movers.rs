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

#[cfg(test)]
mod tests {
    use super::*;

    /// The premise: the movers of the moving-obstacles example move the same, bit for bit,
    /// whether the robot drives (here straight ahead, into the ball's way) or stands.
    #[test]
    fn movers_do_not_depend_on_the_robot() {
        let path = concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/../scenarios/examples/moving_obstacles.toml"
        );
        let scenario = Scenario::load(path).unwrap();
        let h = scenario.communication_step;
        let times: Vec<f64> = (0..=120).map(|k| (k * 100) as f64 * h).collect();
        let idle = mover_tracks(&scenario, &times).unwrap();
        assert_eq!(idle.len(), 3, "ball, cart, walker");
        let mut world = World::new(&scenario.world_description()).unwrap();
        let mut steps = 0;
        for (k, &t) in times.iter().enumerate() {
            while (steps as f64) * h < t - 1e-12 {
                world.step(3.0, 3.0, h).unwrap();
                steps += 1;
            }
            for (track, (_, pose, _)) in idle.iter().zip(world.moving_obstacles()) {
                assert_eq!(
                    (track.x[k], track.y[k]),
                    (pose.x, pose.y),
                    "{} at {t} s",
                    track.name
                );
            }
        }
        assert!(world.pose().x > 1.0, "the robot drove");
    }
}
