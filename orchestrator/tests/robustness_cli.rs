//! Bad-input matrix, CLI part (docs/robustness.md): scenario and gains files with
//! empty content, wrong types, NaN, negative times, unknown keys, obstacles over the start
//! pose; missing files; unwritable output directories; interrupted runs. Each case runs the
//! real `fopid` binary and checks: non-zero exit, an error naming what was wrong, no panic,
//! and no output file written (half-way or not).
mod common;
use common::fopid;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Duration;

/// Runs `fopid args`, expects failure with every needle in stderr, no panic, nothing in `out`.
fn expect_error(args: &[&str], needles: &[&str], out: &Path) {
    let o = fopid(args);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success(), "{args:?} should fail; stderr:\n{e}");
    for n in needles {
        assert!(e.contains(n), "{args:?}: error lacks {n:?}:\n{e}");
    }
    assert!(!e.contains("panicked"), "{args:?} panicked:\n{e}");
    let written: Vec<_> = std::fs::read_dir(out)
        .map(|d| d.filter_map(Result::ok).map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(
        written.is_empty(),
        "{args:?} wrote {written:?} into {}",
        out.display()
    );
}

fn builtin(name: &str) -> String {
    let o = fopid(&["scenarios", "--show", name]);
    assert!(o.status.success());
    String::from_utf8(o.stdout).unwrap()
}

struct Files {
    dir: tempfile::TempDir,
}

impl Files {
    fn new() -> Self {
        Files {
            dir: tempfile::tempdir().unwrap(),
        }
    }
    fn write(&self, name: &str, text: &str) -> String {
        let p = self.dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p.to_str().unwrap().to_string()
    }
    fn out(&self, name: &str) -> PathBuf {
        self.dir.path().join(name)
    }
}

/// Replace `from` (which must occur) by `to`.
fn edit(text: &str, from: &str, to: &str) -> String {
    assert!(text.contains(from), "{from:?} not in the built-in scenario");
    text.replacen(from, to, 1)
}

#[test]
fn bad_scenario_files_are_named_errors_and_write_nothing() {
    let f = Files::new();
    let out = f.out("out");
    let out_s = out.to_str().unwrap();
    let circular = builtin("circular");
    let boxed = builtin("box_on_path");
    let cases: Vec<(&str, String, Vec<&str>)> = vec![
        (
            "empty.toml",
            String::new(),
            vec!["empty.toml", "missing field `name`"],
        ),
        (
            "blank.toml",
            "\n# only a comment\n".into(),
            vec!["blank.toml", "missing field"],
        ),
        (
            "nan_duration.toml",
            edit(&circular, "duration = 60.0", "duration = nan"),
            vec!["duration = NaN"],
        ),
        (
            "neg_duration.toml",
            edit(&circular, "duration = 60.0", "duration = -5.0"),
            vec!["duration = -5"],
        ),
        (
            "inf_duration.toml",
            edit(&circular, "duration = 60.0", "duration = inf"),
            vec!["duration"],
        ),
        (
            "neg_step.toml",
            edit(
                &circular,
                "communication_step = 0.001",
                "communication_step = -0.001",
            ),
            vec!["communication_step = -0.001"],
        ),
        (
            "zero_step.toml",
            edit(
                &circular,
                "communication_step = 0.001",
                "communication_step = 0.0",
            ),
            vec!["communication_step = 0"],
        ),
        (
            "type.toml",
            edit(&circular, "duration = 60.0", "duration = \"long\""),
            vec!["line 4", "invalid type: string \"long\", expected f64"],
        ),
        (
            "int_for_bool.toml",
            edit(&circular, "wrap_error = true", "wrap_error = 3"),
            vec!["wrap_error"],
        ),
        (
            "nan_gain.toml",
            edit(&circular, "Kp = 28.3", "Kp = nan"),
            vec!["[velocity] Kp = NaN"],
        ),
        (
            "bad_order.toml",
            edit(&circular, "lambda = 0.58", "lambda = 2.5"),
            vec!["lambda", "2.5"],
        ),
        (
            "unknown_reference.toml",
            edit(&circular, "[reference.circular]", "[reference.spiral]"),
            vec!["spiral"],
        ),
        (
            "unknown_arena_key.toml",
            edit(&boxed, "[world.arena]", "[world.arena]\nfoo = 3"),
            vec!["unknown field `foo`", "x_min"],
        ),
        (
            "unknown_shape.toml",
            edit(&boxed, "shape = \"box\"", "shape = \"blob\""),
            vec!["blob"],
        ),
        (
            "overlap.toml",
            edit(&boxed, "center = [4.0, 0.0]", "center = [0.0, 0.0]"),
            vec!["start pose overlaps box"],
        ),
        (
            "nan_obstacle.toml",
            edit(&boxed, "center = [4.0, 0.0]", "center = [nan, 0.0]"),
            vec!["box"],
        ),
        (
            "neg_extent.toml",
            edit(
                &boxed,
                "half_extents = [0.4, 0.6]",
                "half_extents = [-0.4, 0.6]",
            ),
            vec!["box"],
        ),
        (
            "nan_start.toml",
            format!("{circular}\n[initial]\ntheta = nan\n"),
            vec!["theta = NaN"],
        ),
        (
            "not_toml.toml",
            "\u{0}\u{1}binary garbage = = [".into(),
            vec!["not_toml.toml", "invalid TOML"],
        ),
    ];
    for (name, text, needles) in &cases {
        let path = f.write(name, text);
        expect_error(
            &[
                "simulate",
                "--scenario",
                &path,
                "--in-process",
                "--out",
                out_s,
            ],
            needles,
            &out,
        );
    }
    // The same files through `fopid tune` are refused before any evaluation.
    let path = f.write(
        "neg_duration2.toml",
        &edit(&circular, "duration = 60.0", "duration = -1.0"),
    );
    expect_error(
        &["tune", "--scenario", &path, "--out", out_s],
        &["duration = -1"],
        &out,
    );
}

