//! Range sensors: readings against analytic ray distances to a known
//! wall and circle; seeded Gaussian noise statistics.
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
    let sensors = SensorParams {
        count: 9,
        max_range: 10.0,
        noise_std: 0.05,
        seed: 7,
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
