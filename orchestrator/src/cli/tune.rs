//! `fopid tune`: tune the ten FOPID gains of a scenario by PSO (paper §5, Table 1, eq. 24–28).
//!
//! ```text
//! fopid tune --scenario NAME|FILE [--plant paper|rapier] [--particles N] [--iterations N]
//!            [--seed S] [--threads N] [--pid] [--no-prune] [--resume] [--method M] --out DIR
//! ```
//!
//! Writes into `DIR`:
//! - `checkpoint.json` after every iteration (atomic: temp file, fsync, rename), with the run's
//!   tuning context (scenario, plant, every non-tuned controller parameter) so that `--resume`
//!   refuses a checkpoint of another problem, naming the field that differs;
//! - `convergence.csv`: `iteration,best,mean,pruned,completed,failed,steps_saved,evaluations`
//!   (rewritten after every iteration; `mean` is empty when no evaluation of the iteration
//!   completed, `best` is `inf` while nothing succeeded);
//! - `gains.toml`: every FMU parameter of both loops (gains, orders, `method` and its
//!   parameters, Ts, limits, filter, wrap), so `fopid simulate --scenario … --gains
//!   DIR/gains.toml` reproduces the tuned cost bit for bit;
//! - `summary.json`: best cost, ISE_v, ISE_θ, counters (evaluations, pruned evaluations,
//!   pruned steps, failures by reason), wall time, evaluations/s, seed, threads, particles,
//!   iterations, method.
//!
//! # Cost
//! ISE = ISE_v + ISE_θ (eq. 27–28), integrated by the master as the rectangle rule over the
//! sampled errors: ISE_v = Σ_{n=0}^{N−1} e_v(t_n)² h, t_n = n·h (see [`crate::master`]).
//! The first sample's velocity error v_d − v(0) cannot be removed before the first step ends,
//! so ISE_v ≥ v_d²·h (6.25e-5 for the circular scenario at h = 1 ms).
//!
//! # Method
//! Every evaluation is a full closed-loop run (60 000 steps for the 60 s scenarios), 2400 of
//! them for the paper's 40 × 60. Full-memory Grünwald–Letnikov is O(k) per sample (≈ 1.8e9
//! multiply-adds per operator for one 60 s run), so the tuner uses, for both loops, the method
//! given by `--method`, else the scenario's `[pso] method`, else **4 (fast GL)**: full-memory
//! GL to `fast_tolerance` (1e-6) at O(K) per sample, about Oustaloup's cost (docs/fast-gl.md).
//! The method's own parameters (tolerance, order N, band, memory length) and every other
//! non-tuned parameter come from the scenario's `[velocity]` / `[azimuth]` tables. See
//! docs/tuning.md for the measured cost of each method.
//!
//! # Scenario `[pso]` table (all keys optional)
//! ```toml
//! [pso]
//! particles = 40          # Table 1
//! iterations = 60         # Table 1
//! seed = 0
//! c1 = 1.0                # eq. 24
//! c2 = 1.3
//! inertia_start = 0.9     # linear inertia schedule
//! inertia_end = 0.3
//! boundary = "periodic"   # or "reflect", "clamp"
//! velocity_clamp = 0.5    # fraction of each range; 0 = no clamp
//! method = 4              # FMU `method` code used while tuning
//! [pso.bounds]            # [lower, upper] per coordinate (defaults: DEFAULT_LOWER/UPPER)
//! kp_v = [0.0, 10000.0]
//! ```
//! Command-line flags override `particles`, `iterations`, `seed` and `method`.
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::{Context, bail};
use fopid_fmu::core::{Method, Parameters};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use serde::Deserialize;
use serde_json::{Value, json};

use crate::gains::{ControllerVariables, GainsFile, fmu_variables};
use crate::master::Stop;
use crate::pso::robot::{GAIN_NAMES, RobotObjective, gain_space};
use crate::pso::{
    Boundary, Checkpoint, CheckpointObserver, Inertia, IterationRecord, Observer, ObserverError,
    Progress, Pso, PsoConfig, SearchSpace, SwarmState,
};
use crate::scenario::{PlantKind, Resolved, Scenario};

