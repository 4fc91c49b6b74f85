//! The FMI 3.0 Co-Simulation C ABI of a model: the 75 functions of `fmi3FunctionTypes.h`,
//! written once as the macro [`crate::export_fmi3!`], which a cdylib invokes for its model to
//! export them as `#[no_mangle]` symbols (and nothing else: the FMU binary's linker script
//! hides every other symbol).
//!
//! Every function that takes an instance: NULL (or not an instance of this model) → fmi3Error
//! without logging (there is no logger to call); the call is checked against the state table
//! ([`Function::allowed_in`]); every pointer argument is checked ([`crate::fmi2::c_args`]); the body
//! runs inside `catch_unwind`; on any error `"<function>: <reason>"` is logged under
//! `logStatusError` and the instance enters Terminated (FMI 3.0 §2.3.1). The functions the
//! shell does not provide (Model Exchange, Scheduled Execution, Event Mode, clocks,
//! derivatives) are exported too, because importers resolve all of them at load (fmpy 0.3.32
//! does), and return fmi3Error with the reason.
//!
//! # Safety (all functions)
//! The caller must follow the FMI 3.0 standard: `instance` is NULL or an instance returned by
//! `fmi3InstantiateCoSimulation` of the same model and not yet freed, used by one thread at a
//! time; array arguments point to at least the given number of elements; strings are
//! NUL-terminated.
#![allow(non_snake_case)]

use std::panic::catch_unwind;
use std::ptr;

use crate::fmi2::c_args::tagged_mut;
pub use crate::fmi2::c_args::{
    handle_of, input_array, optional_string, optional_strings, output_array, output_value, state_of,
};
use crate::fmi3::instance::refuse_interface;
use crate::fmi3::types::*;
use crate::fmi3::{CoSimulationArgs, Fmi3Error, Fmi3Model, Instance, LogSink};
pub use logger::CLogger;

mod lifecycle;
mod logger;
mod state;
mod values;

/// Tag at the start of every live [`Handle`], checked on each call to catch a pointer that is
/// not an instance (e.g. an FMU state passed as instance). Cleared on free.
const INSTANCE_MAGIC: u64 = u64::from_le_bytes(*b"FOPID3in");

/// What an `fmi3Instance` points to: a tag and the instance.
pub struct Handle<M: Fmi3Model> {
    magic: u64,
    /// The instance.
    pub inst: Instance<M>,
}

/// The handle behind `instance`, if it is a live instance.
///
/// # Safety
/// `instance` must be NULL or a pointer returned by `fmi3InstantiateCoSimulation` of model `M`
/// that has not been freed, and no other reference to it may be live (FMI: one call at a time
/// per instance).
pub unsafe fn handle<'a, M: Fmi3Model>(instance: fmi3Instance) -> Option<&'a mut Handle<M>> {
    // SAFETY: forwarded from the caller; handles are boxed by `instantiate`.
    unsafe { tagged_mut(instance, INSTANCE_MAGIC, |handle: &Handle<M>| handle.magic) }
}

/// Booleans of a C input array (`fmi3Boolean` = C `bool`), read as bytes so that a byte other
/// than 0 or 1 is taken as true instead of becoming an invalid Rust `bool`.
///
/// # Safety
/// As [`input_array`] for `n` bytes.
pub unsafe fn input_booleans(
    ptr: *const bool,
    n: usize,
    argument: &'static str,
) -> Result<Vec<bool>, Fmi3Error> {
    // SAFETY: forwarded from the caller; a C bool is one byte.
    let bytes = unsafe { input_array(ptr.cast::<u8>(), n, argument) }?;
    Ok(bytes.iter().map(|&b| b != 0).collect())
}

