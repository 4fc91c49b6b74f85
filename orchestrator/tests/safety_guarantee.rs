//! The navigator's safety checks against rapier's contact events (the plant counts every
//! collision start of the chassis with an obstacle or wall): the box robot on the sensed map
//! in four cluttered worlds of navbench seed 0 (three of the BARN-density tier, one pillar
//! field) reaches the goal with no contact; with `[navigation] safety_check = false` (the
//! planner and the path follower alone) every one of the same runs touches a pillar.
//!
//! A box robot with no controller tables crosses a BARN-density world at 0.25 and 0.5 m/s, and
//! one whose pursuit cuts a corner into the last check's margin does not stand for good.
//!
//! `cargo test --release -p fopid-orchestrator --test suite safety_guarantee::`.
use fopid_navigation::MapSource;
use fopid_robot::scenario::Scenario;
use fopid_studies::navbench::{self, GeneratedWorld, RobotClass, RunRecord, Tier, generate};

/// Navbench seed 0's box-robot world `index` of `tier`, and its scenario on the sensed map.
fn box_world(tier: Tier, index: usize) -> (GeneratedWorld, Scenario) {
    let template = navbench::template().expect("the template loads");
    let world = generate::generate(RobotClass::Box, tier, 0, index).expect("world");
    let scenario = navbench::scenario_for(&world, MapSource::Sensed, &template).unwrap();
    (world, scenario)
}

/// Assert that `run` ended at its goal without an error and with no contact (`what` names it).
fn assert_reached_without_contact(run: &RunRecord, what: &str) {
    assert_eq!(run.error, None, "{what}");
    assert_eq!(run.collisions, 0, "{what}: contacts");
    assert!(
        run.reached,
        "{what}: goal not reached: {:?} m from it, {:?} recoveries",
        run.final_distance, run.recoveries
    );
}

/// The worlds: each touched with the checks off when this test was written (9, 1, 1 and 4
/// contacts).
const WORLDS: [(Tier, usize); 4] = [
    (Tier::Barn, 0),
    (Tier::Barn, 10),
    (Tier::Barn, 16),
    (Tier::Pillars, 5),
];

#[test]
fn the_checks_keep_the_robot_off_every_obstacle_and_without_them_it_touches() {
    for (tier, index) in WORLDS {
        let (world, checked) = box_world(tier, index);
        let on = navbench::run_one(&world, MapSource::Sensed, &checked);
        assert_reached_without_contact(&on, &format!("{} with the checks on", world.id));
        let mut unchecked = checked.clone();
        unchecked
            .navigation
            .as_mut()
            .expect("navbench scenarios navigate")
            .safety_check = false;
        let off = navbench::run_one(&world, MapSource::Sensed, &unchecked);
        assert!(
            off.collisions > 0,
            "{}: no contact with the checks off, so this world no longer shows what they prevent",
            world.id
        );
    }
}

/// A box robot with no controller tables at all (the FMUs' start values, the heading loop's
/// output limited by the grip) in a BARN-density world (navbench seed 0, box-barn-000, sensed
/// map) reaches the goal with no contact at the navbench cruise speed 0.25 m/s and at
/// 0.5 m/s.
#[test]
fn a_box_robot_without_controller_tables_crosses_a_barn_world_at_two_speeds() {
    use fopid_robot::gains::ControllerVariables;
    use fopid_robot::reference::ReferenceSpec;
    let (world, scenario) = box_world(Tier::Barn, 0);
    let optimal = world.label.optimal_length.expect("a solvable world");
    for speed in [0.25, 0.5] {
        let mut s = scenario.clone();
        s.velocity = ControllerVariables::default();
        s.azimuth = ControllerVariables::default();
        let ReferenceSpec::Waypoints { cruise_speed, .. } = &mut s.reference else {
            panic!("navbench runs follow waypoints")
        };
        *cruise_speed = speed;
        s.duration = navbench::time_limit(optimal, speed);
        let run = navbench::run_one(&world, MapSource::Sensed, &s);
        assert_reached_without_contact(&run, &format!("{speed} m/s"));
    }
}

/// A check that refuses the drive must not leave the robot standing for good. In navbench
/// seed 0's `box-pillars-012` (sensed map) the way back along the trail turns sharply beside a
/// pillar cluster; pure pursuit aims at the sharp vertex, and that chord passes the pillar
/// 4.5 cm outside the chassis' side, inside the last check's 5 cm margin, while the path's own
/// line (the trail, which the robot drove) clears it. Aiming at the chord, the robot faced its
/// set point already, so the refused drive left it standing until the 137 s time limit. The
/// world is solvable for the box by the labels' state-lattice search on the true map (checked
/// against an independent search in `navbench.rs`), so a navigator that never touches anything
/// must reach its goal, and does so with no contact.
#[test]
fn a_refused_corner_cut_does_not_leave_the_box_robot_standing() {
    let (world, scenario) = box_world(Tier::Pillars, 12);
    assert!(world.label.solvable, "{} is labelled solvable", world.id);
    let run = navbench::run_one(&world, MapSource::Sensed, &scenario);
    assert_reached_without_contact(&run, &world.id);
}
