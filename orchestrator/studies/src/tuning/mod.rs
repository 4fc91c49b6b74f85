//! Tuning as a library call: PSO over the ten FOPID gains of a scenario (paper §5, Table 1,
//! eq. 24–28). `fopid tune`, `fopid reproduce`, the main job and any other caller build a
//! [`TuneRequest`], call [`tune`] and get a [`TuneOutcome`]; nobody fills in another command's
//! arguments or reads its JSON back.
//!
//! [`tune`] writes into the output directory:
//! - `checkpoint.json` after every iteration (atomic: temp file, fsync, rename), with the run's
//!   tuning context ([`context`]) so that a resumed run refuses a checkpoint of another problem,
//!   naming the field that differs;
//! - `convergence.csv` ([`CONVERGENCE_HEADER`]), rewritten after every iteration;
//! - `gains.toml`: every FMU parameter of both loops, so `fopid simulate --scenario …
//!   --gains DIR/gains.toml` reproduces the tuned cost bit for bit;
//! - `summary.json`: the [`TuneSummary`].
//!
//! # Cost
//! ISE = ISE_v + ISE_θ (eq. 27–28), integrated by the master as the rectangle rule over the
//! sampled errors: ISE_v = Σ_{n=0}^{N−1} e_v(t_n)² h, t_n = n·h (see [`fopid_cosim::master`]).
//! The first sample's velocity error v_d − v(0) cannot be removed before the first step ends,
//! so ISE_v ≥ v_d²·h (6.25e-5 for the circular scenario at h = 1 ms).
//!
//! # Method
//! Every evaluation is a full closed-loop run (60 000 steps for the 60 s scenarios), 2400 of
//! them for the default 80 × 30 (`fopid_robot::pso_settings::DEFAULT_PARTICLES`) as for the
//! paper's 40 × 60. Each loop is tuned with the request's method, else the
//! scenario's `[pso] method`, else the loop's own `method` in the scenario, else
//! [`DEFAULT_METHOD`] (fast GL: full-memory GL to `fast_tolerance` at O(K) per sample; the
//! full-memory GL is O(k) per sample); a replaced scenario method is noted
//! ([`outcome::choose_methods`]). The method's own parameters and every other non-tuned
//! parameter come from the scenario's `[velocity]` / `[azimuth]` tables. The `[pso]` table:
//! [`fopid_robot::pso_settings`].
//!
//! # Failed evaluations
//! A run that diverges, is found unreachable or breaks a `constraints = "reject"` limit fails
//! its evaluation; so does, by default, a completed run that misses the scenario's goal or
//! touches an obstacle ([`rules`]). The best run's outcome (goal, clearance, peak input, the
//! cost's terms) is reported ([`outcome`]).
pub mod constraints;
pub mod context;
pub mod convergence;
pub mod estimate;
pub mod infeasibility;
pub mod objective;
pub mod outcome;
pub mod rules;
pub mod start;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use fopid_fmu::core::Method;
use serde::Serialize;
use serde_json::Value;

use crate::tuning::objective::{RobotObjective, gain_space};
use fopid_cosim::master::{Ise, Stop};
use fopid_output::{WriteError, write_atomic};
use fopid_pso::{
    Checkpoint, CheckpointObserver, Evaluation, Inertia, IterationRecord, Objective, Observer, Pso,
    PsoConfig, PsoError, SearchSpace, SwarmState,
};
use fopid_robot::gains::{ControllerVariables, GainsError, GainsFile, parameters_json};
use fopid_robot::scenario::{PlantKind, ResolvedScenario, Scenario, ScenarioError};

pub use convergence::{CONVERGENCE_HEADER, convergence_csv};
pub use fopid_robot::pso_settings::{DEFAULT_LOWER, DEFAULT_UPPER, PsoSettings};

use convergence::ConvergenceObserver;

/// The method used while tuning when neither the request nor `[pso] method` gives one.
pub const DEFAULT_METHOD: Method = Method::FastGrunwaldLetnikov;