/// Write `value` as a C `bool` (byte 0 or 1) through an output pointer.
///
/// # Safety
/// As [`output_value`] for one byte.
pub unsafe fn write_boolean(
    ptr: *mut bool,
    value: bool,
    argument: &'static str,
) -> Result<(), Fmi3Error> {
    // SAFETY: forwarded from the caller; a C bool is one byte and any byte may be overwritten.
    *unsafe { output_value(ptr.cast::<u8>(), argument) }? = u8::from(value);
    Ok(())
}

/// The arguments of `fmi3InstantiateCoSimulation` that the shell reads.
#[derive(Debug, Clone, Copy)]
pub struct RawCoSimulationArgs {
    /// `instanceName`.
    pub instance_name: fmi3String,
    /// `instantiationToken`.
    pub instantiation_token: fmi3String,
    /// `resourcePath`.
    pub resource_path: fmi3String,
    /// `loggingOn`.
    pub logging_on: fmi3Boolean,
    /// `eventModeUsed`.
    pub event_mode_used: fmi3Boolean,
    /// `earlyReturnAllowed`.
    pub early_return_allowed: fmi3Boolean,
    /// `requiredIntermediateVariables`.
    pub required_intermediate_variables: *const fmi3ValueReference,
    /// `nRequiredIntermediateVariables`.
    pub n_required_intermediate_variables: usize,
}

/// `fmi3InstantiateCoSimulation` of model `M`: a new instance, or NULL with the reason logged
/// (never unwinds).
///
/// # Safety
/// Strings NULL or NUL-terminated; `required_intermediate_variables` holds
/// `n_required_intermediate_variables` elements; the logger's callback NULL or valid.
pub unsafe fn instantiate<M: Fmi3Model>(raw: RawCoSimulationArgs, logger: CLogger) -> fmi3Instance {
    catch_unwind(|| {
        // SAFETY: NULL or NUL-terminated (FMI contract), for the three strings.
        let (name, token, resources) = unsafe {
            (
                optional_string(raw.instance_name),
                optional_string(raw.instantiation_token),
                optional_string(raw.resource_path),
            )
        };
        // SAFETY: the array holds `n` value references (FMI contract).
        let required = match unsafe {
            input_array(
                raw.required_intermediate_variables,
                raw.n_required_intermediate_variables,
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
            logging_on: raw.logging_on,
            event_mode_used: raw.event_mode_used,
            early_return_allowed: raw.early_return_allowed,
            required_intermediate_variables: required,
        };
        match Instance::<M>::instantiate_co_simulation(args, Box::new(logger)) {
            Some(inst) => Box::into_raw(Box::new(Handle {
                magic: INSTANCE_MAGIC,
                inst,
            }))
            .cast(),
            None => ptr::null_mut(),
        }
    })
    .unwrap_or(ptr::null_mut())
}

/// `fmi3InstantiateModelExchange` / `fmi3InstantiateScheduledExecution` of model `M`: NULL,
/// with a logged message naming `interface` (the shell's FMUs are Co-Simulation only).
pub fn refuse_other_interface<M: Fmi3Model>(
    logger: CLogger,
    function: &str,
    interface: &str,
) -> fmi3Instance {
    let _ = catch_unwind(|| refuse_interface::<M>(&logger, function, interface));
    ptr::null_mut()
}

/// `fmi3FreeInstance` of model `M`: release the instance and every FMU state it handed out.
/// NULL (or a pointer that is not an instance) is ignored.
///
/// # Safety
/// See the module docs; `instance` must not be used afterwards.
pub unsafe fn free_instance<M: Fmi3Model>(instance: fmi3Instance) {
    let _ = catch_unwind(|| {
        // SAFETY: FMI contract on the instance pointer (module docs).
        let Some(handle) = (unsafe { handle::<M>(instance) }) else {
            return;
        };
        handle.inst.log_event("fmi3FreeInstance");
        handle.magic = 0;
        // SAFETY: `instance` came from Box::into_raw in `instantiate`, is live (magic
        // checked) and the reference above is no longer used.
        drop(unsafe { Box::from_raw(instance.cast::<Handle<M>>()) });
    });
}

/// Defines one exported `fmi3*` function of an instance of `$model`: `#[unsafe(no_mangle)]
/// pub unsafe extern "C"`, the lookup of the instance behind its first argument, and
/// [`Instance::run`] around the body (state check, `catch_unwind`, error logging, Terminated
/// on error). The body gets the instance and returns `Result<(), Fmi3Error>`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_function {
    (
        $model:ty;
        $(#[$doc:meta])*
        fn $name:ident(instance $(, $arg:ident: $ty:ty)* $(,)?) as $function:ident,
        |$inst:pat_param| $body:expr
    ) => {
        $(#[$doc])*
        ///
        /// # Safety
        /// See `fopid_fmu::fmi3::exports`.
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            instance: $crate::fmi3::types::fmi3Instance $(, $arg: $ty)*
        ) -> $crate::fmi3::types::fmi3Status {
            // SAFETY: FMI contract on the instance pointer (module docs of the exports).
            let Some(handle) = (unsafe { $crate::fmi3::exports::handle::<$model>(instance) }) else {
                return $crate::fmi3::types::fmi3Error;
            };
            handle.inst.run(
                $crate::fmi3::Function::$function,
                |$inst: &mut $crate::fmi3::Instance<$model>| $body,
            )
        }
    };
}

/// Defines exported functions for a type the shell's models have no variables of: after the
/// array checks, the first value reference (if any) is reported unknown for `$ty`.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_no_such_type {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident($($arg:ident: $argty:ty),*) as $function:ident, $ty:literal;)+) => {
        $(
            $crate::__fmi3_function! { $model;
                $(#[$doc])*
                fn $name(instance, valueReferences: *const $crate::fmi3::types::fmi3ValueReference,
                         nValueReferences: usize $(, $arg: $argty)*) as $function,
                |inst| {
                    $(let _ = $arg;)*
                    // SAFETY: `valueReferences` holds `nValueReferences` elements (caller's
                    // contract).
                    let vrs = unsafe {
                        $crate::fmi3::exports::input_array(
                            valueReferences, nValueReferences, "valueReferences",
                        )
                    }?;
                    inst.no_variables_of_type($ty, vrs)
                }
            }
        )+
    };
}

