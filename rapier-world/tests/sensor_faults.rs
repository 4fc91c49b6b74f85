//! Range sensor faults: dropouts (a ray reads `max_range`) and spurious returns (a ray reads
//! uniform in [0, true range)), each at its rate per ray and scan. Checked against the
//! binomial law of the counts, a Kolmogorov–Smirnov bound on the spurious readings' spread,
//! an independent replay of the Gaussian model (Box–Muller on the seeded ChaCha8 stream,
//! the model before the two rates existed), and the keys' validation.
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rapier_world::{Obstacle, SensorParams, World, WorldDescription};

const DT: f64 = 1e-3;
const MAX_RANGE: f64 = 5.0;

/// A wall ahead (its face on x = 3) and a pillar to the left; 18 rays over 340°, so some rays
/// hit the wall, some the pillar and some nothing. One scan per 1 ms step (rate = 1/dt).
fn scene(sensors: SensorParams) -> WorldDescription {
    WorldDescription {
        obstacles: vec![
            Obstacle::rectangle([3.5, 0.0], [0.5, 20.0], 0.0).named("wall"),
            Obstacle::circle([0.5, 2.5], 0.9).named("pillar"),
        ],
        sensors: SensorParams {
            count: 18,
            fov: 340f64.to_radians(),
            max_range: MAX_RANGE,
            rate: 1000.0,
            ..sensors
        },
        ..WorldDescription::default()
    }
}

/// (reading, true range) of every ray of `scans` scans of the robot at rest (scan 0 included).
fn readings(desc: &WorldDescription, scans: usize) -> Vec<(f64, f64)> {
    let mut w = World::new(desc).unwrap();
    let mut out = Vec::new();
    for k in 0..scans {
        if k > 0 {
            w.step(0.0, 0.0, DT).unwrap();
        }
        assert_eq!(w.scan_index(), k as u64);
        out.extend(
            w.ranges()
                .iter()
                .copied()
                .zip(w.exact_ranges().iter().copied()),
        );
    }
    out
}

/// |count − n p| ≤ 5 √(n p (1 − p)): a binomial count within 5 standard deviations of its
/// mean (the normal approximation; n p ≥ 100 here, two-sided tail below 1e-6).
fn assert_binomial(what: &str, count: usize, n: usize, p: f64) {
    let mean = n as f64 * p;
    let sd = (mean * (1.0 - p)).sqrt();
    assert!(
        mean >= 100.0,
        "{what}: n p = {mean} too small for the bound"
    );
    assert!(
        (count as f64 - mean).abs() <= 5.0 * sd,
        "{what}: {count} of {n}, expected {mean:.1} ± 5·{sd:.1}"
    );
}

#[test]
fn dropouts_come_at_their_rate_and_read_the_max_range() {
    for p in [0.02, 0.1] {
        let desc = scene(SensorParams {
            dropout: p,
            seed: 11,
            ..SensorParams::default()
        });
        let r = readings(&desc, 3000);
        // Rays that hit something: a dropout shows as max_range, anything else is exact.
        let hits: Vec<&(f64, f64)> = r.iter().filter(|(_, d)| *d < MAX_RANGE).collect();
        assert!(hits.len() > 5 * 3000, "{} hitting rays", hits.len());
        let dropped = hits.iter().filter(|(m, _)| *m == MAX_RANGE).count();
        assert!(
            hits.iter().all(|(m, d)| *m == MAX_RANGE || m == d),
            "a reading that is neither exact nor a dropout"
        );
        assert_binomial(&format!("dropout {p}"), dropped, hits.len(), p);
        // A ray that hits nothing reads max_range either way.
        assert!(r.iter().all(|(m, d)| *d < MAX_RANGE || *m == MAX_RANGE));
    }
}

/// The Kolmogorov–Smirnov statistic D = sup |F_n(u) − u| of samples against the uniform law
/// on [0, 1).
fn ks_uniform(mut u: Vec<f64>) -> f64 {
    u.sort_by(f64::total_cmp);
    let n = u.len() as f64;
    u.iter()
        .enumerate()
        .map(|(i, &x)| (x - i as f64 / n).max((i + 1) as f64 / n - x))
        .fold(0.0, f64::max)
}

