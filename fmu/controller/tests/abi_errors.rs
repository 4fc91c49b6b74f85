//! Bad-input matrix through the real C ABI: every case returns
//! fmi2Error (or a NULL component), a message reaches the logger through the caller's
//! componentEnvironment naming what was wrong, and the process survives (a fresh instance
//! afterwards still computes u = Kp·e exactly).
//!
//! Truth: the FMI 2.0.4 standard (calling-sequence table §4.2.4, fmi2Instantiate §2.1.6,
//! status codes §2.1.3) and this FMU's own rules for inputs and parameters (NaN/Inf rejected,
//! λ, μ ∈ (0, 2), Ts > 0, garbage FMU states rejected; docs/robustness.md "Bad-input
//! matrix").

mod common;

use std::ffi::CString;
use std::ptr;

use common::*;

const TS: f64 = 1e-3;

/// What a case produced: the status (None = NULL component) and the instance that logged.
struct Outcome {
    status: Option<fmi2Status>,
    inst: Instance,
}

fn status(inst: Instance, status: fmi2Status) -> Outcome {
    Outcome {
        status: Some(status),
        inst,
    }
}

fn instantiation(args: InstantiateArgs) -> Outcome {
    let inst = Instance::instantiate(args);
    Outcome {
        status: (!inst.c.is_null()).then_some(fmi2OK),
        inst,
    }
}

fn running() -> Instance {
    let inst = Instance::new("running");
    inst.initialize(&[], &[]);
    inst
}

/// One call on a new instance named `name`.
fn on_new(name: &str, call: impl FnOnce(&Instance) -> fmi2Status) -> Outcome {
    let inst = Instance::new(name);
    let s = call(&inst);
    status(inst, s)
}

/// One call on an initialised instance ([`running`]).
fn on_running(call: impl FnOnce(&Instance) -> fmi2Status) -> Outcome {
    let inst = running();
    let s = call(&inst);
    status(inst, s)
}

/// Set a parameter before initialisation; refused at once or at fmi2ExitInitializationMode.
fn bad_parameter(set: impl Fn(&Instance) -> fmi2Status) -> Outcome {
    let inst = Instance::new("bad-parameter");
    assert_eq!(inst.setup(0.0, None), fmi2OK);
    let mut s = set(&inst);
    if s == fmi2OK {
        // SAFETY: a live component.
        s = unsafe { (api().enter_initialization_mode)(inst.c) };
        if s == fmi2OK {
            // SAFETY: a live component.
            s = unsafe { (api().exit_initialization_mode)(inst.c) };
        }
    }
    status(inst, s)
}

/// An instantiation named `name` with the arguments `change` makes of the valid ones.
fn instantiate_with(name: &str, change: impl FnOnce(&mut InstantiateArgs)) -> Outcome {
    let mut args = InstantiateArgs::new(name);
    change(&mut args);
    instantiation(args)
}

fn deserialize(bytes: &[u8]) -> Outcome {
    on_running(|inst| inst.restore(bytes))
}

fn valid_state_bytes() -> Vec<u8> {
    let inst = Instance::new("source");
    inst.initialize(&[("Ki", 1.0), ("lambda", 0.5)], &[]);
    inst.set_reals(&[("setpoint", 1.0)]);
    for k in 0..20 {
        inst.step(k as f64 * TS, TS);
    }
    inst.serialize()
}

type Case = (&'static str, fn() -> Outcome, Option<&'static str>);

