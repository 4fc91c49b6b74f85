//! The FOPID controller core (paper eq. 22–23): no FFI, no FMI, fully unit-tested.
//!
//! u = Kp·e + Ki·D^-λ e + Kd·D^μ e (eq. 22), i.e. G(s) = Kp + Ki s^-λ + Kd s^μ (eq. 23), with
//! e = setpoint − measurement (optionally wrapped to (−π, π]).
//!
//! Protocol: the controller is always *at* a sample k (time k·Ts). [`Controller::evaluate`]
//! returns the control for the current inputs at sample k without changing any state (O(1));
//! [`Controller::commit`] records the inputs as sample k's and advances to sample k+1.
//!
//! # Discretisation
//! - The integral s^-λ is split as s^(n−λ)/s^n, n = ceil(λ) (λ = 1.135 needs n = 2): n exact
//!   running integrators followed by a fractional derivative of order n − λ ∈ [0, 1). This
//!   keeps true integral action in every method. For `method` = 1 (GL) the integrators are
//!   backward rectangles z_k = z_{k−1} + Ts·x_k, so with full memory the split equals direct GL
//!   of order −λ exactly; for `method` = 2, 3 they are trapezoidal (Tustin), matching the
//!   Tustin-discretised Oustaloup filter; see [`oustaloup`] for the filter design.
//! - The derivative s^μ: GL of order μ directly; Oustaloup: floor(μ) backward differences
//!   followed by the filter of order μ − floor(μ).
//! - `method` = 4, fast full-memory GL ([`fast_gl`]): the same operators as full-memory GL,
//!   written with the identity (1 − z⁻¹)^α = (1 − z⁻¹)^m (1 − z⁻¹)^(α−m) so that only GL kernels
//!   of order in (−1, 0) (positive, completely monotone weights) are compressed: the integral
//!   is ceil(λ) − 1 backward-rectangle integrators and the kernel of order −(λ − ceil(λ) + 1)
//!   (= the split's n integrators and GL of order n − λ, one difference cancelling one
//!   integrator), the derivative ceil(μ) differences and the kernel of order μ − ceil(μ).
//! - Optional derivative filter 1/(τ s + 1), τ = `derivative_filter`, applied to D^μ e and
//!   discretised exactly for an input constant over each sample interval (t_{k−1}, t_k]:
//!   y_k = a y_{k−1} + (1 − a) x_k, a = e^{−Ts/τ}. The GL first difference (x_k − x_{k−1})/Ts is
//!   exactly the mean slope over that interval, so for μ = 1 a ramp gives 1 − e^{−t/τ} exactly.
//! - Anti-windup (conditional integration): when the unsaturated output is above `u_max` with
//!   Ki·e > 0, or below `u_min` with Ki·e < 0, the whole integral path is frozen for that sample
//!   — the integrators, and the fractional stage after them, do not record it — and the I-term
//!   keeps its last committed value. (Freezing only the integer integrators would not hold the
//!   I-term: the fractional derivative of a held signal keeps evolving.)
//!
//! # Cost
//! [`Controller::evaluate`] is O(1) for every method: each stage is affine in its current
//! input and the history part is computed when the previous sample is committed.
//! [`Controller::commit`] is O(L) for short-memory GL, O(k) for full-memory GL (the history
//! grows by amortised doubling), O(N) for Oustaloup, O(W + K) for fast GL (window W =
//! [`FAST_WINDOW`], K exponential terms chosen for `fast_tolerance`).

pub mod fast_gl;
mod gl;
mod operator;
pub mod oustaloup;

pub use fast_gl::{DEFAULT_FAST_HORIZON, FAST_WINDOW, FastKernel};
pub use gl::{MAX_FULL_MEMORY_SAMPLES, gl_weights};
pub use operator::StageState;

use nalgebra::Complex;
use operator::{Kind, Operator};
use serde::{Deserialize, Serialize};

/// Largest accepted `memory_length` (samples): 1000 s of history at Ts = 1 ms, 16 MB per operator.
pub const MAX_MEMORY_LENGTH: u32 = 1_000_000;