#[test]
fn spurious_returns_come_at_their_rate_uniform_below_the_true_range() {
    let q = 0.05;
    let desc = scene(SensorParams {
        spurious: q,
        seed: 5,
        ..SensorParams::default()
    });
    let r = readings(&desc, 2000);
    // Without σ and dropouts a reading is exact or spurious; a spurious one is below the true
    // range (u·d with u < 1), so the two are told apart by the reading alone.
    let spurious: Vec<&(f64, f64)> = r.iter().filter(|(m, d)| m != d).collect();
    assert!(spurious.iter().all(|(m, d)| *m >= 0.0 && m < d));
    assert_binomial("spurious", spurious.len(), r.len(), q);
    // Both kinds of ray (a hit, and a miss whose true range is max_range) get spurious
    // returns.
    assert!(spurious.iter().any(|(_, d)| *d == MAX_RANGE));
    assert!(spurious.iter().any(|(_, d)| *d < MAX_RANGE));
    // reading / true range is uniform on [0, 1). √n D converges in law to Kolmogorov's K,
    // P(K > x) = 2 Σ_{k≥1} (−1)^(k−1) e^(−2 k² x²): P(K > 1.95) = 2 e^(−7.605) − … ≈ 1.0e-3.
    let n = spurious.len();
    let d = ks_uniform(spurious.iter().map(|(m, d)| m / d).collect());
    assert!(
        (n as f64).sqrt() * d < 1.95,
        "KS: √{n}·D = {} (D = {d})",
        (n as f64).sqrt() * d
    );
    // The bound can fail: readings uniform on [0, 0.9 d) would give D = 0.1, √n D ≈ 8.
    assert!((n as f64).sqrt() * 0.1 > 1.95);
}

#[test]
fn a_spurious_return_takes_the_place_of_a_dropout() {
    // With both rates: a reading is spurious with probability q, a dropout with p (1 − q).
    let (p, q) = (0.1, 0.05);
    let desc = scene(SensorParams {
        dropout: p,
        spurious: q,
        seed: 2,
        ..SensorParams::default()
    });
    let r = readings(&desc, 3000);
    let hits: Vec<&(f64, f64)> = r.iter().filter(|(_, d)| *d < MAX_RANGE).collect();
    let dropped = hits.iter().filter(|(m, _)| *m == MAX_RANGE).count();
    let spurious = hits.iter().filter(|(m, d)| m < d).count();
    assert_eq!(
        dropped + spurious + hits.iter().filter(|(m, d)| m == d).count(),
        hits.len()
    );
    assert_binomial("dropout", dropped, hits.len(), p * (1.0 - q));
    assert_binomial("spurious", spurious, hits.len(), q);
}

