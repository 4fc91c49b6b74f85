//! Failures never crash the run: failed evaluations ranked by infeasibility (Deb's rule), NaN
//! costs and panics counted as failures, and a run in which every evaluation fails.

use std::sync::atomic::{AtomicU64, Ordering};

use fopid_pso::benchmarks::Function;
use fopid_pso::{
    Checkpoint, CheckpointObserver, Evaluation, NoObserver, Objective, Pso, PsoConfig, SearchSpace,
};

use super::{FnObjective, assert_identical};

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
