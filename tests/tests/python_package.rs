//! Builds the `fopid` Python wheel and runs its test suite (`orchestrator/python/tests`)
//! inside `cargo test`.
//!
//! 1. `orchestrator/python/build-wheel` (maturin from the tests' venv) builds the abi3 wheel
//!    into a temporary directory: the documented build command, as a user runs it.
//! 2. The wheel is installed into the tests' venv (`target/venv`, which pins numpy and Ray).
//! 3. pytest runs the package's suite with `FOPID_WHEEL` (the wheel, which
//!    `test_package.py` also installs into a fresh venv) and `FOPID_BIN` (the `fopid` CLI of
//!    this cargo invocation, the independent program the package must agree with).
//!
//! `test_ray.py` starts a 2-node Ray cluster on 127.0.0.1 for its studies. The venv is built on
//! first use (`tests/python/setup-venv`); when it cannot be, this test fails, never skips. The
//! suite's output is printed, so cargo shows it when the test fails. A test binary of its own:
//! cargo runs test binaries one after another, so nothing else loads the two cores while the
//! suite times its threads and its cluster.

use std::path::PathBuf;
use std::process::Command;
use std::time::Duration;

/// Guards against a hung build or interpreter: the test takes about 2 min on a fresh clone (the
/// wheel's first build), about 1 min after.
const TIMEOUT: Duration = Duration::from_secs(1200);

/// The `fopid` CLI of this cargo invocation: `target/<profile>/fopid`, next to `deps/` where
/// this test executable lives.
fn fopid_cli() -> PathBuf {
    let exe = std::env::current_exe().expect("the test executable's path");
    let profile_dir = exe
        .parent()
        .and_then(|deps| deps.parent())
        .expect("target/<profile>/deps/<test>");
    let cli = profile_dir.join("fopid");
    assert!(
        cli.is_file(),
        "{} is missing: run the tests with `cargo test --workspace`, which builds it",
        cli.display()
    );
    cli
}

/// Runs `command` to the end within [`TIMEOUT`], its output into `log`; panics naming `what`.
/// Prints how long it took (cargo shows it with `--nocapture` or when the test fails).
fn run(command: Command, what: &str, log: &std::path::Path) -> String {
    let started = std::time::Instant::now();
    let (status, output) = fopid_tests::run_logged(command, what, log, TIMEOUT);
    println!("{what}: {:.1} s", started.elapsed().as_secs_f64());
    match status {
        None => panic!("{what} did not finish within {TIMEOUT:?}; output above"),
        Some(s) => assert!(s.success(), "{what} failed ({s}); output above"),
    }
    output
}

#[test]
fn python_package_builds_installs_and_passes_its_suite() {
    let root = fopid_tests::workspace_root();
    let python = fopid_tests::venv_python();
    let bin = python.parent().expect("venv/bin");
    let work = tempfile::tempdir().expect("cannot create a temporary directory");
    let wheels = work.path().join("wheels");

    let mut build = Command::new(root.join("orchestrator/python/build-wheel"));
    build
        .arg(&wheels)
        .env("MATURIN", bin.join("maturin"))
        .env("CARGO", env!("CARGO"))
        // The controller binary this `cargo test --workspace` built (see build-wheel).
        .env(
            "FOPID_CONTROLLER_LIBRARY",
            fopid_test_support::fmu::cdylib_path("fopid_controller_fmu", "fopid-controller-fmu"),
        )
        .current_dir(&root);
    run(
        build,
        "orchestrator/python/build-wheel",
        &work.path().join("build.log"),
    );
    let wheel = std::fs::read_dir(&wheels)
        .expect("the wheel directory")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .find(|p| p.extension().is_some_and(|e| e == "whl"))
        .expect("build-wheel wrote no wheel");

    let mut install = Command::new(&python);
    install
        .args([
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
        ])
        .args(["--no-deps", "--force-reinstall"])
        .arg(&wheel);
    run(
        install,
        "pip install of the wheel",
        &work.path().join("install.log"),
    );

    let mut pytest = Command::new(&python);
    pytest
        .args([
            "-m",
            "pytest",
            "orchestrator/python/tests",
            "-q",
            "-rA",
            "--durations=20",
            "--basetemp",
        ])
        .arg(work.path().join("pytest-tmp"))
        .current_dir(&root)
        .env("FOPID_WHEEL", &wheel)
        .env("FOPID_BIN", fopid_cli())
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .env("RUST_BACKTRACE", "0")
        .env_remove("PYTHONPATH");
    let output = run(
        pytest,
        "the fopid package's pytest suite",
        &work.path().join("pytest.log"),
    );
    // pytest's closing line, e.g. "14 passed in 80.1s": the suite really ran tests.
    assert!(
        output.lines().any(|l| l.contains(" passed")),
        "pytest reported no passed test; output above"
    );
}
