//! Tests of the particle swarm optimiser (paper eq. 24–25, Table 1): benchmark medians against
//! pyswarms 1.3.0, thread-count reproducibility, exact pruning, checkpoints (including a SIGKILL'ed
//! child process), fixed coordinates, failure handling and bad configurations.
//!
//! Run with `cargo test --release -p fopid-orchestrator --test suite pso:: -- --nocapture` to see the
//! measured medians.

use crate::common;
use crate::common::kill_at_checkpoint;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::checkpoint::FORMAT;
use fopid_pso::{
    Boundary, Checkpoint, CheckpointObserver, Coordinate, Evaluation, FnObserver, NoObserver,
    Objective, ObserverError, Progress, Pso, PsoConfig, PsoError, PsoResult, SearchSpace,
    VelocityInit,
};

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

fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

/// Bit-for-bit equality of two results, including the complete final swarm state.
fn assert_identical(a: &PsoResult, b: &PsoResult, what: &str) {
    assert_eq!(
        bits(&a.best_position),
        bits(&b.best_position),
        "{what}: best position"
    );
    assert_eq!(
        a.best_cost.to_bits(),
        b.best_cost.to_bits(),
        "{what}: best cost"
    );
    let hist = |r: &PsoResult| -> Vec<(u64, Option<u64>)> {
        r.history
            .iter()
            .map(|h| (h.best_cost.to_bits(), h.mean_cost.map(f64::to_bits)))
            .collect()
    };
    assert_eq!(hist(a), hist(b), "{what}: cost history");
    // serde_json writes the shortest representation that round-trips, so equal text means
    // equal bits for every float of the state.
    assert_eq!(
        serde_json::to_string(&a.state).unwrap(),
        serde_json::to_string(&b.state).unwrap(),
        "{what}: final swarm state"
    );
}

// ---------------------------------------------------------------------------------------------
// Benchmark functions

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

// ---------------------------------------------------------------------------------------------
// Reproducibility

#[test]
fn same_seed_gives_bit_identical_results_for_any_thread_count() {
    let bench = Benchmark::new(Function::Rastrigin, 10);
    let run = |threads: usize, seed: u64| {
        let pso = Pso::new(
            PsoConfig {
                seed,
                threads,
                iterations: 30,
                ..PsoConfig::default()
            },
            bench.space().unwrap(),
        )
        .unwrap();
        pso.run(&bench, &mut NoObserver).unwrap()
    };
    let one = run(1, 42);
    let two = run(2, 42);
    let three = run(3, 42);
    assert_identical(&one, &two, "1 vs 2 threads");
    assert_identical(&one, &three, "1 vs 3 threads");
    // The seed matters: another seed takes another path.
    let other = run(2, 43);
    assert_ne!(bits(&one.best_position), bits(&other.best_position));
}

/// Evaluates whole iterations "elsewhere": sequentially, in reverse particle order, counting
/// the batches, or fails/answers short when told to.
struct Batched<'a> {
    inner: &'a Benchmark,
    batches: AtomicU64,
    fail_at: Option<u64>,
    short: bool,
}

impl Objective for Batched<'_> {
    fn dimension(&self) -> usize {
        self.inner.dimension()
    }

    fn evaluate(&self, _: &[f64], _: f64) -> Evaluation {
        panic!("the swarm must use evaluate_iteration")
    }

    fn evaluate_iteration(
        &self,
        points: &[(&[f64], f64)],
    ) -> Option<Result<Vec<Evaluation>, String>> {
        let batch = self.batches.fetch_add(1, Ordering::Relaxed) + 1;
        if self.fail_at == Some(batch) {
            return Some(Err("the cluster is gone".into()));
        }
        let mut out: Vec<(usize, Evaluation)> = points
            .iter()
            .enumerate()
            .rev()
            .map(|(i, &(x, bound))| (i, self.inner.evaluate(x, bound)))
            .collect();
        out.sort_by_key(|(i, _)| *i);
        let mut evaluations: Vec<Evaluation> = out.into_iter().map(|(_, e)| e).collect();
        if self.short {
            evaluations.pop();
        }
        Some(Ok(evaluations))
    }
}

