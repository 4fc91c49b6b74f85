//! Helpers shared by the test suites of every crate in the workspace: where the workspace is,
//! and the tests' pinned Python environment (`target/venv`: fmpy, fmu-manipulation-toolbox,
//! pythonfmu, libcosimpy, libclang, …), which the tests build themselves on first use, so that
//! `cargo test --workspace --release` needs no step by hand on a fresh machine.
//!
//! [`fmu`]: the checks of the FMU binaries' tests (library path, exported symbols, linked
//! libraries) and of golden files.
//!
//! No dependency on the project's crates, so any crate can take it as a dev-dependency.

pub mod fmu;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::sync::OnceLock;

/// Run `command` to the end and require success: a command that cannot be started panics
/// with `install` (what to install for it), one that fails with its stderr; `what` names it.
pub fn run_ok(command: &mut Command, what: &str, install: &str) -> Output {
    let output = command
        .output()
        .unwrap_or_else(|e| panic!("{what} could not be run ({e}): {install}"));
    assert!(
        output.status.success(),
        "{what} failed:\n{}",
        String::from_utf8_lossy(&output.stderr)
    );
    output
}

/// The workspace root (the directory holding the root `Cargo.toml`).
pub fn workspace_root() -> PathBuf {
    // This crate is `<root>/tests/support`.
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    here.ancestors().nth(2).unwrap_or(here).to_path_buf()
}

/// The script that builds the venv (`tests/python/setup-venv`).
pub fn venv_script() -> PathBuf {
    workspace_root().join("tests/python/setup-venv")
}

/// The tests' venv, `<workspace>/target/venv`.
pub fn venv_dir() -> PathBuf {
    workspace_root().join("target/venv")
}

/// Make sure the venv exists and matches `tests/python/requirements.txt` (running
/// [`venv_script`], which is quick when it is already up to date and serialises concurrent
/// callers with a lock file), then return its interpreter.
///
/// Panics with the script's output when it cannot be built: a test that needs the venv fails,
/// it never skips.
pub fn ensure_venv() -> PathBuf {
    static READY: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    let ready = READY.get_or_init(|| {
        let script = venv_script();
        let out = Command::new("bash")
            .arg(&script)
            .current_dir(workspace_root())
            .output()
            .map_err(|e| format!("cannot run {}: {e}", script.display()))?;
        if !out.status.success() {
            return Err(format!(
                "{} failed ({}):\n{}{}",
                script.display(),
                out.status,
                String::from_utf8_lossy(&out.stdout),
                String::from_utf8_lossy(&out.stderr)
            ));
        }
        let python = venv_dir().join("bin/python");
        if python.is_file() {
            Ok(python)
        } else {
            Err(format!(
                "{} succeeded but {} is missing",
                script.display(),
                python.display()
            ))
        }
    });
    match ready {
        Ok(p) => p.clone(),
        Err(e) => panic!("the tests' Python venv is not available: {e}"),
    }
}

/// A program installed in the venv (`target/venv/bin/NAME`), building the venv first if needed.
pub fn venv_tool(name: &str) -> PathBuf {
    let python = ensure_venv();
    let tool = python.with_file_name(name);
    assert!(
        tool.is_file(),
        "{} is not in the venv (is it in tests/python/requirements.txt?)",
        tool.display()
    );
    tool
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn workspace_root_holds_the_workspace_manifest() {
        let manifest = std::fs::read_to_string(workspace_root().join("Cargo.toml")).unwrap();
        assert!(manifest.contains("[workspace]"), "{manifest}");
        assert!(venv_script().is_file());
    }
}
