//! A cloned world and a world restored from its snapshot continue exactly as the original:
//! the determinism of the simulation is the independent truth (the same state stepped with the
//! same inputs gives the same bits), so any part of the state the copy loses (a contact
//! manifold's warm-start impulse, a wheel speed, the noise generator, the scan schedule) shows
//! up as a difference in the poses, ranges or contact forces that follow.
use rapier_world::{Arena, Obstacle, SensorParams, World, WorldDescription};

const DT: f64 = 1e-3;

/// A robot in a walled arena that drives into a box, turns against it and scrapes along a
/// wall, with noisy sensors at 50 Hz: contacts, warm starts, noise and scans all matter.
fn world() -> World {
    World::new(&WorldDescription {
        arena: Some(Arena {
            x_min: -2.0,
            y_min: -2.0,
            x_max: 3.0,
            y_max: 2.0,
            wall_thickness: 0.1,
        }),
        obstacles: vec![Obstacle::Box {
            name: Some("crate".into()),
            center: [1.6, 0.2],
            half_extents: [0.3, 0.4],
            angle: 0.4,
            motion: None,
        }],
        sensors: SensorParams {
            count: 12,
            noise_std: 0.01,
            seed: 7,
            rate: 50.0,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    })
    .unwrap()
}

/// Wheel inputs at step n: forward, a push into the crate, a turn, then a run at the wall.
fn inputs(n: usize) -> (f64, f64) {
    match n {
        0..1500 => (4.0, 4.0),
        1500..2500 => (6.0, 2.0),
        2500..3500 => (-1.0, 3.0),
        _ => (5.0, 4.5),
    }
}

/// Everything observable after a step, as bits.
fn observe(w: &World) -> Vec<u64> {
    let pose = w.pose();
    let mut bits = vec![
        pose.x.to_bits(),
        pose.y.to_bits(),
        pose.theta.to_bits(),
        w.forward_speed().to_bits(),
        w.omega().to_bits(),
        w.contact_force().to_bits(),
        w.min_clearance().to_bits(),
        w.scan_index(),
    ];
    bits.extend(w.wheel_speeds().iter().map(|x| x.to_bits()));
    bits.extend(w.ranges().iter().map(|x| x.to_bits()));
    bits
}

fn run(w: &mut World, from: usize, to: usize) -> Vec<Vec<u64>> {
    (from..to)
        .map(|n| {
            let (ur, ul) = inputs(n);
            w.step(ur, ul, DT).unwrap();
            observe(w)
        })
        .collect()
}

#[test]
fn a_clone_and_a_restored_snapshot_continue_bit_for_bit() {
    let mut original = world();
    // Into contact with the crate before the copies are taken (warm starts are live).
    run(&mut original, 0, 1800);
    assert!(
        original
            .drain_events()
            .iter()
            .any(|e| matches!(e, rapier_world::WorldEvent::CollisionStarted { .. })),
        "the scenario must be in contact before the copies are taken"
    );
    let mut cloned = original.clone();
    let bytes = original.snapshot().unwrap();
    let mut restored = World::restore(&bytes).unwrap();
    let expected = run(&mut original, 1800, 5000);
    assert!(run(&mut cloned, 1800, 5000) == expected, "clone diverged");
    assert!(
        run(&mut restored, 1800, 5000) == expected,
        "restored snapshot diverged"
    );
    // A snapshot of a restored world restores again and keeps going with the original.
    let mut again = World::restore(&restored.snapshot().unwrap()).unwrap();
    assert!(
        run(&mut again, 5000, 5600) == run(&mut original, 5000, 5600),
        "second-generation snapshot"
    );
}

#[test]
fn garbage_truncated_and_foreign_snapshots_are_refused_with_a_message() {
    let mut w = world();
    run(&mut w, 0, 100);
    let bytes = w.snapshot().unwrap();
    for cut in [0, 4, 8, 9, bytes.len() / 3, bytes.len() - 1] {
        let e = World::restore(&bytes[..cut]).unwrap_err().to_string();
        assert!(e.contains("snapshot"), "cut at {cut}: {e}");
    }
    let e = World::restore(b"FOPIDFMU\x01\x00").unwrap_err().to_string();
    assert!(e.contains("signature"), "{e}");
    let mut flipped = bytes.clone();
    for b in flipped.iter_mut().skip(8).step_by(97) {
        *b ^= 0x5a;
    }
    // Either refused or read as something; never a panic.
    let _ = World::restore(&flipped);
}
