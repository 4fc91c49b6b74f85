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

/// The paper's robot at the origin facing −x, told to stand (`[reference.linear]` with
/// v_d = 0 and θ_d = π/m = π), in an arena with a disc (r = 0.2 m) on a waypoint loop that
/// drives into its front at 0.5 m/s and back: from (−1.5, 0) to (−0.3, 0) and back, so it
/// touches the chassis (0.42 m) at (1.5 − 0.62)/0.5 = 1.76 s, pushes the robot back until it
/// turns at 1.2/0.5 = 2.4 s, and is back at the robot only after the loop's period of 4.8 s
/// (at 6.56 s). `velocity` is appended to `[velocity]`.
fn pushed(velocity: &str) -> Scenario {
    let gains = builtin_gain_tables().trim_start().replacen(
        "[velocity]\n",
        &format!("[velocity]\n{velocity}"),
        1,
    );
    let text = format!(
        r#"
name = "pushed"
duration = 6.5
plant = "rapier"

[reference.linear]
v_d = 0.0
m = 1.0

[initial]
theta = 3.141592653589793

[world]
arena = {{ x_min = -3.0, y_min = -2.0, x_max = 2.0, y_max = 2.0 }}

[[world.obstacles]]
shape = "circle"
name = "cart"
center = [-1.5, 0.0]
radius = 0.2
motion = {{ kind = "waypoints", points = [[-0.3, 0.0]], speed = 0.5 }}

{gains}
"#
    );
    Scenario::from_toml(&text, "pushed").expect("the test scenario reads")
}

/// The largest |v| of the run from `from` s on, m/s.
fn largest_speed_after(s: &Scenario, from: f64) -> f64 {
    let r = s.clone().resolve("pushed").expect("resolves");
    let mut m = master::from_scenario(&r, &Controllers::InProcess).expect("master builds");
    let mut largest = 0.0f64;
    m.run(
        RunOptions {
            record_every: 1,
            cost_bound: None,
            goal_hold: None,
        },
        &mut |rec| {
            if rec.time >= from {
                largest = largest.max(rec.plant.v.abs());
            }
            Ok(())
        },
    )
    .expect("the run ends");
    largest
}

#[test]
fn in_a_world_with_movers_the_velocity_loop_is_bounded_and_a_pushed_robot_stands_still() {
    let bounded = pushed("");
    let share = bounded.grip_share().expect("rapier plant without a motor");
    let (velocity, azimuth) = bounded.controllers().unwrap();
    // The paper's robot on μ = 0.8, g = 9.81 (crate::grip): u_grip = μ M g r/(2k) =
    // 0.8·24·9.81·0.057/3.4 = 3.1576, α_v = M r²/(M r² + 2 I_w) = 0.077976/0.117576 = 0.66320,
    // α_φ = 0.0015374/0.0066696 = 0.23051; a_φ = u_grip/(2 α_φ) = 6.8492 and the rest of the
    // grip, a_v = (u_grip − α_φ a_φ)/α_v = 1.5788/0.66320 = 2.3806.
    assert!((azimuth.u_max - 6.8492).abs() < 1e-3, "{}", azimuth.u_max);
    assert!((velocity.u_max - 2.3806).abs() < 1e-3, "{}", velocity.u_max);
    assert_eq!(velocity.u_min, -velocity.u_max);
    assert_eq!(share.velocity, Some(velocity.u_max));
    // Without the mover the velocity loop keeps its table's limit: none.
    let mut still = bounded.clone();
    still.world.as_mut().unwrap().obstacles.clear();
    assert_eq!(still.controllers().unwrap().0.u_max, 1e12);

    // One second after the mover turned back, the bounded robot stands: slower than the
    // world's PASSIVE_SPEED, so a mover arriving then meets a robot at rest. The unlimited
    // loop (the table's own u_min/u_max = ∓1e12) wound up during the push, and its
    // fractional integral, unwinding along its power-law memory, still drives the robot.
    let at_rest = largest_speed_after(&bounded, 3.4);
    let creeping = largest_speed_after(&pushed("u_min = -1e12\nu_max = 1e12\n"), 3.4);
    println!("after the push: max |v| = {at_rest:.4} m/s bounded, {creeping:.4} m/s unlimited");
    assert!(at_rest < rapier_world::PASSIVE_SPEED, "{at_rest} m/s");
    assert!(creeping > rapier_world::PASSIVE_SPEED, "{creeping} m/s");
}
