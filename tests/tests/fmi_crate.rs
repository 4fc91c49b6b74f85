//! The `fmi` 0.8 crate, a second FMI 2.0 importer written independently of ours (bindgen
//! bindings, its own unpacking, its own callbacks with a NULL componentEnvironment), loads
//! FopidController.fmu and steps it. Its u must be bit-identical to what our importer (the
//! master's, `fopid_importer`) computes for the same inputs, sample by sample,
//! with the GL, Oustaloup and refined-Oustaloup methods, and with communication steps that are
//! not a multiple of Ts. It also loads RobotWorld.fmu (with its resources) and steps it: every
//! output at every step equals our importer's, bit for bit.
//!
//! The `fmi` crate runs bindgen at build time, which needs libclang. So it lives in a workspace
//! of its own, `tests/fmi-crate` (a small program driven by a script on stdin, see its
//! `src/main.rs`), which this test builds once with `cargo build` (dev profile, see
//! [`build_runner`]) into `target/fmi-crate`, with the `libclang.so` of PyPI's `libclang` wheel
//! from the tests' venv (`LIBCLANG_PATH`) and the C compiler's own `stddef.h`
//! (`BINDGEN_EXTRA_CLANG_ARGS`): no system libclang is needed.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};

use fopid_importer::Fmu;
use fopid_robot::scenario::Scenario;
use fopid_ssp::package::{self, FmuBinary};
use fopid_test_support::run_ok;

/// One run: the method, the communication step and the number of steps.
struct Case {
    method: i32,
    h: f64,
    steps: usize,
}

const REALS: [(&str, f64); 6] = [
    ("Kp", 1.5),
    ("Ki", 0.8),
    ("lambda", 0.87),
    ("Kd", 0.05),
    ("mu", 0.9),
    ("Ts", 0.001),
];

/// The inputs at communication point t: a setpoint step and a measured sine.
fn inputs(t: f64) -> [f64; 2] {
    [1.0, 0.3 * (0.7 * t).sin()]
}

/// The directory holding `libclang.so` in the venv's `libclang` wheel.
fn libclang_dir() -> PathBuf {
    let python = fopid_tests::venv_python();
    let out = run_ok(
        Command::new(&python).args([
            "-c",
            "import clang.native, os; print(os.path.dirname(clang.native.__file__))",
        ]),
        "the venv's libclang wheel lookup",
        "the venv needs the libclang wheel (tests/python/setup-venv)",
    );
    let dir = PathBuf::from(String::from_utf8_lossy(&out.stdout).trim());
    assert!(
        dir.join("libclang.so").is_file(),
        "no libclang.so in {}",
        dir.display()
    );
    dir
}

/// The C compiler's built-in include directory (its `stddef.h`): the wheel ships libclang
/// without clang's resource headers, and the FMI headers include `<stddef.h>`.
fn compiler_include_dir() -> String {
    let cc = std::env::var("CC").unwrap_or_else(|_| "cc".into());
    let out = Command::new(&cc)
        .arg("-print-file-name=include")
        .output()
        .unwrap_or_else(|e| panic!("cannot run the C compiler {cc}: {e}"));
    let dir = String::from_utf8_lossy(&out.stdout).trim().to_string();
    assert!(
        Path::new(&dir).join("stddef.h").is_file(),
        "{cc} -print-file-name=include gave {dir:?}, which has no stddef.h"
    );
    dir
}

/// Build the runner once for the whole binary (quick when it is up to date) and return its
/// path; the three tests share it (one cargo invocation, not three queued on one lock).
///
/// Built with the dev profile without debug info: the runner only parses the script's numbers
/// (`f64` parsing is exact at any optimisation level), hands them to the FMU and prints the bits
/// it gets back, so optimising the `fmi` crate and its ~150 dependencies would only lengthen the
/// build. The FMUs' own code is this workspace's release build in either case.
fn build_runner() -> PathBuf {
    static RUNNER: std::sync::OnceLock<PathBuf> = std::sync::OnceLock::new();
    RUNNER.get_or_init(build_runner_once).clone()
}

