//! The FMI 2.0 C ABI as seen by the importer: the types of `fmi2TypesPlatform.h` and
//! `fmi2FunctionTypes.h` written out by hand (no bindgen), the table of the 34 common +
//! co-simulation functions resolved from an FMU's shared library, and the logger callback.
//!
//! The logger (`fmi2CallbackLogger`) is variadic; it is the C shim `csrc/fmi_logger.c`
//! (`fopid_importer_logger`), which formats the message with `vsnprintf` and calls
//! [`log_message`] here with the finished text, through the pointer [`install_receiver`] gives
//! it (no Rust symbol is exported by name).

use std::ffi::{CStr, c_char, c_void};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

use super::error::{ImportError, LogRecord, Status};
use super::instance::LogSink;

// The FMI 2.0 C types are the FMU crate's (one definition of the ABI for both sides). The
// importer keeps the `fmi2CallbackFunctions` it passes boxed inside the [`super::Instance`]
// until `fmi2FreeInstance` returned: FMI 2.0 allows the FMU to keep the pointer.
pub use fopid_fmu::fmi2::types::{
    FMI2_CS_FUNCTIONS, fmi2Boolean, fmi2Byte, fmi2CallbackFunctions, fmi2CoSimulation,
    fmi2Component, fmi2ComponentEnvironment, fmi2FMUstate, fmi2False, fmi2Integer, fmi2Real,
    fmi2Status, fmi2StatusKind, fmi2String, fmi2True, fmi2Type, fmi2ValueReference,
};

unsafe extern "C" {
    /// The variadic logger shim of `csrc/fmi_logger.c`.
    pub fn fopid_importer_logger(
        component_environment: fmi2ComponentEnvironment,
        instance_name: fmi2String,
        status: fmi2Status,
        category: fmi2String,
        message: fmi2String,
        ...
    );
    /// Installs the receiver of the shim's formatted messages.
    fn fopid_importer_set_receiver(
        receiver: unsafe extern "C" fn(
            fmi2ComponentEnvironment,
            fmi2String,
            fmi2Status,
            fmi2String,
            fmi2String,
        ),
    );
    /// C `calloc`, handed to the FMU as `allocateMemory`.
    pub fn calloc(nobj: usize, size: usize) -> *mut c_void;
    /// C `free`, handed to the FMU as `freeMemory`.
    pub fn free(obj: *mut c_void);
}

/// Copies a C string the FMU handed us into an owned `String` (lossy UTF-8; NULL → "").
///
/// # Safety
/// `ptr` is NULL or points at a NUL-terminated string valid for the duration of the call.
pub unsafe fn string_from_c(ptr: *const c_char) -> String {
    if ptr.is_null() {
        String::new()
    } else {
        // SAFETY: non-NULL and NUL-terminated by the caller's contract.
        unsafe { CStr::from_ptr(ptr) }
            .to_string_lossy()
            .into_owned()
    }
}

/// Hand [`log_message`] to the C shim (once per process; before the first fmi2Instantiate).
pub fn install_receiver() {
    static INSTALLED: std::sync::Once = std::sync::Once::new();
    INSTALLED.call_once(|| {
        // SAFETY: the C function only stores the pointer; `log_message` has the receiver's
        // C signature and lives for the whole program.
        unsafe { fopid_importer_set_receiver(log_message) }
    });
}

/// Receives every message the FMU logs, already formatted by the C shim: records it in the
/// instance's [`LogSink`] (the `componentEnvironment`) and forwards it to the `log` crate
/// (target `fmu`; see [`LogSink::push`] for the levels). Never unwinds into C.
///
/// # Safety
/// `component_environment` is NULL or the `*const LogSink` the importer passed to
/// `fmi2Instantiate` (kept alive by the instance); the strings are NULL or NUL-terminated.
pub unsafe extern "C" fn log_message(
    component_environment: fmi2ComponentEnvironment,
    instance_name: fmi2String,
    status: fmi2Status,
    category: fmi2String,
    message: fmi2String,
) {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: NULL or NUL-terminated strings, valid during this callback (FMI 2.0 logger).
        let (instance_name, category, message) = unsafe {
            (
                string_from_c(instance_name),
                string_from_c(category),
                string_from_c(message),
            )
        };
        let record = LogRecord {
            instance_name,
            status: Status::from_raw(status),
            category,
            message,
        };
        if component_environment.is_null() {
            // An FMU that does not pass our componentEnvironment back still gets heard.
            LogSink::forward_to_log(&record);
        } else {
            // SAFETY: the importer sets componentEnvironment to a `LogSink` that the `Instance`
            // owns in a `Box` and frees only after `fmi2FreeInstance` has returned; `LogSink`
            // is `Sync` (a `Mutex` inside), so a callback from any thread is fine.
            let sink = unsafe { &*(component_environment as *const LogSink) };
            sink.push(record);
        }
    }));
}

