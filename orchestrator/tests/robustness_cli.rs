//! Bad-input matrix, CLI part (docs/robustness.md): scenario and gains files with
//! empty content, wrong types, NaN, negative times, unknown keys, obstacles over the start
//! pose; missing files; unwritable output directories; interrupted and resumed runs, and
//! tunings that cannot write their files (docs/robustness.md, "Faults"). Each case runs the
//! real `fopid` binary and checks: non-zero exit, an error naming what was wrong, no panic,
//! and no output file written (half-way or not).
use crate::common::{fails_naming, fopid, simulate_args, simulate_ok, spawn_quiet, write_file};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

/// Runs `fopid args`, expects failure with every needle in stderr, no panic, nothing in `out`.
fn expect_error(args: &[&str], needles: &[&str], out: &Path) {
    fails_naming(args, needles);
    let written: Vec<_> = std::fs::read_dir(out)
        .map(|d| d.filter_map(Result::ok).map(|e| e.file_name()).collect())
        .unwrap_or_default();
    assert!(
        written.is_empty(),
        "{args:?} wrote {written:?} into {}",
        out.display()
    );
}

/// `fopid simulate --scenario SCENARIO EXTRA… --in-process --out OUT` fails as
/// `expect_error` says.
fn simulate_fails(scenario: &str, extra: &[&str], needles: &[&str], out: &Path) {
    let mut extra = extra.to_vec();
    extra.push("--in-process");
    expect_error(&simulate_args(scenario, &extra, out), needles, out);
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
        write_file(self.dir.path(), name, text)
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
    // Whole files: (name, text, what the error must name).
    #[rustfmt::skip]
    let whole: [(&str, String, &[&str]); 3] = [
        ("empty.toml", String::new(), &["empty.toml", "missing field `name`"]),
        ("blank.toml", "\n# only a comment\n".into(), &["blank.toml", "missing field"]),
        ("not_toml.toml", "\u{0}\u{1}binary garbage = = [".into(), &["not_toml.toml", "invalid TOML"]),
    ];
    // One edit of a built-in: (name, the built-in, replaced, replacement, what the error must
    // name).
    #[rustfmt::skip]
    let edits: [(&str, &str, &str, &str, &[&str]); 15] = [
        ("nan_duration.toml", &circular, "duration = 60.0", "duration = nan", &["duration = NaN"]),
        ("neg_duration.toml", &circular, "duration = 60.0", "duration = -5.0", &["duration = -5"]),
        ("inf_duration.toml", &circular, "duration = 60.0", "duration = inf", &["duration"]),
        ("neg_step.toml", &circular, "communication_step = 0.001", "communication_step = -0.001",
            &["communication_step = -0.001"]),
        ("zero_step.toml", &circular, "communication_step = 0.001", "communication_step = 0.0",
            &["communication_step = 0"]),
        ("type.toml", &circular, "duration = 60.0", "duration = \"long\"",
            &["line 4", "invalid type: string \"long\", expected f64"]),
        ("int_for_bool.toml", &circular, "wrap_error = true", "wrap_error = 3", &["wrap_error"]),
        ("nan_gain.toml", &circular, "Kp = 28.3", "Kp = nan", &["[velocity] Kp = NaN"]),
        ("bad_order.toml", &circular, "lambda = 0.58", "lambda = 2.5", &["lambda", "2.5"]),
        ("unknown_reference.toml", &circular, "[reference.circular]", "[reference.spiral]",
            &["spiral"]),
        ("unknown_arena_key.toml", &boxed, "[world.arena]", "[world.arena]\nfoo = 3",
            &["unknown field `foo`", "x_min"]),
        ("unknown_shape.toml", &boxed, "shape = \"box\"", "shape = \"blob\"", &["blob"]),
        ("overlap.toml", &boxed, "center = [4.0, 0.0]", "center = [0.0, 0.0]",
            &["start pose overlaps box"]),
        ("nan_obstacle.toml", &boxed, "center = [4.0, 0.0]", "center = [nan, 0.0]", &["box"]),
        ("neg_extent.toml", &boxed, "half_extents = [0.4, 0.6]", "half_extents = [-0.4, 0.6]",
            &["box"]),
    ];
    let edited = edits
        .iter()
        .map(|&(name, base, from, to, needles)| (name, edit(base, from, to), needles));
    let appended = (
        "nan_start.toml",
        format!("{circular}\n[initial]\ntheta = nan\n"),
        &["theta = NaN"][..],
    );
    for (name, text, needles) in whole.into_iter().chain(edited).chain([appended]) {
        simulate_fails(&f.write(name, &text), &[], needles, &out);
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
    #[rustfmt::skip]
    let cases: [(&str, &str, &[&str]); 5] = [
        ("nan.toml", "[velocity]\nKp = nan\n", &["nan.toml", "Kp"]),
        ("neg_ts.toml", "[azimuth]\nTs = -0.001\n", &["neg_ts.toml", "Ts"]),
        ("method.toml", "[velocity]\nmethod = 9\n", &["method", "9"]),
        ("type.toml", "[velocity]\nmethod = \"fast\"\n", &["type.toml", "method"]),
        ("not_a_table.toml", "velocity = 3\n", &["not_a_table.toml", "velocity"]),
    ];
    for (name, text, needles) in cases {
        simulate_fails(
            "circular",
            &["--gains", &f.write(name, text)],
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
    simulate_fails(missing_s, &[], &["nope.toml"], &out);
    let fmu_args = simulate_args("circular", &["--fmu", missing_s], &out);
    for args in [
        &["tune", "--scenario", missing_s, "--out", out_s][..],
        &fmu_args,
        &["fmu", "--library", missing_s, "--out", out_s],
    ] {
        expect_error(args, &["nope.toml"], &out);
    }

    // An output "directory" below a regular file cannot be created (root can write anywhere,
    // so permissions would not stop this test; a file in the way does).
    let file = f.write("a file", "x");
    let below = Path::new(&file).join("sub");
    let in_process = ["--in-process"];
    fails_naming(
        &simulate_args("circular", &in_process, &below),
        &["output directory", "a file/sub"],
    );
    fails_naming(&["fmu", "--out", below.to_str().unwrap()], &["a file/sub"]);
    // The output path is an existing regular file.
    fails_naming(
        &simulate_args("circular", &in_process, Path::new(&file)),
        &["a file"],
    );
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
        let mut child = spawn_quiet(&simulate_args("square_obstacles", &["--in-process"], &out));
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
        simulate_ok("circular", &["--in-process"], &out);
        assert!(out.join("trajectory.csv").exists() && out.join("summary.json").exists());
    }
}

/// The keys of a result JSON that hold wall-clock figures or record a resume itself (where it
/// started, the work of the last invocation alone): all that may differ between a resumed run
/// and an uninterrupted one.
fn without_timing(mut v: serde_json::Value) -> serde_json::Value {
    match &mut v {
        serde_json::Value::Object(map) => {
            map.retain(|k, _| {
                !matches!(
                    k.as_str(),
                    "wall_seconds" | "evaluations_per_second" | "resumed_from_iteration"
                ) && !k.ends_with("_this_invocation")
            });
            for x in map.values_mut() {
                *x = without_timing(x.take());
            }
        }
        serde_json::Value::Array(items) => {
            for x in items.iter_mut() {
                *x = without_timing(x.take());
            }
        }
        _ => {}
    }
    v
}

/// Every file under `dir` (relative path → bytes) but the `.tmp*` temporaries a SIGKILLed
/// writer leaves.
fn result_files(dir: &Path) -> std::collections::BTreeMap<PathBuf, Vec<u8>> {
    let mut found = std::collections::BTreeMap::new();
    let mut todo = vec![dir.to_owned()];
    while let Some(d) = todo.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let path = e.unwrap().path();
            if path.is_dir() {
                todo.push(path);
            } else if !path
                .file_name()
                .unwrap()
                .to_string_lossy()
                .starts_with(".tmp")
            {
                let rel = path.strip_prefix(dir).unwrap().to_owned();
                found.insert(rel, std::fs::read(&path).unwrap());
            }
        }
    }
    found
}

