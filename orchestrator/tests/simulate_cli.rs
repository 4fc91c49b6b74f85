//! `fopid simulate` and `fopid scenarios` end to end (the real binary).
use crate::common;
use crate::common::{
    assert_keys_present, fails_naming, fopid, fopid_ok, simulate_args, simulate_ok, stderr,
    temp_file, write_file,
};
use fopid_robot::scenario::OBSTACLE_BUILTINS;
use std::path::Path;

/// A CSV's header and rows, read by the library's reader.
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    fopid_cosim::plot::numeric_rows(&text, &path.display().to_string()).unwrap()
}

fn summary(dir: &Path) -> serde_json::Value {
    common::json(&dir.join("summary.json"))
}

#[test]
fn simulate_writes_trajectory_and_summary_and_the_fmu_path_equals_in_process() {
    let tmp = tempfile::tempdir().unwrap();
    let (a, b) = (tmp.path().join("fmu"), tmp.path().join("in process"));
    simulate_ok("linear", &["--output-interval", "0.1"], &a);
    assert!(
        a.join("FopidController.fmu").is_file(),
        "our FMU is packaged into --out"
    );
    simulate_ok("linear", &["--in-process", "--output-interval", "0.1"], &b);
    let (header, rows) = read_csv(&a.join("trajectory.csv"));
    for col in [
        "time",
        "x",
        "y",
        "theta",
        "v",
        "v_ref",
        "theta_ref",
        "u_r",
        "u_l",
        "x_ref",
        "y_ref",
        "e_v",
        "e_theta",
    ] {
        assert!(
            header.iter().any(|h| h == col),
            "column {col} missing: {header:?}"
        );
    }
    // 40 s at one row per 0.1 s: rows at 0, 0.1, …, 40.
    assert_eq!(rows.len(), 401);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    assert!((rows[400][col("time")] - 40.0).abs() < 1e-12);
    for r in &rows {
        // eq. 16–17 hold in every row.
        let (u_r, u_l) = (r[col("u_r")], r[col("u_l")]);
        assert!((u_r + u_l - 2.0 * r[col("u_v")]).abs() < 1e-9 * (1.0 + u_r.abs()));
        assert!((r[col("v_ref")] - 0.25).abs() < 1e-15);
    }
    // The .so path and the in-process path give the same file, byte for byte.
    assert_eq!(
        std::fs::read(a.join("trajectory.csv")).unwrap(),
        std::fs::read(b.join("trajectory.csv")).unwrap()
    );
    let (sa, sb) = (summary(&a), summary(&b));
    #[rustfmt::skip]
    let keys = [
        "ise_v", "ise_theta", "final_position_error", "max_abs_u", "steps", "wall_seconds",
        "diverged",
    ];
    assert_keys_present(&sa, "summary.json", &keys);
    assert_eq!(sa["steps"], 40000);
    assert_eq!(sa["diverged"], false);
    assert_eq!(sa["ise_v"], sb["ise_v"]);
    assert_eq!(sa["ise_theta"], sb["ise_theta"]);
    assert!(sa["controllers"].as_str().unwrap().starts_with("fmu:"));
    assert_eq!(sb["controllers"], "in-process");
    // Nothing but the outputs (the FMU, the scenario as run) is left in --out: the temp files
    // were renamed.
    let mut names: Vec<_> = std::fs::read_dir(&a)
        .unwrap()
        .map(|e| e.unwrap().file_name().into_string().unwrap())
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "FopidController.fmu",
            "replay.html",
            "scenario.toml",
            "summary.json",
            "trajectory.csv"
        ]
    );
}

#[test]
fn a_given_fmu_is_used() {
    let tmp = tempfile::tempdir().unwrap();
    let fmu = fopid_ssp::package::package_fmu(tmp.path()).unwrap();
    let out = tmp.path().join("out");
    let fmu_s = fmu.to_str().unwrap();
    simulate_ok("square", &["--fmu", fmu_s, "--output-interval", "1"], &out);
    let s = summary(&out);
    assert_eq!(s["controllers"], format!("fmu:{}", fmu.display()));
    assert!(
        !out.join("FopidController.fmu").exists(),
        "--fmu: nothing packaged"
    );
    // Path planning: stopped at the last corner (0, 0).
    assert!(s["final_position_error"].as_f64().unwrap() < 0.03, "{s}");
}

