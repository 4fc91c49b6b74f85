//! Particle swarm optimisation (paper §5, eq. 24–25, Table 1), independent of FMI.
//!
//! The shape follows argmin: a problem implements [`Objective`], the solver is [`Pso`] (configured
//! by [`PsoConfig`] over a [`SearchSpace`]), and [`Observer`]s see every iteration (progress bars,
//! [`checkpoint::CheckpointObserver`]).
//!
//! # The algorithm
//! One iteration evaluates every particle's position (in parallel), then, sequentially in
//! particle order, updates the personal bests (`cost < pbest`, strict) and the global best (the
//! lowest pbest; ties keep the earlier one), then moves every particle (except after the last
//! iteration):
//!
//! `v ← w·v + c1·R1·(pbest − x) + c2·R2·(gbest − x)` (eq. 24, with independent R1, R2 ∈ [0, 1)
//! drawn per particle and per coordinate — the paper prints R1 twice),
//! optional clamp `|v_d| ≤ f·(upper_d − lower_d)`, `x ← x + v` (eq. 25), then the boundary rule.
//!
//! Initial positions are uniform in the bounds; initial velocities per [`VelocityInit`]. Fixed
//! coordinates never move and draw no random numbers.
//!
//! # Reproducibility
//! Particle `i` owns the ChaCha8 stream `i` of the key `seed_from_u64(seed)`; every random number
//! of particle `i` (its initial position and velocity, then R1, R2 per coordinate per move) comes
//! from that stream in a fixed order. Uniform numbers are `(next_u64() >> 11)·2⁻⁵³`, so the stream
//! → number mapping does not depend on `rand`'s distribution code. Evaluations are independent
//! and all reductions run sequentially, so the result is bit-identical for any thread count.
//!
//! # Exact pruning
//! With `prune` on, particle `i`'s evaluation receives `prune_above = pbest_i` (+∞ before its
//! first success). An objective whose cost only grows while it is computed (an ISE) may stop
//! as soon as its partial cost exceeds that value and return [`Status::Pruned`]: such a particle
//! could not have improved its pbest (strict `<`), so the swarm's path is unchanged. A pruned
//! result is counted and otherwise ignored — its partial cost is used nowhere, not even in the
//! iteration's mean.
//!
//! # Failures and Deb's rule
//! [`Status::Failed`], a NaN or infinite cost reported as completed, and a panic inside
//! `evaluate` all become cost +∞ with the reason counted in [`Counters::failures`]; they never
//! abort the run. A failed evaluation carries an [`Evaluation::infeasibility`] > 0 (how badly
//! it failed; +∞ when the objective does not say). Personal and global bests are compared by
//! Deb's rule: a feasible point (finite cost) beats every infeasible one, two feasible points
//! compare by cost, two infeasible ones by infeasibility (strict `<` throughout). A swarm whose
//! every start fails thus still moves, towards its least infeasible points; an objective that
//! reports every failure as +∞ infeasible gets exactly the old behaviour (failures never
//! become bests). Pruning stays exact: a pruned particle already has a feasible pbest, which
//! no failure can beat.

pub mod benchmarks;
pub mod checkpoint;
pub mod config;
mod rng;
pub mod swarm;

pub use checkpoint::{Checkpoint, CheckpointObserver};
pub use config::{Boundary, Coordinate, Inertia, PsoConfig, SearchSpace, VelocityInit};
pub use swarm::{Counters, IterationRecord, Pso, PsoResult, SwarmState};

/// A cost function to minimise. Must be callable from several threads at once.
pub trait Objective: Sync {
    /// Length of the position vectors `evaluate` receives (fixed coordinates included).
    fn dimension(&self) -> usize;

    /// The cost of position `x` (`x.len() == dimension()`).
    ///
    /// `prune_above` is the particle's personal-best cost (+∞ when there is none or pruning is
    /// off). An objective whose partial cost never decreases may stop once the partial cost is
    /// strictly above `prune_above` and return [`Status::Pruned`]; any other objective ignores it.
    fn evaluate(&self, x: &[f64], prune_above: f64) -> Evaluation;

