//! The FMI 3.0 Co-Simulation C ABI of `FopidController.fmu` (FMI 3.0): the 75 functions of
//! `fmi3FunctionTypes.h` as `#[no_mangle]` symbols, and nothing else (the build script hides
//! every symbol of the linked Rust libraries, among them the FMI 2.0 exports of `fopid-fmu`).
//!
//! The behaviour lives in the safe [`fopid_fmu::fmi3::Instance`] over the FMI 2.0 FMU's
//! model, so both FMUs compute the same numbers to the bit. This crate only turns C pointers
//! into slices and strings and calls it.
//!
//! Every function that takes an instance: NULL (or not an instance of this FMU) → fmi3Error
//! without logging (there is no logger to call); the call is checked against the state table
//! ([`Function::allowed_in`]); every pointer argument is checked; the body runs inside
//! `catch_unwind`; on any error `"<function>: <reason>"` is logged under `logStatusError`
//! and the instance enters Terminated (FMI 3.0 §2.3.1). The functions this FMU does not
//! provide (Model Exchange, Scheduled Execution, Event Mode, clocks, derivatives) are exported
//! because importers resolve all of them at load (fmpy 0.3.32 does), and return fmi3Error with
//! the reason.
//!
//! # Safety (all functions)
//! The caller must follow the FMI 3.0 standard: `instance` is NULL or an instance returned by
//! [`fmi3InstantiateCoSimulation`] and not yet freed, used by one thread at a time; array
//! arguments point to at least the given number of elements; strings are NUL-terminated.
#![allow(non_snake_case)]

use std::ffi::{CStr, c_char};
use std::panic::catch_unwind;
use std::ptr;

use fopid_fmu::fmi3::instance::refuse_interface;
use fopid_fmu::fmi3::types::*;
use fopid_fmu::fmi3::{CoSimulationArgs, Fmi3Error, Function, Instance, LogSink};

use args::{
    handle, handle_of, input_array, input_booleans, optional_string, output_array, output_value,
    state_of, write_boolean,
};
use logger::CLogger;

mod args;
mod logger;

/// What an `fmi3Instance` points to: a tag and the instance.
pub struct Handle {
    magic: u64,
    inst: Instance,
}

/// Defines one exported `fmi3*` function of an instance: `#[unsafe(no_mangle)] pub unsafe
/// extern "C"`, the lookup of the instance behind its first argument, and [`Instance::run`]
/// around the body (state check, `catch_unwind`, error logging, Terminated on error). The body
/// gets the instance and returns `Result<(), Fmi3Error>`.
macro_rules! export {
    (
        $(#[$doc:meta])*
        fn $name:ident(instance $(, $arg:ident: $ty:ty)* $(,)?) as $function:ident,
        |$inst:pat_param| $body:expr
    ) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See the crate docs.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(instance: fmi3Instance $(, $arg: $ty)*) -> fmi3Status {
            // SAFETY: FMI contract on the instance pointer (crate docs).
            let Some(handle) = (unsafe { handle(instance) }) else {
                return fmi3Error;
            };
            handle.inst.run(Function::$function, |$inst: &mut Instance| $body)
        }
    };
}

