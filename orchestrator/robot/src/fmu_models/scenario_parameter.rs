//! The `scenario` String parameter of `RobotWorld.fmu` and `Navigator.fmu`
//! ([`ScenarioParameter`]): the scenario the model is configured by, loaded from the FMU's
//! `resources/` directory (FMI 2.0 §2.1.6: `fmuResourceLocation` is a URI, `file:///abs/path`
//! or `file:/abs/path`, percent-encoded), by default the `scenario.toml` packaged there.
use std::path::{Path, PathBuf};

use fopid_fmu::fmi2::description::{Causality, DefaultExperiment, VarType, Variability, Variable};
use fopid_fmu::fmi2::shell::{Fmi2Model, ShellError};
use serde::{Deserialize, Serialize};

use crate::scenario::Scenario;

/// The file name of the scenario packaged in an FMU's `resources/`.
pub const SCENARIO_FILE: &str = "scenario.toml";

pub use fopid_fmu::fmi2::shell::resource_dir;

/// Load the scenario `name` for an FMU: a path relative to the FMU's resources directory (when
/// it has one), else an absolute path, a path relative to the working directory, or a
/// built-in scenario name. The error names the file and the scenario's own message.
pub fn load_scenario(resources: Option<&Path>, name: &str) -> Result<Scenario, ShellError> {
    if name.is_empty() {
        return Err(ShellError::Model(
            "the scenario file name is empty (a path, or a built-in scenario name)".into(),
        ));
    }
    let candidate = resources.map(|dir| dir.join(name));
    let target = match &candidate {
        Some(path) if path.is_file() => path.to_string_lossy().into_owned(),
        _ => name.to_string(),
    };
    Scenario::load(&target).map_err(|e| {
        let looked = candidate
            .map(|p| format!(" (looked for {} first)", p.display()))
            .unwrap_or_default();
        ShellError::Model(format!("scenario \"{name}\"{looked}: {e}"))
    })
}

/// Value reference of the `scenario` parameter in both models.
pub const SCENARIO_VR: u32 = 130;

/// A model FMU configured by a scenario: what its [`ScenarioParameter`] needs to know of it.
/// Its [`Fmi2Model`] functions of the parameter are written by the macro
/// `scenario_parameter_functions!`.
pub trait ScenarioModel: Fmi2Model {
    /// What the model reads from the scenario (`"its world"`), for the error when the FMU has
    /// no resources directory.
    const READS: &'static str;
    /// The `fopid fmu --model` value that packages the FMU.
    const CLI_MODEL: &'static str;
    /// The causality of its range variables (one per ray of the scenario's sensors).
    const RANGE_CAUSALITY: Causality;

    /// The model of a loaded scenario, every other start value being the scenario's.
    fn from_parameter(scenario: ScenarioParameter) -> Result<Self, ShellError>;

    /// The model's `scenario` parameter.
    fn scenario_parameter(&self) -> &ScenarioParameter;

    /// Load the scenario `name` for the parameter ([`ScenarioParameter::load`]; called by
    /// `fmi2SetString` once the parameter is settable).
    fn load_scenario(&mut self, name: &str) -> Result<(), ShellError>;

    /// A model of `scenario`, loaded from `scenario_file` in `resources` (both as the
    /// `scenario` parameter and the FMU's resources directory will report them). The error
    /// names what is wrong with the scenario for this model.
    fn from_scenario(
        scenario: Scenario,
        scenario_file: &str,
        resources: Option<PathBuf>,
    ) -> Result<Self, ShellError> {
        Self::from_parameter(ScenarioParameter::new(scenario, scenario_file, resources))
    }

    /// The model of a serialised state's parameter, every other value being the scenario's
    /// (its error is a rejected FMU state).
    fn from_scenario_snapshot(snapshot: ScenarioSnapshot) -> Result<Self, ShellError> {
        let scenario = ScenarioParameter::from_snapshot(snapshot)?;
        Self::from_parameter(scenario).map_err(|e| ShellError::BadFmuState(e.to_string()))
    }
}

