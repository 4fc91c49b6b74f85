//! Helpers shared by rapier-world's integration tests: each test file that needs one includes
//! this module (`mod common;`).
#![allow(dead_code)]

use std::ops::Range;

use rapier_world::{Arena, Obstacle, SensorParams, World, WorldDescription};

/// The step of [`observed_run`], s.
pub const STEP: f64 = 1e-3;

/// A world of `arena` and `obstacles`, the robot at rest at the origin, seen by `count` rays
/// with σ = 0.01 m range noise (stream `seed`) at 50 scans a second; the rest as the defaults.
pub fn noisy_world(arena: Arena, obstacles: Vec<Obstacle>, count: usize, seed: u64) -> World {
    World::new(&WorldDescription {
        arena: Some(arena),
        obstacles,
        sensors: SensorParams {
            count,
            noise_std: 0.01,
            seed,
            rate: 50.0,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    })
    .expect("the world builds")
}

/// Everything observable of `w` after a step, as bits: the pose, speeds, contact force,
/// clearances, passive contacts, scan index, wheel speeds, the moving obstacles' poses and
/// velocities, and the ranges.
pub fn observe(w: &World) -> Vec<u64> {
    let pose = w.pose();
    let mut bits = vec![
        pose.x.to_bits(),
        pose.y.to_bits(),
        pose.theta.to_bits(),
        w.forward_speed().to_bits(),
        w.omega().to_bits(),
        w.contact_force().to_bits(),
        w.clearance().to_bits(),
        w.min_clearance().to_bits(),
        w.passive_collisions(),
        w.scan_index(),
    ];
    bits.extend(w.wheel_speeds().iter().map(|x| x.to_bits()));
    for (_, pose, v) in w.moving_obstacles() {
        bits.extend([pose.x, pose.y, v[0], v[1]].map(f64::to_bits));
    }
    bits.extend(w.ranges().iter().map(|x| x.to_bits()));
    bits
}

/// Steps `w` through the step numbers `steps` ([`STEP`] each) with the wheel inputs
/// `inputs(n)` and returns what is observable after every step ([`observe`]).
pub fn observed_run(
    w: &mut World,
    steps: Range<usize>,
    inputs: fn(usize) -> (f64, f64),
) -> Vec<Vec<u64>> {
    steps
        .map(|n| {
            let (ur, ul) = inputs(n);
            w.step(ur, ul, STEP).unwrap();
            observe(w)
        })
        .collect()
}

/// A clone of `original` and a world restored from its snapshot, stepped beside it through
/// `steps` with `inputs`, show exactly what it shows (the determinism of the simulation is the
/// truth: the same state stepped the same way gives the same bits). Returns the restored world.
pub fn assert_copies_continue(
    original: &mut World,
    steps: Range<usize>,
    inputs: fn(usize) -> (f64, f64),
) -> World {
    let mut cloned = original.clone();
    let mut restored = World::restore(&original.snapshot().unwrap()).unwrap();
    let expected = observed_run(original, steps.clone(), inputs);
    assert!(
        observed_run(&mut cloned, steps.clone(), inputs) == expected,
        "clone diverged"
    );
    assert!(
        observed_run(&mut restored, steps, inputs) == expected,
        "restored snapshot diverged"
    );
    restored
}

/// A world of `arena` and `obstacles`, the robot at rest at the origin (disc chassis 0.42 m),
/// no rays.
pub fn world(arena: Option<Arena>, obstacles: Vec<Obstacle>) -> World {
    World::new(&WorldDescription {
        arena,
        obstacles,
        sensors: SensorParams {
            count: 0,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    })
    .unwrap()
}

/// The mover of `world` at position `k` of [`World::moving_obstacles`]: centre and velocity.
pub fn mover(w: &World, k: usize) -> ([f64; 2], [f64; 2]) {
    let (_, pose, v) = w.moving_obstacles().nth(k).unwrap();
    ([pose.x, pose.y], v)
}

/// The TOML `[arena]` table of the square arena from (−h, −h) to (h, h), m (a table ends the
/// keys of the document's top level, so it follows them).
pub fn square_arena_toml(h: f64) -> String {
    format!(
        "[arena]\nx_min = {:?}\ny_min = {:?}\nx_max = {h:?}\ny_max = {h:?}\n",
        -h, -h
    )
}