/// Largest accepted `oustaloup_order` N (2N+1 = 41 zero/pole pairs).
pub const MAX_OUSTALOUP_ORDER: u32 = 20;

/// Discrete approximation of the fractional operators (FMU parameter `method`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Method {
    /// 1: Grünwald–Letnikov, full (memory_length = 0) or short memory.
    GrunwaldLetnikov,
    /// 2: Oustaloup recursive approximation (FOMCON `oustapp`).
    Oustaloup,
    /// 3: refined Oustaloup (Xue `new_fod`, b = 10, d = 9, with the gain corrected: see
    /// [`oustaloup::continuous_design`]).
    RefinedOustaloup,
    /// 4: fast full-memory Grünwald–Letnikov by kernel compression ([`fast_gl`]): the
    /// full-memory GL operator within `fast_tolerance` (relative weight error) over
    /// `fast_horizon`, at O(W + K) per sample.
    FastGrunwaldLetnikov,
}

impl Method {
    /// The FMU Integer code of this method.
    pub fn code(self) -> i32 {
        match self {
            Method::GrunwaldLetnikov => 1,
            Method::Oustaloup => 2,
            Method::RefinedOustaloup => 3,
            Method::FastGrunwaldLetnikov => 4,
        }
    }

    /// The method for an FMU Integer code.
    pub fn from_code(code: i32) -> Result<Self, ParameterError> {
        match code {
            1 => Ok(Method::GrunwaldLetnikov),
            2 => Ok(Method::Oustaloup),
            3 => Ok(Method::RefinedOustaloup),
            4 => Ok(Method::FastGrunwaldLetnikov),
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
    /// GL history length L in samples (past samples kept besides the current one);
    /// 0 = full memory (exact GL, O(k) per sample). At most [`MAX_MEMORY_LENGTH`].
    ///
    /// Short-memory error bound: the neglected tail Σ_{j>L} w_j x(k−j) of a GL operator of
    /// order α > 0 is at most about max|x|·(L·Ts)^-α/Γ(1−α) (the weights' tail sum is
    /// ≈ L^-α/Γ(1−α)). A short-memory GL *integral* (α = −λ < 0) would plateau at
    /// (L·Ts)^λ/Γ(1+λ) for a unit step — no integral action — which is why the integral is
    /// split into exact integrators and a fractional derivative of order n − λ: that keeps the
    /// I-term growing for a constant error (integral action), but its value still differs from
    /// the exact t^λ/Γ(1+λ) (e.g. 6.6 instead of 2.5 at t = 5 s for λ = 0.5, L·Ts = 0.2 s).
    /// Only full memory (or Oustaloup inside its band) gives the exact fractional integral.
    pub memory_length: u32,
    /// Oustaloup order N (2N+1 zero/pole pairs).
    pub oustaloup_order: u32,
    /// Lower edge of the Oustaloup band, rad/s.
    pub omega_low: f64,
    /// Upper edge of the Oustaloup band, rad/s (clipped to 2/Ts; see [`Parameters::band_high`]).
    pub omega_high: f64,
    /// Lower output limit.
    pub u_min: f64,
    /// Upper output limit.
    pub u_max: f64,
    /// Derivative filter time constant in seconds; 0 = no filter.
    pub derivative_filter: f64,
    /// Wrap the error to (−π, π] (heading loops).
    pub wrap_error: bool,
    /// `method` = 4: largest relative error of the compressed GL weights, verified over
    /// j ∈ [W, horizon] when the controller is built; in [1e-10, 1e-2], default 1e-6.
    /// The operator outputs then stay within about 10× this of full-memory GL (measured in
    /// docs/fast-gl.md). Ignored by the other methods (but always range-checked).
    pub fast_tolerance: f64,
    /// `method` = 4: the run length in seconds over which `fast_tolerance` is guaranteed;
    /// 0 = the experiment's length (stopTime − startTime from fmi2SetupExperiment, see
    /// [`Parameters::with_experiment`]) when it is defined and positive, else
    /// [`DEFAULT_FAST_HORIZON`] = 3600 s. Past the horizon the compressed tail decays faster
    /// than the exact power law, so the error grows slowly (docs/fast-gl.md). Finite, ≥ 0, at
    /// most 1e12 samples (`fast_horizon`/Ts). The cost of the design grows only as its log.
    pub fast_horizon: f64,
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
            fast_tolerance: 1e-6,
            fast_horizon: 0.0,
        }
    }
}

