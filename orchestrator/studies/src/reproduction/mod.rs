//! The paper's five experiments (§7: circular, linear, sinusoidal, bending,
//! square), on the paper's plant and in the rapier world, with
//! - the paper's Table 2 gains in the 1 ms sampled loop (they diverge: when and why);
//! - PSO-tuned FOPID and PSO-tuned integer PID (`--pid`: λ = μ = 1), the same budget
//!   (Table 1: 40 particles × 60 iterations) and the same seeds, N seeds each;
//! - the paper's reported ISE values (§7) beside them.
//!
//! A [`ReproductionPlan`] says which (plants, experiments, seeds, budget); [`reproduce`] runs
//! it (`fopid reproduce` is its command line). Every tuning is a [`crate::tuning::tune`] into `DIR/runs/PLANT/SCENARIO/MODE/seedS/`; a
//! run with a `summary.json` is done and reused, a run with only a `checkpoint.json` (killed)
//! is resumed, so the command can be interrupted and restarted at any time. Order: plant by
//! plant, then seed by seed (all scenarios and both modes for seed 0, then seed 1, …), so a
//! partial run has comparable FOPID/PID pairs. The rapier variant of a scenario is its
//! built-in text with `plant = "rapier"` (written to `DIR/scenarios/`).
//!
//! Output: `DIR/reproduction.json` (every run, the Table 2 runs, the medians and ranges) and
//! `DIR/reproduction.md` (the table, the verdict FOPID vs PID, and per experiment a plot of
//! the best cost per iteration of every seed, `DIR/plots/PLANT_SCENARIO_convergence.svg`),
//! rewritten after every finished tuning ([`report`]).
pub mod report;

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

use serde::{Deserialize, Serialize};
use serde_json::Value;

use crate::tuning::{Budget, TuneError, TuneOutcome, TuneRequest};
use fopid_cosim::master::{self, Controllers, Ise, Stop};
use fopid_output::{WriteError, write_atomic};
use fopid_pso::Observer;
use fopid_robot::gains::TwoLoopGains;
use fopid_robot::scenario::{self, PlantKind, Scenario, ScenarioError};

/// The paper's five experiments (§7), in its order.
pub const EXPERIMENTS: [&str; 5] = ["circular", "linear", "sinusoidal", "bending", "square"];

/// Paper Table 1's budget per tuning: 40 particles × 60 iterations.
pub const PAPER_BUDGET: Budget = Budget {
    particles: 40,
    iterations: 60,
};

/// The paper's reported ISE_v and ISE_θ (§7) per experiment.
pub const PAPER_ISE: [(&str, f64, f64); 5] = [
    ("circular", 1.3e-3, 1e-3),
    ("linear", 1e-3, 4.5e-3),
    ("sinusoidal", 1e-3, 0.8e-3),
    ("bending", 1.15e-3, 1e-3),
    ("square", 1e-3, 2.3),
];

