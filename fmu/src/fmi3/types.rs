//! The FMI 3.0 C types (`fmi3PlatformTypes.h`, `fmi3FunctionTypes.h` of FMI 3.0), written by
//! hand from the standard's headers for x86-64 Linux (no bindgen).
//!
//! Declarations only: the one definition of the FMI 3.0 ABI types, used by the exports in the
//! `fopid-controller-fmi3` crate and by its tests.
#![allow(non_camel_case_types, non_upper_case_globals, non_snake_case)]

use std::ffi::{c_char, c_int, c_void};

/// Pointer to an FMU instance (`fmi3Instance`).
pub type fmi3Instance = *mut c_void;
/// Pointer to the importer's environment, handed back to every callback.
pub type fmi3InstanceEnvironment = *mut c_void;
/// Pointer to an FMU state (`fmi3FMUState`).
pub type fmi3FMUState = *mut c_void;
/// Handle of a variable (`uint32_t`).
pub type fmi3ValueReference = u32;
/// Single-precision float.
pub type fmi3Float32 = f32;
/// Double-precision float.
pub type fmi3Float64 = f64;
/// 8-bit signed integer.
pub type fmi3Int8 = i8;
/// 8-bit unsigned integer.
pub type fmi3UInt8 = u8;
/// 16-bit signed integer.
pub type fmi3Int16 = i16;
/// 16-bit unsigned integer.
pub type fmi3UInt16 = u16;
/// 32-bit signed integer.
pub type fmi3Int32 = i32;
/// 32-bit unsigned integer.
pub type fmi3UInt32 = u32;
/// 64-bit signed integer.
pub type fmi3Int64 = i64;
/// 64-bit unsigned integer.
pub type fmi3UInt64 = u64;
/// C99 `bool` (one byte, 0 or 1). Arrays of it coming from C are read as bytes by the exports
/// (any non-zero byte is true), so a master's stray value never becomes an invalid Rust `bool`.
pub type fmi3Boolean = bool;
/// One character.
pub type fmi3Char = c_char;
/// NUL-terminated UTF-8 string.
pub type fmi3String = *const fmi3Char;
/// One byte (`uint8_t`) of binary data or of a serialized FMU state.
pub type fmi3Byte = u8;
/// Binary data (length passed out of band).
pub type fmi3Binary = *const fmi3Byte;
/// Clock activation (`bool`).
pub type fmi3Clock = bool;

/// Boolean true.
pub const fmi3True: fmi3Boolean = true;
/// Boolean false.
pub const fmi3False: fmi3Boolean = false;

/// `fmi3Status` (a C enum, passed as int).
pub type fmi3Status = c_int;
/// The call was successful.
pub const fmi3OK: fmi3Status = 0;
/// A non-critical problem was detected; the computation can continue.
pub const fmi3Warning: fmi3Status = 1;
/// The call was not performed; the FMU is in the same state as before.
pub const fmi3Discard: fmi3Status = 2;
/// The call failed; the instance is in state Terminated (FMI 3.0 §2.3.1).
pub const fmi3Error: fmi3Status = 3;
/// The model computations are irreparably corrupted for all instances (never returned here).
pub const fmi3Fatal: fmi3Status = 4;

/// `fmi3DependencyKind` (a C enum, passed as int).
pub type fmi3DependencyKind = c_int;
/// No dependency.
pub const fmi3Independent: fmi3DependencyKind = 0;
/// Constant factor.
pub const fmi3Constant: fmi3DependencyKind = 1;
/// Fixed factor.
pub const fmi3Fixed: fmi3DependencyKind = 2;
/// Tunable factor.
pub const fmi3Tunable: fmi3DependencyKind = 3;
/// Discrete factor.
pub const fmi3Discrete: fmi3DependencyKind = 4;
/// No particular structure.
pub const fmi3Dependent: fmi3DependencyKind = 5;

/// `fmi3IntervalQualifier` (a C enum, passed as int).
pub type fmi3IntervalQualifier = c_int;
/// The interval is not yet known.
pub const fmi3IntervalNotYetKnown: fmi3IntervalQualifier = 0;
/// The interval did not change.
pub const fmi3IntervalUnchanged: fmi3IntervalQualifier = 1;
/// The interval changed.
pub const fmi3IntervalChanged: fmi3IntervalQualifier = 2;

/// `fmi3LogMessageCallback`: NOT variadic in FMI 3.0; `message` is the finished text.
pub type fmi3LogMessageCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
);

/// `fmi3ClockUpdateCallback` (Scheduled Execution; never called).
pub type fmi3ClockUpdateCallback =
    unsafe extern "C" fn(instanceEnvironment: fmi3InstanceEnvironment);

/// `fmi3IntermediateUpdateCallback` (never called: `providesIntermediateUpdate="false"`).
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    instanceEnvironment: fmi3InstanceEnvironment,
    intermediateUpdateTime: fmi3Float64,
    intermediateVariableSetRequested: fmi3Boolean,
    intermediateVariableGetAllowed: fmi3Boolean,
    intermediateStepFinished: fmi3Boolean,
    canReturnEarly: fmi3Boolean,
    earlyReturnRequested: *mut fmi3Boolean,
    earlyReturnTime: *mut fmi3Float64,
);

/// `fmi3LockPreemptionCallback` (Scheduled Execution; never called).
pub type fmi3LockPreemptionCallback = unsafe extern "C" fn();

/// `fmi3UnlockPreemptionCallback` (Scheduled Execution; never called).
pub type fmi3UnlockPreemptionCallback = unsafe extern "C" fn();
