//! The `dynamic` tier's runs and report: passive contacts (a mover touching the robot standing
//! still) counted apart from robot-caused collisions and not failing a run; a generated
//! dynamic world runs on noisy sensors (`--noise`) with its movers.

use fopid_navigation::MapSource;
use fopid_studies::navbench::report::{self, aggregate};
use fopid_studies::navbench::{
    self, GeneratedWorld, NavbenchReport, NavbenchRequest, RobotClass, RunRecord, SensorNoise,
    Tier, generate,
};
use rapier_world::{Arena, Motion, Obstacle, Pose};

/// A hand-made world: the disc robot at (1, 1) facing +x, its goal where it stands, and a disc
/// of r = 0.2 m 0.02 m behind its chassis (0.42 m) moving at it at 0.1 m/s.
fn pushed_world() -> GeneratedWorld {
    let start = Pose {
        x: 1.0,
        y: 1.0,
        theta: 0.0,
    };
    GeneratedWorld {
        id: "disc-dynamic-hand".into(),
        class: RobotClass::Disc,
        tier: Tier::Dynamic,
        index: 0,
        seed: 0,
        attempts: 1,
        variant: "mover at a standing robot",
        arena: Arena {
            x_min: 0.0,
            y_min: 0.0,
            x_max: 4.0,
            y_max: 2.0,
            wall_thickness: 0.1,
        },
        obstacles: Vec::new(),
        movers: vec![
            Obstacle::circle([1.0 - 0.42 - 0.02 - 0.2, 1.0], 0.2)
                .named("pusher")
                .moving(Motion::constant_velocity([0.1, 0.0])),
        ],
        start,
        goal: [1.0, 1.0],
        label: super::straight_label([1.0, 1.0], [1.0, 1.0]),
        difficulty: None,
    }
}

/// The robot stands at its goal and a mover drives into it from behind: the contact starts
/// 0.02 m / 0.1 m/s = 0.2 s in, while the robot stands still, so it is passive; the robot is
/// pushed 0.1 m/s × 0.8 s = 0.08 m by the end of its 1 s hold, inside the 0.15 m tolerance. The
/// run reached its goal with one contact, passive: a success.
#[test]
fn a_passive_contact_does_not_fail_a_run() {
    let world = pushed_world();
    let template = navbench::template().unwrap();
    let s = navbench::scenario_for(&world, MapSource::Known, &template).unwrap();
    let r = navbench::run_one(&world, MapSource::Known, &s);
    assert_eq!(r.error, None);
    assert!(r.reached, "{r:?}");
    assert_eq!((r.collisions, r.passive_collisions), (1, Some(1)), "{r:?}");
    assert_eq!(r.robot_collisions(), 0);
    assert!(r.passive_only());
    assert!(r.success, "{r:?}");
    // The same record with the contact robot-caused fails by the rule of the report.
    let caused = RunRecord {
        passive_collisions: Some(0),
        ..r.clone()
    };
    assert_eq!(caused.robot_collisions(), 1);
    assert!(!caused.passive_only());
}

