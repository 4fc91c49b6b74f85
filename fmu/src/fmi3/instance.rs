//! One FMI 3.0 Co-Simulation instance of `FopidController`, without FFI: identity, logging,
//! the state machine ([`super::state`]), the controller model and the FMU states it handed out.
//!
//! The behaviour (parameters, inputs, sampling, feedthrough, limits, the FMU-state payload) is
//! the FMI 2.0 FMU's [`Model`], unchanged, so both FMUs compute the same numbers to the bit.
//! This type adds what FMI 3.0 does differently: instantiation arguments, the state table and
//! its error rule (fmi3Error → Terminated), typed getters/setters with `nValues`, the
//! independent variable `time`, fmi3DoStep's out-arguments and per-element dependencies.
//!
//! The `fopid-controller-fmi3` crate turns C pointers into the slices and strings taken here
//! and exports the `fmi3*` symbols; everything that can be decided without `unsafe` is here.

use std::collections::HashMap;
use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::description::{TIME_NAME, TIME_VALUE_REFERENCE, output_dependencies, type_name};
use super::state::{Fmi3State, Function};
use super::types::{
    fmi3DependencyKind, fmi3Dependent, fmi3Error, fmi3OK, fmi3Status, fmi3ValueReference,
};
use crate::controller::model::{self, Model, ShellError};
use crate::controller::model_description::format_real;
use crate::controller::variables::{
    self, Causality, GUID, LOG_CATEGORIES, MODEL_IDENTIFIER, Value, Variable,
};
use crate::fmi2::shell::{check_fixed_parameter_settable, check_stop_time};

/// Log category of mode changes and FMU-state events.
pub const LOG_EVENTS: &str = "logEvents";
/// Log category of every call that returns fmi3Error.
pub const LOG_STATUS_ERROR: &str = "logStatusError";

/// Where an instance's log messages go: the importer's `fmi3LogMessageCallback` in the C
/// shell, a recorder in tests. `message` is final text (FMI 3.0's logger is not variadic).
pub trait LogSink: Send {
    /// Deliver one message.
    fn log(&self, status: fmi3Status, category: &str, message: &str);
}

/// An error of an FMI 3.0 call, shown to the importer through the logger. The messages name
/// the offending variable, value reference or argument.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Fmi3Error {
    /// The call is not allowed in the current state.
    #[error("Illegal call sequence: {function} is not allowed in state {state}{}", .reason.map(|r| format!(" ({r})")).unwrap_or_default())]
    IllegalCallSequence {
        /// C name of the function.
        function: &'static str,
        /// The instance's state.
        state: Fmi3State,
        /// Why the function is never legal for this FMU, if it is not.
        reason: Option<&'static str>,
    },
    /// A NULL pointer where the standard requires a valid one.
    #[error("argument {argument} is NULL{detail}")]
    NullPointer {
        /// Argument name as in the standard.
        argument: &'static str,
        /// Context (e.g. the array length).
        detail: String,
    },
    /// A pointer that is not aligned for its type.
    #[error("argument {argument} is not aligned for its type")]
    Misaligned {
        /// Argument name as in the standard.
        argument: &'static str,
    },
    /// No variable of the requested type has this value reference.
    #[error("unknown value reference {vr}{hint}")]
    UnknownValueReference {
        /// The value reference.
        vr: fmi3ValueReference,
        /// What it actually is, or that nothing has it.
        hint: String,
    },
    /// A variable that cannot be set now.
    #[error("{name} (value reference {vr}) cannot be set: {reason}")]
    NotSettable {
        /// Variable name.
        name: &'static str,
        /// Value reference.
        vr: fmi3ValueReference,
        /// Why.
        reason: String,
    },
    /// An argument outside its valid range (array lengths, step sizes, instantiation flags).
    #[error("{0}")]
    BadArgument(String),
    /// An FMU-state handle that is not a live state of this instance.
    #[error("FMU state rejected: {0}")]
    BadFmuState(String),
    /// A feature this FMU does not provide.
    #[error("not supported by FopidController: {0}")]
    Unsupported(&'static str),
    /// An error of the shared controller model (parameters, inputs, timing, FMU-state bytes).
    #[error(transparent)]
    Model(#[from] ShellError),
    /// A panic inside the FMU (a bug); the instance is put in state Terminated.
    #[error("internal error (caught panic): {0}")]
    Panic(String),
}

/// An in-memory FMU state (`fmi3FMUState` points at one of these, owned by the instance).
#[derive(Debug, Clone)]
pub struct SavedState {
    /// The state machine state at the time of the snapshot.
    pub state: Fmi3State,
    /// The model at that time.
    pub model: Model,
}

/// The arguments of `fmi3InstantiateCoSimulation`, as Rust values.
#[derive(Debug, Clone, Copy)]
pub struct CoSimulationArgs<'a> {
    /// `instanceName` (None = NULL).
    pub instance_name: Option<&'a str>,
    /// `instantiationToken` (None = NULL).
    pub instantiation_token: Option<&'a str>,
    /// `resourcePath` (None = NULL: no resources, which this FMU does not need).
    pub resource_path: Option<&'a str>,
    /// `loggingOn`.
    pub logging_on: bool,
    /// `eventModeUsed` (must be false: `hasEventMode="false"`).
    pub event_mode_used: bool,
    /// `earlyReturnAllowed` (accepted; this FMU never returns early).
    pub early_return_allowed: bool,
    /// `requiredIntermediateVariables` (must be empty: no variable has intermediateUpdate).
    pub required_intermediate_variables: &'a [fmi3ValueReference],
}

