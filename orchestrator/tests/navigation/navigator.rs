//! The navigator: a clear straight line passes the reference through bit for bit, a stalled
//! robot starts a recovery after the stall time, a wall seen across the line is planned around.

use std::f64::consts::TAU;

use fopid_navigation::avoidance::AvoidanceParams;
use fopid_navigation::{MapSource, NavigationSpec, Navigator};
use fopid_robot::plant::{PlantOutputs, Sensing};
use rapier_world::{Pose, WorldDescription};

use super::square_arena;

/// A 0.84 m disc robot at the origin facing +x in an empty 10 m arena, 72 rays all round.
fn open_world() -> WorldDescription {
    WorldDescription {
        arena: Some(square_arena(5.0)),
        sensors: rapier_world::SensorParams {
            count: 72,
            fov: TAU * 71.0 / 72.0,
            ..Default::default()
        },
        ..WorldDescription::default()
    }
}

fn towards(target: [f64; 2]) -> fopid_robot::reference::ReferenceSample {
    fopid_robot::reference::ReferenceSample {
        v_d: 0.25,
        theta_d: target[1].atan2(target[0]),
        x_ref: target[0],
        y_ref: target[1],
    }
}

/// A navigator of the default spec on `map` towards `target`.
pub(super) fn navigator(world: &WorldDescription, map: MapSource, target: [f64; 2]) -> Navigator {
    Navigator::new(
        NavigationSpec {
            map,
            ..NavigationSpec::default()
        },
        AvoidanceParams::default(),
        world,
        &[target],
    )
    .unwrap()
}

/// With nothing near the straight line, the navigator returns the reference bit for bit on
/// either map, at every step (the property that keeps obstacle-free runs unchanged).
#[test]
fn a_clear_straight_line_passes_the_reference_through_bit_for_bit() {
    let world = open_world();
    let target = [3.0, 0.4];
    for map in [MapSource::Known, MapSource::Sensed] {
        let mut nav = navigator(&world, map, target);
        let angles = world.sensors.ray_angles();
        let ranges = vec![world.sensors.max_range; angles.len()];
        for n in 0..200 {
            let x = 0.01 * n as f64;
            let o = PlantOutputs {
                x,
                y: 0.0,
                theta: 0.1,
                v: 0.25,
                omega: 0.0,
            };
            let base = towards([target[0] - x, target[1]]);
            let base = fopid_robot::reference::ReferenceSample {
                x_ref: target[0],
                y_ref: target[1],
                ..base
            };
            let sensing = Sensing {
                ranges: &ranges,
                ray_angles: &angles,
                scan_pose: Pose {
                    x,
                    y: 0.0,
                    theta: 0.1,
                },
                scan_index: n / 50,
                max_range: world.sensors.max_range,
                body_radius: 0.42,
            };
            let c = nav.command(n as f64 * 1e-3, &base, &o, Some(&sensing));
            assert_eq!(c.sample, base, "{map:?} step {n}");
            assert!(!c.steering);
        }
    }
}

/// A robot that does not move while the reference asks it to: after `stall_time` without
/// `progress_distance` of progress (and not before) one recovery starts, and the robot is
/// told to stop or turn (never to drive on).
#[test]
fn the_recovery_starts_when_progress_stalls_for_stall_time() {
    let world = open_world();
    let target = [3.0, 0.0];
    let spec = NavigationSpec::default();
    let mut nav = navigator(&world, MapSource::Known, target);
    let o = PlantOutputs::default();
    let h = 1e-3;
    let mut started = None;
    for n in 0..((spec.stall_time + 2.0) / h) as u64 {
        let t = n as f64 * h;
        let c = nav.command(t, &towards(target), &o, None);
        if started.is_none() && nav.summary().recoveries == 1 {
            started = Some(t);
            assert_eq!(c.sample.v_d, 0.0);
        }
    }
    let t = started.expect("a recovery started");
    // The stall clock starts at t = 0 and is checked every 50 ms.
    assert!(
        t > spec.stall_time && t <= spec.stall_time + 0.05 + 1e-9,
        "recovery at {t} s"
    );
}

/// The sensed map starts empty: the robot heads straight for the goal. A scan showing a wall
/// across the straight line makes the navigator plan around it, and every point of the plan
/// (checked every 1 cm) keeps the disc plus the safety margin off every point the scan saw.
#[test]
fn a_wall_seen_across_the_line_is_planned_around() {
    let world = open_world();
    let target = [4.0, 0.0];
    let mut nav = navigator(&world, MapSource::Sensed, target);
    // A wall x ∈ [1.9, 2.1], y ∈ [−1.5, 1.5]; rays cast analytically against its west face.
    let angles = world.sensors.ray_angles();
    let ranges: Vec<f64> = angles
        .iter()
        .map(|&a| {
            let (s, c) = a.sin_cos();
            if c <= 0.0 {
                return world.sensors.max_range;
            }
            let r = 1.9 / c;
            if (r * s).abs() <= 1.5 && r < world.sensors.max_range {
                r
            } else {
                world.sensors.max_range
            }
        })
        .collect();
    let o = PlantOutputs::default();
    let sensing = Sensing {
        ranges: &ranges,
        ray_angles: &angles,
        scan_pose: Pose::default(),
        scan_index: 0,
        max_range: world.sensors.max_range,
        body_radius: 0.42,
    };
    let c = nav.command(0.0, &towards(target), &o, Some(&sensing));
    assert!(c.steering);
    let summary = nav.summary();
    let plan = summary.plans.last().expect("a plan");
    let path = nav.path().expect("following a plan");
    assert_eq!(path.first(), Some(&[0.0, 0.0]));
    let end = path.last().unwrap();
    assert!((end[0] - target[0]).hypot(end[1] - target[1]) < 0.05);
    // What the scan saw of the wall: its hit points (the map knows no more than these).
    let hits: Vec<[f64; 2]> = ranges
        .iter()
        .zip(&angles)
        .filter(|(r, _)| **r < world.sensors.max_range)
        .map(|(r, a)| [r * a.cos(), r * a.sin()])
        .collect();
    assert!(hits.len() > 10);
    let box_distance = |p: [f64; 2]| {
        hits.iter()
            .map(|h| (h[0] - p[0]).hypot(h[1] - p[1]))
            .fold(f64::INFINITY, f64::min)
    };
    let need = 0.42 + AvoidanceParams::default().safety_margin;
    for w in path.windows(2) {
        let len = (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]);
        for k in 0..=(len / 0.01).ceil() as usize {
            let u = (k as f64 * 0.01 / len).min(1.0);
            let p = [
                w[0][0] + u * (w[1][0] - w[0][0]),
                w[0][1] + u * (w[1][1] - w[0][1]),
            ];
            assert!(
                box_distance(p) >= need,
                "{p:?} is {} m off",
                box_distance(p)
            );
        }
    }
    assert!(
        plan.length > 4.0 + 0.5,
        "around the wall: {} m",
        plan.length
    );
}
