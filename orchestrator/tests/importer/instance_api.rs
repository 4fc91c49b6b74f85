//! (h), (i) and the rest of the Instance API on the Probe FMU: length mismatches make no call,
//! exact steps and every status mapped, the logger shim, the resource URI, and the lifetimes
//! of the library, the unpack directory and the instances.

use fopid_importer::{FmiError, Fmu, OpenOptions, Status, file_uri};

use crate::probe_fmu::{
    PROBE_GUID, make_probe_dir, probe_archive, probe_counters, probe_in, probe_model_description,
};
use crate::{assert_says, capture, start};

#[test]
fn length_mismatch_makes_no_call() {
    let tmp = tempfile::tempdir().unwrap();
    let (fmu, so) = probe_in(tmp.path());
    let mut c = fmu.instantiate("probe", false).unwrap();
    let (input, k) = (
        c.value_reference("in").unwrap(),
        c.value_reference("k").unwrap(),
    );
    c.set_real(&[input], &[1.0]).unwrap();
    assert_eq!(probe_counters(&so)[3], 1);
    let err = c.set_real(&[input, k], &[1.0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2SetReal",
                value_references: 2,
                values: 1
            }
        ),
        "{err}"
    );
    assert_eq!(
        err.to_string(),
        "fmi2SetReal: 2 value references but 1 values were given (no call was made)"
    );
    assert_eq!(
        probe_counters(&so)[3],
        1,
        "the FMU must not have been called"
    );
    let mut out = [0.0; 3];
    let err = c.get_real(&[input], &mut out).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2GetReal",
                ..
            }
        ),
        "{err}"
    );
    let err = c.get_integer(&[3, 7], &mut [0]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2GetInteger",
                ..
            }
        ),
        "{err}"
    );
    let err = c.set_boolean(&[6], &[]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2SetBoolean",
                ..
            }
        ),
        "{err}"
    );
    let err = c.get_string(&[4, 5], &mut [String::new()]).unwrap_err();
    assert!(
        matches!(
            err,
            FmiError::LengthMismatch {
                function: "fmi2GetString",
                ..
            }
        ),
        "{err}"
    );
    // The instance's own counter agrees: exactly one fmi2SetReal reached the FMU.
    let mut calls = [0];
    c.get_integer(&[3], &mut calls).unwrap();
    assert_eq!(calls, [1]);
}

#[test]
fn unknown_variable_name_is_named() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&make_probe_dir(&tmp.path().join("Probe"), &[])).unwrap();
    let c = fmu.instantiate("probe", false).unwrap();
    let err = c.value_reference("no_such_signal").unwrap_err();
    assert_eq!(
        err.to_string(),
        "model 'Probe' has no variable named 'no_such_signal'"
    );
}