/// The arguments of `fopid reproduce` for one seed of the paper plant on the linear scenario,
/// one thread, `particles` particles for `iterations` iterations, into `out`.
fn reproduce_args<'a>(particles: &'a str, iterations: &'a str, out: &'a str) -> Vec<&'a str> {
    vec![
        "reproduce",
        "--seeds",
        "1",
        "--plants",
        "paper",
        "--scenarios",
        "linear",
        "--particles",
        particles,
        "--iterations",
        iterations,
        "--threads",
        "1",
        "--out",
        out,
    ]
}

/// `fopid reproduce` SIGKILLed in its first tuning (after that tuning's checkpoint of
/// iteration 2), then rerun into the same directory: it resumes that tuning from the
/// checkpoint and ends with the files of an uninterrupted reproduction into a fresh directory,
/// byte for byte, JSON files value for value but for their timing keys. Both run with the
/// relative `--out out` from their own working directory, so the paths written into the
/// results are the same.
#[test]
fn reproduce_killed_in_a_tuning_resumes_to_the_uninterrupted_files() {
    let args = reproduce_args("6", "5", "out");
    let quiet = |cwd: &Path| {
        let mut c = crate::common::fopid_command(&args);
        c.current_dir(cwd)
            .stdout(std::process::Stdio::null())
            .stderr(std::process::Stdio::null());
        c
    };
    let f = Files::new();
    let (fresh, killed) = (f.out("fresh"), f.out("killed"));
    std::fs::create_dir_all(&fresh).unwrap();
    std::fs::create_dir_all(&killed).unwrap();
    // The uninterrupted run, alongside (one thread each).
    let mut reference = quiet(&fresh).spawn().unwrap();
    let mut child = quiet(&killed).spawn().unwrap();
    let first = killed.join("out/runs/paper/linear/fopid/seed0");
    crate::common::kill_at_checkpoint(&mut child, &first.join("checkpoint.json"), 2);
    assert!(
        !first.join("summary.json").exists(),
        "killed after its first tuning had finished"
    );
    assert!(reference.wait().unwrap().success());
    let rerun = quiet(&killed).output().unwrap();
    assert!(rerun.status.success(), "{}", crate::common::stderr(&rerun));

    let summary = crate::common::json(&first.join("summary.json"));
    assert!(
        summary["resumed_from_iteration"].as_u64().unwrap() >= 2,
        "{summary}"
    );
    let (want, got) = (
        result_files(&fresh.join("out")),
        result_files(&killed.join("out")),
    );
    assert_eq!(
        want.keys().collect::<Vec<_>>(),
        got.keys().collect::<Vec<_>>()
    );
    for (rel, bytes) in &want {
        if rel.extension().is_some_and(|e| e == "json") {
            let parse = |b: &[u8]| without_timing(serde_json::from_slice(b).unwrap());
            assert_eq!(parse(&got[rel]), parse(bytes), "{}", rel.display());
        } else {
            assert!(got[rel] == *bytes, "{} differs", rel.display());
        }
    }
}

