//! A moving obstacle in the rapier world: a disc at constant velocity crosses the robot's
//! straight way to its goal. With the prediction on, the robot gives way and reaches the goal
//! without a contact; with `predict_motion = false` (the static check alone) the same run
//! touches (rapier's contact events).

use fopid_cosim::master::{self, Controllers, RunOptions, RunSummary, Stop};
use fopid_robot::scenario::Scenario;

use crate::common::builtin_gain_tables;

/// The paper's 0.84 m disc robot from (0, 0) to (6, 0) at 0.25 m/s; a disc of radius 0.3 m
/// starts at (3, 3) and drives at (0, −0.3) m/s: it crosses y = 0 at t = 10 s, when the robot
/// driving straight on at 0.25 m/s would be at x ≈ 2.5 (its front at 2.9, in the mover's lane
/// x ∈ [2.7, 3.3]). The arena is 10 m × 10 m: the mover bounces off its south wall at
/// t ≈ 25 s and crosses the line again at t ≈ 38 s, long after the robot has passed.
const CROSSING: &str = r#"
name = "crossing_mover"
description = "a disc at 0.3 m/s crossing the robot's straight way"
duration = 60.0
communication_step = 0.001
plant = "rapier"

[reference.waypoints]
waypoints = [[6.0, 0.0]]
cruise_speed = 0.25

[world]
arena = { x_min = -2.0, y_min = -5.0, x_max = 8.0, y_max = 5.0 }

[[world.obstacles]]
shape = "circle"
name = "mover"
center = [3.0, 4.1]
radius = 0.3
motion = { kind = "constant_velocity", velocity = [0.0, -0.3] }

[world.sensors]
count = 180
fov = 6.248278722139463
max_range = 4.0

[avoidance]
safety_margin = 0.1

[navigation]
predict_motion = PREDICT

[goal]
tolerance = 0.1

"#;

/// [`CROSSING`] with the prediction on or off.
fn crossing(predict: bool) -> RunSummary {
    run(&CROSSING.replace("PREDICT", if predict { "true" } else { "false" }))
}

/// The scenario `text` with the built-ins' gains, run to its goal (held 1 s) or its end.
fn run(text: &str) -> RunSummary {
    let text = format!("{text}{}", builtin_gain_tables());
    let scenario = Scenario::from_toml(&text, "crossing_mover").expect("the scenario parses");
    let resolved = scenario.resolve("crossing_mover").expect("it resolves");
    let mut m = master::from_scenario(&resolved, &Controllers::InProcess).expect("master builds");
    m.run(
        RunOptions {
            record_every: 0,
            cost_bound: None,
            goal_hold: Some(1.0),
        },
        &mut |_| Ok(()),
    )
    .expect("the run ends without an error")
}

/// The contacts (robot-caused and passive) of a run and whether it reached its goal.
fn outcome(s: &RunSummary) -> (u64, bool, Option<String>) {
    let contacts = s.contacts.as_ref().expect("a rapier run counts contacts");
    let reached = s.goal.as_ref().is_some_and(|g| g.reached);
    let first = contacts
        .first_collision
        .as_ref()
        .map(|(_, name)| name.clone());
    (contacts.collisions, reached, first)
}

/// The disc crossing the straight way: with the prediction the robot waits for it and reaches
/// the goal without a contact; with the static check alone the same run drives into it (the
/// first contact is the mover's, so the difference is the prediction's).
#[test]
fn the_robot_gives_way_to_a_crossing_mover_only_when_it_predicts_it() {
    let (contacts, reached, first) = outcome(&crossing(true));
    assert_eq!(
        (contacts, reached),
        (0, true),
        "with prediction: first contact {first:?}"
    );
    let s = crossing(false);
    let (contacts, _, first) = outcome(&s);
    assert!(
        contacts > 0,
        "the static check alone never touched the mover: {s:?}"
    );
    assert_eq!(first.as_deref(), Some("mover"));
}

/// A disc coming head-on along the robot's line at 0.3 m/s (closing at 0.55 m/s): with the
/// prediction the robot steps aside around the mover's swept region and reaches the goal
/// without a contact; without it, it drives into the disc.
#[test]
fn the_robot_steps_aside_from_a_head_on_mover_only_when_it_predicts_it() {
    let head_on = |predict: bool| {
        CROSSING
            .replace("PREDICT", if predict { "true" } else { "false" })
            .replace("center = [3.0, 4.1]", "center = [5.0, 0.0]")
            .replace("velocity = [0.0, -0.3]", "velocity = [-0.3, 0.0]")
    };
    let (contacts, reached, first) = outcome(&run(&head_on(true)));
    assert_eq!(
        (contacts, reached),
        (0, true),
        "with prediction: first contact {first:?}"
    );
    let (contacts, _, first) = outcome(&run(&head_on(false)));
    assert!(
        contacts > 0,
        "the static check alone never touched the head-on mover"
    );
    assert_eq!(first.as_deref(), Some("mover"));
}

/// [`CROSSING`] with its goal moved to (5, 0), between two fixed boxes 0.8 m apart, where the
/// 0.84 m disc robot cannot stand, the mover starting at (2, 3) (3.6 m from the robot, in
/// view) and 90 s to run. The mover makes the navigator look again before it reports (the weak cells
/// of the whole map forgotten, the cells around the goal that the latest scan does not hit
/// forgotten too, and a wait at rest of 5 s each time, up to three times), but the boxes'
/// cells that its scans hit stay, so the goal is still reported in collision, and the waits
/// leave the mover no way to find the robot moving.
fn goal_between_boxes() -> String {
    let boxes: String = [0.6, -0.6]
        .iter()
        .map(|y| {
            format!(
                "[[world.obstacles]]\nshape = \"box\"\ncenter = [5.0, {y}]\nhalf_extents = [0.3, 0.2]\n\n"
            )
        })
        .collect();
    CROSSING
        .replace("PREDICT", "true")
        .replace("center = [3.0, 4.1]", "center = [2.0, 3.0]")
        .replace("duration = 60.0", "duration = 90.0")
        .replace("waypoints = [[6.0, 0.0]]", "waypoints = [[5.0, 0.0]]")
        .replace(
            "[[world.obstacles]]",
            &format!("{boxes}[[world.obstacles]]"),
        )
}

/// The goal of [`goal_between_boxes`] is reported in collision after the waits, with no
/// robot-caused contact. Without the bound of three clearings a run, the cells forgotten out
/// of view came back as the robot drove nearer, each plan found reset the verifications, and
/// the run reached its 90 s without a report.
#[test]
fn a_goal_the_robot_cannot_stand_on_is_still_reported_in_a_world_with_a_mover() {
    let s = run(&goal_between_boxes());
    let Stop::Unreachable { time, reason } = &s.stop else {
        panic!("the goal between the boxes was not reported: {:?}", s.stop);
    };
    assert!(reason.contains("goal is in collision"), "{reason}");
    let contacts = s.contacts.as_ref().expect("a rapier run counts contacts");
    let passive = contacts.passive_collisions.unwrap_or(0);
    assert_eq!(
        contacts.collisions, passive,
        "a robot-caused contact: {contacts:?}"
    );
    // The mover is in view from the start (3.6 m away), so the three looks again, each a
    // 5 s wait at rest, all come before the report.
    assert!(
        *time >= 15.0,
        "reported at t = {time} s, before three waits of 5 s"
    );
}
