//! `fopid reproduce`: the paper's five experiments (§7: circular, linear, sinusoidal, bending,
//! square), on the paper's plant and in the rapier world, with
//! - the paper's Table 2 gains in the 1 ms sampled loop (they diverge: when and why);
//! - PSO-tuned FOPID and PSO-tuned integer PID (`--pid`: λ = μ = 1), the same budget
//!   (Table 1: 40 particles × 60 iterations) and the same seeds, N seeds each;
//! - the paper's reported ISE values (§7) beside them.
//!
//! ```text
//! fopid reproduce --out DIR [--seeds N] [--plants paper,rapier] [--scenarios a,b]
//!                 [--particles N] [--iterations N] [--threads N] [--limits [--robust]] [--report-only]
//!                 [--ray ADDRESS [--python PYTHON]]
//! ```
//! A thin front end of [`fopid_studies::reproduction::reproduce`] (see there for what it runs and
//! writes). With `--ray`, the same plan runs on a Ray cluster through the Python package's
//! `python -m fopid.ray reproduce` (one task per tuning), which writes the same report.
use std::path::PathBuf;
use std::process::Command;

use anyhow::{Context, bail};

use fopid_pso::{NoObserver, Observer};
use fopid_robot::scenario::PlantKind;
use fopid_studies::reproduction::{ReproductionObserver, ReproductionPlan, Study, TuningJob};
use fopid_studies::tuning::{Budget, TuneError, TuneOutcome};

/// Arguments of `fopid reproduce`.
#[derive(Debug, Clone, clap::Args)]
pub struct ReproduceArgs {
    /// Output directory (created if missing). An existing one is resumed.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Seeds per experiment, plant and mode (seeds 0 … N−1).
    #[arg(long, value_name = "N", default_value_t = 5)]
    pub seeds: u64,
    /// Plants, comma-separated (paper, rapier).
    #[arg(
        long,
        value_name = "LIST",
        default_value = "paper,rapier",
        value_delimiter = ','
    )]
    pub plants: Vec<String>,
    /// Experiments, comma-separated (default: all five).
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    pub scenarios: Vec<String>,
    /// Swarm size: particles per PSO iteration. Paper Table 1: 40.
    #[arg(long, value_name = "N", default_value_t = 40)]
    pub particles: usize,
    /// PSO iterations: swarm updates, each evaluating every particle. Paper Table 1: 60.
    #[arg(long, value_name = "N", default_value_t = 60)]
    pub iterations: usize,
    /// Worker threads (0 = one per core). They are per tuning.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// The study under realistic limits (docs/realism.md): every experiment with 24 V DC
    /// motors (the loops' outputs limited to ±24 V) and an effort-aware cost (ISE plus weighted
    /// ∫u² and ∫u̇²), FOPID and PID with the same budget, seeds and bounds; the report adds
    /// each run's stability margins and a Monte-Carlo spread in the rapier world. Use its own
    /// DIR.
    #[arg(long, conflicts_with = "ray")]
    pub limits: bool,
    /// With --limits: tune FOPID and PID under the same robustness specs of the sampled loops
    /// (PM ≥ 45°, Ms ≤ 1.4, no conditional stability; a candidate that violates one is
    /// rejected before its run). Use its own DIR.
    #[arg(long, requires = "limits")]
    pub robust: bool,
    /// Do not tune: only (re)write the report from the finished runs in DIR.
    #[arg(long, conflicts_with = "ray")]
    pub report_only: bool,
    /// Run the tunings on the Ray cluster at ADDRESS (host:port, or `auto`), one task per
    /// tuning, through `python -m fopid.ray reproduce`; DIR must be on a path every node sees.
    /// `--threads` is then the CPUs per task (0 = 1).
    #[arg(long, value_name = "ADDRESS")]
    pub ray: Option<String>,
    /// The Python with the fopid package and Ray installed (pip install 'fopid-…whl[ray]').
    #[arg(
        long,
        value_name = "PYTHON",
        default_value = "python3",
        requires = "ray"
    )]
    pub python: PathBuf,
}

