//! The FMI 3.0 FMU through its real C ABI (the built `libfopid_controller_fmi3.so`, loaded
//! with libloading), against independent truths: closed-form controller outputs, the
//! standard's calling sequence, and bit-exact continuation from FMU states.

mod common;

use std::ptr;

use common::*;

/// Parameters of a fractional PI^λD^μ loop whose output depends on its whole history.
const FRACTIONAL: [(&str, f64); 5] = [
    ("Kp", 1.2),
    ("Ki", 0.8),
    ("lambda", 0.6),
    ("Kd", 0.05),
    ("mu", 0.7),
];

fn fractional_input(t: f64) -> (f64, f64) {
    ((3.0 * t).sin(), 0.3 * (2.0 * t).cos())
}

/// The communication step of the fractional loop's runs.
const H: f64 = 1e-3;

/// A new instance of the fractional loop, initialised and run for `steps` steps of [`H`] from
/// t = 0.
fn fractional_loop(name: &str, steps: usize) -> Instance {
    let inst = Instance::new(name);
    inst.initialize(&FRACTIONAL, &[]);
    run_loop(&inst, 0, steps, H, fractional_input);
    inst
}

/// `steps` more steps of the fractional loop from step `n0`: u at every point.
fn continue_fractional(inst: &Instance, n0: usize, steps: usize) -> Vec<f64> {
    run_loop(inst, n0, steps, H, fractional_input)
}

/// The bit patterns of `v` (for exact comparisons that also tell -0.0 from 0.0).
fn bits(v: &[f64]) -> Vec<u64> {
    v.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn p_only_output_is_kp_times_the_error_exactly() {
    // Eq. 22 with Ki = Kd = 0: u = Kp·e + 0 + 0 with e = r − y, the same two IEEE operations
    // as the reference below, so the equality is exact (no limits: u_min/u_max = ∓1e12).
    let inst = Instance::new("p-only");
    let kp = 2.5;
    inst.initialize(&[("Kp", kp), ("Ki", 0.0), ("Kd", 0.0)], &[]);
    let input = |t: f64| (1.0 + 0.7 * (5.0 * t).sin(), 0.2 * t - 0.1);
    let u = run_loop(&inst, 0, 400, 1e-3, input);
    for (n, u) in u.iter().enumerate() {
        let (r, y) = input(n as f64 * 1e-3);
        assert_eq!(*u, kp * (r - y), "step {n}");
    }
    assert_eq!(inst.real("p_term"), inst.real("u"));
    assert!(inst.errors().is_empty(), "{:?}", inst.errors());
}

#[test]
fn pure_integrator_follows_the_analytic_ramp() {
    // Ki = 1, λ = 1, Kp = Kd = 0 and a constant error e = 2: the integral of e is the ramp
    // 2·t. The controller's λ = 1 integral is the Grünwald–Letnikov sum with all weights 1
    // (w_j = w_{j−1}(1 − (α+1)/j) = w_{j−1} for α = −1), including the current sample:
    // u(t_k) = Ts·Σ_{j=0..k} e = 2·Ts·(k+1) = 2·(t_k + Ts). With Ts = 0.25 every partial sum
    // is exact in binary, so the comparison is exact.
    let ts = 0.25;
    let inst = Instance::new("integrator");
    inst.initialize(
        &[
            ("Kp", 0.0),
            ("Ki", 1.0),
            ("lambda", 1.0),
            ("Kd", 0.0),
            ("Ts", ts),
        ],
        &[],
    );
    let u = run_loop(&inst, 0, 40, ts, |_| (2.0, 0.0));
    for (k, u) in u.iter().enumerate() {
        let t = k as f64 * ts;
        assert_eq!(*u, 2.0 * (t + ts), "sample {k}");
    }
    // Half-sample steps: between samples u holds the last committed sample's value.
    let t = 40.0 * ts;
    inst.step(t, ts / 2.0);
    assert_eq!(inst.real("u"), 2.0 * (t + ts), "held between samples");
}

#[test]
fn illegal_call_sequence_is_an_error_with_the_message_and_terminates() {
    let inst = Instance::new("sequence");
    // fmi3DoStep in Instantiated (FMI 3.0 §2.3.2 allows it only in Step Mode).
    let (status, _, _) = inst.do_step(0.0, 1e-3);
    assert_eq!(status, fmi3Error);
    let records = inst.records();
    let error = records.iter().find(|r| r.status == fmi3Error).unwrap();
    assert_eq!(
        error.message,
        "Illegal call sequence: fmi3DoStep is not allowed in state Instantiated"
    );
    assert_eq!(error.category, "logStatusError");
    // §2.3.1: after fmi3Error the instance is Terminated; initialising is now illegal too.
    assert_eq!(inst.enter_initialization(0.0, None), fmi3Error);
    assert!(
        inst.errors()
            .last()
            .unwrap()
            .contains("in state Terminated"),
        "{:?}",
        inst.errors()
    );
    // Values can still be read, and fmi3Reset starts again.
    assert_eq!(inst.real("Kp"), 1.0);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api().reset)(inst.c) }, fmi3OK);
    inst.initialize(&[], &[]);
    inst.step(0.0, 1e-3);
    // Every message came back with this instance's environment, none went astray.
    assert!(STRAY.lock().unwrap().is_empty());
}

