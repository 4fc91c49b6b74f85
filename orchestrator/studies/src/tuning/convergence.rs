//! `convergence.csv`: one row per PSO iteration ([`CONVERGENCE_HEADER`]), rewritten after
//! every iteration by [`ConvergenceObserver`].
use std::path::PathBuf;

use fopid_output::write_atomic;
use fopid_pso::{IterationRecord, Observer, ObserverError, Progress};

/// `convergence.csv` header: one row per iteration.
pub const CONVERGENCE_HEADER: [&str; 8] = [
    "iteration",
    "best",
    "mean",
    "pruned",
    "completed",
    "failed",
    "steps_saved",
    "evaluations",
];

/// The convergence history as CSV (see [`CONVERGENCE_HEADER`]); floats in shortest round-trip
/// form, `inf` for an infinite best, an empty `mean` when nothing completed.
pub fn convergence_csv(history: &[IterationRecord]) -> String {
    let mut w = csv::Writer::from_writer(Vec::with_capacity(64 * (history.len() + 1)));
    let record = |w: &mut csv::Writer<Vec<u8>>, fields: [String; 8]| {
        w.write_record(&fields)
            .expect("writing CSV into memory cannot fail");
    };
    record(&mut w, CONVERGENCE_HEADER.map(String::from));
    for r in history {
        record(
            &mut w,
            [
                r.iteration.to_string(),
                r.best_cost.to_string(),
                r.mean_cost.map(|m| m.to_string()).unwrap_or_default(),
                r.pruned.to_string(),
                r.completed.to_string(),
                r.failed.to_string(),
                r.steps_saved.to_string(),
                r.evaluations.to_string(),
            ],
        );
    }
    let bytes = w
        .into_inner()
        .expect("flushing CSV into memory cannot fail");
    String::from_utf8(bytes).expect("the CSV fields are UTF-8")
}

/// Rewrites `convergence.csv` after every iteration.
pub(super) struct ConvergenceObserver {
    /// The file.
    pub(super) path: PathBuf,
}

impl Observer for ConvergenceObserver {
    fn on_iteration(&mut self, p: &Progress<'_>) -> Result<(), ObserverError> {
        write_atomic(&self.path, convergence_csv(&p.state.history)).map_err(|e| -> ObserverError {
            format!("writing {}: {e}", self.path.display()).into()
        })
    }
}