/// What stops a reproduction.
#[derive(Debug, thiserror::Error)]
pub enum ReproductionError {
    /// Not one of the paper's experiments.
    #[error(
        "{0:?} is not one of the paper's experiments (circular, linear, sinusoidal, bending, square)"
    )]
    UnknownExperiment(String),
    /// The plan is not runnable.
    #[error("{0}")]
    Plan(String),
    /// A scenario does not load.
    #[error(transparent)]
    Scenario(#[from] ScenarioError),
    /// A tuning's setup is invalid.
    #[error(transparent)]
    Tune(#[from] TuneError),
    /// A run's robustness study (limits study) failed.
    #[error("robustness of {dir}: {message}")]
    Robustness {
        /// The run directory.
        dir: String,
        /// What failed.
        message: String,
    },
    /// A finished run's directory holds another budget's result.
    #[error(
        "{} was tuned with {} particles × {} iterations, not {} × {}: use the same budget or \
         another output directory",
        path.display(), found.particles, found.iterations, want.particles, want.iterations
    )]
    Budget {
        /// The run's summary.
        path: PathBuf,
        /// Its budget.
        found: Budget,
        /// The plan's budget.
        want: Budget,
    },
    /// A finished run's summary cannot be read.
    #[error("{}: {message}", path.display())]
    Summary {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// An output file or directory cannot be written.
    #[error(transparent)]
    Io(#[from] WriteError),
    /// A plot cannot be drawn.
    #[error(transparent)]
    Plot(#[from] fopid_cosim::plot::PlotError),
    /// An internal invariant does not hold.
    #[error("internal error: {0}")]
    Internal(String),
}

/// What to reproduce.
#[derive(Debug, Clone)]
pub struct ReproductionPlan {
    /// Output directory (created if missing; an existing one is resumed).
    pub out: PathBuf,
    /// Seeds per experiment, plant and mode (seeds 0 … N−1).
    pub seeds: u64,
    /// The plants.
    pub plants: Vec<PlantKind>,
    /// The experiments ([`EXPERIMENTS`] names).
    pub experiments: Vec<String>,
    /// Budget per tuning (paper Table 1: 40 particles × 60 iterations).
    pub budget: Budget,
    /// Worker threads per tuning (0 = one per core).
    pub threads: usize,
    /// The command line that asked for it (written into the report).
    pub command: String,
    /// Which study: the paper's, or under realistic limits ([`limits_tables`]), optionally
    /// with robustness specs ([`ROBUSTNESS_SPECS`]).
    pub study: Study,
}

/// Which comparison a reproduction runs.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub enum Study {
    /// The paper's experiments as published (ISE, no motor).
    #[default]
    Paper,
    /// The limits study ([`limits_tables`]): every experiment with the documented 24 V DC
    /// motors and an effort-aware cost; the report adds each run's stability margins and
    /// Monte-Carlo spread.
    Limits,
    /// The limits study with the same robustness specs for FOPID and PID
    /// ([`ROBUSTNESS_SPECS`], checked on the sampled loops before each run).
    RobustLimits,
}

impl Study {
    /// The study has the motors and the effort-aware cost.
    pub fn limits(self) -> bool {
        self != Study::Paper
    }

    /// Its name in messages and in `study.json`.
    pub fn name(self) -> &'static str {
        match self {
            Study::Paper => "paper's",
            Study::Limits => "limits",
            Study::RobustLimits => "robust limits",
        }
    }
}

/// The robustness specs of [`Study::RobustLimits`], the same for FOPID and PID: PM ≥ 45°,
/// Ms ≤ 1.4 and no conditional stability, on both sampled loops (a `[pso.robustness]`
/// table; candidates that violate them are rejected before their run).
pub const ROBUSTNESS_SPECS: &str = "pm_min = 45.0\nms_max = 1.4\nno_conditional_stability = true\n";

impl ReproductionPlan {
    /// Checks the plan; the error names what is wrong.
    pub fn validate(&self) -> Result<(), ReproductionError> {
        if self.plants.is_empty() {
            return Err(ReproductionError::Plan(
                "give at least one plant (paper, rapier)".into(),
            ));
        }
        for e in &self.experiments {
            if !EXPERIMENTS.contains(&e.as_str()) {
                return Err(ReproductionError::UnknownExperiment(e.clone()));
            }
        }
        if self.seeds == 0 {
            return Err(ReproductionError::Plan("seeds must be at least 1".into()));
        }
        Ok(())
    }
}

