//! The controller's model behind the generic shell ([`Fmi2Model`]): parameters, inputs, the
//! controller core (paper eq. 22–23), the sample/communication time bookkeeping, and its
//! FMU-state snapshot. No FFI here; the state machine is checked by the shell.
//!
//! # Timing
//! `fmi2SetupExperiment` gives the start time t0. The controller samples at t_k = t0 + k·Ts
//! (computed from the integer k, never accumulated). `fmi2DoStep(t, h)` commits every sample
//! with t_k in [t, t + h) using the inputs held over the step, so any communication step works.
//! At a communication point T that is a sample time, the outputs are the core's
//! [`Controller::evaluate`] for the current inputs (direct feedthrough, not committed); at a T
//! between samples they are the held output of the last committed sample (zero-order hold of a
//! sampled controller). A time is "at a sample" within [`SAMPLE_TOLERANCE`]·Ts.

use serde::{Deserialize, Serialize};

use super::variables::{self, Causality, UNITS, Value, VarId, Variable};
use crate::core::{Controller, ControllerState, Output, Parameters, StateError};

use crate::fmi2::description::{DefaultExperiment, OutputDependencies, Unit, format_real};
pub use crate::fmi2::shell::ShellError;
use crate::fmi2::shell::{self, Fmi2Model};
use crate::fmi2::state::ModelState;

/// A parameter value that cannot be stored: the shell's error with the value's message.
impl From<variables::SetParameterError> for ShellError {
    fn from(e: variables::SetParameterError) -> Self {
        ShellError::Model(e.to_string())
    }
}

/// Inconsistent parameters: the shell's error with the core's message.
impl From<crate::core::ParameterError> for ShellError {
    fn from(e: crate::core::ParameterError) -> Self {
        ShellError::Model(format!("invalid parameters: {e}"))
    }
}

/// Tolerance, as a fraction of Ts, for deciding that a communication point is a sample time
/// (floating-point rounding of a master's t = n·h must not create or drop a sample).
pub const SAMPLE_TOLERANCE: f64 = 1e-6;

pub use crate::fmi2::shell::TIME_TOLERANCE;

/// Largest number of controller samples one `fmi2DoStep` may commit (guards against a huge,
/// finite step size that would otherwise run for hours).
pub const MAX_SAMPLES_PER_STEP: u64 = 100_000_000;

/// The last committed sample's output, as stored in FMU states.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
struct Held {
    u: f64,
    error: f64,
    p_term: f64,
    i_term: f64,
    d_term: f64,
    saturated: bool,
}

impl From<Output> for Held {
    fn from(o: Output) -> Self {
        Held {
            u: o.u,
            error: o.error,
            p_term: o.p_term,
            i_term: o.i_term,
            d_term: o.d_term,
            saturated: o.saturated,
        }
    }
}

/// Everything one instance computes with (cloned for in-memory FMU states).
#[derive(Debug, Clone)]
pub struct Model {
    params: Parameters,
    setpoint: f64,
    measurement: f64,
    /// Built lazily from `params` (dropped whenever a parameter changes before initialisation).
    controller: Option<Controller>,
    start_time: f64,
    stop_time: Option<f64>,
    /// The current communication point (end of the last step, or the start time).
    time: f64,
    held: Held,
}

impl Default for Model {
    fn default() -> Self {
        Model {
            params: Parameters::default(),
            setpoint: 0.0,
            measurement: 0.0,
            controller: None,
            start_time: 0.0,
            stop_time: None,
            time: 0.0,
            held: Held::default(),
        }
    }
}

fn input_start(id: VarId) -> f64 {
    match variables::by_id(id).start() {
        Some(Value::Real(x)) => x,
        _ => 0.0,
    }
}

impl Model {
    /// A model with the start values of every variable.
    pub fn new() -> Self {
        Model {
            setpoint: input_start(VarId::Setpoint),
            measurement: input_start(VarId::Measurement),
            ..Model::default()
        }
    }

    /// A model before initialisation whose parameters start at `params` (an FMU packaged with
    /// those start values, [`super::start_values`]); [`Model::new`] has the table's.
    pub fn with_start_values(params: Parameters) -> Self {
        Model {
            params,
            ..Model::new()
        }
    }

