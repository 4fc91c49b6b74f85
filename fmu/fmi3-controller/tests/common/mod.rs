//! Test harness: loads the REAL built cdylib `libfopid_controller_fmi3.so` with libloading
//! (the file packaged as `binaries/x86_64-linux/FopidController.so`) and drives it through the
//! FMI 3.0 C ABI.
//!
//! The FMI 3.0 logger is not variadic, so the test logger is a plain Rust `extern "C"`
//! function; it files every message under the instanceEnvironment it receives, which proves
//! that the FMU hands the importer's environment back.
#![allow(dead_code)] // each test binary uses a different part of the harness

use std::ffi::{CString, c_char, c_void};
use std::path::PathBuf;
use std::ptr;
use std::sync::Mutex;

pub use fopid_fmu::fmi3::types::*;
use fopid_fmu::variables;
use fopid_test_support::fmu::cdylib_path;

/// The C-ABI helpers the FMI 2.0 harness has too (one file for both).
#[macro_use]
#[path = "../../../controller/tests/common/c_abi.rs"]
mod c_abi;
use c_abi::text;
pub use c_abi::vr;

/// Path of the built cdylib `libfopid_controller_fmi3.so` (the harness's [`cdylib_path`]).
pub fn library_path() -> PathBuf {
    cdylib_path("fopid_controller_fmi3", "fopid-controller-fmi3")
}

/// One logger call.
#[derive(Debug, Clone, PartialEq)]
pub struct Record {
    /// status argument.
    pub status: fmi3Status,
    /// category argument.
    pub category: String,
    /// message argument.
    pub message: String,
}

/// The instanceEnvironment given to the FMU: a tag and the records of one instance.
pub struct Environment {
    magic: u64,
    records: Mutex<Vec<Record>>,
}

const ENV_MAGIC: u64 = u64::from_le_bytes(*b"FMI3TEST");

/// Records of messages whose environment was not one of ours (must stay empty).
pub static STRAY: Mutex<Vec<String>> = Mutex::new(Vec::new());

/// The `fmi3LogMessageCallback` of the tests.
pub unsafe extern "C" fn test_logger(
    environment: fmi3InstanceEnvironment,
    status: fmi3Status,
    category: fmi3String,
    message: fmi3String,
) {
    let record = Record {
        status,
        category: text(category),
        message: text(message),
    };
    let env = environment.cast::<Environment>();
    // SAFETY: a non-NULL environment is an `Environment` boxed by an `Instance` below, which
    // outlives the FMU instance; its tag is checked before use.
    match unsafe { env.as_ref() } {
        Some(e) if e.magic == ENV_MAGIC => e.records.lock().unwrap().push(record),
        _ => STRAY.lock().unwrap().push(record.message),
    }
}

type I = fmi3Instance;
type Vr = *const fmi3ValueReference;