/// (name, case, substring the logged error must contain; None = nothing can be logged).
#[rustfmt::skip]
const CASES: &[Case] = &[
    (
        "wrong GUID",
        || instantiate_with("wrong-guid", |args| {
            args.guid = Some(CString::new("{00000000-0000-0000-0000-000000000000}").unwrap())
        }),
        Some("does not match the GUID"),
    ),
    ("NULL GUID", || instantiate_with("null-guid", |args| args.guid = None),
        Some("fmuGUID is NULL")),
    ("NULL callbacks", || instantiate_with("null-callbacks", |args| args.callbacks = false), None),
    ("NULL logger", || instantiate_with("null-logger", |args| args.logger = false), None),
    ("fmuType ModelExchange",
        || instantiate_with("model-exchange", |args| args.fmu_type = fmi2ModelExchange),
        Some("fmuType = 0 (fmi2ModelExchange) is not supported")),
    ("empty instance name", || instantiation(InstantiateArgs::new("")),
        Some("instanceName is NULL or empty")),
    ("unknown value reference (get)", || on_running(|inst| inst.get_real_vr(987654).0),
        Some("unknown value reference 987654")),
    ("unknown value reference (set)", || on_running(|inst| inst.set_real(&[987654], &[1.0])),
        Some("unknown value reference 987654")),
    (
        "Real variable read as Integer",
        || on_running(|inst| {
            let mut n = 0;
            // SAFETY: one-element arrays.
            unsafe { (api().get_integer)(inst.c, &vr("Kp"), 1, &mut n) }
        }),
        Some("is the Real variable Kp"),
    ),
    (
        "NULL vr array with nvr > 0",
        || on_running(|inst| {
            let mut x = [0.0; 2];
            // SAFETY: testing the NULL check; the value array is valid.
            unsafe { (api().get_real)(inst.c, ptr::null(), 2, x.as_mut_ptr()) }
        }),
        Some("argument vr is NULL but its length is 2"),
    ),
    (
        "NULL value array with nvr > 0",
        || on_running(|inst| {
            // SAFETY: testing the NULL check; the vr array is valid.
            unsafe { (api().set_real)(inst.c, &vr("setpoint"), 1, ptr::null()) }
        }),
        Some("argument value is NULL"),
    ),
    ("NaN input", || on_running(|inst| inst.set_reals(&[("setpoint", f64::NAN)])),
        Some("input setpoint = NaN is not a finite number")),
    ("-Inf input", || on_running(|inst| inst.set_reals(&[("measurement", f64::NEG_INFINITY)])),
        Some("input measurement = -inf")),
    ("Inf parameter", || bad_parameter(|i| i.set_reals(&[("Kp", f64::INFINITY)])),
        Some("Kp = inf is not a finite number")),
    ("NaN tunable gain while running", || on_running(|inst| inst.set_reals(&[("Ki", f64::NAN)])),
        Some("Ki = NaN")),
    ("lambda = 2.5", || bad_parameter(|i| i.set_reals(&[("lambda", 2.5)])),
        Some("lambda = 2.5 is out of range")),
    ("mu = 0", || bad_parameter(|i| i.set_reals(&[("mu", 0.0)])), Some("mu = 0 is out of range")),
    ("Ts = 0", || bad_parameter(|i| i.set_reals(&[("Ts", 0.0)])), Some("Ts = 0 is out of range")),
    ("u_max below u_min", || bad_parameter(|i| i.set_reals(&[("u_min", 1.0), ("u_max", -1.0)])),
        Some("u_max = -1 is out of range")),
    ("method = 7", || bad_parameter(|i| i.set_integer("method", 7)),
        Some("method = 7 is not a known method")),
    ("huge memory_length", || bad_parameter(|i| i.set_integer("memory_length", i32::MAX)),
        Some("memory_length = 2147483647 is out of range")),
    ("negative memory_length", || bad_parameter(|i| i.set_integer("memory_length", -5)),
        Some("memory_length = -5 is out of range")),
    ("set an output", || on_running(|inst| inst.set_reals(&[("u", 1.0)])),
        Some("u (value reference 2) cannot be set: it is an output")),
    ("set a fixed parameter after initialisation",
        || on_running(|inst| inst.set_reals(&[("lambda", 0.5)])),
        Some("lambda (value reference 13) cannot be set: it is a fixed parameter")),
    ("fmi2DoStep before initialisation",
        || on_new("step-before-init", |inst| inst.do_step(0.0, TS)),
        Some("Illegal call sequence: fmi2DoStep is not allowed in state Instantiated")),
    ("fmi2DoStep with h = 0", || on_running(|inst| inst.do_step(0.0, 0.0)),
        Some("communicationStepSize = 0 must be a finite number > 0")),
    ("fmi2DoStep with h < 0", || on_running(|inst| inst.do_step(0.0, -TS)),
        Some("communicationStepSize = -0.001")),
    ("fmi2DoStep with h = NaN", || on_running(|inst| inst.do_step(0.0, f64::NAN)),
        Some("communicationStepSize = NaN")),
    ("fmi2DoStep with an absurdly large h", || on_running(|inst| inst.do_step(0.0, 1e300)),
        Some("controller samples")),
    (
        "fmi2DoStep at a wrong currentCommunicationPoint",
        || on_running(|inst| {
            inst.step(0.0, TS);
            inst.do_step(5.0 * TS, TS)
        }),
        Some("does not match the end of the previous step"),
    ),
    (
        "fmi2DoStep past the stop time",
        || on_new("past-stop", |inst| {
            assert_eq!(inst.setup(0.0, Some(0.01)), fmi2OK);
            // SAFETY: a live component.
            unsafe {
                (api().enter_initialization_mode)(inst.c);
                (api().exit_initialization_mode)(inst.c);
            }
            inst.do_step(0.0, 0.02)
        }),
        Some("goes past the stop time 0.01"),
    ),
    ("fmi2SetupExperiment with stopTime < startTime",
        || on_new("stop-before-start", |inst| inst.setup(1.0, Some(0.5))),
        Some("stopTime = 0.5 must be a finite number >= startTime = 1")),
    (
        "fmi2SetFMUstate with a foreign pointer",
        || on_running(|inst| {
            let mut garbage = [0u8; 64];
            // SAFETY: the FMU must not dereference an unknown state pointer.
            unsafe { (api().set_fmu_state)(inst.c, garbage.as_mut_ptr().cast()) }
        }),
        Some("is not a live FMU state of this instance"),
    ),
    ("fmi2DeSerializeFMUstate with garbage bytes",
        || deserialize(&(0..=255u8).cycle().take(1024).collect::<Vec<_>>()),
        Some("not a serialized FopidController FMU state")),
    (
        "fmi2DeSerializeFMUstate with a truncated state",
        || {
            let bytes = valid_state_bytes();
            deserialize(&bytes[..bytes.len() / 2])
        },
        Some("corrupt or truncated"),
    ),
    (
        "fmi2DeSerializeFMUstate with another format version",
        || {
            let mut bytes = valid_state_bytes();
            bytes[8] = 99;
            deserialize(&bytes)
        },
        Some("format version 99 is not supported"),
    ),
    (
        "fmi2DeSerializeFMUstate with trailing garbage",
        || {
            let mut bytes = valid_state_bytes();
            bytes.extend_from_slice(b"xyz");
            deserialize(&bytes)
        },
        Some("unexpected bytes after the end"),
    ),
    (
        "fmi2SerializeFMUstate into a too small buffer",
        || on_running(|inst| {
            let mut state: fmi2FMUstate = ptr::null_mut();
            let mut buffer = [0 as fmi2Byte; 4];
            // SAFETY: live component, valid out-pointer, buffer of 4 bytes.
            unsafe {
                assert_eq!((api().get_fmu_state)(inst.c, &mut state), fmi2OK);
                (api().serialize_fmu_state)(inst.c, state, buffer.as_mut_ptr(), buffer.len())
            }
        }),
        Some("size = 4 is too small"),
    ),
    (
        "fmi2GetString of an unknown value reference",
        || on_running(|inst| {
            let mut s: fmi2String = ptr::null();
            // SAFETY: one-element arrays.
            unsafe { (api().get_string)(inst.c, &42, 1, &mut s) }
        }),
        Some("has no String variable with this value reference"),
    ),
    (
        "unknown log category",
        || on_new("unknown-category", |inst| {
            let category = CString::new("logNoSuchCategory").unwrap();
            let categories = [category.as_ptr()];
            // SAFETY: an array of one C string.
            unsafe { (api().set_debug_logging)(inst.c, fmi2True, 1, categories.as_ptr()) }
        }),
        Some("unknown log category \"logNoSuchCategory\""),
    ),
    (
        "fmi2GetDirectionalDerivative",
        || on_running(|inst| {
            let mut dv = 0.0;
            // SAFETY: one-element arrays.
            unsafe {
                (api().get_directional_derivative)(
                    inst.c,
                    &vr("u"),
                    1,
                    &vr("setpoint"),
                    1,
                    &1.0,
                    &mut dv,
                )
            }
        }),
        Some("directional derivatives"),
    ),
    (
        "fmi2SetRealInputDerivatives",
        || on_running(|inst| {
            // SAFETY: one-element arrays.
            unsafe { (api().set_real_input_derivatives)(inst.c, &vr("setpoint"), 1, &1, &0.5) }
        }),
        Some("canInterpolateInputs"),
    ),
    (
        "fmi2CancelStep without a pending step",
        || on_running(|inst| {
            // SAFETY: a live component.
            unsafe { (api().cancel_step)(inst.c) }
        }),
        Some("fmi2CancelStep is not allowed in state StepComplete"),
    ),
    (
        "fmi2EnterInitializationMode twice",
        || on_new("enter-twice", |inst| {
            // SAFETY: a live component.
            unsafe {
                (api().enter_initialization_mode)(inst.c);
                (api().enter_initialization_mode)(inst.c)
            }
        }),
        Some("fmi2EnterInitializationMode is not allowed in state InitializationMode"),
    ),
    (
        "fmi2DoStep after fmi2Terminate",
        || on_running(|inst| {
            // SAFETY: a live component.
            assert_eq!(unsafe { (api().terminate)(inst.c) }, fmi2OK);
            inst.do_step(0.0, TS)
        }),
        Some("fmi2DoStep is not allowed in state Terminated"),
    ),
    (
        "any call after an error (state Error)",
        || on_running(|inst| {
            assert_eq!(inst.set_reals(&[("setpoint", f64::NAN)]), fmi2Error);
            inst.do_step(0.0, TS)
        }),
        Some("fmi2DoStep is not allowed in state Error"),
    ),
];

