//! The FMI 2.0 C types (`fmi2TypesPlatform.h`, `fmi2FunctionTypes.h`), written from the
//! standard (FMI 2.0.4, section 2.1) for the "default" platform (x86-64 Linux).
//!
//! FFI declarations only (no code): the one definition of the ABI's types, used by this FMU's
//! exports and by the orchestrator's FMU importer.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_uint, c_void};

/// Pointer to an FMU instance (`fmi2Component`).
pub type fmi2Component = *mut c_void;
/// Pointer to the master's environment, handed back to the logger.
pub type fmi2ComponentEnvironment = *mut c_void;
/// Pointer to an FMU state (`fmi2FMUstate`).
pub type fmi2FMUstate = *mut c_void;
/// Value reference of a variable.
pub type fmi2ValueReference = c_uint;
/// Real value.
pub type fmi2Real = f64;
/// Integer value.
pub type fmi2Integer = c_int;
/// Boolean value (`fmi2True` / `fmi2False`).
pub type fmi2Boolean = c_int;
/// Character.
pub type fmi2Char = c_char;
/// NUL-terminated string.
pub type fmi2String = *const fmi2Char;
/// Byte of a serialised FMU state.
pub type fmi2Byte = c_char;

/// Boolean true.
pub const fmi2True: fmi2Boolean = 1;
/// Boolean false.
pub const fmi2False: fmi2Boolean = 0;

/// `fmi2Status` (a C enum, passed as int).
pub type fmi2Status = c_int;
/// All well.
pub const fmi2OK: fmi2Status = 0;
/// Things are not quite right, but the computation can continue.
pub const fmi2Warning: fmi2Status = 1;
/// The request was not performed (e.g. a status kind that is not available).
pub const fmi2Discard: fmi2Status = 2;
/// The FMU encountered an error; the instance is in state Error.
pub const fmi2Error: fmi2Status = 3;
/// The model computations are irreparably corrupted for all instances.
pub const fmi2Fatal: fmi2Status = 4;
/// An asynchronous step is still running (never used: this FMU steps synchronously).
pub const fmi2Pending: fmi2Status = 5;

/// `fmi2Type` (a C enum, passed as int).
pub type fmi2Type = c_int;
/// Model Exchange (not supported by this FMU).
pub const fmi2ModelExchange: fmi2Type = 0;
/// Co-Simulation.
pub const fmi2CoSimulation: fmi2Type = 1;

/// `fmi2StatusKind` (a C enum, passed as int).
pub type fmi2StatusKind = c_int;
/// Status of an asynchronous `fmi2DoStep`.
pub const fmi2DoStepStatus: fmi2StatusKind = 0;
/// Description of a pending asynchronous step.
pub const fmi2PendingStatus: fmi2StatusKind = 1;
/// End time of the last successful `fmi2DoStep`.
pub const fmi2LastSuccessfulTime: fmi2StatusKind = 2;
/// Whether the slave wants to terminate the simulation.
pub const fmi2Terminated: fmi2StatusKind = 3;

/// `fmi2CallbackLogger`: a C-variadic function; `message` is a printf format.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);
/// `fmi2CallbackAllocateMemory` (calloc-like). Never called: canNotUseMemoryManagementFunctions.
pub type fmi2CallbackAllocateMemory = unsafe extern "C" fn(usize, usize) -> *mut c_void;
/// `fmi2CallbackFreeMemory`. Never called: canNotUseMemoryManagementFunctions.
pub type fmi2CallbackFreeMemory = unsafe extern "C" fn(*mut c_void);
/// `fmi2StepFinished` (asynchronous steps only; never called).
pub type fmi2StepFinished = unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status);

/// `fmi2CallbackFunctions`, passed by the master to `fmi2Instantiate`. Every member is a
/// nullable C pointer; `Option<fn>` has the same layout as a nullable function pointer.
#[repr(C)]
#[derive(Debug, Clone, Copy)]
pub struct fmi2CallbackFunctions {
    /// Logger (required by this FMU).
    pub logger: Option<fmi2CallbackLogger>,
    /// Memory allocation (ignored).
    pub allocateMemory: Option<fmi2CallbackAllocateMemory>,
    /// Memory release (ignored).
    pub freeMemory: Option<fmi2CallbackFreeMemory>,
    /// Asynchronous step notification (ignored).
    pub stepFinished: Option<fmi2StepFinished>,
    /// Passed back as the first argument of every logger call.
    pub componentEnvironment: fmi2ComponentEnvironment,
}

/// The 34 functions of FMI 2.0.4 §2.1 (common) and §4.2 (Co-Simulation), in the order of
/// `fmi2Functions.h`: what every FMU binary of the shell exports ([`crate::export_fmi2!`]) and
/// what an importer resolves.
pub const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];