    /// Evaluates all particles of one iteration at once, elsewhere (e.g. as tasks on a
    /// cluster): `points[i]` is particle `i`'s `(x, prune_above)`, and the result must hold
    /// one evaluation per point, in order, each what [`Objective::evaluate`] would return for
    /// it (so the swarm's path stays bit-identical). `None`, the default, lets the swarm call
    /// `evaluate` on its own thread pool. An `Err` stops the run after the last checkpointed
    /// iteration ([`PsoError::Evaluator`]).
    fn evaluate_iteration(
        &self,
        _points: &[(&[f64], f64)],
    ) -> Option<Result<Vec<Evaluation>, String>> {
        None
    }
}

/// How an evaluation ended.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum Status {
    /// The cost is the full cost.
    Completed,
    /// Stopped early because the partial cost exceeded `prune_above`; the cost is only a lower
    /// bound and is never used.
    Pruned {
        /// Work avoided (e.g. simulation steps not run), for statistics.
        steps_saved: u64,
    },
    /// The evaluation failed (diverged, errored): the cost is taken as +∞.
    Failed {
        /// Why; identical reasons are counted together.
        reason: String,
    },
}

/// The result of one [`Objective::evaluate`] call.
#[derive(Debug, Clone, PartialEq)]
pub struct Evaluation {
    /// The cost (may be +∞).
    pub cost: f64,
    /// How the evaluation ended.
    pub status: Status,
    /// How infeasible the point is: 0 for completed and pruned evaluations, > 0 for failed
    /// ones, larger = worse (+∞ when unknown). Ranks failed points among themselves (Deb's
    /// rule, see the crate docs).
    pub infeasibility: f64,
}

impl Evaluation {
    /// A completed evaluation with cost `cost`.
    pub fn completed(cost: f64) -> Self {
        Evaluation {
            cost,
            status: Status::Completed,
            infeasibility: 0.0,
        }
    }

    /// A pruned evaluation: partial cost `partial_cost`, `steps_saved` steps not run.
    pub fn pruned(partial_cost: f64, steps_saved: u64) -> Self {
        Evaluation {
            cost: partial_cost,
            status: Status::Pruned { steps_saved },
            infeasibility: 0.0,
        }
    }

    /// A failed evaluation (cost +∞) of unknown infeasibility (+∞: it never becomes a best).
    pub fn failed(reason: impl Into<String>) -> Self {
        Self::infeasible(reason, f64::INFINITY)
    }

    /// A failed evaluation (cost +∞) with its `infeasibility` (> 0, larger = worse).
    pub fn infeasible(reason: impl Into<String>, infeasibility: f64) -> Self {
        Evaluation {
            cost: f64::INFINITY,
            status: Status::Failed {
                reason: reason.into(),
            },
            infeasibility,
        }
    }
}

/// What an observer sees after each iteration.
#[derive(Debug, Clone, Copy)]
pub struct Progress<'a> {
    /// The record of the iteration just finished (also the last entry of `state.history`).
    pub record: &'a IterationRecord,
    /// Total iterations of the run.
    pub iterations: usize,
    /// The swarm state after the iteration (ready for the next one): what a checkpoint stores.
    pub state: &'a SwarmState,
    /// The run's configuration.
    pub config: &'a PsoConfig,
    /// The run's search space.
    pub space: &'a SearchSpace,
}

/// Error type observers return; it aborts the run as [`PsoError::Observer`].
pub type ObserverError = Box<dyn std::error::Error + Send + Sync>;

/// Called after every iteration (progress bars, logs, checkpoints).
pub trait Observer {
    /// Sees the finished iteration; an error stops the run.
    fn on_iteration(&mut self, progress: &Progress<'_>) -> Result<(), ObserverError>;
}

/// An observer that does nothing.
#[derive(Debug, Clone, Copy, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    fn on_iteration(&mut self, _progress: &Progress<'_>) -> Result<(), ObserverError> {
        Ok(())
    }
}

