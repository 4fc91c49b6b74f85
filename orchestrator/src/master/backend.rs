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
/// It follows the FMU's timing rule (`fopid_fmu` FMI shell, start time 0) to the bit, so both
/// paths give identical numbers for any communication step:
/// - samples are at t_k = k·Ts; `do_step(t, h)` commits every sample k < ⌈(t + h)/Ts − 1e-6⌉
///   (i.e. t_k in [t, t + h) up to the tolerance 1e-6·Ts) with the inputs held;
/// - at a communication point t that is a sample time (k − t/Ts ≤ 1e-6) `evaluate` returns
///   the core's feedthrough output for the current inputs; between samples it returns the
///   held output of the last committed sample (zero-order hold).
#[derive(Debug, Clone)]
pub struct InProcessController {
    name: String,
    controller: Controller,
    setpoint: f64,
    measurement: f64,
    /// Current communication point (end of the last step).
    time: f64,
    /// Output of the last committed sample.
    held: f64,
}

/// The FMU shell's tolerance, as a fraction of Ts, for "t is a sample time".
const SAMPLE_TOLERANCE: f64 = 1e-6;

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
            time: 0.0,
            held: 0.0,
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
        let position = self.time / self.controller.params().ts;
        if self.controller.sample_index() as f64 - position <= SAMPLE_TOLERANCE {
            Ok(self.controller.evaluate(setpoint, measurement).u)
        } else {
            Ok(self.held)
        }
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), BackendError> {
        if !(h.is_finite() && h > 0.0 && t.is_finite()) {
            return Err(BackendError {
                instance: self.name.clone(),
                call: "do_step",
                message: format!("t = {t}, h = {h}: need finite t and h > 0"),
            });
        }
        let end = t + h;
        let x = end / self.controller.params().ts - SAMPLE_TOLERANCE;
        let k_end = if x <= 0.0 { 0 } else { x.ceil() as u64 };
        while self.controller.sample_index() < k_end {
            self.held = self.controller.commit(self.setpoint, self.measurement).u;
        }
        self.time = end;
        Ok(())
    }
}