/// What cannot be tuned, and why.
#[derive(Debug, thiserror::Error)]
pub enum TuneError {
    /// The scenario is invalid.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A controller parameter is invalid (e.g. with the tuning method).
    #[error("{context}: {source}")]
    Parameters {
        /// Which setting.
        context: String,
        /// What the core says.
        #[source]
        source: fopid_fmu::core::ParameterError,
    },
    /// A gains table is invalid.
    #[error(transparent)]
    Gains(#[from] GainsError),
    /// The PSO settings or search space are invalid, or the optimiser failed.
    #[error("{context}: {source}")]
    Pso {
        /// What was being done.
        context: String,
        /// The optimiser's error.
        #[source]
        source: PsoError,
    },
    /// A checkpoint cannot be used (absent on resume, present on a new run, another run's).
    #[error("checkpoint {}: {message}", path.display())]
    Checkpoint {
        /// The checkpoint file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An output file or directory cannot be written.
    #[error(transparent)]
    Io(#[from] WriteError),
    /// Every evaluation failed: no gains were found.
    #[error("every evaluation failed, no gains found ({reasons}); see {}", checkpoint.display())]
    NothingFound {
        /// `N× reason` per kind of failure.
        reasons: String,
        /// The checkpoint with the swarm's state.
        checkpoint: PathBuf,
    },
    /// The best gains failed when simulated again.
    #[error("re-simulating the best gains failed: {0}")]
    Resimulation(String),
    /// An internal invariant does not hold.
    #[error("internal error: {0}")]
    Internal(String),
}

/// One tuning run: the scenario and everything the caller may override. The optional
/// numbers default to the scenario's `[pso]` table, then to paper Table 1.
#[derive(Debug, Clone)]
pub struct TuneRequest {
    /// The scenario to tune.
    pub scenario: Scenario,
    /// How the caller named it (a built-in name or a path): used in messages and in the
    /// `gains.toml` comment.
    pub origin: String,
    /// The plant closing the loop in every evaluation (overrides the scenario's `plant`).
    pub plant: Option<PlantKind>,
    /// Swarm size.
    pub particles: Option<usize>,
    /// Swarm evaluations.
    pub iterations: Option<usize>,
    /// Seed of the per-particle random streams.
    pub seed: Option<u64>,
    /// Worker threads (0 = one per core). Does not change the result.
    pub threads: usize,
    /// Integer-order PID: λ = μ = 1 in both loops (6 free dimensions).
    pub integer_pid: bool,
    /// Exact pruning of evaluations that cannot beat their particle's best. Does not change
    /// the result.
    pub prune: bool,
    /// Continue the run whose checkpoint is in the output directory.
    pub resume: bool,
    /// The fractional method while tuning.
    pub method: Option<Method>,
    /// The gains the swarm's first particle starts from ([`start`]).
    pub start: Option<GainsFile>,
}

impl TuneRequest {
    /// A request with every override unset: the scenario's settings, else Table 1.
    pub fn new(scenario: Scenario, origin: impl Into<String>) -> Self {
        TuneRequest {
            scenario,
            origin: origin.into(),
            plant: None,
            particles: None,
            iterations: None,
            seed: None,
            threads: 0,
            integer_pid: false,
            prune: true,
            resume: false,
            method: None,
            start: None,
        }
    }
}

/// Everything a tuning run needs, resolved from the request and the scenario.
#[derive(Debug, Clone)]
pub struct TuneSetup {
    /// The scenario with the tuning method applied to both loops (gains are the PSO's).
    pub resolved: ResolvedScenario,
    /// The optimiser settings (Table 1 unless the scenario or request say otherwise).
    pub config: PsoConfig,
    /// The named 10-D gain space (λ, μ fixed at 1 for an integer PID).
    pub space: SearchSpace,
    /// The fractional method of the velocity loop in every evaluation (see `methods`).
    pub method: Method,
    /// Both loops' methods and where they came from ([`outcome::choose_methods`]).
    pub methods: outcome::MethodChoice,
    /// Which completed runs fail their evaluation (`[pso] require_goal`, `allow_contacts`).
    pub rules: rules::RunRules,
    /// The first particle's start position (`TuneRequest::start`), inside the box.
    pub start: Option<start::StartPosition>,
    /// What determines the objective besides the gains (written into checkpoints).
    pub context: Value,
    /// The cost minimised (`[pso] cost`, weights and constraints; [`fopid_robot::cost`]).
    pub cost: fopid_robot::cost::CostFunction,
}

/// Resolves a request into a [`TuneSetup`]; every error names what is wrong.
pub fn setup(request: &TuneRequest) -> Result<TuneSetup, TuneError> {
    let origin = &request.origin;
    let mut scenario = request.scenario.clone();
    if let Some(plant) = request.plant {
        scenario.plant = plant;
    }
    let table = scenario.pso.clone().unwrap_or_default();
    let methods = outcome::choose_methods(request.method, table.method, &scenario).map_err(
        |(what, source)| TuneError::Parameters {
            context: format!("scenario {origin}: {what}"),
            source,
        },
    )?;
    let method = methods.velocity.method();
    let mut resolved = scenario.resolve(origin)?;
    for (name, p, m) in [
        ("velocity", &mut resolved.velocity, method),
        ("azimuth", &mut resolved.azimuth, methods.azimuth.method()),
    ] {
        p.method = m;
        p.validate().map_err(|source| TuneError::Parameters {
            context: format!("[{name}] with method {}", m.code()),
            source,
        })?;
    }
    let defaults = PsoConfig::default();
    let velocity_clamp = match table.velocity_clamp {
        None => defaults.velocity_clamp,
        Some(0.0) => None,
        Some(f) => Some(f),
    };
    let config = PsoConfig {
        particles: request
            .particles
            .or(table.particles)
            .unwrap_or(fopid_robot::pso_settings::DEFAULT_PARTICLES),
        iterations: request
            .iterations
            .or(table.iterations)
            .unwrap_or(fopid_robot::pso_settings::DEFAULT_ITERATIONS),
        seed: request.seed.or(table.seed).unwrap_or(defaults.seed),
        c1: table.c1.unwrap_or(defaults.c1),
        c2: table.c2.unwrap_or(defaults.c2),
        inertia: Inertia {
            start: table.inertia_start.unwrap_or(defaults.inertia.start),
            end: table.inertia_end.unwrap_or(defaults.inertia.end),
        },
        boundary: table
            .boundary
            .unwrap_or(fopid_robot::pso_settings::DEFAULT_BOUNDARY),
        velocity_clamp,
        velocity_init: defaults.velocity_init,
        threads: request.threads,
        prune: request.prune,
    };
    config.validate().map_err(|source| TuneError::Pso {
        context: format!("PSO settings of scenario {origin}"),
        source,
    })?;
    let (lower, upper) = table.bounds();
    let space = gain_space(lower, upper, request.integer_pid).map_err(|source| TuneError::Pso {
        context: format!("search space of scenario {origin}"),
        source,
    })?;
    let cost = table.cost_function();
    let rules = rules::RunRules::from_settings(&table);
    let start = match &request.start {
        Some(gains) => Some(start::start_position(
            &request.scenario,
            origin,
            gains,
            &space,
        )?),
        None => None,
    };
    let context = context::with_tuning_settings(
        context::tuning_context(&resolved),
        &resolved,
        &cost,
        rules,
        start.as_ref().map(|s| s.position.as_slice()),
    );
    Ok(TuneSetup {
        resolved,
        config,
        space,
        method,
        methods,
        rules,
        start,
        context,
        cost,
    })
}

impl TuneSetup {
    /// The objective every evaluation of this setup runs: its scenario, cost and rules.
    pub fn objective(&self) -> RobotObjective {
        RobotObjective::new(self.resolved.clone())
            .with_cost(self.cost)
            .with_rules(self.rules)
    }
}

/// The starting state: a fresh one, or the checkpoint's when resuming (after checking that
/// it belongs to this run).
fn starting_state(
    request: &TuneRequest,
    setup: &TuneSetup,
    pso: &Pso,
    path: &Path,
) -> Result<SwarmState, TuneError> {
    let refuse = |message: &str| TuneError::Checkpoint {
        path: path.to_owned(),
        message: message.into(),
    };
    if !request.resume {
        if path.exists() {
            return Err(refuse(
                "already holds a tuning run's checkpoint: resume it (--resume), or choose \
                 another output directory",
            ));
        }
        let mut state = pso.initial_state();
        if let Some(s) = &setup.start {
            start::seed_first_particle(&mut state, &s.position);
        }
        return Ok(state);
    }
    if !path.exists() {
        return Err(refuse(
            "there is no checkpoint to resume (start a new run without --resume)",
        ));
    }
    let checkpoint = Checkpoint::load(path).map_err(|source| TuneError::Pso {
        context: format!("reading {}", path.display()),
        source,
    })?;
    context::check_context(path, checkpoint.context.as_ref(), &setup.context)?;
    checkpoint
        .into_state_for(pso)
        .map_err(|source| TuneError::Pso {
            context: format!("cannot resume from {}", path.display()),
            source,
        })
}

/// The number of worker threads `threads` means (0 = rayon's default: one per core).
fn effective_threads(threads: usize) -> usize {
    if threads > 0 {
        return threads;
    }
    rayon::ThreadPoolBuilder::new()
        .build()
        .map(|p| p.current_num_threads())
        .unwrap_or(1)
}

/// A cost as the summary's JSON holds it: a finite number, or `"inf"` (JSON has no
/// infinities).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JsonCost(pub f64);

impl Serialize for JsonCost {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        if self.0.is_finite() {
            s.serialize_f64(self.0)
        } else {
            s.serialize_str("inf")
        }
    }
}

/// The tuning method in a summary.
#[derive(Debug, Clone, Serialize)]
pub struct MethodSummary {
    /// The FMU `method` code.
    pub code: i32,
    /// Its name.
    pub name: String,
}

/// A coordinate's bounds in a summary.
#[derive(Debug, Clone, Serialize)]
pub struct BoundSummary {
    /// Lower bound.
    pub lower: f64,
    /// Upper bound.
    pub upper: f64,
    /// The fixed value (integer PID orders), if any.
    pub fixed: Option<f64>,
}

/// A tuning's budget: swarm size × iterations. Two runs with the same scenario, seed and
/// budget find the same gains; serialised as the `particles` and `iterations` keys.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, serde::Deserialize)]
pub struct Budget {
    /// Swarm size.
    pub particles: usize,
    /// Swarm evaluations.
    pub iterations: usize,
}

/// What a tuning run found and did: `summary.json` (written with sorted keys).
#[derive(Debug, Clone, Serialize)]
pub struct TuneSummary {
    /// Scenario name.
    pub scenario: String,
    /// The plant of every evaluation.
    pub plant: PlantKind,
    /// The fractional method of every evaluation.
    pub method: MethodSummary,
    /// λ = μ = 1 fixed.
    pub integer_pid: bool,
    /// The best cost: ISE = ISE_v + ISE_θ (eq. 27–28), or the `[pso]` cost function's
    /// total ([`fopid_robot::cost`]).
    pub best_cost: JsonCost,
    /// The cost function's parts for the best gains (absent for the plain ISE).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cost: Option<fopid_robot::cost::CostBreakdown>,
    /// ISE_v and ISE_θ of the best gains, from a full re-simulation.
    #[serde(flatten)]
    pub ise_terms: Ise,
    /// The re-simulation gives the PSO's best cost bit for bit.
    pub best_cost_reproduced: bool,
    /// Largest |u_r|, |u_l| of the best gains.
    pub max_abs_u: f64,
    /// The best gains' run: the cost's terms, goal, clearance, peak input.
    pub outcome: outcome::BestRunOutcome,
    /// Both loops' tuning methods, where they came from, and why a scenario's was replaced.
    pub methods: outcome::MethodChoice,
    /// Which completed runs failed their evaluation.
    pub rules: rules::RunRules,
    /// The first particle's start by coordinate name (`--gains`), after clamping.
    pub start: Option<BTreeMap<String, f64>>,
    /// How the ISE is integrated.
    pub ise_integration: &'static str,
    /// The best position by coordinate name.
    pub best_position: BTreeMap<String, f64>,
    /// Evaluations in all.
    pub evaluations: u64,
    /// Evaluations that ran to the end.
    pub completed_evaluations: u64,
    /// Evaluations stopped by exact pruning.
    pub pruned_evaluations: u64,
    /// Communication steps pruning saved.
    pub pruned_steps: u64,
    /// N of one full evaluation.
    pub steps_per_evaluation: u64,
    /// Steps simulated by this invocation.
    pub simulated_steps_this_invocation: u64,
    /// pruned_steps / (evaluations · N).
    pub pruned_steps_fraction: f64,
    /// Evaluations that failed (diverged, invalid, unreachable, goal missed, touched).
    pub failed_evaluations: u64,
    /// Failures by kind.
    pub failures: BTreeMap<String, u64>,
    /// Wall time of this invocation, s.
    pub wall_seconds: f64,
    /// Evaluations done by this invocation.
    pub evaluations_this_invocation: u64,
    /// Their rate, 1/s.
    pub evaluations_per_second: Option<f64>,
    /// The iteration a resumed run started from.
    pub resumed_from_iteration: Option<usize>,
    /// The seed.
    pub seed: u64,
    /// Worker threads used.
    pub threads: usize,
    /// Swarm size and iterations.
    #[serde(flatten)]
    pub budget: Budget,
    /// Exact pruning on.
    pub prune: bool,
    /// The optimiser settings.
    pub pso: PsoConfig,
    /// Bounds by coordinate name.
    pub bounds: BTreeMap<String, BoundSummary>,
    /// Every FMU parameter of the tuned velocity loop.
    pub velocity: Value,
    /// Every FMU parameter of the tuned azimuth loop.
    pub azimuth: Value,
}

/// The result of [`tune`].
#[derive(Debug, Clone)]
pub struct TuneOutcome {
    /// The summary (also in `summary.json`).
    pub summary: TuneSummary,
    /// The tuned gains file (also in `gains.toml`).
    pub gains: GainsFile,
    /// The convergence history (also in `convergence.csv`).
    pub history: Vec<IterationRecord>,
    /// The setup the run used.
    pub setup: TuneSetup,
    /// The output directory.
    pub out: PathBuf,
}

impl TuneOutcome {
    /// `OUT/gains.toml`.
    pub fn gains_path(&self) -> PathBuf {
        self.out.join("gains.toml")
    }
}

/// Evaluations of whole PSO iterations done outside this process (e.g. one task per particle
/// on a cluster), for [`tune_with`]. Each evaluation must be the one
/// [`RobotObjective::evaluate`] gives for the same position and bound on an objective built
/// from the same [`TuneSetup`] (bit-identical results need nothing else: an evaluation is a
/// deterministic function of its position and bound).
pub trait IterationEvaluator: Sync {
    /// One evaluation per `(x, prune_above)` point, in order; an error stops the run.
    fn evaluate_iteration(&self, points: &[(&[f64], f64)]) -> Result<Vec<Evaluation>, String>;
}

/// The tuning's objective: the closed-loop ISE, evaluated here or by an [`IterationEvaluator`].
struct TuningObjective<'a> {
    local: RobotObjective,
    remote: Option<&'a dyn IterationEvaluator>,
}

impl Objective for TuningObjective<'_> {
    fn dimension(&self) -> usize {
        self.local.dimension()
    }