impl<T: Observer + ?Sized> Observer for &mut T {
    fn on_iteration(&mut self, progress: &Progress<'_>) -> Result<(), ObserverError> {
        (**self).on_iteration(progress)
    }
}

impl<A: Observer, B: Observer> Observer for (A, B) {
    /// Calls `A`, then `B`.
    fn on_iteration(&mut self, progress: &Progress<'_>) -> Result<(), ObserverError> {
        self.0.on_iteration(progress)?;
        self.1.on_iteration(progress)
    }
}

/// An observer from a closure.
pub struct FnObserver<F>(pub F);

impl<F: FnMut(&Progress<'_>) -> Result<(), ObserverError>> Observer for FnObserver<F> {
    fn on_iteration(&mut self, progress: &Progress<'_>) -> Result<(), ObserverError> {
        (self.0)(progress)
    }
}

/// Everything that can go wrong configuring or running the optimiser.
#[derive(Debug, thiserror::Error)]
pub enum PsoError {
    /// A setting is out of range.
    #[error("PSO setting {name} = {value} is invalid: expected {expected}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// The rejected value.
        value: String,
        /// What is accepted.
        expected: &'static str,
    },
    /// A coordinate's bounds are not finite or not `lower < upper`.
    #[error(
        "search-space coordinate {index} ({name}): bounds [{lower}, {upper}] are invalid: \
         need finite lower < upper"
    )]
    InvalidBounds {
        /// Coordinate index.
        index: usize,
        /// Coordinate name.
        name: String,
        /// Lower bound given.
        lower: f64,
        /// Upper bound given.
        upper: f64,
    },
    /// A fixed value is not finite or outside its coordinate's bounds.
    #[error(
        "search-space coordinate {index} ({name}): fixed value {value} is not a finite number \
         in [{lower}, {upper}]"
    )]
    InvalidFixed {
        /// Coordinate index.
        index: usize,
        /// Coordinate name.
        name: String,
        /// The fixed value given.
        value: f64,
        /// Lower bound.
        lower: f64,
        /// Upper bound.
        upper: f64,
    },
    /// Two lengths that must agree do not.
    #[error("dimension mismatch in {what}: expected {expected}, found {found}")]
    DimensionMismatch {
        /// What was being compared.
        what: &'static str,
        /// Expected length.
        expected: usize,
        /// Actual length.
        found: usize,
    },
    /// The rayon thread pool could not be built.
    #[error("cannot build a pool of {threads} worker threads: {message}")]
    ThreadPool {
        /// Requested thread count.
        threads: usize,
        /// rayon's message.
        message: String,
    },
    /// An observer stopped the run.
    #[error("observer stopped the run at iteration {iteration}: {source}")]
    Observer {
        /// Iterations completed.
        iteration: usize,
        /// The observer's error.
        #[source]
        source: ObserverError,
    },
    /// [`Objective::evaluate_iteration`] failed (e.g. the cluster it uses is gone) or returned
    /// the wrong number of evaluations.
    #[error("evaluating iteration {iteration}: {message}")]
    Evaluator {
        /// The iteration being evaluated (1-based).
        iteration: usize,
        /// What went wrong.
        message: String,
    },
    /// Reading or writing a checkpoint file failed.
    #[error("checkpoint {path}: {source}")]
    CheckpointIo {
        /// The file.
        path: std::path::PathBuf,
        /// The I/O error.
        #[source]
        source: std::io::Error,
    },
    /// A checkpoint file is not a valid checkpoint.
    #[error("checkpoint {path} is not a valid PSO checkpoint: {message}")]
    CheckpointInvalid {
        /// The file (empty when not read from a file).
        path: std::path::PathBuf,
        /// What is wrong.
        message: String,
    },
    /// A checkpoint was written by a run with another configuration.
    #[error(
        "checkpoint belongs to another run: {field} is {checkpoint} in the checkpoint but \
         {current} now"
    )]
    CheckpointMismatch {
        /// The differing setting.
        field: String,
        /// Its value in the checkpoint.
        checkpoint: String,
        /// Its value in the current configuration.
        current: String,
    },
}
