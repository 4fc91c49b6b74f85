//! The 34 exported `fmi2*` functions (FMI 2.0 common + Co-Simulation API), and nothing else.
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
//! [`fmi2Instantiate`] and not yet freed, used by one thread at a time; array arguments point
//! to at least the given number of elements; strings are NUL-terminated.
#![allow(non_snake_case)]

use std::ffi::{CStr, CString, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use super::instance::{INSTANCE_MAGIC, Instance, Logger, SavedState};
use super::model::{self, ShellError};
use super::state::{Function, ModelState};
use super::types::*;
use crate::variables::{self, GUID, MODEL_IDENTIFIER, Value, VarType, Variable};

// ------------------------------------------------------------------------------- helpers

/// The instance behind `c`, if `c` is a live instance.
///
/// # Safety
/// `c` must be NULL or a pointer returned by [`fmi2Instantiate`] that has not been freed, and
/// no other reference to the instance may be live (FMI: one call at a time per instance).
unsafe fn instance<'a>(c: fmi2Component) -> Option<&'a mut Instance> {
    let p = c.cast::<Instance>();
    if p.is_null() || !p.is_aligned() {
        return None;
    }
    // SAFETY: non-NULL and aligned; by the caller's contract it points to a live Instance
    // created by Box::into_raw in fmi2Instantiate with no other reference in use.
    let inst = unsafe { &mut *p };
    (inst.magic == INSTANCE_MAGIC).then_some(inst)
}

fn panic_message(payload: Box<dyn std::any::Any + Send>) -> String {
    if let Some(s) = payload.downcast_ref::<&str>() {
        (*s).to_string()
    } else if let Some(s) = payload.downcast_ref::<String>() {
        s.clone()
    } else {
        "unknown panic payload".to_string()
    }
}

/// Run `body` for the instance as FMI function `function` (see the module docs); `None`
/// (NULL or not an instance) gives fmi2Error without logging.
fn run(
    inst: Option<&mut Instance>,
    function: Function,
    body: impl FnOnce(&mut Instance) -> Result<fmi2Status, ShellError>,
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
        Ok(Ok(status)) => return status,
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

/// The checks every array argument needs: NULL with n > 0, alignment, total size.
fn check_array<T>(ptr: *const T, n: usize, argument: &'static str) -> Result<(), ShellError> {
    if ptr.is_null() {
        return Err(ShellError::NullPointer {
            argument,
            detail: format!(" but its length is {n}"),
        });
    }
    if !ptr.is_aligned() {
        return Err(ShellError::Misaligned { argument });
    }
    if n > isize::MAX as usize / size_of::<T>().max(1) {
        return Err(ShellError::BadArgument(format!(
            "length {n} of {argument} is impossibly large"
        )));
    }
    Ok(())
}

/// A slice over a C input array of `n` elements.
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` initialised elements that stay
/// valid and unmodified for `'a`.
unsafe fn input_array<'a, T>(
    ptr: *const T,
    n: usize,
    argument: &'static str,
) -> Result<&'a [T], ShellError> {
    if n == 0 {
        return Ok(&[]);
    }
    check_array(ptr, n, argument)?;
    // SAFETY: non-NULL, aligned, size within isize::MAX (checked above); validity and
    // lifetime of the n elements are the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts(ptr, n) })
}

/// A mutable slice over a C output array of `n` elements.
///
/// # Safety
/// If `n > 0` and `ptr` is not NULL, `ptr` must point to `n` writable elements, not aliased by
/// any other argument, valid for `'a`.
unsafe fn output_array<'a, T>(
    ptr: *mut T,
    n: usize,
    argument: &'static str,
) -> Result<&'a mut [T], ShellError> {
    if n == 0 {
        return Ok(&mut []);
    }
    check_array(ptr, n, argument)?;
    // SAFETY: non-NULL, aligned, size within isize::MAX (checked above); writability,
    // exclusivity and lifetime are the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, n) })
}