/// Defines exported functions that are legal in no state of the shell's FMUs (their
/// state-table row is empty, so the body never runs and the call fails with "Illegal call
/// sequence" and the reason from [`Function::never_reason`]).
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi3_never_legal {
    ($model:ty; $($(#[$doc:meta])* fn $name:ident($($arg:ident: $argty:ty),*) as $function:ident;)+) => {
        $(
            $crate::__fmi3_function! { $model;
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

/// Exports the 75 `fmi3*` functions of the generic FMI 3.0 Co-Simulation shell for one model
/// (`$model`: [`Fmi3Model`]) from a cdylib, as `#[no_mangle] extern "C"` symbols, in a public
/// module `fmi3` of the invoking crate. Invoke it once, in the crate of the FMU binary.
#[macro_export]
macro_rules! export_fmi3 {
    ($model:ty) => {
        /// The FMI 3.0 C ABI of this FMU (see `fopid_fmu::fmi3::exports`).
        #[allow(non_snake_case)]
        pub mod fmi3 {
            #[allow(unused_imports)]
            use $crate::fmi2::shell::ShellError;
            use $crate::fmi3::Fmi3Error;
            #[allow(unused_imports)]
            use $crate::fmi3::exports::{
                handle_of, input_array, input_booleans, optional_strings, output_array,
                output_value, state_of, write_boolean,
            };
            #[allow(unused_imports)]
            use $crate::fmi3::types::*;
            $crate::__fmi3_lifecycle!($model);
            $crate::__fmi3_values!($model);
            $crate::__fmi3_state_and_step!($model);
        }
    };
}
