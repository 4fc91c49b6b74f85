//! Fails the build of the test crate at once, in one line naming what to install, when a
//! program the tests need is missing from the machine. Everything else the tests need (the
//! pinned Python venv with fmpy, libcosim, pythonfmu and libclang) they set up themselves.
use std::process::{Command, Stdio};

/// (program, arguments that succeed when it works, what to install).
const NEEDED: [(&str, &[&str], &str); 4] = [
    (
        "nm",
        &["--version"],
        "binutils (Debian: apt-get install binutils)",
    ),
    (
        "ldd",
        &["--version"],
        "libc-bin (Debian: apt-get install libc-bin)",
    ),
    (
        "cc",
        &["--version"],
        "a C compiler (Debian: apt-get install gcc)",
    ),
    (
        "python3",
        &[
            "-c",
            "import sys, venv, ensurepip; sys.exit(sys.version_info < (3, 9))",
        ],
        "Python >= 3.9 with venv (Debian: apt-get install python3 python3-venv)",
    ),
];

fn works(program: &str, args: &[&str]) -> bool {
    Command::new(program)
        .args(args)
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .is_ok_and(|s| s.success())
}

fn main() {
    println!("cargo::rerun-if-changed=build.rs");
    println!("cargo::rerun-if-env-changed=PATH");
    let python = std::env::var("PYTHON").unwrap_or_else(|_| "python3".into());
    println!("cargo::rerun-if-env-changed=PYTHON");
    let missing: Vec<String> = NEEDED
        .iter()
        .map(|&(program, args, install)| match program {
            "python3" => (python.as_str(), args, install),
            _ => (program, args, install),
        })
        .filter(|(program, args, _)| !works(program, args))
        .map(|(program, _, install)| format!("`{program}` (install {install})"))
        .collect();
    if !missing.is_empty() {
        eprintln!(
            "the tests need programs this machine lacks: {}",
            missing.join(", ")
        );
        std::process::exit(1);
    }
}