#[test]
fn functions_this_fmu_never_allows_say_why() {
    let inst = Instance::new("never");
    inst.initialize(&[], &[]);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api().enter_event_mode)(inst.c) }, fmi3Error);
    inst.assert_first_error_names("hasEventMode");
    let inst = Instance::new("model-exchange-call");
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api().set_time)(inst.c, 1.0) }, fmi3Error);
    inst.assert_first_error_names("Model Exchange");
    let inst = Instance::new("derivatives");
    inst.initialize(&[], &[]);
    let mut out = 0.0;
    // SAFETY: a live instance, one-element arrays.
    let status = unsafe {
        (api().get_directional_derivative)(
            inst.c,
            &vr("u"),
            1,
            &vr("setpoint"),
            1,
            &1.0,
            1,
            &mut out,
            1,
        )
    };
    assert_eq!(status, fmi3Error);
    assert!(inst.errors()[0].contains("providesDirectionalDerivatives"));
}

#[test]
fn nan_and_infinite_inputs_are_refused_naming_the_variable() {
    for (name, bad) in [
        ("setpoint", f64::NAN),
        ("measurement", f64::INFINITY),
        ("Kp", f64::NEG_INFINITY),
    ] {
        let inst = Instance::new("non-finite");
        inst.initialize(&[], &[]);
        assert_eq!(inst.set_reals(&[(name, bad)]), fmi3Error, "{name}");
        let message = inst.errors().join("\n");
        assert!(
            message.starts_with("fmi3SetFloat64: ") && message.contains(name),
            "{message}"
        );
        assert!(message.contains(&bad.to_string()), "{message}");
    }
}

#[test]
fn unknown_value_references_and_missing_types_name_the_value_reference() {
    let inst = Instance::new("vr");
    inst.initialize(&[], &[]);
    let (status, _) = inst.get_real_vr(99);
    inst.assert_failed_naming(status, "unknown value reference 99");
    let inst = Instance::new("float32");
    inst.initialize(&[], &[]);
    let mut x = 0f32;
    // SAFETY: a live instance, one-element arrays.
    let status = unsafe { (api().get_float32)(inst.c, &vr("u"), 1, &mut x, 1) };
    assert_eq!(status, fmi3Error);
    let message = &inst.errors()[0];
    assert!(
        message.contains("value reference 2 is the Float64 variable u"),
        "{message}"
    );
    // An Int32 parameter read as Int32 works, as Float64 it is an error naming its type.
    let inst = Instance::new("int32");
    let mut method = 0;
    // SAFETY: a live instance, one-element arrays.
    let status = unsafe { (api().get_int32)(inst.c, &vr("method"), 1, &mut method, 1) };
    assert_eq!((status, method), (fmi3OK, 1));
    let (status, _) = inst.get_real_vr(vr("method"));
    inst.assert_failed_naming(status, "Int32 variable method");
}