/// Defines exported functions that the FMU does not provide for a type it has no variables of:
/// after the array checks, the first value reference (if any) is reported unknown for `$ty`.
macro_rules! no_such_type {
    ($($(#[$doc:meta])* fn $name:ident($($arg:ident: $argty:ty),*) as $function:ident, $ty:literal;)+) => {
        $(
            export! {
                $(#[$doc])*
                fn $name(instance, valueReferences: *const fmi3ValueReference,
                         nValueReferences: usize $(, $arg: $argty)*) as $function,
                |inst| {
                    $(let _ = $arg;)*
                    // SAFETY: `valueReferences` holds `nValueReferences` elements (caller's
                    // contract).
                    let vrs = unsafe {
                        input_array(valueReferences, nValueReferences, "valueReferences")
                    }?;
                    inst.no_variables_of_type($ty, vrs)
                }
            }
        )+
    };
}

/// Defines exported functions that are legal in no state of this FMU (their state-table row is
/// empty, so the body never runs and the call fails with "Illegal call sequence" and the
/// reason from [`Function::never_reason`]).
macro_rules! never_legal {
    ($($(#[$doc:meta])* fn $name:ident($($arg:ident: $argty:ty),*) as $function:ident;)+) => {
        $(
            export! {
                $(#[$doc])*
                fn $name(instance $(, $arg: $argty)*) as $function,
                |_| {
                    $(let _ = $arg;)*
                    unreachable!(concat!(stringify!($name), " is legal in no state"))
                }
            }
        )+
    };
}

mod unsupported;

// ------------------------------------------------------------------ version and logging

/// `fmi3GetVersion`: `"3.0"`.
#[unsafe(no_mangle)]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

export! {
    /// `fmi3SetDebugLogging`: categories `logEvents` / `logStatusError` (all of them when
    /// `nCategories` = 0); an unknown category is an error naming it.
    fn fmi3SetDebugLogging(
        instance,
        loggingOn: fmi3Boolean,
        nCategories: usize,
        categories: *const fmi3String,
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
        inst.set_debug_logging(loggingOn, &names)
    }
}

// ------------------------------------------------------------------------- instantiation

/// # Safety
/// As [`fmi3InstantiateCoSimulation`].
#[allow(clippy::too_many_arguments)]
unsafe fn instantiate(
    instance_name: fmi3String,
    instantiation_token: fmi3String,
    resource_path: fmi3String,
    logging_on: fmi3Boolean,
    event_mode_used: fmi3Boolean,
    early_return_allowed: fmi3Boolean,
    required_intermediate_variables: *const fmi3ValueReference,
    n_required_intermediate_variables: usize,
    logger: CLogger,
) -> fmi3Instance {
    // SAFETY: NULL or NUL-terminated (FMI contract), for the three strings.
    let (name, token, resources) = unsafe {
        (
            optional_string(instance_name),
            optional_string(instantiation_token),
            optional_string(resource_path),
        )
    };
    // SAFETY: the array holds `n` value references (FMI contract).
    let required = match unsafe {
        input_array(
            required_intermediate_variables,
            n_required_intermediate_variables,
            "requiredIntermediateVariables",
        )
    } {
        Ok(required) => required,
        Err(e) => {
            logger.log(
                fmi3Error,
                "logStatusError",
                &format!("fmi3InstantiateCoSimulation: {e}"),
            );
            return ptr::null_mut();
        }
    };
    let args = CoSimulationArgs {
        instance_name: name.as_deref(),
        instantiation_token: token.as_deref(),
        resource_path: resources.as_deref(),
        logging_on,
        event_mode_used,
        early_return_allowed,
        required_intermediate_variables: required,
    };
    match Instance::instantiate_co_simulation(args, Box::new(logger)) {
        Some(inst) => Box::into_raw(Box::new(Handle {
            magic: args::INSTANCE_MAGIC,
            inst,
        }))
        .cast(),
        None => ptr::null_mut(),
    }
}

/// `fmi3InstantiateCoSimulation`: a new instance in state Instantiated, or NULL with the
/// reason logged (NULL or blank name, NULL or foreign instantiation token, `eventModeUsed`,
/// required intermediate variables). `visible` is ignored, `intermediateUpdate` is never
/// called (`providesIntermediateUpdate="false"`); `logMessage` may be NULL (no messages).
///
/// # Safety
/// Strings NULL or NUL-terminated; `requiredIntermediateVariables` holds
/// `nRequiredIntermediateVariables` elements; `logMessage` NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    earlyReturnAllowed: fmi3Boolean,
    requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    let _ = (visible, intermediateUpdate);
    let logger = CLogger::new(logMessage, instanceEnvironment);
    catch_unwind(|| {
        // SAFETY: the arguments satisfy fmi3InstantiateCoSimulation's contract (forwarded).
        unsafe {
            instantiate(
                instanceName,
                instantiationToken,
                resourcePath,
                loggingOn,
                eventModeUsed,
                earlyReturnAllowed,
                requiredIntermediateVariables,
                nRequiredIntermediateVariables,
                logger,
            )
        }
    })
    .unwrap_or(ptr::null_mut())
}

/// `fmi3InstantiateModelExchange`: NULL, with a logged message: this FMU is Co-Simulation only.
///
/// # Safety
/// `logMessage` NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
    );
    let logger = CLogger::new(logMessage, instanceEnvironment);
    let _ =
        catch_unwind(|| refuse_interface(&logger, "fmi3InstantiateModelExchange", "ModelExchange"));
    ptr::null_mut()
}

/// `fmi3InstantiateScheduledExecution`: NULL, with a logged message: Co-Simulation only.
///
/// # Safety
/// `logMessage` NULL or a valid callback.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    resourcePath: fmi3String,
    visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    clockUpdate: Option<fmi3ClockUpdateCallback>,
    lockPreemption: Option<fmi3LockPreemptionCallback>,
    unlockPreemption: Option<fmi3UnlockPreemptionCallback>,
) -> fmi3Instance {
    let _ = (
        instanceName,
        instantiationToken,
        resourcePath,
        visible,
        loggingOn,
    );
    let _ = (clockUpdate, lockPreemption, unlockPreemption);
    let logger = CLogger::new(logMessage, instanceEnvironment);
    let _ = catch_unwind(|| {
        refuse_interface(
            &logger,
            "fmi3InstantiateScheduledExecution",
            "ScheduledExecution",
        )
    });
    ptr::null_mut()
}

/// `fmi3FreeInstance`: release the instance and every FMU state it handed out. NULL (or a
/// pointer that is not an instance) is ignored.
///
/// # Safety
/// See the crate docs; `instance` must not be used afterwards.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    let _ = catch_unwind(|| {
        // SAFETY: FMI contract on the instance pointer (crate docs).
        let Some(handle) = (unsafe { handle(instance) }) else {
            return;
        };
        handle.inst.log_event("fmi3FreeInstance");
        handle.magic = 0;
        // SAFETY: `instance` came from Box::into_raw in fmi3InstantiateCoSimulation, is live
        // (magic checked) and the reference above is no longer used.
        drop(unsafe { Box::from_raw(instance.cast::<Handle>()) });
    });
}