fopid_test_support::fmu_api! {
    /// The FMI 3.0 functions the tests call, resolved from the library.
    load: library_path();
    get_version: "fmi3GetVersion" => unsafe extern "C" fn() -> *const c_char,
    set_debug_logging: "fmi3SetDebugLogging" => unsafe extern "C" fn(I, fmi3Boolean, usize, *const fmi3String) -> fmi3Status,
    instantiate_me: "fmi3InstantiateModelExchange" => unsafe extern "C" fn(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment, Option<fmi3LogMessageCallback>) -> I,
    instantiate_cs: "fmi3InstantiateCoSimulation" => unsafe extern "C" fn(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3Boolean, fmi3Boolean, Vr, usize, fmi3InstanceEnvironment, Option<fmi3LogMessageCallback>, Option<fmi3IntermediateUpdateCallback>) -> I,
    instantiate_se: "fmi3InstantiateScheduledExecution" => unsafe extern "C" fn(fmi3String, fmi3String, fmi3String, fmi3Boolean, fmi3Boolean, fmi3InstanceEnvironment, Option<fmi3LogMessageCallback>, Option<fmi3ClockUpdateCallback>, Option<fmi3LockPreemptionCallback>, Option<fmi3UnlockPreemptionCallback>) -> I,
    free_instance: "fmi3FreeInstance" => unsafe extern "C" fn(I),
    enter_initialization_mode: "fmi3EnterInitializationMode" => unsafe extern "C" fn(I, fmi3Boolean, f64, f64, fmi3Boolean, f64) -> fmi3Status,
    exit_initialization_mode: "fmi3ExitInitializationMode" => unsafe extern "C" fn(I) -> fmi3Status,
    enter_event_mode: "fmi3EnterEventMode" => unsafe extern "C" fn(I) -> fmi3Status,
    terminate: "fmi3Terminate" => unsafe extern "C" fn(I) -> fmi3Status,
    reset: "fmi3Reset" => unsafe extern "C" fn(I) -> fmi3Status,
    get_float32: "fmi3GetFloat32" => unsafe extern "C" fn(I, Vr, usize, *mut f32, usize) -> fmi3Status,
    get_float64: "fmi3GetFloat64" => unsafe extern "C" fn(I, Vr, usize, *mut f64, usize) -> fmi3Status,
    get_int32: "fmi3GetInt32" => unsafe extern "C" fn(I, Vr, usize, *mut i32, usize) -> fmi3Status,
    get_boolean: "fmi3GetBoolean" => unsafe extern "C" fn(I, Vr, usize, *mut fmi3Boolean, usize) -> fmi3Status,
    set_float64: "fmi3SetFloat64" => unsafe extern "C" fn(I, Vr, usize, *const f64, usize) -> fmi3Status,
    set_int32: "fmi3SetInt32" => unsafe extern "C" fn(I, Vr, usize, *const i32, usize) -> fmi3Status,
    set_boolean: "fmi3SetBoolean" => unsafe extern "C" fn(I, Vr, usize, *const fmi3Boolean, usize) -> fmi3Status,
    get_number_of_variable_dependencies: "fmi3GetNumberOfVariableDependencies" => unsafe extern "C" fn(I, fmi3ValueReference, *mut usize) -> fmi3Status,
    get_variable_dependencies: "fmi3GetVariableDependencies" => unsafe extern "C" fn(I, fmi3ValueReference, *mut usize, *mut fmi3ValueReference, *mut usize, *mut fmi3DependencyKind, usize) -> fmi3Status,
    get_fmu_state: "fmi3GetFMUState" => unsafe extern "C" fn(I, *mut fmi3FMUState) -> fmi3Status,
    set_fmu_state: "fmi3SetFMUState" => unsafe extern "C" fn(I, fmi3FMUState) -> fmi3Status,
    free_fmu_state: "fmi3FreeFMUState" => unsafe extern "C" fn(I, *mut fmi3FMUState) -> fmi3Status,
    serialized_fmu_state_size: "fmi3SerializedFMUStateSize" => unsafe extern "C" fn(I, fmi3FMUState, *mut usize) -> fmi3Status,
    serialize_fmu_state: "fmi3SerializeFMUState" => unsafe extern "C" fn(I, fmi3FMUState, *mut fmi3Byte, usize) -> fmi3Status,
    deserialize_fmu_state: "fmi3DeserializeFMUState" => unsafe extern "C" fn(I, *const fmi3Byte, usize, *mut fmi3FMUState) -> fmi3Status,
    get_directional_derivative: "fmi3GetDirectionalDerivative" => unsafe extern "C" fn(I, Vr, usize, Vr, usize, *const f64, usize, *mut f64, usize) -> fmi3Status,
    get_output_derivatives: "fmi3GetOutputDerivatives" => unsafe extern "C" fn(I, Vr, usize, *const i32, *mut f64, usize) -> fmi3Status,
    set_time: "fmi3SetTime" => unsafe extern "C" fn(I, f64) -> fmi3Status,
    do_step: "fmi3DoStep" => unsafe extern "C" fn(I, f64, f64, fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut fmi3Boolean, *mut f64) -> fmi3Status,
}