#[test]
fn booleans_and_the_time_variable_read_through_the_abi() {
    // A limited P controller: u = clamp(Kp·e, u_min, u_max) and `saturated` says so.
    let inst = Instance::new("boolean");
    inst.initialize(&[("Kp", 10.0), ("u_min", -1.0), ("u_max", 1.0)], &[]);
    assert_eq!(inst.set_reals(&[("setpoint", 0.5)]), fmi3OK);
    let mut saturated = false;
    // SAFETY: a live instance, one-element arrays.
    let status = unsafe { (api().get_boolean)(inst.c, &vr("saturated"), 1, &mut saturated, 1) };
    assert_eq!((status, saturated, inst.real("u")), (fmi3OK, true, 1.0));
    inst.step(0.0, 0.25);
    let (status, t) = inst.get_real_vr(fopid_fmu::controller::model::FMI3_TIME_VALUE_REFERENCE);
    assert_eq!((status, t), (fmi3OK, 0.25));
}

/// 300 steps of the fractional loop, an FMU state, 200 more steps; restoring the state and
/// repeating the 200 steps must give the same bits.
#[test]
fn fmu_state_get_and_set_continue_bit_identically() {
    let inst = fractional_loop("state", 300);
    let mut state: fmi3FMUState = ptr::null_mut();
    // SAFETY: a live instance and a valid out-pointer.
    assert_eq!(unsafe { (api().get_fmu_state)(inst.c, &mut state) }, fmi3OK);
    let first = continue_fractional(&inst, 300, 200);
    // SAFETY: a live instance and its own FMU state.
    assert_eq!(unsafe { (api().set_fmu_state)(inst.c, state) }, fmi3OK);
    let again = continue_fractional(&inst, 300, 200);
    assert_eq!(bits(&first), bits(&again));
    // The history matters (a constant output would make the check empty).
    assert!(first.windows(2).any(|w| w[0] != w[1]));
    // SAFETY: a live instance and its own FMU state.
    let freed = unsafe { (api().free_fmu_state)(inst.c, &mut state) };
    assert_eq!(freed, fmi3OK);
    assert!(state.is_null());
}

#[test]
fn serialized_state_continues_bit_identically_in_a_fresh_instance() {
    let original = fractional_loop("original", 250);
    let bytes = original.serialize();
    let expected = continue_fractional(&original, 250, 250);

    // A fresh instance that was never initialised takes the whole state from the bytes.
    let copy = Instance::new("copy");
    assert_eq!(copy.restore(&bytes), fmi3OK, "{:?}", copy.errors());
    let continued = continue_fractional(&copy, 250, 250);
    assert_eq!(bits(&expected), bits(&continued));
    // The bytes are the FMI 2.0 FMU's versioned format.
    assert_eq!(&bytes[..8], b"FOPIDFMU");
}

#[test]
fn garbage_serialized_state_is_an_error_not_a_crash() {
    let good = fractional_loop("source", 20).serialize();
    let mut flipped = good.clone();
    flipped[8] = 0x7f; // the format version
    let cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("text", b"definitely not an FMU state".to_vec()),
        ("signature only", b"FOPIDFMU".to_vec()),
        ("truncated", good[..good.len() / 2].to_vec()),
        ("other version", flipped),
        ("trailing junk", [good.clone(), vec![1, 2, 3]].concat()),
    ];
    for (what, bytes) in cases {
        let inst = Instance::new("garbage");
        assert_eq!(inst.restore(&bytes), fmi3Error, "{what}");
        let message = inst.errors().join("\n");
        assert!(
            message.starts_with("fmi3DeserializeFMUState: FMU state rejected: "),
            "{what}: {message}"
        );
        // The instance survives: reset and run.
        // SAFETY: a live instance.
        assert_eq!(unsafe { (api().reset)(inst.c) }, fmi3OK);
        inst.initialize(&[], &[]);
        inst.step(0.0, 1e-3);
    }
}

