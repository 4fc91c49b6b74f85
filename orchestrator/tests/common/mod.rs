//! Helpers shared by the orchestrator's integration tests: each test file includes this module
//! (`mod common;`) and uses what it needs.
#![allow(dead_code)]

use std::path::Path;
use std::process::{Command, Output, Stdio};
use std::sync::Arc;

use fopid_orchestrator::importer::Fmu;

/// The `fopid` binary of this build with `args`: no backtraces (errors are compared as text),
/// no stdin, the thread count left to the command line.
pub fn fopid_command(args: &[&str]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_fopid"));
    c.args(args)
        .env("RUST_BACKTRACE", "0")
        .env_remove("RAYON_NUM_THREADS")
        .stdin(Stdio::null());
    c
}

/// Run `fopid args` to the end.
pub fn fopid(args: &[&str]) -> Output {
    fopid_command(args).output().expect("fopid runs")
}

/// A command's stderr as text.
pub fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

/// A JSON file.
pub fn json(path: &Path) -> serde_json::Value {
    let text = std::fs::read_to_string(path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}", path.display()));
    serde_json::from_str(&text).unwrap_or_else(|e| panic!("{} is not JSON: {e}", path.display()))
}

/// FopidController.fmu packaged from this build into a temporary directory (kept alive by
/// the returned guard), opened by our importer.
pub fn our_fmu() -> (tempfile::TempDir, Arc<Fmu>) {
    let dir = tempfile::tempdir().unwrap();
    let path = fopid_orchestrator::package::package_fmu(dir.path()).expect("FMU packaged");
    let fmu = Fmu::open(&path).expect("our FMU opens");
    (dir, fmu)
}
