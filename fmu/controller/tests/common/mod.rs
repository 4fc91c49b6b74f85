//! Test harness: loads the REAL built cdylib `libfopid_controller_fmu.so` with libloading (the file that
//! is packaged as `binaries/linux64/FopidController.so`) and drives it through the C ABI.
//!
//! The FMI logger is C-variadic, which Rust cannot define on stable; a 20-line C logger is
//! compiled at test time with the system C compiler (`$CC`, default `cc`). It formats the
//! message with `vsnprintf` — exactly what a real master does — and forwards the text to a
//! Rust sink through the componentEnvironment, so the tests also prove that the FMU hands the
//! caller's environment back to the logger.
#![allow(dead_code)] // each test binary uses a different part of the harness

use std::ffi::{CString, c_char, c_int, c_void};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::ptr;
use std::sync::{Mutex, OnceLock};

pub use fopid_fmu::fmi2::types::*;
use fopid_fmu::variables;
use fopid_test_support::fmu::cdylib_path;
use libloading::Library;

/// The C-ABI helpers the FMI 3.0 harness has too (one file for both).
#[macro_use]
mod c_abi;
use c_abi::text;
pub use c_abi::vr;

/// The directory holding the test binary's build artefacts: target/<profile>.
pub fn profile_dir() -> PathBuf {
    let exe = std::env::current_exe().expect("current_exe");
    // target/<profile>/deps/<test binary>
    exe.parent()
        .and_then(Path::parent)
        .expect("test binary lives in target/<profile>/deps")
        .to_path_buf()
}

/// Path of the built cdylib `libfopid_controller_fmu.so` (the harness's [`cdylib_path`]).
pub fn library_path() -> PathBuf {
    cdylib_path("fopid_controller_fmu", "fopid-controller-fmu")
}

const LOGGER_C: &str = r#"
#include <stdarg.h>
#include <stdio.h>
typedef void (*fopid_sink)(void *user, const char *instance, int status,
                           const char *category, const char *message);
typedef struct { unsigned long long magic; fopid_sink sink; void *user; } fopid_env;
void fopid_test_logger(void *env, const char *instance, int status, const char *category,
                       const char *format, ...) {
    char buffer[16384];
    va_list args;
    va_start(args, format);
    vsnprintf(buffer, sizeof buffer, format ? format : "(NULL format)", args);
    va_end(args);
    fopid_env *e = (fopid_env *)env;
    if (e == NULL || e->magic != 0x464f504944454e56ULL) {
        fprintf(stderr, "test logger: foreign componentEnvironment %p: %s\n", env, buffer);
        return;
    }
    e->sink(e->user, instance, status, category, buffer);
}
"#;

/// `ENV_MAGIC` of [`Environment`] ("FOPIDENV").
const ENV_MAGIC: u64 = 0x464f_5049_4445_4e56;

type Sink = extern "C" fn(*mut c_void, *const c_char, c_int, *const c_char, *const c_char);

/// The componentEnvironment given to the FMU (layout shared with the C logger).
#[repr(C)]
pub struct Environment {
    magic: u64,
    sink: Sink,
    user: *mut c_void,
}

/// One logger call.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// instanceName argument.
    pub instance: String,
    /// status argument.
    pub status: fmi2Status,
    /// category argument.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

/// Records of one instance.
#[derive(Debug, Default)]
pub struct LogBook {
    records: Mutex<Vec<Record>>,
}

extern "C" fn sink(
    user: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `user` is the LogBook boxed by the Instance that owns this environment; it
    // outlives the FMU instance.
    let book = unsafe { &*(user as *const LogBook) };
    book.records.lock().unwrap().push(Record {
        instance: text(instance),
        status,
        category: text(category),
        message: text(message),
    });
}

type C = fmi2Component;
type Vr = *const fmi2ValueReference;

