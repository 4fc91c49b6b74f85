//! Helpers shared by the orchestrator's integration tests: each test file includes this module
//! (`mod common;`) and uses what it needs.
#![allow(dead_code)]

pub mod geometry;

use std::path::{Path, PathBuf};
use std::process::{Child, Command, Output, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use fopid_cosim::master::Controllers;
use fopid_importer::Fmu;
use fopid_pso::{Checkpoint, Pso, PsoConfig, SearchSpace};
use fopid_studies::tuning::objective::gain_space;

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
    let path = fopid_ssp::package::package_fmu(dir.path()).expect("FMU packaged");
    let fmu = Fmu::open(&path).expect("our FMU opens");
    (dir, fmu)
}

/// [`our_fmu`] as the controllers of a run, logging off.
pub fn our_fmu_controllers() -> (tempfile::TempDir, Controllers) {
    let (dir, fmu) = our_fmu();
    let controllers = Controllers::Fmu {
        fmu,
        logging_on: false,
    };
    (dir, controllers)
}

/// Run `fopid args` to the end and require success (its stderr is the failure message).
pub fn fopid_ok(args: &[&str]) -> Output {
    let o = fopid(args);
    assert!(o.status.success(), "fopid {args:?} failed:\n{}", stderr(&o));
    o
}

/// The arguments of `fopid simulate --scenario SCENARIO EXTRA… --out OUT`.
pub fn simulate_args<'a>(scenario: &'a str, extra: &[&'a str], out: &'a Path) -> Vec<&'a str> {
    let mut args = vec!["simulate", "--scenario", scenario];
    args.extend_from_slice(extra);
    args.extend(["--out", out.to_str().expect("a UTF-8 path")]);
    args
}

/// Run `fopid simulate --scenario SCENARIO EXTRA… --out OUT` to the end.
pub fn simulate(scenario: &str, extra: &[&str], out: &Path) -> Output {
    fopid(&simulate_args(scenario, extra, out))
}

/// Run `fopid simulate --scenario SCENARIO EXTRA… --out OUT` and require success.
pub fn simulate_ok(scenario: &str, extra: &[&str], out: &Path) -> Output {
    fopid_ok(&simulate_args(scenario, extra, out))
}

/// Run `fopid args` and require it to fail with every needle in its stderr and no panic;
/// the stderr is returned for further checks.
pub fn fails_naming(args: &[&str], needles: &[&str]) -> String {
    let o = fopid(args);
    let e = stderr(&o);
    assert!(!o.status.success(), "{args:?} should fail; stderr:\n{e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: error lacks {n:?}:\n{e}");
    }
    assert!(!e.contains("panicked"), "{args:?} panicked:\n{e}");
    e
}

/// A new directory `parent/name` holding `files` (name, text).
pub fn dir_with_files(parent: &Path, name: &str, files: &[(&str, &str)]) -> PathBuf {
    let dir = parent.join(name);
    std::fs::create_dir(&dir).unwrap_or_else(|e| panic!("cannot create {}: {e}", dir.display()));
    for (name, text) in files {
        write_file(&dir, name, text);
    }
    dir
}

/// The two results directories without a run that every reader of one refuses:
/// `fopid COMMAND… TMP/no_such_run` fails naming the missing directory, and
/// `fopid COMMAND… TMP/empty EXTRA…` on a directory holding only `files` (name, text) fails
/// naming `empty/trajectory.csv` with the hint that writes one (`fopid simulate --out DIR`).
/// Returns the empty directory.
pub fn fails_without_a_run(
    tmp: &Path,
    command: &[&str],
    files: &[(&str, &str)],
    extra: &[&str],
) -> PathBuf {
    let missing = tmp.join("no_such_run");
    let mut args = command.to_vec();
    args.push(missing.to_str().expect("a UTF-8 path"));
    fails_naming(&args, &["no_such_run: no such directory"]);
    let empty = dir_with_files(tmp, "empty", files);
    let mut args = command.to_vec();
    args.push(empty.to_str().expect("a UTF-8 path"));
    args.extend_from_slice(extra);
    fails_naming(
        &args,
        &[
            "empty/trajectory.csv: no such file",
            "fopid simulate --out DIR",
        ],
    );
    empty
}

/// Every key is present, and not null, in the JSON object `v` (`what` names it in a failure).
pub fn assert_keys_present(v: &serde_json::Value, what: &str, keys: &[&str]) {
    for key in keys {
        assert!(!v[key].is_null(), "{what} lacks {key}: {v}");
    }
}

/// Assert that `text` contains every needle (`what` names the text in a failure).
pub fn assert_contains_all(text: &str, needles: &[&str], what: &str) {
    for needle in needles {
        assert!(text.contains(needle), "{what} lacks {needle:?}:\n{text}");
    }
}

/// Start `fopid args` in the background, its output discarded.
pub fn spawn_quiet(args: &[&str]) -> Child {
    fopid_command(args)
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("fopid starts")
}