#[test]
fn instantiation_refusals_return_null_with_a_message() {
    // fmi3InstantiateCoSimulation: (instance name, change to the valid arguments, what the
    // logged reason names).
    type Change = fn(&mut InstantiateArgs);
    let co_simulation: [(&str, Change, &str); 3] = [
        (
            "token",
            |args| args.token = Some(c("{00000000-0000-0000-0000-000000000000}")),
            "does not match",
        ),
        ("event", |args| args.event_mode_used = true, "eventModeUsed"),
        // The reason for NULL is logged whatever loggingOn.
        ("  ", |args| args.logging_on = false, "instanceName"),
    ];
    for (name, change, needle) in co_simulation {
        let mut args = InstantiateArgs::new(name);
        change(&mut args);
        let inst = Instance::instantiate(args);
        assert!(inst.c.is_null(), "{name:?}");
        inst.assert_first_error_names(needle);
    }

    // The other interfaces: (call with name, token and environment, the interface named).
    // Both take the same leading arguments: NULL resource path, not visible, logging on.
    macro_rules! instantiate_other {
        ($function:ident, $name:expr, $token:expr, $env:expr, $($callbacks:expr),+) => {
            (api().$function)($name, $token, ptr::null(), false, true, $env, $($callbacks),+)
        };
    }
    type Instantiate = fn(fmi3String, fmi3String, fmi3InstanceEnvironment) -> fmi3Instance;
    let other_interfaces: [(Instantiate, &str); 2] = [
        (
            // SAFETY: valid strings, environment and logger; NULL resource path.
            |name, token, env| unsafe {
                instantiate_other!(instantiate_me, name, token, env, Some(test_logger))
            },
            "<ModelExchange>",
        ),
        (
            // SAFETY: as above, with NULL Scheduled Execution callbacks.
            |name, token, env| unsafe {
                let logger = Some(test_logger as fmi3LogMessageCallback);
                instantiate_other!(instantiate_se, name, token, env, logger, None, None, None)
            },
            "<ScheduledExecution>",
        ),
    ];
    let token = c(fopid_fmu::variables::GUID);
    let name = c("me");
    for (instantiate, interface) in other_interfaces {
        let env = Instance::environment();
        let envp = (&*env as *const Environment).cast_mut().cast();
        assert!(instantiate(name.as_ptr(), token.as_ptr(), envp).is_null());
        let messages: Vec<_> = Instance::records_of(&env)
            .into_iter()
            .map(|r| r.message)
            .collect();
        assert!(messages[0].contains(interface), "{messages:?}");
    }

    // A NULL logger is accepted (messages are dropped).
    let mut silent = InstantiateArgs::new("silent");
    silent.logger = false;
    let inst = Instance::instantiate(silent);
    assert!(!inst.c.is_null());
    assert_eq!(inst.do_step(0.0, 1e-3).0, fmi3Error);
}

#[test]
fn a_null_instance_is_an_error_and_freeing_it_is_ignored() {
    let mut x = 0.0;
    // SAFETY: NULL is a legal argument for every instance function (it is rejected).
    unsafe {
        assert_eq!(
            (api().get_float64)(null(), &vr("u"), 1, &mut x, 1),
            fmi3Error
        );
        assert_eq!((api().exit_initialization_mode)(null()), fmi3Error);
        (api().free_instance)(null());
    }
    // A pointer that is not an instance (here: an FMU state) is rejected as well.
    let inst = Instance::new("not-an-instance");
    let mut state: fmi3FMUState = ptr::null_mut();
    // SAFETY: a live instance and a valid out-pointer; then the state passed as instance.
    unsafe {
        assert_eq!((api().get_fmu_state)(inst.c, &mut state), fmi3OK);
        assert_eq!((api().terminate)(state), fmi3Error);
    }
}

#[test]
fn dependencies_of_an_output_are_the_two_inputs() {
    let inst = Instance::new("dependencies");
    let mut n = 0usize;
    // SAFETY: a live instance and valid out-pointers of `n` elements.
    unsafe {
        assert_eq!(
            (api().get_number_of_variable_dependencies)(inst.c, vr("u"), &mut n),
            fmi3OK
        );
        assert_eq!(n, 2);
        let (mut a, mut b, mut c, mut d) = ([9usize; 2], [9u32; 2], [9usize; 2], [9; 2]);
        let status = (api().get_variable_dependencies)(
            inst.c,
            vr("u"),
            a.as_mut_ptr(),
            b.as_mut_ptr(),
            c.as_mut_ptr(),
            d.as_mut_ptr(),
            2,
        );
        assert_eq!(status, fmi3OK);
        assert_eq!(
            (a, b, c),
            ([0, 0], [vr("setpoint"), vr("measurement")], [0, 0])
        );
        assert_eq!(d, [fmi3Dependent; 2]);
        // An input has no dependencies to report: an error naming it.
        assert_eq!(
            (api().get_number_of_variable_dependencies)(inst.c, vr("setpoint"), &mut n),
            fmi3Error
        );
    }
    inst.assert_first_error_names("setpoint");
}

