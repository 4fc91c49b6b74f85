//! Range sensors: readings against analytic ray distances to a known
//! wall and circle; seeded Gaussian noise statistics; the scan schedule (scan k at the first
//! step ending at t ≥ k/rate) and held scans against an analytic cast from the scan pose.
use rapier_world::{Obstacle, Pose, SensorParams, World, WorldDescription};

/// Smallest s ≥ 0 with |o + s d − c| = R (d a unit vector), if any.
fn ray_circle(o: [f64; 2], d: [f64; 2], c: [f64; 2], radius: f64) -> Option<f64> {
    let f = [o[0] - c[0], o[1] - c[1]];
    let b = f[0] * d[0] + f[1] * d[1];
    let q = f[0] * f[0] + f[1] * f[1] - radius * radius;
    let disc = b * b - q;
    if disc < 0.0 {
        return None;
    }
    let s = -b - disc.sqrt();
    (s >= 0.0).then_some(s)
}

/// Distance along the ray to the line x = x0 (only hitting from the left).
fn ray_plane_x(o: [f64; 2], d: [f64; 2], x0: f64) -> Option<f64> {
    (d[0] > 1e-12)
        .then(|| (x0 - o[0]) / d[0])
        .filter(|&s| s >= 0.0)
}

fn scene(start: Pose, sensors: SensorParams) -> WorldDescription {
    WorldDescription {
        obstacles: vec![
            // A long wall whose left face is the line x = 3.
            Obstacle::rectangle([3.5, 0.0], [0.5, 20.0], 0.0).named("wall"),
            Obstacle::circle([0.5, 2.5], 0.9).named("pillar"),
        ],
        sensors,
        start,
        ..WorldDescription::default()
    }
}

#[test]
fn ranges_match_analytic_distances_to_a_wall_and_a_circle() {
    let start = Pose {
        x: 0.3,
        y: -0.2,
        theta: 0.4,
    };
    let sensors = SensorParams {
        count: 25,
        fov: 1.5 * std::f64::consts::PI,
        max_range: 5.0,
        ..SensorParams::default()
    };
    let w = World::new(&scene(start, sensors)).unwrap();
    let angles = w.ray_angles().to_vec();
    assert_eq!(angles.len(), 25);
    assert!((angles[0] + 0.75 * std::f64::consts::PI).abs() < 1e-15);
    assert!((angles[24] - 0.75 * std::f64::consts::PI).abs() < 1e-15);
    let o = [start.x, start.y];
    let (mut hit_wall, mut hit_pillar, mut missed) = (0, 0, 0);
    for (a, &measured) in angles.iter().zip(w.ranges()) {
        let phi = start.theta + a;
        let d = [phi.cos(), phi.sin()];
        let wall = ray_plane_x(o, d, 3.0);
        let pillar = ray_circle(o, d, [0.5, 2.5], 0.9);
        let exact = [wall, pillar]
            .into_iter()
            .flatten()
            .fold(sensors.max_range, f64::min);
        assert!(
            (measured - exact).abs() < 1e-9,
            "ray at {a:.3} rad: {measured} vs analytic {exact}"
        );
        match (wall, pillar) {
            (_, Some(p)) if p < sensors.max_range && wall.is_none_or(|w| p < w) => hit_pillar += 1,
            (Some(w), _) if w < sensors.max_range => hit_wall += 1,
            _ => missed += 1,
        }
    }
    // The scene exercises all three cases.
    assert!(
        hit_wall >= 2 && hit_pillar >= 2 && missed >= 2,
        "{hit_wall} {hit_pillar} {missed}"
    );
    assert_eq!(w.ranges(), w.exact_ranges());
}

