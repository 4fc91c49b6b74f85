//! Moving obstacles against independent truths: straight-line kinematics x0 + v t, the
//! analytic contact time and mirror reflection of a disc off a wall and off another disc, the
//! perimeter / speed period of a waypoint loop, the speed bound of a random walk, the analytic
//! range of a ray to a moving disc, the determinism of a restored snapshot (the same state
//! stepped the same way gives the same bits); the contact rules are in `encounters.rs`.
mod common;
use common::{mover, world};

use rapier_world::motion::reflect;
use rapier_world::{
    Arena, Motion, Obstacle, SensorParams, World, WorldDescription, WorldError, WorldEvent,
};

const DT: f64 = 1e-3;

fn arena(half: f64) -> Arena {
    Arena::square(half)
}

fn norm(v: [f64; 2]) -> f64 {
    v[0].hypot(v[1])
}

#[test]
fn a_constant_velocity_disc_moves_on_x0_plus_v_t_before_its_first_bounce() {
    // Open plane: nothing to bounce off but the robot's chassis, which it does not bounce off
    // (and never reaches: it moves away from the origin).
    let (x0, v) = ([1.5, -0.7], [0.4, 0.25]);
    let mut w = world(
        None,
        vec![Obstacle::circle(x0, 0.3).moving(Motion::constant_velocity(v))],
    );
    assert_eq!(w.moving_obstacle_count(), 1);
    let mut worst = 0.0_f64;
    for n in 1..=10_000 {
        w.step(0.0, 0.0, DT).unwrap();
        let t = n as f64 * DT;
        let (p, vel) = mover(&w, 0);
        worst = worst.max((p[0] - (x0[0] + v[0] * t)).abs());
        worst = worst.max((p[1] - (x0[1] + v[1] * t)).abs());
        assert_eq!(vel, v);
    }
    // 10 000 steps of 1 ms: the clock is a sum of 10 000 rounded steps (relative error of the
    // order of 1e-16 per step), the position its product with v.
    assert!(worst < 1e-11, "off the straight line by {worst:e}");
    // The collider is where the motion says (what rapier's contacts and the rays see).
    let pose = w.obstacle_pose(0).unwrap();
    let (p, _) = mover(&w, 0);
    assert_eq!([pose.x, pose.y], p);
}

/// Truth of a disc of radius r bouncing off the east wall at x = X: it touches at
/// t_b = (X − r − x0) / vx, then x = X − r − vx (t − t_b), vy kept.
#[test]
fn a_disc_bounces_off_a_wall_at_the_analytic_time_with_the_mirrored_velocity() {
    let a = arena(3.0);
    let r = 0.25;
    let x0 = [1.0, -1.0];
    let v = [0.8, 0.3];
    let t_b = (a.x_max - r - x0[0]) / v[0]; // 2.1875 s, between steps 2187 and 2188
    let mut w = world(
        Some(a),
        vec![Obstacle::circle(x0, r).moving(Motion::constant_velocity(v))],
    );
    let mut worst = 0.0_f64;
    let mut max_x = f64::MIN;
    for n in 1..=4000 {
        w.step(0.0, 0.0, DT).unwrap();
        let t = n as f64 * DT;
        let (p, vel) = mover(&w, 0);
        let x = if t < t_b {
            x0[0] + v[0] * t
        } else {
            a.x_max - r - v[0] * (t - t_b)
        };
        let expected_v = if t < t_b { v } else { [-v[0], v[1]] };
        worst = worst
            .max((p[0] - x).abs())
            .max((p[1] - (x0[1] + v[1] * t)).abs());
        max_x = max_x.max(p[0]);
        for k in 0..2 {
            assert!(
                (vel[k] - expected_v[k]).abs() < 1e-12,
                "t = {t}: velocity {vel:?}, expected {expected_v:?}"
            );
        }
    }
    assert!(worst < 1e-9, "off the analytic bounce by {worst:e}");
    assert!(max_x <= a.x_max - r + 1e-9, "went into the wall: {max_x}");
}