    /// A model past initialisation with `params`, start time 0 and stop time `stop_time`
    /// (`None`: undefined): what `fmi2SetupExperiment(0, stop_time)` and
    /// `fmi2ExitInitializationMode` make of an instance whose parameters are `params`, without
    /// going through the variable table. The stop time is the fast GL kernel's horizon when
    /// `fast_horizon` = 0 ([`Parameters::with_experiment`]), and no step may end past it.
    /// Drive it with [`set_inputs`](Self::set_inputs), [`u`](Self::u) and
    /// [`do_step`](Self::do_step); the core checks the parameters.
    pub fn running(params: Parameters, stop_time: Option<f64>) -> Result<Self, ShellError> {
        let mut model = Model {
            params,
            ..Model::new()
        };
        model.setup_experiment(0.0, stop_time)?;
        model.exit_initialization()?;
        Ok(model)
    }

    /// Set both inputs (`fmi2SetReal` of `setpoint` and `measurement`). A non-finite value is
    /// refused with [`ShellError::NotFiniteInput`] and neither input changes.
    pub fn set_inputs(&mut self, setpoint: f64, measurement: f64) -> Result<(), ShellError> {
        for (id, value) in [
            (VarId::Setpoint, setpoint),
            (VarId::Measurement, measurement),
        ] {
            if !value.is_finite() {
                return Err(ShellError::NotFiniteInput {
                    name: variables::by_id(id).name,
                    value,
                });
            }
        }
        self.setpoint = setpoint;
        self.measurement = measurement;
        Ok(())
    }

    /// The control output `u` at the current communication point (`fmi2GetReal` of `u`).
    pub fn u(&mut self) -> Result<f64, ShellError> {
        Ok(self.outputs()?.u)
    }

    /// The controller, if it has been built (it is once the model is initialised).
    pub fn built_controller(&self) -> Option<&Controller> {
        self.controller.as_ref()
    }

    /// The current communication point.
    pub fn time(&self) -> f64 {
        self.time
    }

    /// The parameters in use.
    pub fn params(&self) -> &Parameters {
        &self.params
    }

    /// `fmi2SetupExperiment`: start time and optional stop time.
    pub fn setup_experiment(
        &mut self,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), ShellError> {
        shell::check_experiment(start_time, stop_time)?;
        self.start_time = start_time;
        self.stop_time = stop_time;
        self.time = start_time;
        // The controller depends on the experiment (fast_horizon = 0: stopTime − startTime).
        self.controller = None;
        Ok(())
    }

    /// The controller, built from the current parameters if needed (the core checks them).
    pub fn controller(&mut self) -> Result<&mut Controller, ShellError> {
        if self.controller.is_none() {
            let params = self.params.with_experiment(self.start_time, self.stop_time);
            self.controller = Some(Controller::new(params)?);
        }
        Ok(self.controller.as_mut().expect("controller was just built"))
    }

    /// Position of time `t` on the sample grid, in samples: (t − t0)/Ts.
    fn sample_position(&self, t: f64) -> f64 {
        (t - self.start_time) / self.params.ts
    }

    /// Index of the first sample at or after `t` (within the tolerance).
    fn first_sample_from(&self, t: f64) -> u64 {
        let x = self.sample_position(t) - SAMPLE_TOLERANCE;
        if x <= 0.0 { 0 } else { x.ceil() as u64 }
    }

    /// The outputs at the current communication point.
    fn outputs(&mut self) -> Result<Held, ShellError> {
        let (setpoint, measurement) = (self.setpoint, self.measurement);
        let position = self.sample_position(self.time);
        let controller = self.controller()?;
        let k = controller.sample_index();
        if k as f64 - position <= SAMPLE_TOLERANCE {
            Ok(controller.evaluate(setpoint, measurement).into())
        } else {
            Ok(self.held)
        }
    }

    /// Read one variable (outputs are computed from the current inputs).
    pub fn get(&mut self, var: &Variable) -> Result<Value, ShellError> {
        if let Some(value) = variables::parameter_value(&self.params, var.id) {
            return Ok(value);
        }
        Ok(match var.id {
            VarId::Setpoint => Value::Real(self.setpoint),
            VarId::Measurement => Value::Real(self.measurement),
            id => {
                let out = self.outputs()?;
                match id {
                    VarId::U => Value::Real(out.u),
                    VarId::Error => Value::Real(out.error),
                    VarId::PTerm => Value::Real(out.p_term),
                    VarId::ITerm => Value::Real(out.i_term),
                    VarId::DTerm => Value::Real(out.d_term),
                    VarId::Saturated => Value::Boolean(out.saturated),
                    other => unreachable!("{other:?} is a parameter or an input"),
                }
            }
        })
    }

