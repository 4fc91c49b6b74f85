//! The built `libfopid_navigator_fmu.so` exports exactly the 34 FMI 2.0 common +
//! Co-Simulation functions and nothing else (checked with `nm -D --defined-only`, the tool a
//! user would use). Being an integration test of this crate also makes `cargo test` build the
//! cdylib.

use std::collections::BTreeSet;
use std::path::PathBuf;
use std::process::Command;

/// FMI 2.0.4 §2.1 (common) and §4.2 (Co-Simulation) function names.
const FMI2_CS_FUNCTIONS: [&str; 34] = [
    "fmi2GetTypesPlatform",
    "fmi2GetVersion",
    "fmi2SetDebugLogging",
    "fmi2Instantiate",
    "fmi2FreeInstance",
    "fmi2SetupExperiment",
    "fmi2EnterInitializationMode",
    "fmi2ExitInitializationMode",
    "fmi2Terminate",
    "fmi2Reset",
    "fmi2GetReal",
    "fmi2GetInteger",
    "fmi2GetBoolean",
    "fmi2GetString",
    "fmi2SetReal",
    "fmi2SetInteger",
    "fmi2SetBoolean",
    "fmi2SetString",
    "fmi2GetFMUstate",
    "fmi2SetFMUstate",
    "fmi2FreeFMUstate",
    "fmi2SerializedFMUstateSize",
    "fmi2SerializeFMUstate",
    "fmi2DeSerializeFMUstate",
    "fmi2GetDirectionalDerivative",
    "fmi2SetRealInputDerivatives",
    "fmi2GetRealOutputDerivatives",
    "fmi2DoStep",
    "fmi2CancelStep",
    "fmi2GetStatus",
    "fmi2GetRealStatus",
    "fmi2GetIntegerStatus",
    "fmi2GetBooleanStatus",
    "fmi2GetStringStatus",
];

/// The cdylib cargo built for this test run (`target/<profile>/deps/` or
/// `target/<profile>/`, the newer of the two).
fn library_path() -> PathBuf {
    let exe = std::env::current_exe().expect("test executable path");
    let deps = exe.parent().expect("target/<profile>/deps");
    let profile = deps.parent().expect("target/<profile>");
    let candidates = [
        deps.join("libfopid_navigator_fmu.so"),
        profile.join("libfopid_navigator_fmu.so"),
    ];
    candidates
        .iter()
        .filter_map(|path| Some((std::fs::metadata(path).ok()?.modified().ok()?, path)))
        .max_by_key(|(modified, _)| *modified)
        .map(|(_, path)| path.clone())
        .unwrap_or_else(|| {
            panic!(
                "{} is missing: `cargo test -p fopid-navigator-fmu` builds it (crate-type cdylib)",
                candidates[0].display()
            )
        })
}

#[test]
fn exports_exactly_the_34_fmi2_functions() {
    let library = library_path();
    let output = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&library)
        .output()
        .unwrap_or_else(|e| {
            panic!("`nm` is needed for this test ({e}); install it (apt-get install binutils)")
        });
    assert!(
        output.status.success(),
        "nm failed: {}",
        String::from_utf8_lossy(&output.stderr)
    );
    let listing = String::from_utf8(output.stdout).expect("utf-8 nm output");
    // Lines: "<address> <type> <name>"; absolute version nodes have no address column.
    let exported: BTreeSet<&str> = listing
        .lines()
        .filter_map(|line| line.split_whitespace().last())
        .collect();
    let expected: BTreeSet<&str> = FMI2_CS_FUNCTIONS.into_iter().collect();
    assert_eq!(expected.len(), 34);
    let extra: Vec<_> = exported.difference(&expected).collect();
    let missing: Vec<_> = expected.difference(&exported).collect();
    assert!(
        extra.is_empty() && missing.is_empty(),
        "extra exports {extra:?}, missing {missing:?}\n{listing}"
    );
    for line in listing.lines() {
        let fields: Vec<_> = line.split_whitespace().collect();
        assert_eq!(fields.get(1), Some(&"T"), "not a text symbol: {line}");
    }
}
