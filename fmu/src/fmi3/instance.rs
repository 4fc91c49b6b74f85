//! One FMI 3.0 Co-Simulation instance of a model ([`Fmi3Model`]), without FFI: identity,
//! logging, the state machine ([`super::state`]), the model and the FMU states it handed out.
//!
//! The behaviour (parameters, inputs, sampling, feedthrough, limits, the FMU-state payload) is
//! the model's FMI 2.0 behaviour, unchanged, so both FMUs of a model compute the same numbers
//! to the bit. This type adds what FMI 3.0 does differently: instantiation arguments, the state
//! table and its error rule (fmi3Error → Terminated), typed getters/setters with `nValues`, the
//! independent variable `time`, fmi3DoStep's out-arguments and per-element dependencies.
//!
//! [`crate::export_fmi3!`] turns C pointers into the slices and strings taken here and exports
//! the `fmi3*` symbols; everything that can be decided without `unsafe` is here.

use std::ffi::CStr;
use std::panic::{AssertUnwindSafe, catch_unwind};

use super::TIME_NAME;
use super::description::{output_dependencies, type_name};
pub use super::error::Fmi3Error;
use super::model::{Fmi3Model, resource_uri};
use super::state::{Fmi3State, Function};
use super::types::{
    fmi3DependencyKind, fmi3Dependent, fmi3Error, fmi3OK, fmi3Status, fmi3ValueReference,
};
use crate::fmi2::description::{Causality, Value, Variable, format_real};
use crate::fmi2::instance::listed_log_categories;
use crate::fmi2::shell::{
    ShellError, check_fixed_parameter_settable, check_stop_time, deserialize_state, panic_message,
    serialize_state, variable_of_type, wrong_type_hint,
};
use crate::fmu_states::{FmuStates, StateNames};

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

/// An in-memory FMU state (`fmi3FMUState` points at one of these, owned by the instance).
pub type SavedState<M> = crate::fmu_states::SavedState<Fmi3State, M>;

/// FMI 3.0's spelling of the FMU-state names in messages.
static STATE_NAMES: StateNames = StateNames {
    handle: "FMUState",
    get: "fmi3GetFMUState",
    deserialize: "fmi3DeserializeFMUState",
};

/// The arguments of `fmi3InstantiateCoSimulation`, as Rust values.
#[derive(Debug, Clone, Copy)]
pub struct CoSimulationArgs<'a> {
    /// `instanceName` (None = NULL).
    pub instance_name: Option<&'a str>,
    /// `instantiationToken` (None = NULL).
    pub instantiation_token: Option<&'a str>,
    /// `resourcePath` (None = NULL: no resources).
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

/// An FMI 3.0 Co-Simulation instance of model `M`.
pub struct Instance<M: Fmi3Model> {
    name: String,
    resource_path: Option<String>,
    logger: Box<dyn LogSink>,
    log_events: bool,
    log_errors: bool,
    state: Fmi3State,
    model: M,
    /// stopTime of fmi3EnterInitializationMode, if defined (checked by fmi3DoStep).
    stop_time: Option<f64>,
    fmu_states: FmuStates<Fmi3State, M>,
}

impl<M: Fmi3Model> std::fmt::Debug for Instance<M> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Instance")
            .field("name", &self.name)
            .field("state", &self.state)
            .field("time", &self.model.time())
            .field("fmu_states", &self.fmu_states.len())
            .finish_non_exhaustive()
    }
}

/// Log why an instantiation function returned NULL (always: FMI 3.0 §2.3.1 requires the
/// reason whenever NULL is returned, whatever `loggingOn`).
fn refuse<M: Fmi3Model>(
    logger: &dyn LogSink,
    function: &str,
    message: &str,
) -> Option<Instance<M>> {
    logger.log(
        fmi3Error,
        LOG_STATUS_ERROR,
        &format!("{function}: {message}"),
    );
    None
}

/// Log that `fmi3InstantiateModelExchange` or `fmi3InstantiateScheduledExecution` is not
/// available (the FMU has only a `<CoSimulation>` element); the caller returns NULL.
pub fn refuse_interface<M: Fmi3Model>(logger: &dyn LogSink, function: &str, interface: &str) {
    refuse::<M>(
        logger,
        function,
        &format!(
            "{} is a Co-Simulation FMU: its modelDescription.xml has no \
             <{interface}> element (use fmi3InstantiateCoSimulation)",
            M::MODEL_IDENTIFIER
        ),
    );
}