// ------------------------------------------------------------ initialization and modes

export! {
    /// `fmi3EnterInitializationMode`: start time (samples at startTime + k·Ts) and optional
    /// stop time; the tolerance is ignored (the controller is a discrete-time system).
    fn fmi3EnterInitializationMode(
        instance,
        toleranceDefined: fmi3Boolean,
        tolerance: fmi3Float64,
        startTime: fmi3Float64,
        stopTimeDefined: fmi3Boolean,
        stopTime: fmi3Float64,
    ) as EnterInitializationMode,
    |inst| inst.enter_initialization_mode(
        toleranceDefined.then_some(tolerance),
        startTime,
        stopTimeDefined.then_some(stopTime),
    )
}

export! {
    /// `fmi3ExitInitializationMode`: builds the controller (invalid parameters are reported
    /// with the core's message naming the parameter) and enters Step Mode.
    fn fmi3ExitInitializationMode(instance) as ExitInitializationMode,
    |inst| inst.exit_initialization_mode()
}

export! {
    /// `fmi3Terminate`.
    fn fmi3Terminate(instance) as Terminate,
    |inst| inst.terminate()
}

export! {
    /// `fmi3Reset`: back to Instantiated with every start value.
    fn fmi3Reset(instance) as Reset,
    |inst| inst.reset()
}