/// The [`Fmi2Model`] functions of the `scenario` parameter, the same in every
/// [`ScenarioModel`] (written inside its `impl Fmi2Model`): `fmi2Instantiate` from the
/// packaged scenario, the `<DefaultExperiment>` of the scenario, and the String parameter's
/// start value, `fmi2GetString` and `fmi2SetString` (a fixed parameter,
/// [`check_fixed_parameter`](crate::fmu_models::experiment::check_fixed_parameter)).
macro_rules! scenario_parameter_functions {
    () => {
        fn instantiate(
            resources: Option<&str>,
        ) -> Result<Self, ::fopid_fmu::fmi2::shell::ShellError> {
            $crate::fmu_models::scenario_parameter::ScenarioParameter::instantiate(resources)
        }

        /// The scenario's duration and communication step.
        fn default_experiment(&self) -> ::fopid_fmu::fmi2::description::DefaultExperiment {
            $crate::fmu_models::scenario_parameter::ScenarioModel::scenario_parameter(self)
                .default_experiment()
        }

        fn string_start(
            &self,
            var: &::fopid_fmu::fmi2::description::Variable<Self::Id>,
        ) -> Option<String> {
            let parameter =
                $crate::fmu_models::scenario_parameter::ScenarioModel::scenario_parameter(self);
            (var.value_reference == $crate::fmu_models::scenario_parameter::SCENARIO_VR)
                .then(|| parameter.file().to_string())
        }

        fn get_string(
            &self,
            var: &::fopid_fmu::fmi2::description::Variable<Self::Id>,
        ) -> Result<String, ::fopid_fmu::fmi2::shell::ShellError> {
            debug_assert_eq!(
                var.value_reference,
                $crate::fmu_models::scenario_parameter::SCENARIO_VR
            );
            let parameter =
                $crate::fmu_models::scenario_parameter::ScenarioModel::scenario_parameter(self);
            Ok(parameter.file().to_string())
        }

        fn set_string(
            &mut self,
            var: &::fopid_fmu::fmi2::description::Variable<Self::Id>,
            value: &str,
            state: ::fopid_fmu::fmi2::state::ModelState,
        ) -> Result<(), ::fopid_fmu::fmi2::shell::ShellError> {
            $crate::fmu_models::experiment::check_fixed_parameter(var, state)?;
            $crate::fmu_models::scenario_parameter::ScenarioModel::load_scenario(self, value)
        }
    };
}
pub(crate) use scenario_parameter_functions;

/// The scenario a model is configured by: the loaded scenario, the name it was loaded by (the
/// value of the `scenario` parameter) and the FMU's resources directory, where a name is looked
/// up first.
#[derive(Debug, Clone)]
pub struct ScenarioParameter {
    resources: Option<PathBuf>,
    file: String,
    scenario: Scenario,
}

/// The serialised form of a [`ScenarioParameter`] (the first fields of the models' FMU-state
/// snapshots).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ScenarioSnapshot {
    resources: Option<PathBuf>,
    scenario_file: String,
    /// The loaded scenario as TOML.
    scenario: String,
}

impl ScenarioParameter {
    /// `scenario`, loaded by the name `file` from `resources` (as the `scenario` parameter and
    /// the FMU's resources directory will report them).
    pub fn new(scenario: Scenario, file: &str, resources: Option<PathBuf>) -> Self {
        ScenarioParameter {
            resources,
            file: file.to_string(),
            scenario,
        }
    }

    /// The model `M` of the FMU whose `fmuResourceLocation` is `resources`, configured by its
    /// `resources/scenario.toml` (`fmi2Instantiate`).
    pub fn instantiate<M: ScenarioModel>(resources: Option<&str>) -> Result<M, ShellError> {
        let uri = resources.ok_or_else(|| {
            ShellError::Model(format!(
                "fmuResourceLocation is NULL: {} reads {} from resources/{SCENARIO_FILE}",
                M::MODEL_IDENTIFIER,
                M::READS
            ))
        })?;
        let dir = resource_dir(uri)?;
        let scenario = load_scenario(Some(&dir), SCENARIO_FILE)?;
        M::from_parameter(ScenarioParameter::new(scenario, SCENARIO_FILE, Some(dir)))
    }