/// A tuning of `fopid reproduce` that cannot write its files (here a directory in the place of
/// its `convergence.csv`; on a full disk, "No space left on device") makes the command fail
/// naming the file, after the report of the finished runs, with no temporary file left; once
/// the obstacle is gone, the same command finishes the run.
#[test]
fn reproduce_fails_when_a_tuning_cannot_write_and_a_rerun_finishes_it() {
    let f = Files::new();
    let out = f.out("repro");
    let run = out.join("runs/paper/linear/fopid/seed0");
    std::fs::create_dir_all(run.join("convergence.csv")).unwrap();
    let args = reproduce_args("8", "3", out.to_str().unwrap());
    fails_naming(
        &args,
        &[
            "seed0/convergence.csv: Is a directory",
            "1 tuning(s) could not write their files",
        ],
    );
    assert!(out.join("reproduction.md").is_file(), "no report written");
    assert!(!run.join("summary.json").exists());
    let left: Vec<_> = std::fs::read_dir(&run)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .filter(|n| n.to_string_lossy().starts_with(".tmp"))
        .collect();
    assert!(left.is_empty(), "temporary files left: {left:?}");
    std::fs::remove_dir(run.join("convergence.csv")).unwrap();
    let o = fopid(&args);
    assert!(o.status.success(), "{}", crate::common::stderr(&o));
    assert!(run.join("summary.json").is_file());
}