/// Default lower bounds, in [`GAIN_NAMES`] order `[Kp, Ki, λ, Kd, μ]` × (velocity, azimuth).
///
/// Chosen so that the paper's Table 2 gains lie inside (Kp1 = 5789 needs `kp_v` up to 10⁴) and
/// the orders stay inside the core's open interval (0, 2).
pub const DEFAULT_LOWER: [f64; 10] = [0.0, 0.0, 0.1, 0.0, 0.1, 0.0, 0.0, 0.1, 0.0, 0.1];

/// Default upper bounds (see [`DEFAULT_LOWER`]): Kp ≤ 10⁴ (velocity) and 10³ (azimuth),
/// Ki ≤ 10³, λ, μ ≤ 1.9, Kd ≤ 100.
pub const DEFAULT_UPPER: [f64; 10] = [
    10000.0, 1000.0, 1.9, 100.0, 1.9, 1000.0, 1000.0, 1.9, 100.0, 1.9,
];

/// The method used while tuning when neither `--method` nor `[pso] method` is given.
pub const DEFAULT_METHOD: Method = Method::FastGrunwaldLetnikov;

/// Arguments of `fopid tune`.
#[derive(Debug, Clone, clap::Args)]
pub struct TuneArgs {
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: String,
    /// The plant closing the loop in every evaluation (overrides the scenario's `plant`).
    #[arg(long, value_enum)]
    pub plant: Option<TunePlant>,
    /// Swarm size (paper Table 1: 40; default: the scenario's `[pso] particles`, else 40).
    #[arg(long, value_name = "N")]
    pub particles: Option<usize>,
    /// Swarm evaluations (paper Table 1: 60; default: `[pso] iterations`, else 60).
    #[arg(long, value_name = "N")]
    pub iterations: Option<usize>,
    /// Seed of the per-particle random streams (default: `[pso] seed`, else 0).
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
    /// Worker threads for the evaluations (0 = one per core). Does not change the result.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// Integer-order PID: fix λ = μ = 1 in both loops (6 free dimensions).
    #[arg(long)]
    pub pid: bool,
    /// Run every evaluation to the end (no exact pruning). Does not change the result.
    #[arg(long)]
    pub no_prune: bool,
    /// Continue the run whose checkpoint is DIR/checkpoint.json.
    #[arg(long)]
    pub resume: bool,
    /// Fractional method while tuning: 1 / gl, 2 / oustaloup, 3 / refined-oustaloup,
    /// 4 / fast-gl, or any FMU `method` code (default: `[pso] method`, else 4 = fast GL).
    #[arg(long, value_name = "M", value_parser = parse_method)]
    pub method: Option<Method>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// `--plant` values.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum TunePlant {
    /// The paper's analytic model (eq. 14 + eq. 5).
    Paper,
    /// The rapier2d physics world (the scenario's `[world]`; obstacles, friction-capped
    /// traction).
    Rapier,
}

/// Parses `--method`: a name or an FMU `method` code accepted by the controller core.
pub fn parse_method(s: &str) -> Result<Method, String> {
    let code = match s.to_ascii_lowercase().as_str() {
        "gl" | "grunwald-letnikov" => 1,
        "oustaloup" => 2,
        "refined" | "refined-oustaloup" => 3,
        "fast" | "fast-gl" => 4,
        other => other.parse::<i32>().map_err(|_| {
            format!(
                "{s:?} is neither a method name (gl, oustaloup, refined-oustaloup, fast-gl) \
                 nor a code"
            )
        })?,
    };
    Method::from_code(code).map_err(|e| e.to_string())
}