/// A parameter value that the controller cannot use; the message names the parameter.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum ParameterError {
    /// `method` is not 1, 2, 3 or 4.
    #[error(
        "method = {0} is not a known method (1 = Grünwald–Letnikov, 2 = Oustaloup, 3 = refined Oustaloup, 4 = fast Grünwald–Letnikov)"
    )]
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
    /// True when anti-windup froze the integral path for this sample (the I-term is held).
    pub integrator_frozen: bool,
}

/// A non-finite input given to [`Controller::try_commit`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("input {name} = {value} is not finite")]
pub struct InputError {
    /// `setpoint` or `measurement`.
    pub name: &'static str,
    /// The rejected value.
    pub value: f64,
}

impl Parameters {
    /// Check every parameter; the error names the first bad one with its FMU variable name.
    pub fn validate(&self) -> Result<(), ParameterError> {
        fn bad(name: &'static str, value: f64, expected: &'static str) -> ParameterError {
            ParameterError::OutOfRange {
                name,
                value,
                expected,
            }
        }
        for (name, v) in [("Kp", self.kp), ("Ki", self.ki), ("Kd", self.kd)] {
            if !v.is_finite() {
                return Err(bad(name, v, "a finite number"));
            }
        }
        for (name, v) in [("lambda", self.lambda), ("mu", self.mu)] {
            if !(v > 0.0 && v < 2.0) {
                return Err(bad(name, v, "in the open interval (0, 2)"));
            }
        }
        if !(self.ts > 0.0 && self.ts.is_finite()) {
            return Err(bad("Ts", self.ts, "a finite number > 0"));
        }
        if self.memory_length > MAX_MEMORY_LENGTH {
            return Err(bad(
                "memory_length",
                self.memory_length as f64,
                "0 (full memory) or at most 1000000 samples",
            ));
        }
        if !(1..=MAX_OUSTALOUP_ORDER).contains(&self.oustaloup_order) {
            return Err(bad(
                "oustaloup_order",
                self.oustaloup_order as f64,
                "an integer in 1..=20",
            ));
        }
        if !(self.omega_low > 0.0 && self.omega_low.is_finite()) {
            return Err(bad(
                "omega_low",
                self.omega_low,
                "a finite number > 0 (rad/s)",
            ));
        }
        if !(self.omega_high > self.omega_low && self.omega_high.is_finite()) {
            return Err(bad(
                "omega_high",
                self.omega_high,
                "a finite number > omega_low (rad/s)",
            ));
        }
        if matches!(self.method, Method::Oustaloup | Method::RefinedOustaloup)
            && self.omega_low >= self.band_high()
        {
            return Err(bad(
                "omega_low",
                self.omega_low,
                "below the band's upper edge min(omega_high, 2/Ts) (refined: 0.9·2/Ts)",
            ));
        }
        if !self.u_min.is_finite() {
            return Err(bad("u_min", self.u_min, "a finite number"));
        }
        if !(self.u_max > self.u_min && self.u_max.is_finite()) {
            return Err(bad("u_max", self.u_max, "a finite number > u_min"));
        }
        if !(self.derivative_filter >= 0.0 && self.derivative_filter.is_finite()) {
            return Err(bad(
                "derivative_filter",
                self.derivative_filter,
                "a finite time constant >= 0 s (0 = no filter)",
            ));
        }
        if !(fast_gl::MIN_FAST_TOLERANCE..=fast_gl::MAX_FAST_TOLERANCE)
            .contains(&self.fast_tolerance)
        {
            return Err(bad(
                "fast_tolerance",
                self.fast_tolerance,
                "a relative tolerance in [1e-10, 1e-2]",
            ));
        }
        if !(self.fast_horizon >= 0.0
            && self.fast_horizon.is_finite()
            && self.fast_horizon / self.ts <= fast_gl::MAX_FAST_HORIZON_SAMPLES)
        {
            return Err(bad(
                "fast_horizon",
                self.fast_horizon,
                "a finite run length >= 0 s (0 = the experiment's stop time, else 3600 s) of at most 1e12 samples Ts",
            ));
        }
        Ok(())
    }

