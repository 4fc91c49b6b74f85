//! The runs' scenarios: built from the template, round-tripping through TOML, reaching a goal on
//! an empty arena with both robot classes, and refusing a cruise speed beyond the top speed.

use fopid_navigation::MapSource;
use fopid_robot::reference::ReferenceSpec;
use fopid_robot::scenario::{PlantKind, Scenario};
use fopid_studies::navbench::{self, GeneratedWorld, NavbenchRequest, RobotClass, RunRecord, Tier};
use rapier_world::{Arena, Chassis, Pose};

use super::worlds;

/// A run's scenario: the template's gains and reference settings, the world, the class's
/// robot, sensors and margin, the goal, the mode's map and the documented time limit; it
/// round-trips through TOML.
#[test]
fn scenarios_are_built_from_the_template_and_round_trip() {
    let template = Scenario::load("square_obstacles").unwrap();
    for w in worlds(&RobotClass::ALL, 3, 1) {
        for mode in [MapSource::Sensed, MapSource::Known] {
            let s = navbench::scenario_for(&w, mode, &template).unwrap();
            let length = w
                .label
                .optimal_length
                .unwrap_or(2.0 * (w.arena.x_max - w.arena.x_min + w.arena.y_max - w.arena.y_min));
            // 3 × length / 0.25 m/s + 30 s, up to whole seconds.
            let limit = (12.0 * length + 30.0).ceil();
            assert_eq!(s.duration, limit, "{}", w.id);
            assert_eq!(s.plant, PlantKind::Rapier);
            // The box class takes the box built-in's tables (its azimuth output limited).
            let tables = match w.class {
                RobotClass::Box => Scenario::load(navbench::BOX_TEMPLATE).unwrap(),
                RobotClass::Disc => template.clone(),
            };
            assert_eq!(
                (&s.velocity, &s.azimuth),
                (&tables.velocity, &tables.azimuth)
            );
            let ReferenceSpec::Waypoints {
                waypoints,
                cruise_speed,
                ..
            } = &s.reference
            else {
                panic!("{}: not a waypoint reference", w.id)
            };
            assert_eq!((waypoints.as_slice(), *cruise_speed), (&[w.goal][..], 0.25));
            assert_eq!(s.goal_point(), Some((w.goal, 0.15)));
            assert_eq!(s.navigation_spec().unwrap().map, mode);
            assert_eq!(
                (s.initial.x, s.initial.y, s.initial.theta),
                (w.start.x, w.start.y, w.start.theta)
            );
            let desc = s.world_description();
            // The fixed obstacles, then the movers (the dynamic tier's) with their motion.
            assert_eq!(desc.obstacles, w.all_obstacles());
            assert_eq!(desc.arena, Some(w.arena));
            assert_eq!(desc.sensors.count, 72);
            match w.class {
                RobotClass::Disc => {
                    assert_eq!(desc.chassis, Chassis::Disc { radius: 0.42 });
                    assert_eq!(desc.sensors.max_range, 4.0);
                    assert_eq!(s.avoidance.unwrap().safety_margin, 0.1);
                }
                RobotClass::Box => {
                    assert_eq!(
                        desc.chassis,
                        Chassis::Box {
                            half_length: 0.255,
                            half_width: 0.215
                        }
                    );
                    assert_eq!(desc.sensors.max_range, 3.5);
                    assert_eq!(s.avoidance.unwrap().safety_margin, 0.05);
                    assert_eq!((s.robot.mass, s.robot.l, s.robot.r), (17.0, 0.185, 0.098));
                }
            }
            let text = s.to_toml().unwrap();
            assert_eq!(
                Scenario::from_toml(&text, "written").unwrap(),
                s,
                "{}",
                w.id
            );
        }
    }
}

