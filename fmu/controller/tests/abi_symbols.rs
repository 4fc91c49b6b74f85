//! The built `libfopid_controller_fmu.so` exports exactly the 34 FMI 2.0 common + Co-Simulation
//! functions and links only the C runtime, so any FMI 2.0 master on Linux can load it without
//! further libraries. Checked with the system tools a user would use: `nm -D --defined-only`
//! and `ldd`.

mod common;

use std::collections::BTreeSet;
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
fn exports_exactly_the_34_fmi2_functions() {
    let listing = tool_output("nm", &["-D", "--defined-only"]);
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
    // Each one is a function in the text section.
    for line in listing.lines() {
        let fields: Vec<_> = line.split_whitespace().collect();
        assert_eq!(fields.get(1), Some(&"T"), "not a text symbol: {line}");
    }
}

#[test]
fn links_only_the_c_runtime() {
    let listing = tool_output("ldd", &[]);
    let allowed = ["linux-vdso.so.1", "libc.so.6", "libm.so.6", "libgcc_s.so.1"];
    let mut libraries = Vec::new();
    for line in listing.lines().map(str::trim).filter(|l| !l.is_empty()) {
        let name = line.split_whitespace().next().unwrap();
        let base = name.rsplit('/').next().unwrap();
        assert!(
            allowed.contains(&base) || base.starts_with("ld-linux"),
            "unexpected dependency {name}:\n{listing}"
        );
        assert!(!line.contains("not found"), "{line}");
        libraries.push(base.to_string());
    }
    assert!(libraries.iter().any(|l| l == "libc.so.6"), "{listing}");
}

#[test]
fn types_platform_and_version_are_the_standards_strings() {
    let api = common::api();
    // SAFETY: both return static NUL-terminated strings.
    unsafe {
        assert_eq!(
            std::ffi::CStr::from_ptr((api.get_types_platform)()),
            c"default"
        );
        assert_eq!(std::ffi::CStr::from_ptr((api.get_version)()), c"2.0");
    }
}