    /// The Oustaloup band's upper edge actually used: min(omega_high, 2/Ts); for the refined
    /// method min(omega_high, (d/b)·2/Ts), so that its widened edge (b/d)·ωh stays ≤ 2/Ts.
    pub fn band_high(&self) -> f64 {
        let nyquist_edge = 2.0 / self.ts;
        match self.method {
            Method::RefinedOustaloup => self
                .omega_high
                .min(oustaloup::REFINED_D / oustaloup::REFINED_B * nyquist_edge),
            _ => self.omega_high.min(nyquist_edge),
        }
    }

    /// These parameters with `fast_horizon` = 0 resolved to the experiment's length
    /// stop − start (fmi2SetupExperiment), when a stop time is given and after the start;
    /// otherwise unchanged (a 0 then means [`DEFAULT_FAST_HORIZON`]). An FMU shell builds the
    /// controller (and restores saved states) from these.
    pub fn with_experiment(&self, start_time: f64, stop_time: Option<f64>) -> Parameters {
        let mut p = self.clone();
        if let Some(stop) = stop_time
            && p.fast_horizon == 0.0
            && stop - start_time > 0.0
            && (stop - start_time).is_finite()
        {
            p.fast_horizon = stop - start_time;
        }
        p
    }

    /// The fast GL horizon in samples: ceil(`fast_horizon`/Ts), or 3600 s worth when 0.
    pub fn fast_horizon_samples(&self) -> u64 {
        let seconds = if self.fast_horizon > 0.0 {
            self.fast_horizon
        } else {
            DEFAULT_FAST_HORIZON
        };
        (seconds / self.ts)
            .ceil()
            .clamp(1.0, fast_gl::MAX_FAST_HORIZON_SAMPLES) as u64
    }

    /// The discretisation of the fractional remainders for these parameters.
    fn kind(&self) -> Kind {
        match self.method {
            Method::FastGrunwaldLetnikov => Kind::FastGl {
                tolerance: self.fast_tolerance,
                horizon: self.fast_horizon_samples(),
            },
            Method::GrunwaldLetnikov => Kind::Gl {
                memory: self.memory_length as usize,
            },
            Method::Oustaloup | Method::RefinedOustaloup => Kind::Oustaloup {
                n: self.oustaloup_order,
                wb: self.omega_low,
                wh: self.band_high(),
                refined: self.method == Method::RefinedOustaloup,
            },
        }
    }
}

/// Wrap an angle to (−π, π].
pub fn wrap_to_pi(e: f64) -> f64 {
    use std::f64::consts::PI;
    let r = (e + PI).rem_euclid(2.0 * PI) - PI;
    if r <= -PI { r + 2.0 * PI } else { r }
}

/// The FOPID controller for one loop.
#[derive(Debug, Clone)]
pub struct Controller {
    params: Parameters,
    /// D^-λ (unscaled by Ki).
    integral: Operator,
    /// D^μ (unscaled by Kd, before the derivative filter).
    derivative: Operator,
    /// (a, 1 − a) of the derivative filter, a = e^{−Ts/τ}; None when off.
    filter: Option<(f64, f64)>,
    /// Filtered D^μ e of the last committed sample.
    filter_y: f64,
    /// D^-λ e of the last committed, non-frozen sample (held while frozen).
    integral_hold: f64,
    /// Current sample index k.
    k: u64,
}

/// The serialisable dynamic state of a [`Controller`] (history, filter states, sample index).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ControllerState {
    /// Index k of the current (not yet committed) sample.
    pub sample_index: u64,
    /// Stage states of the integral operator D^-λ (integrators, then the fractional stage).
    pub integral: Vec<StageState>,
    /// Stage states of the derivative operator D^μ.
    pub derivative: Vec<StageState>,
    /// Derivative filter output of the last committed sample (0 when the filter is off).
    pub derivative_filter: f64,
    /// D^-λ e (without Ki) of the last committed non-frozen sample, held by anti-windup.
    pub integral_hold: f64,
}