#[test]
fn whole_iteration_evaluation_gives_the_same_swarm_and_its_errors_stop_the_run() {
    let bench = Benchmark::new(Function::Rastrigin, 10);
    let config = PsoConfig {
        seed: 7,
        threads: 2,
        iterations: 20,
        ..PsoConfig::default()
    };
    let pso = Pso::new(config.clone(), bench.space().unwrap()).unwrap();
    let local = pso.run(&bench, &mut NoObserver).unwrap();
    let batched = Batched {
        inner: &bench,
        batches: AtomicU64::new(0),
        fail_at: None,
        short: false,
    };
    let remote = pso.run(&batched, &mut NoObserver).unwrap();
    assert_identical(&local, &remote, "rayon vs whole-iteration evaluation");
    assert_eq!(
        batched.batches.load(Ordering::Relaxed),
        20,
        "one batch per iteration"
    );

    let failing = Batched {
        fail_at: Some(3),
        batches: AtomicU64::new(0),
        ..batched
    };
    match pso.run(&failing, &mut NoObserver) {
        Err(PsoError::Evaluator { iteration, message }) => {
            assert_eq!(iteration, 3);
            assert_eq!(message, "the cluster is gone");
        }
        other => panic!("expected an evaluator error, got {other:?}"),
    }
    let short = Batched {
        short: true,
        fail_at: None,
        batches: AtomicU64::new(0),
        ..failing
    };
    let err = pso.run(&short, &mut NoObserver).unwrap_err().to_string();
    assert!(
        err.contains("39 evaluations returned for 40 particles"),
        "{err}"
    );
}

/// An objective of the given dimension whose cost is `F` of the position (pruning ignored).
struct FnObjective<F>(usize, F);

impl<F: Fn(&[f64]) -> Evaluation + Sync> Objective for FnObjective<F> {
    fn dimension(&self) -> usize {
        self.0
    }

    fn evaluate(&self, x: &[f64], _: f64) -> Evaluation {
        (self.1)(x)
    }
}

// ---------------------------------------------------------------------------------------------
// Deb's rule: failed evaluations ranked by infeasibility

/// Feasible only inside the ball |x − c| ≤ 1 around c = (50, …, 50) in [−100, 100]^5 (cost
/// |x − c|² there); outside, a failure whose infeasibility is the distance to the ball when
/// `graded`, else unknown (+∞, as `Evaluation::failed`). The ball is 1.6e-10 of the box's
/// volume (π^(5/2)/Γ(7/2) ≈ 5.26 of 200^5 = 3.2e11), so 10 particles × 40 iterations
/// sampling the box blindly hit it with probability ≈ 400 × 1.6e-10 ≈ 7e-8: a swarm that
/// finds it has followed the infeasibility down to it.
fn ball_objective(graded: bool) -> impl Objective {
    FnObjective(5, move |x: &[f64]| {
        let d = x.iter().map(|v| (v - 50.0).powi(2)).sum::<f64>().sqrt();
        if d <= 1.0 {
            Evaluation::completed(d * d)
        } else if graded {
            Evaluation::infeasible("outside the ball", d - 1.0)
        } else {
            Evaluation::failed("outside the ball")
        }
    })
}

#[test]
fn an_all_infeasible_swarm_follows_the_infeasibility_to_the_feasible_region() {
    let space = SearchSpace::uniform(5, -100.0, 100.0).unwrap();
    let config = |threads| PsoConfig {
        particles: 10,
        iterations: 40,
        threads,
        ..PsoConfig::default()
    };
    let run = |graded, threads| {
        Pso::new(config(threads), space.clone())
            .unwrap()
            .run(&ball_objective(graded), &mut NoObserver)
            .unwrap()
    };
    let graded = run(true, 1);
    let first = &graded.history[0];
    assert_eq!(first.failed, 10, "every start is infeasible: {first:?}");
    assert!(graded.best_cost <= 1.0, "best {}", graded.best_cost);
    let d = graded
        .best_position
        .iter()
        .map(|v| (v - 50.0).powi(2))
        .sum::<f64>()
        .sqrt();
    assert_eq!(
        d * d,
        graded.best_cost,
        "the best is the ball's cost at its position"
    );
    assert_identical(&graded, &run(true, 2), "graded, 1 vs 2 threads");
    // Failures of unknown infeasibility never become bests: the old, flat behaviour.
    let flat = run(false, 1);
    assert_eq!(flat.best_cost, f64::INFINITY);
    assert!(
        flat.state
            .pbest_infeasibility
            .iter()
            .all(|f| f.is_infinite())
    );
}

// ---------------------------------------------------------------------------------------------
// Exact pruning

/// ISE of a PID loop (derivative on the measurement) around the first-order plant
/// y' = −y + u (exact ZOH, h = 10 ms, 3 s, unit step): the partial ISE only grows, so the
/// evaluation may stop once it exceeds `prune_above`. A diverging loop reports a failure.
struct PidIse {
    steps: u64,
    steps_run: AtomicU64,
    sleep: Option<Duration>,
}

impl PidIse {
    const H: f64 = 0.01;

    fn new() -> Self {
        PidIse {
            steps: 300,
            steps_run: AtomicU64::new(0),
            sleep: None,
        }
    }

    /// Bounds kp ∈ [0, 50], ki ∈ [0, 50], kd ∈ [0, 0.2]: every such loop is stable.
    fn space() -> SearchSpace {
        SearchSpace::new(&[0.0, 0.0, 0.0], &[50.0, 50.0, 0.2])
            .unwrap()
            .with_names(&["kp", "ki", "kd"])
            .unwrap()
    }
}