fn build_runner_once() -> PathBuf {
    let root = fopid_tests::workspace_root();
    let target = root.join("target/fmi-crate");
    let cargo = std::env::var("CARGO").unwrap_or_else(|_| "cargo".into());
    let mut build = Command::new(&cargo);
    build
        .args(["build", "--locked", "--quiet", "--manifest-path"])
        .arg(root.join("tests/fmi-crate/Cargo.toml"))
        .args(["--config", "profile.dev.debug=0"])
        .args(["--config", "profile.dev.incremental=false"])
        .arg("--target-dir")
        .arg(&target)
        .env("LIBCLANG_PATH", libclang_dir())
        .env(
            "BINDGEN_EXTRA_CLANG_ARGS",
            format!("-isystem {}", compiler_include_dir()),
        )
        .env_remove("CARGO_TARGET_DIR")
        .env_remove("CARGO_BUILD_TARGET_DIR")
        .stdin(Stdio::null());
    run_ok(
        &mut build,
        "building tests/fmi-crate",
        &format!("{cargo} must be on the PATH"),
    );
    let runner = target.join("debug/fopid-fmi-crate-runner");
    assert!(runner.is_file(), "{} was not built", runner.display());
    runner
}

/// u at every communication point through the `fmi` crate.
fn run_fmi_crate(runner: &Path, fmu: &Path, case: &Case) -> Vec<f64> {
    let mut script = format!("fmu {}\n", fmu.display());
    for (name, value) in REALS {
        script += &format!("real {name} {value:e}\n");
    }
    script += &format!("integer method {}\n", case.method);
    for n in 0..case.steps {
        let [s, m] = inputs(n as f64 * case.h);
        // `{:e}` prints the shortest digits that parse back to the same f64.
        script += &format!("step {:e} {s:e} {m:e}\n", case.h);
    }
    run_script(runner, script)
        .iter()
        .map(|line| line[0])
        .collect()
}

/// Run a script through the runner; each output line as its f64 values.
fn run_script(runner: &Path, script: String) -> Vec<Vec<f64>> {
    let mut child = Command::new(runner)
        .stdin(Stdio::piped())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap_or_else(|e| panic!("cannot run {}: {e}", runner.display()));
    let mut stdin = child.stdin.take().expect("piped stdin");
    let writer = std::thread::spawn(move || stdin.write_all(script.as_bytes()));
    let out = child.wait_with_output().expect("wait for the runner");
    writer
        .join()
        .expect("writer thread")
        .expect("write the script");
    assert!(
        out.status.success(),
        "fmi crate runner failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(|l| {
            l.split_whitespace()
                .map(|w| f64::from_bits(u64::from_str_radix(w, 16).expect("16 hex digits")))
                .collect()
        })
        .collect()
}

/// u at every communication point through our importer.
fn run_ours(fmu: &Path, case: &Case) -> Vec<f64> {
    let fmu = Fmu::open(fmu).expect("our importer: open");
    let mut inst = fmu.instantiate("ours", true).expect("instantiate");
    let vr = |name: &str| inst.value_reference(name).expect(name);
    let (u, io) = (vr("u"), [vr("setpoint"), vr("measurement")]);
    let params: Vec<(u32, f64)> = REALS.iter().map(|&(n, v)| (vr(n), v)).collect();
    let method = vr("method");
    inst.setup_experiment(None, 0.0, None).expect("setup");
    for (r, v) in params {
        inst.set_real(&[r], &[v]).expect("param");
    }
    inst.set_integer(&[method], &[case.method]).expect("method");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut out = Vec::with_capacity(case.steps);
    for n in 0..case.steps {
        let t = n as f64 * case.h;
        inst.set_real(&io, &inputs(t)).expect("set inputs");
        let mut v = [0.0];
        inst.get_real(&[u], &mut v).expect("get u");
        out.push(v[0]);
        inst.do_step(t, case.h, true).expect("do step");
    }
    inst.terminate().expect("terminate");
    out
}