impl Controller {
    /// A controller at sample 0 with empty history; checks every parameter.
    pub fn new(params: Parameters) -> Result<Self, ParameterError> {
        params.validate()?;
        let kind = params.kind();
        let integral = Operator::integral(params.lambda, params.ts, kind)?;
        let derivative = Operator::derivative(params.mu, params.ts, kind)?;
        let filter = (params.derivative_filter > 0.0).then(|| {
            let x = -params.ts / params.derivative_filter;
            (x.exp(), -x.exp_m1())
        });
        Ok(Controller {
            params,
            integral,
            derivative,
            filter,
            filter_y: 0.0,
            integral_hold: 0.0,
            k: 0,
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &Parameters {
        &self.params
    }

    /// Change the tunable gains; keeps the operator history.
    /// The scaling of D^-λ by Ki (and of D^μ by Kd) applies to the whole history: a gain change
    /// rescales the term at once.
    pub fn set_gains(&mut self, kp: f64, ki: f64, kd: f64) -> Result<(), ParameterError> {
        let mut p = self.params.clone();
        (p.kp, p.ki, p.kd) = (kp, ki, kd);
        p.validate()?;
        self.params = p;
        Ok(())
    }

    /// The (possibly wrapped) error e = setpoint − measurement.
    fn error(&self, setpoint: f64, measurement: f64) -> f64 {
        let e = setpoint - measurement;
        if self.params.wrap_error {
            wrap_to_pi(e)
        } else {
            e
        }
    }

    /// Output for error e at the current sample, and the filtered D^μ e.
    fn output_for(&self, e: f64) -> (Output, f64) {
        let p = &self.params;
        let p_term = p.kp * e;
        let d_raw = self.derivative.eval(e);
        let d_f = match self.filter {
            Some((a, b)) => a * self.filter_y + b * d_raw,
            None => d_raw,
        };
        let d_term = p.kd * d_f;
        let mut i_term = p.ki * self.integral.eval(e);
        let mut v = p_term + i_term + d_term;
        let winding = p.ki * e;
        let frozen = (v > p.u_max && winding > 0.0) || (v < p.u_min && winding < 0.0);
        if frozen {
            i_term = p.ki * self.integral_hold;
            v = p_term + i_term + d_term;
        }
        let saturated = v > p.u_max || v < p.u_min;
        let out = Output {
            u: if saturated {
                v.clamp(p.u_min, p.u_max)
            } else {
                v
            },
            error: e,
            p_term,
            i_term,
            d_term,
            saturated,
            integrator_frozen: frozen,
        };
        (out, d_f)
    }

    /// Control for the current sample with these inputs; changes nothing (O(1)).
    pub fn evaluate(&self, setpoint: f64, measurement: f64) -> Output {
        self.output_for(self.error(setpoint, measurement)).0
    }

    /// The control is affine in the measurement while no saturation, anti-windup or wrap is
    /// involved: u = u0 + slope·measurement. Returns (u0, slope) = the unsaturated
    /// Kp·e + Ki·D^-λ e + Kd·D^μ e at measurement 0 and its derivative with respect to the
    /// measurement, for solving an algebraic loop (e.g. measurement = u) exactly.
    pub fn affine_in_measurement(&self, setpoint: f64) -> (f64, f64) {
        let p = &self.params;
        let (gi, hi) = self.integral.affine();
        let (gd, hd) = self.derivative.affine();
        let (fa, fb) = self.filter.unwrap_or((0.0, 1.0));
        let slope_e = p.kp + p.ki * gi + p.kd * fb * gd;
        let offset = p.ki * hi + p.kd * (fa * self.filter_y + fb * hd);
        (offset + slope_e * setpoint, -slope_e)
    }

    /// Commit these inputs as the current sample's, advance to the next sample, and return the
    /// committed sample's output (the same as [`Controller::evaluate`] gave for these inputs).
    ///
    /// Inputs must be finite (a NaN would poison the history); [`Controller::try_commit`]
    /// checks them.
    pub fn commit(&mut self, setpoint: f64, measurement: f64) -> Output {
        let e = self.error(setpoint, measurement);
        let (out, d_f) = self.output_for(e);
        if !out.integrator_frozen {
            self.integral_hold = self.integral.eval(e);
            self.integral.commit(e);
        }
        self.derivative.commit(e);
        if self.filter.is_some() {
            self.filter_y = d_f;
        }
        self.k += 1;
        out
    }

    /// [`Controller::commit`] after checking that both inputs are finite (nothing changes when
    /// they are not).
    pub fn try_commit(&mut self, setpoint: f64, measurement: f64) -> Result<Output, InputError> {
        for (name, value) in [("setpoint", setpoint), ("measurement", measurement)] {
            if !value.is_finite() {
                return Err(InputError { name, value });
            }
        }
        Ok(self.commit(setpoint, measurement))
    }

    /// Index k of the current (not yet committed) sample; its time is k·Ts.
    pub fn sample_index(&self) -> u64 {
        self.k
    }

    /// Back to sample 0 with empty history, same parameters.
    pub fn reset(&mut self) {
        self.integral.reset();
        self.derivative.reset();
        self.filter_y = 0.0;
        self.integral_hold = 0.0;
        self.k = 0;
    }

    /// A copy of the dynamic state, for FMU state get/serialise.
    pub fn state(&self) -> ControllerState {
        ControllerState {
            sample_index: self.k,
            integral: self.integral.state(),
            derivative: self.derivative.state(),
            derivative_filter: self.filter_y,
            integral_hold: self.integral_hold,
        }
    }

    /// Rebuild a controller from parameters and a saved state; rejects a state that does not
    /// fit the parameters (wrong history or filter sizes, non-finite values).
    pub fn from_state(params: Parameters, state: ControllerState) -> Result<Self, StateError> {
        let mut c = Controller::new(params)?;
        let k = state.sample_index;
        c.integral
            .restore(&state.integral, k, false)
            .map_err(|m| StateError::Mismatch(format!("integral operator: {m}")))?;
        c.derivative
            .restore(&state.derivative, k, true)
            .map_err(|m| StateError::Mismatch(format!("derivative operator: {m}")))?;
        for (name, v) in [
            ("derivative_filter", state.derivative_filter),
            ("integral_hold", state.integral_hold),
        ] {
            if !v.is_finite() {
                return Err(StateError::Mismatch(format!("{name} = {v} is not finite")));
            }
        }
        if c.filter.is_none() && state.derivative_filter != 0.0 {
            return Err(StateError::Mismatch(
                "derivative_filter state is non-zero but the filter is off".into(),
            ));
        }
        c.filter_y = state.derivative_filter;
        c.integral_hold = state.integral_hold;
        c.k = k;
        Ok(c)
    }

    /// The compressed kernels of `method` = 4 as (integral, derivative); `None` for the other
    /// methods and where the order leaves no fractional kernel (integer λ or μ).
    pub fn fast_kernels(&self) -> (Option<&FastKernel>, Option<&FastKernel>) {
        (self.integral.fast_kernel(), self.derivative.fast_kernel())
    }

    /// Discrete frequency response of the controller's integral operator D^-λ at ω (rad/s),
    /// evaluated on z = e^{jω·Ts} from the coefficients in use (GL full memory: its defining
    /// series T^λ(1 − z⁻¹)^-λ).
    pub fn integral_response(&self, omega: f64) -> Complex<f64> {
        self.integral.frequency_response(omega)
    }

    /// Discrete frequency response of the derivative operator D^μ (without the derivative
    /// filter) at ω (rad/s), as [`Controller::integral_response`].
    pub fn derivative_response(&self, omega: f64) -> Complex<f64> {
        self.derivative.frequency_response(omega)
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

#[cfg(test)]
mod tests;

#[cfg(test)]
mod contract_tests;

#[cfg(test)]
mod fast_tests;

#[cfg(test)]
pub(crate) mod mittag_leffler_reference;