impl Objective for PidIse {
    fn dimension(&self) -> usize {
        3
    }

    fn evaluate(&self, x: &[f64], prune_above: f64) -> Evaluation {
        if let Some(d) = self.sleep {
            std::thread::sleep(d);
        }
        let (kp, ki, kd) = (x[0], x[1], x[2]);
        let ad = (-Self::H).exp();
        let bd = 1.0 - ad;
        let (mut y, mut y_prev, mut integral, mut ise) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
        for k in 0..self.steps {
            let e = 1.0 - y;
            integral += e * Self::H;
            let u = kp * e + ki * integral - kd * (y - y_prev) / Self::H;
            ise += e * e * Self::H;
            if !ise.is_finite() || y.abs() > 1e6 {
                self.steps_run.fetch_add(k + 1, Ordering::Relaxed);
                return Evaluation::failed("closed loop diverged (|y| > 1e6)");
            }
            if ise > prune_above {
                self.steps_run.fetch_add(k + 1, Ordering::Relaxed);
                return Evaluation::pruned(ise, self.steps - k - 1);
            }
            y_prev = y;
            y = ad * y + bd * u;
        }
        self.steps_run.fetch_add(self.steps, Ordering::Relaxed);
        Evaluation::completed(ise)
    }
}

#[test]
fn pruning_leaves_the_swarm_path_unchanged_and_saves_steps() {
    let run = |prune: bool| {
        let objective = PidIse::new();
        let pso = Pso::new(
            PsoConfig {
                seed: 7,
                particles: 20,
                iterations: 25,
                prune,
                threads: 2,
                ..PsoConfig::default()
            },
            PidIse::space(),
        )
        .unwrap();
        let r = pso.run(&objective, &mut NoObserver).unwrap();
        (r, objective.steps_run.load(Ordering::Relaxed))
    };
    let (off, steps_off) = run(false);
    let (on, steps_on) = run(true);
    assert_eq!(off.counters.pruned, 0);
    assert!(on.counters.pruned > 0, "nothing was pruned");
    // Same positions, velocities, pbests, gbest, RNG positions and best-cost history.
    assert_eq!(bits(&on.best_position), bits(&off.best_position));
    assert_eq!(on.best_cost.to_bits(), off.best_cost.to_bits());
    assert_eq!(on.state.positions, off.state.positions);
    assert_eq!(on.state.velocities, off.state.velocities);
    assert_eq!(on.state.pbest_positions, off.state.pbest_positions);
    assert_eq!(bits(&on.state.pbest_costs), bits(&off.state.pbest_costs));
    assert_eq!(on.state.rng_word_pos, off.state.rng_word_pos);
    let best =
        |r: &PsoResult| -> Vec<u64> { r.history.iter().map(|h| h.best_cost.to_bits()).collect() };
    assert_eq!(best(&on), best(&off));
    // The saved steps are real: the objective ran exactly that many fewer steps.
    assert_eq!(steps_off - steps_on, on.counters.steps_saved);
    assert!(on.counters.steps_saved > 0);
    assert_eq!((on.counters.failed, off.counters.failed), (0, 0));
    assert!(
        off.best_cost.is_finite() && off.best_cost < 0.05,
        "{}",
        off.best_cost
    );
    println!(
        "pruning: {} of {} evaluations pruned, {} of {} steps saved ({:.0} %)",
        on.counters.pruned,
        on.counters.evaluations,
        on.counters.steps_saved,
        steps_off,
        100.0 * on.counters.steps_saved as f64 / steps_off as f64
    );
}

// ---------------------------------------------------------------------------------------------
// Fixed coordinates