#[test]
fn table2_gains_diverge_and_the_summary_says_when_and_why() {
    let (tmp, gains) = temp_file(
        "table2.toml",
        "[velocity]\nKp = 5789.0\nKi = 150.0\nlambda = 0.87\nKd = 56.0\nmu = 0.9\n\
         [azimuth]\nKp = 322.3\nKi = 583.0\nlambda = 1.135\nKd = 0.0001\nmu = 0.8\n",
    );
    let out = tmp.path().join("out");
    let o = simulate_ok("circular", &["--in-process", "--gains", &gains], &out);
    assert!(stderr(&o).contains("DIVERGED"), "{}", stderr(&o));
    let s = summary(&out);
    assert_eq!(s["diverged"], true);
    assert!(s["reason"].as_str().unwrap().contains("max_speed"), "{s}");
    assert!(s["stop_time"].as_f64().unwrap() <= 0.01, "{s}");
    assert_eq!(s["velocity"]["Kp"], 5789.0);
    assert_eq!(s["azimuth"]["lambda"], 1.135);
}

/// `simulate --scenario FILE` writes the scenario as run into DIR/scenario.toml, and
/// `plot --dir DIR` then draws the run without being told the scenario.
#[test]
fn a_scenario_file_run_is_self_describing_and_plots() {
    let (tmp, file) = temp_file(
        "mine.toml",
        "name = \"mine\"\nduration = 2.0\n[reference.circular]\nv_d = 0.25\nm = -60.0\n\
         [velocity]\nKp = 28.3\n[azimuth]\nKp = 13.2\n",
    );
    let gains = write_file(tmp.path(), "g.toml", "[velocity]\nKi = 3.5\n");
    let out = tmp.path().join("out");
    simulate_ok(&file, &["--gains", &gains, "--in-process"], &out);
    // The written scenario is the one that ran: the gains file is laid over it.
    let written = std::fs::read_to_string(out.join("scenario.toml")).unwrap();
    let back: toml::Table = toml::from_str(&written).unwrap();
    assert_eq!(back["name"].as_str(), Some("mine"));
    assert_eq!(back["velocity"]["Kp"].as_float(), Some(28.3));
    assert_eq!(back["velocity"]["Ki"].as_float(), Some(3.5));
    // Run again from the written file: the same trajectory, bit for bit.
    let again = tmp.path().join("again");
    let written = out.join("scenario.toml");
    simulate_ok(written.to_str().unwrap(), &["--in-process"], &again);
    assert_eq!(
        std::fs::read(out.join("trajectory.csv")).unwrap(),
        std::fs::read(again.join("trajectory.csv")).unwrap()
    );
    fopid_ok(&["plot", "--dir", out.to_str().unwrap()]);
    for svg in ["xy.svg", "errors.svg", "torques.svg"] {
        let text = std::fs::read_to_string(out.join(svg)).unwrap();
        assert!(text.starts_with("<svg"), "{svg}");
    }
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain = tmp.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        for f in ["trajectory.csv", "summary.json", "scenario.toml", "xy.svg"] {
            assert_eq!(mode(&out.join(f)), mode(&plain), "mode of {f}");
        }
    }
}

/// `fopid simulate --scenario SCENARIO EXTRA… --out OUT` fails naming every needle, without a
/// panic, and writes no result.
fn simulate_fails(scenario: &str, extra: &[&str], needles: &[&str], out: &Path) {
    let args = simulate_args(scenario, extra, out);
    fails_naming(&args, needles);
    assert!(
        !out.join("trajectory.csv").exists() && !out.join("summary.json").exists(),
        "{args:?} wrote a result"
    );
}