#[test]
fn probe_steps_exactly_and_maps_every_status() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&make_probe_dir(&tmp.path().join("Probe"), &[])).unwrap();
    let md = fmu.model_description();
    assert_eq!(md.default_experiment.unwrap().step_size, Some(0.01));
    assert_eq!(md.model_variables.len(), 9);
    assert_eq!(md.model_structure.outputs[0].dependencies, Some(vec![2, 3]));
    let mut c = fmu.instantiate("probe", false).unwrap();
    let vr = |name: &str| fmu.value_reference(name).unwrap();
    let (x, input, k) = (vr("x"), vr("in"), vr("k"));
    start(&mut c);
    // x' = k·in with in piecewise constant: x(1 s) = Σ k·in_n·h exactly.
    let mut expected = 0.0;
    for n in 0..100 {
        let value = (n as f64 * 0.37).cos();
        c.set_real(&[input], &[value]).unwrap();
        c.do_step(n as f64 * 0.01, 0.01, true).unwrap();
        expected += value * 0.01;
    }
    let mut out = [0.0];
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], expected);

    // fmi2Warning is success, with a warning on the log crate naming the call.
    let _ = capture();
    c.set_real(&[k], &[-2.0]).unwrap();
    assert!(
        capture()
            .0
            .lock()
            .unwrap()
            .iter()
            .any(|(_, level, text)| *level == log::Level::Warn
                && text.contains("fmi2SetReal returned fmi2Warning")
                && text.contains("k = -2 is negative")),
        "no warning logged"
    );
    // fmi2Discard: an error that says so, carrying the FMU's message; the instance survives.
    let err = c.do_step(1.0, 5.0, true).unwrap_err();
    assert!(err.is_discard(), "{err}");
    assert_eq!(
        err.to_string(),
        "fmi2DoStep returned fmi2Discard for instance 'probe'; the FMU logged: \
         fmi2Discard: step size 5 too large, stopped at t = 1"
    );
    assert!((c.last_successful_time().unwrap() - 1.0).abs() < 1e-12);
    // fmi2Error with the FMU's own message.
    let err = c.do_step(1.0, -1.0, true).unwrap_err();
    assert_eq!(err.status(), Some(Status::Error));
    assert_eq!(err.messages().len(), 1);
    assert_eq!(
        err.messages()[0].message,
        "communication step size must be > 0, got -1"
    );
    assert_eq!(err.messages()[0].instance_name, "probe");
    let err = c.get_real(&[42], &mut out).unwrap_err();
    assert_says(&err, &["unknown value reference 42"]);
    // Reset brings the instance back (x = 0) after the error.
    c.reset().unwrap();
    start(&mut c);
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], 0.0);

    // Booleans, strings.
    c.set_boolean(&[vr("flag")], &[true]).unwrap();
    let mut flag = [false];
    c.get_boolean(&[vr("flag")], &mut flag).unwrap();
    assert_eq!(flag, [true], "fmi2Boolean 7 is true");
    c.set_string(&[vr("label")], &["a label with ünïcode"])
        .unwrap();
    let mut label = [String::new()];
    c.get_string(&[vr("label")], &mut label).unwrap();
    assert_eq!(label[0], "a label with ünïcode");
    let err = c.set_string(&[vr("label")], &["nul\0inside"]).unwrap_err();
    assert!(matches!(err, FmiError::NulInString { .. }), "{err}");

    // Serialized state round trip, and garbage refused by the FMU.
    c.set_real(&[input], &[1.5]).unwrap();
    c.do_step(0.0, 0.5, true).unwrap();
    let saved = c.serialize_fmu_state().unwrap();
    assert_eq!(saved.len(), 28);
    assert_eq!(&saved[..4], b"PRB1");
    c.do_step(0.5, 0.5, true).unwrap();
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], 1.5);
    c.deserialize_fmu_state(&saved).unwrap();
    c.get_real(&[x], &mut out).unwrap();
    assert_eq!(out[0], 0.75);
    let err = c.deserialize_fmu_state(&saved[..10]).unwrap_err();
    assert_says(&err, &["bad serialized state of 10 bytes"]);
}

#[test]
fn logger_shim_formats_long_messages_and_reaches_the_log_crate() {
    let capture = capture();
    let tmp = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&make_probe_dir(&tmp.path().join("Probe"), &[])).unwrap();
    let mut c = fmu.instantiate("long-logger", true).unwrap();
    let first = c.take_log();
    assert_eq!(first.len(), 1, "{first:?}");
    assert!(
        first[0]
            .message
            .starts_with("instantiated 'long-logger' with resources at file://")
    );
    assert!(c.take_log().is_empty(), "take_log drains");
    // The formatted text is 1023 characters for length 984 (fits the shim's 1024-byte stack
    // buffer with its NUL), 1024 for 985 (the heap path) and ~100 kB for 100 000.
    for length in [10, 984, 985, 100_000] {
        c.set_integer(&[fmu.value_reference("log_length").unwrap()], &[length])
            .unwrap();
        let expected_text: String = (0..length)
            .map(|j| (b'a' + (j % 26) as u8) as char)
            .collect();
        let expected = format!("long message: {expected_text} ({length} characters, 0.500)");
        let log = c.take_log();
        assert_eq!(log.len(), 1);
        assert_eq!(log[0].message.len(), expected.len(), "length {length}");
        assert_eq!(log[0].message, expected);
        assert_eq!(log[0].status, Status::Ok);
        assert_eq!(log[0].category, "logAll");
        assert_eq!(log[0].instance_name, "long-logger");
    }
    // Forwarded to the log crate: target "fmu", debug level.
    let records = capture.0.lock().unwrap();
    assert!(records.iter().any(|(target, level, text)| target == "fmu"
        && *level == log::Level::Debug
        && text.contains("[long-logger]")
        && text.contains("(985 characters, 0.500)")));
}