#[test]
fn step_arguments_and_the_stop_time_are_checked() {
    let inst = Instance::new("stop");
    assert_eq!(inst.enter_initialization(0.0, Some(0.01)), fmi3OK);
    // SAFETY: a live instance.
    assert_eq!(unsafe { (api().exit_initialization_mode)(inst.c) }, fmi3OK);
    inst.step(0.0, 0.005);
    let (status, _, _) = inst.do_step(0.005, 0.01);
    inst.assert_failed_naming(status, "stop time");

    for (t, h, needle) in [
        (0.0, 0.0, "communicationStepSize"),
        (0.5, 1e-3, "does not match the end of the previous step"),
    ] {
        let inst = Instance::new("arguments");
        inst.initialize(&[], &[]);
        assert_eq!(inst.do_step(t, h).0, fmi3Error);
        inst.assert_first_error_names(needle);
    }
}

#[test]
fn log_categories_are_switched_and_hash_signs_escaped() {
    let inst = Instance::new("logging");
    let bogus = c("no#such");
    let categories = [bogus.as_ptr()];
    // SAFETY: a live instance and one category string.
    let status = unsafe { (api().set_debug_logging)(inst.c, true, 1, categories.as_ptr()) };
    assert_eq!(status, fmi3Error);
    // FMI 3.0 §2.3.1: `#` starts a value-reference reference in a message, so it is doubled.
    inst.assert_first_error_names("\"no##such\"");

    // Only logEvents on: errors are no longer reported.
    let inst = Instance::new("events-only");
    let events = c("logEvents");
    let categories = [events.as_ptr()];
    // SAFETY: a live instance and one category string.
    let status = unsafe { (api().set_debug_logging)(inst.c, true, 1, categories.as_ptr()) };
    assert_eq!(status, fmi3OK);
    assert_eq!(inst.do_step(0.0, 1e-3).0, fmi3Error);
    assert!(inst.errors().is_empty(), "{:?}", inst.errors());

    // loggingOn = false: nothing at all is logged (FMI 3.0 §2.3.1).
    let mut quiet = InstantiateArgs::new("quiet");
    quiet.logging_on = false;
    let inst = Instance::instantiate(quiet);
    assert_eq!(inst.do_step(0.0, 1e-3).0, fmi3Error);
    assert!(inst.records().is_empty(), "{:?}", inst.records());
}

#[test]
fn fixed_parameters_are_frozen_and_tunable_gains_are_not() {
    let inst = Instance::new("tunable");
    inst.initialize(&[("Kp", 1.0)], &[]);
    assert_eq!(inst.set_reals(&[("Kp", 3.0), ("setpoint", 1.0)]), fmi3OK);
    assert_eq!(inst.real("u"), 3.0);
    assert_eq!(inst.set_integer("method", 2), fmi3Error);
    inst.assert_first_error_names("method");
    inst.assert_first_error_names("fixed");
}

#[test]
fn output_derivatives_are_not_provided() {
    let inst = Instance::new("output-derivatives");
    inst.initialize(&[], &[]);
    let mut value = 0.0;
    // SAFETY: a live instance, one-element arrays.
    let status = unsafe { (api().get_output_derivatives)(inst.c, &vr("u"), 1, &1, &mut value, 1) };
    inst.assert_failed_naming(status, "maxOutputDerivativeOrder");
}

#[test]
fn instances_in_different_threads_compute_the_same_bits() {
    // No global state: four instances, each moved to its own thread, give exactly what one
    // instance gives on the main thread.
    let reference = {
        let inst = Instance::new("main-thread");
        inst.initialize(&FRACTIONAL, &[]);
        continue_fractional(&inst, 0, 500)
    };
    let handles: Vec<_> = (0..4)
        .map(|i| {
            let inst = Instance::new(&format!("thread-{i}"));
            std::thread::spawn(move || {
                inst.initialize(&FRACTIONAL, &[]);
                continue_fractional(&inst, 0, 500)
            })
        })
        .collect();
    for handle in handles {
        let u = handle.join().unwrap();
        assert!(
            u.iter()
                .zip(&reference)
                .all(|(a, b)| a.to_bits() == b.to_bits()),
            "a thread's run differs"
        );
    }
}
