//! Shared helpers of the cross-crate integration tests in `tests/tests/`: where the workspace
//! is, where the freshly built `libfopid_fmu.so` is, the Python venv of the interop suite.
//!
//! Only the standard library is used, so the helpers add nothing to the dependency graph.

use std::io;
use std::path::{Path, PathBuf};

/// The workspace root (the directory holding the root `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.parent().unwrap_or(here).to_path_buf()
}

/// The cargo profile directory the running test binary was built into (`target/<profile>`).
///
/// Test executables live in `target/<profile>/deps/`; the libraries of the same build are
/// uplifted to `target/<profile>/`.
pub fn profile_dir() -> io::Result<PathBuf> {
    let exe = std::env::current_exe()?;
    let deps = exe.parent().ok_or_else(|| {
        io::Error::other(format!("test executable {} has no parent", exe.display()))
    })?;
    let dir = if deps.file_name().is_some_and(|n| n == "deps") {
        deps.parent().unwrap_or(deps)
    } else {
        deps
    };
    Ok(dir.to_path_buf())
}

/// The FMU's shared library `libfopid_fmu.so` built by the same `cargo test` invocation
/// (this crate depends on `fopid-fmu`, whose `cdylib` is built and uplifted with it).
pub fn fmu_library() -> io::Result<PathBuf> {
    let dir = profile_dir()?;
    let candidates = [dir.join("libfopid_fmu.so"), dir.join("deps/libfopid_fmu.so")];
    candidates
        .iter()
        .find(|p| p.is_file())
        .cloned()
        .ok_or_else(|| {
            io::Error::new(
                io::ErrorKind::NotFound,
                format!(
                    "libfopid_fmu.so not found (looked at {} and {}): build it with cargo build -p fopid-fmu",
                    candidates[0].display(),
                    candidates[1].display()
                ),
            )
        })
}

/// The interpreter of the interop suite's venv, created by `.ci/setup-python`
/// (`<workspace>/target/venv/bin/python`). Does not check that it exists.
pub fn venv_python() -> PathBuf {
    workspace_root().join("target/venv/bin/python")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workspace_root_holds_the_workspace_manifest() {
        let manifest = std::fs::read_to_string(workspace_root().join("Cargo.toml")).unwrap();
        assert!(manifest.contains("[workspace]"), "{manifest}");
    }

    #[test]
    fn profile_dir_is_inside_a_target_directory() {
        let dir = profile_dir().unwrap();
        assert!(dir.join("deps").is_dir(), "{}", dir.display());
    }
}