#[test]
fn a_disc_in_a_corner_bounces_off_both_walls_and_stays_inside() {
    let a = arena(1.0);
    let r = 0.2;
    // Straight at the north-east corner, it meets both walls within a few steps.
    let v = [1.0, 1.0];
    let mut w = world(
        Some(a),
        vec![Obstacle::circle([0.5, 0.5], r).moving(Motion::constant_velocity(v))],
    );
    for _ in 0..20_000 {
        w.step(0.0, 0.0, DT).unwrap();
        let (p, vel) = mover(&w, 0);
        assert!(
            p[0].abs() <= 1.0 - r + 1e-9 && p[1].abs() <= 1.0 - r + 1e-9,
            "{p:?}"
        );
        assert!((norm(vel) - norm(v)).abs() < 1e-12, "speed {}", norm(vel));
    }
}

/// Two discs (radii 0.3, 0.2) meet when |Δp + Δv t| = 0.5: the smaller root of
/// |Δv|² t² + 2 (Δp·Δv) t + |Δp|² − 0.25 = 0; each is mirrored about the line of centres then.
#[test]
fn two_movers_bounce_off_each_other_keeping_their_speeds() {
    let (pa, va, ra): ([f64; 2], [f64; 2], f64) = ([-2.0, 0.1], [0.6, 0.0], 0.3);
    let (pb, vb, rb): ([f64; 2], [f64; 2], f64) = ([1.0, -0.3], [-0.3, 0.1], 0.2);
    let dp = [pb[0] - pa[0], pb[1] - pa[1]];
    let dv = [vb[0] - va[0], vb[1] - va[1]];
    let (qa, qb, qc) = (
        dv[0] * dv[0] + dv[1] * dv[1],
        2.0 * (dp[0] * dv[0] + dp[1] * dv[1]),
        dp[0] * dp[0] + dp[1] * dp[1] - (ra + rb) * (ra + rb),
    );
    let t_c = (-qb - (qb * qb - 4.0 * qa * qc).sqrt()) / (2.0 * qa);
    let at = |p: [f64; 2], v: [f64; 2], t: f64| [p[0] + v[0] * t, p[1] + v[1] * t];
    let (ca, cb) = (at(pa, va, t_c), at(pb, vb, t_c));
    let n = [(cb[0] - ca[0]) / (ra + rb), (cb[1] - ca[1]) / (ra + rb)];
    let (va2, vb2) = (reflect(va, n), reflect(vb, n));
    // Their paths cross near the origin: the robot waits out of the way.
    let mut w = {
        let desc = WorldDescription {
            arena: Some(arena(4.0)),
            obstacles: vec![
                Obstacle::circle(pa, ra).moving(Motion::constant_velocity(va)),
                Obstacle::circle(pb, rb).moving(Motion::constant_velocity(vb)),
            ],
            sensors: SensorParams {
                count: 0,
                ..SensorParams::default()
            },
            start: rapier_world::Pose {
                x: 0.0,
                y: -3.0,
                theta: 0.0,
            },
            ..WorldDescription::default()
        };
        World::new(&desc).unwrap()
    };
    let steps = ((t_c + 1.0) / DT) as usize;
    let mut worst = 0.0_f64;
    for k in 1..=steps {
        w.step(0.0, 0.0, DT).unwrap();
        let t = k as f64 * DT;
        let (a, b) = (mover(&w, 0), mover(&w, 1));
        let (ea, eb) = if t < t_c {
            (at(pa, va, t), at(pb, vb, t))
        } else {
            (at(ca, va2, t - t_c), at(cb, vb2, t - t_c))
        };
        for (got, want) in [(a.0, ea), (b.0, eb)] {
            worst = worst.max((got[0] - want[0]).abs().max((got[1] - want[1]).abs()));
        }
        assert!((norm(a.1) - norm(va)).abs() < 1e-12 && (norm(b.1) - norm(vb)).abs() < 1e-12);
    }
    assert!(worst < 1e-9, "off the analytic bounce by {worst:e}");
    let (a, b) = (mover(&w, 0), mover(&w, 1));
    assert!(
        (a.1[0] - va2[0]).abs() < 1e-12 && (b.1[1] - vb2[1]).abs() < 1e-12,
        "{a:?} {b:?} vs {va2:?} {vb2:?}"
    );
}