/// One finished tuning, read back from its `summary.json`.
#[derive(Debug, Clone, Serialize)]
pub struct TunedRun {
    /// `paper` or `rapier`.
    pub plant: String,
    /// Experiment name.
    pub scenario: String,
    /// `fopid` or `pid`.
    pub mode: String,
    /// PSO seed.
    pub seed: u64,
    /// ISE_v and ISE_θ of the best gains (eq. 27).
    #[serde(flatten)]
    pub ise_terms: Ise,
    /// Evaluations of the run.
    pub evaluations: u64,
    /// Wall time of the last invocation, s.
    pub wall_seconds: f64,
    /// The best position (gains), by coordinate name.
    pub gains: Value,
    /// The best cost the PSO minimised (the ISE, or the `[pso]` cost function's total).
    pub best_cost: f64,
    /// The run directory.
    pub dir: PathBuf,
}

/// The paper's Table 2 gains in the sampled loop of one experiment and plant.
#[derive(Debug, Clone, Serialize)]
pub struct Table2Run {
    /// `paper` or `rapier`.
    pub plant: String,
    /// Experiment name.
    pub scenario: String,
    /// Whether the run diverged (or the plant failed).
    pub diverged: bool,
    /// t_n at which divergence was detected, s.
    pub time: Option<f64>,
    /// What went out of bounds.
    pub reason: Option<String>,
    /// ISE_v and ISE_θ up to the end or the divergence.
    #[serde(flatten)]
    pub ise_terms: Ise,
}

/// Median and range of some values.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Spread {
    /// Median (mean of the two middle values for an even count).
    pub median: f64,
    /// Smallest.
    pub min: f64,
    /// Largest.
    pub max: f64,
    /// How many values.
    pub n: usize,
}

/// The median and range of `v` (`None` when empty or not all finite).
pub fn spread(v: &[f64]) -> Option<Spread> {
    if v.is_empty() || v.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let mut s = v.to_vec();
    s.sort_by(f64::total_cmp);
    let n = s.len();
    let median = if n % 2 == 1 {
        s[n / 2]
    } else {
        0.5 * (s[n / 2 - 1] + s[n / 2])
    };
    Some(Spread {
        median,
        min: s[0],
        max: s[n - 1],
        n,
    })
}

/// The plant's name in directory names and reports.
pub fn plant_name(p: PlantKind) -> &'static str {
    match p {
        PlantKind::Paper => "paper",
        PlantKind::Rapier => "rapier",
    }
}

/// The documented example with DC motors (docs/realism.md), the source of the limits
/// study's motor.
const MOTOR_EXAMPLE: &str = include_str!("../../../scenarios/examples/square_motor.toml");

/// Weight of ∫(u_r² + u_l²) dt in the limits study's cost, per V² s: a wheel held at the
/// cruise voltage of 0.25 m/s (≈ 5.8 V with the example motor) for a minute adds ≈ 4e-3,
/// the order of the tuned ISE, so voltage the tracking does not need is not free.
pub const LIMITS_EFFORT_WEIGHT: f64 = 1e-6;

/// Weight of ∫(u̇_r² + u̇_l²) dt in the limits study's cost, per V² / s: a 1 V step between
/// two 1 ms samples adds 1e-6, so a chattering controller pays for it.
pub const LIMITS_RATE_WEIGHT: f64 = 1e-9;

/// Monte-Carlo draws per run in the limits study's report (±[`LIMITS_SPREAD`]).
pub const LIMITS_DRAWS: usize = 10;

/// The relative parameter spread of the limits study's Monte-Carlo.
pub const LIMITS_SPREAD: f64 = 0.2;