#[test]
fn bad_gains_files_are_named_errors_and_write_nothing() {
    let f = Files::new();
    let out = f.out("out");
    let out_s = out.to_str().unwrap();
    let cases: Vec<(&str, &str, Vec<&str>)> = vec![
        ("nan.toml", "[velocity]\nKp = nan\n", vec!["nan.toml", "Kp"]),
        (
            "neg_ts.toml",
            "[azimuth]\nTs = -0.001\n",
            vec!["neg_ts.toml", "Ts"],
        ),
        (
            "method.toml",
            "[velocity]\nmethod = 9\n",
            vec!["method", "9"],
        ),
        (
            "type.toml",
            "[velocity]\nmethod = \"fast\"\n",
            vec!["type.toml", "method"],
        ),
        (
            "not_a_table.toml",
            "velocity = 3\n",
            vec!["not_a_table.toml", "velocity"],
        ),
    ];
    for (name, text, needles) in &cases {
        let path = f.write(name, text);
        expect_error(
            &[
                "simulate",
                "--scenario",
                "circular",
                "--gains",
                &path,
                "--in-process",
                "--out",
                out_s,
            ],
            needles,
            &out,
        );
    }
}

#[test]
fn missing_files_and_unwritable_outputs_are_named() {
    let f = Files::new();
    let out = f.out("out");
    let out_s = out.to_str().unwrap();
    let missing = f.out("no such dir").join("nope.toml");
    let missing_s = missing.to_str().unwrap();
    expect_error(
        &[
            "simulate",
            "--scenario",
            missing_s,
            "--in-process",
            "--out",
            out_s,
        ],
        &["nope.toml"],
        &out,
    );
    expect_error(
        &["tune", "--scenario", missing_s, "--out", out_s],
        &["nope.toml"],
        &out,
    );
    expect_error(
        &[
            "simulate",
            "--scenario",
            "circular",
            "--fmu",
            missing_s,
            "--out",
            out_s,
        ],
        &["nope.toml"],
        &out,
    );
    expect_error(
        &["fmu", "--library", missing_s, "--out", out_s],
        &["nope.toml"],
        &out,
    );

    // An output "directory" below a regular file cannot be created (root can write anywhere,
    // so permissions would not stop this test; a file in the way does).
    let file = f.write("a file", "x");
    let below = Path::new(&file).join("sub");
    let below_s = below.to_str().unwrap();
    let o = fopid(&[
        "simulate",
        "--scenario",
        "circular",
        "--in-process",
        "--out",
        below_s,
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(
        !o.status.success() && e.contains("output directory") && e.contains("a file/sub"),
        "{e}"
    );
    assert!(!e.contains("panicked"), "{e}");
    let o = fopid(&["fmu", "--out", below_s]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("a file/sub"), "{e}");
    assert!(!e.contains("panicked"), "{e}");
    // The output path is an existing regular file.
    let o = fopid(&[
        "simulate",
        "--scenario",
        "circular",
        "--in-process",
        "--out",
        &file,
    ]);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("a file"), "{e}");
    assert_eq!(
        std::fs::read_to_string(&file).unwrap(),
        "x",
        "the file in the way was overwritten"
    );
}

/// A run killed half-way (SIGTERM, SIGKILL) never leaves `trajectory.csv` or `summary.json`:
/// both are written to temporary files and renamed only when complete. The OS gives a
/// SIGKILLed process no chance to delete its temporary file (`.tmp*`), so one may remain; it
/// never carries a result's name, and a rerun into the same directory succeeds.
#[test]
fn interrupted_simulate_leaves_no_result_file() {
    let f = Files::new();
    for signal in ["TERM", "KILL"] {
        let out = f.out(&format!("out-{signal}"));
        let mut child = Command::new(env!("CARGO_BIN_EXE_fopid"))
            .args([
                "simulate",
                "--scenario",
                "square_obstacles",
                "--in-process",
                "--out",
            ])
            .arg(&out)
            .stdout(Stdio::null())
            .stderr(Stdio::null())
            .spawn()
            .unwrap();
        // Wait until the run is writing (its temporary CSV exists), then interrupt it.
        let mut writing = false;
        for _ in 0..400 {
            std::thread::sleep(Duration::from_millis(5));
            writing = std::fs::read_dir(&out)
                .map(|d| d.count() > 0)
                .unwrap_or(false);
            if writing {
                break;
            }
        }
        assert!(writing, "the run never started writing");
        std::thread::sleep(Duration::from_millis(100));
        let killed = Command::new("kill")
            .arg(format!("-{signal}"))
            .arg(child.id().to_string())
            .status()
            .unwrap();
        assert!(killed.success());
        let status = child.wait().unwrap();
        assert!(
            !status.success(),
            "SIG{signal}: the run finished before the signal; lengthen it"
        );
        assert!(
            !out.join("trajectory.csv").exists() && !out.join("summary.json").exists(),
            "SIG{signal}"
        );
        for e in std::fs::read_dir(&out).unwrap() {
            let name = e.unwrap().file_name().to_string_lossy().into_owned();
            assert!(name.starts_with(".tmp"), "SIG{signal} left {name}");
        }
        // A rerun into the same directory completes and writes both files.
        let o = fopid(&[
            "simulate",
            "--scenario",
            "circular",
            "--in-process",
            "--out",
            out.to_str().unwrap(),
        ]);
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        assert!(out.join("trajectory.csv").exists() && out.join("summary.json").exists());
    }
}