/// Arguments of fmi3InstantiateCoSimulation (defaults: a correct instantiation).
pub struct InstantiateArgs {
    /// instanceName (None = NULL).
    pub name: Option<CString>,
    /// instantiationToken (None = NULL).
    pub token: Option<CString>,
    /// loggingOn.
    pub logging_on: bool,
    /// eventModeUsed.
    pub event_mode_used: bool,
    /// Pass the logger (false = NULL).
    pub logger: bool,
}

impl InstantiateArgs {
    /// A valid instantiation named `name`.
    pub fn new(name: &str) -> Self {
        InstantiateArgs {
            name: Some(CString::new(name).unwrap()),
            token: Some(CString::new(variables::GUID).unwrap()),
            logging_on: true,
            event_mode_used: false,
            logger: true,
        }
    }
}

/// An instance (or a failed instantiation) with its own environment and records.
pub struct Instance {
    /// The instance (NULL if instantiation failed).
    pub c: fmi3Instance,
    env: Box<Environment>,
}

// SAFETY: FMI 3.0 allows an instance to be used from any thread, one call at a time; the
// Instance is owned by one thread and the records are behind a Mutex.
unsafe impl Send for Instance {}

fn opt(s: &Option<CString>) -> *const c_char {
    s.as_ref().map_or(ptr::null(), |s| s.as_ptr())
}

impl Instance {
    /// A new, empty environment (for calls that take one without making an instance).
    pub fn environment() -> Box<Environment> {
        Box::new(Environment {
            magic: ENV_MAGIC,
            records: Mutex::new(Vec::new()),
        })
    }

    /// fmi3InstantiateCoSimulation with `args`; `c` may be NULL.
    pub fn instantiate(args: InstantiateArgs) -> Instance {
        let env = Instance::environment();
        let resources = CString::new("/nonexistent/resources/").unwrap();
        // SAFETY: strings are NUL-terminated or NULL, no intermediate variables, the
        // environment outlives the instance.
        let c = unsafe {
            (api().instantiate_cs)(
                opt(&args.name),
                opt(&args.token),
                resources.as_ptr(),
                false,
                args.logging_on,
                args.event_mode_used,
                false,
                ptr::null(),
                0,
                (&*env as *const Environment).cast_mut().cast(),
                args.logger.then_some(test_logger as fmi3LogMessageCallback),
                None,
            )
        };
        Instance { c, env }
    }

    /// The environment pointer handed to the FMU.
    pub fn env_ptr(&self) -> fmi3InstanceEnvironment {
        (&*self.env as *const Environment).cast_mut().cast()
    }

    /// Everything logged so far for this instance.
    pub fn records(&self) -> Vec<Record> {
        self.env.records.lock().unwrap().clone()
    }

    /// Records of an environment.
    pub fn records_of(env: &Environment) -> Vec<Record> {
        env.records.lock().unwrap().clone()
    }

    /// The call that returned `status` failed (fmi3Error) and the first logged error names
    /// `needle`.
    #[track_caller]
    pub fn assert_failed_naming(&self, status: fmi3Status, needle: &str) {
        assert_eq!(status, fmi3Error);
        self.assert_first_error_names(needle);
    }

    /// The first logged error names `needle`.
    #[track_caller]
    pub fn assert_first_error_names(&self, needle: &str) {
        let errors = self.errors();
        assert!(
            errors.first().is_some_and(|e| e.contains(needle)),
            "expected an error naming {needle:?}, got {errors:?}"
        );
    }

    /// fmi3SetFloat64 by names.
    pub fn set_reals(&self, values: &[(&str, f64)]) -> fmi3Status {
        let vrs: Vec<_> = values.iter().map(|(n, _)| vr(n)).collect();
        let xs: Vec<_> = values.iter().map(|(_, x)| *x).collect();
        // SAFETY: arrays of equal, given length.
        unsafe { (api().set_float64)(self.c, vrs.as_ptr(), vrs.len(), xs.as_ptr(), xs.len()) }
    }

    /// fmi3SetInt32 of one variable.
    pub fn set_integer(&self, name: &str, x: i32) -> fmi3Status {
        // SAFETY: one-element arrays.
        unsafe { (api().set_int32)(self.c, &vr(name), 1, &x, 1) }
    }

