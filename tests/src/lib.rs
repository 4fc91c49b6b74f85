//! Shared helpers of the cross-crate integration tests in `tests/tests/`: where the workspace
//! is, where the freshly built `libfopid_controller_fmu.so` is, packaging it as `FopidController.fmu`
//! (through the orchestrator's packager), and the Python venv of the interop suite.

use std::path::{Path, PathBuf};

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
