//! `fopid check SCENARIO [--plant paper|rapier] [--gains FILE]`: load and validate a scenario
//! as `fopid simulate` would (the same errors, the same warnings on stderr), run nothing, and
//! print the scenario a run would use as TOML on stdout, every default filled in
//! ([`fopid_robot::scenario::Scenario::resolved`]). `fopid check --defaults` prints the table
//! of every default instead ([`fopid_robot::scenario_defaults::defaults_table`], the table of
//! docs/scenarios.md).
use std::path::PathBuf;

use anyhow::{Context, bail};

use super::choices::PlantChoice;

/// Arguments of `fopid check`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("what_to_check").required(true).args(["scenario", "defaults"])))]
pub struct CheckArgs {
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file.
    #[arg(value_name = "NAME|FILE")]
    pub scenario: Option<String>,
    /// The plant closing the loop (overrides the scenario's `plant`).
    #[arg(long, value_enum)]
    pub plant: Option<PlantChoice>,
    /// A gains TOML file ([velocity] / [azimuth] tables, e.g. a tune's gains.toml). Its FMU
    /// variables are laid over the scenario's controller parameters.
    #[arg(long, value_name = "FILE")]
    pub gains: Option<PathBuf>,
    /// Print the table of every default of a scenario file (Markdown) instead.
    #[arg(long, conflicts_with_all = ["scenario", "plant", "gains"])]
    pub defaults: bool,
}

/// Run `fopid check`.
pub fn run(args: CheckArgs) -> anyhow::Result<()> {
    if args.defaults {
        print!("{}", fopid_robot::scenario_defaults::defaults_table());
        return Ok(());
    }
    let Some(name) = args.scenario else {
        bail!("give a scenario: fopid check NAME|FILE (or --defaults)");
    };
    let scenario_args = super::ScenarioArgs {
        name: name.clone(),
        plant: args.plant,
    };
    let scenario = super::with_gains_file(scenario_args.load()?, &args.gains)?;
    super::warn_about(&scenario, true);
    let resolved = scenario.resolved(&name);
    let resolved = match &args.gains {
        Some(path) => resolved.with_context(|| format!("with gains file {}", path.display()))?,
        None => resolved?,
    };
    print!(
        "# {name} as `fopid simulate` runs it: every default filled in (fopid check)\n{}",
        resolved.to_toml()?
    );
    Ok(())
}