#[test]
fn ranges_follow_the_robot() {
    // Facing the wall head-on from x = 0: the central ray reads 3 m; after turning the robot
    // to face −x the same ray reads the max range (5 m).
    let sensors = SensorParams {
        count: 3,
        fov: std::f64::consts::FRAC_PI_2,
        max_range: 5.0,
        ..SensorParams::default()
    };
    let w = World::new(&scene(Pose::default(), sensors)).unwrap();
    assert!((w.ranges()[1] - 3.0).abs() < 1e-12);
    assert!((w.ranges()[0] - 3.0 * std::f64::consts::SQRT_2).abs() < 1e-12);
    let w = World::new(&scene(
        Pose {
            theta: std::f64::consts::PI,
            ..Pose::default()
        },
        sensors,
    ))
    .unwrap();
    assert_eq!(w.ranges()[1], 5.0);
}

#[test]
fn seeded_noise_is_gaussian_with_the_given_std_and_reproducible() {
    // One scan per 1 ms step (rate = 1/dt): 2000 independent scans.
    let sensors = SensorParams {
        count: 9,
        max_range: 10.0,
        noise_std: 0.05,
        seed: 7,
        rate: 1000.0,
        ..SensorParams::default()
    };
    let desc = scene(Pose::default(), sensors);
    let collect = |desc: &WorldDescription| {
        let mut w = World::new(desc).unwrap();
        let mut errors = Vec::new();
        for _ in 0..2000 {
            w.step(0.0, 0.0, 1e-3).unwrap();
            for (n, e) in w.ranges().iter().zip(w.exact_ranges()) {
                // Readings at the max range are clamped (truncated noise): leave them out.
                if *e < 9.0 {
                    errors.push(n - e);
                }
            }
        }
        errors
    };
    let errors = collect(&desc);
    assert_eq!(errors.len(), 8 * 2000);
    let n = errors.len() as f64;
    let mean = errors.iter().sum::<f64>() / n;
    let std = (errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt();
    // 16 000 samples (8 rays hit): standard error of the mean 0.05/√16000 ≈ 4e-4, of the
    // std ≈ 2.8e-4.
    assert!(mean.abs() < 2e-3, "mean {mean}");
    assert!((std / 0.05 - 1.0).abs() < 0.03, "std {std}");
    // Fraction within one σ for a Gaussian: erf(1/√2) = 0.682689….
    let within = errors.iter().filter(|e| e.abs() < 0.05).count() as f64 / n;
    assert!((within - 0.6827).abs() < 0.015, "within 1σ: {within}");
    assert_eq!(errors, collect(&desc), "same seed, same readings");
    let other = WorldDescription {
        sensors: SensorParams { seed: 8, ..sensors },
        ..desc
    };
    assert_ne!(errors, collect(&other), "another seed, other readings");
}

const DT: f64 = 1e-3;
/// Wheel inputs that drive the robot forwards on a left-hand curve (radius ≈ 1.8 m about
/// (0, 1.8)), so that its pose changes between scans.
const U_R: f64 = 1.2;
const U_L: f64 = 0.8;

/// An open plane with one disc obstacle ahead of the robot, 31 rays over ±60°, 4 m.
fn pillar_scene(rate: f64, noise_std: f64) -> WorldDescription {
    WorldDescription {
        obstacles: vec![Obstacle::circle(PILLAR, PILLAR_RADIUS).named("pillar")],
        sensors: SensorParams {
            count: 31,
            fov: 120f64.to_radians(),
            max_range: 4.0,
            noise_std,
            seed: 3,
            rate,
            ..SensorParams::default()
        },
        ..WorldDescription::default()
    }
}

const PILLAR: [f64; 2] = [2.5, 0.3];
const PILLAR_RADIUS: f64 = 0.5;

/// The analytic readings of the pillar scene's rays cast from `pose`.
fn analytic_scan(pose: Pose, angles: &[f64], max_range: f64) -> Vec<f64> {
    angles
        .iter()
        .map(|a| {
            let phi = pose.theta + a;
            ray_circle(
                [pose.x, pose.y],
                [phi.cos(), phi.sin()],
                PILLAR,
                PILLAR_RADIUS,
            )
            .map_or(max_range, |s| s.min(max_range))
        })
        .collect()
}

/// Scan k is due at the first 1 ms step n with n·1 ms ≥ k/rate, i.e. n = ⌈1000 k / rate⌉; for
/// an integer rate the index after step n is therefore ⌊rate · n / 1000⌋ (integer arithmetic,
/// independent of the world's float time). 20 Hz: a scan every 50 steps; 30 Hz: at steps 34,
/// 67, 100, 134, … Between scans the index, time, pose and readings are held; a new scan
/// carries the time and the pose of the step that cast it.
#[test]
fn scans_are_cast_at_k_over_rate_and_held_in_between() {
    for rate in [20_u64, 30, 7] {
        let mut w = World::new(&pillar_scene(rate as f64, 0.0)).unwrap();
        assert_eq!(w.scan_index(), 0);
        assert_eq!(w.scan_time(), 0.0);
        assert_eq!(w.scan_pose(), w.pose(), "scan 0 at the start pose");
        let mut scans = 0;
        for n in 1..=2000_u64 {
            let before = (
                w.scan_index(),
                w.scan_time(),
                w.scan_pose(),
                w.ranges().to_vec(),
            );
            w.step(U_R, U_L, DT).unwrap();
            let expected = rate * n / 1000;
            assert_eq!(w.scan_index(), expected, "{rate} Hz, step {n}");
            if w.scan_index() == before.0 {
                assert_eq!(w.scan_time(), before.1, "{rate} Hz, step {n}");
                assert_eq!(w.scan_pose(), before.2, "{rate} Hz, step {n}");
                assert_eq!(w.ranges(), &before.3[..], "{rate} Hz, step {n}");
                continue;
            }
            scans += 1;
            let k = w.scan_index();
            assert_eq!(k, before.0 + 1, "one scan at a time at {rate} Hz ≤ 1/dt");
            assert_eq!(w.scan_time(), w.time());
            assert_eq!(w.scan_pose(), w.pose());
            // The first step at or after k / rate (to the schedule's 1 ns slack).
            let due = k as f64 / rate as f64;
            assert!(
                w.time() >= due - 1e-9 && w.time() - DT < due,
                "{rate} Hz scan {k}"
            );
        }
        assert_eq!(scans, 2 * rate, "{rate} Hz over 2 s");
    }
}

/// Between scans the readings are those of the rays cast from the scan pose: they equal an
/// independent ray–circle intersection from `scan_pose` (to 1e-9 m) at every step, and
/// differ from the same cast from the robot's current pose just before the next scan (the
/// robot has moved by then, so the readings really are held).
#[test]
fn held_readings_equal_an_analytic_cast_from_the_scan_pose() {
    let mut w = World::new(&pillar_scene(20.0, 0.0)).unwrap();
    let angles = w.ray_angles().to_vec();
    let (mut checked, mut stale) = (0, 0);
    let mut pillar_rays = usize::MAX;
    for n in 1..=1500 {
        w.step(U_R, U_L, DT).unwrap();
        let from_scan = analytic_scan(w.scan_pose(), &angles, 4.0);
        for (i, (&r, &e)) in w.ranges().iter().zip(&from_scan).enumerate() {
            assert!(
                (r - e).abs() < 1e-9,
                "step {n} ray {i}: {r} vs analytic {e}"
            );
        }
        assert_eq!(w.ranges(), w.exact_ranges());
        pillar_rays = pillar_rays.min(from_scan.iter().filter(|&&r| r < 4.0).count());
        checked += 1;
        if n % 50 == 49 {
            // 49 ms after the scan: the robot has moved on.
            let now = analytic_scan(w.pose(), &angles, 4.0);
            let moved = (w.pose().x - w.scan_pose().x).hypot(w.pose().y - w.scan_pose().y);
            let worst = now
                .iter()
                .zip(w.ranges())
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            if n > 200 {
                assert!(moved > 5e-3, "step {n}: moved {moved} m since the scan");
                assert!(worst > 1e-3, "step {n}: held readings {worst} m from now");
                stale += 1;
            }
        }
    }
    assert!(
        pillar_rays >= 3,
        "the pillar stays in sight: {pillar_rays} rays"
    );
    assert_eq!((checked, stale), (1500, 26));
}

/// With rate ≥ 1/dt the sensors scan every step, as before the rate existed: the index counts
/// the steps, the scan pose is the current pose and the readings equal the analytic cast from
/// it. The 20 Hz world (same physics: the sensors do not act on the robot) reads exactly the
/// same at its scan steps.
#[test]
fn a_rate_of_at_least_one_over_dt_scans_every_step() {
    let mut slow = World::new(&pillar_scene(20.0, 0.0)).unwrap();
    for rate in [1000.0, 4321.0, 1e12] {
        let mut w = World::new(&pillar_scene(rate, 0.0)).unwrap();
        let angles = w.ray_angles().to_vec();
        for n in 1..=1000_u64 {
            w.step(U_R, U_L, DT).unwrap();
            assert_eq!(w.scan_index(), n, "{rate} Hz step {n}");
            assert_eq!(w.scan_pose(), w.pose());
            assert_eq!(w.scan_time(), w.time());
            let exact = analytic_scan(w.pose(), &angles, 4.0);
            for (&r, &e) in w.ranges().iter().zip(&exact) {
                assert!((r - e).abs() < 1e-9, "{rate} Hz step {n}: {r} vs {e}");
            }
            if rate == 1000.0 {
                slow.step(U_R, U_L, DT).unwrap();
                assert_eq!(slow.pose(), w.pose(), "step {n}");
                if n % 50 == 0 {
                    assert_eq!(slow.scan_index(), n / 50);
                    assert_eq!(slow.ranges(), w.ranges(), "step {n}");
                }
            }
        }
    }
}

/// Steps longer than the scan period: one scan covers every scan time that fell in the step,
/// and the schedule stays on k / rate (no burst of catch-up scans afterwards).
#[test]
fn a_long_step_casts_one_scan_and_keeps_the_schedule() {
    let mut w = World::new(&pillar_scene(20.0, 0.0)).unwrap();
    for k in 1..=3 {
        // 0.1 s: scan times 0.05 k' for two k' fall in each step.
        w.step(0.0, 0.0, 0.1).unwrap();
        assert_eq!(w.scan_index(), k);
    }
    // The next scan time is 0.35 s: 50 steps of 1 ms from t = 0.3 s.
    for n in 1..=120 {
        w.step(0.0, 0.0, DT).unwrap();
        let expected = 3 + u64::from(n >= 50) + u64::from(n >= 100);
        assert_eq!(w.scan_index(), expected, "step {n} after t = 0.3 s");
    }
}

/// Noise is drawn once per ray per scan from the seeded stream: held between scans, and the
/// k-th scan of a 20 Hz world reads the same noisy values as the k-th scan of a world that
/// scans every step (robot at rest, so the exact readings are the same in both).
#[test]
fn noise_is_drawn_per_scan() {
    let mut slow = World::new(&pillar_scene(20.0, 0.05)).unwrap();
    let mut fast = World::new(&pillar_scene(1000.0, 0.05)).unwrap();
    let mut fast_scans = vec![fast.ranges().to_vec()];
    for _ in 0..10 {
        fast.step(0.0, 0.0, DT).unwrap();
        fast_scans.push(fast.ranges().to_vec());
    }
    assert_ne!(fast_scans[1], fast_scans[2], "fresh noise at every scan");
    assert_eq!(slow.ranges(), &fast_scans[0][..]);
    let mut previous = slow.ranges().to_vec();
    for n in 1..=500 {
        slow.step(0.0, 0.0, DT).unwrap();
        let k = slow.scan_index() as usize;
        assert_eq!(k, n / 50);
        if n % 50 == 0 {
            assert_ne!(slow.ranges(), &previous[..], "step {n}: a new draw");
            assert_eq!(slow.ranges(), &fast_scans[k][..], "scan {k}");
            assert_eq!(slow.exact_ranges(), fast.exact_ranges());
        } else {
            assert_eq!(slow.ranges(), &previous[..], "step {n}: held");
        }
        previous = slow.ranges().to_vec();
    }
}
