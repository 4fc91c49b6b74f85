//! `fopid export`: a results directory in another format ([`fopid_cosim::mcap_export`]).
//!
//! ```text
//! fopid export --mcap DIR [--scenario NAME|FILE]
//! ```
//! Reads `DIR/trajectory.csv` (or `trajectory.arrow`) and `DIR/navigation.json` of `fopid
//! simulate --out DIR` and writes `DIR/run.mcap`. The scenario (obstacles, walls, chassis,
//! sensors) is found as `fopid plot` finds it: `--scenario`, else `DIR/scenario.toml`, else the
//! name recorded in `DIR/summary.json`.
use std::path::PathBuf;

use anyhow::{Context, bail};

use fopid_cosim::mcap_export::{MCAP_FILE, RunRecord, write_mcap};

/// Arguments of `fopid export`.
#[derive(Debug, Clone, clap::Args)]
pub struct ExportArgs {
    /// Write DIR/run.mcap from the results directory DIR of `fopid simulate --out DIR`: the
    /// robot's pose, the world, range scans, plans, the map and every trajectory signal, for
    /// Foxglove Studio.
    #[arg(long, value_name = "DIR")]
    pub mcap: PathBuf,
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file. The scenario
    /// of the run; default: DIR/scenario.toml, else summary.json's scenario.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
}

/// Run `fopid export`.
pub fn run(args: ExportArgs) -> anyhow::Result<()> {
    let dir = &args.mcap;
    if !dir.is_dir() {
        bail!("--mcap {}: no such directory", dir.display());
    }
    let record = RunRecord::read(dir)?;
    let scenario = super::plot::scenario_of(dir, args.scenario.as_deref())?;
    let summary = write_mcap(&record, &scenario, &dir.join(MCAP_FILE))
        .with_context(|| format!("exporting {}", dir.display()))?;
    println!("{}", summary.path.display());
    for (topic, n) in &summary.messages {
        println!("  {topic}: {n} messages");
    }
    Ok(())
}
