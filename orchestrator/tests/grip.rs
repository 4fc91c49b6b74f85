//! The heading loop's default output limit from the wheels' grip (`fopid_robot::grip`), in the
//! rapier world: a box robot given the template's controller gains, which set no limits, turns
//! in place towards a goal behind it without spinning; the same gains with the limit lifted
//! spin it.
//!
//! The bound checked is eq. 14's: without slip the yaw rate obeys ω̇ = a2 ω + b2 (u_r − u_l),
//! so with |u_φ| ≤ a_φ it can never exceed the free yaw rate 2 b2 a_φ / |a2| from rest. A
//! robot whose wheels slide is not bound by it: its wheels spin up freely and the friction
//! force μN, not the input, drives the chassis.
//!
//! `cargo test --release -p fopid-orchestrator --test suite grip::`.
use fopid_cosim::master::{self, Controllers, RunOptions};
use fopid_robot::grip::Grip;
use fopid_robot::scenario::Scenario;

use crate::common::builtin_gain_tables;

/// The box robot of `pillar_field_box` (its `[robot]`, chassis and sensors) in an empty
/// arena, facing +x, with a goal 2 m behind it, and the template's (`square_obstacles`)
/// controller tables, which set no output limits. `extra` is appended to `[azimuth]`.
fn turn_around(extra: &str) -> Scenario {
    let text = format!(
        r#"
name = "turn_around"
duration = 30.0
plant = "rapier"

[reference.waypoints]
waypoints = [[-2.0, 0.0]]
cruise_speed = 0.25
switch_radius = 0.2
slow_radius = 0.5
stop_radius = 0.01

[robot]
M = 17.0
Iv = 0.6304166666666666
l = 0.185
r = 0.098

[world]
chassis = {{ kind = "box", half_length = 0.255, half_width = 0.215 }}
arena = {{ x_min = -4.0, y_min = -2.5, x_max = 2.0, y_max = 2.5 }}

[world.sensors]
count = 72
fov = 6.19591884457987
max_range = 3.5

[avoidance]
safety_margin = 0.05

[goal]
tolerance = 0.1

{gains}{extra}
"#,
        gains = builtin_gain_tables().trim_start(),
    );
    Scenario::from_toml(&text, "turn_around").expect("the test scenario reads")
}

/// (largest |ω| of the run, goal reached, collisions).
fn run(s: &Scenario) -> (f64, bool, u64) {
    let r = s.clone().resolve("turn_around").expect("resolves");
    let mut m = master::from_scenario(&r, &Controllers::InProcess).expect("master builds");
    let mut omega = 0.0f64;
    let summary = m
        .run(
            RunOptions {
                record_every: 1,
                cost_bound: None,
                goal_hold: None,
            },
            &mut |rec| {
                omega = omega.max(rec.plant.omega.abs());
                Ok(())
            },
        )
        .expect("the run ends");
    let reached = summary.goal.as_ref().is_some_and(|g| g.reached);
    let collisions = summary.contacts.as_ref().map_or(0, |c| c.collisions);
    (omega, reached, collisions)
}

#[test]
fn the_grip_limit_keeps_a_turn_in_place_from_spinning_the_box_robot() {
    let limited = turn_around("");
    let share = limited.grip_share().expect("rapier plant without a motor");
    let (_, azimuth) = limited.controllers().unwrap();
    assert_eq!(
        (azimuth.u_min, azimuth.u_max),
        (-share.azimuth, share.azimuth)
    );
    let w = limited.world_description();
    let g = Grip::new(&w);
    // a_φ = u_grip / (2 α_φ) = 3.8455 / (2 · 0.8170) = 2.353.
    assert!((share.azimuth - g.u_grip / (2.0 * g.alpha_phi)).abs() < 1e-12);
    assert!((share.azimuth - 2.353).abs() < 1e-3, "{}", share.azimuth);
    let p = &w.robot;
    let free_yaw_rate = 2.0 * p.b2() * share.azimuth / p.a2().abs();

    let (omega, reached, collisions) = run(&limited);
    assert!(reached, "the goal behind the robot is reached");
    assert_eq!(collisions, 0);
    assert!(
        omega <= free_yaw_rate,
        "max |ω| = {omega} rad/s above eq. 14's free yaw rate {free_yaw_rate} at |u_φ| ≤ {}",
        share.azimuth
    );

    // The same gains with the limit lifted: the turn asks far more than the grip, the wheels
    // slide and the heading loop spins the robot past what any gripping input allows.
    let unlimited = turn_around("u_min = -1e6\nu_max = 1e6\n");
    assert!(
        unlimited
            .grip_warnings()
            .iter()
            .any(|m| m.contains("[azimuth] u_min/u_max")),
        "{:?}",
        unlimited.grip_warnings()
    );
    let (spin, _, _) = run(&unlimited);
    println!(
        "turn in place: max |ω| = {omega:.3} rad/s with |u_φ| ≤ {:.3} (eq. 14 bound \
         {free_yaw_rate:.3}), {spin:.3} rad/s unlimited",
        share.azimuth
    );
    assert!(
        spin > free_yaw_rate,
        "without the limit max |ω| = {spin} rad/s stays below {free_yaw_rate}: the test \
         would not see a spin"
    );
}