    /// Write one variable, in instance state `state`.
    pub fn set(
        &mut self,
        var: &Variable,
        value: Value,
        state: ModelState,
    ) -> Result<(), ShellError> {
        let not_settable = |reason: String| ShellError::NotSettable {
            name: var.name,
            vr: var.value_reference,
            reason,
        };
        let initialized = !matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        match var.causality {
            Causality::Output => Err(not_settable(
                "it is an output, computed by the FMU".to_string(),
            )),
            Causality::Input => {
                let Value::Real(x) = value else {
                    unreachable!("inputs are Real; the caller checked the type")
                };
                if !x.is_finite() {
                    return Err(ShellError::NotFiniteInput {
                        name: var.name,
                        value: x,
                    });
                }
                match var.id {
                    VarId::Setpoint => self.setpoint = x,
                    _ => self.measurement = x,
                }
                Ok(())
            }
            Causality::Parameter => {
                shell::check_fixed_parameter_settable(
                    var,
                    initialized,
                    state,
                    "fmi2ExitInitializationMode",
                )?;
                let mut params = self.params.clone();
                variables::set_parameter(&mut params, var.id, value)?;
                if initialized {
                    // Tunable gains during the simulation: keep the operator history.
                    if let Some(c) = self.controller.as_mut() {
                        c.set_gains(params.kp, params.ki, params.kd)?;
                    }
                } else {
                    self.controller = None;
                }
                self.params = params;
                Ok(())
            }
        }
    }

    /// `fmi2ExitInitializationMode`: the controller must be buildable from the parameters.
    pub fn exit_initialization(&mut self) -> Result<(), ShellError> {
        self.controller()?;
        self.time = self.start_time;
        Ok(())
    }

    /// `fmi2DoStep(t, h)`: commit every sample in [t, t + h) with the inputs held.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError> {
        let end = shell::check_step(self.time, self.stop_time, t, h)?;
        let k_end = self.first_sample_from(end);
        let (setpoint, measurement) = (self.setpoint, self.measurement);
        let controller = self.controller()?;
        let k = controller.sample_index();
        if k_end.saturating_sub(k) > MAX_SAMPLES_PER_STEP {
            return Err(ShellError::BadArgument(format!(
                "communicationStepSize = {} spans {} controller samples (Ts = {}); at most \
                 {MAX_SAMPLES_PER_STEP} per step",
                format_real(h),
                k_end - k,
                controller.params().ts
            )));
        }
        let mut held = None;
        while controller.sample_index() < k_end {
            held = Some(controller.commit(setpoint, measurement));
        }
        if let Some(out) = held {
            self.held = out.into();
        }
        // Never move backwards (a start inside the tolerance before the last end with a
        // tinier step): keeps the invariant sample_index == first_sample_from(time).
        self.time = end.max(self.time);
        Ok(())
    }

    /// The serialisable form of this model.
    fn to_snapshot(&self) -> ModelSnapshot {
        ModelSnapshot {
            params: self.params.clone(),
            setpoint: self.setpoint,
            measurement: self.measurement,
            controller: self.controller.as_ref().map(Controller::state),
            start_time: self.start_time,
            stop_time: self.stop_time,
            time: self.time,
            held: self.held,
        }
    }

    /// Rebuild a model from its serialised form, checking everything.
    fn restore(s: ModelSnapshot) -> Result<Self, ShellError> {
        let bad = |m: String| ShellError::BadFmuState(m);
        for (name, value) in [
            ("setpoint", s.setpoint),
            ("measurement", s.measurement),
            ("start time", s.start_time),
            ("time", s.time),
            ("u", s.held.u),
            ("error", s.held.error),
            ("p_term", s.held.p_term),
            ("i_term", s.held.i_term),
            ("d_term", s.held.d_term),
        ] {
            if !value.is_finite() {
                return Err(bad(format!("{name} = {value} is not finite")));
            }
        }
        if let Some(stop) = s.stop_time
            && !(stop.is_finite() && stop >= s.start_time)
        {
            return Err(bad(format!("stop time {stop} is invalid")));
        }
        // Parameters that were being edited before initialisation may be invalid; they are
        // checked when the controller is needed. A stored controller state must fit them.
        let controller = match s.controller {
            None => None,
            Some(state) => Some(
                Controller::from_state(s.params.with_experiment(s.start_time, s.stop_time), state)
                    .map_err(|e: StateError| {
                        bad(format!("the controller state cannot be restored: {e}"))
                    })?,
            ),
        };
        // Non-finite parameters can never be stored by set_parameter.
        let mut check = Parameters::default();
        for v in variables::VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Parameter)
        {
            if let Some(value) = variables::parameter_value(&s.params, v.id) {
                variables::set_parameter(&mut check, v.id, value)
                    .map_err(|e| bad(format!("parameter {e}")))?;
            }
        }
        let model = Model {
            params: s.params,
            setpoint: s.setpoint,
            measurement: s.measurement,
            controller,
            start_time: s.start_time,
            stop_time: s.stop_time,
            time: s.time,
            held: s.held,
        };
        // The invariant of every reachable state: the controller is at the first sample at or
        // after the current communication point.
        if let Some(c) = &model.controller {
            let expected = model.first_sample_from(model.time);
            if c.sample_index() != expected {
                return Err(bad(format!(
                    "the controller is at sample {} but time {} is at sample {expected}",
                    c.sample_index(),
                    format_real(model.time)
                )));
            }
        }
        Ok(model)
    }
}