    /// The parameter set to `name` ([`load_scenario`] from the same resources directory) in
    /// the model `M` packaged with `rays` range variables: a scenario with another ray count is
    /// refused, with the command that packages an FMU for it.
    pub fn load<M: ScenarioModel>(&self, name: &str, rays: usize) -> Result<Self, ShellError> {
        let scenario = load_scenario(self.resources.as_deref(), name)?;
        let loaded_rays = scenario.world_description().sensors.count;
        if loaded_rays != rays {
            let kind = if M::RANGE_CAUSALITY == Causality::Input {
                "input"
            } else {
                "output"
            };
            return Err(ShellError::Model(format!(
                "scenario \"{name}\" has {loaded_rays} range rays, but this {}.fmu was packaged \
                 with {rays} (its modelDescription lists one {kind} per ray); package one for it \
                 with `fopid fmu --model {} --scenario {name}`",
                M::MODEL_IDENTIFIER,
                M::CLI_MODEL
            )));
        }
        Ok(ScenarioParameter::new(
            scenario,
            name,
            self.resources.clone(),
        ))
    }

    /// The loaded scenario.
    pub fn scenario(&self) -> &Scenario {
        &self.scenario
    }

    /// The parameter's value: the name the scenario was loaded by.
    pub fn file(&self) -> &str {
        &self.file
    }

    /// The FMU's resources directory, if it has one.
    pub fn resources(&self) -> Option<&Path> {
        self.resources.as_deref()
    }

    /// The `<DefaultExperiment>`: the scenario's duration and communication step.
    pub fn default_experiment(&self) -> DefaultExperiment {
        DefaultExperiment {
            start_time: 0.0,
            stop_time: Some(self.scenario.duration),
            step_size: self.scenario.communication_step,
        }
    }

    /// The parameter's row in a model's table (value reference [`SCENARIO_VR`]), with the
    /// model's own `id` and description.
    pub const fn variable<Id: 'static>(id: Id, description: &'static str) -> Variable<Id> {
        Variable::new(
            id,
            "scenario",
            SCENARIO_VR,
            Causality::Parameter,
            Variability::Fixed,
            VarType::String,
            None,
            description,
        )
    }

    /// The serialised form (the scenario as TOML).
    pub fn snapshot(&self) -> ScenarioSnapshot {
        ScenarioSnapshot {
            resources: self.resources.clone(),
            scenario_file: self.file.clone(),
            scenario: self.scenario.to_toml().unwrap_or_default(),
        }
    }

    /// The parameter of a serialised state (its error is a rejected FMU state).
    pub fn from_snapshot(s: ScenarioSnapshot) -> Result<Self, ShellError> {
        let scenario = Scenario::from_toml(&s.scenario, &s.scenario_file).map_err(|e| {
            ShellError::BadFmuState(format!("the scenario in the state is invalid: {e}"))
        })?;
        Ok(ScenarioParameter::new(
            scenario,
            &s.scenario_file,
            s.resources,
        ))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn file_uris_of_every_form_name_the_same_directory() {
        for uri in [
            "file:///tmp/a%20b/resources",
            "file://localhost/tmp/a%20b/resources",
            "file:/tmp/a%20b/resources",
        ] {
            assert_eq!(
                resource_dir(uri).unwrap(),
                PathBuf::from("/tmp/a b/resources")
            );
        }
        for (uri, why) in [
            ("http://x/y", "not a file: URI"),
            ("file://host/y", "remote host"),
            ("file:///a%2", "malformed"),
        ] {
            let e = resource_dir(uri).unwrap_err().to_string();
            assert!(e.contains(why), "{uri}: {e}");
        }
    }
}