#[test]
fn fmi_crate_and_our_importer_compute_identical_u() {
    let runner = build_runner();
    let work = tempfile::tempdir().expect("tempdir");
    let fmu = fopid_tests::package_fmu(work.path()).expect("package FopidController.fmu");
    let cases = [
        Case {
            method: 1,
            h: 0.001,
            steps: 2000,
        },
        Case {
            method: 2,
            h: 0.001,
            steps: 2000,
        },
        Case {
            method: 3,
            h: 0.001,
            steps: 2000,
        },
        // 2.5 Ts per communication step: samples inside a step use the held inputs.
        Case {
            method: 1,
            h: 0.0025,
            steps: 800,
        },
    ];
    for case in &cases {
        let theirs = run_fmi_crate(&runner, &fmu, case);
        let ours = run_ours(&fmu, case);
        assert_eq!(theirs.len(), case.steps);
        let first = theirs
            .iter()
            .zip(&ours)
            .position(|(a, b)| a.to_bits() != b.to_bits());
        assert_eq!(
            first,
            None,
            "method {} h {}: fmi crate and our importer differ at step {:?}",
            case.method,
            case.h,
            first.map(|k| (k, theirs[k], ours[k]))
        );
        // Not a vacuous agreement: u starts at the P + D kick of the unit error (u(0) > Kp)
        // and varies.
        assert!(theirs[0] > 1.5, "u(0) = {}", theirs[0]);
        assert!(theirs.iter().all(|u| u.is_finite()));
        // Integral action: with e ≈ 1 − 0.3 sin(0.7 t) > 0 the I-term keeps u growing
        // after the derivative kick has decayed.
        let late = theirs.len() - 1;
        assert!(
            theirs[late] > theirs[late / 2],
            "u not growing: {} vs {}",
            theirs[late],
            theirs[late / 2]
        );
    }
}

/// The robot world's outputs read before each step of a drive with eq. 16–17 inputs.
const WORLD_OUTPUTS: [&str; 6] = ["x", "y", "theta", "v", "omega", "range_0"];

/// (u_v, u_phi) of the drive at step n: forward with a slow weave.
fn drive(n: usize) -> (f64, f64) {
    let t = n as f64 * 1e-3;
    (1.5, 0.4 * (0.9 * t).sin())
}

#[test]
fn fmi_crate_and_our_importer_step_the_robot_world_identically() {
    let runner = build_runner();
    let work = tempfile::tempdir().expect("tempdir");
    let library = package::locate_library(FmuBinary::RobotWorld).expect("RobotWorld library");
    let fmu = package::write_robot_world_fmu(
        work.path(),
        &library,
        &Scenario::load("square_obstacles").expect("built-in"),
    )
    .expect("package RobotWorld.fmu");
    let steps = 3000;
    let mut script = format!("fmu {}\n", fmu.display());
    for n in 0..steps {
        let (u_v, u_phi) = drive(n);
        script += &format!(
            "cycle 1e-3 u_v={u_v:e},u_phi={u_phi:e} {}\n",
            WORLD_OUTPUTS.join(",")
        );
    }
    let theirs = run_script(&runner, script);

    let fmu = Fmu::open(&fmu).expect("our importer: open");
    let mut inst = fmu.instantiate("ours", false).expect("instantiate");
    let vr = |name: &str| fmu.value_reference(name).expect(name);
    let outputs: Vec<u32> = WORLD_OUTPUTS.iter().map(|n| vr(n)).collect();
    let inputs = [vr("u_v"), vr("u_phi")];
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut ours = Vec::with_capacity(steps);
    for n in 0..steps {
        let (u_v, u_phi) = drive(n);
        inst.set_real(&inputs, &[u_v, u_phi]).expect("set inputs");
        let mut v = vec![0.0; outputs.len()];
        inst.get_real(&outputs, &mut v).expect("get outputs");
        ours.push(v);
        inst.do_step(n as f64 * 1e-3, 1e-3, true).expect("do step");
    }
    assert_eq!(theirs.len(), steps);
    let bits = |rows: &[Vec<f64>]| -> Vec<Vec<u64>> {
        rows.iter()
            .map(|r| r.iter().map(|x| x.to_bits()).collect())
            .collect()
    };
    assert!(
        bits(&theirs) == bits(&ours),
        "the fmi crate and our importer disagree on RobotWorld.fmu"
    );
    // The drive moved the robot (the comparison is not of two idle worlds).
    let last = &ours[steps - 1];
    assert!(last[0] > 1.0 && last[3] > 0.5, "{last:?}");
}