/// The serialised form of a [`Model`].
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct ModelSnapshot {
    params: Parameters,
    setpoint: f64,
    measurement: f64,
    controller: Option<ControllerState>,
    start_time: f64,
    stop_time: Option<f64>,
    time: f64,
    held: Held,
}

/// First bytes of every serialised FMU state.
pub const STATE_MAGIC: [u8; 8] = *b"FOPIDFMU";

/// Version of the serialised FMU-state format written by this build.
///
/// Layout (postcard): `STATE_MAGIC` (8 raw bytes), version (varint u32), then the body: GUID
/// string, instance state, parameters, inputs, controller state (core `ControllerState`),
/// start/stop/current time and the held output.
pub const STATE_FORMAT_VERSION: u32 = 1;

impl Fmi2Model for Model {
    type Id = VarId;
    type Snapshot = ModelSnapshot;
    const MODEL_IDENTIFIER: &'static str = variables::MODEL_IDENTIFIER;
    const DESCRIPTION: &'static str = "Fractional-order PID controller (FOPID, PI^lambda D^mu, \
        eq. 22-23): u = Kp*e + Ki*D^-lambda e + Kd*D^mu e, sampled every Ts";
    const STATE_MAGIC: [u8; 8] = STATE_MAGIC;
    const STATE_FORMAT_VERSION: u32 = STATE_FORMAT_VERSION;

    fn guid(&self) -> String {
        variables::GUID.to_string()
    }

    fn variables(&self) -> &[Variable] {
        &variables::VARIABLES
    }

    fn by_value_reference(&self, vr: u32) -> Option<&Variable> {
        variables::by_value_reference(vr)
    }

    fn units(&self) -> &[Unit] {
        &UNITS
    }

    /// Start 0, no stop time, the default sample period Ts as the step.
    fn default_experiment(&self) -> DefaultExperiment {
        DefaultExperiment {
            start_time: 0.0,
            stop_time: None,
            step_size: Parameters::default().ts,
        }
    }

    /// The instance's own values: [`Variable::start`] unless the FMU was packaged with other
    /// start values ([`super::start_values`]).
    fn start(&self, var: &Variable) -> Option<Value> {
        match var.causality {
            Causality::Parameter => variables::parameter_value(&self.params, var.id),
            _ => var.start(),
        }
    }

    /// Every output depends directly on both inputs at the current sample (feedthrough).
    fn output_dependencies(&self, _: &Variable) -> OutputDependencies {
        OutputDependencies::AllInputs
    }

    /// The start values of `resources/start_values.txt` when the FMU has one
    /// ([`super::start_values`]), else the table's.
    fn instantiate(resources: Option<&str>) -> Result<Self, ShellError> {
        Ok(Model::with_start_values(
            super::start_values::load_start_values(resources)?,
        ))
    }

    fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> Result<(), ShellError> {
        Model::setup_experiment(self, start, stop)
    }

    fn exit_initialization(&mut self) -> Result<(), ShellError> {
        Model::exit_initialization(self)
    }

    fn initialization_summary(&self) -> String {
        let p = self.params();
        format!(
            "method {}, lambda {}, mu {}, Ts {} s, start time {} s",
            p.method.code(),
            p.lambda,
            p.mu,
            p.ts,
            self.time()
        )
    }

    fn get(&mut self, var: &Variable) -> Result<Value, ShellError> {
        Model::get(self, var)
    }

    fn set(&mut self, var: &Variable, value: Value, state: ModelState) -> Result<(), ShellError> {
        Model::set(self, var, value, state)
    }

    fn do_step(&mut self, t: f64, h: f64) -> Result<(), ShellError> {
        Model::do_step(self, t, h)
    }

    fn time(&self) -> f64 {
        Model::time(self)
    }

    fn snapshot(&self) -> ModelSnapshot {
        self.to_snapshot()
    }

    fn from_snapshot(snapshot: ModelSnapshot, state: ModelState) -> Result<Self, ShellError> {
        let model = Model::restore(snapshot)?;
        let initialized = !matches!(
            state,
            ModelState::Instantiated | ModelState::InitializationMode
        );
        if initialized && model.controller.is_none() {
            return Err(ShellError::BadFmuState(format!(
                "a state in mode {state} must carry the controller state"
            )));
        }
        Ok(model)
    }
}

/// The controller in the FMI 3.0 shell: the same model; `time` takes value reference 1000,
/// outside the table's range 0–26, so the FMI 2.0 table stays as it is.
impl crate::fmi3::Fmi3Model for Model {
    const TIME_VALUE_REFERENCE: u32 = FMI3_TIME_VALUE_REFERENCE;
}

/// Value reference of the independent variable `time` of the FMI 3.0 `FopidController.fmu`.
pub const FMI3_TIME_VALUE_REFERENCE: u32 = 1000;

/// Serialise an FMU state (instance state + model) into the versioned byte format
/// ([`shell::serialize_state`] of the controller).
pub fn serialize_state(state: ModelState, model: &Model) -> Result<Vec<u8>, ShellError> {
    shell::serialize_state(state, model)
}