fopid_test_support::fmu_api! {
    /// The 34 FMI 2.0 functions resolved from the library.
    load: library_path();
    get_types_platform: "fmi2GetTypesPlatform" => unsafe extern "C" fn() -> *const c_char,
    get_version: "fmi2GetVersion" => unsafe extern "C" fn() -> *const c_char,
    set_debug_logging: "fmi2SetDebugLogging" => unsafe extern "C" fn(C, fmi2Boolean, usize, *const fmi2String) -> fmi2Status,
    instantiate: "fmi2Instantiate" => unsafe extern "C" fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> C,
    free_instance: "fmi2FreeInstance" => unsafe extern "C" fn(C),
    setup_experiment: "fmi2SetupExperiment" => unsafe extern "C" fn(C, fmi2Boolean, fmi2Real, fmi2Real, fmi2Boolean, fmi2Real) -> fmi2Status,
    enter_initialization_mode: "fmi2EnterInitializationMode" => unsafe extern "C" fn(C) -> fmi2Status,
    exit_initialization_mode: "fmi2ExitInitializationMode" => unsafe extern "C" fn(C) -> fmi2Status,
    terminate: "fmi2Terminate" => unsafe extern "C" fn(C) -> fmi2Status,
    reset: "fmi2Reset" => unsafe extern "C" fn(C) -> fmi2Status,
    get_real: "fmi2GetReal" => unsafe extern "C" fn(C, Vr, usize, *mut fmi2Real) -> fmi2Status,
    get_integer: "fmi2GetInteger" => unsafe extern "C" fn(C, Vr, usize, *mut fmi2Integer) -> fmi2Status,
    get_boolean: "fmi2GetBoolean" => unsafe extern "C" fn(C, Vr, usize, *mut fmi2Boolean) -> fmi2Status,
    get_string: "fmi2GetString" => unsafe extern "C" fn(C, Vr, usize, *mut fmi2String) -> fmi2Status,
    set_real: "fmi2SetReal" => unsafe extern "C" fn(C, Vr, usize, *const fmi2Real) -> fmi2Status,
    set_integer: "fmi2SetInteger" => unsafe extern "C" fn(C, Vr, usize, *const fmi2Integer) -> fmi2Status,
    set_boolean: "fmi2SetBoolean" => unsafe extern "C" fn(C, Vr, usize, *const fmi2Boolean) -> fmi2Status,
    set_string: "fmi2SetString" => unsafe extern "C" fn(C, Vr, usize, *const fmi2String) -> fmi2Status,
    get_fmu_state: "fmi2GetFMUstate" => unsafe extern "C" fn(C, *mut fmi2FMUstate) -> fmi2Status,
    set_fmu_state: "fmi2SetFMUstate" => unsafe extern "C" fn(C, fmi2FMUstate) -> fmi2Status,
    free_fmu_state: "fmi2FreeFMUstate" => unsafe extern "C" fn(C, *mut fmi2FMUstate) -> fmi2Status,
    serialized_fmu_state_size: "fmi2SerializedFMUstateSize" => unsafe extern "C" fn(C, fmi2FMUstate, *mut usize) -> fmi2Status,
    serialize_fmu_state: "fmi2SerializeFMUstate" => unsafe extern "C" fn(C, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    deserialize_fmu_state: "fmi2DeSerializeFMUstate" => unsafe extern "C" fn(C, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status,
    get_directional_derivative: "fmi2GetDirectionalDerivative" => unsafe extern "C" fn(C, Vr, usize, Vr, usize, *const fmi2Real, *mut fmi2Real) -> fmi2Status,
    set_real_input_derivatives: "fmi2SetRealInputDerivatives" => unsafe extern "C" fn(C, Vr, usize, *const fmi2Integer, *const fmi2Real) -> fmi2Status,
    get_real_output_derivatives: "fmi2GetRealOutputDerivatives" => unsafe extern "C" fn(C, Vr, usize, *const fmi2Integer, *mut fmi2Real) -> fmi2Status,
    do_step: "fmi2DoStep" => unsafe extern "C" fn(C, fmi2Real, fmi2Real, fmi2Boolean) -> fmi2Status,
    cancel_step: "fmi2CancelStep" => unsafe extern "C" fn(C) -> fmi2Status,
    get_status: "fmi2GetStatus" => unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Status) -> fmi2Status,
    get_real_status: "fmi2GetRealStatus" => unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Real) -> fmi2Status,
    get_integer_status: "fmi2GetIntegerStatus" => unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Integer) -> fmi2Status,
    get_boolean_status: "fmi2GetBooleanStatus" => unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2Boolean) -> fmi2Status,
    get_string_status: "fmi2GetStringStatus" => unsafe extern "C" fn(C, fmi2StatusKind, *mut fmi2String) -> fmi2Status,
}