/// The variable of FMI 3.0 type `ty` with value reference `vr` in `model`'s table.
fn lookup<M: Fmi3Model>(
    model: &M,
    vr: fmi3ValueReference,
    ty: &'static str,
) -> Result<Variable<M::Id>, Fmi3Error> {
    let found = if vr == M::TIME_VALUE_REFERENCE && model.by_value_reference(vr).is_none() {
        Err(wrong_type_hint(ty, vr, "Float64", TIME_NAME))
    } else {
        variable_of_type(model, vr, ty, type_name)
    };
    found.map_err(|hint| Fmi3Error::UnknownValueReference { vr, hint })
}

/// Every variable of the shell's models is a scalar, so `nValues` must equal
/// `nValueReferences`.
fn check_counts<M: Fmi3Model>(n_value_references: usize, n_values: usize) -> Result<(), Fmi3Error> {
    if n_values != n_value_references {
        return Err(Fmi3Error::Model(ShellError::BadArgument(format!(
            "nValues = {n_values} but the {n_value_references} value references need \
             {n_value_references} values (every variable of {} is a scalar)",
            M::MODEL_IDENTIFIER
        ))));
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

impl<M: Fmi3Model> Instance<M> {
    /// `fmi3InstantiateCoSimulation`: a new instance in state Instantiated, or None (with the
    /// reason logged to `logger`) for a NULL/blank name, a NULL or foreign instantiation
    /// token, `eventModeUsed`, required intermediate variables, or a model that cannot be
    /// instantiated (e.g. unreadable resources).
    pub fn instantiate_co_simulation(
        args: CoSimulationArgs<'_>,
        logger: Box<dyn LogSink>,
    ) -> Option<Instance<M>> {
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
        let resources = args.resource_path.map(resource_uri);
        let model = match M::instantiate(resources.as_deref()) {
            Ok(model) => model,
            Err(e) => return refuse(&*logger, F, &e.to_string()),
        };
        let guid = model.guid();
        if token != guid {
            return refuse(
                &*logger,
                F,
                &format!(
                    "instantiationToken \"{token}\" does not match the token of this binary \
                     \"{guid}\" (modelDescription.xml and binary come from different builds)"
                ),
            );
        }
        if args.event_mode_used {
            return refuse(
                &*logger,
                F,
                &format!(
                    "eventModeUsed = true, but {} has no Event Mode (hasEventMode=\"false\")",
                    M::MODEL_IDENTIFIER
                ),
            );
        }
        if let Some(&vr) = args.required_intermediate_variables.first() {
            return refuse(
                &*logger,
                F,
                &format!(
                    "requiredIntermediateVariables lists value reference {vr}, but no variable \
                     of {} has intermediateUpdate=\"true\" (providesIntermediateUpdate=\"false\")",
                    M::MODEL_IDENTIFIER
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
            model,
            stop_time: None,
            fmu_states: FmuStates::new(&STATE_NAMES),
        };
        inst.log_event(&format!(
            "{F}: instance \"{name}\" of {} created (resources: {}, early return {})",
            M::MODEL_IDENTIFIER,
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

    /// The model.
    pub fn model(&self) -> &M {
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
        body: impl FnOnce(&mut Instance<M>) -> Result<(), Fmi3Error>,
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
        let listed = listed_log_categories(categories)?;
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

    /// `fmi3EnterInitializationMode`: the experiment (start time, optional stop time), as the
    /// model's `fmi2SetupExperiment`; the tolerance is not used by the shell's models (they
    /// are sampled or fixed-step systems).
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

    /// `fmi3ExitInitializationMode`: the model checks its parameters and builds what runs
    /// (an invalid parameter is reported here, named), and the instance enters Step Mode.
    pub fn exit_initialization_mode(&mut self) -> Result<(), Fmi3Error> {
        self.model.exit_initialization()?;
        self.state = Fmi3State::StepMode;
        self.log_event(&format!(
            "fmi3ExitInitializationMode: {}",
            self.model.initialization_summary()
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
        let resources = self.resource_path.as_deref().map(resource_uri);
        self.model = M::instantiate(resources.as_deref())?;
        self.state = Fmi3State::Instantiated;
        self.stop_time = None;
        self.log_event("fmi3Reset");
        Ok(())
    }

    /// Read one variable (outputs are computed for the current sample from the current
    /// inputs, exactly as in the FMI 2.0 FMU).
    fn get(&mut self, var: &Variable<M::Id>) -> Result<Value, Fmi3Error> {
        if self.state == Fmi3State::Instantiated && var.causality == Causality::Output {
            return Err(Fmi3Error::Model(ShellError::BadArgument(format!(
                "{} (value reference {}) is an output with initial=\"calculated\": it has no \
                 value before fmi3EnterInitializationMode",
                var.name, var.value_reference
            ))));
        }
        Ok(self.model.get(var)?)
    }

    /// Write one variable: fixed parameters only before the end of initialisation; what else
    /// may be set when is the model's rule (FMI 2.0 §2.2.7 mapped by [`Fmi3State::to_payload`]).
    fn set(&mut self, var: &Variable<M::Id>, value: Value) -> Result<(), Fmi3Error> {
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
        check_counts::<M>(vrs.len(), values.len())?;
        for (&vr, slot) in vrs.iter().zip(values) {
            *slot = if vr == M::TIME_VALUE_REFERENCE {
                self.model.time()
            } else {
                let var = lookup(&self.model, vr, "Float64")?;
                real_of(self.get(&var)?)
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
        self.get_values(vrs, values, "Int32", integer_of)
    }

    /// `fmi3GetBoolean`.
    pub fn get_boolean(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &mut [bool],
    ) -> Result<(), Fmi3Error> {
        self.get_values(vrs, values, "Boolean", boolean_of)
    }

    /// The body of a getter of variables of type `ty` (not `time`), each value read as `T`.
    fn get_values<T>(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &mut [T],
        ty: &'static str,
        convert: fn(Value) -> T,
    ) -> Result<(), Fmi3Error> {
        check_counts::<M>(vrs.len(), values.len())?;
        for (&vr, slot) in vrs.iter().zip(values) {
            let var = lookup(&self.model, vr, ty)?;
            *slot = convert(self.get(&var)?);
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
        check_counts::<M>(vrs.len(), values.len())?;
        for (&vr, &x) in vrs.iter().zip(values) {
            if vr == M::TIME_VALUE_REFERENCE {
                return Err(Fmi3Error::NotSettable {
                    name: TIME_NAME,
                    vr,
                    reason: "it is the independent variable; only fmi3DoStep advances it"
                        .to_string(),
                });
            }
            let var = lookup(&self.model, vr, "Float64")?;
            self.set(&var, Value::Real(x))?;
        }
        Ok(())
    }

    /// `fmi3SetInt32`.
    pub fn set_int32(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &[i32],
    ) -> Result<(), Fmi3Error> {
        self.set_values(vrs, values, "Int32", Value::Integer)
    }

    /// `fmi3SetBoolean`.
    pub fn set_boolean(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &[bool],
    ) -> Result<(), Fmi3Error> {
        self.set_values(vrs, values, "Boolean", Value::Boolean)
    }

    /// The body of a setter of variables of type `ty` (not `time`), each value given as `T`.
    fn set_values<T: Copy>(
        &mut self,
        vrs: &[fmi3ValueReference],
        values: &[T],
        ty: &'static str,
        convert: fn(T) -> Value,
    ) -> Result<(), Fmi3Error> {
        check_counts::<M>(vrs.len(), values.len())?;
        for (&vr, &x) in vrs.iter().zip(values) {
            let var = lookup(&self.model, vr, ty)?;
            self.set(&var, convert(x))?;
        }
        Ok(())
    }

    /// The end of every getter/setter of a type the shell's models have no variable of
    /// (Float32, the other integer widths, Binary, Clock, and the clock interval/shift
    /// functions): the first value reference, if any, is unknown for that type.
    pub fn no_variables_of_type(
        &self,
        type_name: &'static str,
        vrs: &[fmi3ValueReference],
    ) -> Result<(), Fmi3Error> {
        match vrs.first() {
            // Only a String row can match one of these types.
            Some(&vr) => match lookup(&self.model, vr, type_name) {
                Err(e) => Err(e),
                Ok(_) => Err(Fmi3Error::Model(ShellError::Unsupported {
                    model: M::MODEL_IDENTIFIER,
                    what: "String variables through FMI 3.0 (fmi3GetString, fmi3SetString)",
                })),
            },
            None => Ok(()),
        }
    }

    /// The unknown `vr` of the dependency functions: an output (the only unknowns of a
    /// Co-Simulation FMU besides their initial values).
    fn dependent(&self, vr: fmi3ValueReference) -> Result<Variable<M::Id>, Fmi3Error> {
        match self.model.by_value_reference(vr) {
            Some(v) if v.causality == Causality::Output => Ok(*v),
            Some(v) => Err(Fmi3Error::Model(ShellError::BadArgument(format!(
                "value reference {vr} is the {} {}, not an output: dependencies are defined for \
                 outputs (the unknowns of <ModelStructure>)",
                v.causality.as_str(),
                v.name
            )))),
            None => Err(Fmi3Error::UnknownValueReference {
                vr,
                hint: format!(
                    ": {} has no output with this value reference",
                    M::MODEL_IDENTIFIER
                ),
            }),
        }
    }

    /// `fmi3GetNumberOfVariableDependencies` of an output: its direct dependencies on the
    /// inputs (as in `<ModelStructure>`).
    pub fn number_of_variable_dependencies(
        &self,
        vr: fmi3ValueReference,
    ) -> Result<usize, Fmi3Error> {
        let dependent = self.dependent(vr)?;
        Ok(output_dependencies(&self.model, &dependent).len())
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
        let dependent = self.dependent(vr)?;
        let dependencies = output_dependencies(&self.model, &dependent);
        if independents.len() != dependencies.len() {
            return Err(Fmi3Error::Model(ShellError::BadArgument(format!(
                "nDependencies = {} but {} depends on {} variables (see \
                 fmi3GetNumberOfVariableDependencies)",
                independents.len(),
                dependent.name,
                dependencies.len()
            ))));
        }
        for (i, independent) in dependencies.into_iter().enumerate() {
            element_indices_of_dependent[i] = 0;
            independents[i] = independent;
            element_indices_of_independents[i] = 0;
            dependency_kinds[i] = fmi3Dependent;
        }
        Ok(())
    }

    /// `fmi3DoStep(t, h)`: the model's FMI 2.0 step over [t, t + h), unchanged. Returns `lastSuccessfulTime` = t + h; the FMU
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
        let handle = self.fmu_states.save(existing, saved).map_err(not_live)?;
        self.log_event(&format!("fmi3GetFMUState at t = {}", self.model.time()));
        Ok(handle)
    }

    /// A live FMU state of this instance.
    fn saved_state(&self, handle: usize) -> Result<&SavedState<M>, Fmi3Error> {
        self.fmu_states.get(handle).map_err(not_live)
    }

    /// `fmi3SetFMUState`: restore a state handed out by this instance (state and model).
    pub fn set_fmu_state(&mut self, handle: usize) -> Result<(), Fmi3Error> {
        let saved = self.fmu_states.get(handle).map_err(not_live)?;
        saved.restore_into(&mut self.state, &mut self.model);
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
        self.fmu_states.remove(handle);
        Ok(())
    }

    /// The bytes of a state in the FMI 2.0 FMU's versioned format ([`serialize_state`]), with
    /// the state mapped by [`Fmi3State::to_payload`].
    pub fn serialize_fmu_state(&self, handle: usize) -> Result<Vec<u8>, Fmi3Error> {
        let saved = self.saved_state(handle)?;
        Ok(serialize_state(saved.state.to_payload(), &saved.model)?)
    }

    /// `fmi3DeserializeFMUState`: parse and check bytes (signature, format version, token,
    /// every value; garbage is an error with the reason) into a state; `existing` = 0 makes a
    /// new state, a live one is overwritten. Returns the handle.
    pub fn deserialize_fmu_state(
        &mut self,
        bytes: &[u8],
        existing: usize,
    ) -> Result<usize, Fmi3Error> {
        let (state, model) = deserialize_state::<M>(bytes, &self.model.guid())?;
        let saved = SavedState {
            state: Fmi3State::from_payload(state)?,
            model,
        };
        Ok(self.fmu_states.overwrite_or_register(existing, saved))
    }
}

/// The error of a handle that is not a live FMU state (`message` from [`FmuStates`]).
fn not_live(message: String) -> Fmi3Error {
    Fmi3Error::Model(ShellError::BadFmuState(message))
}
