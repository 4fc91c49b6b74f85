//! The built `libfopid_controller_fmi3.so` exports exactly the 75 functions of FMI 3.0's
//! `fmi3FunctionTypes.h` (fmpy 0.3.32 resolves every one of them at load: the Python suite's
//! `tests/python/test_fmi3.py` loads the FMU with it), none of the FMI 2.0
//! functions of the linked `fopid-fmu` rlib, and links only the C runtime. Checked with the
//! system tools a user would use: `nm -D --defined-only` and `ldd`.

mod common;

use std::collections::BTreeSet;
use std::process::Command;

/// The function types of `fmi3FunctionTypes.h` (FMI 3.0), in header order.
const FMI3_FUNCTIONS: [&str; 75] = [
    "fmi3GetVersion",
    "fmi3SetDebugLogging",
    "fmi3InstantiateModelExchange",
    "fmi3InstantiateCoSimulation",
    "fmi3InstantiateScheduledExecution",
    "fmi3FreeInstance",
    "fmi3EnterInitializationMode",
    "fmi3ExitInitializationMode",
    "fmi3EnterEventMode",
    "fmi3Terminate",
    "fmi3Reset",
    "fmi3GetFloat32",
    "fmi3GetFloat64",
    "fmi3GetInt8",
    "fmi3GetUInt8",
    "fmi3GetInt16",
    "fmi3GetUInt16",
    "fmi3GetInt32",
    "fmi3GetUInt32",
    "fmi3GetInt64",
    "fmi3GetUInt64",
    "fmi3GetBoolean",
    "fmi3GetString",
    "fmi3GetBinary",
    "fmi3GetClock",
    "fmi3SetFloat32",
    "fmi3SetFloat64",
    "fmi3SetInt8",
    "fmi3SetUInt8",
    "fmi3SetInt16",
    "fmi3SetUInt16",
    "fmi3SetInt32",
    "fmi3SetUInt32",
    "fmi3SetInt64",
    "fmi3SetUInt64",
    "fmi3SetBoolean",
    "fmi3SetString",
    "fmi3SetBinary",
    "fmi3SetClock",
    "fmi3GetNumberOfVariableDependencies",
    "fmi3GetVariableDependencies",
    "fmi3GetFMUState",
    "fmi3SetFMUState",
    "fmi3FreeFMUState",
    "fmi3SerializedFMUStateSize",
    "fmi3SerializeFMUState",
    "fmi3DeserializeFMUState",
    "fmi3GetDirectionalDerivative",
    "fmi3GetAdjointDerivative",
    "fmi3EnterConfigurationMode",
    "fmi3ExitConfigurationMode",
    "fmi3GetIntervalDecimal",
    "fmi3GetIntervalFraction",
    "fmi3GetShiftDecimal",
    "fmi3GetShiftFraction",
    "fmi3SetIntervalDecimal",
    "fmi3SetIntervalFraction",
    "fmi3SetShiftDecimal",
    "fmi3SetShiftFraction",
    "fmi3EvaluateDiscreteStates",
    "fmi3UpdateDiscreteStates",
    "fmi3EnterContinuousTimeMode",
    "fmi3CompletedIntegratorStep",
    "fmi3SetTime",
    "fmi3SetContinuousStates",
    "fmi3GetContinuousStateDerivatives",
    "fmi3GetEventIndicators",
    "fmi3GetContinuousStates",
    "fmi3GetNominalsOfContinuousStates",
    "fmi3GetNumberOfEventIndicators",
    "fmi3GetNumberOfContinuousStates",
    "fmi3EnterStepMode",
    "fmi3GetOutputDerivatives",
    "fmi3DoStep",
    "fmi3ActivateModelPartition",
];

fn tool_output(tool: &str, args: &[&str]) -> String {
    let library = common::library_path();
    let output = Command::new(tool)
        .args(args)
        .arg(&library)
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "`{tool}` is needed for this test but could not be run ({e}); install it \
                 (Debian/Ubuntu: apt-get install binutils libc-bin)"
            )
        });
    assert!(
        output.status.success(),
        "`{tool} {} {}` failed: {}",
        args.join(" "),
        library.display(),
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("utf-8 tool output")
}

#[test]
fn exports_exactly_the_75_fmi3_functions_and_no_fmi2_function() {
    let listing = tool_output("nm", &["-D", "--defined-only"]);
    let exported: BTreeSet<&str> = listing
        .lines()
        .filter_map(|line| line.split_whitespace().last())
        .collect();
    let expected: BTreeSet<&str> = FMI3_FUNCTIONS.into_iter().collect();
    assert_eq!(expected.len(), 75, "duplicate in the list");
    let extra: Vec<_> = exported.difference(&expected).collect();
    let missing: Vec<_> = expected.difference(&exported).collect();
    assert!(
        extra.is_empty() && missing.is_empty(),
        "extra exports {extra:?}, missing {missing:?}\n{listing}"
    );
    assert!(
        !listing.contains("fmi2"),
        "an FMI 2.0 symbol leaked:\n{listing}"
    );
    for line in listing.lines() {
        let fields: Vec<_> = line.split_whitespace().collect();
        assert_eq!(fields.get(1), Some(&"T"), "not a text symbol: {line}");
    }
}

#[test]
fn links_only_the_c_runtime() {
    let listing = tool_output("ldd", &[]);
    let allowed = ["linux-vdso.so.1", "libc.so.6", "libm.so.6", "libgcc_s.so.1"];
    for line in listing.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let name = line.split_whitespace().next().unwrap();
        let base = name.rsplit('/').next().unwrap();
        assert!(
            allowed.contains(&base) || base.starts_with("ld-linux"),
            "unexpected dependency {name}:\n{listing}"
        );
        assert!(!line.contains("not found"), "{line}");
    }
}

#[test]
fn version_is_the_standards_string() {
    // SAFETY: returns a static NUL-terminated string.
    let version = unsafe { std::ffi::CStr::from_ptr((common::api().get_version)()) };
    assert_eq!(version, c"3.0");
}