/// An FMI 3.0 Co-Simulation instance.
pub struct Instance {
    name: String,
    resource_path: Option<String>,
    logger: Box<dyn LogSink>,
    log_events: bool,
    log_errors: bool,
    state: Fmi3State,
    model: Model,
    /// stopTime of fmi3EnterInitializationMode, if defined (checked by fmi3DoStep).
    stop_time: Option<f64>,
    fmu_states: HashMap<usize, Box<SavedState>>,
}

impl std::fmt::Debug for Instance {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("state", &self.state)
            .field("time", &self.model.time())
            .field("fmu_states", &self.fmu_states.len())
            .finish_non_exhaustive()
    }
}

/// The text of a caught panic.
fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Log why an instantiation function returned NULL (always: FMI 3.0 §2.3.1 requires the
/// reason whenever NULL is returned, whatever `loggingOn`).
fn refuse(logger: &dyn LogSink, function: &str, message: &str) -> Option<Instance> {
    logger.log(
        fmi3Error,
        LOG_STATUS_ERROR,
        &format!("{function}: {message}"),
    );
    None
}

/// Log that `fmi3InstantiateModelExchange` or `fmi3InstantiateScheduledExecution` is not
/// available (the FMU has only a `<CoSimulation>` element); the caller returns NULL.
pub fn refuse_interface(logger: &dyn LogSink, function: &str, interface: &str) {
    refuse(
        logger,
        function,
        &format!(
            "{MODEL_IDENTIFIER} is a Co-Simulation FMU: its modelDescription.xml has no \
             <{interface}> element (use fmi3InstantiateCoSimulation)"
        ),
    );
}

/// The variable of FMI 3.0 type `ty` with value reference `vr`.
fn lookup(vr: fmi3ValueReference, ty: &'static str) -> Result<&'static Variable, Fmi3Error> {
    match variables::by_value_reference(vr) {
        Some(v) if type_name(v.var_type) == ty => Ok(v),
        Some(v) => Err(Fmi3Error::UnknownValueReference {
            vr,
            hint: format!(
                ": it is not of type {ty} (value reference {vr} is the {} variable {})",
                type_name(v.var_type),
                v.name
            ),
        }),
        None if vr == TIME_VALUE_REFERENCE => Err(Fmi3Error::UnknownValueReference {
            vr,
            hint: format!(
                ": it is not of type {ty} (value reference {vr} is the Float64 variable \
                 {TIME_NAME})"
            ),
        }),
        None => Err(Fmi3Error::UnknownValueReference {
            vr,
            hint: format!(": {MODEL_IDENTIFIER} has no {ty} variable with this value reference"),
        }),
    }
}

/// Every variable of this FMU is a scalar, so `nValues` must equal `nValueReferences`.
fn check_counts(n_value_references: usize, n_values: usize) -> Result<(), Fmi3Error> {
    if n_values != n_value_references {
        return Err(Fmi3Error::BadArgument(format!(
            "nValues = {n_values} but the {n_value_references} value references need \
             {n_value_references} values (every variable of {MODEL_IDENTIFIER} is a scalar)"
        )));
    }
    Ok(())
}

fn real_of(value: Value) -> f64 {
    match value {
        Value::Real(x) => x,
        other => unreachable!("a Float64 variable gave {other:?}"),
    }
}

fn integer_of(value: Value) -> i32 {
    match value {
        Value::Integer(n) => n,
        other => unreachable!("an Int32 variable gave {other:?}"),
    }
}

fn boolean_of(value: Value) -> bool {
    match value {
        Value::Boolean(b) => b,
        other => unreachable!("a Boolean variable gave {other:?}"),
    }
}

impl Instance {
    /// `fmi3InstantiateCoSimulation`: a new instance in state Instantiated, or None (with the
    /// reason logged to `logger`) for a NULL/blank name, a NULL or foreign instantiation
    /// token, `eventModeUsed`, or required intermediate variables.
    pub fn instantiate_co_simulation(
        args: CoSimulationArgs<'_>,
        logger: Box<dyn LogSink>,
    ) -> Option<Instance> {
        const F: &str = "fmi3InstantiateCoSimulation";
        let Some(name) = args.instance_name.filter(|n| !n.trim().is_empty()) else {
            return refuse(
                &*logger,
                F,
                "instanceName is NULL, empty or only white space",
            );
        };
        let Some(token) = args.instantiation_token else {
            return refuse(&*logger, F, "instantiationToken is NULL");
        };
        if token != GUID {
            return refuse(
                &*logger,
                F,
                &format!(
                    "instantiationToken \"{token}\" does not match the token of this binary \
                     \"{GUID}\" (modelDescription.xml and binary come from different builds)"
                ),
            );
        }
        if args.event_mode_used {
            return refuse(
                &*logger,
                F,
                "eventModeUsed = true, but FopidController has no Event Mode \
                 (hasEventMode=\"false\")",
            );
        }
        if let Some(&vr) = args.required_intermediate_variables.first() {
            return refuse(
                &*logger,
                F,
                &format!(
                    "requiredIntermediateVariables lists value reference {vr}, but no variable \
                     of {MODEL_IDENTIFIER} has intermediateUpdate=\"true\" \
                     (providesIntermediateUpdate=\"false\")"
                ),
            );
        }
        let inst = Instance {
            name: name.to_string(),
            resource_path: args.resource_path.map(str::to_string),
            logger,
            log_events: args.logging_on,
            log_errors: args.logging_on,
            state: Fmi3State::Instantiated,
            model: Model::new(),
            stop_time: None,
            fmu_states: HashMap::new(),
        };
        inst.log_event(&format!(
            "{F}: instance \"{name}\" of {MODEL_IDENTIFIER} created (resources: {}, early \
             return {})",
            inst.resource_path.as_deref().unwrap_or("none"),
            if args.early_return_allowed {
                "allowed but never used"
            } else {
                "not allowed"
            }
        ));
        Some(inst)
    }

    /// The instance name given at instantiation.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The state machine state.
    pub fn state(&self) -> Fmi3State {
        self.state
    }

    /// The controller model.
    pub fn model(&self) -> &Model {
        &self.model
    }

    /// Log under category `logEvents` (if enabled).
    pub fn log_event(&self, message: &str) {
        if self.log_events {
            self.logger.log(fmi3OK, LOG_EVENTS, message);
        }
    }

    /// Log an error under `logStatusError` (if enabled).
    pub fn log_error(&self, message: &str) {
        if self.log_errors {
            self.logger.log(fmi3Error, LOG_STATUS_ERROR, message);
        }
    }

    /// Run `body` as FMI function `function`: check the state table, catch panics, and on any
    /// error log `"<function>: <reason>"` (or the illegal-call-sequence message), put the
    /// instance into Terminated (FMI 3.0 §2.3.1) and return fmi3Error.
    pub fn run(
        &mut self,
        function: Function,
        body: impl FnOnce(&mut Instance) -> Result<(), Fmi3Error>,
    ) -> fmi3Status {
        let outcome = catch_unwind(AssertUnwindSafe(|| {
            if !function.allowed_in(self.state) {
                return Err(Fmi3Error::IllegalCallSequence {
                    function: function.name(),
                    state: self.state,
                    reason: function.never_reason(),
                });
            }
            body(self)
        }));
        let error = match outcome {
            Ok(Ok(())) => return fmi3OK,
            Ok(Err(error)) => error,
            Err(payload) => Fmi3Error::Panic(panic_message(payload)),
        };
        let message = match error {
            Fmi3Error::IllegalCallSequence { .. } => error.to_string(),
            _ => format!("{}: {error}", function.name()),
        };
        self.state = Fmi3State::Terminated;
        let _ = catch_unwind(AssertUnwindSafe(|| self.log_error(&message)));
        fmi3Error
    }

    /// `fmi3SetDebugLogging`: with no categories, `logging_on` applies to all of them; with
    /// categories and `logging_on`, exactly those are on; with categories and not
    /// `logging_on`, those are switched off. An unknown category is an error naming it.
    pub fn set_debug_logging(
        &mut self,
        logging_on: bool,
        categories: &[Option<&CStr>],
    ) -> Result<(), Fmi3Error> {
        let mut listed = (false, false);
        for (i, category) in categories.iter().enumerate() {
            let Some(category) = category else {
                return Err(Fmi3Error::NullPointer {
                    argument: "categories",
                    detail: format!(" at index {i}"),
                });
            };
            match category.to_bytes() {
                b"logEvents" => listed.0 = true,
                b"logStatusError" => listed.1 = true,
                other => {
                    let names: Vec<_> = LOG_CATEGORIES.iter().map(|(n, _)| *n).collect();
                    return Err(Fmi3Error::BadArgument(format!(
                        "unknown log category \"{}\" at index {i} (known: {})",
                        String::from_utf8_lossy(other),
                        names.join(", ")
                    )));
                }
            }
        }
        if categories.is_empty() {
            (self.log_events, self.log_errors) = (logging_on, logging_on);
        } else if logging_on {
            (self.log_events, self.log_errors) = listed;
        } else {
            self.log_events &= !listed.0;
            self.log_errors &= !listed.1;
        }
        Ok(())
    }

    /// `fmi3EnterInitializationMode`: the experiment (samples at startTime + k·Ts, optional
    /// stop time); the tolerance is ignored (the controller is a discrete-time system).
    pub fn enter_initialization_mode(
        &mut self,
        tolerance: Option<f64>,
        start_time: f64,
        stop_time: Option<f64>,
    ) -> Result<(), Fmi3Error> {
        let _ = tolerance;
        self.model.setup_experiment(start_time, stop_time)?;
        self.stop_time = stop_time;
        self.state = Fmi3State::InitializationMode;
        self.log_event(&format!(
            "fmi3EnterInitializationMode: start time {} s, stop time {}",
            format_real(start_time),
            stop_time.map_or("undefined".to_string(), |t| format!("{} s", format_real(t)))
        ));
        Ok(())
    }

    /// `fmi3ExitInitializationMode`: builds the controller (invalid parameters are reported
    /// here with the core's message naming the parameter) and enters Step Mode.
    pub fn exit_initialization_mode(&mut self) -> Result<(), Fmi3Error> {
        self.model.exit_initialization()?;
        self.state = Fmi3State::StepMode;
        let p = self.model.params();
        self.log_event(&format!(
            "fmi3ExitInitializationMode: method {}, lambda {}, mu {}, Ts {} s, start time {} s",
            p.method.code(),
            p.lambda,
            p.mu,
            p.ts,
            self.model.time()
        ));
        Ok(())
    }

    /// `fmi3Terminate`.
    pub fn terminate(&mut self) -> Result<(), Fmi3Error> {
        self.state = Fmi3State::Terminated;
        self.log_event(&format!("fmi3Terminate at t = {}", self.model.time()));
        Ok(())
    }

    /// `fmi3Reset`: back to Instantiated with every start value (FMU states stay valid).
    pub fn reset(&mut self) -> Result<(), Fmi3Error> {
        self.state = Fmi3State::Instantiated;
        self.model = Model::new();
        self.stop_time = None;
        self.log_event("fmi3Reset");
        Ok(())
    }

    /// Read one variable (outputs are computed for the current sample from the current
    /// inputs, exactly as in the FMI 2.0 FMU).
    fn get(&mut self, var: &'static Variable) -> Result<Value, Fmi3Error> {
        if self.state == Fmi3State::Instantiated && var.causality == Causality::Output {
            return Err(Fmi3Error::BadArgument(format!(
                "{} (value reference {}) is an output with initial=\"calculated\": it has no \
                 value before fmi3EnterInitializationMode",
                var.name, var.value_reference
            )));
        }
        Ok(self.model.get(var)?)
    }

    /// Write one variable: inputs (finite only) and parameters before the end of
    /// initialisation; in Step Mode inputs and the tunable gains `Kp`, `Ki`, `Kd`.
    fn set(&mut self, var: &'static Variable, value: Value) -> Result<(), Fmi3Error> {
        check_fixed_parameter_settable(
            var,
            self.state.initialized(),
            self.state,
            "fmi3ExitInitializationMode",
        )?;
        Ok(self.model.set(var, value, self.state.to_payload())?)
    }

    /// `fmi3GetFloat64`; the independent variable `time` reads the current communication point.
    pub fn get_float64(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &mut [f64],
    ) -> Result<(), Fmi3Error> {
        check_counts(vrs.len(), values.len())?;
        for (&vr, slot) in vrs.iter().zip(values) {
            *slot = if vr == TIME_VALUE_REFERENCE {
                self.model.time()
            } else {
                real_of(self.get(lookup(vr, "Float64")?)?)
            };
        }
        Ok(())
    }

    /// `fmi3GetInt32`.
    pub fn get_int32(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &mut [i32],
    ) -> Result<(), Fmi3Error> {
        check_counts(vrs.len(), values.len())?;
        for (&vr, slot) in vrs.iter().zip(values) {
            *slot = integer_of(self.get(lookup(vr, "Int32")?)?);
        }
        Ok(())
    }

    /// `fmi3GetBoolean`.
    pub fn get_boolean(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &mut [bool],
    ) -> Result<(), Fmi3Error> {
        check_counts(vrs.len(), values.len())?;
        for (&vr, slot) in vrs.iter().zip(values) {
            *slot = boolean_of(self.get(lookup(vr, "Boolean")?)?);
        }
        Ok(())
    }

    /// `fmi3SetFloat64`: inputs must be finite (NaN/Inf is refused naming the input), so are
    /// parameters; the independent variable cannot be set.
    pub fn set_float64(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &[f64],
    ) -> Result<(), Fmi3Error> {
        check_counts(vrs.len(), values.len())?;
        for (&vr, &x) in vrs.iter().zip(values) {
            if vr == TIME_VALUE_REFERENCE {
                return Err(Fmi3Error::NotSettable {
                    name: TIME_NAME,
                    vr,
                    reason: "it is the independent variable; only fmi3DoStep advances it"
                        .to_string(),
                });
            }
            self.set(lookup(vr, "Float64")?, Value::Real(x))?;
        }
        Ok(())
    }

    /// `fmi3SetInt32`.
    pub fn set_int32(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &[i32],
    ) -> Result<(), Fmi3Error> {
        check_counts(vrs.len(), values.len())?;
        for (&vr, &n) in vrs.iter().zip(values) {
            self.set(lookup(vr, "Int32")?, Value::Integer(n))?;
        }
        Ok(())
    }

    /// `fmi3SetBoolean`.
    pub fn set_boolean(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &[bool],
    ) -> Result<(), Fmi3Error> {
        check_counts(vrs.len(), values.len())?;
        for (&vr, &b) in vrs.iter().zip(values) {
            self.set(lookup(vr, "Boolean")?, Value::Boolean(b))?;
        }
        Ok(())
    }

    /// The end of every getter/setter of a type this FMU has no variable of (Float32, the
    /// other integer widths, String, Binary, Clock, and the clock interval/shift functions):
    /// the first value reference, if any, is unknown for that type.
    pub fn no_variables_of_type(
        &self,
        type_name: &'static str,
        vrs: &[fmi3ValueReference],
    ) -> Result<(), Fmi3Error> {
        match vrs.first() {
            Some(&vr) => Err(lookup(vr, type_name)
                .expect_err("FopidController has only Float64, Int32 and Boolean variables")),
            None => Ok(()),
        }
    }

    /// The unknown `vr` of the dependency functions: an output (the only unknowns of this
    /// Co-Simulation FMU besides their initial values).
    fn dependent(vr: fmi3ValueReference) -> Result<&'static Variable, Fmi3Error> {
        match variables::by_value_reference(vr) {
            Some(v) if v.causality == Causality::Output => Ok(v),
            Some(v) => Err(Fmi3Error::BadArgument(format!(
                "value reference {vr} is the {} {}, not an output: dependencies are defined for \
                 outputs (the unknowns of <ModelStructure>)",
                v.causality.as_str(),
                v.name
            ))),
            None => Err(Fmi3Error::UnknownValueReference {
                vr,
                hint: format!(": {MODEL_IDENTIFIER} has no output with this value reference"),
            }),
        }
    }

    /// `fmi3GetNumberOfVariableDependencies` of an output: its direct dependencies on the
    /// inputs (both of them, as in `<ModelStructure>`).
    pub fn number_of_variable_dependencies(
        &self,
        vr: fmi3ValueReference,
    ) -> Result<usize, Fmi3Error> {
        Self::dependent(vr)?;
        Ok(output_dependencies().len())
    }

    /// `fmi3GetVariableDependencies` of an output: element indices 0 (scalars), the inputs'
    /// value references, kind fmi3Dependent. The four arrays must hold `nDependencies` =
    /// [`number_of_variable_dependencies`](Self::number_of_variable_dependencies) entries.
    pub fn variable_dependencies(
        &self,
        vr: fmi3ValueReference,
        element_indices_of_dependent: &mut [usize],
        independents: &mut [fmi3ValueReference],
        element_indices_of_independents: &mut [usize],
        dependency_kinds: &mut [fmi3DependencyKind],
    ) -> Result<(), Fmi3Error> {
        let dependent = Self::dependent(vr)?;
        let dependencies = output_dependencies();
        if independents.len() != dependencies.len() {
            return Err(Fmi3Error::BadArgument(format!(
                "nDependencies = {} but {} depends on {} variables (see \
                 fmi3GetNumberOfVariableDependencies)",
                independents.len(),
                dependent.name,
                dependencies.len()
            )));
        }
        for (i, independent) in dependencies.into_iter().enumerate() {
            element_indices_of_dependent[i] = 0;
            independents[i] = independent;
            element_indices_of_independents[i] = 0;
            dependency_kinds[i] = fmi3Dependent;
        }
        Ok(())
    }

    /// `fmi3DoStep(t, h)`: commit every controller sample in [t, t + h) with the inputs held
    /// (the FMI 2.0 model's step, unchanged). Returns `lastSuccessfulTime` = t + h; the FMU
    /// never needs event handling, never asks to terminate and never returns early.
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<f64, Fmi3Error> {
        check_stop_time(t + h, self.stop_time, "fmi3EnterInitializationMode")?;
        self.model.do_step(t, h)?;
        Ok(self.model.time())
    }

    /// `fmi3GetFMUState`: snapshot of the whole instance; `existing` = 0 makes a new state,
    /// a live state of this instance is overwritten in place. Returns the handle.
    pub fn get_fmu_state(&mut self, existing: usize) -> Result<usize, Fmi3Error> {
        let saved = SavedState {
            state: self.state,
            model: self.model.clone(),
        };
        let handle = if existing != 0 {
            let slot = self.fmu_states.get_mut(&existing).ok_or_else(|| {
                Fmi3Error::BadFmuState(format!(
                    "*FMUState = {existing:#x} is neither NULL nor a live FMU state of this \
                     instance"
                ))
            })?;
            **slot = saved;
            existing
        } else {
            self.register_state(saved)
        };
        self.log_event(&format!("fmi3GetFMUState at t = {}", self.model.time()));
        Ok(handle)
    }

    /// Take ownership of a state and return its handle (its address, unique while it lives).
    fn register_state(&mut self, saved: SavedState) -> usize {
        let boxed = Box::new(saved);
        let address = &*boxed as *const SavedState as usize;
        self.fmu_states.insert(address, boxed);
        address
    }

    /// A live FMU state of this instance.
    fn saved_state(&self, handle: usize) -> Result<&SavedState, Fmi3Error> {
        self.fmu_states.get(&handle).map(|b| &**b).ok_or_else(|| {
            Fmi3Error::BadFmuState(format!(
                "FMUState {handle:#x} is not a live FMU state of this instance (never returned \
                 by fmi3GetFMUState/fmi3DeserializeFMUState, or already freed)"
            ))
        })
    }

    /// `fmi3SetFMUState`: restore a state handed out by this instance (state and model).
    pub fn set_fmu_state(&mut self, handle: usize) -> Result<(), Fmi3Error> {
        let saved = self.saved_state(handle)?.clone();
        self.state = saved.state;
        self.model = saved.model;
        self.log_event(&format!(
            "fmi3SetFMUState: state {} at t = {}",
            self.state,
            self.model.time()
        ));
        Ok(())
    }

    /// `fmi3FreeFMUState`: release a state (handle 0 = NULL is ignored).
    pub fn free_fmu_state(&mut self, handle: usize) -> Result<(), Fmi3Error> {
        if handle == 0 {
            return Ok(());
        }
        self.saved_state(handle)?;
        self.fmu_states.remove(&handle);
        Ok(())
    }

    /// The bytes of a state in the FMI 2.0 FMU's versioned format
    /// ([`model::serialize_state`]), with the state mapped by [`Fmi3State::to_payload`].
    pub fn serialize_fmu_state(&self, handle: usize) -> Result<Vec<u8>, Fmi3Error> {
        let saved = self.saved_state(handle)?;
        Ok(model::serialize_state(
            saved.state.to_payload(),
            &saved.model,
        )?)
    }

    /// `fmi3DeserializeFMUState`: parse and check bytes (signature, format version, token,
    /// every value; garbage is an error with the reason) into a state; `existing` = 0 makes a
    /// new state, a live one is overwritten. Returns the handle.
    pub fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        existing: usize,
    ) -> Result<usize, Fmi3Error> {
        let (state, model) = model::deserialize_state(bytes)?;
        let saved = SavedState {
            state: Fmi3State::from_payload(state)?,
            model,
        };
        Ok(match self.fmu_states.get_mut(&existing) {
            Some(live) => {
                **live = saved;
                existing
            }
            None => self.register_state(saved),
        })
    }
}

#[cfg(test)]
mod tests;
