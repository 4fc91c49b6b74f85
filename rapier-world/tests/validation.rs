//! Validation: bad descriptions and bad step inputs give typed errors naming what was wrong;
//! the description deserialises from TOML with unknown fields rejected.
use rapier_world::{
    Arena, Chassis, Obstacle, Pose, RobotParameters, SensorParams, World, WorldDescription,
    WorldError,
};

mod common;

fn err(desc: &WorldDescription) -> WorldError {
    World::new(desc).expect_err("the description should be rejected")
}

#[test]
fn non_finite_and_non_positive_numbers_are_named() {
    let robot = RobotParameters {
        mass: f64::NAN,
        ..RobotParameters::default()
    };
    let e = err(&WorldDescription {
        robot,
        ..WorldDescription::default()
    });
    assert!(
        matches!(&e, WorldError::Robot(p) if p.name == "M" && p.value.is_nan()),
        "{e}"
    );
    assert!(e.to_string().contains("robot parameter M"), "{e}");

    let robot = RobotParameters {
        r: -0.05,
        ..RobotParameters::default()
    };
    let e = err(&WorldDescription {
        robot,
        ..WorldDescription::default()
    });
    assert!(
        matches!(&e, WorldError::Robot(p) if p.name == "r" && p.value == -0.05),
        "{e}"
    );

    // The drive's trapezoidal step of eq. 11 divides by Iw/dt + c/2: a wheel without inertia
    // needs friction, one without friction is accepted.
    let robot = RobotParameters {
        inertia_w: 0.0,
        c: 0.0,
        ..RobotParameters::default()
    };
    assert!(matches!(
        err(&WorldDescription { robot, ..WorldDescription::default() }),
        WorldError::Robot(p) if p.name == "c"
    ));
    for robot in [
        RobotParameters {
            inertia_w: 0.0,
            ..RobotParameters::default()
        },
        RobotParameters {
            c: 0.0,
            ..RobotParameters::default()
        },
    ] {
        let mut w = World::new(&WorldDescription {
            robot,
            ..WorldDescription::default()
        })
        .unwrap();
        for _ in 0..100 {
            w.step(1.0, 0.5, 1e-3).unwrap();
        }
        assert!(w.pose().x > 0.0, "{robot:?}");
    }

    assert!(matches!(
        err(&WorldDescription { mu: -0.1, ..WorldDescription::default() }),
        WorldError::OutOfRange { field, .. } if field == "mu"
    ));

    let chassis = Chassis::Box {
        half_length: 0.3,
        half_width: 0.0,
    };
    assert!(matches!(
        err(&WorldDescription { chassis, ..WorldDescription::default() }),
        WorldError::OutOfRange { field, .. } if field == "chassis.half_width"
    ));

    let e = err(&WorldDescription {
        obstacles: vec![Obstacle::circle([3.0, 0.0], 0.0).named("pillar")],
        ..WorldDescription::default()
    });
    assert!(
        e.to_string().contains("obstacles[0] (pillar).radius"),
        "{e}"
    );

    let e = err(&WorldDescription {
        obstacles: vec![Obstacle::rectangle([f64::INFINITY, 0.0], [1.0, 1.0], 0.0)],
        ..WorldDescription::default()
    });
    assert!(
        e.to_string()
            .contains("obstacles[0] (obstacle[0]).center[0]"),
        "{e}"
    );

    let e = err(&WorldDescription {
        sensors: SensorParams {
            max_range: 0.0,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    });
    assert!(e.to_string().contains("sensors.max_range"), "{e}");

    // The scan rate must be a positive finite number of Hz.
    for rate in [0.0, -20.0, f64::NAN, f64::INFINITY] {
        let e = err(&WorldDescription {
            sensors: SensorParams {
                rate,
                ..SensorParams::default()
            },
            ..WorldDescription::default()
        });
        assert!(e.to_string().contains("sensors.rate"), "rate {rate}: {e}");
    }

    let e = err(&WorldDescription {
        start: Pose {
            theta: f64::NAN,
            ..Pose::default()
        },
        ..WorldDescription::default()
    });
    assert!(e.to_string().contains("start.theta"), "{e}");

    let e = err(&WorldDescription {
        arena: Some(Arena {
            x_min: 1.0,
            y_min: -1.0,
            x_max: -1.0,
            y_max: 1.0,
            wall_thickness: 0.1,
        }),
        ..WorldDescription::default()
    });
    assert!(e.to_string().contains("arena.x_max"), "{e}");
}

#[test]
fn bad_polygons_are_rejected_with_the_reason() {
    let polygon = |vertices: Vec<[f64; 2]>| WorldDescription {
        obstacles: vec![Obstacle::Polygon {
            name: Some("rock".into()),
            vertices,
            motion: None,
        }],
        ..WorldDescription::default()
    };
    let reason = |desc: &WorldDescription| match err(desc) {
        WorldError::Polygon { obstacle, reason } => {
            assert_eq!(obstacle, "rock");
            reason
        }
        other => panic!("expected a polygon error, got {other}"),
    };
    assert!(reason(&polygon(vec![[2.0, 0.0], [3.0, 0.0]])).contains("at least 3"));
    // An arrowhead: not convex.
    let r = reason(&polygon(vec![
        [2.0, 0.0],
        [4.0, 1.0],
        [3.0, 0.0],
        [4.0, -1.0],
    ]));
    assert!(r.contains("not convex"), "{r}");
    // A pentagram: every turn has the same sign, but it winds twice.
    let star: Vec<[f64; 2]> = (0..5)
        .map(|i| {
            let a = std::f64::consts::TAU * (2 * i) as f64 / 5.0;
            [5.0 + a.cos(), a.sin()]
        })
        .collect();
    assert!(reason(&polygon(star)).contains("self-intersecting"));
    let r = reason(&polygon(vec![
        [2.0, 0.0],
        [3.0, 0.0],
        [4.0, 0.0],
        [3.0, 1.0],
    ]));
    assert!(r.contains("collinear"), "{r}");
    // Either winding of a proper convex polygon is accepted.
    let square = vec![[2.0, -0.5], [3.0, -0.5], [3.0, 0.5], [2.0, 0.5]];
    World::new(&polygon(square.clone())).unwrap();
    World::new(&polygon(square.into_iter().rev().collect())).unwrap();
}

#[test]
fn a_start_pose_overlapping_an_obstacle_names_it() {
    // Disc chassis of radius 0.42 at the origin; a circle 0.8 m away with radius 0.5 overlaps.
    let desc = WorldDescription {
        obstacles: vec![
            Obstacle::circle([5.0, 0.0], 0.5).named("far"),
            Obstacle::circle([0.0, 0.8], 0.5).named("pillar"),
        ],
        ..WorldDescription::default()
    };
    assert_eq!(
        err(&desc),
        WorldError::StartOverlaps {
            obstacle: "pillar".into()
        }
    );
    // Moved 0.2 m away it is clear (0.42 + 0.5 = 0.92 < 0.8 + 0.2).
    let mut ok = desc.clone();
    ok.start.y = -0.2;
    World::new(&ok).unwrap();

    // Too close to an arena wall, and outside the arena.
    let arena = Arena {
        x_min: -2.0,
        y_min: -2.0,
        x_max: 2.0,
        y_max: 2.0,
        wall_thickness: 0.1,
    };
    let near_wall = WorldDescription {
        arena: Some(arena),
        start: Pose {
            x: 1.7,
            ..Pose::default()
        },
        ..WorldDescription::default()
    };
    assert_eq!(
        err(&near_wall),
        WorldError::StartOverlaps {
            obstacle: "arena_east".into()
        }
    );
    let outside = WorldDescription {
        start: Pose {
            x: 3.0,
            ..Pose::default()
        },
        ..near_wall
    };
    assert!(matches!(
        err(&outside),
        WorldError::StartOutsideArena { .. }
    ));
}

#[test]
fn bad_step_inputs_are_errors_and_leave_the_world_usable() {
    let mut w = World::new(&WorldDescription::default()).unwrap();
    assert_eq!(w.step(1.0, 1.0, 0.0), Err(WorldError::TimeStep(0.0)));
    assert!(matches!(
        w.step(1.0, 1.0, f64::NAN),
        Err(WorldError::TimeStep(_))
    ));
    assert!(matches!(
        w.step(1.0, 1.0, -1e-3),
        Err(WorldError::TimeStep(_))
    ));
    let e = w.step(f64::NAN, 1.0, 1e-3).unwrap_err();
    assert!(e.to_string().contains("u_r"), "{e}");
    let e = w.step(1.0, f64::INFINITY, 1e-3).unwrap_err();
    assert!(e.to_string().contains("u_l"), "{e}");
    assert_eq!(w.steps(), 0);
    w.step(1.0, 1.0, 1e-3).unwrap();
    assert_eq!(w.steps(), 1);
    assert!(w.forward_speed() > 0.0);
}

#[test]
fn description_from_toml_with_defaults_and_unknown_fields_rejected() {
    let top = r#"
        start = { x = 0.5, y = -0.5, theta = 0.25 }
        mu = 0.6
        chassis = { kind = "box", half_length = 0.3, half_width = 0.4 }
    "#;
    let rest = r#"
        [[obstacles]]
        shape = "circle"
        name = "pillar"
        center = [2.0, 0.0]
        radius = 0.3
        [[obstacles]]
        shape = "box"
        center = [-2.0, 2.0]
        half_extents = [0.5, 0.2]
        angle = 0.3
        [[obstacles]]
        shape = "polygon"
        vertices = [[0.0, 3.0], [1.0, 3.0], [0.5, 4.0]]
        [robot]
        Iw = 0.02
        [sensors]
        count = 5
        rate = 30.0
    "#;
    let text = format!("{top}{}{rest}", common::square_arena_toml(5.0));
    let desc: WorldDescription = toml::from_str(&text).unwrap();
    assert_eq!(desc.obstacles.len(), 3);
    assert_eq!(desc.arena.unwrap().wall_thickness, 0.1);
    assert_eq!(desc.mu, 0.6);
    assert_eq!(desc.robot.inertia_w, 0.02);
    assert_eq!(
        desc.robot.mass, 24.0,
        "unset robot fields keep the paper's values"
    );
    assert_eq!(desc.sensors.count, 5);
    assert_eq!(desc.sensors.max_range, SensorParams::default().max_range);
    assert_eq!(desc.sensors.rate, 30.0);
    assert_eq!(
        SensorParams::default().rate,
        20.0,
        "a typical 2D lidar's scan rate"
    );
    let w = World::new(&desc).unwrap();
    assert_eq!(w.ranges().len(), 5);
    assert_eq!(w.chassis_mass_properties(), (24.0, 0.4732));
    // Round trip.
    let again: WorldDescription = toml::from_str(&toml::to_string(&desc).unwrap()).unwrap();
    assert_eq!(again, desc);

    for (bad, word) in [
        ("[robot]\nmass = 3.0\n", "mass"),
        ("[robot]\nmu = 0.8\n", "mu"),
        ("[sensors]\nrays = 3\n", "rays"),
        (
            "[[obstacles]]\nshape = \"circle\"\ncenter = [1.0, 1.0]\nradius = 1.0\ncolour = 1\n",
            "colour",
        ),
        ("[[obstacles]]\nshape = \"triangle\"\n", "triangle"),
        ("gravity = 9.81\n", "gravity"),
    ] {
        let e = toml::from_str::<WorldDescription>(bad)
            .unwrap_err()
            .to_string();
        assert!(e.contains(word), "{bad:?}: {e}");
    }
}

/// The orchestrator's plants must be `Send` (its `Plant` trait requires it).
#[test]
fn world_is_send() {
    fn assert_send<T: Send>(_: &T) {}
    let w = World::new(&WorldDescription::default()).unwrap();
    assert_send(&w);
    // …and the world keeps working after moving to another thread.
    let handle = std::thread::spawn(move || {
        let mut w = w;
        w.step(1.0, 1.0, 1e-3).unwrap();
        w.forward_speed()
    });
    assert!(handle.join().unwrap() > 0.0);
}

/// Extreme but finite inputs and steps give finite states or a typed error, never a panic.
#[test]
fn extreme_inputs_do_not_panic() {
    let mut w = World::new(&WorldDescription::default()).unwrap();
    for dt in [1.0, 10.0] {
        w.step(1.0, -1.0, dt).unwrap();
        let p = w.pose();
        assert!(p.x.is_finite() && p.y.is_finite() && p.theta.is_finite());
    }
    let mut w = World::new(&WorldDescription::default()).unwrap();
    let mut failed = false;
    for _ in 0..10 {
        match w.step(1e308, -1e308, 1e-3) {
            Ok(()) => assert!(w.wheel_speeds().iter().all(|s| s.is_finite())),
            Err(e) => {
                assert!(matches!(e, WorldError::Diverged { .. }), "{e}");
                failed = true;
                break;
            }
        }
    }
    // The wheel speed (≈ k u dt / I_w per step) overflows f64 within two steps.
    assert!(failed);
}

/// `Obstacle::circle`, `Obstacle::rectangle` and `.named` build what the TOML form says.
#[test]
fn obstacle_constructors_build_the_toml_form() {
    let text = r#"
        [[obstacles]]
        shape = "circle"
        center = [1.0, 2.0]
        radius = 0.5
        [[obstacles]]
        shape = "box"
        name = "crate"
        center = [3.0, -1.0]
        half_extents = [0.5, 0.2]
        angle = 0.3
        [[obstacles]]
        shape = "polygon"
        name = "rock"
        vertices = [[0.0, 3.0], [1.0, 3.0], [0.5, 4.0]]
    "#;
    let desc: WorldDescription = toml::from_str(text).unwrap();
    let rock = Obstacle::Polygon {
        name: None,
        vertices: vec![[0.0, 3.0], [1.0, 3.0], [0.5, 4.0]],
        motion: None,
    };
    assert_eq!(
        desc.obstacles,
        [
            Obstacle::circle([1.0, 2.0], 0.5),
            Obstacle::rectangle([3.0, -1.0], [0.5, 0.2], 0.3).named("crate"),
            rock.named("rock"),
        ]
    );
}
