//! `fopid view DIR`: write `DIR/replay.html` for an existing results directory
//! ([`fopid_cosim::replay`]), the page `fopid simulate` and the main job write by default.
//!
//! ```text
//! fopid view DIR [--scenario NAME|FILE]
//! ```
//! Reads `DIR/trajectory.csv` (or `trajectory.arrow`), `DIR/navigation.json` and
//! `DIR/summary.json` if present; the scenario is found as `fopid plot` finds it:
//! `--scenario`, else `DIR/scenario.toml`, else the name recorded in `DIR/summary.json`.
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use fopid_cosim::replay::{ReplaySummary, write_replay};
use fopid_robot::scenario::Scenario;

/// Arguments of `fopid view`.
#[derive(Debug, Clone, clap::Args)]
pub struct ViewArgs {
    /// The results directory of `fopid simulate --out DIR` (or of the main job): writes
    /// DIR/replay.html, one self-contained page that plays the run (open it from disk).
    #[arg(value_name = "DIR")]
    pub dir: PathBuf,
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file. The scenario
    /// of the run; default: DIR/scenario.toml, else summary.json's scenario.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
}

/// Write `dir/replay.html` for the run of `scenario`, with the directory named in the error.
pub fn write_page(dir: &Path, scenario: &Scenario) -> anyhow::Result<ReplaySummary> {
    write_replay(dir, scenario)
        .with_context(|| format!("writing the replay page of {}", dir.display()))
}

/// Print where the page is and what it holds.
pub fn print_page(page: &ReplaySummary) {
    println!(
        "{} ({:.1} MB, {} of {} rows)",
        page.path.display(),
        page.bytes as f64 / 1e6,
        page.rows,
        page.source_rows
    );
}

/// Run `fopid view`.
pub fn run(args: ViewArgs) -> anyhow::Result<()> {
    let dir = &args.dir;
    if !dir.is_dir() {
        bail!("{}: no such directory", dir.display());
    }
    let scenario = super::plot::scenario_of(dir, args.scenario.as_deref())?;
    print_page(&write_page(dir, &scenario)?);
    Ok(())
}
