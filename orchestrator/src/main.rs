//! `fopid`: FOPID control of a wheeled mobile robot by co-simulation (see README).
#![deny(unsafe_code)]
use clap::{Parser, Subcommand};

use fopid_orchestrator::cli;

/// FOPID control of wheeled mobile robots by co-simulation.
#[derive(Debug, Parser)]
#[command(name = "fopid", version, about, long_about = None)]
#[command(args_conflicts_with_subcommands = true)]
struct Cli {
    /// More log output (-v: info, -vv: debug incl. FMU log lines, -vvv: trace).
    #[arg(short, long, action = clap::ArgAction::Count, global = true)]
    verbose: u8,
    #[command(subcommand)]
    command: Option<Command>,
    /// Options of the main job (no subcommand).
    #[command(flatten)]
    job: cli::main_job::MainJobArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Package an FMU: the controller (DIR/FopidController.fmu, FMI 2.0 or 3.0), the robot world
    /// or the navigator of a scenario (DIR/RobotWorld.fmu, DIR/Navigator.fmu).
    Fmu(cli::package::FmuArgs),
    /// Write a scenario's closed loop as an SSP 1.0 archive of FMUs alone (DIR/NAME.ssp).
    Ssp(cli::ssp::SspArgs),
    /// Simulate a scenario in closed loop and write trajectory.csv, summary.json, scenario.toml
    /// and replay.html; or run an SSP system of FMUs (--ssp) and write signals.csv and
    /// summary.json.
    Simulate(cli::simulate::SimulateArgs),
    /// List the built-in scenarios.
    Scenarios(cli::scenarios::ScenariosArgs),
    /// Validate a scenario without running it and print it as a run uses it, every default
    /// filled in (TOML); --defaults prints the table of every default.
    Check(cli::check::CheckArgs),
    /// Tune the ten FOPID gains of a scenario by PSO, minimising its [pso] cost (default ISE =
    /// ISE_v + ISE_θ, eq. 27–28); writes gains.toml, convergence.csv, checkpoint.json and
    /// summary.json.
    Tune(cli::tune::TuneArgs),
    /// Render the plots of a results directory (trajectory.csv, convergence.csv) as SVG or PNG.
    Plot(cli::plot::PlotArgs),
    /// Export a results directory of `fopid simulate` as DIR/run.mcap (MCAP, Foxglove's
    /// schemas, JSON) for Foxglove Studio.
    Export(cli::export::ExportArgs),
    /// Write DIR/replay.html for a results directory: one self-contained page that plays the
    /// run (arena, robot, scans, map, plans, time plots); opens from disk.
    View(cli::view::ViewArgs),
    /// Reproduce the paper's five experiments: Table 2, PSO-tuned FOPID vs integer PID, N seeds,
    /// both plants; writes DIR/reproduction.md and DIR/reproduction.json.
    Reproduce(cli::reproduce::ReproduceArgs),
    /// Stability margins (GM, PM, Ms) of a gain set on the paper's linear plant and a
    /// Monte-Carlo test in the rapier world with the robot's parameters varied; writes
    /// DIR/robustness.json, DIR/robustness.md, DIR/draws.csv and DIR/robustness.svg.
    Robustness(cli::robustness::RobustnessArgs),
    /// Benchmark navigation on generated worlds (tiers × robot classes × map modes); writes
    /// DIR/navbench.json, DIR/navbench.md, DIR/contact_sheet.svg and DIR/worlds/*.toml.
    Navbench(cli::navbench::NavbenchArgs),
}

fn main() -> anyhow::Result<()> {
    let cli = Cli::parse();
    let level = match cli.verbose {
        0 => "warn",
        1 => "info",
        2 => "debug",
        _ => "trace",
    };
    env_logger::Builder::from_env(env_logger::Env::default().default_filter_or(level))
        .format_timestamp(None)
        .init();
    match cli.command {
        Some(Command::Fmu(args)) => cli::package::run(args),
        Some(Command::Ssp(args)) => cli::ssp::run(args),
        Some(Command::Simulate(args)) => cli::simulate::run(args),
        Some(Command::Scenarios(args)) => cli::scenarios::run(args),
        Some(Command::Check(args)) => cli::check::run(args),
        Some(Command::Tune(args)) => cli::tune::run(args),
        Some(Command::Plot(args)) => cli::plot::run(args),
        Some(Command::Export(args)) => cli::export::run(args),
        Some(Command::View(args)) => cli::view::run(args),
        Some(Command::Reproduce(args)) => cli::reproduce::run(args),
        Some(Command::Robustness(args)) => cli::robustness::run(args),
        Some(Command::Navbench(args)) => cli::navbench::run(args),
        None => cli::main_job::run(cli.job),
    }
}