#[test]
fn resource_location_is_a_percent_encoded_file_uri_the_fmu_can_open() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = probe_archive(tmp.path());
    let parent = tmp.path().join("dir with spaces & ümlauts");
    std::fs::create_dir(&parent).unwrap();
    let fmu = Fmu::open_with(
        &archive,
        &OpenOptions {
            unpack_parent: Some(parent.clone()),
            ..OpenOptions::default()
        },
    )
    .unwrap();
    assert!(fmu.directory().starts_with(parent.canonicalize().unwrap()));
    let mut c = fmu.instantiate("probe", false).unwrap();
    let mut strings = [String::new(), String::new()];
    c.get_string(&[5, 4], &mut strings).unwrap();
    let [location, text] = strings;
    assert!(
        location.starts_with("file:///") && location.ends_with("/resources"),
        "{location}"
    );
    assert!(
        location.contains("dir%20with%20spaces%20%26%20%C3%BCmlauts"),
        "{location}"
    );
    assert!(!location.contains(' '));
    assert_eq!(location, file_uri(&fmu.directory().join("resources")));
    // The FMU decoded the URI itself (RFC 3986) and read the file through it.
    assert_eq!(text, "hello from resources");
}

#[test]
fn instances_keep_the_library_and_directory_alive_and_drop_terminates_and_frees() {
    let tmp = tempfile::tempdir().unwrap();
    let archive = probe_archive(tmp.path());
    let fmu = Fmu::open(&archive).unwrap();
    let unpacked = fmu.directory().to_path_buf();
    let so = fmu.library_path().to_path_buf();
    let mut initialised = fmu.instantiate("a", false).unwrap();
    let fresh = fmu.instantiate("b", false).unwrap();
    start(&mut initialised);
    drop(fmu);
    // The Fmu handle is gone, the instances still work and the unpacked files are still there.
    let mut out = [0.0];
    initialised.set_real(&[1], &[2.0]).unwrap();
    initialised.do_step(0.0, 0.5, true).unwrap();
    initialised.get_real(&[0], &mut out).unwrap();
    assert_eq!(out[0], 1.0);
    assert!(so.is_file());
    assert_eq!(probe_counters(&so), [2, 0, 0, 1]);
    drop(fresh); // never initialised: freed without fmi2Terminate
    assert_eq!(probe_counters(&so), [2, 0, 1, 1]);
    // Moving an instance to another thread is allowed (Send); its drop there terminates it.
    std::thread::spawn(move || {
        let mut out = [0.0];
        initialised.get_real(&[0], &mut out).unwrap();
        assert_eq!(out[0], 1.0);
    })
    .join()
    .unwrap();
    // The last owner is gone: library unloaded, unpack directory deleted.
    assert!(
        !unpacked.exists(),
        "{} should have been removed",
        unpacked.display()
    );
}

#[test]
fn dropping_an_initialised_instance_calls_terminate_then_free() {
    let tmp = tempfile::tempdir().unwrap();
    let (fmu, so) = probe_in(tmp.path());
    let mut c = fmu.instantiate("t", false).unwrap();
    start(&mut c);
    drop(c);
    assert_eq!(probe_counters(&so), [1, 1, 1, 0]);
    let mut c = fmu.instantiate("u", false).unwrap();
    start(&mut c);
    c.terminate().unwrap();
    drop(c); // already terminated: not terminated twice
    assert_eq!(probe_counters(&so), [2, 2, 2, 0]);
}

#[test]
fn wrong_guid_makes_instantiate_fail_with_the_fmu_message() {
    let tmp = tempfile::tempdir().unwrap();
    let dir = make_probe_dir(&tmp.path().join("Probe"), &[]);
    let md = probe_model_description("2.0").replace(PROBE_GUID, "{another-guid}");
    std::fs::write(dir.join("modelDescription.xml"), md).unwrap();
    let fmu = Fmu::open(&dir).unwrap();
    let err = fmu.instantiate("g", false).unwrap_err();
    assert_eq!(
        err.to_string(),
        "fmi2Instantiate returned NULL for instance 'g' of model 'Probe'; the FMU logged: \
         fmi2Error: wrong guid {another-guid}"
    );
}