/// A reference to a single C output value.
///
/// # Safety
/// If `ptr` is not NULL it must point to a writable `T` not aliased during `'a`.
unsafe fn output_value<'a, T>(
    ptr: *mut T,
    argument: &'static str,
) -> Result<&'a mut T, ShellError> {
    // SAFETY: forwarded from the caller.
    let slice = unsafe { output_array(ptr, 1, argument) }?;
    Ok(&mut slice[0])
}

/// The variable of type `ty` with value reference `vr`.
fn lookup(vr: fmi2ValueReference, ty: &'static str) -> Result<&'static Variable, ShellError> {
    match variables::by_value_reference(vr) {
        Some(v) if v.var_type.as_str() == ty => Ok(v),
        Some(v) => Err(ShellError::UnknownValueReference {
            vr,
            hint: format!(
                ": it is not of type {ty} (value reference {vr} is the {} variable {})",
                v.var_type.as_str(),
                v.name
            ),
        }),
        None => Err(ShellError::UnknownValueReference {
            vr,
            hint: format!(": {MODEL_IDENTIFIER} has no {ty} variable with this value reference"),
        }),
    }
}

/// [`lookup`] for a base type, the hot path of fmi2Get/Set: an enum comparison instead of a
/// string comparison; any mismatch goes through [`lookup`] for its error message.
fn lookup_typed(vr: fmi2ValueReference, ty: VarType) -> Result<&'static Variable, ShellError> {
    match variables::by_value_reference(vr) {
        Some(v) if v.var_type == ty => Ok(v),
        _ => lookup(vr, ty.as_str()),
    }
}

/// Common body of fmi2GetReal/Integer/Boolean.
///
/// # Safety
/// As [`call`], plus the array contracts of [`input_array`] / [`output_array`].
unsafe fn get_values<T>(
    c: fmi2Component,
    function: Function,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut T,
    convert: fn(Value) -> T,
) -> fmi2Status {
    // SAFETY: the contract on `c` is forwarded from the caller.
    let inst = unsafe { instance(c) };
    run(inst, function, |inst| {
        // SAFETY: `vr` holds `nvr` value references (caller's contract).
        let vrs = unsafe { input_array(vr, nvr, "vr") }?;
        // SAFETY: `value` has room for `nvr` values (caller's contract).
        let values = unsafe { output_array(value, nvr, "value") }?;
        for (&r, slot) in vrs.iter().zip(values) {
            let var = lookup_typed(r, ty)?;
            *slot = convert(inst.model.get(var)?);
        }
        Ok(fmi2OK)
    })
}

/// Common body of fmi2SetReal/Integer/Boolean.
///
/// # Safety
/// As [`call`], plus the array contract of [`input_array`] for `vr` and `value`.
unsafe fn set_values<T: Copy>(
    c: fmi2Component,
    function: Function,
    ty: VarType,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const T,
    convert: fn(T) -> Value,
) -> fmi2Status {
    // SAFETY: the contract on `c` is forwarded from the caller.
    let inst = unsafe { instance(c) };
    run(inst, function, |inst| {
        // SAFETY: `vr` holds `nvr` value references (caller's contract).
        let vrs = unsafe { input_array(vr, nvr, "vr") }?;
        // SAFETY: `value` holds `nvr` values (caller's contract).
        let values = unsafe { input_array(value, nvr, "value") }?;
        for (&r, &x) in vrs.iter().zip(values) {
            let var = lookup_typed(r, ty)?;
            inst.model.set(var, convert(x), inst.state)?;
        }
        Ok(fmi2OK)
    })
}

fn real_of(value: Value) -> fmi2Real {
    match value {
        Value::Real(x) => x,
        other => unreachable!("a Real variable gave {other:?}"),
    }
}

fn integer_of(value: Value) -> fmi2Integer {
    match value {
        Value::Integer(n) => n,
        other => unreachable!("an Integer variable gave {other:?}"),
    }
}