never_legal! {
    /// `fmi3EnterEventMode`: never legal (`hasEventMode="false"`).
    fn fmi3EnterEventMode() as EnterEventMode;
    /// `fmi3EnterStepMode`: never legal (Step Mode is entered by fmi3ExitInitializationMode).
    fn fmi3EnterStepMode() as EnterStepMode;
    /// `fmi3EnterConfigurationMode`: never legal (no structural parameters).
    fn fmi3EnterConfigurationMode() as EnterConfigurationMode;
    /// `fmi3ExitConfigurationMode`: never legal (no structural parameters).
    fn fmi3ExitConfigurationMode() as ExitConfigurationMode;
    /// `fmi3EvaluateDiscreteStates`: never legal (no Event Mode).
    fn fmi3EvaluateDiscreteStates() as EvaluateDiscreteStates;
    /// `fmi3UpdateDiscreteStates`: never legal (no Event Mode).
    fn fmi3UpdateDiscreteStates(
        discreteStatesNeedUpdate: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
        nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
        valuesOfContinuousStatesChanged: *mut fmi3Boolean,
        nextEventTimeDefined: *mut fmi3Boolean,
        nextEventTime: *mut fmi3Float64
    ) as UpdateDiscreteStates;
    /// `fmi3EnterContinuousTimeMode`: Model Exchange only.
    fn fmi3EnterContinuousTimeMode() as EnterContinuousTimeMode;
    /// `fmi3CompletedIntegratorStep`: Model Exchange only.
    fn fmi3CompletedIntegratorStep(
        noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
        enterEventMode: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean
    ) as CompletedIntegratorStep;
    /// `fmi3SetTime`: Model Exchange only.
    fn fmi3SetTime(time: fmi3Float64) as SetTime;
    /// `fmi3SetContinuousStates`: Model Exchange only.
    fn fmi3SetContinuousStates(
        continuousStates: *const fmi3Float64,
        nContinuousStates: usize
    ) as SetContinuousStates;
    /// `fmi3GetContinuousStateDerivatives`: Model Exchange only.
    fn fmi3GetContinuousStateDerivatives(
        derivatives: *mut fmi3Float64,
        nContinuousStates: usize
    ) as GetContinuousStateDerivatives;
    /// `fmi3GetEventIndicators`: Model Exchange only.
    fn fmi3GetEventIndicators(
        eventIndicators: *mut fmi3Float64,
        nEventIndicators: usize
    ) as GetEventIndicators;
    /// `fmi3GetContinuousStates`: Model Exchange only.
    fn fmi3GetContinuousStates(
        continuousStates: *mut fmi3Float64,
        nContinuousStates: usize
    ) as GetContinuousStates;
    /// `fmi3GetNominalsOfContinuousStates`: Model Exchange only.
    fn fmi3GetNominalsOfContinuousStates(
        nominals: *mut fmi3Float64,
        nContinuousStates: usize
    ) as GetNominalsOfContinuousStates;
    /// `fmi3GetNumberOfEventIndicators`: Model Exchange only.
    fn fmi3GetNumberOfEventIndicators(nEventIndicators: *mut usize) as GetNumberOfEventIndicators;
    /// `fmi3GetNumberOfContinuousStates`: Model Exchange only.
    fn fmi3GetNumberOfContinuousStates(nContinuousStates: *mut usize) as GetNumberOfContinuousStates;
    /// `fmi3ActivateModelPartition`: Scheduled Execution only.
    fn fmi3ActivateModelPartition(
        clockReference: fmi3ValueReference,
        activationTime: fmi3Float64
    ) as ActivateModelPartition;
}

// ------------------------------------------------------------- getting and setting values

export! {
    /// `fmi3GetFloat64`: outputs are computed for the current sample from the current inputs
    /// (direct feedthrough, as the FMI 2.0 FMU); `time` is the current communication point.
    fn fmi3GetFloat64(
        instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *mut fmi3Float64,
        nValues: usize,
    ) as GetFloat64,
    |inst| {
        // SAFETY: FMI array contracts (crate docs).
        let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
        // SAFETY: FMI array contracts (crate docs).
        let values = unsafe { output_array(values, nValues, "values") }?;
        inst.get_float64(vrs, values)
    }
}