/// A loop from (−3, 2) through (−1, 2) and (−1, 3) and back: legs of 2, 1 and √5 m, so the
/// centre at arc length s = speed · t mod (3 + √5) is on the leg that holds s.
fn triangle_truth(t: f64, speed: f64) -> [f64; 2] {
    let corners = [[-3.0, 2.0], [-1.0, 2.0], [-1.0, 3.0]];
    let lengths = [2.0, 1.0, 5.0_f64.sqrt()];
    let mut s = (speed * t) % lengths.iter().sum::<f64>();
    for k in 0..3 {
        if s <= lengths[k] || k == 2 {
            let (a, b) = (corners[k], corners[(k + 1) % 3]);
            let f = s / lengths[k];
            return [a[0] + f * (b[0] - a[0]), a[1] + f * (b[1] - a[1])];
        }
        s -= lengths[k];
    }
    unreachable!()
}

#[test]
fn a_waypoint_loop_follows_its_legs_at_its_speed() {
    let speed = 0.5;
    let period = (3.0 + 5.0_f64.sqrt()) / speed; // 10.47 s
    let mut w = world(
        Some(arena(5.0)),
        vec![
            Obstacle::rectangle([-3.0, 2.0], [0.2, 0.1], 0.4)
                .moving(Motion::waypoints(vec![[-1.0, 2.0], [-1.0, 3.0]], speed)),
        ],
    );
    let mut worst = 0.0_f64;
    let steps = (2.5 * period / DT) as usize;
    for n in 1..=steps {
        w.step(0.0, 0.0, DT).unwrap();
        let (p, v) = mover(&w, 0);
        let truth = triangle_truth(n as f64 * DT, speed);
        worst = worst.max((p[0] - truth[0]).hypot(p[1] - truth[1]));
        assert!((norm(v) - speed).abs() < 1e-9, "speed {}", norm(v));
    }
    assert!(worst < 1e-9, "off the loop by {worst:e}");
    // The box keeps its rotation.
    assert_eq!(w.obstacle_pose(0).unwrap().theta, 0.4);
}

#[test]
fn a_waypoint_obstacle_at_whole_periods_is_back_at_its_start() {
    // Period = (2 · 1.5) / 0.75 = 4 s exactly: 4000 steps of 1 ms.
    let start = [2.0, 0.0];
    let mut w = world(
        None,
        vec![Obstacle::circle(start, 0.2).moving(Motion::waypoints(vec![[2.0, 1.5]], 0.75))],
    );
    for period in 1..=3 {
        let mut top = f64::MIN;
        for _ in 0..4000 {
            w.step(0.0, 0.0, DT).unwrap();
            top = top.max(mover(&w, 0).0[1]);
        }
        let (p, v) = mover(&w, 0);
        assert!(
            (p[0] - start[0]).abs() < 1e-9 && p[1].abs() < 1e-9,
            "period {period}: {p:?}"
        );
        assert!((top - 1.5).abs() < 1e-9, "the far point is 1.5 m up: {top}");
        // At the corner: the end of the last leg (down) or the start of the first (up).
        assert!(
            v[0].abs() < 1e-12 && (v[1].abs() - 0.75).abs() < 1e-9,
            "{v:?}"
        );
    }
}

fn random_walker(seed: u64) -> World {
    world(
        Some(arena(2.0)),
        vec![
            Obstacle::circle([1.0, 1.0], 0.2).moving(Motion::random_walk(0.8, seed)),
            Obstacle::circle([-1.2, 1.2], 0.3),
        ],
    )
}