/// The 10-D Rastrigin with coordinates 2 and 7 fixed at 0 (their minimiser) takes exactly the
/// path of the 8-D Rastrigin on the free coordinates: fixed coordinates draw no random numbers.
#[test]
fn fixed_coordinates_never_move_and_do_not_perturb_the_rest() {
    let embedded = FnObjective(10, |x: &[f64]| {
        assert!(x[2] == 0.0 && x[7] == 0.0, "fixed coordinate moved: {x:?}");
        let free: Vec<f64> = x
            .iter()
            .enumerate()
            .filter(|(i, _)| *i != 2 && *i != 7)
            .map(|(_, v)| *v)
            .collect();
        Evaluation::completed(Function::Rastrigin.value(&free))
    });
    let config = PsoConfig {
        seed: 11,
        iterations: 20,
        ..PsoConfig::default()
    };
    let space10 = SearchSpace::uniform(10, -5.12, 5.12)
        .unwrap()
        .fix(2, 0.0)
        .unwrap()
        .fix(7, 0.0)
        .unwrap();
    assert_eq!(space10.free_dimension(), 8);
    let mut seen = 0;
    let mut check = FnObserver(|p: &Progress<'_>| -> Result<(), ObserverError> {
        for (x, v) in p.state.positions.iter().zip(&p.state.velocities) {
            assert!(x[2] == 0.0 && x[7] == 0.0 && v[2] == 0.0 && v[7] == 0.0);
        }
        seen += 1;
        Ok(())
    });
    let r10 = Pso::new(config.clone(), space10)
        .unwrap()
        .run(&embedded, &mut check)
        .unwrap();
    assert_eq!(seen, 20);
    let bench8 = Benchmark::new(Function::Rastrigin, 8);
    let r8 = Pso::new(config, bench8.space().unwrap())
        .unwrap()
        .run(&bench8, &mut NoObserver)
        .unwrap();
    let mut free = r10.best_position.clone();
    free.remove(7);
    free.remove(2);
    assert_eq!(bits(&free), bits(&r8.best_position));
    assert_eq!(r10.best_cost.to_bits(), r8.best_cost.to_bits());
}

// ---------------------------------------------------------------------------------------------
// Failures never crash the run

#[test]
fn failures_nan_and_panics_become_infinite_costs_and_are_counted() {
    /// Sphere, except: NaN for x0 > 50, a panic for x0 < −60, a failure for x1 > 80.
    struct Flaky {
        nan: AtomicU64,
        panics: AtomicU64,
        failures: AtomicU64,
    }
    impl Objective for Flaky {
        fn dimension(&self) -> usize {
            4
        }
        fn evaluate(&self, x: &[f64], _: f64) -> Evaluation {
            if x[0] > 50.0 {
                self.nan.fetch_add(1, Ordering::Relaxed);
                Evaluation::completed(f64::NAN)
            } else if x[0] < -60.0 {
                self.panics.fetch_add(1, Ordering::Relaxed);
                panic!("x0 too small");
            } else if x[1] > 80.0 {
                self.failures.fetch_add(1, Ordering::Relaxed);
                Evaluation::failed("x1 out of the model's range")
            } else {
                Evaluation::completed(Function::Sphere.value(x))
            }
        }
    }
    // Keep the expected panics out of the test output; every other panic is reported as usual.
    let default_hook = std::panic::take_hook();
    std::panic::set_hook(Box::new(move |info| {
        if info.payload().downcast_ref::<&str>() != Some(&"x0 too small") {
            default_hook(info);
        }
    }));
    let objective = Flaky {
        nan: AtomicU64::new(0),
        panics: AtomicU64::new(0),
        failures: AtomicU64::new(0),
    };
    let pso = Pso::new(
        PsoConfig {
            seed: 3,
            iterations: 30,
            threads: 2,
            ..PsoConfig::default()
        },
        SearchSpace::uniform(4, -100.0, 100.0).unwrap(),
    )
    .unwrap();
    let r = pso.run(&objective, &mut NoObserver).unwrap();
    let c = &r.counters;
    let nan = objective.nan.load(Ordering::Relaxed);
    let panics = objective.panics.load(Ordering::Relaxed);
    let failures = objective.failures.load(Ordering::Relaxed);
    assert!(
        nan > 0 && panics > 0 && failures > 0,
        "{nan} {panics} {failures}"
    );
    assert_eq!(c.failures.get("objective returned cost = NaN"), Some(&nan));
    assert_eq!(
        c.failures.get("objective panicked: x0 too small"),
        Some(&panics)
    );
    assert_eq!(
        c.failures.get("x1 out of the model's range"),
        Some(&failures)
    );
    assert_eq!(c.failed, nan + panics + failures);
    assert_eq!(c.completed + c.failed, c.evaluations);
    // No NaN poisoning: the best is a finite Sphere value of a valid position.
    assert!(r.best_cost.is_finite());
    assert_eq!(r.best_cost, Function::Sphere.value(&r.best_position));
    assert!(r.best_position[0] <= 50.0 && r.best_position[0] >= -60.0);
    assert!(
        r.history
            .iter()
            .all(|h| h.mean_cost.is_none_or(f64::is_finite))
    );
}

#[test]
fn all_failing_objective_ends_with_infinite_best_and_a_valid_checkpoint() {
    let always_fails = FnObjective(2, |_: &[f64]| Evaluation::failed("solver error"));
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checkpoint.json");
    let pso = Pso::new(
        PsoConfig {
            particles: 5,
            iterations: 3,
            ..PsoConfig::default()
        },
        SearchSpace::uniform(2, -1.0, 1.0).unwrap(),
    )
    .unwrap();
    let r = pso
        .run(&always_fails, &mut CheckpointObserver::new(&path))
        .unwrap();
    assert_eq!(r.best_cost, f64::INFINITY);
    assert_eq!(r.counters.failures.get("solver error"), Some(&15));
    // +∞ costs survive the JSON checkpoint (JSON itself has no infinity).
    let text = std::fs::read_to_string(&path).unwrap();
    assert!(text.contains("\"inf\""));
    let ck = Checkpoint::load(&path).unwrap();
    assert_eq!(ck.state.gbest_cost, f64::INFINITY);
    assert_eq!(ck.state, r.state);
}

