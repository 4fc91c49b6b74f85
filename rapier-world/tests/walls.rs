//! Collisions: driving into a wall at full power. The robot stops, a collision
//! event names the wall, and it does not tunnel through — also with a thin wall and a coarse
//! step, where the per-step displacement exceeds the wall's thickness (CCD on the chassis).
use rapier_world::{
    Arena, Chassis, Obstacle, ObstacleRef, RobotParameters, WallSide, World, WorldDescription,
    WorldEvent,
};

/// u giving v∞ = k r u / c = 2 m/s on a straight run (eq. 14).
fn full_power(p: &RobotParameters) -> f64 {
    2.0 * p.c / (p.k * p.r)
}

fn radius(desc: &WorldDescription) -> f64 {
    match desc.chassis {
        Chassis::Disc { radius } => radius,
        Chassis::Box { half_length, .. } => half_length,
    }
}

#[test]
fn driving_into_the_arena_wall_at_2_m_s_stops_with_an_event_naming_the_wall() {
    let p = RobotParameters::default();
    let u = full_power(&p);
    let desc = WorldDescription {
        arena: Some(Arena {
            x_min: -1.0,
            y_min: -3.0,
            x_max: 8.0,
            y_max: 3.0,
            wall_thickness: 0.1,
        }),
        robot: p,
        ..WorldDescription::default()
    };
    let mut w = World::new(&desc).unwrap();
    let dt = 1e-3;
    let limit = 8.0 - radius(&WorldDescription::default());
    let mut max_x = f64::MIN;
    let mut max_speed = 0.0_f64;
    let mut impact_speed = None;
    let mut events = Vec::new();
    for _ in 0..8000 {
        let before = w.forward_speed();
        w.step(u, u, dt).unwrap();
        max_x = max_x.max(w.pose().x);
        max_speed = max_speed.max(w.forward_speed());
        let new = w.drain_events();
        if impact_speed.is_none() && !new.is_empty() {
            impact_speed = Some(before);
        }
        events.extend(new);
    }
    // It reached (nearly) full speed before the wall: 9 m at v∞ = 2 m/s, τ = 0.37 s.
    assert!(max_speed > 1.95, "max speed {max_speed}");
    assert!(
        impact_speed.unwrap() > 1.9,
        "impact at {impact_speed:?} m/s"
    );
    // Stopped against the wall, not through it (rapier's contact penetration is millimetres).
    assert!(max_x < limit + 0.01, "max x {max_x}, wall face at {limit}");
    assert!(w.pose().x > limit - 0.01, "bounced away: {:?}", w.pose());
    assert!(
        w.forward_speed().abs() < 1e-3,
        "still moving: {}",
        w.forward_speed()
    );
    match &events[..] {
        [WorldEvent::CollisionStarted { obstacle, name, .. }] => {
            assert_eq!(*obstacle, ObstacleRef::Wall(WallSide::East));
            assert_eq!(name, "arena_east");
        }
        other => panic!("expected one collision start, got {other:?}"),
    }
    // Pressed against the wall with full power: the wheels slide (2ku/r = 195 N > 2μN =
    // 188 N), so the wall takes the friction limit 2 μ M g / 2 = μ M g.
    let limit_force = 2.0 * desc.max_wheel_force();
    assert!(w.traction().sliding.iter().all(|&s| s));
    assert!(
        (w.contact_force() / limit_force - 1.0).abs() < 0.01,
        "contact force {} vs μMg = {limit_force}",
        w.contact_force()
    );
    assert!(w.min_clearance() <= rapier_world::TOUCH_TOLERANCE);
    eprintln!(
        "wall: impact at {:.4} m/s, max penetration {:.2e} m, contact force {:.3} N (μMg = {limit_force:.3} N)",
        impact_speed.unwrap(),
        (max_x - limit).max(0.0),
        w.contact_force()
    );

    // Reverse away: the contact ends with a stop event carrying the peak force.
    for _ in 0..1000 {
        w.step(-u, -u, dt).unwrap();
    }
    let events = w.drain_events();
    match &events[..] {
        [
            WorldEvent::CollisionStopped {
                name, peak_force, ..
            },
        ] => {
            assert_eq!(name, "arena_east");
            assert!(*peak_force >= limit_force * 0.99, "peak {peak_force}");
        }
        other => panic!("expected one collision stop, got {other:?}"),
    }
    assert!(w.clearance() > 0.1);
}

/// A 1 cm wall at dt = 20 ms: 4 cm per step at 2 m/s, four times the wall's thickness.
#[test]
fn no_tunnelling_through_a_thin_wall_with_coarse_steps() {
    let p = RobotParameters::default();
    let u = full_power(&p);
    let wall_x = 6.0;
    let mut w = World::new(&WorldDescription {
        obstacles: vec![
            Obstacle::rectangle([wall_x + 0.005, 0.0], [0.005, 3.0], 0.0).named("thin"),
        ],
        robot: p,
        ..WorldDescription::default()
    })
    .unwrap();
    let dt = 0.02;
    let mut max_x = f64::MIN;
    let mut max_speed = 0.0_f64;
    let mut started = Vec::new();
    for _ in 0..500 {
        w.step(u, u, dt).unwrap();
        max_x = max_x.max(w.pose().x);
        max_speed = max_speed.max(w.forward_speed());
        for e in w.drain_events() {
            if let WorldEvent::CollisionStarted { name, .. } = e {
                started.push(name);
            }
        }
    }
    assert!(max_speed > 1.9, "max speed {max_speed}");
    assert!(
        max_x < wall_x - radius(&WorldDescription::default()) + 0.01,
        "tunnelled: max x {max_x}, wall face at {}",
        wall_x - radius(&WorldDescription::default())
    );
    assert_eq!(started, vec!["thin".to_string()]);
    assert!(w.forward_speed().abs() < 1e-2);
}

/// Clearance is the exact shape distance: disc chassis to a circle is centre distance minus
/// both radii, to a box face the gap.
#[test]
fn clearance_is_the_distance_between_shapes() {
    let p = RobotParameters::default();
    let r = radius(&WorldDescription::default());
    let w = World::new(&WorldDescription {
        obstacles: vec![
            Obstacle::circle([3.0, 4.0], 0.5),
            Obstacle::rectangle([-2.0, 0.0], [0.5, 0.5], std::f64::consts::FRAC_PI_4),
        ],
        robot: p,
        ..WorldDescription::default()
    })
    .unwrap();
    let to_circle = 5.0 - 0.5 - r;
    let to_diamond = 2.0 - 0.5 * std::f64::consts::SQRT_2 - r; // corner towards the robot
    assert!(
        (w.clearance() - to_circle.min(to_diamond)).abs() < 1e-9,
        "{}",
        w.clearance()
    );
    assert_eq!(w.min_clearance(), w.clearance());
    assert_eq!(
        w.obstacle_name(ObstacleRef::Obstacle(1)),
        Some("obstacle[1]")
    );
}