/// The scenario's optional `[pso]` table (see the module docs).
#[derive(Debug, Clone, Default, PartialEq, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PsoTable {
    /// Swarm size.
    pub particles: Option<usize>,
    /// Swarm evaluations.
    pub iterations: Option<usize>,
    /// Seed.
    pub seed: Option<u64>,
    /// c1 of eq. 24.
    pub c1: Option<f64>,
    /// c2 of eq. 24.
    pub c2: Option<f64>,
    /// Inertia weight of the first move.
    pub inertia_start: Option<f64>,
    /// Inertia weight of the last move.
    pub inertia_end: Option<f64>,
    /// Boundary rule after eq. 25.
    pub boundary: Option<Boundary>,
    /// Velocity clamp as a fraction of each range; 0 = no clamp.
    pub velocity_clamp: Option<f64>,
    /// FMU `method` code used while tuning.
    pub method: Option<i32>,
    /// `[lower, upper]` per coordinate name ([`GAIN_NAMES`]).
    #[serde(default)]
    pub bounds: BTreeMap<String, [f64; 2]>,
}

impl PsoTable {
    /// The scenario's `[pso]` table (empty when absent); `origin` names the scenario in errors.
    pub fn from_scenario(scenario: &Scenario, origin: &str) -> anyhow::Result<Self> {
        let Some(table) = &scenario.pso else {
            return Ok(PsoTable::default());
        };
        let t: PsoTable =
            toml::Value::Table(table.clone())
                .try_into()
                .map_err(|e: toml::de::Error| {
                    anyhow::anyhow!("scenario {origin}: [pso] {}", e.message())
                })?;
        for name in t.bounds.keys() {
            if !GAIN_NAMES.contains(&name.as_str()) {
                bail!(
                    "scenario {origin}: [pso.bounds] has unknown coordinate {name:?}; the \
                     coordinates are {}",
                    GAIN_NAMES.join(", ")
                );
            }
        }
        Ok(t)
    }

    /// Lower and upper bounds: the defaults overridden by `[pso.bounds]`.
    pub fn bounds(&self) -> ([f64; 10], [f64; 10]) {
        let (mut lower, mut upper) = (DEFAULT_LOWER, DEFAULT_UPPER);
        for (i, name) in GAIN_NAMES.iter().enumerate() {
            if let Some([lo, hi]) = self.bounds.get(*name) {
                lower[i] = *lo;
                upper[i] = *hi;
            }
        }
        (lower, upper)
    }
}

/// Everything a tuning run needs, resolved from the arguments and the scenario.
#[derive(Debug, Clone)]
pub struct TuneSetup {
    /// The scenario with the tuning method applied to both loops (gains are the PSO's).
    pub resolved: Resolved,
    /// The optimiser settings (Table 1 unless the scenario or flags say otherwise).
    pub config: PsoConfig,
    /// The named 10-D gain space (λ, μ fixed at 1 with `--pid`).
    pub space: SearchSpace,
    /// The fractional method used in every evaluation.
    pub method: Method,
    /// What determines the objective besides the gains (written into checkpoints).
    pub context: Value,
}