// ---------------------------------------------------------------------------------------------
// Checkpoints

fn resumable_config() -> PsoConfig {
    PsoConfig {
        seed: 2024,
        particles: 12,
        iterations: 40,
        threads: 2,
        velocity_init: VelocityInit::Range { fraction: 0.2 },
        ..PsoConfig::default()
    }
}

#[test]
fn checkpoint_json_roundtrips_every_float_exactly() {
    let bench = Benchmark::new(Function::Ackley, 10);
    let pso = Pso::new(resumable_config(), bench.space().unwrap()).unwrap();
    let r = pso.run(&bench, &mut NoObserver).unwrap();
    let json = fopid_pso::checkpoint::to_json(pso.config(), pso.space(), &r.state);
    let back = Checkpoint::from_json(&json, Path::new("test")).unwrap();
    for (a, b) in r.state.positions.iter().zip(&back.state.positions) {
        assert_eq!(bits(a), bits(b));
    }
    for (a, b) in r.state.velocities.iter().zip(&back.state.velocities) {
        assert_eq!(bits(a), bits(b));
    }
    assert_eq!(bits(&r.state.pbest_costs), bits(&back.state.pbest_costs));
    assert_eq!(r.state.rng_word_pos, back.state.rng_word_pos);
    assert_eq!(back.config, *pso.config());
    assert_eq!(back.format, FORMAT);
    // Awkward floats (subnormals, extremes, long mantissas) also round-trip bit for bit.
    let mut state = r.state.clone();
    let awkward = [
        f64::MIN_POSITIVE,
        5e-324,
        f64::MAX,
        0.1 + 0.2,
        1.0 / 3.0,
        -2.2250738585072014e-308,
        9007199254740993.0,
    ];
    state.velocities[0][..awkward.len()].copy_from_slice(&awkward);
    let json = fopid_pso::checkpoint::to_json(pso.config(), pso.space(), &state);
    let back = Checkpoint::from_json(&json, Path::new("test")).unwrap();
    assert_eq!(bits(&back.state.velocities[0]), bits(&state.velocities[0]));
}