/// Hand-made runs of three dynamic worlds: 2 contacts both passive, 3 contacts of which 1
/// passive, none. By hand: 5 contacts, 3 passive, 5 − 3 = 2 robot-caused, one run with passive
/// contacts only; the Markdown shows the split, the JSON carries it, and a benchmark without
/// movers keeps its one collisions column and no passive key.
#[test]
fn the_report_separates_robot_caused_from_passive_contacts() {
    let request = super::disc_request(3, MapSource::Known, &[Tier::Dynamic], 8);
    let ws = navbench::generate_worlds(&request, &|_| {}).unwrap();
    let mut runs: Vec<RunRecord> = ws
        .iter()
        .map(|w| RunRecord {
            reached: true,
            stop: "goal held",
            passive_collisions: Some(0),
            ..RunRecord::unscored(w, MapSource::Known, 100.0)
        })
        .collect();
    (runs[0].collisions, runs[0].passive_collisions) = (2, Some(2));
    (runs[1].collisions, runs[1].passive_collisions) = (3, Some(1));
    runs[0].success = true;
    runs[2].success = true;
    let a = aggregate(&request, &runs);
    let g = &a.groups[0];
    assert_eq!(
        (g.collisions, g.passive_collisions, g.passive_only_runs),
        (5, Some(3), Some(1))
    );
    assert_eq!(g.robot_collisions(), 2);
    assert_eq!(a.overall[0].robot_collisions(), 2);
    assert_eq!(a.total_passive_collisions, Some(3));
    let report = NavbenchReport {
        request: request.clone(),
        cruise_speed: 0.25,
        worlds: ws.clone(),
        runs: runs.clone(),
        generation_seconds: 0.0,
        run_seconds: 0.0,
    };
    let md = report::markdown(&report);
    assert!(
        md.contains("| dynamic | disc | known | 3 | 66.7 | 2 | 3 | 1 | – | 0 |"),
        "{md}"
    );
    assert!(
        md.contains("robot-caused collisions | passive contacts"),
        "{md}"
    );
    assert!(
        md.contains("Robot-caused collisions over all 3 runs: **2**"),
        "{md}"
    );
    let json: serde_json::Value = serde_json::from_str(&report::json(&report)).unwrap();
    assert_eq!(json["aggregates"]["groups"][0]["passive_collisions"], 3);
    assert_eq!(json["runs"][1]["passive_collisions"], 1);
    assert_eq!(json["worlds"][0]["movers"], ws[0].movers.len());
    assert!(
        report::contact_sheet(&report)
            .unwrap()
            .contains("purple = movers")
    );
    // Without movers: no passive figures anywhere.
    let plain: Vec<RunRecord> = runs
        .into_iter()
        .map(|r| RunRecord {
            passive_collisions: None,
            ..r
        })
        .collect();
    let a = aggregate(&request, &plain);
    assert_eq!(
        (a.groups[0].passive_collisions, a.total_passive_collisions),
        (None, None)
    );
    let md = report::markdown(&NavbenchReport {
        runs: plain,
        ..report
    });
    assert!(!md.contains("passive"), "{md}");
}

/// A generated dynamic world on noisy sensors (`fopid navbench --noise`): the scenario keeps
/// the movers with their motions and carries the noise; the run goes through, counts passive
/// contacts (a world with movers), and its verdict follows the rule: reached without a
/// robot-caused collision.
#[test]
fn a_dynamic_world_runs_on_noisy_sensors() {
    let world = generate::generate(RobotClass::Disc, Tier::Dynamic, 3, 0).unwrap();
    let request = NavbenchRequest {
        noise: Some(SensorNoise::NOISY),
        ..NavbenchRequest::default()
    };
    let template = navbench::template_for(&request).unwrap();
    let s = navbench::scenario_for(&world, MapSource::Sensed, &template).unwrap();
    let desc = s.world_description();
    let moving = desc
        .obstacles
        .iter()
        .filter(|o| o.motion().is_some())
        .count();
    assert_eq!(moving, world.movers.len());
    assert!(moving >= 1);
    assert_eq!((desc.sensors.noise_std, desc.sensors.dropout), (0.03, 0.02));
    let back = fopid_robot::scenario::Scenario::from_toml(&s.to_toml().unwrap(), "w").unwrap();
    assert_eq!(back, s, "the written scenario keeps the movers");
    let r = navbench::run_one(&world, MapSource::Sensed, &s);
    assert_eq!(r.error, None);
    assert!(r.passive_collisions.is_some(), "{r:?}");
    assert_eq!(r.success, r.reached && r.robot_collisions() == 0, "{r:?}");
}

/// Every world of the tier is written as a scenario that reads back equal: a random walk's
/// seed is drawn below 2^63 (a TOML integer is a signed 64-bit one, so a larger seed would be
/// written and then refused on reading; seed 0 drew four such worlds of 35 for the disc).
#[test]
fn every_dynamic_world_reads_back_from_its_scenario_file() {
    let template = navbench::template_for(&NavbenchRequest::default()).unwrap();
    for class in [RobotClass::Disc, RobotClass::Box] {
        for i in 0..35 {
            let world = generate::generate(class, Tier::Dynamic, i, 0).unwrap();
            let s = navbench::scenario_for(&world, MapSource::Sensed, &template).unwrap();
            let text = s.to_toml().unwrap();
            let back = fopid_robot::scenario::Scenario::from_toml(&text, &world.id)
                .unwrap_or_else(|e| panic!("{}: {e}", world.id));
            assert_eq!(back, s, "{}", world.id);
        }
    }
}