/// Resolves the arguments and the scenario into a [`TuneSetup`]; every error names what is
/// wrong (unknown scenario with the built-in names, bad `[pso]` key, bounds, settings).
pub fn setup(args: &TuneArgs) -> anyhow::Result<TuneSetup> {
    let mut scenario = Scenario::load(&args.scenario)?;
    match args.plant {
        Some(TunePlant::Paper) => scenario.plant = PlantKind::Paper,
        Some(TunePlant::Rapier) => scenario.plant = PlantKind::Rapier,
        None => {}
    }
    let table = PsoTable::from_scenario(&scenario, &args.scenario)?;
    let method = match (args.method, table.method) {
        (Some(m), _) => m,
        (None, Some(code)) => Method::from_code(code)
            .with_context(|| format!("scenario {}: [pso] method", args.scenario))?,
        (None, None) => DEFAULT_METHOD,
    };
    let mut resolved = scenario.resolve(&args.scenario)?;
    for (name, p) in [
        ("velocity", &mut resolved.velocity),
        ("azimuth", &mut resolved.azimuth),
    ] {
        p.method = method;
        p.validate()
            .with_context(|| format!("[{name}] with method {}", method.code()))?;
    }
    let defaults = PsoConfig::default();
    let velocity_clamp = match table.velocity_clamp {
        None => defaults.velocity_clamp,
        Some(0.0) => None,
        Some(f) => Some(f),
    };
    let config = PsoConfig {
        particles: args
            .particles
            .or(table.particles)
            .unwrap_or(defaults.particles),
        iterations: args
            .iterations
            .or(table.iterations)
            .unwrap_or(defaults.iterations),
        seed: args.seed.or(table.seed).unwrap_or(defaults.seed),
        c1: table.c1.unwrap_or(defaults.c1),
        c2: table.c2.unwrap_or(defaults.c2),
        inertia: Inertia {
            start: table.inertia_start.unwrap_or(defaults.inertia.start),
            end: table.inertia_end.unwrap_or(defaults.inertia.end),
        },
        boundary: table.boundary.unwrap_or(defaults.boundary),
        velocity_clamp,
        velocity_init: defaults.velocity_init,
        threads: args.threads,
        prune: !args.no_prune,
    };
    config
        .validate()
        .with_context(|| format!("PSO settings of scenario {}", args.scenario))?;
    let (lower, upper) = table.bounds();
    let space = gain_space(lower, upper, args.pid)
        .with_context(|| format!("search space of scenario {}", args.scenario))?;
    let context = tuning_context(&resolved)?;
    Ok(TuneSetup {
        resolved,
        config,
        space,
        method,
        context,
    })
}

/// The parameters of one loop that the PSO does not tune, as JSON.
fn fixed_parameters(p: &Parameters) -> anyhow::Result<Value> {
    let mut v = serde_json::to_value(p)?;
    if let Value::Object(m) = &mut v {
        for k in ["kp", "ki", "kd", "lambda", "mu"] {
            m.remove(k);
        }
    }
    Ok(v)
}

/// What determines the cost of a position besides the gains: the whole scenario (plant,
/// reference, robot, initial state, limits, duration, step and any other table that a plant
/// reads) except its description, its `[pso]` table (whose settings are in the checkpoint's
/// configuration and search space) and its controller tables, which are replaced by the
/// resolved non-tuned parameters of both loops (method and its parameters, Ts, limits, …).
fn tuning_context(r: &Resolved) -> anyhow::Result<Value> {
    let mut v = serde_json::to_value(&r.scenario)?;
    let Value::Object(m) = &mut v else {
        bail!("internal error: a scenario does not serialise to a JSON object");
    };
    for k in ["description", "pso"] {
        m.remove(k);
    }
    m.insert("velocity".into(), fixed_parameters(&r.velocity)?);
    m.insert("azimuth".into(), fixed_parameters(&r.azimuth)?);
    Ok(v)
}

/// `a.b.c → value` for every leaf of a JSON document.
fn flatten(prefix: &str, v: &Value, out: &mut BTreeMap<String, Value>) {
    match v {
        Value::Object(m) if !m.is_empty() => {
            for (k, x) in m {
                let key = if prefix.is_empty() {
                    k.clone()
                } else {
                    format!("{prefix}.{k}")
                };
                flatten(&key, x, out);
            }
        }
        _ => {
            out.insert(prefix.to_owned(), v.clone());
        }
    }
}