#[test]
fn fmi_crate_and_our_importer_step_the_navigator_identically() {
    let runner = build_runner();
    let work = tempfile::tempdir().expect("tempdir");
    let library = package::locate_library(FmuBinary::Navigator).expect("Navigator library");
    let scenario = Scenario::load("square_obstacles").expect("built-in");
    let rays = scenario.world_description().sensors.count;
    let fmu = package::write_navigator_fmu(work.path(), &library, &scenario)
        .expect("package Navigator.fmu");
    // A robot driving along y = 0.1 t with a wall seen at a shrinking range by every ray.
    let inputs = |n: usize| -> Vec<(String, f64)> {
        let t = n as f64 * 1e-3;
        let mut v = vec![
            ("x".to_string(), 0.2 * t),
            ("y".to_string(), 0.1 * t),
            ("theta".to_string(), 0.05 * t),
            ("v".to_string(), 0.22),
        ];
        v.extend((0..rays).map(|i| (format!("range_{i}"), 4.0 - 0.3 * t - 0.01 * i as f64)));
        v
    };
    let steps = 2000;
    let mut script = format!("fmu {}\n", fmu.display());
    for n in 0..steps {
        let pairs: Vec<String> = inputs(n)
            .iter()
            .map(|(k, x)| format!("{k}={x:e}"))
            .collect();
        script += &format!("cycle 1e-3 {} v_d,theta_d\n", pairs.join(","));
    }
    let theirs = run_script(&runner, script);

    let fmu = Fmu::open(&fmu).expect("our importer: open");
    let mut inst = fmu.instantiate("ours", false).expect("instantiate");
    let outputs = [
        fmu.value_reference("v_d").expect("v_d"),
        fmu.value_reference("theta_d").expect("theta_d"),
    ];
    inst.setup_experiment(None, 0.0, None).expect("setup");
    inst.enter_initialization_mode().expect("enter init");
    inst.exit_initialization_mode().expect("exit init");
    let mut ours = Vec::with_capacity(steps);
    for n in 0..steps {
        let (names, values): (Vec<String>, Vec<f64>) = inputs(n).into_iter().unzip();
        let vrs: Vec<u32> = names
            .iter()
            .map(|k| fmu.value_reference(k).expect("input"))
            .collect();
        inst.set_real(&vrs, &values).expect("set inputs");
        let mut v = vec![0.0; 2];
        inst.get_real(&outputs, &mut v).expect("get outputs");
        ours.push(v);
        inst.do_step(n as f64 * 1e-3, 1e-3, true).expect("do step");
    }
    let bits = |rows: &[Vec<f64>]| -> Vec<Vec<u64>> {
        rows.iter()
            .map(|r| r.iter().map(|x| x.to_bits()).collect())
            .collect()
    };
    assert_eq!(theirs.len(), steps);
    assert!(
        bits(&theirs) == bits(&ours),
        "the fmi crate and our importer disagree on Navigator.fmu"
    );
    // The wall coming closer made the navigator change the reference (not a pass-through).
    assert!(ours.iter().any(|r| r[0] != ours[0][0]), "{:?}", &ours[..3]);
}