fn walk(w: &mut World, steps: usize) -> Vec<[f64; 2]> {
    (0..steps)
        .map(|_| {
            w.step(0.0, 0.0, DT).unwrap();
            mover(w, 0).0
        })
        .collect()
}

#[test]
fn a_random_walk_never_exceeds_its_max_speed_and_repeats_with_its_seed() {
    let max = 0.8;
    let mut w = random_walker(5);
    let mut before = mover(&w, 0).0;
    let mut fastest = 0.0_f64;
    for _ in 0..30_000 {
        w.step(0.0, 0.0, DT).unwrap();
        let (p, v) = mover(&w, 0);
        // The reported velocity and the displacement over the step (a bounce only turns it).
        assert!(norm(v) <= max * (1.0 + 1e-12), "speed {}", norm(v));
        let moved = (p[0] - before[0]).hypot(p[1] - before[1]);
        assert!(moved <= max * DT * (1.0 + 1e-9), "moved {moved} in a step");
        fastest = fastest.max(norm(v));
        // Inside the arena (2 m half-side less its radius 0.2 m).
        assert!(
            p[0].abs() <= 1.8 + 1e-9 && p[1].abs() <= 1.8 + 1e-9,
            "{p:?}"
        );
        before = p;
    }
    // It does use its range (the speed wanders over [0, max]).
    assert!(fastest > 0.7 * max, "fastest {fastest}");
    let a = walk(&mut random_walker(11), 5000);
    let b = walk(&mut random_walker(11), 5000);
    let c = walk(&mut random_walker(12), 5000);
    assert!(a == b, "same seed, another path");
    assert!(a != c, "another seed, the same path");
    let apart = a
        .iter()
        .zip(&c)
        .map(|(p, q)| (p[0] - q[0]).hypot(p[1] - q[1]))
        .fold(0.0, f64::max);
    assert!(apart > 0.1, "seeds 11 and 12 stay within {apart} m");
}

#[test]
fn a_random_walk_does_not_touch_the_sensor_noise_stream() {
    let desc = |moving: bool| {
        let mut o = Obstacle::circle([2.5, 2.5], 0.2);
        if moving {
            o = o.moving(Motion::random_walk(0.5, 3));
        }
        WorldDescription {
            arena: Some(arena(3.0)),
            obstacles: vec![o],
            sensors: SensorParams {
                count: 3,
                noise_std: 0.05,
                seed: 9,
                // Rays towards the south-west, away from the pillar.
                fov: 0.2,
                ..SensorParams::default()
            },
            start: rapier_world::Pose {
                x: 0.0,
                y: 0.0,
                theta: -2.4,
            },
            ..WorldDescription::default()
        }
    };
    let (mut fixed, mut moving) = (
        World::new(&desc(false)).unwrap(),
        World::new(&desc(true)).unwrap(),
    );
    for _ in 0..2000 {
        fixed.step(0.0, 0.0, DT).unwrap();
        moving.step(0.0, 0.0, DT).unwrap();
        // Both worlds see only the south-west walls: the same exact ranges, so the same noise
        // draws give the same readings.
        if fixed.exact_ranges() == moving.exact_ranges() {
            assert_eq!(fixed.ranges(), moving.ranges());
        }
    }
    assert_eq!(fixed.ranges(), moving.ranges());
}