/// Checks that a checkpoint's tuning context equals the current one; the error names the
/// first field that differs.
fn check_context(path: &Path, checkpoint: Option<&Value>, current: &Value) -> anyhow::Result<()> {
    let Some(checkpoint) = checkpoint else {
        bail!(
            "checkpoint {} has no tuning context (it was not written by `fopid tune`); choose \
             another --out directory",
            path.display()
        );
    };
    let (mut a, mut b) = (BTreeMap::new(), BTreeMap::new());
    flatten("", checkpoint, &mut a);
    flatten("", current, &mut b);
    let keys: std::collections::BTreeSet<&String> = a.keys().chain(b.keys()).collect();
    for k in keys {
        let (x, y) = (a.get(k), b.get(k));
        if x != y {
            let show = |v: Option<&Value>| v.map_or("absent".to_owned(), |v| v.to_string());
            bail!(
                "checkpoint {} belongs to another run: scenario {k} is {} in the checkpoint \
                 but {} now",
                path.display(),
                show(x),
                show(y)
            );
        }
    }
    Ok(())
}

/// Writes `contents` to `path` atomically (temp file in the same directory, fsync, rename).
fn write_atomic(path: &Path, contents: &[u8]) -> anyhow::Result<()> {
    crate::output::write_atomic(path, contents)
        .with_context(|| format!("writing {}", path.display()))
}

/// `convergence.csv` header: one row per iteration.
pub const CONVERGENCE_HEADER: &str =
    "iteration,best,mean,pruned,completed,failed,steps_saved,evaluations";

/// The convergence history as CSV (see [`CONVERGENCE_HEADER`]); floats in shortest round-trip
/// form, `inf` for an infinite best, an empty `mean` when nothing completed.
pub fn convergence_csv(history: &[IterationRecord]) -> String {
    let mut s = String::with_capacity(64 * (history.len() + 1));
    s.push_str(CONVERGENCE_HEADER);
    s.push('\n');
    for r in history {
        let mean = r.mean_cost.map(|m| m.to_string()).unwrap_or_default();
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{},{}",
            r.iteration,
            r.best_cost,
            mean,
            r.pruned,
            r.completed,
            r.failed,
            r.steps_saved,
            r.evaluations
        );
    }
    s
}

/// Every FMU parameter of a loop ([`fmu_variables`]), as a gains-file table.
pub fn controller_variables(p: &Parameters) -> anyhow::Result<ControllerVariables> {
    serde_json::from_value(fmu_variables(p).to_json())
        .context("internal error: the FMU variables do not fit a gains-file table")
}

/// A finite number, or the string `"inf"` (JSON has no infinities).
fn cost_json(c: f64) -> Value {
    if c.is_finite() {
        json!(c)
    } else {
        json!("inf")
    }
}

/// The progress bar (hidden when stderr is not a terminal), an info log line per iteration
/// and the convergence file, after every iteration.
struct ProgressObserver {
    bar: ProgressBar,
    start: Instant,
    evaluations_at_start: u64,
    convergence: PathBuf,
}

impl Observer for ProgressObserver {
    fn on_iteration(&mut self, p: &Progress<'_>) -> Result<(), ObserverError> {
        let c = &p.state.counters;
        let elapsed = self.start.elapsed().as_secs_f64();
        let rate = (c.evaluations - self.evaluations_at_start) as f64 / elapsed.max(1e-9);
        let pruned = c.pruned as f64 / (c.evaluations.max(1)) as f64;
        let message = format!(
            "best {:.4e} | {rate:.0} eval/s | pruned {:.0} %",
            p.record.best_cost,
            100.0 * pruned
        );
        self.bar.set_position(p.record.iteration as u64);
        self.bar.set_message(message.clone());
        log::info!(
            "iteration {}/{}: {message} | {} failed",
            p.record.iteration,
            p.iterations,
            c.failed
        );
        write_atomic(
            &self.convergence,
            convergence_csv(&p.state.history).as_bytes(),
        )
        .map_err(|e| -> ObserverError { format!("{e:#}").into() })?;
        Ok(())
    }
}