fn boolean_of(value: Value) -> fmi2Boolean {
    match value {
        Value::Boolean(b) => {
            if b {
                fmi2True
            } else {
                fmi2False
            }
        }
        other => unreachable!("a Boolean variable gave {other:?}"),
    }
}

/// An optional C string argument as owned text (lossy UTF-8).
///
/// # Safety
/// `s` must be NULL or a NUL-terminated string.
unsafe fn optional_string(s: fmi2String) -> Option<String> {
    if s.is_null() {
        return None;
    }
    // SAFETY: non-NULL and NUL-terminated by the caller's contract.
    Some(unsafe { CStr::from_ptr(s) }.to_string_lossy().into_owned())
}

fn handle_of(state: fmi2FMUstate) -> usize {
    state as usize
}

fn state_of(handle: usize) -> fmi2FMUstate {
    handle as fmi2FMUstate
}

// ------------------------------------------------------- inquiry and logging (2.1.4/2.1.5)

/// `fmi2GetTypesPlatform`: `"default"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

/// `fmi2GetVersion`: `"2.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

/// `fmi2SetDebugLogging`: switch the categories `logEvents` / `logStatusError` (all of them
/// when `nCategories` = 0); an unknown category is an error naming it.
///
/// # Safety
/// See the module docs; `categories` holds `nCategories` strings.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SetDebugLogging, |inst| {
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
    })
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
unsafe fn instantiate(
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
                "fmuType = {fmu_type}{kind} is not supported: {MODEL_IDENTIFIER} is a \
                 Co-Simulation FMU (fmuType must be fmi2CoSimulation = 1)"
            ),
        );
    }
    // SAFETY: NULL or NUL-terminated (FMI contract).
    let Some(guid) = (unsafe { optional_string(fmu_guid) }) else {
        return instantiate_failure(&logger, &name_c, "fmuGUID is NULL");
    };
    if guid != GUID {
        return instantiate_failure(
            &logger,
            &name_c,
            &format!(
                "fmuGUID \"{guid}\" does not match the GUID of this binary \"{GUID}\" \
                 (modelDescription.xml and binary come from different builds)"
            ),
        );
    }
    // SAFETY: NULL or NUL-terminated (FMI contract).
    let resource_location = unsafe { optional_string(fmu_resource_location) };
    let inst = Instance::new(name_c, resource_location, logger, logging_on != fmi2False);
    inst.log_event(&format!(
        "fmi2Instantiate: instance \"{name}\" of {MODEL_IDENTIFIER} created (resources: {})",
        inst.resource_location.as_deref().unwrap_or("none")
    ));
    Box::into_raw(Box::new(inst)).cast()
}

/// `fmi2Instantiate`: a new Co-Simulation instance, or NULL (with a logged message when a
/// logger is available) for NULL callbacks/logger, a NULL or empty name, fmuType ≠
/// fmi2CoSimulation or a GUID that is not [`GUID`]. `visible` is ignored; the memory callbacks
/// are never used (`canNotUseMemoryManagementFunctions="true"`).
///
/// # Safety
/// Strings NULL or NUL-terminated; `functions` NULL or a valid `fmi2CallbackFunctions`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Instantiate(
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
            instantiate(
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
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    let _ = catch_unwind(|| {
        // SAFETY: FMI contract on `c` (module docs).
        let Some(inst) = (unsafe { instance(c) }) else {
            return;
        };
        inst.log_event("fmi2FreeInstance");
        inst.magic = 0;
        // SAFETY: `c` came from Box::into_raw in fmi2Instantiate, is live (magic checked) and
        // the reference above is no longer used.
        drop(unsafe { Box::from_raw(c.cast::<Instance>()) });
    });
}

/// `fmi2SetupExperiment`: start time (samples at startTime + k·Ts) and optional stop time;
/// the tolerance is ignored (the controller is a discrete-time system).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    toleranceDefined: fmi2Boolean,
    tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let _ = (toleranceDefined, tolerance);
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SetupExperiment, |inst| {
        let stop = (stopTimeDefined != fmi2False).then_some(stopTime);
        inst.model.setup_experiment(startTime, stop)?;
        Ok(fmi2OK)
    })
}

