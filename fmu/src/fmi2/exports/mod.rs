//! The FMI 2.0 Co-Simulation C ABI of a model: the 34 `fmi2*` functions (FMI 2.0 common +
//! Co-Simulation API), written once as the macro [`crate::export_fmi2!`], which a cdylib
//! invokes for its model (`M`: [`Fmi2Model`]) to export them as `#[no_mangle] extern "C"`
//! symbols, and nothing else.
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
//! `fmi2Instantiate` of the same model and not yet freed, used by one thread at a time; array
//! arguments point to at least the given number of elements; strings are NUL-terminated.
//!
//! The functions that take an instance are written with the macro `__fmi2_function` (the
//! shared boilerplate above: [`instance`] and [`run`]); this module holds what the bodies of
//! several functions share, `values` the get/set bodies.
#![allow(non_snake_case)]

use std::ffi::{CStr, CString};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::ptr;

use super::instance::{INSTANCE_MAGIC, Instance, Logger};
use super::shell::{Fmi2Model, ShellError, panic_message};
use super::state::{Function, ModelState};
use super::types::*;
use crate::fmi2::c_args::tagged_mut;
pub use crate::fmi2::c_args::{
    handle_of, input_array, optional_string, optional_strings, output_array, output_value, state_of,
};
pub use values::{
    boolean_of, get_strings, get_values, integer_of, real_of, set_strings, set_values,
};

mod lifecycle;
mod state;
mod values;

// ------------------------------------------------------------------------------- helpers

/// The instance behind `c`, if `c` is a live instance.
///
/// # Safety
/// `c` must be NULL or a pointer returned by `fmi2Instantiate` of model `M` that has not been
/// freed, and no other reference to the instance may be live (FMI: one call at a time per
/// instance).
pub unsafe fn instance<'a, M: Fmi2Model>(c: fmi2Component) -> Option<&'a mut Instance<M>> {
    // SAFETY: forwarded from the caller; instances are boxed by fmi2Instantiate.
    unsafe { tagged_mut(c, INSTANCE_MAGIC, |inst: &Instance<M>| inst.magic) }
}

/// Run `body` for the instance as FMI function `function` (see the module docs); `None`
/// (NULL or not an instance) gives fmi2Error without logging.
pub fn run<M: Fmi2Model>(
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

/// Defines one exported `fmi2*` function of an instance of `$model`: `#[unsafe(no_mangle)]
/// pub unsafe extern "C"`, the lookup of the instance behind its first argument
/// ([`instance`]), and [`run`] around the body (state check, `catch_unwind`, error logging
/// and status mapping). The body gets the instance and returns `Result<fmi2Status,
/// ShellError>`. The `# Safety` section refers to the module docs of the exports, plus the
/// invocation's `safety:` note on pointer arguments if any.
#[doc(hidden)]
#[macro_export]
macro_rules! __fmi2_function {
    (
        $model:ty;
        $(#[$doc:meta])*
        $(safety: $safety:literal,)?
        fn $name:ident($c:ident: fmi2Component $(, $arg:ident: $ty:ty)* $(,)?) as $function:ident,
        |$inst:pat_param| $body:expr
    ) => {
        $(#[$doc])*
        ///
        /// # Safety
        #[doc = concat!("See `fopid_fmu::fmi2::exports`", $("; ", $safety,)? ".")]
        #[unsafe(no_mangle)]
        pub unsafe extern "C" fn $name(
            $c: $crate::fmi2::types::fmi2Component $(, $arg: $ty)*
        ) -> $crate::fmi2::types::fmi2Status {
            // SAFETY: FMI contract on the component (module docs of the exports).
            let inst = unsafe { $crate::fmi2::exports::instance::<$model>($c) };
            $crate::fmi2::exports::run(
                inst,
                $crate::fmi2::state::Function::$function,
                |$inst: &mut $crate::fmi2::instance::Instance<$model>| $body,
            )
        }
    };
}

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

/// `fmi2Instantiate` of model `M` (without `visible`, which is ignored), never unwinding: a
/// new Co-Simulation instance, or NULL (with a logged message when a logger is available) for
/// NULL callbacks/logger, a NULL or empty name, fmuType ≠ fmi2CoSimulation, a GUID that is
/// not the model's, or a model that cannot be made (its message).
///
/// # Safety
/// Strings NULL or NUL-terminated; `functions` NULL or a valid `fmi2CallbackFunctions`.
pub unsafe fn instantiate<M: Fmi2Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    fmu_guid: fmi2String,
    fmu_resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    catch_unwind(|| {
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
    })
    .unwrap_or(ptr::null_mut())
}

/// `fmi2FreeInstance` of model `M`: release the instance and every FMU state it handed out.
/// NULL (or a pointer that is not an instance) is ignored.
///
/// # Safety
/// See the module docs; `c` must not be used afterwards.
pub unsafe fn free_instance<M: Fmi2Model>(c: fmi2Component) {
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

/// Log a status kind that is not available and return fmi2Discard (the status queries).
pub fn discard<M: Fmi2Model>(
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
pub fn one_kind<M: Fmi2Model, T>(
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

/// Why no status kind of a pending step is available.
pub const SYNCHRONOUS: &str = "this FMU steps synchronously, no fmi2DoStep is ever pending";

/// Exports the 34 `fmi2*` functions of the generic FMI 2.0 Co-Simulation shell for one model
/// (`$model`: [`Fmi2Model`]) from a cdylib, as `#[no_mangle] extern "C"` symbols, in a public
/// module `fmi2` of the invoking crate whose functions are also re-exported at its root.
///
/// Invoke it once, at the root of the cdylib crate of one FMU, and in no crate that another
/// FMU's crate depends on (the symbols of two models would clash at link time).
#[macro_export]
macro_rules! export_fmi2 {
    ($model:ty) => {
        /// The FMI 2.0 C ABI of this FMU (see `fopid_fmu::fmi2::exports`).
        #[allow(non_snake_case)]
        pub mod fmi2 {
            #[allow(unused_imports)]
            use $crate::fmi2::description::{Value, VarType};
            #[allow(unused_imports)]
            use $crate::fmi2::exports::{
                SYNCHRONOUS, boolean_of, discard, get_strings, get_values, handle_of, input_array,
                integer_of, one_kind, optional_strings, output_array, output_value, real_of,
                set_strings, set_values, state_of,
            };
            #[allow(unused_imports)]
            use $crate::fmi2::shell::{Fmi2Model, ShellError};
            #[allow(unused_imports)]
            use $crate::fmi2::state::{Function, ModelState};
            #[allow(unused_imports)]
            use $crate::fmi2::types::*;
            $crate::__fmi2_lifecycle!($model);
            $crate::__fmi2_values!($model);
            $crate::__fmi2_state_and_step!($model);
        }
        pub use self::fmi2::*;
    };
}