export! {
    /// `fmi3GetInt32`.
    fn fmi3GetInt32(
        instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *mut fmi3Int32,
        nValues: usize,
    ) as GetInt32,
    |inst| {
        // SAFETY: FMI array contracts (crate docs).
        let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
        // SAFETY: FMI array contracts (crate docs).
        let values = unsafe { output_array(values, nValues, "values") }?;
        inst.get_int32(vrs, values)
    }
}

export! {
    /// `fmi3GetBoolean` (written as C `bool` bytes 0/1).
    fn fmi3GetBoolean(
        instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *mut fmi3Boolean,
        nValues: usize,
    ) as GetBoolean,
    |inst| {
        // SAFETY: FMI array contracts (crate docs).
        let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
        // SAFETY: FMI array contracts (crate docs); the output is written as bytes.
        let out = unsafe { output_array(values.cast::<u8>(), nValues, "values") }?;
        let mut booleans = vec![false; out.len()];
        inst.get_boolean(vrs, &mut booleans)?;
        for (slot, b) in out.iter_mut().zip(booleans) {
            *slot = u8::from(b);
        }
        Ok(())
    }
}

export! {
    /// `fmi3SetFloat64`: inputs (finite values only), parameters before initialisation, the
    /// tunable gains `Kp`, `Ki`, `Kd` also in Step Mode.
    fn fmi3SetFloat64(
        instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *const fmi3Float64,
        nValues: usize,
    ) as SetFloat64,
    |inst| {
        // SAFETY: FMI array contracts (crate docs).
        let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
        // SAFETY: FMI array contracts (crate docs).
        let values = unsafe { input_array(values, nValues, "values") }?;
        inst.set_float64(vrs, values)
    }
}

export! {
    /// `fmi3SetInt32`.
    fn fmi3SetInt32(
        instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *const fmi3Int32,
        nValues: usize,
    ) as SetInt32,
    |inst| {
        // SAFETY: FMI array contracts (crate docs).
        let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
        // SAFETY: FMI array contracts (crate docs).
        let values = unsafe { input_array(values, nValues, "values") }?;
        inst.set_int32(vrs, values)
    }
}

export! {
    /// `fmi3SetBoolean` (any non-zero byte is true).
    fn fmi3SetBoolean(
        instance,
        valueReferences: *const fmi3ValueReference,
        nValueReferences: usize,
        values: *const fmi3Boolean,
        nValues: usize,
    ) as SetBoolean,
    |inst| {
        // SAFETY: FMI array contracts (crate docs).
        let vrs = unsafe { input_array(valueReferences, nValueReferences, "valueReferences") }?;
        // SAFETY: FMI array contracts (crate docs).
        let values = unsafe { input_booleans(values, nValues, "values") }?;
        inst.set_boolean(vrs, &values)
    }
}

