//! A cloned world and a world restored from its snapshot continue exactly as the original:
//! the determinism of the simulation is the independent truth (the same state stepped with the
//! same inputs gives the same bits), so any part of the state the copy loses (a contact
//! manifold's warm-start impulse, a wheel speed, the noise generator, the scan schedule) shows
//! up as a difference in the poses, ranges or contact forces that follow.
mod common;

use rapier_world::{Arena, Obstacle, World};

/// A robot in a walled arena that drives into a box, turns against it and scrapes along a
/// wall, with noisy sensors at 50 Hz: contacts, warm starts, noise and scans all matter.
fn world() -> World {
    let arena = Arena {
        x_min: -2.0,
        y_min: -2.0,
        x_max: 3.0,
        y_max: 2.0,
        wall_thickness: 0.1,
    };
    let crate_box = Obstacle::Box {
        name: Some("crate".into()),
        center: [1.6, 0.2],
        half_extents: [0.3, 0.4],
        angle: 0.4,
        motion: None,
    };
    common::noisy_world(arena, vec![crate_box], 12, 7)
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

#[test]
fn a_clone_and_a_restored_snapshot_continue_bit_for_bit() {
    let mut original = world();
    // Into contact with the crate before the copies are taken (warm starts are live).
    common::observed_run(&mut original, 0..1800, inputs);
    assert!(
        original
            .drain_events()
            .iter()
            .any(|e| matches!(e, rapier_world::WorldEvent::CollisionStarted { .. })),
        "the scenario must be in contact before the copies are taken"
    );
    let restored = common::assert_copies_continue(&mut original, 1800..5000, inputs);
    // A snapshot of a restored world restores again and keeps going with the original.
    let mut again = World::restore(&restored.snapshot().unwrap()).unwrap();
    assert!(
        common::observed_run(&mut again, 5000..5600, inputs)
            == common::observed_run(&mut original, 5000..5600, inputs),
        "second-generation snapshot"
    );
}

#[test]
fn garbage_truncated_and_foreign_snapshots_are_refused_with_a_message() {
    let mut w = world();
    common::observed_run(&mut w, 0..100, inputs);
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
