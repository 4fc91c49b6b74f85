//! `fopid robustness`: how robust a gain set is ([`fopid_studies::loop_robustness`]).
//!
//! ```text
//! fopid robustness --scenario NAME|FILE [--gains FILE] [--draws 20] [--spread 0.2]
//!                  [--seed 0] [--threads N] --out DIR
//! ```
//! Computes the two loops' gain and phase margins and sensitivity peak Ms on the paper's
//! linear plant (with the scenario's `[robot.motor]`), then runs the scenario in the rapier
//! world with the robot's M, Iv, Iw, c, μ (and motor R, k_t) each scaled by a factor drawn from
//! [1 − spread, 1 + spread]. Writes `robustness.json`, `robustness.md` (the table),
//! `draws.csv`, `robustness.svg`, per loop a Bode diagram and a Nyquist plot of the sampled
//! loop response (`bode_velocity.svg`, `bode_azimuth.svg`, `nyquist_velocity.svg`,
//! `nyquist_azimuth.svg`) and `frequency_response.csv` into `--out` and prints the table.
use std::path::PathBuf;

use anyhow::Context;

/// Arguments of `fopid robustness`.
#[derive(Debug, clap::Args)]
pub struct RobustnessArgs {
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: String,
    /// A gains TOML file ([velocity] / [azimuth] tables, e.g. a tune's gains.toml). Laid over
    /// the scenario's controllers.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Number of Monte-Carlo draws.
    #[arg(long, value_name = "N", default_value_t = 20)]
    pub draws: usize,
    /// Relative half-width of each parameter's range (0.2: ±20 %).
    #[arg(long, value_name = "FRACTION", default_value_t = 0.2)]
    pub spread: f64,
    /// Seed of the random streams. Here: the draws' (draw i is the same whatever --draws and
    /// --threads).
    #[arg(long, value_name = "SEED", default_value_t = 0)]
    pub seed: u64,
    /// Worker threads (0 = one per core). They share the draws.
    #[arg(long, value_name = "N", default_value_t = 0)]
    pub threads: usize,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Run `fopid robustness`.
pub fn run(args: RobustnessArgs) -> anyhow::Result<()> {
    let scenario = super::with_gains_file(
        fopid_robot::scenario::Scenario::load(&args.scenario)?,
        &args.gains,
    )?;
    super::warn_about(&scenario, true);
    let name = scenario.name.clone();
    let resolved = scenario
        .resolve(&args.scenario)
        .with_context(|| format!("scenario {name}"))?;
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(args.threads)
        .build()
        .context("starting the worker threads")?;
    let report = pool
        .install(|| {
            fopid_studies::loop_robustness::study(&resolved, args.draws, args.spread, args.seed)
        })
        .with_context(|| format!("robustness study of {name}"))?;
    std::fs::create_dir_all(&args.out)
        .with_context(|| format!("creating {}", args.out.display()))?;
    report
        .write(&args.out)
        .with_context(|| format!("writing into {}", args.out.display()))?;
    print!("{}", report.table());
    use fopid_studies::loop_robustness as study;
    let files: Vec<String> = [
        study::REPORT_JSON,
        study::REPORT_MD,
        study::DRAWS_CSV,
        study::PLOT_SVG,
    ]
    .map(str::to_owned)
    .into_iter()
    .chain(study::frequency_files())
    .collect();
    println!("wrote {} into {}", files.join(", "), args.out.display());
    Ok(())
}