no_such_type! {
    /// `fmi3GetFloat32`: the FMU has no Float32 variables (error naming the value reference).
    fn fmi3GetFloat32(values: *mut fmi3Float32, nValues: usize) as GetFloat32, "Float32";
    /// `fmi3GetInt8`: no Int8 variables.
    fn fmi3GetInt8(values: *mut fmi3Int8, nValues: usize) as GetInt8, "Int8";
    /// `fmi3GetUInt8`: no UInt8 variables.
    fn fmi3GetUInt8(values: *mut fmi3UInt8, nValues: usize) as GetUInt8, "UInt8";
    /// `fmi3GetInt16`: no Int16 variables.
    fn fmi3GetInt16(values: *mut fmi3Int16, nValues: usize) as GetInt16, "Int16";
    /// `fmi3GetUInt16`: no UInt16 variables.
    fn fmi3GetUInt16(values: *mut fmi3UInt16, nValues: usize) as GetUInt16, "UInt16";
    /// `fmi3GetUInt32`: no UInt32 variables.
    fn fmi3GetUInt32(values: *mut fmi3UInt32, nValues: usize) as GetUInt32, "UInt32";
    /// `fmi3GetInt64`: no Int64 variables.
    fn fmi3GetInt64(values: *mut fmi3Int64, nValues: usize) as GetInt64, "Int64";
    /// `fmi3GetUInt64`: no UInt64 variables.
    fn fmi3GetUInt64(values: *mut fmi3UInt64, nValues: usize) as GetUInt64, "UInt64";
    /// `fmi3GetString`: no String variables.
    fn fmi3GetString(values: *mut fmi3String, nValues: usize) as GetString, "String";
    /// `fmi3GetBinary`: no Binary variables.
    fn fmi3GetBinary(valueSizes: *mut usize, values: *mut fmi3Binary, nValues: usize)
        as GetBinary, "Binary";
    /// `fmi3GetClock`: no Clock variables.
    fn fmi3GetClock(values: *mut fmi3Clock) as GetClock, "Clock";
    /// `fmi3SetFloat32`: no Float32 variables.
    fn fmi3SetFloat32(values: *const fmi3Float32, nValues: usize) as SetFloat32, "Float32";
    /// `fmi3SetInt8`: no Int8 variables.
    fn fmi3SetInt8(values: *const fmi3Int8, nValues: usize) as SetInt8, "Int8";
    /// `fmi3SetUInt8`: no UInt8 variables.
    fn fmi3SetUInt8(values: *const fmi3UInt8, nValues: usize) as SetUInt8, "UInt8";
    /// `fmi3SetInt16`: no Int16 variables.
    fn fmi3SetInt16(values: *const fmi3Int16, nValues: usize) as SetInt16, "Int16";
    /// `fmi3SetUInt16`: no UInt16 variables.
    fn fmi3SetUInt16(values: *const fmi3UInt16, nValues: usize) as SetUInt16, "UInt16";
    /// `fmi3SetUInt32`: no UInt32 variables.
    fn fmi3SetUInt32(values: *const fmi3UInt32, nValues: usize) as SetUInt32, "UInt32";
    /// `fmi3SetInt64`: no Int64 variables.
    fn fmi3SetInt64(values: *const fmi3Int64, nValues: usize) as SetInt64, "Int64";
    /// `fmi3SetUInt64`: no UInt64 variables.
    fn fmi3SetUInt64(values: *const fmi3UInt64, nValues: usize) as SetUInt64, "UInt64";
    /// `fmi3SetString`: no String variables.
    fn fmi3SetString(values: *const fmi3String, nValues: usize) as SetString, "String";
    /// `fmi3SetBinary`: no Binary variables.
    fn fmi3SetBinary(valueSizes: *const usize, values: *const fmi3Binary, nValues: usize)
        as SetBinary, "Binary";
    /// `fmi3SetClock`: no Clock variables.
    fn fmi3SetClock(values: *const fmi3Clock) as SetClock, "Clock";
    /// `fmi3GetIntervalDecimal`: no Clock variables.
    fn fmi3GetIntervalDecimal(intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier)
        as GetIntervalDecimal, "Clock";
    /// `fmi3GetIntervalFraction`: no Clock variables.
    fn fmi3GetIntervalFraction(
        counters: *mut fmi3UInt64,
        resolutions: *mut fmi3UInt64,
        qualifiers: *mut fmi3IntervalQualifier
    ) as GetIntervalFraction, "Clock";
    /// `fmi3GetShiftDecimal`: no Clock variables.
    fn fmi3GetShiftDecimal(shifts: *mut fmi3Float64) as GetShiftDecimal, "Clock";
    /// `fmi3GetShiftFraction`: no Clock variables.
    fn fmi3GetShiftFraction(counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64)
        as GetShiftFraction, "Clock";
    /// `fmi3SetIntervalDecimal`: no Clock variables.
    fn fmi3SetIntervalDecimal(intervals: *const fmi3Float64) as SetIntervalDecimal, "Clock";
    /// `fmi3SetIntervalFraction`: no Clock variables.
    fn fmi3SetIntervalFraction(counters: *const fmi3UInt64, resolutions: *const fmi3UInt64)
        as SetIntervalFraction, "Clock";
    /// `fmi3SetShiftDecimal`: no Clock variables.
    fn fmi3SetShiftDecimal(shifts: *const fmi3Float64) as SetShiftDecimal, "Clock";
    /// `fmi3SetShiftFraction`: no Clock variables.
    fn fmi3SetShiftFraction(counters: *const fmi3UInt64, resolutions: *const fmi3UInt64)
        as SetShiftFraction, "Clock";
}

