//! What `RobotWorld.fmu` and `Navigator.fmu` keep of time ([`Experiment`]: the experiment of
//! `fmi2SetupExperiment` and the current communication point), the rule for their fixed
//! parameters ([`check_fixed_parameter`]), on the checks of [`fopid_fmu::fmi2::shell`], and
//! the checks of a set output or input ([`output_not_settable`], [`finite_input`]).
use fopid_fmu::fmi2::description::Variable;
use fopid_fmu::fmi2::shell::{self, ShellError};
use fopid_fmu::fmi2::state::ModelState;
use serde::{Deserialize, Serialize};

/// The experiment set by `fmi2SetupExperiment` and the current communication point (also
/// the part of the models' FMU-state snapshots, in this order).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Experiment {
    /// `startTime`.
    pub start_time: f64,
    /// `stopTime`, if defined.
    pub stop_time: Option<f64>,
    /// The current communication point.
    pub time: f64,
}

impl Experiment {
    /// `fmi2SetupExperiment` ([`shell::check_experiment`]); the current communication point
    /// becomes the start time.
    pub fn setup(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError> {
        shell::check_experiment(start, stop)?;
        *self = Experiment {
            start_time: start,
            stop_time: stop,
            time: start,
        };
        Ok(())
    }

    /// Back to the start time (`fmi2ExitInitializationMode`).
    pub fn restart(&mut self) {
        self.time = self.start_time;
    }

    /// The checks of `fmi2DoStep(t, h)` from the current communication point
    /// ([`shell::check_step`]); returns t + h.
    pub fn check_step(&self, t: f64, h: f64) -> Result<f64, ShellError> {
        shell::check_step(self.time, self.stop_time, t, h)
    }
}

/// Whether an instance in `state` has left initialization mode.
pub fn initialized(state: ModelState) -> bool {
    !matches!(
        state,
        ModelState::Instantiated | ModelState::InitializationMode
    )
}

/// The rule of FMI 2.0 §2.2.7 for the models' parameters (all fixed): settable only before
/// `fmi2ExitInitializationMode` ([`shell::check_fixed_parameter_settable`]).
pub fn check_fixed_parameter<Id>(var: &Variable<Id>, state: ModelState) -> Result<(), ShellError> {
    shell::check_fixed_parameter_settable(
        var,
        initialized(state),
        state,
        "fmi2ExitInitializationMode",
    )
}

/// The error of setting an output: it is computed by the FMU.
pub fn output_not_settable<Id>(var: &Variable<Id>) -> ShellError {
    ShellError::NotSettable {
        name: var.name,
        vr: var.value_reference,
        reason: "it is an output, computed by the FMU".into(),
    }
}

/// The value `x` set to the Real input `var`, refused when it is not finite.
pub fn finite_input<Id>(var: &Variable<Id>, x: f64) -> Result<f64, ShellError> {
    if x.is_finite() {
        Ok(x)
    } else {
        Err(ShellError::NotFiniteInput {
            name: var.name,
            value: x,
        })
    }
}