fn assert_fresh_instance_works() {
    let inst = Instance::new("fresh");
    inst.initialize(&[("Kp", 3.0), ("Ki", 0.0), ("Kd", 0.0)], &[]);
    for (k, (r, y)) in [(1.0, 0.25), (2.0, 0.5), (-0.5, 0.5)].iter().enumerate() {
        assert_eq!(
            inst.set_reals(&[("setpoint", *r), ("measurement", *y)]),
            fmi2OK
        );
        assert_eq!(inst.real("u"), 3.0 * (r - y));
        inst.step(k as f64 * TS, TS);
    }
    assert!(inst.errors().is_empty());
}

#[test]
fn bad_input_matrix_is_refused_with_a_logged_message() {
    assert!(CASES.len() >= 15);
    let mut failures = Vec::new();
    for (name, run, pattern) in CASES {
        let outcome = run();
        let errors: Vec<_> = outcome
            .inst
            .records()
            .into_iter()
            .filter(|r| r.status >= fmi2Error)
            .collect();
        // A refused instantiation gives None (NULL component); every other case a status.
        let ok_status = outcome.status.is_none_or(|s| s == fmi2Error);
        if !ok_status {
            failures.push(format!("{name}: status {:?}", outcome.status));
        }
        match pattern {
            Some(pattern) => {
                let hit = errors.iter().any(|r| {
                    r.message.contains(pattern)
                        && r.category == "logStatusError"
                        && r.status == fmi2Error
                });
                if !hit {
                    failures.push(format!(
                        "{name}: no logged error contains {pattern:?}: {:?}",
                        errors.iter().map(|r| &r.message).collect::<Vec<_>>()
                    ));
                }
            }
            None => {
                if !outcome.inst.records().is_empty() {
                    failures.push(format!("{name}: logged without a logger?"));
                }
            }
        }
        println!("{name}: {:?}", errors.first().map(|r| &r.message));
        drop(outcome);
        assert_fresh_instance_works();
    }
    assert!(failures.is_empty(), "{}", failures.join("\n"));
}

