//! `fopid plot`: (re-)render the SVG plots of a results directory ([`fopid_cosim::plot`]).
//!
//! ```text
//! fopid plot --dir DIR [--scenario NAME|FILE] [--convergence FILE]
//! ```
//! Reads `DIR/trajectory.csv` (of `fopid simulate` or the main job) and, if present, a
//! `convergence.csv` (default: `DIR/convergence.csv`, else `DIR/tune/convergence.csv`).
//! The scenario (for obstacles, walls, start, goal) is `--scenario`, else `DIR/scenario.toml`,
//! else the name recorded in `DIR/summary.json`.
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use fopid_cosim::plot::{Scene, plot_run};
use fopid_robot::scenario::Scenario;

/// Arguments of `fopid plot`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// The directory holding trajectory.csv; the SVG files are written next to it.
    #[arg(long, value_name = "DIR")]
    pub dir: PathBuf,
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file. The scenario
    /// of the run; default: DIR/scenario.toml, else summary.json's scenario.
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    /// A convergence.csv of `fopid tune` (default: DIR/convergence.csv or
    /// DIR/tune/convergence.csv when present).
    #[arg(long, value_name = "FILE")]
    pub convergence: Option<PathBuf>,
}

/// The scenario of a results directory (see the module docs).
pub fn scenario_of(dir: &Path, given: Option<&str>) -> anyhow::Result<Scenario> {
    if let Some(s) = given {
        return Ok(Scenario::load(s)?);
    }
    let file = dir.join(fopid_cosim::simulation::SCENARIO_FILE);
    if file.exists() {
        return Ok(Scenario::load(&file.display().to_string())?);
    }
    let summary = dir.join("summary.json");
    let text = std::fs::read_to_string(&summary).with_context(|| {
        format!(
            "no --scenario given, no {} and no readable {}",
            file.display(),
            summary.display()
        )
    })?;
    let json: serde_json::Value = serde_json::from_str(&text)
        .with_context(|| format!("{} is not JSON", summary.display()))?;
    let Some(name) = json.get("scenario").and_then(|v| v.as_str()) else {
        bail!(
            "{} has no \"scenario\" name; pass --scenario",
            summary.display()
        );
    };
    let mut scenario = Scenario::load(name)
        .with_context(|| format!("scenario {name:?} named in {}", summary.display()))?;
    if let Some(plant) = json.get("plant") {
        scenario.plant = serde_json::from_value(plant.clone())
            .with_context(|| format!("\"plant\" in {}", summary.display()))?;
    }
    Ok(scenario)
}

/// Run `fopid plot`.
pub fn run(args: PlotArgs) -> anyhow::Result<()> {
    if !args.dir.is_dir() {
        bail!("--dir {}: no such directory", args.dir.display());
    }
    let scenario = scenario_of(&args.dir, args.scenario.as_deref())?;
    let convergence = args.convergence.clone().or_else(|| {
        [
            args.dir.join("convergence.csv"),
            args.dir.join("tune").join("convergence.csv"),
        ]
        .into_iter()
        .find(|p| p.exists())
    });
    if let Some(c) = &args.convergence
        && !c.exists()
    {
        bail!("--convergence {}: no such file", c.display());
    }
    let written = plot_run(
        &args.dir,
        &Scene::from_scenario(&scenario),
        convergence.as_deref(),
    )
    .with_context(|| format!("plotting {}", args.dir.display()))?;
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}