/// `fopid reproduce --ray`: the plan of `args` through `python -m fopid.ray reproduce`.
fn run_on_ray(args: &ReproduceArgs, address: &str) -> anyhow::Result<()> {
    let python = &args.python;
    let probe = Command::new(python)
        .args(["-c", "import fopid.ray"])
        .output()
        .with_context(|| format!("--ray: cannot run the Python {}", python.display()))?;
    if !probe.status.success() {
        bail!(
            "--ray: {} cannot import fopid.ray: install the fopid wheel with Ray \
             (pip install 'fopid-…whl[ray]', see docs/distributed.md), or name another \
             Python with --python\n{}",
            python.display(),
            String::from_utf8_lossy(&probe.stderr).trim()
        );
    }
    let mut command = Command::new(python);
    command
        .args([
            "-m",
            "fopid.ray",
            "reproduce",
            "--address",
            address,
            "--out",
        ])
        .arg(&args.out)
        .args(["--seeds", &args.seeds.to_string()])
        .args(["--plants", &args.plants.join(",")])
        .args(["--particles", &args.particles.to_string()])
        .args(["--iterations", &args.iterations.to_string()])
        .args(["--threads", &args.threads.max(1).to_string()]);
    if !args.scenarios.is_empty() {
        command.args(["--experiments", &args.scenarios.join(",")]);
    }
    let status = command
        .status()
        .with_context(|| format!("--ray: cannot run {} -m fopid.ray", python.display()))?;
    if !status.success() {
        bail!("python -m fopid.ray reproduce failed ({status}); its messages are above");
    }
    Ok(())
}

fn parse_plant(s: &str) -> anyhow::Result<PlantKind> {
    match s.trim() {
        "paper" => Ok(PlantKind::Paper),
        "rapier" => Ok(PlantKind::Rapier),
        other => bail!("--plants: unknown plant {other:?} (the plants are paper, rapier)"),
    }
}

/// Prints one line per tuning; counts the tunings that could not write their files.
struct Printer {
    observer: NoObserver,
    unwritten: usize,
}

/// Whether a tuning failed writing its files (its checkpoint, convergence history, gains or
/// summary; a full disk, say), not for the tuning problem itself (every evaluation failed).
fn failed_writing(error: &TuneError) -> bool {
    matches!(
        error,
        TuneError::Io(_)
            | TuneError::Pso {
                source: fopid_pso::PsoError::Observer { .. },
                ..
            }
    )
}

impl ReproductionObserver for Printer {
    fn starting(&mut self, job: &TuningJob) -> &mut dyn Observer {
        println!(
            "[{}/{}] {} {} {} seed {} ({:.0} s so far)",
            job.index, job.total, job.plant, job.scenario, job.mode, job.seed, job.elapsed
        );
        &mut self.observer
    }
    fn finished(&mut self, _job: &TuningJob, outcome: &TuneOutcome) {
        let s = &outcome.summary;
        println!(
            "{}: best cost = {:.6e} (ISE_v = {:.6e}, ISE_theta = {:.6e}) after {} evaluations in \
             {:.2} s",
            s.scenario,
            s.best_cost.0,
            s.ise_terms.ise_v,
            s.ise_terms.ise_theta,
            s.evaluations,
            s.wall_seconds
        );
    }
    fn failed(&mut self, job: &TuningJob, error: &TuneError) {
        self.unwritten += usize::from(failed_writing(error));
        eprintln!(
            "tuning {} {} {} seed {} failed: {error}",
            job.plant, job.scenario, job.mode, job.seed
        );
    }
}

/// Run `fopid reproduce`.
pub fn run(args: ReproduceArgs) -> anyhow::Result<()> {
    if let Some(address) = &args.ray {
        return run_on_ray(&args, address);
    }
    let plants: Vec<PlantKind> = args
        .plants
        .iter()
        .map(|p| parse_plant(p))
        .collect::<anyhow::Result<_>>()?;
    let experiments: Vec<String> = if args.scenarios.is_empty() {
        fopid_studies::reproduction::EXPERIMENTS
            .iter()
            .map(|s| s.to_string())
            .collect()
    } else {
        args.scenarios.clone()
    };
    let command = std::env::args()
        .map(|a| if a.contains(' ') { format!("{a:?}") } else { a })
        .collect::<Vec<_>>()
        .join(" ");
    let plan = ReproductionPlan {
        out: args.out.clone(),
        seeds: args.seeds,
        plants,
        experiments,
        budget: Budget {
            particles: args.particles,
            iterations: args.iterations,
        },
        threads: args.threads,
        command,
        study: match (args.limits, args.robust) {
            (false, _) => Study::Paper,
            (true, false) => Study::Limits,
            (true, true) => Study::RobustLimits,
        },
    };
    let mut printer = Printer {
        observer: NoObserver,
        unwritten: 0,
    };
    fopid_studies::reproduction::reproduce(&plan, args.report_only, &mut printer)?;
    println!("report: {}", args.out.join("reproduction.md").display());
    if printer.unwritten > 0 {
        bail!(
            "{} tuning(s) could not write their files (the errors above) and are unfinished; \
             the report holds the finished runs. Make room and rerun the same command: it \
             resumes them",
            printer.unwritten
        );
    }
    Ok(())
}