/// The TOML tables the limits study appends to each experiment: the example's
/// `[robot.motor]` (so both loops' outputs are limited to its ±24 V) and a `[pso]` cost of
/// ISE + [`LIMITS_EFFORT_WEIGHT`] ∫u² + [`LIMITS_RATE_WEIGHT`] ∫u̇². Both controllers get the
/// same tables, budget, seeds and gain bounds; λ, μ are fixed at 1 for the PID.
///
/// Bounds: the defaults, except the velocity loop's Kp and Kd, which the motor makes far
/// stiffer (k → G k_t/R, c → c + G² k_t²/R): Kp_v ≤ the sampled P limit
/// [`sampled_kp_limit`] of the motor-driven plant at the experiment's h, and Kd_v ≤ that limit
/// over 2/h (a μ = 1 derivative's gain at the Nyquist frequency). Past them the velocity loop
/// of the sampled, saturated system can only chatter between ±v_max.
pub fn limits_tables(h: f64, study: Study) -> Result<String, ReproductionError> {
    let example = Scenario::from_toml(MOTOR_EXAMPLE, "examples/square_motor.toml")?;
    let motor = example.robot.motor.ok_or_else(|| {
        ReproductionError::Internal("the motor example has no [robot.motor]".into())
    })?;
    let driven = motor.driven(&example.robot);
    let kp_limit = sampled_kp_limit(driven.a1(), driven.b1(), h);
    let kd_limit = kp_limit * h / 2.0;
    let motor = toml::to_string(&motor)
        .map_err(|e| ReproductionError::Internal(format!("[robot.motor] as TOML: {e}")))?;
    Ok(format!(
        "\n# The limits study (docs/realism.md): 24 V DC motors and an effort-aware cost.\n\
         [robot.motor]\n{motor}\n[pso]\neffort_weight = {LIMITS_EFFORT_WEIGHT:e}\n\
         rate_weight = {LIMITS_RATE_WEIGHT:e}\n{}[pso.bounds]\nkp_v = [0.0, {kp_limit}]\n\
         kd_v = [0.0, {kd_limit}]\n",
        if study == Study::RobustLimits {
            format!("constraints = \"reject\"\n[pso.robustness]\n{ROBUSTNESS_SPECS}")
        } else {
            String::new()
        }
    ))
}

/// The scenario of experiment `name` for `plant`, as TOML text (the built-in text, with
/// `plant = "rapier"` for the rapier world, and with [`limits_tables`] for a limits study) and
/// parsed.
pub fn experiment_scenario(
    name: &str,
    plant: PlantKind,
    study: Study,
) -> Result<(String, Scenario), ReproductionError> {
    let b = scenario::builtin(name)
        .filter(|_| EXPERIMENTS.contains(&name))
        .ok_or_else(|| ReproductionError::UnknownExperiment(name.to_string()))?;
    let line = format!("plant = \"{}\"", plant_name(plant));
    let mut found = false;
    let mut text: String = b
        .toml
        .lines()
        .map(|l| {
            if !found && l.trim_start().starts_with("plant") && l.contains('=') {
                found = true;
                line.clone()
            } else {
                l.to_owned()
            }
        })
        .collect::<Vec<_>>()
        .join("\n");
    if !found {
        text = format!("{line}\n{text}");
    }
    text.push('\n');
    if study.limits() {
        let base = Scenario::from_toml(&text, name)?;
        text.push_str(&limits_tables(base.communication_step, study)?);
    }
    let s = Scenario::from_toml(&text, name)?;
    if s.plant != plant {
        return Err(ReproductionError::Internal(format!(
            "scenario {name} did not take plant {plant:?}"
        )));
    }
    Ok((text, s))
}

/// Table 2 in the experiment's 1 ms loop: the scenario's controller settings (Oustaloup),
/// Table 2's ten gains, no derivative filter (the paper's controller), in-process.
pub fn table2(
    scenario: &Scenario,
    name: &str,
    plant: PlantKind,
) -> Result<Table2Run, ReproductionError> {
    let mut resolved = scenario.clone().resolve(name)?;
    let g = TwoLoopGains::PAPER_TABLE2;
    for (p, l) in [
        (&mut resolved.velocity, &g.velocity),
        (&mut resolved.azimuth, &g.azimuth),
    ] {
        l.apply_to(p);
        p.derivative_filter = 0.0;
    }
    let run = master::from_scenario(&resolved, &Controllers::InProcess)
        .and_then(|mut m| m.run_unrecorded(None));
    let (diverged, time, reason, ise_terms) = match run {
        Ok(s) => {
            let ise = Ise::from(&s);
            match s.stop {
                Stop::Diverged { time, reason } => (true, Some(time), Some(reason), ise),
                _ => (false, None, None, ise),
            }
        }
        Err(e) => {
            let nan = Ise {
                ise_v: f64::NAN,
                ise_theta: f64::NAN,
            };
            (true, None, Some(e.to_string()), nan)
        }
    };
    Ok(Table2Run {
        plant: plant_name(plant).into(),
        scenario: name.into(),
        diverged,
        time,
        reason,
        ise_terms,
    })
}

