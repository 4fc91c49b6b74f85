//! How the master talks to a controller: the [`ControllerBackend`] trait and its in-process
//! implementation (the controller core called directly, no FFI).
use fopid_fmu::core::{Controller, Parameters};

/// A controller call that failed; carries the FMU's logged messages when there are any.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("controller {instance}: {call} failed: {message}")]
pub struct BackendError {
    /// Instance name (`velocity`, `azimuth`).
    pub instance: String,
    /// The call that failed (e.g. `fmi2DoStep`).
    pub call: &'static str,
    /// What went wrong, with the FMU's log lines.
    pub message: String,
}

/// One FOPID loop as the master sees it: the FMI 2.0 co-simulation call pattern.
///
/// Per communication step the master calls [`evaluate`](Self::evaluate) (fmi2SetReal of
/// `setpoint`, `measurement`, then fmi2GetReal of `u`: direct feedthrough, the control for
/// the current sample) and then [`do_step`](Self::do_step) (fmi2DoStep, which commits it).
pub trait ControllerBackend: Send {
    /// Instance name.
    fn name(&self) -> &str;

    /// Set the inputs at the current communication point and return the control `u`.
    fn evaluate(&mut self, setpoint: f64, measurement: f64) -> Result<f64, BackendError>;

    /// Advance over [t, t + h) with the inputs last set (fmi2DoStep).
    fn do_step(&mut self, t: f64, h: f64) -> Result<(), BackendError>;

    /// End the run (fmi2Terminate); harmless to call twice.
    fn terminate(&mut self) -> Result<(), BackendError> {
        Ok(())
    }
}

/// The controller core behind the same call pattern, without FFI (tests, benchmarks, PSO).
///
/// `do_step(t, h)` commits every sample k whose time k·Ts lies in [t, t + h), with a
/// tolerance of 1e-9·Ts on the right edge against rounding (a sample at t + h − 1e-12 is
/// the next step's), inputs held: the FMU's rule, so both paths give identical numbers.
#[derive(Debug, Clone)]
pub struct InProcessController {
    name: String,
    controller: Controller,
    setpoint: f64,
    measurement: f64,
}

impl InProcessController {
    /// A controller at sample 0; the core checks the parameters.
    pub fn new(name: &str, params: Parameters) -> Result<Self, BackendError> {
        let controller = Controller::new(params).map_err(|e| BackendError {
            instance: name.to_string(),
            call: "Controller::new",
            message: e.to_string(),
        })?;
        Ok(InProcessController {
            name: name.to_string(),
            controller,
            setpoint: 0.0,
            measurement: 0.0,
        })
    }

    /// The core controller.
    pub fn controller(&self) -> &Controller {
        &self.controller
    }
}

impl ControllerBackend for InProcessController {
    fn name(&self) -> &str {
        &self.name
    }

    fn evaluate(&mut self, setpoint: f64, measurement: f64) -> Result<f64, BackendError> {
        for (what, v) in [("setpoint", setpoint), ("measurement", measurement)] {
            if !v.is_finite() {
                return Err(BackendError {
                    instance: self.name.clone(),
                    call: "evaluate",
                    message: format!("input {what} = {v} is not finite"),
                });
            }
        }
        self.setpoint = setpoint;
        self.measurement = measurement;
        Ok(self.controller.evaluate(setpoint, measurement).u)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), BackendError> {
        if !(h.is_finite() && h > 0.0 && t.is_finite()) {
            return Err(BackendError {
                instance: self.name.clone(),
                call: "do_step",
                message: format!("t = {t}, h = {h}: need finite t and h > 0"),
            });
        }
        let ts = self.controller.params().ts;
        let end = t + h - 1e-9 * ts;
        while (self.controller.sample_index() as f64) * ts < end {
            self.controller.commit(self.setpoint, self.measurement);
        }
        Ok(())
    }
}