/// An empty arena with the goal 4 m straight ahead: both classes reach it within the
/// tolerance, without a collision, at about the cruise speed (16 s plus the slow-down), with
/// the template's gains; and at the top speed (1 m/s) they drive faster than 0.95 m/s. The
/// navigation score follows from its definition: OT = 4 m / 1 m/s = 4 s, so at 0.25 m/s
/// (T ≥ 16 s, within 8·OT = 32 s) it is 4/T, and at the top speed (T < 2·OT = 8 s) 0.5.
#[test]
fn both_classes_reach_a_goal_4_m_ahead_on_an_empty_arena() {
    let cruise = navbench::template().unwrap();
    let top = navbench::template_for(&NavbenchRequest {
        cruise_speed: Some(navbench::TOP_SPEED),
        ..NavbenchRequest::default()
    })
    .unwrap();
    assert_eq!(navbench::TOP_SPEED, 1.0);
    let cases: Vec<(RobotClass, &Scenario)> = RobotClass::ALL
        .into_iter()
        .flat_map(|c| [(c, &cruise), (c, &top)])
        .collect();
    let results: Vec<(f64, RunRecord)> = std::thread::scope(|scope| {
        let handles: Vec<_> = cases
            .iter()
            .map(|&(class, template)| {
                scope.spawn(move || {
                    let world = GeneratedWorld {
                        id: format!("{class}-empty"),
                        class,
                        tier: Tier::Doorway,
                        index: 0,
                        seed: 0,
                        attempts: 1,
                        variant: "empty arena",
                        arena: Arena {
                            x_min: 0.0,
                            y_min: 0.0,
                            x_max: 8.0,
                            y_max: 6.0,
                            wall_thickness: 0.1,
                        },
                        obstacles: Vec::new(),
                        movers: Vec::new(),
                        start: Pose {
                            x: 2.0,
                            y: 3.0,
                            theta: 0.0,
                        },
                        goal: [6.0, 3.0],
                        label: super::straight_label([2.0, 3.0], [6.0, 3.0]),
                        difficulty: None,
                    };
                    let s = navbench::scenario_for(&world, MapSource::Known, template).unwrap();
                    let speed = navbench::cruise_speed(&s).unwrap();
                    (speed, navbench::run_one(&world, MapSource::Known, &s))
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (speed, r) in results {
        assert!(r.error.is_none(), "{}: {:?}", r.world, r.error);
        assert!(r.success && r.reached && r.collisions == 0, "{r:?}");
        let t = r.reached_at.unwrap();
        assert!(r.final_distance.unwrap() <= 0.15);
        assert!(
            (0.98..1.05).contains(&r.path_length_ratio.unwrap()),
            "{r:?}"
        );
        let score = r.navigation_score.unwrap();
        if speed == 0.25 {
            assert!((15.0..25.0).contains(&t), "{}: reached at {t} s", r.world);
            assert!(
                (score - 4.0 / t).abs() < 1e-12,
                "{}: score {score}",
                r.world
            );
        } else {
            // The positions are recorded every 0.1 s: the fastest 0.1 s of the run.
            let fastest = r
                .path
                .windows(2)
                .map(|w| (w[1][0] - w[0][0]).hypot(w[1][1] - w[0][1]) / navbench::RECORD_INTERVAL)
                .fold(0.0, f64::max);
            assert!(fastest > 0.95, "{}: at most {fastest} m/s", r.world);
            assert!(t < 8.0, "{}: reached at {t} s", r.world);
            assert_eq!(score, 0.5, "{}", r.world);
        }
    }
}

/// A cruise speed outside (0, top speed] is refused, naming the limit.
#[test]
fn a_cruise_speed_beyond_the_top_speed_is_refused() {
    for v in [0.0, -0.1, 1.5, f64::NAN] {
        let e = super::refusal(NavbenchRequest {
            cruise_speed: Some(v),
            ..NavbenchRequest::default()
        });
        assert!(
            e.contains("cruise speed") && e.contains("(0, 1] m/s"),
            "{v}: {e}"
        );
    }
}