/// The sampled stability limit of a P velocity loop on the paper's plant (docs/scenarios.md):
/// v_{n+1} = Φ v_n + Γ u_n with Φ = e^{a1 h}, Γ = 2 b1 (e^{a1 h} − 1)/a1 (ZOH of eq. 14
/// row 1, u_r = u_l = u); the pole Φ − Γ Kp leaves the unit circle at Kp = (1 + Φ)/Γ.
pub fn sampled_kp_limit(a1: f64, b1: f64, h: f64) -> f64 {
    let phi = (a1 * h).exp();
    let gamma = 2.0 * b1 * ((a1 * h).exp() - 1.0) / a1;
    (1.0 + phi) / gamma
}

fn run_dir(out: &Path, plant: &str, scenario: &str, mode: &str, seed: u64) -> PathBuf {
    out.join("runs")
        .join(plant)
        .join(scenario)
        .join(mode)
        .join(format!("seed{seed}"))
}

/// The fields of a finished tuning's `summary.json` that the reproduction reads; a missing
/// or mistyped field is an error naming the file, never a silent NaN.
#[derive(Debug, Deserialize)]
struct FinishedSummary {
    #[serde(flatten)]
    ise_terms: Ise,
    evaluations: u64,
    wall_seconds: f64,
    best_position: Value,
    /// A number, or "inf".
    best_cost: Value,
    #[serde(flatten)]
    budget: Budget,
}

/// The summary of a finished run (None: not finished).
fn finished_summary(dir: &Path) -> Result<Option<FinishedSummary>, ReproductionError> {
    let path = dir.join("summary.json");
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => {
            return Err(ReproductionError::Summary {
                path,
                message: e.to_string(),
            });
        }
    };
    serde_json::from_str(&text)
        .map(Some)
        .map_err(|e| ReproductionError::Summary {
            path,
            message: e.to_string(),
        })
}

fn read_run(
    dir: &Path,
    plant: &str,
    scenario: &str,
    mode: &str,
    seed: u64,
) -> Result<Option<TunedRun>, ReproductionError> {
    Ok(finished_summary(dir)?.map(|j| TunedRun {
        plant: plant.into(),
        scenario: scenario.into(),
        mode: mode.into(),
        seed,
        ise_terms: j.ise_terms,
        evaluations: j.evaluations,
        wall_seconds: j.wall_seconds,
        gains: j.best_position,
        best_cost: j.best_cost.as_f64().unwrap_or(f64::INFINITY),
        dir: dir.to_owned(),
    }))
}

