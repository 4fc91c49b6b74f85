//! `fopid simulate --ssp FILE [--coupling gauss-seidel|jacobi]` runs an SSP 1.0 system of FMUs
//! with [`fopid_ssp::simulate_ssp`] instead (`signals.csv`, `summary.json`).
//!
//! `fopid simulate`: one closed-loop run of a scenario through [`fopid_cosim::simulation::simulate`],
//! which writes `trajectory.csv` (or `trajectory.arrow` with `--format arrow`), `summary.json`
//! and `scenario.toml` (the scenario as run: gains file and `--plant` applied) into `--out`,
//! each atomically, and `replay.html` ([`fopid_cosim::replay`], the page that plays the run;
//! not with `--no-replay`).
//!
//! The trajectory's columns are those of [`fopid_cosim::trajectory`] (with range columns for a plant
//! with range sensors: the rapier world with `[world.sensors] count > 0`), a row every
//! `--output-interval` (default [`fopid_cosim::simulation::DEFAULT_OUTPUT_INTERVAL`]).
//! `summary.json` has `collisions` (collision-start events; null for the paper's plant, which
//! has no obstacles), `passive_collisions` (only in a world with moving obstacles: how many of
//! them a mover began while the robot stood still), `first_collision`, `min_clearance` (m;
//! null without obstacles) and `goal_reached` (null when the scenario has no goal) with the
//! `goal` details.
use std::path::{Path, PathBuf};

use anyhow::{Context, bail};

use fopid_cosim::master::{Controllers, Stop};
use fopid_cosim::simulation::{SimulationOutcome, SimulationRequest, record_every, simulate};
use fopid_importer::Fmu;
use fopid_robot::scenario::{PlantKind, ResolvedScenario};
use fopid_ssp::Coupling;

use super::choices::{CouplingChoice, PlantChoice, TrajectoryFormatChoice};

