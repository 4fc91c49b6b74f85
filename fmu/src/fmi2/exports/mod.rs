//! The 34 `fmi2*` functions (FMI 2.0 common + Co-Simulation API), generic over the model
//! `M` ([`Fmi2Model`]). They are plain Rust functions; [`crate::export_fmi2!`] exports them for
//! one model from a cdylib as `#[no_mangle] extern "C"` symbols, and nothing else.
//!
//! Every function: checks the instance pointer (NULL or not an instance → fmi2Error, nothing
//! can be logged), checks the call against the state table ([`Function::allowed_in`]), checks
//! every pointer argument, runs its body inside `catch_unwind` (a panic becomes fmi2Error with
//! a logged message, never an unwind into C), and on any error logs `"<function>: <reason>"`
//! under `logStatusError` and puts the instance in state Error (FMI 2.0 §2.1.3: after
//! fmi2Error only reads, fmi2Reset, fmi2SetFMUstate and fmi2FreeInstance are possible).
//!
//! # Safety (all functions)
//! The caller must follow the FMI 2.0 standard: `c` is NULL or a component returned by
//! [`fmi2Instantiate`] of the same model and not yet freed, used by one thread at a time; array arguments point
//! to at least the given number of elements; strings are NUL-terminated.
//!
//! The functions that take an instance are written with the `export!` macro (the shared
//! boilerplate above); `args` reads their C arguments and `values` holds the get/set bodies.
#![allow(non_snake_case)]

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use super::description::{Value, VarType};
use super::instance::{Instance, Logger, SavedState};
use super::shell::{self, Fmi2Model, ShellError, panic_message};
use super::state::{Function, ModelState};
use super::types::*;
use args::{
    handle_of, input_array, instance, optional_string, output_array, output_value, state_of,
};
use values::{boolean_of, get_strings, get_values, integer_of, real_of, set_strings, set_values};

mod args;
mod symbols;
mod values;

// ------------------------------------------------------------------------------- helpers

/// Run `body` for the instance as FMI function `function` (see the module docs); `None`
/// (NULL or not an instance) gives fmi2Error without logging.
fn run<M: Fmi2Model>(
    inst: Option<&mut Instance<M>>,
    function: Function,
    body: impl FnOnce(&mut Instance<M>) -> Result<fmi2Status, ShellError>,
) -> fmi2Status {
    let Some(inst) = inst else {
        return fmi2Error;
    };
    let outcome = catch_unwind(AssertUnwindSafe(|| {
        if !function.allowed_in(inst.state) {
            return Err(ShellError::IllegalCallSequence {
                function: function.name(),
                state: inst.state,
            });
        }
        body(inst)
    }));
    let error = match outcome {
        Ok(Ok(status)) => {
            let events = catch_unwind(AssertUnwindSafe(|| inst.model.take_events()));
            for message in events.unwrap_or_default() {
                let _ = catch_unwind(AssertUnwindSafe(|| inst.log_event(&message)));
            }
            return status;
        }
        Ok(Err(error)) => error,
        Err(payload) => ShellError::Panic(panic_message(payload)),
    };
    let message = match error {
        ShellError::IllegalCallSequence { .. } => error.to_string(),
        _ => format!("{}: {error}", function.name()),
    };
    inst.state = ModelState::Error;
    let _ = catch_unwind(AssertUnwindSafe(|| inst.log_error(&message)));
    fmi2Error
}

