//! `fopid plot`: (re-)render the plots of a results directory ([`fopid_cosim::plot`]).
//!
//! ```text
//! fopid plot --dir DIR [--scenario NAME|FILE] [--convergence FILE] [--out DIR]
//!            [--format svg|png] [--size WIDTHxHEIGHT]
//! ```
//! Reads `DIR/trajectory.csv` (of `fopid simulate` or the main job) and, if present, a
//! `convergence.csv` (default: `DIR/convergence.csv`, else `DIR/tune/convergence.csv`).
//! The scenario (for obstacles, walls, start, goal, chassis, motor) is `--scenario`, else
//! `DIR/scenario.toml`, else the name recorded in `DIR/summary.json`. The plots go to
//! `--out` (default: DIR) as SVG or PNG (rasterised in Rust by resvg) of `--size` pixels
//! (default 960x720).
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use fopid_cosim::plot::{ImageFormat, PlotOptions, SIZE, Scene, parse_size, plot_run_with};
use fopid_robot::scenario::Scenario;

/// Arguments of `fopid plot`.
#[derive(Debug, Clone, clap::Args)]
pub struct PlotArgs {
    /// The results directory holding trajectory.csv. The plots are written into it unless
    /// --out is given.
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
    /// Output directory (created if missing). Default: the results directory of --dir.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// File format of the output. svg: xy.svg, errors.svg, ...; png: the same pictures as
    /// xy.png, errors.png, ..., rasterised in Rust (resvg; text needs an installed font).
    #[arg(long, value_enum, default_value_t = PlotFormat::Svg)]
    pub format: PlotFormat,
    /// Picture size in pixels, as WIDTHxHEIGHT (e.g. 1280x960; each side 200 to 10000).
    /// Default: 960x720.
    #[arg(long, value_name = "SIZE", value_parser = parse_size)]
    pub size: Option<(u32, u32)>,
}

/// `--format` of `fopid plot`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum PlotFormat {
    /// SVG files.
    Svg,
    /// PNG files.
    Png,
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
        bail!(
            "--dir {}: no such directory: {}",
            args.dir.display(),
            args.dir.display()
        );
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
    let options = PlotOptions {
        out: args.out.clone(),
        format: match args.format {
            PlotFormat::Svg => ImageFormat::Svg,
            PlotFormat::Png => ImageFormat::Png,
        },
        size: args.size.unwrap_or(SIZE),
    };
    let written = plot_run_with(
        &args.dir,
        &Scene::from_scenario(&scenario),
        convergence.as_deref(),
        &options,
    )
    .with_context(|| format!("plotting {}", args.dir.display()))?;
    for p in written {
        println!("{}", p.display());
    }
    Ok(())
}
