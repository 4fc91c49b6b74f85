//! Contacts with moving obstacles: passive when the mover drove into a robot standing still,
//! or rejoined such a contact while pushing the robot on (`ENCOUNTER_GAP`); the robot's when
//! it drove into the mover.
use rapier_world::{
    Chassis, ENCOUNTER_GAP, Motion, Obstacle, ObstacleRef, PASSIVE_SPEED, SensorParams, World,
    WorldDescription, WorldEvent,
};

mod common;
use common::mover;

const DT: f64 = 1e-3;

/// A world of the paper's robot at the origin facing +x, no arena, no sensors.
fn world(obstacles: Vec<Obstacle>) -> World {
    common::world(None, obstacles)
}

#[test]
fn a_mover_driving_into_a_robot_at_rest_is_a_passive_contact() {
    // A disc at 2 m coming at 0.5 m/s touches the chassis (0.42 m) at (2 − 0.72) / 0.5 = 2.56 s.
    let mut w = world(vec![
        Obstacle::circle([2.0, 0.0], 0.3).moving(Motion::constant_velocity([-0.5, 0.0])),
    ]);
    let mut events = Vec::new();
    for _ in 0..3000 {
        w.step(0.0, 0.0, DT).unwrap();
        events.extend(w.drain_events());
    }
    match &events[..] {
        [
            WorldEvent::CollisionStarted {
                obstacle,
                passive,
                time,
                ..
            },
            ..,
        ] => {
            assert_eq!(*obstacle, ObstacleRef::Obstacle(0));
            assert!(*passive, "the robot stood still");
            assert!((time - 2.56).abs() < 2e-3, "contact at {time}");
        }
        other => panic!("expected a collision start, got {other:?}"),
    }
    assert_eq!(w.passive_collisions(), 1);
    // The mover pushes the robot (a kinematic body does not yield).
    assert!(w.pose().x < -0.1, "{:?}", w.pose());
}

#[test]
fn a_mover_pushing_a_braking_robot_is_one_passive_encounter() {
    // A disc drives into the side of a robot, 0.35 m ahead of its centre, while the robot
    // brakes on its wheels against the push (torques −K·v). Shoved sideways and round against
    // the wheels' grip, the robot parts from it and
    // the mover catches up, again and again: every one of these collision starts rejoins the
    // passive encounter (ENCOUNTER_GAP), also those the robot is moving at.
    let mut w = world(vec![
        Obstacle::circle([0.35, 2.0], 0.2).moving(Motion::constant_velocity([0.0, -0.5])),
    ]);
    let brake = |w: &World| -30.0 * w.forward_speed();
    let mut starts = Vec::new();
    let mut last_end = None;
    for _ in 0..8000 {
        // The disc's footprint speed (PASSIVE_SPEED: its turning does not count).
        let speed = w.velocity()[0].hypot(w.velocity()[1]);
        let u = brake(&w);
        w.step(u, u, DT).unwrap();
        for e in w.drain_events() {
            match e {
                WorldEvent::CollisionStarted { time, passive, .. } => {
                    starts.push((time, passive, speed))
                }
                WorldEvent::CollisionStopped { time, .. } => last_end = Some(time),
            }
        }
    }
    assert!(
        starts.len() > 2,
        "the push parts and rejoins them: {starts:?}"
    );
    assert!(starts.iter().all(|s| s.1), "{starts:?}");
    assert!(
        starts[1..].iter().any(|s| s.2 >= PASSIVE_SPEED),
        "a rejoining start at which the robot moved (the rule is what makes it passive): \
         {starts:?}"
    );
    assert_eq!(w.passive_collisions(), starts.len() as u64);
    // The mover stops; the robot backs off, stands more than ENCOUNTER_GAP, then drives into
    // it: a new encounter, and the robot's.
    w.set_obstacle_motion(false);
    for k in 0..5000 {
        let u = if k < 1000 { -3.0 } else { brake(&w) };
        w.step(u, u, DT).unwrap();
        for e in w.drain_events() {
            if let WorldEvent::CollisionStopped { time, .. } = e {
                last_end = Some(time);
            }
        }
    }
    let parted = last_end.expect("the contact ended");
    assert!(w.time() - parted > ENCOUNTER_GAP, "parted at {parted} s");
    let mut active = None;
    for _ in 0..6000 {
        w.step(3.0, 3.0, DT).unwrap();
        for e in w.drain_events() {
            if let WorldEvent::CollisionStarted { passive, .. } = e {
                active.get_or_insert(passive);
            }
        }
    }
    assert_eq!(
        active,
        Some(false),
        "the robot drove into the standing mover"
    );
}

#[test]
fn a_robot_driving_into_a_standing_mover_is_an_active_contact() {
    let mut w = world(vec![
        Obstacle::circle([2.0, 0.0], 0.3).moving(Motion::constant_velocity([-0.5, 0.0])),
    ]);
    w.set_obstacle_motion(false);
    assert!(!w.obstacle_motion());
    let mut events = Vec::new();
    for _ in 0..6000 {
        w.step(3.0, 3.0, DT).unwrap();
        events.extend(w.drain_events());
    }
    // Motion off: it stood where it started.
    let (p, v) = mover(&w, 0);
    assert_eq!((p, v), ([2.0, 0.0], [0.0, 0.0]));
    match &events[..] {
        [WorldEvent::CollisionStarted { passive, .. }, ..] => assert!(!passive),
        other => panic!("expected a collision start, got {other:?}"),
    }
    assert_eq!(w.passive_collisions(), 0);
}

/// The first collision start of a mover at 0.5 m/s coming from 2 m at a robot of `chassis`
/// that turns in place (u_r = −u_l) from the start.
fn first_start_turning(chassis: Chassis) -> (bool, f64) {
    let mut w = World::new(&WorldDescription {
        arena: None,
        obstacles: vec![
            Obstacle::circle([2.0, 0.0], 0.3).moving(Motion::constant_velocity([-0.5, 0.0])),
        ],
        sensors: SensorParams {
            count: 0,
            ..SensorParams::default()
        },
        chassis,
        ..WorldDescription::default()
    })
    .unwrap();
    for _ in 0..5000 {
        let omega = w.omega();
        w.step(1.0, -1.0, DT).unwrap();
        for e in w.drain_events() {
            if let WorldEvent::CollisionStarted { passive, .. } = e {
                return (passive, omega);
            }
        }
    }
    panic!("no contact");
}

#[test]
fn a_disc_turning_in_place_stands_still_and_a_box_does_not() {
    // Turning in place, a disc covers the same ground: a mover that drives into it is the
    // mover's contact. A box's corners sweep round: its turn moves its footprint.
    let (passive, omega) = first_start_turning(Chassis::Disc { radius: 0.42 });
    assert!(omega.abs() * 0.42 > PASSIVE_SPEED, "it turned: ω = {omega}");
    assert!(passive, "a turning disc is hit standing");
    let (passive, omega) = first_start_turning(Chassis::Box {
        half_length: 0.3,
        half_width: 0.2,
    });
    assert!(
        omega.abs() * 0.3606 > PASSIVE_SPEED,
        "it turned: ω = {omega}"
    );
    assert!(!passive, "a turning box's corners moved");
}