// ------------------------------------------------------------------ variable dependencies

export! {
    /// `fmi3GetNumberOfVariableDependencies` of an output: 2 (setpoint and measurement).
    fn fmi3GetNumberOfVariableDependencies(
        instance,
        valueReference: fmi3ValueReference,
        nDependencies: *mut usize,
    ) as GetNumberOfVariableDependencies,
    |inst| {
        // SAFETY: `nDependencies` points to a writable size_t (caller's contract).
        let out = unsafe { output_value(nDependencies, "nDependencies") }?;
        *out = inst.number_of_variable_dependencies(valueReference)?;
        Ok(())
    }
}

export! {
    /// `fmi3GetVariableDependencies` of an output: both inputs, kind fmi3Dependent, element
    /// indices 0 (every variable is a scalar).
    fn fmi3GetVariableDependencies(
        instance,
        dependent: fmi3ValueReference,
        elementIndicesOfDependent: *mut usize,
        independents: *mut fmi3ValueReference,
        elementIndicesOfIndependents: *mut usize,
        dependencyKinds: *mut fmi3DependencyKind,
        nDependencies: usize,
    ) as GetVariableDependencies,
    |inst| {
        let n = nDependencies;
        // SAFETY: each array has room for `nDependencies` elements (caller's contract).
        let (a, b, c, d) = unsafe {
            (
                output_array(elementIndicesOfDependent, n, "elementIndicesOfDependent")?,
                output_array(independents, n, "independents")?,
                output_array(elementIndicesOfIndependents, n, "elementIndicesOfIndependents")?,
                output_array(dependencyKinds, n, "dependencyKinds")?,
            )
        };
        inst.variable_dependencies(dependent, a, b, c, d)
    }
}

// -------------------------------------------------------------------------- FMU state

export! {
    /// `fmi3GetFMUState`: snapshot of the whole instance (a NULL `*FMUState` gets a new state;
    /// a live state of this instance is overwritten in place).
    fn fmi3GetFMUState(instance, FMUState: *mut fmi3FMUState) as GetFMUState,
    |inst| {
        // SAFETY: `FMUState` points to a writable fmi3FMUState (caller's contract).
        let slot = unsafe { output_value(FMUState, "FMUState") }?;
        *slot = state_of(inst.get_fmu_state(handle_of(*slot))?);
        Ok(())
    }
}

export! {
    /// `fmi3SetFMUState`: restore a state handed out by this instance.
    fn fmi3SetFMUState(instance, FMUState: fmi3FMUState) as SetFMUState,
    |inst| inst.set_fmu_state(handle_of(FMUState))
}

export! {
    /// `fmi3FreeFMUState`: release a state and set `*FMUState` to NULL (NULL is ignored).
    fn fmi3FreeFMUState(instance, FMUState: *mut fmi3FMUState) as FreeFMUState,
    |inst| {
        // SAFETY: `FMUState` points to a writable fmi3FMUState (caller's contract).
        let slot = unsafe { output_value(FMUState, "FMUState") }?;
        inst.free_fmu_state(handle_of(*slot))?;
        *slot = ptr::null_mut();
        Ok(())
    }
}