/// `fmi2EnterInitializationMode`.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::EnterInitializationMode, |inst| {
        inst.state = ModelState::InitializationMode;
        inst.log_event("fmi2EnterInitializationMode");
        Ok(fmi2OK)
    })
}

/// `fmi2ExitInitializationMode`: builds the controller; invalid parameters (e.g. λ ∉ (0, 2))
/// are reported here with the core's message naming the parameter.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::ExitInitializationMode, |inst| {
        inst.model.exit_initialization()?;
        inst.state = ModelState::StepComplete;
        let p = inst.model.params();
        inst.log_event(&format!(
            "fmi2ExitInitializationMode: method {}, lambda {}, mu {}, Ts {} s, start time {} s",
            p.method.code(),
            p.lambda,
            p.mu,
            p.ts,
            inst.model.time()
        ));
        Ok(fmi2OK)
    })
}

/// `fmi2Terminate`.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::Terminate, |inst| {
        inst.state = ModelState::Terminated;
        inst.log_event(&format!("fmi2Terminate at t = {}", inst.model.time()));
        Ok(fmi2OK)
    })
}

/// `fmi2Reset`: back to Instantiated with every start value.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::Reset, |inst| {
        inst.reset();
        inst.log_event("fmi2Reset");
        Ok(fmi2OK)
    })
}

// ------------------------------------------------------------------ get/set values (2.1.7)

/// `fmi2GetReal`: outputs are computed for the current sample from the current inputs.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: FMI contracts (module docs).
    unsafe { get_values(c, Function::GetReal, VarType::Real, vr, nvr, value, real_of) }
}

/// `fmi2GetInteger`.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: FMI contracts (module docs).
    unsafe {
        get_values(
            c,
            Function::GetInteger,
            VarType::Integer,
            vr,
            nvr,
            value,
            integer_of,
        )
    }
}

/// `fmi2GetBoolean`.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: FMI contracts (module docs).
    unsafe {
        get_values(
            c,
            Function::GetBoolean,
            VarType::Boolean,
            vr,
            nvr,
            value,
            boolean_of,
        )
    }
}

/// `fmi2GetString`: the FMU has no String variables, so every value reference is unknown.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetString, |_| {
        // SAFETY: `vr` holds `nvr` value references (caller's contract).
        let vrs = unsafe { input_array(vr, nvr, "vr") }?;
        // SAFETY: `value` has room for `nvr` strings (caller's contract).
        let _ = unsafe { output_array(value, nvr, "value") }?;
        match vrs.first() {
            Some(&r) => {
                Err(lookup(r, "String").expect_err("FopidController has no String variables"))
            }
            None => Ok(fmi2OK),
        }
    })
}

/// `fmi2SetReal`: inputs (finite values only), parameters before initialisation, tunable
/// gains `Kp`, `Ki`, `Kd` also in StepComplete.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    // SAFETY: FMI contracts (module docs).
    unsafe {
        set_values(
            c,
            Function::SetReal,
            VarType::Real,
            vr,
            nvr,
            value,
            Value::Real,
        )
    }
}

/// `fmi2SetInteger`.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    // SAFETY: FMI contracts (module docs).
    unsafe {
        set_values(
            c,
            Function::SetInteger,
            VarType::Integer,
            vr,
            nvr,
            value,
            Value::Integer,
        )
    }
}

/// `fmi2SetBoolean` (any non-zero value is true).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    // SAFETY: FMI contracts (module docs).
    unsafe {
        set_values(
            c,
            Function::SetBoolean,
            VarType::Boolean,
            vr,
            nvr,
            value,
            |b| Value::Boolean(b != fmi2False),
        )
    }
}

