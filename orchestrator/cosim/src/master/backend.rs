//! How the master talks to a controller: the [`ControllerBackend`] trait and its in-process
//! implementation (the FMU's model called directly, no FFI).
use fopid_fmu::controller::model::{Model, ShellError};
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

/// The FMU's model behind the same call pattern, without FFI (tests, benchmarks, PSO).
///
/// A thin wrapper over [`Model`], the type the FMU's C ABI drives, started at time 0 with the
/// stop time [`FmuController`](super::FmuController) would pass: the sampling rule (samples at t_k = k·Ts, `do_step(t, h)` commits those in
/// [t, t + h), feedthrough at a sample time and zero-order hold between samples, within
/// [`SAMPLE_TOLERANCE`](fopid_fmu::controller::model::SAMPLE_TOLERANCE)·Ts) and the argument
/// checks are the FMU's own, so both paths give identical numbers for any communication step.
/// A step looks up no variable and allocates nothing.
#[derive(Debug, Clone)]
pub struct InProcessController {
    name: String,
    model: Model,
}

impl InProcessController {
    /// A controller at sample 0 of an experiment ending at `stop_time` (`None`: undefined;
    /// see [`Model::running`]); the core checks the parameters.
    pub fn new(
        name: &str,
        params: Parameters,
        stop_time: Option<f64>,
    ) -> Result<Self, BackendError> {
        let model =
            Model::running(params, stop_time).map_err(|e| error(name, "Controller::new", e))?;
        Ok(InProcessController {
            name: name.to_string(),
            model,
        })
    }

    /// The core controller.
    pub fn controller(&self) -> &Controller {
        self.model
            .built_controller()
            .expect("a running model has its controller")
    }
}

/// A [`BackendError`] of `call` on instance `name`.
fn error(name: &str, call: &'static str, e: ShellError) -> BackendError {
    BackendError {
        instance: name.to_string(),
        call,
        message: e.to_string(),
    }
}

impl ControllerBackend for InProcessController {
    fn name(&self) -> &str {
        &self.name
    }

    fn evaluate(&mut self, setpoint: f64, measurement: f64) -> Result<f64, BackendError> {
        self.model
            .set_inputs(setpoint, measurement)
            .and_then(|()| self.model.u())
            .map_err(|e| error(&self.name, "evaluate", e))
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), BackendError> {
        self.model
            .do_step(t, h)
            .map_err(|e| error(&self.name, "do_step", e))
    }
}