/// `DIR/study.json` records which study DIR holds; a directory of another study is refused
/// (its finished runs would be mixed into this report).
fn check_study(out: &Path, study: Study) -> Result<(), ReproductionError> {
    let path = out.join("study.json");
    // The paper's and the limits study keep the marker they always had.
    let want = match study {
        Study::RobustLimits => serde_json::json!({ "limits": true, "robustness_specs": true }),
        _ => serde_json::json!({ "limits": study.limits() }),
    };
    match std::fs::read_to_string(&path) {
        Ok(text) => {
            let found: Value = serde_json::from_str(&text).map_err(|e| {
                ReproductionError::Plan(format!("{} is not JSON: {e}", path.display()))
            })?;
            if found != want {
                let held = match (
                    found["limits"].as_bool(),
                    found["robustness_specs"].as_bool(),
                ) {
                    (Some(true), Some(true)) => Study::RobustLimits,
                    (Some(true), _) => Study::Limits,
                    _ => Study::Paper,
                };
                return Err(ReproductionError::Plan(format!(
                    "{} holds the {} study; this is the {} study: use another output directory",
                    out.display(),
                    held.name(),
                    study.name(),
                )));
            }
            Ok(())
        }
        Err(_) if study.limits() && out.join("runs").exists() => {
            Err(ReproductionError::Plan(format!(
                "{} holds runs of the paper's study (no study.json): use another output \
                 directory for the {} study",
                out.display(),
                study.name()
            )))
        }
        Err(_) => {
            std::fs::create_dir_all(out).map_err(WriteError::at(out))?;
            write_atomic(&path, want.to_string()).map_err(WriteError::at(&path))?;
            Ok(())
        }
    }
}

/// The settings a run directory was tuned with must be the ones asked for now.
fn check_budget(dir: &Path, want: Budget) -> Result<(), ReproductionError> {
    let Some(j) = finished_summary(dir)? else {
        return Ok(());
    };
    if j.budget != want {
        return Err(ReproductionError::Budget {
            path: dir.join("summary.json"),
            found: j.budget,
            want,
        });
    }
    Ok(())
}

/// One tuning of the plan, about to start.
#[derive(Debug, Clone)]
pub struct TuningJob {
    /// 1-based position in the plan.
    pub index: usize,
    /// Tunings in the plan.
    pub total: usize,
    /// Plant name.
    pub plant: &'static str,
    /// Experiment.
    pub scenario: String,
    /// `fopid` or `pid`.
    pub mode: &'static str,
    /// PSO seed.
    pub seed: u64,
    /// Wall time since the reproduction started, s.
    pub elapsed: f64,
}

/// What a caller of [`reproduce`] sees.
pub trait ReproductionObserver {
    /// A tuning starts; its iterations go to the returned observer.
    fn starting(&mut self, job: &TuningJob) -> &mut dyn Observer;
    /// A tuning finished.
    fn finished(&mut self, job: &TuningJob, outcome: &TuneOutcome);
    /// A tuning failed (e.g. every evaluation diverged); it is left out of the report and
    /// retried by the next invocation.
    fn failed(&mut self, job: &TuningJob, error: &TuneError);
}

/// One tuning of a plan: where it goes and the request that runs it.
#[derive(Debug, Clone)]
pub struct PlannedTuning {
    /// Plant name.
    pub plant: &'static str,
    /// Experiment.
    pub scenario: String,
    /// `fopid` or `pid`.
    pub mode: &'static str,
    /// PSO seed.
    pub seed: u64,
    /// Its run directory, `DIR/runs/PLANT/SCENARIO/MODE/seedS/`.
    pub dir: PathBuf,
    /// The scenario file it tunes (`DIR/scenarios/SCENARIO_PLANT.toml`, the request's origin).
    pub scenario_file: PathBuf,
    /// The request ([`crate::tuning::tune`] into `dir`); `resume` is set when the directory
    /// holds a checkpoint at the time of [`prepare`].
    pub request: TuneRequest,
    /// A `summary.json` of the plan's budget is there: nothing to run.
    pub finished: bool,
}

/// A plan made ready to run: its scenario files written, Table 2 run, the report written.
#[derive(Debug, Clone)]
pub struct PreparedReproduction {
    /// The Table 2 runs, for [`report::write`].
    pub table2_runs: Vec<Table2Run>,
    /// Every tuning of the plan, in its order (plant, seed, experiment, mode).
    pub tunings: Vec<PlannedTuning>,
}

impl PreparedReproduction {
    /// Rewrites `reproduction.json` and `reproduction.md` from the finished runs.
    pub fn write_report(&self, plan: &ReproductionPlan) -> Result<(), ReproductionError> {
        report::write(plan, &self.table2_runs)
    }
}