/// Arguments of `fopid simulate`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what_to_run").required(true).args(["scenario", "ssp"])))]
pub struct SimulateArgs {
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file. Required
    /// unless --ssp is given.
    #[arg(long = "scenario", value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    /// The plant closing the loop (overrides the scenario's `plant`).
    #[arg(long, value_enum, conflicts_with = "ssp")]
    pub plant: Option<PlantChoice>,
    /// Run this SSP 1.0 archive (a system of FMUs, e.g. from `fopid ssp`) with our master
    /// instead of a scenario.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["gains", "fmu", "in_process"])]
    pub ssp: Option<PathBuf>,
    /// How the FMUs exchange values within a step: gauss-seidel (feedthrough acts within the
    /// step: the native master) or jacobi (libcosim's: every FMU steps on the previous step's
    /// outputs). With --scenario, jacobi runs the scenario's loop as FMUs alone (`fopid ssp`,
    /// written into --out) through the SSP master, with the rapier plant.
    #[arg(long, value_enum, default_value_t = CouplingChoice::GaussSeidel)]
    pub coupling: CouplingChoice,
    /// The SSP's communication step, s (default: its OSP baseStepSize annotation).
    #[arg(long, value_name = "SECONDS", requires = "ssp")]
    pub step: Option<f64>,
    /// A gains TOML file ([velocity] / [azimuth] tables, e.g. a tune's gains.toml). Its FMU
    /// variables are laid over the scenario's controller parameters.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Use this FMU instead of packaging ours.
    #[arg(long, value_name = "FILE", conflicts_with = "in_process")]
    pub fmu: Option<PathBuf>,
    /// Use the controller core in-process (no FMU, no FFI).
    #[arg(long)]
    pub in_process: bool,
    /// Write a trajectory row every S seconds, a multiple of the communication step (default:
    /// 0.01 s rounded down to whole steps, at least one step; give the communication step for
    /// every step). The summary's ISE sums every step whatever the interval.
    #[arg(long, value_name = "SECONDS")]
    pub output_interval: Option<f64>,
    /// File format of the output. csv: trajectory.csv; arrow: trajectory.arrow (the Arrow
    /// IPC file format that pyarrow, polars and pandas read; for long runs).
    #[arg(long, value_enum, default_value_t = TrajectoryFormatChoice::Csv)]
    pub format: TrajectoryFormatChoice,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Do not write DIR/replay.html (the page that plays the run; `fopid view DIR` writes it
    /// later).
    #[arg(long)]
    pub no_replay: bool,
}

/// Steps between trajectory rows for `--output-interval` ([`record_every`]).
pub fn decimation(interval: Option<f64>, h: f64) -> anyhow::Result<u64> {
    record_every(interval, h).with_context(|| match interval {
        Some(s) => format!("--output-interval {s}"),
        None => "the default output interval".to_string(),
    })
}

/// The controllers for this invocation: in-process, the given FMU, or ours packaged into
/// `out`.
fn controllers(args: &SimulateArgs, out: &Path) -> anyhow::Result<(Controllers, String)> {
    if args.in_process {
        return Ok((Controllers::InProcess, "in-process".into()));
    }
    let path = match &args.fmu {
        Some(p) => p.clone(),
        None => fopid_ssp::package::package_fmu(out)
            .with_context(|| format!("packaging FopidController.fmu into {}", out.display()))?,
    };
    let fmu = Fmu::open(&path).with_context(|| format!("opening FMU {}", path.display()))?;
    let logging_on = log::log_enabled!(target: "fmu", log::Level::Debug);
    Ok((
        Controllers::Fmu { fmu, logging_on },
        format!("fmu:{}", path.display()),
    ))
}

/// Load the scenario, lay the gains file over it and resolve it.
pub fn load(args: &SimulateArgs) -> anyhow::Result<ResolvedScenario> {
    let scenario_args = super::ScenarioArgs {
        name: args
            .scenario
            .clone()
            .context("give --scenario NAME (or --ssp FILE)")?,
        plant: args.plant,
    };
    let scenario = super::with_gains_file(scenario_args.load()?, &args.gains)?;
    if scenario.plant == PlantKind::Paper
        && scenario
            .world
            .as_ref()
            .is_some_and(|w| !w.obstacles.is_empty())
    {
        log::warn!(
            "scenario {}: the paper plant has no obstacles or range sensors; its [world] is \
             ignored (use --plant rapier)",
            scenario.name
        );
    }
    super::warn_about(&scenario, true);
    let resolved = scenario.resolve(&scenario_args.name);
    match &args.gains {
        Some(path) => resolved.with_context(|| format!("with gains file {}", path.display())),
        None => Ok(resolved?),
    }
}

/// Run `fopid simulate`.
pub fn run(args: SimulateArgs) -> anyhow::Result<()> {
    if let Some(ssp) = &args.ssp {
        return run_ssp(ssp, &args);
    }
    let resolved = load(&args)?;
    if Coupling::from(args.coupling) == Coupling::Jacobi {
        if resolved.scenario.plant == PlantKind::Paper {
            bail!(
                "--coupling jacobi runs the loop of FMUs, whose plant is the rapier world \
                 (RobotWorld.fmu); the paper's model is not an FMU: add --plant rapier"
            );
        }
        if args.in_process || args.fmu.is_some() {
            bail!("--coupling jacobi runs our own FMUs: drop --in-process / --fmu");
        }
        let ssp = fopid_ssp::robot_loop::write_robot_loop_ssp(&args.out, &resolved)
            .with_context(|| format!("writing the loop's SSP into {}", args.out.display()))?;
        println!("{}", ssp.display());
        return run_ssp(&ssp, &args);
    }
    let every = decimation(args.output_interval, resolved.scenario.communication_step)?;
    let out = &args.out;
    std::fs::create_dir_all(out)
        .with_context(|| format!("creating output directory {}", out.display()))?;
    let (controllers, backend) = controllers(&args, out)?;
    let outcome = simulate(
        &SimulationRequest {
            resolved: &resolved,
            controllers: &controllers,
            controllers_label: backend.clone(),
            record_every: every,
            format: args.format.into(),
            write_scenario: true,
        },
        out,
    )?;
    print_outcome(&outcome);
    if !args.no_replay {
        let trajectory =
            out.join(fopid_cosim::trajectory::TrajectoryFormat::from(args.format).file_name());
        match fopid_cosim::trajectory::check_size(&trajectory) {
            Ok(()) => super::view::print_page(&super::view::write_page(out, &resolved.scenario)?),
            Err(e) => println!("replay.html not written: {e}"),
        }
    }
    Ok(())
}

/// The minimum clearance as the summaries print it: `minimum clearance 0.142 m`, or, in a
/// world without obstacles or walls (the clearance is then infinite), `no obstacles or walls`.
pub fn clearance_text(min_clearance: f64) -> String {
    if min_clearance.is_finite() {
        format!("minimum clearance {min_clearance:.3} m")
    } else {
        "no obstacles or walls (no clearance to measure)".to_string()
    }
}

/// Print what a run did: collisions, the goal verdict, the ISE (or the divergence).
pub fn print_outcome(outcome: &SimulationOutcome) {
    let (summary, wall_seconds) = (&outcome.run, outcome.summary.wall_seconds);
    let name = &outcome.summary.scenario;
    let backend = &outcome.summary.controllers;
    if let Some(c) = &summary.contacts {
        println!(
            "{}: {} collision(s){}{}, {}",
            name,
            c.collisions,
            c.passive_collisions
                .map(|p| format!(" ({p} passive)"))
                .unwrap_or_default(),
            c.first_collision
                .as_ref()
                .map(|(t, name)| format!(" (first: {name} at t = {t} s)"))
                .unwrap_or_default(),
            clearance_text(c.min_clearance)
        );
    }
    if let Some(g) = &summary.goal {
        match &g.reason {
            None => println!(
                "{}: goal ({}, {}) reached: final distance {:.4} m (within {} m from t = {} s on)",
                name,
                g.position[0],
                g.position[1],
                g.distance,
                g.tolerance,
                g.reached_at.unwrap_or(f64::NAN)
            ),
            Some(reason) => eprintln!("{}: {reason}", name),
        }
    }
    if let Some(n) = &summary.navigation {
        println!(
            "{}: navigation on the {} map: planned {:.2} m, travelled {:.2} m, {} replan(s), {} \
             recover(ies){}",
            name,
            n.map,
            n.planned_length,
            n.travelled_length,
            n.replans,
            n.recoveries,
            n.explored_area
                .map(|a| format!(", explored {a:.1} m²"))
                .unwrap_or_default()
        );
    }
    if let Stop::Unreachable { time, reason } = &summary.stop {
        eprintln!("{name}: goal unreachable, found at t = {time} s: {reason}");
    }
    match &summary.stop {
        Stop::Diverged { time, reason } => eprintln!(
            "{}: DIVERGED at t = {time} s: {reason} (ISE_v = {:.6e}, ISE_theta = {:.6e} up to then)",
            name, summary.ise_v, summary.ise_theta
        ),
        _ => println!(
            "{}: ISE_v = {:.6e}, ISE_theta = {:.6e}, final position error = {:.4} m, {} steps in {:.3} s ({:.0} steps/s) [{}]",
            name,
            summary.ise_v,
            summary.ise_theta,
            summary.final_position_error.unwrap_or(f64::NAN),
            summary.steps,
            wall_seconds,
            summary.steps as f64 / wall_seconds,
            backend
        ),
    }
}

/// `fopid simulate --ssp FILE`.
fn run_ssp(ssp: &Path, args: &SimulateArgs) -> anyhow::Result<()> {
    let h = match args.step {
        Some(h) => h,
        None => fopid_ssp::ssd::SystemStructure::parse(&read_ssd(ssp)?)?
            .step_size
            .context("the SSD gives no step size: give --step")?,
    };
    let every = decimation(args.output_interval, h)?;
    let started = std::time::Instant::now();
    let summary = fopid_ssp::simulate_ssp(ssp, args.coupling.into(), args.step, every, &args.out)
        .with_context(|| format!("running {}", ssp.display()))?;
    let ise: Vec<String> = summary
        .ise
        .iter()
        .map(|(name, v)| format!("ISE[{name}] = {v:.6e}"))
        .collect();
    println!(
        "{}: {} steps of {} s ({} coupling) in {:.3} s; {}",
        summary.system,
        summary.steps,
        summary.step_size,
        summary.coupling,
        started.elapsed().as_secs_f64(),
        ise.join(", ")
    );
    Ok(())
}

/// The SSD text of an `.ssp` (for its step size before the run).
fn read_ssd(ssp: &Path) -> anyhow::Result<String> {
    let dir = tempfile::tempdir()?;
    fopid_importer::unpack_archive(ssp, dir.path(), &Default::default())
        .with_context(|| format!("unpacking {}", ssp.display()))?;
    std::fs::read_to_string(dir.path().join("SystemStructure.ssd"))
        .with_context(|| format!("{} has no SystemStructure.ssd", ssp.display()))
}
