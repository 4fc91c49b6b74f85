//! Tests of the particle swarm optimiser (paper eq. 24–25, Table 1): benchmark medians against
//! pyswarms 1.3.0, thread-count reproducibility, exact pruning, checkpoints (including a SIGKILL'ed
//! child process), fixed coordinates, failure handling and bad configurations. A module per
//! topic; the objectives and comparisons several of them use are here.
//!
//! Run with `cargo test --release -p fopid-orchestrator --test suite pso:: -- --nocapture` to see the
//! measured medians.

mod benchmarks;
mod checkpoints;
mod configuration;
mod failures;
mod pruning;
mod reproducibility;

use std::sync::atomic::{AtomicU64, Ordering};
use std::time::Duration;

use fopid_pso::{Evaluation, Objective, PsoResult, SearchSpace};

/// The bits of each value, for comparisons that tell -0.0 from 0.0 and compare NaNs.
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