/// Waits (two minutes at the most) until the checkpoint at `path` has reached `iteration`,
/// then SIGKILLs `child`, which must not have finished on its own.
pub fn kill_at_checkpoint(child: &mut Child, path: &Path, iteration: usize) {
    let deadline = Instant::now() + Duration::from_secs(120);
    loop {
        if let Ok(ck) = Checkpoint::load(path)
            && ck.state.iteration >= iteration
        {
            break;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("the child exited ({status}) before reaching iteration {iteration}");
        }
        assert!(Instant::now() < deadline, "the child made no progress");
        std::thread::sleep(Duration::from_millis(2));
    }
    child.kill().unwrap(); // SIGKILL on Unix
    let status = child.wait().unwrap();
    assert!(!status.success(), "the child was not killed: {status}");
}

/// Writes `text` into DIR/NAME and returns that path as text (for a command line).
pub fn write_file(dir: &Path, name: &str, text: impl AsRef<[u8]>) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap_or_else(|e| panic!("cannot write {}: {e}", path.display()));
    path.to_str().expect("a UTF-8 path").to_owned()
}

/// A fresh temporary directory (kept alive by the returned guard) holding `text` as NAME, and
/// that file's path as text ([`write_file`]).
pub fn temp_file(name: &str, text: impl AsRef<[u8]>) -> (tempfile::TempDir, String) {
    let dir = tempfile::tempdir().unwrap();
    let path = write_file(dir.path(), name, text);
    (dir, path)
}

/// The 10-D FOPID gain space of the pruning tests (`[Kp, Ki, λ, Kd, μ]` per loop, the layout
/// of paper Table 1), narrower than the tuning defaults so that short runs of the circular
/// scenario give both completed and pruned evaluations.
pub fn small_gain_space() -> SearchSpace {
    gain_space(
        [0.0, 0.0, 0.5, 0.0, 0.5, 0.0, 0.0, 0.5, 0.0, 0.5],
        [60.0, 20.0, 1.5, 2.0, 1.5, 30.0, 10.0, 1.5, 2.0, 1.5],
        false,
    )
    .expect("the bounds are ordered and finite")
}

/// The pruning tests' swarm: 6 particles, 4 iterations, seed 5 on [`small_gain_space`], with
/// pruning on or off and `threads` workers.
pub fn small_pruning_pso(prune: bool, threads: usize) -> Pso {
    let config = PsoConfig {
        seed: 5,
        particles: 6,
        iterations: 4,
        prune,
        threads,
        ..PsoConfig::default()
    };
    Pso::new(config, small_gain_space()).expect("the configuration is valid")
}

/// An integer-order PID (λ = μ = 1, the default derivative filter), the controller of the
/// margins tests' closed forms.
pub fn integer_pid(kp: f64, ki: f64, kd: f64) -> fopid_fmu::core::Parameters {
    fopid_fmu::core::Parameters {
        kp,
        ki,
        kd,
        lambda: 1.0,
        mu: 1.0,
        ..fopid_fmu::core::Parameters::default()
    }
}

/// |a − b| / |b|.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs()
}

/// The motor of the documented example orchestrator/scenarios/examples/square_motor.toml (with
/// an armature inductance).
pub fn square_motor() -> rapier_world::DcMotor {
    let example = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/examples/square_motor.toml"
    );
    fopid_robot::scenario::Scenario::load(example)
        .unwrap()
        .robot
        .motor
        .unwrap()
}

/// Assert a loop without a phase crossover (GM = ∞) whose gain crossover and phase margin are
/// the closed form's `wc` (relative 1e-9) and `pm` degrees (1e-6); `what` names the case.
pub fn assert_crossover_without_gain_limit(
    x: &fopid_studies::loop_robustness::margins::Crossings,
    wc: f64,
    pm: f64,
    what: &str,
) {
    assert!(
        rel(x.gain_crossover.unwrap(), wc) < 1e-9,
        "{what}: {x:?} vs ω_c {wc}"
    );
    assert!(
        (x.phase_margin_deg.unwrap() - pm).abs() < 1e-6,
        "{what}: {x:?} vs PM {pm}"
    );
    assert_eq!(x.gain_margin, f64::INFINITY, "{what}: {x:?}");
}

/// Assert that a tune summary's failure counts by reason add up to its `failed_evaluations`.
pub fn assert_failures_add_up(summary: &serde_json::Value) {
    let counted: u64 = summary["failures"]
        .as_object()
        .unwrap()
        .values()
        .map(|n| n.as_u64().unwrap())
        .sum();
    assert_eq!(
        counted,
        summary["failed_evaluations"].as_u64().unwrap(),
        "{summary}"
    );
}

/// The built-in scenarios' FOPID gain tables, `[velocity]` and `[azimuth]` as TOML (the end of
/// `square_obstacles`, docs/scenarios.md), for test scenarios that drive as the built-ins do.
pub fn builtin_gain_tables() -> &'static str {
    let text = fopid_robot::scenario::builtin("square_obstacles")
        .expect("square_obstacles is built in")
        .toml;
    let start = text
        .find("\n[velocity]")
        .expect("square_obstacles has its gain tables");
    let tables = &text[start..];
    assert!(
        tables.contains("\n[azimuth]"),
        "the gains end the file: {tables}"
    );
    tables
}
