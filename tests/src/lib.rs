//! Shared helpers of the cross-crate integration tests in `tests/tests/`: where the workspace
//! is, where the freshly built `libfopid_controller_fmu.so` is, packaging it as `FopidController.fmu`
//! (through the orchestrator's packager), the Python venv of the interop suite, and running a
//! child process with a time limit and a log.

use std::fs::File;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitStatus, Stdio};
use std::time::{Duration, Instant};

pub use fopid_ssp::package::PackageError;

// `workspace_root` is tested where it is defined, in `fopid_test_support`.
pub use fopid_test_support::workspace_root;

/// The FMU's shared library `libfopid_controller_fmu.so` built by the same cargo invocation
/// (`cargo test --workspace` builds the `fopid-controller-fmu` cdylib for that crate's tests,
/// into `target/<profile>/deps/`).
///
/// Delegates to [`fopid_ssp::package::locate_fmu_library`]: `$FOPID_FMU_LIBRARY` if
/// set, else the newest copy next to the test executable, in `deps/` or in its parent.
pub fn fmu_library() -> Result<PathBuf, PackageError> {
    fopid_ssp::package::locate_fmu_library()
}

/// Package the freshly built FMU as `dir/FopidController.fmu` (the generated modelDescription
/// and [`fmu_library`]) with [`fopid_ssp::package::write_fmu`]; returns its path.
pub fn package_fmu(dir: &Path) -> Result<PathBuf, PackageError> {
    fopid_ssp::package::write_fmu(dir, &fmu_library()?)
}

/// The interpreter of the tests' venv (`<workspace>/target/venv/bin/python`), built first when
/// missing or stale (see [`fopid_test_support::ensure_venv`]).
pub fn venv_python() -> PathBuf {
    fopid_test_support::ensure_venv()
}

/// Runs `command` (no stdin; stdout and stderr into the file `log`) to its end, killing it
/// after `timeout`; prints its output, so cargo shows it when the test fails. Returns the exit
/// status (`None`: killed at the time limit) and the output. Panics naming `what` when it
/// cannot start.
pub fn run_logged(
    mut command: Command,
    what: &str,
    log: &Path,
    timeout: Duration,
) -> (Option<ExitStatus>, String) {
    let out = File::create(log).expect("cannot create a log file");
    let err = out
        .try_clone()
        .expect("cannot duplicate the log file handle");
    let started = Instant::now();
    let mut child = command
        .stdin(Stdio::null())
        .stdout(out)
        .stderr(err)
        .spawn()
        .unwrap_or_else(|e| panic!("cannot start {what}: {e}"));
    let status = loop {
        match child.try_wait().expect("cannot wait for a child process") {
            Some(status) => break Some(status),
            None if started.elapsed() > timeout => {
                let _ = child.kill();
                let _ = child.wait();
                break None;
            }
            None => std::thread::sleep(Duration::from_millis(100)),
        }
    };
    let output = std::fs::read_to_string(log).unwrap_or_default();
    println!("{output}");
    (status, output)
}