/// `fmi2GetTypesPlatform` / `fmi2GetVersion`.
pub type GetStringFn = unsafe extern "C" fn() -> *const c_char;
/// `fmi2SetDebugLogging`.
pub type SetDebugLoggingFn =
    unsafe extern "C" fn(fmi2Component, fmi2Boolean, usize, *const fmi2String) -> fmi2Status;
/// `fmi2Instantiate`.
pub type InstantiateFn = unsafe extern "C" fn(
    fmi2String,
    fmi2Type,
    fmi2String,
    fmi2String,
    *const fmi2CallbackFunctions,
    fmi2Boolean,
    fmi2Boolean,
) -> fmi2Component;
/// `fmi2FreeInstance`.
pub type FreeInstanceFn = unsafe extern "C" fn(fmi2Component);
/// `fmi2SetupExperiment`.
pub type SetupExperimentFn = unsafe extern "C" fn(
    fmi2Component,
    fmi2Boolean,
    fmi2Real,
    fmi2Real,
    fmi2Boolean,
    fmi2Real,
) -> fmi2Status;
/// `fmi2EnterInitializationMode`, `fmi2ExitInitializationMode`, `fmi2Terminate`, `fmi2Reset`,
/// `fmi2CancelStep`.
pub type ComponentFn = unsafe extern "C" fn(fmi2Component) -> fmi2Status;
/// `fmi2GetReal`, `fmi2GetInteger`, `fmi2GetBoolean`, `fmi2GetString`: `T` is the value type.
pub type GetValuesFn<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *mut T) -> fmi2Status;
/// `fmi2SetReal`, `fmi2SetInteger`, `fmi2SetBoolean`, `fmi2SetString`: `T` is the value type.
pub type SetValuesFn<T> =
    unsafe extern "C" fn(fmi2Component, *const fmi2ValueReference, usize, *const T) -> fmi2Status;
/// `fmi2GetFMUstate`.
pub type GetFmuStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SetFMUstate`.
pub type SetFmuStateFn = unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status;
/// `fmi2FreeFMUstate`.
pub type FreeFmuStateFn = unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2SerializedFMUstateSize`.
pub type SerializedFmuStateSizeFn =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status;
/// `fmi2SerializeFMUstate`.
pub type SerializeFmuStateFn =
    unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status;
/// `fmi2DeSerializeFMUstate`.
pub type DeSerializeFmuStateFn =
    unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status;