    /// fmi3GetFloat64 of one value reference.
    pub fn get_real_vr(&self, r: fmi3ValueReference) -> (fmi3Status, f64) {
        let mut x = f64::NAN;
        // SAFETY: one-element arrays.
        let status = unsafe { (api().get_float64)(self.c, &r, 1, &mut x, 1) };
        (status, x)
    }

    /// fmi3GetFloat64 of one variable by name; panics unless fmi3OK.
    pub fn real(&self, name: &str) -> f64 {
        let (status, x) = self.get_real_vr(vr(name));
        assert_eq!(
            status,
            fmi3OK,
            "fmi3GetFloat64({name}): {:?}",
            self.errors()
        );
        x
    }

    /// fmi3EnterInitializationMode(start, stop).
    pub fn enter_initialization(&self, start: f64, stop: Option<f64>) -> fmi3Status {
        // SAFETY: a live (or NULL) instance.
        unsafe {
            (api().enter_initialization_mode)(
                self.c,
                false,
                0.0,
                start,
                stop.is_some(),
                stop.unwrap_or(0.0),
            )
        }
    }

    /// Set `reals` and `integers` in Instantiated, then enter and exit initialisation at
    /// start time 0; panics on any error.
    pub fn initialize(&self, reals: &[(&str, f64)], integers: &[(&str, i32)]) {
        assert_eq!(self.set_reals(reals), fmi3OK, "{:?}", self.errors());
        for (name, x) in integers {
            assert_eq!(self.set_integer(name, *x), fmi3OK, "{:?}", self.errors());
        }
        assert_eq!(
            self.enter_initialization(0.0, None),
            fmi3OK,
            "{:?}",
            self.errors()
        );
        // SAFETY: a live instance.
        let status = unsafe { (api().exit_initialization_mode)(self.c) };
        assert_eq!(status, fmi3OK, "{:?}", self.errors());
    }

    /// fmi3DoStep; returns the status and the out-arguments (eventHandlingNeeded,
    /// terminateSimulation, earlyReturn, lastSuccessfulTime).
    pub fn do_step(&self, t: f64, h: f64) -> (fmi3Status, [bool; 3], f64) {
        // Out-arguments pre-set to the "wrong" answers, so that the FMU must write them.
        let (mut event, mut terminate, mut early, mut last) = (true, true, true, f64::NAN);
        // SAFETY: a live (or NULL) instance and valid out-pointers.
        let status = unsafe {
            (api().do_step)(
                self.c,
                t,
                h,
                true,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        (status, [event, terminate, early], last)
    }

    /// fmi3DoStep that must succeed.
    pub fn step(&self, t: f64, h: f64) {
        let (status, flags, last) = self.do_step(t, h);
        assert_eq!(status, fmi3OK, "{:?}", self.errors());
        assert_eq!(flags, [false; 3]);
        assert_eq!(last, t + h);
    }
}

instance_methods!(status: fmi3Status, byte: fmi3Byte, error: fmi3Error, instantiate: "instantiation");

/// A master-style run, one communication step per controller sample: at t_n = n·h set the
/// inputs `input(t_n)`, read u, then fmi3DoStep(t_n, h). Returns u at every point.
pub fn run_loop(
    inst: &Instance,
    n0: usize,
    steps: usize,
    h: f64,
    input: impl Fn(f64) -> (f64, f64),
) -> Vec<f64> {
    (n0..n0 + steps)
        .map(|n| {
            let t = n as f64 * h;
            let (setpoint, measurement) = input(t);
            assert_eq!(
                inst.set_reals(&[("setpoint", setpoint), ("measurement", measurement)]),
                fmi3OK,
                "{:?}",
                inst.errors()
            );
            let u = inst.real("u");
            inst.step(t, h);
            u
        })
        .collect()
}

/// A NULL-terminated C string for a test literal.
pub fn c(s: &str) -> CString {
    CString::new(s).unwrap()
}

/// The void pointer of nothing (a NULL instance).
pub fn null() -> *mut c_void {
    ptr::null_mut()
}