#[test]
fn null_component_is_an_error_for_every_function_without_a_crash() {
    let api = api();
    let c: fmi2Component = ptr::null_mut();
    let mut x = 0.0;
    let mut n = 0;
    let mut state: fmi2FMUstate = ptr::null_mut();
    let mut size = 0usize;
    // SAFETY: NULL components must be rejected before any use.
    unsafe {
        let statuses = [
            (api.set_debug_logging)(c, fmi2True, 0, ptr::null()),
            (api.setup_experiment)(c, 0, 0.0, 0.0, 0, 0.0),
            (api.enter_initialization_mode)(c),
            (api.exit_initialization_mode)(c),
            (api.terminate)(c),
            (api.reset)(c),
            (api.get_real)(c, &0, 1, &mut x),
            (api.set_real)(c, &0, 1, &x),
            (api.get_integer)(c, &21, 1, &mut n),
            (api.get_fmu_state)(c, &mut state),
            (api.serialized_fmu_state_size)(c, state, &mut size),
            (api.do_step)(c, 0.0, TS, 0),
            (api.cancel_step)(c),
            (api.get_real_status)(c, fmi2LastSuccessfulTime, &mut x),
        ];
        assert!(statuses.iter().all(|&s| s == fmi2Error), "{statuses:?}");
        (api.free_instance)(c); // ignored
    }
}

