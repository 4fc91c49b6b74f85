//! `fopid tune`: tune the ten FOPID gains of a scenario by PSO (paper §5, Table 1, eq. 24–28).
//!
//! ```text
//! fopid tune --scenario NAME|FILE [--plant paper|rapier] [--particles N] [--iterations N]
//!            [--seed SEED] [--threads N] [--pid] [--no-prune] [--resume] [--method METHOD]
//!            [--gains FILE] --out DIR
//! ```
//!
//! A thin front end of [`fopid_studies::tuning::tune`], which writes into `DIR`:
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
//!   iterations, the methods of both loops and where they came from (`methods`), the
//!   best run's `outcome` (the cost's terms, goal reached and when, minimum clearance,
//!   collisions, max |u|).
//!
//! Before it starts it prints on stderr the cost it minimises (name, weights, constraints),
//! the budget (particles × iterations = evaluations, threads) and an estimate of the run time
//! from one timed full evaluation of the scenario's own gains
//! ([`fopid_studies::tuning::estimate`]); while it runs, a progress bar with an ETA measured on
//! the iterations done, or, when stderr is not a terminal (a file, a pipe, CI), a plain line
//! every tenth of the iterations.
//!
//! At the end it prints the best cost with its terms named, the best run's outcome, the
//! methods (and why a scenario's method was replaced) and the failed evaluations by reason.
//!
//! The cost, the method and the scenario's `[pso]` table: [`fopid_studies::tuning`]. Command-line flags
//! override `particles`, `iterations`, `seed` and `method`.
use std::io::IsTerminal;
use std::path::PathBuf;
use std::time::Instant;

use anyhow::Context;
use fopid_fmu::core::Method;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use fopid_pso::{Observer, ObserverError, Progress};
use fopid_studies::tuning::estimate::{Plan, cost_description, human_duration};
use fopid_studies::tuning::{TuneOutcome, TuneRequest};

