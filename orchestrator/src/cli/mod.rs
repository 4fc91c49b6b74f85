//! The `fopid` subcommands, one module each.
pub mod check;
pub mod choices;
pub mod export;
pub mod main_job;
pub mod navbench;
pub mod package;
pub mod plot;
pub mod reproduce;
pub mod robustness;
pub mod scenarios;
pub mod simulate;
pub mod ssp;
pub mod tune;
pub mod view;

use std::path::PathBuf;

use fopid_robot::gains::GainsFile;
use fopid_robot::scenario::Scenario;

use choices::PlantChoice;

/// The scenario a command runs and the plant that closes its loop (`--scenario`, `--plant`).
#[derive(Debug, Clone, clap::Args)]
pub struct ScenarioArgs {
    /// A built-in scenario name (see `fopid scenarios`) or a scenario TOML file.
    #[arg(long = "scenario", value_name = "NAME|FILE")]
    pub name: String,
    /// The plant closing the loop (overrides the scenario's `plant`).
    #[arg(long, value_enum)]
    pub plant: Option<PlantChoice>,
}

/// `scenario` with the gains file `gains` (`--gains`; [velocity] / [azimuth] tables), if
/// given, laid over its controllers.
pub fn with_gains_file(scenario: Scenario, gains: &Option<PathBuf>) -> anyhow::Result<Scenario> {
    Ok(match gains {
        Some(path) => scenario.with_gains(&GainsFile::load(path)?),
        None => scenario,
    })
}

/// Log (at warn level, on stderr) what in `scenario` loads but is probably not meant: limits
/// beyond the wheels' grip, an implausible wheel radius or mass, and, when the run uses the
/// scenario's own gains (`own_gains`; not a tuner, which sets them), a loop without gains.
pub fn warn_about(scenario: &Scenario, own_gains: bool) {
    let gains = if own_gains {
        scenario.default_gains_warnings()
    } else {
        Vec::new()
    };
    for warning in scenario
        .grip_warnings()
        .into_iter()
        .chain(scenario.robot_warnings())
        .chain(gains)
    {
        log::warn!("scenario {}: {warning}", scenario.name);
    }
}

impl ScenarioArgs {
    /// The scenario, with `--plant` applied.
    pub fn load(&self) -> anyhow::Result<Scenario> {
        let mut scenario = Scenario::load(&self.name)?;
        if let Some(plant) = self.plant {
            scenario.plant = plant.into();
        }
        Ok(scenario)
    }
}