#[test]
fn tunable_gains_change_during_the_run_and_reset_restores_start_values() {
    let inst = running();
    // Default: Kp = 1 (start value from the core's Parameters::default()).
    assert_eq!(inst.set_reals(&[("setpoint", 2.0)]), fmi2OK);
    assert_eq!(inst.real("u"), 2.0);
    inst.step(0.0, TS);
    assert_eq!(inst.set_reals(&[("Kp", 4.0)]), fmi2OK);
    assert_eq!(inst.real("u"), 8.0);
    assert_eq!(inst.real("Kp"), 4.0);
    // Reset leaves the Error state too.
    assert_eq!(inst.set_reals(&[("setpoint", f64::NAN)]), fmi2Error);
    // SAFETY: a live component.
    assert_eq!(unsafe { (api().reset)(inst.c) }, fmi2OK);
    inst.initialize(&[], &[]);
    assert_eq!(inst.real("Kp"), 1.0);
    assert_eq!(inst.real("setpoint"), 0.0);
    inst.step(0.0, TS);
    let mut t = 0.0;
    // SAFETY: valid out-pointer.
    let s = unsafe { (api().get_real_status)(inst.c, fmi2LastSuccessfulTime, &mut t) };
    assert_eq!(s, fmi2OK);
    assert_eq!(t, TS);
}

/// FMI 2.0 section 4.2.3: fmi2LastSuccessfulTime is the end time of the last fmi2DoStep and
/// fmi2Terminated says whether the slave wants to stop (never, here); other kinds of these two
/// queries are fmi2Discard and leave the value alone.
#[test]
fn real_and_boolean_status_answer_their_one_kind_and_discard_the_others() {
    let inst = running();
    inst.step(0.0, TS);
    inst.step(TS, TS);
    let mut time = -1.0;
    // SAFETY: a live component and a writable fmi2Real.
    let s = unsafe { (api().get_real_status)(inst.c, fmi2LastSuccessfulTime, &mut time) };
    assert_eq!((s, time), (fmi2OK, 2.0 * TS));
    let mut terminated = fmi2True;
    // SAFETY: a live component and a writable fmi2Boolean.
    let s = unsafe { (api().get_boolean_status)(inst.c, fmi2Terminated, &mut terminated) };
    assert_eq!((s, terminated), (fmi2OK, fmi2False));
    let (mut time, mut terminated) = (-1.0, 7);
    // SAFETY: as above.
    let (sr, sb) = unsafe {
        (
            (api().get_real_status)(inst.c, fmi2DoStepStatus, &mut time),
            (api().get_boolean_status)(inst.c, fmi2PendingStatus, &mut terminated),
        )
    };
    assert_eq!(
        (sr, time, sb, terminated),
        (fmi2Discard, -1.0, fmi2Discard, 7)
    );
}

#[test]
fn logger_gets_instance_name_and_environment_and_logging_off_is_silent() {
    let mut args = InstantiateArgs::new("quiet");
    args.logging_on = false;
    let quiet = Instance::instantiate(args);
    quiet.initialize(&[("Ki", 1.0)], &[]);
    quiet.step(0.0, TS);
    assert!(quiet.records().is_empty(), "{:?}", quiet.records());
    // Errors are still reported with logging off (category logStatusError stays on).
    assert_eq!(quiet.set_reals(&[("u", 0.0)]), fmi2Error);
    assert_eq!(quiet.errors().len(), 1);

    let loud = Instance::new("loud");
    loud.initialize(&[], &[]);
    let records = loud.records();
    assert!(records.iter().any(|r| r.category == "logEvents"));
    assert!(records.iter().all(|r| r.instance == "loud"), "{records:?}");
    // A "%" in the text arrives verbatim: the message is never used as a format string.
    let category = CString::new("log%s%n%d").unwrap();
    // SAFETY: an array of one C string.
    let s = unsafe { (api().set_debug_logging)(loud.c, fmi2True, 1, &category.as_ptr()) };
    assert_eq!(s, fmi2Error);
    assert!(
        loud.errors().iter().any(|m| m.contains("\"log%s%n%d\"")),
        "{:?}",
        loud.errors()
    );
}