#[test]
fn bad_scenarios_and_gains_files_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let in_process = ["--in-process"];
    let circular = fopid_ok(&["scenarios", "--show", "circular"]);
    let text = String::from_utf8(circular.stdout).unwrap();
    let write = |name: &str, content: &str| write_file(tmp.path(), name, content);
    // Unknown key inside the reference table, unknown top-level key: named, with its line.
    for (name, after, key) in [
        ("bad1.toml", "m = -60.0", "radius = 3.0"),
        ("bad2.toml", "duration = 60.0", "foo = 1"),
    ] {
        let bad = text.replace(after, &format!("{after}\n{key}"));
        let unknown = key.split(' ').next().unwrap();
        let line = bad.lines().position(|l| l.starts_with(unknown)).unwrap() + 1;
        let f = write(name, &bad);
        simulate_fails(&f, &in_process, &[unknown, &format!("line {line}")], &out);
    }
    // A scenario that is not a whole number of steps.
    let f = write(
        "bad3.toml",
        &text.replace("duration = 60.0", "duration = 60.0005"),
    );
    simulate_fails(
        &f,
        &in_process,
        &["duration = 60.0005", "whole number"],
        &out,
    );
    // Unknown built-in name: the list of built-ins.
    let list = "circular, linear, sinusoidal, bending, square";
    simulate_fails("circle", &in_process, &["circle", list], &out);
    // Gains files: unknown key (with line), out-of-range value, wrong types (naming the file,
    // the key path, the line and column of the value), unknown table; then a missing file.
    #[rustfmt::skip]
    let cases: [(&str, &str, &[&str]); 5] = [
        ("g1.toml", "[velocity]\nKp = 1.0\nKq = 2.0\n", &["Kq", "line 3", "g1.toml"]),
        ("g2.toml", "[azimuth]\nlambda = 2.5\n", &["[azimuth]", "lambda = 2.5"]),
        ("g5.toml", "[velocity]\nKp = 2.0\n\n[azimuth]\nKp = \"a\"\n",
            &["g5.toml", "line 5, column 6", "key `azimuth.Kp`", "expected f64"]),
        ("g3.toml", "[velocity]\nKp = \"fast\"\n", &["Kp", "line 2"]),
        ("g4.toml", "[steering]\nKp = 1.0\n", &["steering", "line 1"]),
    ];
    let missing = tmp.path().join("nope.toml");
    let missing = missing.to_str().unwrap();
    let gains_files = cases
        .into_iter()
        .map(|(name, text, needles)| (write(name, text), needles))
        .chain([(missing.to_owned(), &["nope.toml"][..])]);
    for (g, needles) in gains_files {
        simulate_fails("circular", &["--gains", &g, "--in-process"], needles, &out);
    }
    // A duration past the step limit says so (1e12 s at h = 1 ms is 1e15 steps).
    let long = write(
        "long.toml",
        "name = \"long\"\nduration = 1e12\n[reference.circular]\nv_d = 0.25\nm = -60.0\n",
    );
    let limit = ["1e15 communication steps", "past the limit of 1e9 steps"];
    simulate_fails(&long, &in_process, &limit, &out);
    // An output interval that is not a multiple of h.
    let interval = ["--in-process", "--output-interval", "0.0015"];
    simulate_fails("circular", &interval, &["--output-interval 0.0015"], &out);
    // A missing FMU.
    let fmu = ["--fmu", "/nonexistent.fmu"];
    simulate_fails("circular", &fmu, &["/nonexistent.fmu"], &out);
}