/// `fmi2SetString`: the FMU has no String variables, so every value reference is unknown.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SetString, |_| {
        // SAFETY: `vr` holds `nvr` value references (caller's contract).
        let vrs = unsafe { input_array(vr, nvr, "vr") }?;
        // SAFETY: `value` holds `nvr` strings (caller's contract).
        let _ = unsafe { input_array(value, nvr, "value") }?;
        match vrs.first() {
            Some(&r) => {
                Err(lookup(r, "String").expect_err("FopidController has no String variables"))
            }
            None => Ok(fmi2OK),
        }
    })
}

// --------------------------------------------------------------------- FMU state (2.1.8)

/// `fmi2GetFMUstate`: snapshot of the whole instance (a NULL `*FMUstate` gets a new state; a
/// live state of this instance is overwritten in place).
///
/// # Safety
/// See the module docs; `FMUstate` points to a NULL or live `fmi2FMUstate`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetFMUstate, |inst| {
        // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
        let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
        let handle = inst.save_state(handle_of(*slot))?;
        *slot = state_of(handle);
        inst.log_event(&format!("fmi2GetFMUstate at t = {}", inst.model.time()));
        Ok(fmi2OK)
    })
}

/// `fmi2SetFMUstate`: restore a state handed out by this instance.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SetFMUstate, |inst| {
        let saved = inst.saved_state(handle_of(FMUstate))?.clone();
        inst.state = saved.state;
        inst.model = saved.model;
        inst.log_event(&format!(
            "fmi2SetFMUstate: state {} at t = {}",
            inst.state,
            inst.model.time()
        ));
        Ok(fmi2OK)
    })
}

/// `fmi2FreeFMUstate`: release a state and set `*FMUstate` to NULL (a NULL state is ignored).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::FreeFMUstate, |inst| {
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
    })
}

/// `fmi2SerializedFMUstateSize`: bytes needed by [`fmi2SerializeFMUstate`].
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SerializedFMUstateSize, |inst| {
        // SAFETY: `size` points to a writable size_t (caller's contract).
        let size = unsafe { output_value(size, "size") }?;
        let saved = inst.saved_state(handle_of(FMUstate))?;
        *size = model::serialize_state(saved.state, &saved.model)?.len();
        Ok(fmi2OK)
    })
}

/// `fmi2SerializeFMUstate`: the versioned postcard format of [`model::serialize_state`];
/// a larger buffer is zero-padded.
///
/// # Safety
/// See the module docs; `serializedState` has room for `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SerializeFMUstate, |inst| {
        let saved = inst.saved_state(handle_of(FMUstate))?;
        let bytes = model::serialize_state(saved.state, &saved.model)?;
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
    })
}

/// `fmi2DeSerializeFMUstate`: parse and check a serialized state (magic, format version,
/// GUID, every value; garbage → fmi2Error with the reason) into a new FMU state.
///
/// # Safety
/// See the module docs; `serializedState` holds `size` bytes.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::DeSerializeFMUstate, |inst| {
        // SAFETY: `serializedState` holds `size` bytes (caller's contract); u8 and c_char
        // have the same size and alignment.
        let bytes = unsafe { input_array(serializedState.cast::<u8>(), size, "serializedState") }?;
        // SAFETY: `FMUstate` points to a writable fmi2FMUstate (caller's contract).
        let slot = unsafe { output_value(FMUstate, "FMUstate") }?;
        let (state, model) = model::deserialize_state(bytes)?;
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
    })
}

// ------------------------------------------------------------ not provided by this FMU

/// `fmi2GetDirectionalDerivative`: not provided (`providesDirectionalDerivative="false"`).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    let _ = (
        vUnknown_ref,
        nUnknown,
        vKnown_ref,
        nKnown,
        dvKnown,
        dvUnknown,
    );
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetDirectionalDerivative, |_| {
        Err(ShellError::Unsupported(
            "directional derivatives (providesDirectionalDerivative=\"false\")",
        ))
    })
}

/// `fmi2SetRealInputDerivatives`: not provided (`canInterpolateInputs="false"`).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *const fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::SetRealInputDerivatives, |_| {
        Err(ShellError::Unsupported(
            "input derivatives (canInterpolateInputs=\"false\"): inputs are held over a step",
        ))
    })
}