/// `fmi2GetDirectionalDerivative`.
pub type GetDirectionalDerivativeFn = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2ValueReference,
    usize,
    *const fmi2Real,
    *mut fmi2Real,
) -> fmi2Status;
/// `fmi2SetRealInputDerivatives` (`P` = `*const fmi2Real`) and `fmi2GetRealOutputDerivatives`
/// (`P` = `*mut fmi2Real`): value references, their count, derivative orders, values.
pub type RealDerivativesFn<P> = unsafe extern "C" fn(
    fmi2Component,
    *const fmi2ValueReference,
    usize,
    *const fmi2Integer,
    P,
) -> fmi2Status;
/// `fmi2SetRealInputDerivatives`.
pub type SetRealInputDerivativesFn = RealDerivativesFn<*const fmi2Real>;
/// `fmi2GetRealOutputDerivatives`.
pub type GetRealOutputDerivativesFn = RealDerivativesFn<*mut fmi2Real>;
/// `fmi2DoStep`.
pub type DoStepFn =
    unsafe extern "C" fn(fmi2Component, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status;
/// `fmi2GetStatus`, `fmi2GetRealStatus`, `fmi2GetIntegerStatus`, `fmi2GetBooleanStatus`,
/// `fmi2GetStringStatus`: `T` is the type of the status value.
pub type GetStatusFn<T> = unsafe extern "C" fn(fmi2Component, fmi2StatusKind, *mut T) -> fmi2Status;

/// Whether `a` and `b` hold the same strings in the same order (usable in a `const`).
const fn same_names(a: &[&str], b: &[&str]) -> bool {
    if a.len() != b.len() {
        return false;
    }
    let mut i = 0;
    while i < a.len() {
        let (x, y) = (a[i].as_bytes(), b[i].as_bytes());
        if x.len() != y.len() {
            return false;
        }
        let mut j = 0;
        while j < x.len() {
            if x[j] != y[j] {
                return false;
            }
            j += 1;
        }
        i += 1;
    }
    true
}

/// Defines [`Functions`] and its loader from one list, so the struct fields, the symbol names
/// and the resolution order (that of `fmi2Functions.h`) cannot drift apart.
macro_rules! fmi2_functions {
    ($($field:ident: $ty:ty = $symbol:literal;)+) => {
        /// The 34 common + co-simulation FMI 2.0 functions of one FMU, resolved at load.
        /// The pointers stay valid while the `libloading::Library` they came from is loaded,
        /// which [`super::Fmu`] guarantees by owning both.
        #[derive(Debug, Clone, Copy)]
        // Every symbol is resolved at load (a missing one is an error then), also the status
        // queries the importer never calls.
        #[allow(dead_code)]
        pub struct Functions {
            $(
                #[doc = concat!("`", $symbol, "`.")]
                pub $field: $ty,
            )+
        }

        /// Every symbol the importer resolves, in the order of `fmi2Functions.h`: the one
        /// list of the FMI 2.0 functions, [`FMI2_CS_FUNCTIONS`], which the fields above must
        /// name in that order (checked at compile time).
        pub const SYMBOLS: &[&str] = &FMI2_CS_FUNCTIONS;
        const _: () = assert!(
            same_names(&[$($symbol),+], &FMI2_CS_FUNCTIONS),
            "the fields of Functions must resolve FMI2_CS_FUNCTIONS, in its order"
        );

        impl Functions {
            /// Resolves every function; if any is missing, the error names the first missing
            /// one (in the order of [`SYMBOLS`]) and lists all missing ones.
            ///
            /// # Safety
            /// `library` must be an FMI 2.0 shared library whose exported `fmi2*` symbols have
            /// the signatures of the FMI 2.0 standard.
            pub unsafe fn load(
                library: &libloading::Library,
                library_path: &std::path::Path,
            ) -> Result<Self, ImportError> {
                let mut missing: Vec<&'static str> = Vec::new();
                $(
                    // SAFETY: the symbol's type is the one the FMI 2.0 standard gives it, per
                    // this function's contract; the copied pointer is only used while the
                    // library stays loaded (the Fmu owns both).
                    let $field: Option<$ty> = match unsafe {
                        library.get::<$ty>(concat!($symbol, "\0").as_bytes())
                    } {
                        Ok(symbol) => Some(*symbol),
                        Err(_) => {
                            missing.push($symbol);
                            None
                        }
                    };
                )+
                if let Some(first) = missing.first() {
                    return Err(ImportError::MissingSymbol {
                        symbol: first.to_string(),
                        library: library_path.to_path_buf(),
                        all_missing: missing.iter().map(|s| s.to_string()).collect(),
                    });
                }
                Ok(Functions {
                    $($field: $field.expect("checked above: no symbol is missing"),)+
                })
            }
        }
    };
}

fmi2_functions! {
    get_types_platform: GetStringFn = "fmi2GetTypesPlatform";
    get_version: GetStringFn = "fmi2GetVersion";
    set_debug_logging: SetDebugLoggingFn = "fmi2SetDebugLogging";
    instantiate: InstantiateFn = "fmi2Instantiate";
    free_instance: FreeInstanceFn = "fmi2FreeInstance";
    setup_experiment: SetupExperimentFn = "fmi2SetupExperiment";
    enter_initialization_mode: ComponentFn = "fmi2EnterInitializationMode";
    exit_initialization_mode: ComponentFn = "fmi2ExitInitializationMode";
    terminate: ComponentFn = "fmi2Terminate";
    reset: ComponentFn = "fmi2Reset";
    get_real: GetValuesFn<fmi2Real> = "fmi2GetReal";
    get_integer: GetValuesFn<fmi2Integer> = "fmi2GetInteger";
    get_boolean: GetValuesFn<fmi2Boolean> = "fmi2GetBoolean";
    get_string: GetValuesFn<fmi2String> = "fmi2GetString";
    set_real: SetValuesFn<fmi2Real> = "fmi2SetReal";
    set_integer: SetValuesFn<fmi2Integer> = "fmi2SetInteger";
    set_boolean: SetValuesFn<fmi2Boolean> = "fmi2SetBoolean";
    set_string: SetValuesFn<fmi2String> = "fmi2SetString";
    get_fmu_state: GetFmuStateFn = "fmi2GetFMUstate";
    set_fmu_state: SetFmuStateFn = "fmi2SetFMUstate";
    free_fmu_state: FreeFmuStateFn = "fmi2FreeFMUstate";
    serialized_fmu_state_size: SerializedFmuStateSizeFn = "fmi2SerializedFMUstateSize";
    serialize_fmu_state: SerializeFmuStateFn = "fmi2SerializeFMUstate";
    de_serialize_fmu_state: DeSerializeFmuStateFn = "fmi2DeSerializeFMUstate";
    get_directional_derivative: GetDirectionalDerivativeFn = "fmi2GetDirectionalDerivative";
    set_real_input_derivatives: SetRealInputDerivativesFn = "fmi2SetRealInputDerivatives";
    get_real_output_derivatives: GetRealOutputDerivativesFn = "fmi2GetRealOutputDerivatives";
    do_step: DoStepFn = "fmi2DoStep";
    cancel_step: ComponentFn = "fmi2CancelStep";
    get_status: GetStatusFn<fmi2Status> = "fmi2GetStatus";
    get_real_status: GetStatusFn<fmi2Real> = "fmi2GetRealStatus";
    get_integer_status: GetStatusFn<fmi2Integer> = "fmi2GetIntegerStatus";
    get_boolean_status: GetStatusFn<fmi2Boolean> = "fmi2GetBooleanStatus";
    get_string_status: GetStatusFn<fmi2String> = "fmi2GetStringStatus";
}

/// Loads an FMU's platform binary with `RTLD_NOW | RTLD_LOCAL` (an unresolvable dependency is
/// an error now), resolves its 34 functions and checks that `fmi2GetVersion` says `2.0` and
/// `fmi2GetTypesPlatform` `default`.
///
/// Loading runs the library's initialisers and the functions are called with the FMI 2.0
/// signatures: [`super::Fmu::open`] passes only the binary of an FMU whose model description
/// says fmiVersion 2.0, code the user chose to run. The returned pointers are valid while the
/// returned library is loaded; the `Fmu` owns both.
pub(super) fn load_fmu_binary(
    library_path: &Path,
) -> Result<(libloading::Library, Functions), ImportError> {
    // SAFETY: loading a shared library runs its initialisers; an FMU's binary is trusted
    // code by the nature of FMI (the user chose to run this FMU), and it is kept loaded
    // (owned by the Fmu) for as long as any pointer into it is used.
    let library = unsafe {
        libloading::os::unix::Library::open(
            Some(library_path),
            libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_LOCAL,
        )
    }
    .map_err(|error| {
        let message = error.to_string();
        let hint = if message.contains("undefined symbol: _Py")
            || message.contains("undefined symbol: Py")
        {
            "; the FMU calls into libpython without linking it (pythonfmu): load libpython3.X.so \
             with crate::preload_global first"
                .to_string()
        } else {
            String::new()
        };
        ImportError::Load {
            path: library_path.to_path_buf(),
            message,
            hint,
        }
    })?;
    let library: libloading::Library = library.into();
    // SAFETY: the library is an FMI 2.0 binary (it is the platform binary of an FMU whose
    // model description says fmiVersion 2.0); the function types are those of the FMI 2.0
    // headers; the pointers live in `Fmu` next to the library that keeps them valid.
    let functions = unsafe { Functions::load(&library, library_path) }?;
    for (function, getter, expected) in [
        ("fmi2GetVersion", functions.get_version, "2.0"),
        (
            "fmi2GetTypesPlatform",
            functions.get_types_platform,
            "default",
        ),
    ] {
        // SAFETY: both functions take no argument and return a static NUL-terminated
        // string (FMI 2.0 section 2.1.4); NULL is checked before reading.
        let found = unsafe {
            let ptr = getter();
            if ptr.is_null() {
                "(NULL)".to_string()
            } else {
                CStr::from_ptr(ptr).to_string_lossy().into_owned()
            }
        };
        if found != expected {
            return Err(ImportError::WrongBinary {
                library: library_path.to_path_buf(),
                function,
                found,
                expected,
            });
        }
    }
    Ok((library, functions))
}

/// Loads a shared library with `RTLD_NOW | RTLD_GLOBAL` and never unloads it (see
/// [`super::preload_global`]). Loading runs its initialisers: the caller names a library it
/// trusts (e.g. the system's libpython).
pub(super) fn open_global_forever(path: &Path) -> Result<(), libloading::Error> {
    // SAFETY: loading runs the library's initialisers; the caller names a library it trusts
    // (e.g. the system's libpython). It is never unloaded, so no pointer into it can dangle.
    let library = unsafe {
        libloading::os::unix::Library::open(
            Some(path),
            libloading::os::unix::RTLD_NOW | libloading::os::unix::RTLD_GLOBAL,
        )
    }?;
    // Deliberately leaked: the handle stays open until the process exits.
    let _handle = library.into_raw();
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::SYMBOLS;

    #[test]
    fn resolves_the_34_common_and_co_simulation_functions_of_fmi_2_0() {
        // FMI 2.0 standard, section 2.1 (25 common functions) + 4.2 (9 co-simulation ones).
        assert_eq!(SYMBOLS.len(), 34);
        let mut unique = SYMBOLS.to_vec();
        unique.sort_unstable();
        unique.dedup();
        assert_eq!(unique.len(), 34);
        assert!(SYMBOLS.iter().all(|s| s.starts_with("fmi2")));
    }
}