/// One ray along the heading from the robot at the origin facing +x; a disc of radius r moving
/// along the x axis at x(t) = x0 + v t: the ray meets it at x(t) − r.
#[test]
fn a_ray_measures_the_analytic_distance_to_a_moving_disc_at_each_scan() {
    let (x0, v, r) = (3.5, -0.3, 0.25);
    let mut w = World::new(&WorldDescription {
        obstacles: vec![Obstacle::circle([x0, 0.0], r).moving(Motion::constant_velocity([v, 0.0]))],
        sensors: SensorParams {
            count: 1,
            max_range: 5.0,
            rate: 20.0,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    })
    .unwrap();
    assert!((w.exact_ranges()[0] - (x0 - r)).abs() < 1e-9);
    let mut scans = 0;
    let mut last = w.scan_index();
    for _ in 0..6000 {
        w.step(0.0, 0.0, DT).unwrap();
        if w.scan_index() != last {
            last = w.scan_index();
            scans += 1;
            let t = w.scan_time();
            let truth = x0 + v * t - r;
            assert!(
                (w.exact_ranges()[0] - truth).abs() < 1e-9,
                "scan at {t}: {} vs {truth}",
                w.exact_ranges()[0]
            );
        }
    }
    // 6 s at 20 Hz; the disc came from 3.25 m to 1.45 m.
    assert_eq!(scans, 120);
}

/// Disc chassis R = 0.42 at the origin, a disc mover of radius r: clearance |p| − R − r.
#[test]
fn the_clearance_follows_a_mover_that_comes_from_afar() {
    let r = 0.3;
    let mut obstacles: Vec<Obstacle> = (0..40)
        .map(|i| Obstacle::circle([-5.0 + 0.25 * i as f64, -4.0], 0.05))
        .collect();
    obstacles
        .push(Obstacle::circle([4.0, 3.0], r).moving(Motion::constant_velocity([-0.6, -0.45])));
    let mut w = world(Some(arena(6.0)), obstacles);
    // The nearest pillar, (0, −4) of radius 0.05, is 4 − 0.05 − 0.42 = 3.53 m from the robot
    // (which stands until the mover reaches it), the walls 6 − 0.42 = 5.58 m.
    let pillars = 3.53;
    let mut mover_nearest = 0;
    let mut touched = false;
    for _ in 0..10_000 {
        w.step(0.0, 0.0, DT).unwrap();
        if w.drain_events()
            .iter()
            .any(|e| matches!(e, WorldEvent::CollisionStarted { .. }))
        {
            // From here the mover pushes the robot: the comparison ends.
            touched = true;
            break;
        }
        let (p, _) = mover(&w, 0);
        let robot = w.pose();
        assert_eq!((robot.x, robot.y), (0.0, 0.0), "the robot stands");
        let to_mover = (p[0].hypot(p[1]) - 0.42 - r).max(0.0);
        let truth = to_mover.min(pillars);
        assert!(
            (w.clearance() - truth).abs() < 1e-9,
            "clearance {} vs {truth}",
            w.clearance()
        );
        mover_nearest += usize::from(to_mover < pillars);
    }
    assert!(touched, "the mover must reach the robot");
    // The mover (5 m away at 0.75 m/s) is nearer than the pillar from |p| < 3.53 + 0.72 m,
    // t = (5 − 4.25) / 0.75 = 1 s, until it touches at (5 − 0.72) / 0.75 = 5.71 s: 4707
    // steps in which the nearest target is one the near set (of fixed targets) never held.
    assert!(
        (4700..=4710).contains(&mover_nearest),
        "{mover_nearest} steps with the mover nearest"
    );
}

#[test]
fn motion_off_keeps_the_movers_at_rest_and_on_again_continues() {
    let v = [0.3, 0.0];
    let mut w = world(
        Some(arena(4.0)),
        vec![Obstacle::circle([1.0, 2.0], 0.2).moving(Motion::constant_velocity(v))],
    );
    for _ in 0..1000 {
        w.step(0.0, 0.0, DT).unwrap();
    }
    let (p1, _) = mover(&w, 0);
    w.set_obstacle_motion(false);
    for _ in 0..1000 {
        w.step(0.0, 0.0, DT).unwrap();
        assert_eq!(mover(&w, 0), (p1, [0.0, 0.0]));
    }
    w.set_obstacle_motion(true);
    assert_eq!(
        mover(&w, 0),
        (p1, v),
        "on again: it moves on at v from where it stood"
    );
    for _ in 0..1000 {
        w.step(0.0, 0.0, DT).unwrap();
    }
    // 2 s of motion in all: x = 1 + 0.3 · 2.
    let (p, vel) = mover(&w, 0);
    assert!((p[0] - 1.6).abs() < 1e-12 && vel == v, "{p:?} {vel:?}");
}

/// A robot driving among a bouncing, a waypoint and a random-walk mover, with noisy 50 Hz rays.
fn busy_world() -> World {
    let obstacles = vec![
        Obstacle::circle([1.5, 1.0], 0.3).moving(Motion::constant_velocity([-0.7, 0.4])),
        Obstacle::rectangle([-1.5, -1.5], [0.3, 0.2], 0.2)
            .moving(Motion::waypoints(vec![[1.5, -1.5], [1.5, -2.2]], 0.6)),
        Obstacle::circle([-1.5, 1.8], 0.25).moving(Motion::random_walk(0.9, 4)),
        Obstacle::rectangle([2.0, -0.3], [0.2, 0.4], 0.0),
    ];
    common::noisy_world(arena(3.0), obstacles, 16, 2)
}

/// The wheel inputs of [`busy_world`]'s drive at step `n`: arcs one way, then the other.
fn drive_inputs(n: usize) -> (f64, f64) {
    if (n / 700).is_multiple_of(2) {
        (2.0, 1.2)
    } else {
        (1.0, 2.5)
    }
}

#[test]
fn a_clone_and_a_restored_snapshot_mid_motion_continue_bit_for_bit() {
    let mut original = busy_world();
    common::observed_run(&mut original, 0..3000, drive_inputs);
    common::assert_copies_continue(&mut original, 3000..8000, drive_inputs);
    // Motion off survives a snapshot too.
    original.set_obstacle_motion(false);
    let mut again = World::restore(&original.snapshot().unwrap()).unwrap();
    assert!(!again.obstacle_motion());
    assert!(
        common::observed_run(&mut again, 8000..8500, drive_inputs)
            == common::observed_run(&mut original, 8000..8500, drive_inputs)
    );
}

#[test]
fn bad_motions_are_refused_naming_the_obstacle_and_the_key() {
    let err = |o: Obstacle| -> String {
        World::new(&WorldDescription {
            arena: Some(arena(3.0)),
            obstacles: vec![o.named("cart")],
            ..WorldDescription::default()
        })
        .unwrap_err()
        .to_string()
    };
    let disc = || Obstacle::circle([1.5, 1.5], 0.2);
    for (motion, key) in [
        (
            Motion::constant_velocity([f64::NAN, 0.0]),
            "motion.velocity[0]",
        ),
        (Motion::waypoints(vec![[0.0, 2.0]], 0.0), "motion.speed"),
        (
            Motion::waypoints(vec![[0.0, 2.0]], f64::INFINITY),
            "motion.speed",
        ),
        (Motion::waypoints(vec![], 1.0), "motion.points"),
        (
            Motion::waypoints(vec![[0.0, f64::NAN]], 1.0),
            "motion.points[0][1]",
        ),
        (Motion::waypoints(vec![[1.5, 1.5]], 1.0), "motion.points[0]"),
        (
            Motion::waypoints(vec![[0.0, 1.0], [0.0, 1.0]], 1.0),
            "motion.points[1]",
        ),
        (Motion::random_walk(-1.0, 0), "motion.max_speed"),
        (
            Motion::RandomWalk {
                max_speed: 1.0,
                seed: 0,
                turn_std: -0.1,
                speed_std: None,
            },
            "motion.turn_std",
        ),
        (
            Motion::RandomWalk {
                max_speed: 1.0,
                seed: 0,
                turn_std: 1.0,
                speed_std: Some(f64::NAN),
            },
            "motion.speed_std",
        ),
        // A TOML integer is a signed 64-bit one: 2^63 could not be read back from a scenario.
        (Motion::random_walk(1.0, 1 << 63), "motion.seed"),
        // 2.9 + 0.2 reaches past the arena's x_max = 3.
        (Motion::waypoints(vec![[2.9, 0.0]], 1.0), "motion.points[0]"),
    ] {
        let e = err(disc().moving(motion.clone()));
        assert!(e.contains("cart") && e.contains(key), "{motion:?}: {e}");
    }
    // Starting over the robot, in a wall, or on another obstacle.
    let e = err(Obstacle::circle([0.3, 0.0], 0.2).moving(Motion::constant_velocity([1.0, 0.0])));
    assert!(e.contains("cart") && e.contains("robot's start"), "{e}");
    let e = err(Obstacle::circle([2.9, 0.0], 0.2).moving(Motion::constant_velocity([1.0, 0.0])));
    assert!(e.contains("cart") && e.contains("arena_east"), "{e}");
    let w = WorldDescription {
        arena: Some(arena(3.0)),
        obstacles: vec![
            Obstacle::circle([1.5, 1.5], 0.2).named("post"),
            Obstacle::circle([1.7, 1.5], 0.2)
                .named("cart")
                .moving(Motion::random_walk(1.0, 0)),
        ],
        ..WorldDescription::default()
    };
    let e = World::new(&w).unwrap_err();
    assert!(
        matches!(&e, WorldError::Motion { obstacle, reason } if obstacle == "cart" && reason.contains("post")),
        "{e}"
    );
    // A waypoint mover's start is not a place the robot can never reach: it moves away.
    let mut free = w.clone();
    free.obstacles.remove(0);
    assert_eq!(
        free.place_point([1.7, 1.5]).unwrap(),
        rapier_world::PointPlacement::Free
    );
}

#[test]
fn the_motion_table_reads_from_toml_and_writes_back() {
    let obstacles = r#"
        [[obstacles]]
        shape = "circle"
        name = "ball"
        center = [2.0, 1.0]
        radius = 0.3
        motion = { kind = "constant_velocity", velocity = [0.4, 0.0] }
        [[obstacles]]
        shape = "box"
        center = [-2.0, -2.0]
        half_extents = [0.3, 0.2]
        motion = { kind = "waypoints", points = [[2.0, -2.0]], speed = 0.5 }
        [[obstacles]]
        shape = "polygon"
        vertices = [[-2.5, 2.0], [-1.5, 2.0], [-2.0, 2.8]]
        motion = { kind = "random_walk", max_speed = 0.6, seed = 7, turn_std = 0.5 }
        [[obstacles]]
        shape = "circle"
        center = [0.0, -3.0]
        radius = 0.2
    "#;
    let text = format!(
        "start = {{ x = 0.0, y = 0.0 }}\n{}{obstacles}",
        common::square_arena_toml(4.0)
    );
    let desc: WorldDescription = toml::from_str(&text).unwrap();
    assert_eq!(
        desc.obstacles[0].motion(),
        Some(&Motion::constant_velocity([0.4, 0.0]))
    );
    assert_eq!(
        desc.obstacles[2].motion(),
        Some(&Motion::RandomWalk {
            max_speed: 0.6,
            seed: 7,
            turn_std: 0.5,
            speed_std: None
        })
    );
    assert!(desc.obstacles[3].motion().is_none());
    let back: WorldDescription = toml::from_str(&toml::to_string(&desc).unwrap()).unwrap();
    assert_eq!(back, desc);
    // A fixed obstacle writes no motion key.
    assert!(
        !toml::to_string(&desc.obstacles[3])
            .unwrap()
            .contains("motion")
    );
    let w = World::new(&desc).unwrap();
    assert_eq!(
        w.moving_obstacles().map(|m| m.0).collect::<Vec<_>>(),
        [0, 1, 2]
    );
    for bad in [
        r#"motion = { kind = "teleport" }"#,
        r#"motion = { kind = "constant_velocity", velocity = [1.0, 0.0], speed = 2.0 }"#,
    ] {
        let text = format!(
            "[[obstacles]]\nshape = \"circle\"\ncenter = [2.0, 0.0]\nradius = 0.2\n{bad}\n"
        );
        let e = toml::from_str::<WorldDescription>(&text)
            .unwrap_err()
            .to_string();
        assert!(e.contains("teleport") || e.contains("speed"), "{e}");
    }
}