/// `fmi2GetRealOutputDerivatives`: not provided (`maxOutputDerivativeOrder="0"`).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    order: *const fmi2Integer,
    value: *mut fmi2Real,
) -> fmi2Status {
    let _ = (vr, nvr, order, value);
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetRealOutputDerivatives, |_| {
        Err(ShellError::Unsupported(
            "output derivatives (maxOutputDerivativeOrder=\"0\")",
        ))
    })
}

// ---------------------------------------------------------------- Co-Simulation (4.2)

/// `fmi2DoStep`: commit every controller sample in [t, t + h) with the inputs held. Checks
/// that t is the end of the previous step, h > 0, and t + h ≤ the stop time if defined.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    let _ = noSetFMUStatePriorToCurrentPoint;
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::DoStep, |inst| {
        inst.model
            .do_step(currentCommunicationPoint, communicationStepSize)?;
        Ok(fmi2OK)
    })
}

/// `fmi2CancelStep`: steps are synchronous, so there is never a step to cancel (fmi2Error,
/// illegal call sequence).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::CancelStep, |_| Ok(fmi2OK))
}

/// Log a status kind that is not available and return fmi2Discard.
fn discard(inst: &Instance, function: Function, kind: fmi2StatusKind, why: &str) -> fmi2Status {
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

const SYNCHRONOUS: &str = "this FMU steps synchronously, no fmi2DoStep is ever pending";

/// `fmi2GetStatus`: no kind is available (there are no asynchronous steps): fmi2Discard.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Status,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetStatus, |inst| {
        // SAFETY: `value` points to a writable fmi2Status (caller's contract).
        let _ = unsafe { output_value(value, "value") }?;
        Ok(discard(inst, Function::GetStatus, s, SYNCHRONOUS))
    })
}

/// `fmi2GetRealStatus`: `fmi2LastSuccessfulTime` = end of the last step.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Real,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetRealStatus, |inst| {
        // SAFETY: `value` points to a writable fmi2Real (caller's contract).
        let value = unsafe { output_value(value, "value") }?;
        if s == fmi2LastSuccessfulTime {
            *value = inst.model.time();
            Ok(fmi2OK)
        } else {
            Ok(discard(
                inst,
                Function::GetRealStatus,
                s,
                "only fmi2LastSuccessfulTime is a Real status",
            ))
        }
    })
}

/// `fmi2GetIntegerStatus`: FMI 2.0 defines no Integer status kind: fmi2Discard.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Integer,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetIntegerStatus, |inst| {
        // SAFETY: `value` points to a writable fmi2Integer (caller's contract).
        let _ = unsafe { output_value(value, "value") }?;
        Ok(discard(
            inst,
            Function::GetIntegerStatus,
            s,
            "FMI 2.0 defines no Integer status",
        ))
    })
}

/// `fmi2GetBooleanStatus`: `fmi2Terminated` is always false (the FMU never asks to stop).
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetBooleanStatus, |inst| {
        // SAFETY: `value` points to a writable fmi2Boolean (caller's contract).
        let value = unsafe { output_value(value, "value") }?;
        if s == fmi2Terminated {
            *value = fmi2False;
            Ok(fmi2OK)
        } else {
            Ok(discard(
                inst,
                Function::GetBooleanStatus,
                s,
                "only fmi2Terminated is a Boolean status",
            ))
        }
    })
}

/// `fmi2GetStringStatus`: `fmi2PendingStatus` is never available (no pending step): fmi2Discard.
///
/// # Safety
/// See the module docs.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: fmi2StatusKind,
    value: *mut fmi2String,
) -> fmi2Status {
    // SAFETY: FMI contract on `c` (module docs).
    let inst = unsafe { instance(c) };
    run(inst, Function::GetStringStatus, |inst| {
        // SAFETY: `value` points to a writable fmi2String (caller's contract).
        let _ = unsafe { output_value(value, "value") }?;
        Ok(discard(inst, Function::GetStringStatus, s, SYNCHRONOUS))
    })
}