/// The Gaussian model of `noise_std` as it was before the two rates: per scan, ray by ray,
/// z = √(−2 ln(1 − U₁)) cos(2π U₂) from the ChaCha8 stream of `seed`, the reading
/// clamp(d + σ z, 0, max_range).
fn gaussian_replay(sensors: &SensorParams, exact: &[f64], rng: &mut ChaCha8Rng) -> Vec<f64> {
    exact
        .iter()
        .map(|&d| {
            let u1: f64 = 1.0 - rng.random::<f64>();
            let u2: f64 = rng.random::<f64>();
            let z = (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos();
            (d + sensors.noise_std * z).clamp(0.0, sensors.max_range)
        })
        .collect()
}

#[test]
fn noise_std_alone_reads_as_before_the_rates_existed() {
    let base = "[obstacles]\nshape = \"circle\"\ncenter = [2.0, 0.5]\nradius = 0.6\n\
                [sensors]\ncount = 12\nfov = 6.0\nmax_range = 5.0\nnoise_std = 0.3\n\
                seed = 21\nrate = 1000.0\n"
        .replace("[obstacles]", "[[obstacles]]");
    let without: WorldDescription = toml::from_str(&base).unwrap();
    let with: WorldDescription =
        toml::from_str(&format!("{base}dropout = 0.0\nspurious = 0.0\n")).unwrap();
    assert_eq!(without, with);
    let mut a = World::new(&without).unwrap();
    let mut b = World::new(&with).unwrap();
    let mut rng = ChaCha8Rng::seed_from_u64(21);
    let mut clamped = 0;
    for k in 0..500 {
        if k > 0 {
            // Driving, so the true ranges change from scan to scan.
            a.step(1.0, 0.6, DT).unwrap();
            b.step(1.0, 0.6, DT).unwrap();
        }
        assert_eq!(a.ranges(), b.ranges(), "scan {k}");
        let replay = gaussian_replay(&without.sensors, a.exact_ranges(), &mut rng);
        assert_eq!(
            a.ranges(),
            &replay[..],
            "scan {k}: the Gaussian model's draws"
        );
        clamped += a.ranges().iter().filter(|&&m| m == 5.0).count();
    }
    // σ = 0.3 m near the 5 m max range: the clamp is exercised too.
    assert!(clamped > 0);
    // Zero rates are left out of a written description, as before the keys existed.
    let text = toml::to_string(&with).unwrap();
    assert!(
        !text.contains("dropout") && !text.contains("spurious"),
        "{text}"
    );
    let again: WorldDescription = toml::from_str(&text).unwrap();
    assert_eq!(again, with);
    let faulty = WorldDescription {
        sensors: SensorParams {
            dropout: 0.02,
            spurious: 0.01,
            ..with.sensors
        },
        ..with
    };
    let text = toml::to_string(&faulty).unwrap();
    assert!(
        text.contains("dropout = 0.02") && text.contains("spurious = 0.01"),
        "{text}"
    );
    assert_eq!(toml::from_str::<WorldDescription>(&text).unwrap(), faulty);
}

#[test]
fn the_same_seed_gives_the_same_faults() {
    let sensors = SensorParams {
        noise_std: 0.03,
        dropout: 0.2,
        spurious: 0.1,
        seed: 9,
        ..SensorParams::default()
    };
    let r = readings(&scene(sensors), 200);
    assert_eq!(
        r,
        readings(&scene(sensors), 200),
        "same seed, same readings"
    );
    let other = readings(
        &scene(SensorParams {
            seed: 10,
            ..sensors
        }),
        200,
    );
    assert_ne!(r, other, "another seed, other readings");
    // The true ranges do not depend on the noise.
    assert!(r.iter().zip(&other).all(|(a, b)| a.1 == b.1));
    // A restored snapshot (rates and stream state included) goes on with the same faults.
    let mut w = World::new(&scene(sensors)).unwrap();
    for _ in 0..50 {
        w.step(0.0, 0.0, DT).unwrap();
    }
    let mut restored = World::restore(&w.snapshot().unwrap()).unwrap();
    for _ in 0..100 {
        w.step(0.0, 0.0, DT).unwrap();
        restored.step(0.0, 0.0, DT).unwrap();
        assert_eq!(w.ranges(), restored.ranges());
    }
}

#[test]
fn bad_rates_are_refused_naming_the_key() {
    for key in ["dropout", "spurious"] {
        for bad in [-0.1, 1.0, 1.5, f64::NAN, f64::INFINITY] {
            let mut sensors = SensorParams::default();
            match key {
                "dropout" => sensors.dropout = bad,
                _ => sensors.spurious = bad,
            }
            let Err(e) = World::new(&scene(sensors)) else {
                panic!("{key} = {bad} was accepted");
            };
            let text = e.to_string();
            assert!(
                text.contains(&format!("sensors.{key}")),
                "{key} = {bad}: {text}"
            );
        }
        let mut ok = SensorParams::default();
        match key {
            "dropout" => ok.dropout = 0.999,
            _ => ok.spurious = 0.999,
        }
        assert!(World::new(&scene(ok)).is_ok());
    }
}