/// Write the scenarios, run Table 2 and write the report; list every tuning of the plan (a
/// finished run of another budget is an error). [`reproduce`] runs the list here; a cluster
/// front end may run it elsewhere, each tuning into its directory, and call
/// [`PreparedReproduction::write_report`] as runs finish.
pub fn prepare(plan: &ReproductionPlan) -> Result<PreparedReproduction, ReproductionError> {
    plan.validate()?;
    let out = &plan.out;
    check_study(out, plan.study)?;
    let scen_dir = out.join("scenarios");
    std::fs::create_dir_all(&scen_dir).map_err(WriteError::at(&scen_dir))?;

    let mut files: BTreeMap<(usize, String), (PathBuf, Scenario)> = BTreeMap::new();
    let mut table2_runs = Vec::new();
    for (pi, &p) in plan.plants.iter().enumerate() {
        for e in &plan.experiments {
            let (text, scenario) = experiment_scenario(e, p, plan.study)?;
            let file = scen_dir.join(format!("{e}_{}.toml", plant_name(p)));
            write_atomic(&file, &text).map_err(WriteError::at(&file))?;
            table2_runs.push(table2(&scenario, e, p)?);
            files.insert((pi, e.clone()), (file, scenario));
        }
    }
    report::write(plan, &table2_runs)?;

    let mut tunings = Vec::new();
    for (pi, &p) in plan.plants.iter().enumerate() {
        let pn = plant_name(p);
        for seed in 0..plan.seeds {
            for e in &plan.experiments {
                for (mode, pid) in [("fopid", false), ("pid", true)] {
                    let dir = run_dir(out, pn, e, mode, seed);
                    let finished = dir.join("summary.json").exists();
                    if finished {
                        check_budget(&dir, plan.budget)?;
                    }
                    let (file, scenario) = &files[&(pi, e.clone())];
                    let request = TuneRequest {
                        particles: Some(plan.budget.particles),
                        iterations: Some(plan.budget.iterations),
                        seed: Some(seed),
                        threads: plan.threads,
                        integer_pid: pid,
                        resume: dir.join("checkpoint.json").exists(),
                        ..TuneRequest::new(scenario.clone(), file.display().to_string())
                    };
                    tunings.push(PlannedTuning {
                        plant: pn,
                        scenario: e.clone(),
                        mode,
                        seed,
                        dir,
                        scenario_file: file.clone(),
                        request,
                        finished,
                    });
                }
            }
        }
    }
    Ok(PreparedReproduction {
        table2_runs,
        tunings,
    })
}

/// [`prepare`]; then, unless `report_only`, run every tuning of the plan that has no result
/// yet (resuming killed ones), rewriting the report after each.
pub fn reproduce(
    plan: &ReproductionPlan,
    report_only: bool,
    observer: &mut dyn ReproductionObserver,
) -> Result<(), ReproductionError> {
    let prepared = prepare(plan)?;
    if report_only {
        return Ok(());
    }
    let total = prepared.tunings.len();
    let start = Instant::now();
    for (index, tuning) in prepared.tunings.iter().enumerate() {
        if tuning.finished {
            continue;
        }
        std::fs::create_dir_all(&tuning.dir).map_err(WriteError::at(&tuning.dir))?;
        let job = TuningJob {
            index: index + 1,
            total,
            plant: tuning.plant,
            scenario: tuning.scenario.clone(),
            mode: tuning.mode,
            seed: tuning.seed,
            elapsed: start.elapsed().as_secs_f64(),
        };
        let result = crate::tuning::tune(&tuning.request, &tuning.dir, observer.starting(&job));
        match result {
            Ok(outcome) => observer.finished(&job, &outcome),
            Err(err) => observer.failed(&job, &err),
        }
        prepared.write_report(plan)?;
    }
    prepared.write_report(plan)
}