/// The starting state: a fresh one, or the checkpoint's with `--resume` (after checking that
/// it belongs to this run).
fn starting_state(args: &TuneArgs, setup: &TuneSetup, pso: &Pso) -> anyhow::Result<SwarmState> {
    let path = args.out.join("checkpoint.json");
    if !args.resume {
        if path.exists() {
            bail!(
                "{} already holds a tuning run's checkpoint: pass --resume to continue that run, \
                 or choose another --out directory",
                path.display()
            );
        }
        return Ok(pso.initial_state());
    }
    if !path.exists() {
        bail!(
            "--resume: there is no checkpoint {} to resume (start a new run without --resume)",
            path.display()
        );
    }
    let checkpoint = Checkpoint::load(&path)?;
    check_context(&path, checkpoint.context.as_ref(), &setup.context)?;
    checkpoint
        .into_state_for(pso)
        .with_context(|| format!("cannot resume from {}", path.display()))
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

/// Run `fopid tune`.
pub fn run(args: TuneArgs) -> anyhow::Result<()> {
    let setup = setup(&args)?;
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let pso = Pso::new(setup.config.clone(), setup.space.clone())?;
    let state = starting_state(&args, &setup, &pso)?;
    let resumed_from = state.iteration;
    let evaluations_at_start = state.counters.evaluations;
    let objective = RobotObjective::new(setup.resolved.clone());
    let threads = effective_threads(setup.config.threads);

    let bar = ProgressBar::with_draw_target(
        Some(setup.config.iterations as u64),
        ProgressDrawTarget::stderr(),
    );
    bar.set_style(
        ProgressStyle::with_template(
            "{prefix} [{bar:30}] it {pos}/{len} | {msg} | {elapsed} elapsed, ETA {eta}",
        )
        .expect("the template is valid")
        .progress_chars("=> "),
    );
    bar.set_prefix(format!("tune {}", setup.resolved.scenario.name));
    bar.set_position(resumed_from as u64);
    bar.reset_eta();
    let mut observers = (
        CheckpointObserver::new(out.join("checkpoint.json")).with_context(setup.context.clone()),
        ProgressObserver {
            bar: bar.clone(),
            start: Instant::now(),
            evaluations_at_start,
            convergence: out.join("convergence.csv"),
        },
    );
    let start = Instant::now();
    let result = pso.run_from(state, &objective, &mut observers);
    bar.finish_and_clear();
    let result = result?;
    let wall_seconds = start.elapsed().as_secs_f64();
    let evaluations_here = result.counters.evaluations - evaluations_at_start;

    write_atomic(
        &out.join("convergence.csv"),
        convergence_csv(&result.history).as_bytes(),
    )?;
    let c = &result.counters;
    if !result.best_cost.is_finite() {
        let reasons: Vec<String> = c
            .failures
            .iter()
            .map(|(r, n)| format!("{n}× {r}"))
            .collect();
        bail!(
            "every evaluation failed, no gains found ({}); see {}",
            reasons.join("; "),
            out.join("checkpoint.json").display()
        );
    }

    // Re-run the best position in full: ISE_v and ISE_θ separately, and a check that the
    // PSO's cost is what a plain simulation gives.
    let best = objective.resolved_for(&result.best_position);
    let summary = objective
        .simulate(&result.best_position, None)
        .map_err(|e| anyhow::anyhow!("re-simulating the best gains failed: {e}"))?;
    let reproduced =
        summary.stop == Stop::Completed && summary.ise.to_bits() == result.best_cost.to_bits();
    if !reproduced {
        log::warn!(
            "re-simulating the best gains gives ISE {} ({:?}) instead of {}",
            summary.ise,
            summary.stop,
            result.best_cost
        );
    }

    let gains = GainsFile {
        velocity: controller_variables(&best.velocity)?,
        azimuth: controller_variables(&best.azimuth)?,
    };
    let mut text = format!(
        "# fopid tune: scenario {}, plant {:?}, method {} ({:?}), seed {}, {} particles × {} \
         iterations{}\n# best ISE = ISE_v + ISE_theta = {:e} (ISE_v = {:e}, ISE_theta = {:e}; \
         rectangle rule, h = {} s)\n# use: fopid simulate --scenario {} --gains gains.toml\n",
        setup.resolved.scenario.name,
        setup.resolved.scenario.plant,
        setup.method.code(),
        setup.method,
        setup.config.seed,
        setup.config.particles,
        setup.config.iterations,
        if args.pid {
            ", integer PID (λ = μ = 1)"
        } else {
            ""
        },
        result.best_cost,
        summary.ise_v,
        summary.ise_theta,
        setup.resolved.scenario.communication_step,
        args.scenario,
    );
    text.push_str(&toml::to_string(&gains).context("formatting gains.toml")?);
    // The file must give back exactly the parameters that were evaluated.
    let back = GainsFile::from_toml(&text, "gains.toml")?;
    let same = back.velocity.to_parameters("velocity", false)? == best.velocity
        && back.azimuth.to_parameters("azimuth", true)? == best.azimuth;
    if !same {
        bail!("internal error: gains.toml does not round-trip the tuned parameters exactly");
    }
    write_atomic(&out.join("gains.toml"), text.as_bytes())?;

    let position: serde_json::Map<String, Value> = setup
        .space
        .coordinates()
        .iter()
        .zip(&result.best_position)
        .map(|(c, &x)| (c.name.clone(), json!(x)))
        .collect();
    let bounds: serde_json::Map<String, Value> = setup
        .space
        .coordinates()
        .iter()
        .map(|c| {
            (
                c.name.clone(),
                json!({"lower": c.lower, "upper": c.upper, "fixed": c.fixed}),
            )
        })
        .collect();
    let n = setup.resolved.steps;
    let json = json!({
        "scenario": setup.resolved.scenario.name,
        "plant": setup.resolved.scenario.plant,
        "method": {"code": setup.method.code(), "name": format!("{:?}", setup.method)},
        "integer_pid": args.pid,
        "best_cost": cost_json(result.best_cost),
        "ise_v": summary.ise_v,
        "ise_theta": summary.ise_theta,
        "best_cost_reproduced": reproduced,
        "max_abs_u": summary.max_abs_u,
        "ise_integration": "rectangle rule over the sampled errors: sum_{n=0}^{N-1} e(t_n)^2 h, t_n = n h",
        "best_position": position,
        "evaluations": c.evaluations,
        "completed_evaluations": c.completed,
        "pruned_evaluations": c.pruned,
        "pruned_steps": c.steps_saved,
        "steps_per_evaluation": n,
        "simulated_steps_this_invocation": objective.simulated_steps(),
        "pruned_steps_fraction": c.steps_saved as f64 / (c.evaluations.max(1) * n) as f64,
        "failed_evaluations": c.failed,
        "failures": c.failures,
        "wall_seconds": wall_seconds,
        "evaluations_this_invocation": evaluations_here,
        "evaluations_per_second": (evaluations_here > 0)
            .then(|| evaluations_here as f64 / wall_seconds),
        "resumed_from_iteration": args.resume.then_some(resumed_from),
        "seed": setup.config.seed,
        "threads": threads,
        "particles": setup.config.particles,
        "iterations": setup.config.iterations,
        "prune": setup.config.prune,
        "pso": setup.config,
        "bounds": bounds,
        "velocity": fmu_variables(&best.velocity).to_json(),
        "azimuth": fmu_variables(&best.azimuth).to_json(),
    });
    let mut summary_text = serde_json::to_string_pretty(&json)?;
    summary_text.push('\n');
    write_atomic(&out.join("summary.json"), summary_text.as_bytes())?;

    println!(
        "{}: best ISE = {:.6e} (ISE_v = {:.6e}, ISE_theta = {:.6e}) after {} evaluations \
         ({} pruned, {} failed) in {:.2} s on {} threads; gains in {}",
        setup.resolved.scenario.name,
        result.best_cost,
        summary.ise_v,
        summary.ise_theta,
        c.evaluations,
        c.pruned,
        c.failed,
        wall_seconds,
        threads,
        out.join("gains.toml").display()
    );
    Ok(())
}
