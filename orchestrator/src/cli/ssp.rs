//! `fopid ssp --scenario NAME --out DIR`: the scenario's closed loop as an SSP 1.0 archive of
//! FMUs alone (`DIR/NAME.ssp`: RobotWorld, Navigator and two FopidController FMUs, with the
//! controllers' parameters bound inline), written by [`fopid_ssp::robot_loop`]. Run it with
//! `fopid simulate --ssp DIR/NAME.ssp`, libcosim or fmpy.ssp.
use std::path::PathBuf;

use anyhow::Context as _;

/// Arguments of `fopid ssp`.
#[derive(Debug, clap::Args)]
pub struct SspArgs {
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file. Its plant is
    /// always the rapier world (the paper's model is not an FMU).
    #[arg(long, value_name = "NAME|FILE")]
    pub scenario: String,
    /// A gains TOML file ([velocity] / [azimuth] tables, e.g. a tune's gains.toml). Laid over
    /// the scenario's controllers.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Output directory (created if missing). NAME.ssp is written into it.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
}

/// Run `fopid ssp`.
pub fn run(args: SspArgs) -> anyhow::Result<()> {
    let mut scenario = super::with_gains_file(
        fopid_robot::scenario::Scenario::load(&args.scenario)?,
        &args.gains,
    )?;
    scenario.plant = fopid_robot::scenario::PlantKind::Rapier;
    let resolved = scenario.resolve(&args.scenario)?;
    let ssp = fopid_ssp::robot_loop::write_robot_loop_ssp(&args.out, &resolved)
        .with_context(|| format!("cannot write the SSP into {}", args.out.display()))?;
    println!("{}", ssp.display());
    Ok(())
}