fn build_logger() -> Library {
    let dir = profile_dir().join("fmi2-test-logger");
    std::fs::create_dir_all(&dir).unwrap();
    let id = std::process::id();
    let source = dir.join(format!("logger-{id}.c"));
    let library = dir.join(format!("liblogger-{id}.so"));
    std::fs::write(&source, LOGGER_C).unwrap();
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let status = Command::new(&cc)
        .args(["-shared", "-fPIC", "-O2", "-o"])
        .arg(&library)
        .arg(&source)
        .status()
        .unwrap_or_else(|e| {
            panic!("the C compiler `{cc}` is needed to build the variadic test logger: {e}")
        });
    assert!(status.success(), "`{cc}` failed to build the test logger");
    // SAFETY: a library we just compiled; it has no initialisers.
    let lib = unsafe { Library::new(&library) }.expect("load the test logger");
    // The mapping stays valid after unlinking.
    let _ = std::fs::remove_file(&source);
    let _ = std::fs::remove_file(&library);
    lib
}

/// The variadic C test logger, compiled and loaded once per test binary.
pub fn test_logger() -> fmi2CallbackLogger {
    static LOGGER: OnceLock<(Library, fmi2CallbackLogger)> = OnceLock::new();
    LOGGER
        .get_or_init(|| {
            let library = build_logger();
            // SAFETY: the library's `fopid_test_logger` has the fmi2CallbackLogger prototype.
            let logger = *unsafe { library.get::<fmi2CallbackLogger>(b"fopid_test_logger\0") }
                .expect("fopid_test_logger");
            (library, logger)
        })
        .1
}

/// Arguments of fmi2Instantiate (defaults: a correct Co-Simulation instantiation).
pub struct InstantiateArgs {
    /// instanceName (None = NULL).
    pub name: Option<CString>,
    /// fmuType.
    pub fmu_type: fmi2Type,
    /// fmuGUID (None = NULL).
    pub guid: Option<CString>,
    /// Pass the callbacks (false = NULL pointer).
    pub callbacks: bool,
    /// Pass a logger in the callbacks (false = NULL logger).
    pub logger: bool,
    /// loggingOn.
    pub logging_on: bool,
}

impl InstantiateArgs {
    /// A valid instantiation named `name`.
    pub fn new(name: &str) -> Self {
        InstantiateArgs {
            name: Some(CString::new(name).unwrap()),
            fmu_type: fmi2CoSimulation,
            guid: Some(CString::new(variables::GUID).unwrap()),
            callbacks: true,
            logger: true,
            logging_on: true,
        }
    }
}

/// An instance (or a failed instantiation) with its own log book.
pub struct Instance {
    /// The component (NULL if fmi2Instantiate failed).
    pub c: fmi2Component,
    log: Box<LogBook>,
    env: Box<Environment>,
    _callbacks: Box<fmi2CallbackFunctions>,
}

// SAFETY: FMI allows an instance to be used from any thread, one call at a time; the
// Instance is owned (moved) by one thread, and the log book is behind a Mutex.
unsafe impl Send for Instance {}

