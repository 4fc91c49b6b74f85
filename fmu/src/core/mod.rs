//! The FOPID controller core (paper eq. 22–23): no FFI, no FMI, fully unit-tested.
//!
//! u = Kp·e + Ki·D^-λ e + Kd·D^μ e, e = setpoint − measurement (optionally wrapped to (−π, π]).
//!
//! Protocol: the controller is always *at* a sample k (time k·Ts). [`Controller::evaluate`]
//! returns the control for the current inputs at sample k without changing any state (O(1));
//! [`Controller::commit`] records the inputs as sample k's and advances to sample k+1.

use serde::{Deserialize, Serialize};

/// Discrete approximation of the fractional operators (FMU parameter `method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// 1: Grünwald–Letnikov, full (memory_length = 0) or short memory.
    GrunwaldLetnikov,
    /// 2: Oustaloup recursive approximation (FOMCON `oustapp`).
    Oustaloup,
    /// 3: refined Oustaloup (Xue `new_fod`, b = 10, d = 9).
    RefinedOustaloup,
}

impl Method {
    /// The FMU Integer code of this method.
    pub fn code(self) -> i32 {
        match self {
            Method::GrunwaldLetnikov => 1,
            Method::Oustaloup => 2,
            Method::RefinedOustaloup => 3,
        }
    }

    /// The method for an FMU Integer code.
    pub fn from_code(code: i32) -> Result<Self, ParameterError> {
        match code {
            1 => Ok(Method::GrunwaldLetnikov),
            2 => Ok(Method::Oustaloup),
            3 => Ok(Method::RefinedOustaloup),
            other => Err(ParameterError::UnknownMethod(other)),
        }
    }
}

/// Everything that configures one FOPID loop. Field names follow the FMU variables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Parameters {
    /// Proportional gain Kp (tunable).
    pub kp: f64,
    /// Integral gain Ki (tunable).
    pub ki: f64,
    /// Derivative gain Kd (tunable).
    pub kd: f64,
    /// Integral order λ ∈ (0, 2).
    pub lambda: f64,
    /// Derivative order μ ∈ (0, 2).
    pub mu: f64,
    /// Controller sample period Ts in seconds (> 0).
    pub ts: f64,
    /// Discretisation method.
    pub method: Method,
    /// GL history length in samples; 0 = full memory (exact GL).
    pub memory_length: u32,
    /// Oustaloup order N (2N+1 zero/pole pairs).
    pub oustaloup_order: u32,
    /// Lower edge of the Oustaloup band, rad/s.
    pub omega_low: f64,
    /// Upper edge of the Oustaloup band, rad/s (clipped to 2/Ts).
    pub omega_high: f64,
    /// Lower output limit.
    pub u_min: f64,
    /// Upper output limit.
    pub u_max: f64,
    /// Derivative filter time constant in seconds; 0 = no filter.
    pub derivative_filter: f64,
    /// Wrap the error to (−π, π] (heading loops).
    pub wrap_error: bool,
}

impl Default for Parameters {
    fn default() -> Self {
        Parameters {
            kp: 1.0,
            ki: 0.0,
            kd: 0.0,
            lambda: 1.0,
            mu: 1.0,
            ts: 1e-3,
            method: Method::GrunwaldLetnikov,
            memory_length: 0,
            oustaloup_order: 5,
            omega_low: 1e-3,
            omega_high: 1e3,
            u_min: -1e12,
            u_max: 1e12,
            derivative_filter: 0.0,
            wrap_error: false,
        }
    }
}

/// A parameter value that the controller cannot use; the message names the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// `method` is not 1, 2 or 3.
    #[error("method = {0} is not a known method (1 = Grünwald–Letnikov, 2 = Oustaloup, 3 = refined Oustaloup)")]
    UnknownMethod(i32),
    /// A parameter is outside its valid range (or not finite).
    #[error("{name} = {value} is out of range: {expected}")]
    OutOfRange {
        /// FMU variable name.
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What is accepted.
        expected: &'static str,
    },
}

/// What the controller computes for one sample.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Output {
    /// Control signal after saturation.
    pub u: f64,
    /// The (possibly wrapped) error e = setpoint − measurement.
    pub error: f64,
    /// Kp·e.
    pub p_term: f64,
    /// Ki·D^-λ e.
    pub i_term: f64,
    /// Kd·D^μ e (filtered if `derivative_filter` > 0).
    pub d_term: f64,
    /// True when the unsaturated sum was outside [u_min, u_max].
    pub saturated: bool,
}

/// The FOPID controller for one loop.
#[derive(Debug, Clone)]
pub struct Controller {
    params: Parameters,
}

/// The serialisable dynamic state of a [`Controller`] (history, filter states, sample index).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerState {
    /// Index k of the current (not yet committed) sample.
    pub sample_index: u64,
}

impl Controller {
    /// A controller at sample 0 with empty history; checks every parameter.
    pub fn new(params: Parameters) -> Result<Self, ParameterError> {
        let _ = params;
        todo!("core: issue 2")
    }

    /// The parameters in use.
    pub fn params(&self) -> &Parameters {
        &self.params
    }

    /// Change the tunable gains; keeps the operator history.
    pub fn set_gains(&mut self, kp: f64, ki: f64, kd: f64) -> Result<(), ParameterError> {
        let _ = (kp, ki, kd);
        todo!("core: issue 2")
    }

    /// Control for the current sample with these inputs; changes nothing (O(1)).
    pub fn evaluate(&self, setpoint: f64, measurement: f64) -> Output {
        let _ = (setpoint, measurement);
        todo!("core: issue 2")
    }

    /// Commit these inputs as the current sample's, advance to the next sample, return its output.
    pub fn commit(&mut self, setpoint: f64, measurement: f64) -> Output {
        let _ = (setpoint, measurement);
        todo!("core: issue 2")
    }

    /// Index k of the current (not yet committed) sample; its time is k·Ts.
    pub fn sample_index(&self) -> u64 {
        todo!("core: issue 2")
    }

    /// Back to sample 0 with empty history, same parameters.
    pub fn reset(&mut self) {
        todo!("core: issue 2")
    }

    /// A copy of the dynamic state, for FMU state get/serialise.
    pub fn state(&self) -> ControllerState {
        todo!("core: issue 2")
    }

    /// Rebuild a controller from parameters and a saved state; rejects a state that does not
    /// fit the parameters (wrong history or filter sizes, non-finite values).
    pub fn from_state(params: Parameters, state: ControllerState) -> Result<Self, StateError> {
        let _ = (params, state);
        todo!("core: issue 2")
    }
}

/// A saved state that cannot be restored.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum StateError {
    /// The parameters stored with the state are invalid.
    #[error(transparent)]
    Parameters(#[from] ParameterError),
    /// The state does not match the parameters.
    #[error("state does not fit the parameters: {0}")]
    Mismatch(String),
}