export! {
    /// `fmi3SerializedFMUStateSize`: bytes needed by [`fmi3SerializeFMUState`].
    fn fmi3SerializedFMUStateSize(
        instance,
        FMUState: fmi3FMUState,
        size: *mut usize,
    ) as SerializedFMUStateSize,
    |inst| {
        // SAFETY: `size` points to a writable size_t (caller's contract).
        let size = unsafe { output_value(size, "size") }?;
        *size = inst.serialize_fmu_state(handle_of(FMUState))?.len();
        Ok(())
    }
}

export! {
    /// `fmi3SerializeFMUState`: the FMI 2.0 FMU's versioned postcard format; a larger buffer
    /// is zero-padded.
    fn fmi3SerializeFMUState(
        instance,
        FMUState: fmi3FMUState,
        serializedState: *mut fmi3Byte,
        size: usize,
    ) as SerializeFMUState,
    |inst| {
        let bytes = inst.serialize_fmu_state(handle_of(FMUState))?;
        if size < bytes.len() {
            return Err(Fmi3Error::BadArgument(format!(
                "size = {size} is too small: the serialized FMU state has {} bytes (see \
                 fmi3SerializedFMUStateSize)",
                bytes.len()
            )));
        }
        // SAFETY: `serializedState` has room for `size` bytes (caller's contract).
        let out = unsafe { output_array(serializedState, size, "serializedState") }?;
        out[..bytes.len()].copy_from_slice(&bytes);
        out[bytes.len()..].fill(0);
        Ok(())
    }
}

export! {
    /// `fmi3DeserializeFMUState`: parse and check a serialized state (signature, format
    /// version, token, every value; garbage → fmi3Error with the reason) into a new FMU state,
    /// or into `*FMUState` if that is a live state of this instance.
    fn fmi3DeserializeFMUState(
        instance,
        serializedState: *const fmi3Byte,
        size: usize,
        FMUState: *mut fmi3FMUState,
    ) as DeserializeFMUState,
    |inst| {
        // SAFETY: `serializedState` holds `size` bytes (caller's contract).
        let bytes = unsafe { input_array(serializedState, size, "serializedState") }?;
        // SAFETY: `FMUState` points to a writable fmi3FMUState (caller's contract).
        let slot = unsafe { output_value(FMUState, "FMUState") }?;
        *slot = state_of(inst.deserialize_fmu_state(bytes, handle_of(*slot))?);
        Ok(())
    }
}

// ---------------------------------------------------------------------- Co-Simulation

export! {
    /// `fmi3DoStep`: commit every controller sample in [t, t + h) with the inputs held. Checks
    /// that t is the end of the previous step, h > 0 and t + h ≤ the stop time if defined.
    /// Out-arguments: no event handling, no termination request, no early return;
    /// `lastSuccessfulTime` = t + h.
    fn fmi3DoStep(
        instance,
        currentCommunicationPoint: fmi3Float64,
        communicationStepSize: fmi3Float64,
        noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
        eventHandlingNeeded: *mut fmi3Boolean,
        terminateSimulation: *mut fmi3Boolean,
        earlyReturn: *mut fmi3Boolean,
        lastSuccessfulTime: *mut fmi3Float64,
    ) as DoStep,
    |inst| {
        let _ = noSetFMUStatePriorToCurrentPoint;
        // SAFETY: the four out-arguments point to writable values (caller's contract); they
        // are checked before the step so that a bad pointer leaves the instance unchanged.
        let last = unsafe { output_value(lastSuccessfulTime, "lastSuccessfulTime") }?;
        for (pointer, argument) in [
            (eventHandlingNeeded, "eventHandlingNeeded"),
            (terminateSimulation, "terminateSimulation"),
            (earlyReturn, "earlyReturn"),
        ] {
            // SAFETY: as above.
            unsafe { write_boolean(pointer, false, argument) }?;
        }
        *last = inst.do_step(currentCommunicationPoint, communicationStepSize)?;
        Ok(())
    }
}