/// Defines one `fmi2*` function of an instance, generic over the model: `pub unsafe fn
/// name<M: Fmi2Model>`, the lookup of the instance behind its first argument, and [`run`]
/// around the body (state check, `catch_unwind`, error logging and status mapping). The body gets the
/// instance and returns `Result<fmi2Status, ShellError>`. The `# Safety` section refers to the
/// module docs, plus the invocation's `safety:` note on pointer arguments if any.
macro_rules! export {
    (
        $(#[$doc:meta])*
        $(safety: $safety:literal,)?
        fn $name:ident($c:ident: fmi2Component $(, $arg:ident: $ty:ty)* $(,)?) as $function:ident,
        |$inst:pat_param| $body:expr
    ) => {
        $(#[$doc])*
        ///
        /// # Safety
        #[doc = concat!("See the module docs", $("; ", $safety,)? ".")]
        pub unsafe fn $name<M: Fmi2Model>($c: fmi2Component $(, $arg: $ty)*) -> fmi2Status {
            // SAFETY: FMI contract on the component (module docs).
            let inst = unsafe { instance::<M>($c) };
            run(inst, Function::$function, |$inst: &mut Instance<M>| $body)
        }
    };
}

// ------------------------------------------------------- inquiry and logging (2.1.4/2.1.5)

/// `fmi2GetTypesPlatform`: `"default"`.
pub fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
pub fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

export! {
    /// `fmi2SetDebugLogging`: switch the categories `logEvents` / `logStatusError` (all of them
    /// when `nCategories` = 0); an unknown category is an error naming it.
    safety: "`categories` holds `nCategories` strings",
    fn fmi2SetDebugLogging(
        c: fmi2Component,
        loggingOn: fmi2Boolean,
        nCategories: usize,
        categories: *const fmi2String,
    ) as SetDebugLogging,
    |inst| {
        // SAFETY: `categories` holds `nCategories` pointers (caller's contract).
        let raw = unsafe { input_array(categories, nCategories, "categories") }?;
        let names: Vec<Option<&CStr>> = raw
            .iter()
            .map(|&p| {
                // SAFETY: each entry is NULL or a NUL-terminated string (caller's contract).
                (!p.is_null()).then(|| unsafe { CStr::from_ptr(p) })
            })
            .collect();
        inst.set_debug_logging(loggingOn != fmi2False, &names)?;
        Ok(fmi2OK)
    }
}

// --------------------------------------------------------------------- life cycle (2.1.6)

/// Log a failure of fmi2Instantiate (there is no instance yet) and return NULL.
fn instantiate_failure(logger: &Logger, name: &CStr, message: &str) -> fmi2Component {
    logger.log(
        name,
        fmi2Error,
        "logStatusError",
        &format!("fmi2Instantiate: {message}"),
    );
    ptr::null_mut()
}

/// # Safety
/// As [`fmi2Instantiate`].
unsafe fn instantiate<M: Fmi2Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    if functions.is_null() || !functions.is_aligned() {
        return ptr::null_mut();
    }
    // SAFETY: non-NULL and aligned; the master passes a valid fmi2CallbackFunctions.
    let callbacks = unsafe { *functions };
    let Some(logger) = callbacks.logger else {
        return ptr::null_mut();
    };
    let logger = Logger::new(logger, callbacks.componentEnvironment);
    // SAFETY: NULL or NUL-terminated (FMI contract).
    let name = unsafe { optional_string(instance_name) };
    let name_c = CString::new(name.clone().unwrap_or_default()).unwrap_or_default();
    let Some(name) = name.filter(|n| !n.is_empty()) else {
        return instantiate_failure(&logger, &name_c, "instanceName is NULL or empty");
    };
    if fmu_type != fmi2CoSimulation {
        let kind = if fmu_type == fmi2ModelExchange {
            " (fmi2ModelExchange)"
        } else {
            ""
        };
        return instantiate_failure(
            &logger,
            &name_c,
            &format!(
                "fmuType = {fmu_type}{kind} is not supported: {} is a Co-Simulation FMU \
                 (fmuType must be fmi2CoSimulation = 1)",
                M::MODEL_IDENTIFIER
            ),
        );
    }
    // SAFETY: NULL or NUL-terminated (FMI contract).
    let Some(guid) = (unsafe { optional_string(fmu_guid) }) else {
        return instantiate_failure(&logger, &name_c, "fmuGUID is NULL");
    };
    // SAFETY: NULL or NUL-terminated (FMI contract).
    let resource_location = unsafe { optional_string(fmu_resource_location) };
    let inst = match Instance::<M>::new(
        name_c.clone(),
        resource_location,
        logger,
        logging_on != fmi2False,
    ) {
        Ok(inst) => inst,
        Err(error) => return instantiate_failure(&logger, &name_c, &error.to_string()),
    };
    let expected = inst.model.guid();
    if guid != expected {
        return instantiate_failure(
            &logger,
            &name_c,
            &format!(
                "fmuGUID \"{guid}\" does not match the GUID of this binary \"{expected}\" \
                 (modelDescription.xml and binary come from different builds)"
            ),
        );
    }
    inst.log_event(&format!(
        "fmi2Instantiate: instance \"{name}\" of {} created (resources: {})",
        M::MODEL_IDENTIFIER,
        inst.resource_location.as_deref().unwrap_or("none")
    ));
    Box::into_raw(Box::new(inst)).cast()
}

/// `fmi2Instantiate`: a new Co-Simulation instance, or NULL (with a logged message when a
/// logger is available) for NULL callbacks/logger, a NULL or empty name, fmuType ≠
/// fmi2CoSimulation, a GUID that is not the model's, or a model that cannot be made (its
/// message). `visible` is ignored; the memory callbacks are never used
/// (`canNotUseMemoryManagementFunctions="true"`).
///
/// # Safety
/// Strings NULL or NUL-terminated; `functions` NULL or a valid `fmi2CallbackFunctions`.
pub unsafe fn fmi2Instantiate<M: Fmi2Model>(
    instanceName: fmi2String,
    fmuType: fmi2Type,
    fmuGUID: fmi2String,
    fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let _ = visible;
    catch_unwind(|| {
        // SAFETY: the arguments satisfy fmi2Instantiate's contract (forwarded).
        unsafe {
            instantiate::<M>(
                instanceName,
                fmuType,
                fmuGUID,
                fmuResourceLocation,
                functions,
                loggingOn,
            )
        }
    })
    .unwrap_or(ptr::null_mut())
}

/// `fmi2FreeInstance`: release the instance and every FMU state it handed out. NULL is ignored.
///
/// # Safety
/// See the module docs; `c` must not be used afterwards.
pub unsafe fn fmi2FreeInstance<M: Fmi2Model>(c: fmi2Component) {
    let _ = catch_unwind(|| {
        // SAFETY: FMI contract on `c` (module docs).
        let Some(inst) = (unsafe { instance::<M>(c) }) else {
            return;
        };
        inst.log_event("fmi2FreeInstance");
        inst.magic = 0;
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate, is live (magic checked) and
        // the reference above is no longer used.
        drop(unsafe { Box::from_raw(c.cast::<Instance<M>>()) });
    });
}

export! {
    /// `fmi2SetupExperiment`: start time (samples at startTime + k·Ts) and optional stop time;
    /// the tolerance is ignored (the controller is a discrete-time system).
    fn fmi2SetupExperiment(
        c: fmi2Component,
        toleranceDefined: fmi2Boolean,
        tolerance: fmi2Real,
        startTime: fmi2Real,
        stopTimeDefined: fmi2Boolean,
        stopTime: fmi2Real,
    ) as SetupExperiment,
    |inst| {
        let _ = (toleranceDefined, tolerance);
        let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
        inst.model.setup_experiment(startTime, stop)?;
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2EnterInitializationMode`.
    fn fmi2EnterInitializationMode(c: fmi2Component) as EnterInitializationMode,
    |inst| {
        inst.state = ModelState::InitializationMode;
        inst.log_event("fmi2EnterInitializationMode");
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2ExitInitializationMode`: the model builds what runs; invalid parameters (e.g. a
    /// controller's λ ∉ (0, 2)) are reported here with a message naming the parameter.
    fn fmi2ExitInitializationMode(c: fmi2Component) as ExitInitializationMode,
    |inst| {
        inst.model.exit_initialization()?;
        inst.state = ModelState::StepComplete;
        inst.log_event(&format!(
            "fmi2ExitInitializationMode: {}",
            inst.model.initialization_summary()
        ));
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2Terminate`.
    fn fmi2Terminate(c: fmi2Component) as Terminate,
    |inst| {
        inst.state = ModelState::Terminated;
        inst.log_event(&format!("fmi2Terminate at t = {}", inst.model.time()));
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2Reset`: back to Instantiated with every start value.
    fn fmi2Reset(c: fmi2Component) as Reset,
    |inst| {
        inst.reset()?;
        inst.log_event("fmi2Reset");
        Ok(fmi2OK)
    }
}

// ------------------------------------------------------------------ get/set values (2.1.7)

export! {
    /// `fmi2GetReal`: outputs are computed for the current sample from the current inputs.
    fn fmi2GetReal(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *mut fmi2Real,
    ) as GetReal,
    // SAFETY: FMI array contracts (module docs).
    |inst| unsafe { get_values(inst, VarType::Real, vr, nvr, value, real_of) }
}

export! {
    /// `fmi2GetInteger`.
    fn fmi2GetInteger(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *mut fmi2Integer,
    ) as GetInteger,
    // SAFETY: FMI array contracts (module docs).
    |inst| unsafe { get_values(inst, VarType::Integer, vr, nvr, value, integer_of) }
}

export! {
    /// `fmi2GetBoolean`.
    fn fmi2GetBoolean(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *mut fmi2Boolean,
    ) as GetBoolean,
    // SAFETY: FMI array contracts (module docs).
    |inst| unsafe { get_values(inst, VarType::Boolean, vr, nvr, value, boolean_of) }
}

export! {
    /// `fmi2GetString`: the strings stay valid until the next fmi2GetString of the instance.
    fn fmi2GetString(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *mut fmi2String,
    ) as GetString,
    |inst| {
        // SAFETY: `vr` holds `nvr` value references (caller's contract).
        let vrs = unsafe { input_array(vr, nvr, "vr") }?;
        // SAFETY: `value` has room for `nvr` strings (caller's contract).
        let values = unsafe { output_array(value, nvr, "value") }?;
        get_strings(inst, vrs, values)
    }
}

export! {
    /// `fmi2SetReal`: inputs (finite values only), parameters before initialisation, tunable
    /// gains `Kp`, `Ki`, `Kd` also in StepComplete.
    fn fmi2SetReal(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *const fmi2Real,
    ) as SetReal,
    // SAFETY: FMI array contracts (module docs).
    |inst| unsafe { set_values(inst, VarType::Real, vr, nvr, value, Value::Real) }
}

export! {
    /// `fmi2SetInteger`.
    fn fmi2SetInteger(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *const fmi2Integer,
    ) as SetInteger,
    // SAFETY: FMI array contracts (module docs).
    |inst| unsafe { set_values(inst, VarType::Integer, vr, nvr, value, Value::Integer) }
}

export! {
    /// `fmi2SetBoolean` (any non-zero value is true).
    fn fmi2SetBoolean(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *const fmi2Boolean,
    ) as SetBoolean,
    // SAFETY: FMI array contracts (module docs).
    |inst| unsafe {
        set_values(inst, VarType::Boolean, vr, nvr, value, |b| {
            Value::Boolean(b != fmi2False)
        })
    }
}

export! {
    /// `fmi2SetString`: String parameters (a NULL string is an error naming the variable).
    safety: "every entry of `value` is NULL or a NUL-terminated string",
    fn fmi2SetString(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        value: *const fmi2String,
    ) as SetString,
    |inst| {
        // SAFETY: `vr` holds `nvr` value references (caller's contract).
        let vrs = unsafe { input_array(vr, nvr, "vr") }?;
        // SAFETY: `value` holds `nvr` strings (caller's contract).
        let values = unsafe { input_array(value, nvr, "value") }?;
        // SAFETY: each entry is NULL or NUL-terminated (caller's contract).
        unsafe { set_strings(inst, vrs, values) }
    }
}

// --------------------------------------------------------------------- FMU state (2.1.8)

export! {
    /// `fmi2GetFMUstate`: snapshot of the whole instance (a NULL `*FMUstate` gets a new state; a
    /// live state of this instance is overwritten in place).
    safety: "`FMUstate` points to a NULL or live `fmi2FMUstate`",
    fn fmi2GetFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) as GetFMUstate,
    |inst| {
        // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
        let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
        let handle = inst.save_state(handle_of(*slot))?;
        *slot = state_of(handle);
        inst.log_event(&format!("fmi2GetFMUstate at t = {}", inst.model.time()));
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2SetFMUstate`: restore a state handed out by this instance.
    fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) as SetFMUstate,
    |inst| {
        let saved = inst.saved_state(handle_of(FMUstate))?.clone();
        inst.state = saved.state;
        inst.model = saved.model;
        inst.log_event(&format!(
            "fmi2SetFMUstate: state {} at t = {}",
            inst.state,
            inst.model.time()
        ));
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2FreeFMUstate`: release a state and set `*FMUstate` to NULL (a NULL state is ignored).
    fn fmi2FreeFMUstate(c: fmi2Component, FMUstate: *mut fmi2FMUstate) as FreeFMUstate,
    |inst| {
        // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
        let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
        if slot.is_null() {
            return Ok(fmi2OK);
        }
        let handle = handle_of(*slot);
        inst.saved_state(handle)?;
        inst.fmu_states.remove(&handle);
        *slot = ptr::null_mut();
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2SerializedFMUstateSize`: bytes needed by [`fmi2SerializeFMUstate`].
    fn fmi2SerializedFMUstateSize(
        c: fmi2Component,
        FMUstate: fmi2FMUstate,
        size: *mut usize,
    ) as SerializedFMUstateSize,
    |inst| {
        // SAFETY: `size` points to a writable size_t (caller's contract).
        let size = unsafe { output_value(size, "size") }?;
        let saved = inst.saved_state(handle_of(FMUstate))?;
        *size = shell::serialize_state(saved.state, &saved.model)?.len();
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2SerializeFMUstate`: the versioned postcard format of [`shell::serialize_state`];
    /// a larger buffer is zero-padded.
    safety: "`serializedState` has room for `size` bytes",
    fn fmi2SerializeFMUstate(
        c: fmi2Component,
        FMUstate: fmi2FMUstate,
        serializedState: *mut fmi2Byte,
        size: usize,
    ) as SerializeFMUstate,
    |inst| {
        let saved = inst.saved_state(handle_of(FMUstate))?;
        let bytes = shell::serialize_state(saved.state, &saved.model)?;
        if size < bytes.len() {
            return Err(ShellError::BadArgument(format!(
                "size = {size} is too small: the serialized FMU state has {} bytes (see \
                 fmi2SerializedFMUstateSize)",
                bytes.len()
            )));
        }
        // SAFETY: `serializedState` has room for `size` bytes (caller's contract); u8 and
        // c_char have the same size and alignment.
        let out = unsafe { output_array(serializedState.cast::<u8>(), size, "serializedState") }?;
        out[..bytes.len()].copy_from_slice(&bytes);
        out[bytes.len()..].fill(0);
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2DeSerializeFMUstate`: parse and check a serialized state (magic, format version,
    /// GUID, every value; garbage → fmi2Error with the reason) into a new FMU state.
    safety: "`serializedState` holds `size` bytes",
    fn fmi2DeSerializeFMUstate(
        c: fmi2Component,
        serializedState: *const fmi2Byte,
        size: usize,
        FMUstate: *mut fmi2FMUstate,
    ) as DeSerializeFMUstate,
    |inst| {
        // SAFETY: `serializedState` holds `size` bytes (caller's contract); u8 and c_char
        // have the same size and alignment.
        let bytes = unsafe { input_array(serializedState.cast::<u8>(), size, "serializedState") }?;
        // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
        let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
        let (state, model) = shell::deserialize_state::<M>(bytes, &inst.model.guid())?;
        let saved = SavedState { state, model };
        let existing = handle_of(*slot);
        let handle = match inst.fmu_states.get_mut(&existing) {
            Some(live) => {
                **live = saved;
                existing
            }
            None => inst.register_state(saved),
        };
        *slot = state_of(handle);
        Ok(fmi2OK)
    }
}

// ------------------------------------------------------------ not provided by this FMU

export! {
    /// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
    fn fmi2GetDirectionalDerivative(
        c: fmi2Component,
        vUnknown_ref: *const fmi2ValueReference,
        nUnknown: usize,
        vKnown_ref: *const fmi2ValueReference,
        nKnown: usize,
        dvKnown: *const fmi2Real,
        dvUnknown: *mut fmi2Real,
    ) as GetDirectionalDerivative,
    |_| {
        let _ = (vUnknown_ref, nUnknown, vKnown_ref, nKnown, dvKnown, dvUnknown);
        Err(ShellError::Unsupported {
            model: M::MODEL_IDENTIFIER,
            what: "directional derivatives (providesDirectionalDerivative=\"false\")",
        })
    }
}

export! {
    /// `fmi2SetRealInputDerivatives`: not provided (`canInterpolateInputs="false"`).
    fn fmi2SetRealInputDerivatives(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        order: *const fmi2Integer,
        value: *const fmi2Real,
    ) as SetRealInputDerivatives,
    |_| {
        let _ = (vr, nvr, order, value);
        Err(ShellError::Unsupported {
            model: M::MODEL_IDENTIFIER,
            what: "input derivatives (canInterpolateInputs=\"false\"): inputs are held over a step",
        })
    }
}

export! {
    /// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder="0"`).
    fn fmi2GetRealOutputDerivatives(
        c: fmi2Component,
        vr: *const fmi2ValueReference,
        nvr: usize,
        order: *const fmi2Integer,
        value: *mut fmi2Real,
    ) as GetRealOutputDerivatives,
    |_| {
        let _ = (vr, nvr, order, value);
        Err(ShellError::Unsupported {
            model: M::MODEL_IDENTIFIER,
            what: "output derivatives (maxOutputDerivativeOrder=\"0\")",
        })
    }
}

// ---------------------------------------------------------------- Co-Simulation (4.2)

export! {
    /// `fmi2DoStep`: commit every controller sample in [t, t + h) with the inputs held. Checks
    /// that t is the end of the previous step, h > 0, and t + h ≤ the stop time if defined.
    fn fmi2DoStep(
        c: fmi2Component,
        currentCommunicationPoint: fmi2Real,
        communicationStepSize: fmi2Real,
        noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    ) as DoStep,
    |inst| {
        let _ = noSetFMUStatePriorToCurrentPoint;
        inst.model
            .do_step(currentCommunicationPoint, communicationStepSize)?;
        Ok(fmi2OK)
    }
}

export! {
    /// `fmi2CancelStep`: steps are synchronous, so there is never a step to cancel (fmi2Error,
    /// illegal call sequence).
    fn fmi2CancelStep(c: fmi2Component) as CancelStep,
    |_| Ok(fmi2OK)
}

/// Log a status kind that is not available and return fmi2Discard.
fn discard<M: Fmi2Model>(
    inst: &Instance<M>,
    function: Function,
    kind: fmi2StatusKind,
    why: &str,
) -> fmi2Status {
    if inst.log_events {
        inst.logger.log(
            &inst.name,
            fmi2Discard,
            "logEvents",
            &format!(
                "{}: status kind {kind} is not available: {why}",
                function.name()
            ),
        );
    }
    fmi2Discard
}

/// A status query with one available kind: `answer.0` writes `answer.1` to `value` (fmi2OK),
/// any other kind is [`discard`]ed with `why`.
fn one_kind<M: Fmi2Model, T>(
    inst: &Instance<M>,
    function: Function,
    kind: fmi2StatusKind,
    answer: (fmi2StatusKind, T),
    value: &mut T,
    why: &str,
) -> fmi2Status {
    if kind == answer.0 {
        *value = answer.1;
        fmi2OK
    } else {
        discard(inst, function, kind, why)
    }
}

const SYNCHRONOUS: &str = "this FMU steps synchronously, no fmi2DoStep is ever pending";

export! {
    /// `fmi2GetStatus`: no kind is available (there are no asynchronous steps): fmi2Discard.
    fn fmi2GetStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Status) as GetStatus,
    |inst| {
        // SAFETY: `value` points to a writable fmi2Status (caller's contract).
        let _ = unsafe { output_value(value, "value") }?;
        Ok(discard(inst, Function::GetStatus, s, SYNCHRONOUS))
    }
}

export! {
    /// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` = end of the last step.
    fn fmi2GetRealStatus(c: fmi2Component, s: fmi2StatusKind, value: *mut fmi2Real) as GetRealStatus,
    |inst| {
        // SAFETY: `value` points to a writable fmi2Real (caller's contract).
        let value = unsafe { output_value(value, "value") }?;
        let why = "only fmi2LastSuccessfulTime is a Real status";
        let time = inst.model.time();
        Ok(one_kind(inst, Function::GetRealStatus, s, (fmi2LastSuccessfulTime, time), value, why))
    }
}

export! {
    /// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status kind: fmi2Discard.
    fn fmi2GetIntegerStatus(
        c: fmi2Component,
        s: fmi2StatusKind,
        value: *mut fmi2Integer,
    ) as GetIntegerStatus,
    |inst| {
        // SAFETY: `value` points to a writable fmi2Integer (caller's contract).
        let _ = unsafe { output_value(value, "value") }?;
        let why = "FMI 2.0 defines no Integer status";
        Ok(discard(inst, Function::GetIntegerStatus, s, why))
    }
}

export! {
    /// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the FMU never asks to stop).
    fn fmi2GetBooleanStatus(
        c: fmi2Component,
        s: fmi2StatusKind,
        value: *mut fmi2Boolean,
    ) as GetBooleanStatus,
    |inst| {
        // SAFETY: `value` points to a writable fmi2Boolean (caller's contract).
        let value = unsafe { output_value(value, "value") }?;
        let why = "only fmi2Terminated is a Boolean status";
        Ok(one_kind(inst, Function::GetBooleanStatus, s, (fmi2Terminated, fmi2False), value, why))
    }
}

export! {
    /// `fmi2GetStringStatus`: `fmi2PendingStatus` is never available (no pending step): fmi2Discard.
    fn fmi2GetStringStatus(
        c: fmi2Component,
        s: fmi2StatusKind,
        value: *mut fmi2String,
    ) as GetStringStatus,
    |inst| {
        // SAFETY: `value` points to a writable fmi2String (caller's contract).
        let _ = unsafe { output_value(value, "value") }?;
        Ok(discard(inst, Function::GetStringStatus, s, SYNCHRONOUS))
    }
}