impl Instance {
    /// fmi2Instantiate with `args`; `c` may be NULL.
    pub fn instantiate(args: InstantiateArgs) -> Instance {
        let api = api();
        let log = Box::new(LogBook::default());
        let env = Box::new(Environment {
            magic: ENV_MAGIC,
            sink,
            user: &*log as *const LogBook as *mut c_void,
        });
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger: args.logger.then_some(test_logger()),
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: &*env as *const Environment as *mut c_void,
        });
        let resources = CString::new("file:///nonexistent/resources").unwrap();
        let opt = |s: &Option<CString>| s.as_ref().map_or(ptr::null(), |s| s.as_ptr());
        // SAFETY: strings are NUL-terminated or NULL, the callbacks outlive the instance.
        let c = unsafe {
            (api.instantiate)(
                opt(&args.name),
                args.fmu_type,
                opt(&args.guid),
                resources.as_ptr(),
                if args.callbacks {
                    &*callbacks
                } else {
                    ptr::null()
                },
                fmi2False,
                args.logging_on as fmi2Boolean,
            )
        };
        Instance {
            c,
            log,
            env,
            _callbacks: callbacks,
        }
    }

    /// Everything logged so far.
    pub fn records(&self) -> Vec<Record> {
        self.log.records.lock().unwrap().clone()
    }

    /// fmi2SetReal by names.
    pub fn set_reals(&self, values: &[(&str, f64)]) -> fmi2Status {
        let vrs: Vec<_> = values.iter().map(|(n, _)| vr(n)).collect();
        let xs: Vec<_> = values.iter().map(|(_, x)| *x).collect();
        self.set_real(&vrs, &xs)
    }

    /// fmi2SetReal.
    pub fn set_real(&self, vrs: &[fmi2ValueReference], xs: &[f64]) -> fmi2Status {
        assert_eq!(vrs.len(), xs.len());
        // SAFETY: arrays of equal, given length.
        unsafe { (api().set_real)(self.c, vrs.as_ptr(), vrs.len(), xs.as_ptr()) }
    }

    /// fmi2SetInteger.
    pub fn set_integer(&self, name: &str, x: i32) -> fmi2Status {
        // SAFETY: one-element arrays.
        unsafe { (api().set_integer)(self.c, &vr(name), 1, &x) }
    }

    /// fmi2SetBoolean.
    pub fn set_boolean(&self, name: &str, x: bool) -> fmi2Status {
        let b = x as fmi2Boolean;
        // SAFETY: one-element arrays.
        unsafe { (api().set_boolean)(self.c, &vr(name), 1, &b) }
    }

    /// fmi2GetReal of one variable by value reference.
    pub fn get_real_vr(&self, r: fmi2ValueReference) -> (fmi2Status, f64) {
        let mut x = f64::NAN;
        // SAFETY: one-element arrays.
        let status = unsafe { (api().get_real)(self.c, &r, 1, &mut x) };
        (status, x)
    }

    /// fmi2GetReal of one variable by name; panics unless fmi2OK.
    pub fn real(&self, name: &str) -> f64 {
        let (status, x) = self.get_real_vr(vr(name));
        assert_eq!(status, fmi2OK, "fmi2GetReal({name}): {:?}", self.errors());
        x
    }

    /// fmi2GetBoolean of one variable by name; panics unless fmi2OK.
    pub fn boolean(&self, name: &str) -> bool {
        let mut b = -1;
        // SAFETY: one-element arrays.
        let status = unsafe { (api().get_boolean)(self.c, &vr(name), 1, &mut b) };
        assert_eq!(
            status,
            fmi2OK,
            "fmi2GetBoolean({name}): {:?}",
            self.errors()
        );
        b != 0
    }

    /// fmi2SetupExperiment.
    pub fn setup(&self, start: f64, stop: Option<f64>) -> fmi2Status {
        // SAFETY: a live (or NULL) component.
        unsafe {
            (api().setup_experiment)(
                self.c,
                fmi2False,
                0.0,
                start,
                stop.is_some() as fmi2Boolean,
                stop.unwrap_or(0.0),
            )
        }
    }

    /// Set `reals` (parameters) in Instantiated, then setup(start), enter and exit
    /// initialisation; panics on any error.
    pub fn initialize(&self, reals: &[(&str, f64)], integers: &[(&str, i32)]) {
        assert_eq!(self.setup(0.0, None), fmi2OK, "{:?}", self.errors());
        assert_eq!(self.set_reals(reals), fmi2OK, "{:?}", self.errors());
        for (name, x) in integers {
            assert_eq!(self.set_integer(name, *x), fmi2OK, "{:?}", self.errors());
        }
        // SAFETY: a live component.
        unsafe {
            assert_eq!((api().enter_initialization_mode)(self.c), fmi2OK);
            assert_eq!(
                (api().exit_initialization_mode)(self.c),
                fmi2OK,
                "{:?}",
                self.errors()
            );
        }
    }

    /// fmi2DoStep.
    pub fn do_step(&self, t: f64, h: f64) -> fmi2Status {
        // SAFETY: a live (or NULL) component.
        unsafe { (api().do_step)(self.c, t, h, fmi2True) }
    }

    /// fmi2DoStep that must succeed.
    pub fn step(&self, t: f64, h: f64) {
        assert_eq!(self.do_step(t, h), fmi2OK, "{:?}", self.errors());
    }
}

instance_methods!(status: fmi2Status, byte: fmi2Byte, error: fmi2Error, instantiate: "fmi2Instantiate");

/// An open-loop run: set the parameters, then for n = 0, 1, … with t = n·h set the inputs
/// `input(t)`, read `u` and step by h. Returns u at every communication point.
pub fn open_loop(
    reals: &[(&str, f64)],
    integers: &[(&str, i32)],
    h: f64,
    steps: usize,
    input: impl Fn(f64) -> (f64, f64),
) -> Vec<f64> {
    let inst = Instance::new("open-loop");
    inst.initialize(reals, integers);
    let mut u = Vec::with_capacity(steps + 1);
    for n in 0..=steps {
        let t = n as f64 * h;
        let (setpoint, measurement) = input(t);
        assert_eq!(
            inst.set_reals(&[("setpoint", setpoint), ("measurement", measurement)]),
            fmi2OK
        );
        u.push(inst.real("u"));
        if n < steps {
            inst.step(t, h);
        }
    }
    assert!(inst.errors().is_empty(), "{:?}", inst.errors());
    u
}
