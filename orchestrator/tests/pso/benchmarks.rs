//! Benchmark functions: their values against their definitions, and the swarm's medians over
//! 30 seeds against pyswarms 1.3.0.

use std::time::Instant;

use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::{Boundary, NoObserver, Pso, PsoConfig};

/// The median of `v` (the mean of the middle two for an even count).
fn median(v: &[f64]) -> f64 {
    let mut v = v.to_vec();
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n.is_multiple_of(2) {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    } else {
        v[n / 2]
    }
}

#[test]
fn benchmark_functions_match_their_definitions() {
    let n = 10;
    for f in Function::ALL {
        let x = f.minimiser(n);
        let v = f.value(&x);
        assert!(v.abs() < 1e-12, "{}: f(x*) = {v}", f.name());
        // x* is a minimum: every coordinate step of ±1e-3 increases f.
        for d in 0..n {
            for s in [-1e-3, 1e-3] {
                let mut y = x.clone();
                y[d] += s;
                assert!(f.value(&y) > v, "{}: not a minimum along {d}", f.name());
            }
        }
    }
    // Hand-computed values from the definitions.
    let ones = vec![1.0; n];
    let zeros = vec![0.0; n];
    let ramp: Vec<f64> = (1..=n).map(|i| i as f64).collect();
    // Σ i² = n(n+1)(2n+1)/6 = 385.
    assert_eq!(Function::Sphere.value(&ramp), 385.0);
    // Rosenbrock(0) = Σ_{i<n−1} (1 − 0)² = n − 1.
    assert_eq!(Function::Rosenbrock.value(&zeros), 9.0);
    // Rosenbrock(1, 2): 100(2 − 1)² + 0 = 100.
    assert_eq!(Function::Rosenbrock.value(&[1.0, 2.0]), 100.0);
    // Rastrigin(1) = 10n + n(1 − 10·cos 2π) = n.
    assert!((Function::Rastrigin.value(&ones) - 10.0).abs() < 1e-12);
    // Rastrigin(0.5) = 10n + n(0.25 + 10) = 20.25 n.
    assert!((Function::Rastrigin.value(&vec![0.5; n]) - 202.5).abs() < 1e-12);
    // Ackley(1) = −20 e^{−0.2} − e^{cos 2π} + 20 + e = 20(1 − e^{−0.2}).
    let expected = 20.0 * (1.0 - (-0.2f64).exp());
    assert!((Function::Ackley.value(&ones) - expected).abs() < 1e-12);
}

/// Reference medians of the best cost over seeds 0..29, 10-D, 40 particles × 60 iterations,
/// c1 = 1, c2 = 1.3, w 0.9 → 0.3, periodic boundaries, no velocity clamp: pyswarms 1.3.0
/// (`GlobalBestPSO`, numpy seeds 0..29) measured by `benches/pyswarms_compare.py`, which writes
/// them to JSON and is the place to re-measure them (docs/benchmarks.md, docs/pso.md).
const PYSWARMS_MEDIANS: [(Function, f64); 4] = [
    (Function::Sphere, 1.0e-2),
    (Function::Rosenbrock, 43.6),
    (Function::Rastrigin, 11.1),
    (Function::Ackley, 1.16),
];

#[test]
fn benchmark_medians_are_no_worse_than_pyswarms() {
    let config = PsoConfig::default();
    assert_eq!(
        (config.particles, config.iterations, config.c1, config.c2),
        (40, 60, 1.0, 1.3)
    );
    assert_eq!((config.inertia.start, config.inertia.end), (0.9, 0.3));
    assert_eq!(config.boundary, Boundary::Periodic);
    for (f, reference) in PYSWARMS_MEDIANS {
        let start = Instant::now();
        let bench = Benchmark::new(f, 10);
        let space = bench.space().unwrap();
        let best: Vec<f64> = (0..30)
            .map(|seed| {
                let pso = Pso::new(
                    PsoConfig {
                        seed,
                        threads: 1,
                        ..PsoConfig::default()
                    },
                    space.clone(),
                )
                .unwrap();
                let r = pso.run(&bench, &mut NoObserver).unwrap();
                assert_eq!(r.counters.evaluations, 40 * 60);
                assert!((r.best_cost - f.value(&r.best_position)).abs() == 0.0);
                r.best_cost
            })
            .collect();
        let m = median(&best);
        println!(
            "{:10} median best over 30 seeds = {m:.4e} (pyswarms 1.3.0: {reference:.4e}), {:.2} s",
            f.name(),
            start.elapsed().as_secs_f64()
        );
        assert!(
            m <= reference,
            "{}: median {m} > reference {reference}",
            f.name()
        );
    }
}
