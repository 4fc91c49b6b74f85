//! Reproducibility: the same seed gives the same swarm bit for bit for any thread count and when
//! whole iterations are evaluated elsewhere, and fixed coordinates leave the path of the free
//! ones unchanged.

use std::sync::atomic::{AtomicU64, Ordering};

use fopid_pso::benchmarks::{Benchmark, Function};
use fopid_pso::{
    Evaluation, FnObserver, NoObserver, Objective, ObserverError, Progress, Pso, PsoConfig,
    PsoError, SearchSpace,
};

use super::{FnObjective, assert_identical, bits};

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