/// Parse bytes written by [`serialize_state`] (of this FMU, this format version). Trailing
/// zero bytes (a master's larger buffer) are accepted; anything else is rejected.
pub fn deserialize_state(bytes: &[u8]) -> Result<(ModelState, Model), ShellError> {
    shell::deserialize_state(bytes, variables::GUID)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn var(name: &str) -> &'static Variable {
        variables::by_name(name).unwrap()
    }

    fn running(params: &[(&str, Value)]) -> Model {
        let mut m = Model::new();
        m.setup_experiment(0.0, None).unwrap();
        for (name, value) in params {
            m.set(var(name), *value, ModelState::Instantiated).unwrap();
        }
        m.exit_initialization().unwrap();
        m
    }

    /// A [`running`] model after `steps` steps of 1 ms with setpoint 1.
    fn stepped(params: &[(&str, Value)], steps: usize) -> Model {
        let mut m = running(params);
        m.set(var("setpoint"), Value::Real(1.0), ModelState::StepComplete)
            .unwrap();
        for k in 0..steps {
            m.do_step(k as f64 * 1e-3, 1e-3).unwrap();
        }
        m
    }

    fn u(m: &mut Model) -> f64 {
        match m.get(var("u")).unwrap() {
            Value::Real(x) => x,
            other => panic!("{other:?}"),
        }
    }

    #[test]
    fn step_between_samples_holds_the_last_committed_output() {
        // Pure integrator (λ = 1, GL backward rectangle): the sum of Ts·e over the committed
        // samples, exact in binary for Ts = 0.25.
        let mut m = running(&[
            ("Kp", Value::Real(0.0)),
            ("Ki", Value::Real(1.0)),
            ("Ts", Value::Real(0.25)),
        ]);
        m.set(var("setpoint"), Value::Real(1.0), ModelState::StepComplete)
            .unwrap();
        assert_eq!(u(&mut m), 0.25); // sample 0 at t = 0
        m.do_step(0.0, 0.125).unwrap(); // commits sample 0, now at t = 0.125 (between)
        m.set(var("setpoint"), Value::Real(7.0), ModelState::StepComplete)
            .unwrap();
        assert_eq!(u(&mut m), 0.25, "held between samples");
        m.do_step(0.125, 0.125).unwrap(); // no sample in [0.125, 0.25)
        assert_eq!(
            u(&mut m),
            0.25 + 0.25 * 7.0,
            "sample 1 at t = 0.25, feedthrough"
        );
        m.do_step(0.25, 0.5).unwrap(); // samples 1 and 2
        assert_eq!(u(&mut m), 0.25 + 3.0 * 0.25 * 7.0);
    }

    #[test]
    fn serialized_state_round_trips_and_garbage_is_rejected() {
        let mut m = stepped(
            &[("Ki", Value::Real(0.5)), ("lambda", Value::Real(0.5))],
            50,
        );
        let bytes = serialize_state(ModelState::StepComplete, &m).unwrap();
        let (state, mut restored) = deserialize_state(&bytes).unwrap();
        assert_eq!(state, ModelState::StepComplete);
        assert_eq!(u(&mut restored).to_bits(), u(&mut m).to_bits());
        for cut in [0, 7, 9, bytes.len() / 2, bytes.len() - 1] {
            assert!(deserialize_state(&bytes[..cut]).is_err(), "cut at {cut}");
        }
        // A state after initialisation without a controller is inconsistent.
        let hollow = serialize_state(ModelState::StepComplete, &Model::new()).unwrap();
        let e = deserialize_state(&hollow).unwrap_err().to_string();
        assert!(e.contains("must carry the controller state"), "{e}");
        let mut versioned = bytes.clone();
        versioned[8] = 2;
        let e = deserialize_state(&versioned).unwrap_err().to_string();
        assert!(e.contains("version 2"), "{e}");
    }

    /// The format has no checksum (postcard: raw little-endian f64s, varint integers and
    /// lengths, one-byte enum tags and Option/bool flags), so a flip inside a float payload —
    /// an input, a parameter, a time, a history value — can spell another valid state. Such a
    /// flip must be taken as exactly what the bytes say: the restored model serialises back to
    /// the flipped bytes (nothing misread, nothing dropped) and, when it is a running state,
    /// keeps stepping. Every other flip must be refused with the documented error,
    /// [`ShellError::BadFmuState`] (what `fmi2DeSerializeFMUstate` reports with fmi2Error).
    #[test]
    fn every_single_bit_flip_of_a_state_is_rejected_or_restores_cleanly() {
        let m = stepped(
            &[("Ki", Value::Real(0.5)), ("lambda", Value::Real(1.135))],
            30,
        );
        let bytes = serialize_state(ModelState::StepComplete, &m).unwrap();
        let (mut accepted, mut rejected) = (0, 0);
        for i in 0..bytes.len() {
            for bit in 0..8 {
                let mut flipped = bytes.clone();
                flipped[i] ^= 1 << bit;
                match deserialize_state(&flipped) {
                    Err(ShellError::BadFmuState(message)) => {
                        assert!(!message.is_empty(), "byte {i} bit {bit}");
                        rejected += 1;
                    }
                    Err(other) => panic!("byte {i} bit {bit}: not BadFmuState: {other:?}"),
                    Ok((state, mut restored)) => {
                        // The signature and the one-byte version varint carry no payload.
                        assert!(i > STATE_MAGIC.len(), "header byte {i} bit {bit} accepted");
                        accepted += 1;
                        assert_eq!(
                            serialize_state(state, &restored).unwrap(),
                            flipped,
                            "byte {i} bit {bit}: accepted but not read as written"
                        );
                        if state == ModelState::StepComplete {
                            let t = restored.time();
                            restored.get(var("u")).unwrap();
                            restored
                                .do_step(t, 1e-3)
                                .unwrap_or_else(|e| panic!("byte {i} bit {bit}: {e}"));
                        }
                    }
                }
            }
        }
        println!(
            "{} bit flips: {accepted} accepted, {rejected} rejected",
            bytes.len() * 8
        );
        assert_eq!(bytes[STATE_MAGIC.len()], STATE_FORMAT_VERSION as u8);
        assert!(rejected >= 9 * 8, "{rejected}");
        assert_eq!(accepted + rejected, bytes.len() * 8);
    }
}