/// Arguments of `fopid tune`.
#[derive(Debug, Clone, clap::Args)]
pub struct TuneArgs {
    /// The scenario and the plant of every evaluation.
    #[command(flatten)]
    pub scenario: super::ScenarioArgs,
    /// Swarm size: particles per PSO iteration. Default: the scenario's `[pso] particles`,
    /// else 80 (paper Table 1: 40).
    #[arg(long, value_name = "N")]
    pub particles: Option<usize>,
    /// PSO iterations: swarm updates, each evaluating every particle. Default: the scenario's
    /// `[pso] iterations`, else 30 (paper Table 1: 60).
    #[arg(long, value_name = "N")]
    pub iterations: Option<usize>,
    /// Seed of the random streams. Here: the swarm's per-particle streams. Default: the
    /// scenario's `[pso] seed`, else 0.
    #[arg(long, value_name = "SEED")]
    pub seed: Option<u64>,
    /// Worker threads (0 = one per core). They share the evaluations; they do not change the
    /// result.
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
    /// 4 / fast-gl, or any FMU `method` code (default: `[pso] method`, else each loop's
    /// `method` in the scenario, else 4 = fast GL).
    #[arg(long, value_name = "METHOD", value_parser = parse_method)]
    pub method: Option<Method>,
    /// A gains TOML file ([velocity] / [azimuth] tables, e.g. a tune's gains.toml). The
    /// swarm's first particle starts at its ten gains, clamped into the search box with a
    /// warning. A resume must be given the same file.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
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

impl TuneArgs {
    /// The library request these arguments describe.
    pub fn request(&self) -> anyhow::Result<TuneRequest> {
        let scenario = self.scenario.load()?;
        super::warn_about(&scenario, false);
        let start = self
            .gains
            .as_deref()
            .map(fopid_robot::gains::GainsFile::load)
            .transpose()?;
        Ok(TuneRequest {
            start,
            particles: self.particles,
            iterations: self.iterations,
            seed: self.seed,
            threads: self.threads,
            integer_pid: self.pid,
            prune: !self.no_prune,
            resume: self.resume,
            method: self.method,
            ..TuneRequest::new(scenario, self.scenario.name.clone())
        })
    }
}

/// The progress after every iteration: a bar on a terminal, else (stderr redirected to a file
/// or a pipe, where indicatif draws nothing) a plain line every tenth of the run; and an info
/// log line. The ETA is measured on this invocation's iterations, before the first one the
/// up-front estimate.
struct ProgressObserver {
    bar: Option<ProgressBar>,
    label: String,
    start: Instant,
    /// Evaluations and iterations before this invocation's first iteration (known at its
    /// end: the count then, less one swarm).
    at_start: Option<(u64, usize)>,
    /// A plain line every this many iterations (and at the last).
    every: usize,
}

impl Observer for ProgressObserver {
    fn on_iteration(&mut self, p: &Progress<'_>) -> Result<(), ObserverError> {
        let c = &p.state.counters;
        let it = p.record.iteration;
        let elapsed = self.start.elapsed().as_secs_f64();
        let (evals_before, iters_before) = *self.at_start.get_or_insert_with(|| {
            // The run's length is known once it runs (a resumed run may start part-way).
            if let Some(bar) = &self.bar {
                bar.set_length(p.iterations as u64);
            }
            (
                c.evaluations.saturating_sub(p.config.particles as u64),
                it.saturating_sub(1),
            )
        });
        let done_here = (it - iters_before).max(1) as f64;
        let eta = elapsed / done_here * p.iterations.saturating_sub(it) as f64;
        let rate = (c.evaluations - evals_before) as f64 / elapsed.max(1e-9);
        let pruned = c.pruned as f64 / (c.evaluations.max(1)) as f64;
        let message = format!(
            "best {:.4e} | {rate:.0} eval/s | pruned {:.0} % | ETA {}",
            p.record.best_cost,
            100.0 * pruned,
            human_duration(eta)
        );
        match &self.bar {
            Some(bar) => {
                bar.set_position(it as u64);
                bar.set_message(message.clone());
            }
            None if it.is_multiple_of(self.every) || it == p.iterations => eprintln!(
                "{}: iteration {it}/{} ({:.0} %), {} of {} evaluations, best {:.4e}, {} \
                 elapsed, ETA {}",
                self.label,
                p.iterations,
                100.0 * it as f64 / p.iterations.max(1) as f64,
                c.evaluations,
                p.iterations * p.config.particles,
                p.record.best_cost,
                human_duration(elapsed),
                human_duration(eta)
            ),
            None => {}
        }
        log::info!(
            "iteration {it}/{}: {message} | {} failed",
            p.iterations,
            c.failed
        );
        Ok(())
    }
}

/// The lines printed before a tuning starts (on stderr): the cost, the budget and the run
/// time estimated from one timed evaluation ([`Plan`]); returns that estimate, s, and the
/// number of iterations.
fn print_plan(request: &TuneRequest, label: &str) -> anyhow::Result<(Option<f64>, usize)> {
    let setup = fopid_studies::tuning::setup(request)?;
    let threads = match request.threads {
        0 => rayon::current_num_threads(),
        n => n,
    };
    eprintln!("{label}: cost {}", cost_description(&setup.cost));
    let c = &setup.config;
    eprintln!(
        "{label}: budget {} particles × {} iterations = {} evaluations on {threads} thread(s)",
        c.particles,
        c.iterations,
        c.particles * c.iterations
    );
    let estimate = match Plan::new(&setup, threads) {
        Ok(plan) => {
            let total = plan.estimated_seconds();
            eprintln!(
                "{label}: one full evaluation (the scenario's own gains) took {}: at most \
                 about {} in all (exact pruning and diverging runs end many evaluations early)",
                human_duration(plan.one_evaluation_seconds),
                human_duration(total)
            );
            Some(total)
        }
        Err(e) => {
            eprintln!("{label}: no estimate of the run time (the scenario's own gains fail: {e})");
            None
        }
    };
    Ok((estimate, c.iterations))
}

/// Run the tuning of `request` into `out`: its plan ([`print_plan`]), then the progress on
/// stderr (a bar on a terminal, plain lines otherwise).
pub fn tune_with_progress(
    request: &TuneRequest,
    out: &std::path::Path,
) -> anyhow::Result<TuneOutcome> {
    let label = format!("tune {}", request.scenario.name);
    let (estimate, iterations) = print_plan(request, &label)?;
    let bar = std::io::stderr().is_terminal().then(|| {
        let bar = ProgressBar::with_draw_target(None, ProgressDrawTarget::stderr());
        bar.set_style(
            ProgressStyle::with_template("{prefix} [{bar:30}] it {pos}/{len} | {msg} | {elapsed}")
                .expect("the template is valid")
                .progress_chars("=> "),
        );
        bar.set_prefix(label.clone());
        if let Some(total) = estimate {
            bar.set_message(format!("ETA ≤ {}", human_duration(total)));
        }
        bar
    });
    let mut observer = ProgressObserver {
        bar: bar.clone(),
        label,
        start: Instant::now(),
        at_start: None,
        every: iterations.div_ceil(10).max(1),
    };
    let outcome = fopid_studies::tuning::tune(request, out, &mut observer);
    if let Some(bar) = bar {
        bar.finish_and_clear();
    }
    Ok(outcome?)
}

/// Run `fopid tune`.
pub fn run(args: TuneArgs) -> anyhow::Result<()> {
    let request = args.request()?;
    let outcome = tune_with_progress(&request, &args.out)
        .with_context(|| format!("tuning into {}", args.out.display()))?;
    let s = &outcome.summary;
    println!(
        "{}: best cost = {} after {} evaluations ({} pruned, {} failed) in {:.2} s on {} \
         threads; gains in {}",
        s.scenario,
        s.outcome.cost_text,
        s.evaluations,
        s.pruned_evaluations,
        s.failed_evaluations,
        s.wall_seconds,
        s.threads,
        outcome.gains_path().display()
    );
    println!("  best run: {}", s.outcome.text());
    let (v, a) = (&s.methods.velocity, &s.methods.azimuth);
    println!(
        "  methods: velocity {} ({}), azimuth {} ({})",
        v.code, v.name, a.code, a.name
    );
    for note in &s.methods.notes {
        println!("  note: {note}");
    }
    if !s.failures.is_empty() {
        println!(
            "  failed evaluations: {}",
            fopid_studies::tuning::outcome::failure_reasons(&s.failures)
        );
    }
    Ok(())
}