#[test]
fn scenarios_lists_the_five_and_show_round_trips() {
    let o = fopid(&["scenarios"]);
    assert!(o.status.success());
    let list = String::from_utf8(o.stdout).unwrap();
    let names: Vec<&str> = list
        .lines()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    // The paper's five (§7), then the obstacle scenarios (paper §3C) in the library's order.
    assert_eq!(
        names[..5],
        ["circular", "linear", "sinusoidal", "bending", "square"]
    );
    let obstacles: Vec<&str> = OBSTACLE_BUILTINS.iter().map(|b| b.name).collect();
    assert_eq!(names[5..], obstacles);
    // Each scenario file of orchestrator/scenarios is listed, once.
    let mut files: Vec<String> =
        std::fs::read_dir(Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios"))
            .unwrap()
            .filter_map(|e| {
                let name = e.unwrap().file_name().into_string().unwrap();
                name.strip_suffix(".toml").map(str::to_string)
            })
            .collect();
    files.sort();
    let mut listed = names.clone();
    listed.sort();
    assert_eq!(listed, files);
    // `--show` prints a scenario file that simulates like the built-in.
    let tmp = tempfile::tempdir().unwrap();
    let o = fopid(&["scenarios", "--show", "bending"]);
    let file = write_file(tmp.path(), "bending.toml", &o.stdout);
    let run = |scenario: &str, out: &Path| {
        simulate_ok(scenario, &["--in-process", "--output-interval", "0.5"], out);
        std::fs::read(out.join("trajectory.csv")).unwrap()
    };
    assert_eq!(
        run("bending", &tmp.path().join("a")),
        run(&file, &tmp.path().join("b"))
    );
    let o = fopid(&["scenarios", "--show", "nope"]);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("circular, linear"), "{}", stderr(&o));
}

/// The default output interval is 10 ms (a tenth of the 1 ms steps), the ISE still sums every
/// step: the summary equals the every-step run's, and the rows are every tenth row of it.
/// `--format arrow` writes `trajectory.arrow` instead (the CSV is removed), with the same
/// numbers, and `fopid plot` draws from it.
#[test]
fn default_interval_is_10_ms_and_arrow_holds_the_same_rows() {
    let tmp = tempfile::tempdir().unwrap();
    let (every, default, arrow) = (
        tmp.path().join("every"),
        tmp.path().join("default"),
        tmp.path().join("arrow"),
    );
    simulate_ok(
        "sinusoidal",
        &["--in-process", "--output-interval", "0.001"],
        &every,
    );
    simulate_ok("sinusoidal", &["--in-process"], &default);
    let (header, all) = read_csv(&every.join("trajectory.csv"));
    let (header_d, rows) = read_csv(&default.join("trajectory.csv"));
    assert_eq!(header, header_d);
    let steps = summary(&every)["steps"].as_u64().unwrap() as usize;
    assert_eq!(all.len(), steps + 1, "every step and the final time");
    assert_eq!(rows.len(), steps / 10 + 1);
    for (k, r) in rows.iter().enumerate() {
        assert_eq!(r, &all[10 * k], "row {k} is step {}", 10 * k);
    }
    for key in ["ise_v", "ise_theta", "ise", "final_position_error"] {
        assert_eq!(summary(&every)[key], summary(&default)[key], "{key}");
    }
    // The same run into a directory holding a CSV: the Arrow file replaces it.
    std::fs::create_dir_all(&arrow).unwrap();
    std::fs::write(arrow.join("trajectory.csv"), "stale\n").unwrap();
    simulate_ok("sinusoidal", &["--in-process", "--format", "arrow"], &arrow);
    assert!(
        !arrow.join("trajectory.csv").exists(),
        "the stale CSV is removed"
    );
    let bytes = std::fs::read(arrow.join("trajectory.arrow")).unwrap();
    assert_eq!(&bytes[..6], b"ARROW1", "the Arrow IPC file magic");
    let columns = fopid_cosim::trajectory::arrow_columns(&bytes).unwrap();
    assert_eq!(
        columns.iter().map(|(n, _)| n.clone()).collect::<Vec<_>>(),
        header
    );
    for (i, (name, values)) in columns.iter().enumerate() {
        let csv: Vec<u64> = rows.iter().map(|r| r[i].to_bits()).collect();
        let bits: Vec<u64> = values.iter().map(|v| v.to_bits()).collect();
        assert_eq!(bits, csv, "{name}");
    }
    fopid_ok(&["plot", "--dir", arrow.to_str().unwrap()]);
    assert!(arrow.join("xy.svg").is_file() && arrow.join("errors.svg").is_file());
    // A bad format is named.
    let o = fopid(&simulate_args(
        "sinusoidal",
        &["--format", "parquet"],
        &arrow,
    ));
    assert!(
        !o.status.success() && stderr(&o).contains("parquet"),
        "{}",
        stderr(&o)
    );
}