#[test]
fn resume_after_an_interrupted_run_is_bit_identical() {
    let bench = Benchmark::new(Function::Rosenbrock, 10);
    let pso = Pso::new(resumable_config(), bench.space().unwrap()).unwrap();
    let full = pso.run(&bench, &mut NoObserver).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    // Stop the run after iteration 17 (the checkpoint of 17 is written first).
    let mut observers = (
        CheckpointObserver::new(&path),
        FnObserver(|p: &Progress<'_>| -> Result<(), ObserverError> {
            if p.record.iteration == 17 {
                Err("interrupted".into())
            } else {
                Ok(())
            }
        }),
    );
    let err = pso.run(&bench, &mut observers).unwrap_err();
    assert!(
        matches!(err, PsoError::Observer { iteration: 17, .. }),
        "{err}"
    );

    let ck = Checkpoint::load(&path).unwrap();
    assert_eq!(ck.state.iteration, 17);
    // Resume with another thread count and pruning off: neither changes the result.
    let pso2 = Pso::new(
        PsoConfig {
            threads: 1,
            prune: false,
            ..resumable_config()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    let state = ck.into_state_for(&pso2).unwrap();
    let resumed = pso2.run_from(state, &bench, &mut NoObserver).unwrap();
    assert_identical(&full, &resumed, "resumed vs uninterrupted");
    assert_eq!(resumed.history.len(), 40);
    assert_eq!(resumed.counters, full.counters);
}

/// Environment variable naming the checkpoint file of the child process.
const CHILD_ENV: &str = "FOPID_PSO_KILL_TEST_CHECKPOINT";

fn kill_test_objective() -> PidIse {
    PidIse::new()
}

fn kill_test_pso() -> Pso {
    Pso::new(
        PsoConfig {
            seed: 99,
            particles: 10,
            iterations: 40,
            threads: 2,
            ..PsoConfig::default()
        },
        PidIse::space(),
    )
    .unwrap()
}

/// The child process of [`killed_child_run_resumes_to_the_uninterrupted_result`], which runs it
/// with a checkpoint path in `FOPID_PSO_KILL_TEST_CHECKPOINT` and SIGKILLs it mid-way; slow
/// (sleeps 5 ms in every evaluation) so that the parent can. Run by hand with `--ignored` (the
/// variable unset, a temporary checkpoint), or left alone by a parent, it checks the property
/// the parent relies on: the slowed, checkpointed run ends with exactly the result of a plain
/// run, and its last checkpoint is the finished run.
#[test]
#[ignore = "child process of killed_child_run_resumes_to_the_uninterrupted_result"]
fn kill_test_child() {
    let scratch = tempfile::tempdir().unwrap();
    let path = std::env::var_os(CHILD_ENV)
        .map(PathBuf::from)
        .unwrap_or_else(|| scratch.path().join("checkpoint.json"));
    let mut objective = kill_test_objective();
    objective.sleep = Some(Duration::from_millis(5));
    let pso = kill_test_pso();
    let r = pso
        .run(&objective, &mut CheckpointObserver::new(path.clone()))
        .unwrap();
    let plain = pso.run(&kill_test_objective(), &mut NoObserver).unwrap();
    assert_identical(&plain, &r, "checkpointed, slowed run vs plain run");
    let ck = Checkpoint::load(&path).unwrap();
    assert_eq!(ck.state.iteration, 40, "last checkpoint");
    println!("child finished: best {}", r.best_cost);
}

#[test]
fn killed_child_run_resumes_to_the_uninterrupted_result() {
    let pso = kill_test_pso();
    let uninterrupted = pso.run(&kill_test_objective(), &mut NoObserver).unwrap();

    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("checkpoint.json");
    // This file is the module `pso` of the test binary `suite`: the child's full test name.
    let mut child = Command::new(std::env::current_exe().unwrap())
        .args([
            "--exact",
            "pso::kill_test_child",
            "--ignored",
            "--nocapture",
        ])
        .env(CHILD_ENV, &path)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .unwrap();
    // Wait for the checkpoint of iteration ≥ 5, then SIGKILL.
    kill_at_checkpoint(&mut child, &path, 5);

    // The file is a complete checkpoint (atomic replacement), written mid-run.
    let ck = Checkpoint::load(&path).unwrap();
    let k = ck.state.iteration;
    assert!((5..40).contains(&k), "killed at iteration {k}");
    let state = ck.into_state_for(&pso).unwrap();
    let resumed = pso
        .run_from(state, &kill_test_objective(), &mut NoObserver)
        .unwrap();
    assert_identical(&uninterrupted, &resumed, "resumed after SIGKILL");
    println!("child killed after iteration {k}; resumed run identical");
}

#[test]
fn checkpoint_of_another_run_is_rejected() {
    let bench = Benchmark::new(Function::Sphere, 10);
    let pso = Pso::new(resumable_config(), bench.space().unwrap()).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    let mut config = resumable_config();
    config.iterations = 3;
    Pso::new(config, bench.space().unwrap())
        .unwrap()
        .run(&bench, &mut CheckpointObserver::new(&path))
        .unwrap();
    // `iterations` differs (3 vs 40).
    let mismatch = |pso: &Pso| {
        Checkpoint::load(&path)
            .unwrap()
            .into_state_for(pso)
            .unwrap_err()
    };
    match mismatch(&pso) {
        PsoError::CheckpointMismatch { field, .. } => assert_eq!(field, "iterations"),
        e => panic!("unexpected {e}"),
    }
    let variants: Vec<(PsoConfig, SearchSpace, &str)> = vec![
        (
            PsoConfig {
                seed: 1,
                iterations: 3,
                ..resumable_config()
            },
            bench.space().unwrap(),
            "seed",
        ),
        (
            PsoConfig {
                particles: 13,
                iterations: 3,
                ..resumable_config()
            },
            bench.space().unwrap(),
            "particles",
        ),
        (
            PsoConfig {
                iterations: 3,
                ..resumable_config()
            },
            SearchSpace::uniform(9, -100.0, 100.0).unwrap(),
            "dimension",
        ),
        (
            PsoConfig {
                iterations: 3,
                ..resumable_config()
            },
            SearchSpace::uniform(10, -50.0, 100.0).unwrap(),
            "coordinate 0 (x0) bounds",
        ),
        (
            PsoConfig {
                iterations: 3,
                ..resumable_config()
            },
            SearchSpace::uniform(10, -100.0, 100.0)
                .unwrap()
                .fix(4, 0.0)
                .unwrap(),
            "coordinate 4 (x4) fixed value",
        ),
    ];
    for (config, space, field) in variants {
        let other = Pso::new(config, space).unwrap();
        match mismatch(&other) {
            PsoError::CheckpointMismatch {
                field: f,
                checkpoint,
                current,
            } => {
                assert_eq!(f, field);
                assert_ne!(checkpoint, current);
            }
            e => panic!("unexpected {e}"),
        }
    }
    // The same configuration (threads and prune may differ) is accepted.
    let same = Pso::new(
        PsoConfig {
            iterations: 3,
            threads: 1,
            prune: false,
            ..resumable_config()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    let state = Checkpoint::load(&path)
        .unwrap()
        .into_state_for(&same)
        .unwrap();
    assert_eq!(state.iteration, 3);
}

#[test]
fn corrupt_or_foreign_checkpoint_files_give_clear_errors() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("ck.json");
    let bench = Benchmark::new(Function::Sphere, 3);
    let pso = Pso::new(
        PsoConfig {
            particles: 4,
            iterations: 2,
            ..PsoConfig::default()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    pso.run(&bench, &mut CheckpointObserver::new(&path))
        .unwrap();
    let good = std::fs::read_to_string(&path).unwrap();

    let invalid = |text: &str| match Checkpoint::from_json(text, &path) {
        Err(PsoError::CheckpointInvalid { message, .. }) => message,
        Err(e) => panic!("unexpected error {e}"),
        Ok(_) => panic!("accepted {text:.80}"),
    };
    assert!(invalid("not json").contains("not JSON"));
    assert!(invalid(&good[..good.len() / 2]).contains("not JSON"));
    assert!(invalid(r#"{"format":"something else","version":1}"#).contains("format"));
    let version = format!("\"version\":{}", fopid_pso::checkpoint::VERSION);
    assert!(invalid(&good.replacen(&version, "\"version\":99", 1)).contains("reads version 2"));
    // A checkpoint of the layout before infeasibility ranking is refused with what to do.
    let old = invalid(&good.replacen(&version, "\"version\":1", 1));
    assert!(old.contains("start a new run"), "{old}");
    // A cost that is neither a number nor "inf".
    let bad_cost = good.replacen("\"gbest_cost\":", "\"gbest_cost\":\"-inf\",\"x\":", 1);
    assert!(!invalid(&bad_cost).is_empty());

    // Internally inconsistent states are rejected before resuming.
    let mut ck = Checkpoint::from_json(&good, &path).unwrap();
    ck.state.positions[1][0] = 1e9; // outside ±100
    match ck.into_state_for(&pso) {
        Err(PsoError::CheckpointInvalid { message, .. }) => {
            assert!(message.contains("positions[1][0]"), "{message}")
        }
        other => panic!("unexpected {other:?}"),
    }
    let mut ck = Checkpoint::from_json(&good, &path).unwrap();
    ck.state.pbest_costs.pop();
    assert!(matches!(
        ck.into_state_for(&pso),
        Err(PsoError::CheckpointInvalid { .. })
    ));
    let mut ck = Checkpoint::from_json(&good, &path).unwrap();
    ck.state.gbest_cost *= 2.0;
    assert!(matches!(
        ck.into_state_for(&pso),
        Err(PsoError::CheckpointInvalid { .. })
    ));

    // A missing file is an I/O error naming the file.
    let missing = dir.path().join("nope.json");
    match Checkpoint::load(&missing) {
        Err(e @ PsoError::CheckpointIo { .. }) => assert!(e.to_string().contains("nope.json")),
        other => panic!("unexpected {other:?}"),
    }
}

// ---------------------------------------------------------------------------------------------
// Bad configurations

#[test]
fn bad_configurations_are_typed_errors() {
    let space = || SearchSpace::uniform(2, -1.0, 1.0).unwrap();
    let setting = |config: PsoConfig| match Pso::new(config, space()) {
        Err(PsoError::InvalidSetting { name, .. }) => name,
        other => panic!("unexpected {other:?}"),
    };
    assert_eq!(
        setting(PsoConfig {
            particles: 0,
            ..PsoConfig::default()
        }),
        "particles"
    );
    assert_eq!(
        setting(PsoConfig {
            iterations: 0,
            ..PsoConfig::default()
        }),
        "iterations"
    );
    assert_eq!(
        setting(PsoConfig {
            c1: -1.0,
            ..PsoConfig::default()
        }),
        "c1"
    );
    assert_eq!(
        setting(PsoConfig {
            c2: f64::NAN,
            ..PsoConfig::default()
        }),
        "c2"
    );
    assert_eq!(
        setting(PsoConfig {
            velocity_clamp: Some(0.0),
            ..PsoConfig::default()
        }),
        "velocity_clamp"
    );
    assert_eq!(
        setting(PsoConfig {
            velocity_init: VelocityInit::Range {
                fraction: f64::INFINITY
            },
            ..PsoConfig::default()
        }),
        "velocity_init.fraction"
    );

    let bounds = |lower: f64, upper: f64| match SearchSpace::new(&[0.0, lower], &[1.0, upper]) {
        Err(PsoError::InvalidBounds { index, .. }) => index,
        other => panic!("unexpected {other:?}"),
    };
    assert_eq!(bounds(1.0, 1.0), 1);
    assert_eq!(bounds(2.0, 1.0), 1);
    assert_eq!(bounds(f64::NAN, 1.0), 1);
    assert_eq!(bounds(0.0, f64::INFINITY), 1);
    assert!(matches!(
        SearchSpace::new(&[0.0], &[1.0, 2.0]),
        Err(PsoError::DimensionMismatch { .. })
    ));
    assert!(matches!(
        SearchSpace::from_coordinates(vec![]),
        Err(PsoError::InvalidSetting { .. })
    ));
    assert!(matches!(
        space().fix(0, 5.0),
        Err(PsoError::InvalidFixed { index: 0, .. })
    ));
    assert!(matches!(
        space().fix(1, f64::NAN),
        Err(PsoError::InvalidFixed { .. })
    ));
    assert!(matches!(
        space().fix(2, 0.0),
        Err(PsoError::DimensionMismatch { .. })
    ));
    let named = SearchSpace::from_coordinates(vec![Coordinate {
        name: "kp_v".into(),
        lower: 3.0,
        upper: 3.0,
        fixed: None,
    }]);
    let e = named.unwrap_err();
    assert!(e.to_string().contains("kp_v"), "{e}");

    // An objective of the wrong dimension.
    let pso = Pso::new(PsoConfig::default(), space()).unwrap();
    let bench = Benchmark::new(Function::Sphere, 3);
    assert!(matches!(
        pso.run(&bench, &mut NoObserver),
        Err(PsoError::DimensionMismatch {
            expected: 2,
            found: 3,
            ..
        })
    ));
}

#[test]
fn observer_sees_every_iteration_with_consistent_counts() {
    let bench = Benchmark::new(Function::Sphere, 5);
    let pso = Pso::new(
        PsoConfig {
            particles: 8,
            iterations: 12,
            seed: 5,
            ..PsoConfig::default()
        },
        bench.space().unwrap(),
    )
    .unwrap();
    let mut records = Vec::new();
    let mut obs = FnObserver(|p: &Progress<'_>| -> Result<(), ObserverError> {
        records.push(p.record.clone());
        assert_eq!(p.iterations, 12);
        assert_eq!(p.state.iteration, p.record.iteration);
        Ok(())
    });
    let r = pso.run(&bench, &mut obs).unwrap();
    assert_eq!(records, r.history);
    for (t, rec) in records.iter().enumerate() {
        assert_eq!(rec.iteration, t + 1);
        assert_eq!(rec.evaluations, 8 * (t as u64 + 1));
        assert_eq!(rec.completed, 8);
        // The global best never gets worse and is at most the iteration's mean.
        if t > 0 {
            assert!(rec.best_cost <= records[t - 1].best_cost);
        }
        assert!(rec.best_cost <= rec.mean_cost.unwrap());
    }
    assert_eq!(r.best_cost, records.last().unwrap().best_cost);
}

// ---------------------------------------------------------------------------------------------
// Robot objective (ISE of the closed loop, eq. 27–28)

fn short_circular() -> fopid_studies::tuning::objective::RobotObjective {
    let mut s = fopid_robot::scenario::Scenario::load("circular").unwrap();
    s.duration = 1.0;
    fopid_studies::tuning::objective::RobotObjective::new(s.resolve("circular").unwrap())
}

#[test]
fn robot_objective_prunes_exactly_and_reproduces_its_cost() {
    let objective = short_circular();
    let run = |prune: bool, threads: usize| {
        common::small_pruning_pso(prune, threads)
            .run(&objective, &mut NoObserver)
            .unwrap()
    };
    let off = run(false, 2);
    let on = run(true, 1);
    assert_eq!(bits(&on.best_position), bits(&off.best_position));
    assert_eq!(on.best_cost.to_bits(), off.best_cost.to_bits());
    assert_eq!(on.state.positions, off.state.positions);
    assert_eq!(bits(&on.state.pbest_costs), bits(&off.state.pbest_costs));
    assert!(on.counters.pruned > 0 && on.counters.steps_saved > 0);
    // The best cost is the master's ISE of a fresh run with the best gains (eq. 27–28).
    let summary = objective.simulate(&on.best_position, None).unwrap();
    assert_eq!(summary.ise.to_bits(), on.best_cost.to_bits());
    assert_eq!(summary.ise, summary.ise_v + summary.ise_theta);
    // Sampling floor: e_v(0) = v_d = 0.25 cannot be removed before the first step ends.
    assert!(summary.ise_v >= 0.25f64.powi(2) * 1e-3);
    println!(
        "robot (circular, 1 s): best ISE {:.4e}, {} of {} evaluations pruned, {} steps saved, \
         {} failed",
        on.best_cost,
        on.counters.pruned,
        on.counters.evaluations,
        on.counters.steps_saved,
        on.counters.failed
    );
}