    fn evaluate(&self, x: &[f64], prune_above: f64) -> Evaluation {
        self.local.evaluate(x, prune_above)
    }

    fn evaluate_iteration(
        &self,
        points: &[(&[f64], f64)],
    ) -> Option<Result<Vec<Evaluation>, String>> {
        self.remote.map(|r| r.evaluate_iteration(points))
    }
}

/// Run the tuning of `request` into `out` (created if missing); see the module docs.
/// `observer` sees every iteration after the checkpoint and convergence file are written
/// (progress display, callbacks); its error stops the run.
pub fn tune(
    request: &TuneRequest,
    out: &Path,
    observer: &mut dyn Observer,
) -> Result<TuneOutcome, TuneError> {
    tune_with(request, out, observer, None)
}

/// [`tune`], with every iteration's evaluations done by `remote` when given (the result is
/// bit-identical; `simulated_steps_this_invocation` then counts only the final re-run).
pub fn tune_with(
    request: &TuneRequest,
    out: &Path,
    observer: &mut dyn Observer,
    remote: Option<&dyn IterationEvaluator>,
) -> Result<TuneOutcome, TuneError> {
    let setup = setup(request)?;
    for warning in setup.start.iter().flat_map(|s| &s.warnings) {
        log::warn!("{warning}");
    }
    std::fs::create_dir_all(out).map_err(WriteError::at(out))?;
    let pso =
        Pso::new(setup.config.clone(), setup.space.clone()).map_err(|source| TuneError::Pso {
            context: "PSO settings".into(),
            source,
        })?;
    let checkpoint_path = out.join("checkpoint.json");
    let state = starting_state(request, &setup, &pso, &checkpoint_path)?;
    let resumed_from = state.iteration;
    let evaluations_at_start = state.counters.evaluations;
    let objective = TuningObjective {
        local: setup.objective(),
        remote,
    };
    let threads = effective_threads(setup.config.threads);

    let convergence_path = out.join("convergence.csv");
    let mut observers = (
        CheckpointObserver::new(checkpoint_path.clone()).with_context(setup.context.clone()),
        (
            ConvergenceObserver {
                path: convergence_path.clone(),
            },
            observer,
        ),
    );
    let start = Instant::now();
    let result = pso
        .run_from(state, &objective, &mut observers)
        .map_err(|source| TuneError::Pso {
            context: format!("tuning scenario {}", request.origin),
            source,
        })?;
    let wall_seconds = start.elapsed().as_secs_f64();
    let evaluations_here = result.counters.evaluations - evaluations_at_start;

    write_atomic(&convergence_path, convergence_csv(&result.history))
        .map_err(WriteError::at(&convergence_path))?;
    let c = &result.counters;
    if !result.best_cost.is_finite() {
        return Err(TuneError::NothingFound {
            reasons: outcome::failure_reasons(&c.failures),
            checkpoint: checkpoint_path,
        });
    }

    // Re-run the best position in full: ISE_v and ISE_θ separately, and a check that the
    // PSO's cost is what a plain simulation gives.
    let objective = objective.local;
    let best = objective.resolved_for(&result.best_position);
    let run = objective
        .simulate(&result.best_position, None)
        .map_err(TuneError::Resimulation)?;
    let reproduced = run.stop == Stop::Completed
        && objective.cost_of(&run).to_bits() == result.best_cost.to_bits();
    if !reproduced {
        log::warn!(
            "re-simulating the best gains gives ISE {} ({:?}) instead of {}",
            run.ise,
            run.stop,
            result.best_cost
        );
    }

    let gains = GainsFile {
        velocity: ControllerVariables::from_parameters(&best.velocity),
        azimuth: ControllerVariables::from_parameters(&best.azimuth),
    };
    let best_outcome = outcome::BestRunOutcome::of(
        &run,
        objective.cost_of(&run),
        &setup.cost,
        setup.rules,
        &setup.resolved.scenario,
    );
    if let Some(why) = best_outcome.failure {
        log::warn!("the best gains' re-simulated run fails the tuning's rules: {why}");
    }
    let mut text = outcome::gains_header(&setup, request, &best_outcome);
    text.push_str(
        &toml::to_string(&gains)
            .map_err(|e| TuneError::Internal(format!("formatting gains.toml: {e}")))?,
    );
    // The file must give back exactly the parameters that were evaluated.
    let back = GainsFile::from_toml(&text, "gains.toml")?;
    let same = back.velocity.to_parameters("velocity", false)? == best.velocity
        && back.azimuth.to_parameters("azimuth", true)? == best.azimuth;
    if !same {
        return Err(TuneError::Internal(
            "gains.toml does not round-trip the tuned parameters exactly".into(),
        ));
    }
    let gains_path = out.join("gains.toml");
    write_atomic(&gains_path, &text).map_err(WriteError::at(&gains_path))?;

    let coordinates = setup.space.coordinates();
    let n = setup.resolved.steps;
    let summary = TuneSummary {
        scenario: setup.resolved.scenario.name.clone(),
        plant: setup.resolved.scenario.plant,
        method: MethodSummary {
            code: setup.method.code(),
            name: format!("{:?}", setup.method),
        },
        integer_pid: request.integer_pid,
        best_cost: JsonCost(result.best_cost),
        cost: run.cost.clone(),
        ise_terms: Ise::from(&run),
        best_cost_reproduced: reproduced,
        max_abs_u: run.max_abs_u,
        outcome: best_outcome,
        methods: setup.methods.clone(),
        rules: setup.rules,
        start: setup.start.as_ref().map(|st| {
            coordinates
                .iter()
                .zip(&st.position)
                .map(|(c, &x)| (c.name.clone(), x))
                .collect()
        }),
        ise_integration: "rectangle rule over the sampled errors: sum_{n=0}^{N-1} e(t_n)^2 h, t_n = n h",
        best_position: coordinates
            .iter()
            .zip(&result.best_position)
            .map(|(c, &x)| (c.name.clone(), x))
            .collect(),
        evaluations: c.evaluations,
        completed_evaluations: c.completed,
        pruned_evaluations: c.pruned,
        pruned_steps: c.steps_saved,
        steps_per_evaluation: n,
        simulated_steps_this_invocation: objective.simulated_steps(),
        pruned_steps_fraction: c.steps_saved as f64 / (c.evaluations.max(1) * n) as f64,
        failed_evaluations: c.failed,
        failures: c.failures.clone(),
        wall_seconds,
        evaluations_this_invocation: evaluations_here,
        evaluations_per_second: (evaluations_here > 0)
            .then(|| evaluations_here as f64 / wall_seconds),
        resumed_from_iteration: request.resume.then_some(resumed_from),
        seed: setup.config.seed,
        threads,
        budget: Budget {
            particles: setup.config.particles,
            iterations: setup.config.iterations,
        },
        prune: setup.config.prune,
        pso: setup.config.clone(),
        bounds: coordinates
            .iter()
            .map(|c| {
                (
                    c.name.clone(),
                    BoundSummary {
                        lower: c.lower,
                        upper: c.upper,
                        fixed: c.fixed,
                    },
                )
            })
            .collect(),
        velocity: parameters_json(&best.velocity),
        azimuth: parameters_json(&best.azimuth),
    };
    // Through a JSON value: keys sorted, as every summary of this program.
    let value = serde_json::to_value(&summary)
        .map_err(|e| TuneError::Internal(format!("summary to JSON: {e}")))?;
    let mut summary_text = serde_json::to_string_pretty(&value)
        .map_err(|e| TuneError::Internal(format!("summary to JSON: {e}")))?;
    summary_text.push('\n');
    let summary_path = out.join("summary.json");
    write_atomic(&summary_path, &summary_text).map_err(WriteError::at(&summary_path))?;

    Ok(TuneOutcome {
        summary,
        gains,
        history: result.history,
        setup,
        out: out.to_owned(),
    })
}
