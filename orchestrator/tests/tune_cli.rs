//! `fopid tune` end to end (the real binary): outputs, reproducibility across thread counts,
//! pruning identity, resume (after a completed run and after SIGKILL), clear errors, and the
//! paper-scale run (Table 1 budget) against the paper's ISE and the sampling floor.
//!
//! Run with `cargo test --release -p fopid-orchestrator --test suite tune_cli:: -- --nocapture`; the
//! paper-scale test is ignored in debug builds (it is 2400 closed-loop runs of 60 000 steps).
use crate::common::{
    assert_contains_all, assert_failures_add_up, assert_keys_present, fails_naming, fopid,
    fopid_ok, json, kill_at_checkpoint, simulate_ok, spawn_quiet, write_file,
};
use std::path::{Path, PathBuf};
use std::time::Instant;

use fopid_pso::Checkpoint;

/// `fopid tune --scenario SCENARIO --particles P --iterations I --out DIR EXTRA…`, asserted to
/// succeed.
fn tune(scenario: &str, particles: usize, iterations: usize, out: &Path, extra: &[&str]) {
    let (p, i) = (particles.to_string(), iterations.to_string());
    let mut args = vec![
        "tune",
        "--scenario",
        scenario,
        "--particles",
        &p,
        "--iterations",
        &i,
    ];
    args.extend_from_slice(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    fopid_ok(&args);
}

/// Tunes `scenario` (`particles` × `iterations`, `extra`) into DIR/NAME1 with one thread and
/// into DIR/NAME2 with two, and requires the same gains.toml and convergence.csv, bit for bit.
fn tune_on_1_and_2_threads(
    dir: &Path,
    name: &str,
    scenario: &str,
    (particles, iterations): (usize, usize),
    extra: &[&str],
) -> (PathBuf, PathBuf) {
    let (a, b) = (dir.join(format!("{name}1")), dir.join(format!("{name}2")));
    for (out, threads) in [(&a, "1"), (&b, "2")] {
        let mut args = extra.to_vec();
        args.extend(["--threads", threads]);
        tune(scenario, particles, iterations, out, &args);
    }
    // Same seed → the same bits whatever the thread count.
    for f in ["gains.toml", "convergence.csv"] {
        assert_eq!(read(&a.join(f)), read(&b.join(f)), "{f}");
    }
    (a, b)
}

/// What every tuning run writes into its --out.
const OUTPUTS: [&str; 4] = [
    "gains.toml",
    "convergence.csv",
    "checkpoint.json",
    "summary.json",
];

/// The convergence file: header and rows (an empty field, a missing mean, is NaN).
fn convergence(dir: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("convergence.csv")).unwrap();
    fopid_cosim::plot::numeric_rows(&text, "convergence.csv").unwrap()
}

fn read(path: &Path) -> Vec<u8> {
    std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

/// The circular scenario with a `[pso.bounds]` table narrowed to the 1 ms loop's stable region
/// (Kp ≤ 1000, Kd ≤ 1), where a 6 × 4 run finds finite costs. (With the default bounds, which
/// contain the paper's Table 2, most of the space diverges and only a paper-size swarm finds
/// its way: see the paper-scale test.)
///
/// Written into a new temporary directory (the guard keeps it) as `small.toml`; returns the
/// directory and the file's path.
fn small_scenario() -> (tempfile::TempDir, String) {
    let tmp = tempfile::tempdir().unwrap();
    let circular = fopid_ok(&["scenarios", "--show", "circular"]);
    let text = String::from_utf8(circular.stdout).unwrap()
        + "\n[pso.bounds]\nkp_v = [0.0, 1000.0]\nkd_v = [0.0, 1.0]\n\
           kp_theta = [0.0, 1000.0]\nkd_theta = [0.0, 1.0]\n";
    let path = write_file(tmp.path(), "small.toml", text);
    (tmp, path)
}

/// Sampling floor of ISE_v (eq. 27, rectangle rule): the first sample's error e_v(0) = v_d =
/// 0.25 m/s is in the sum whatever the controller does, so ISE_v ≥ 0.25²·h.
const FLOOR_V: f64 = 0.25 * 0.25 * 1e-3;

#[test]
fn small_run_writes_the_four_files_and_is_identical_for_1_and_2_threads() {
    let (tmp, sc) = small_scenario();
    let (a, b) = tune_on_1_and_2_threads(tmp.path(), "t", &sc, (6, 4), &["--seed", "3"]);
    for f in OUTPUTS {
        assert!(a.join(f).is_file(), "{f} missing");
    }
    // Outputs get the mode of any newly created file under this process's umask (what
    // File::create gives), not a temporary file's 0600.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        let mode = |p: &Path| std::fs::metadata(p).unwrap().permissions().mode() & 0o777;
        let plain = tmp.path().join("plain");
        std::fs::File::create(&plain).unwrap();
        for f in OUTPUTS {
            assert_eq!(mode(&a.join(f)), mode(&plain), "mode of {f}");
        }
    }

    let (header, rows) = convergence(&a);
    assert_eq!(&header[..4], ["iteration", "best", "mean", "pruned"]);
    assert_eq!(rows.len(), 4);
    let col = |name: &str| header.iter().position(|h| h == name).unwrap();
    for (i, r) in rows.iter().enumerate() {
        assert_eq!(r[col("iteration")], (i + 1) as f64);
        // Every evaluation is counted once: completed + pruned + failed = particles.
        assert_eq!(
            r[col("completed")] + r[col("pruned")] + r[col("failed")],
            6.0
        );
        assert_eq!(r[col("evaluations")], 6.0 * (i + 1) as f64);
        if i > 0 {
            assert!(
                r[col("best")] <= rows[i - 1][col("best")],
                "best never rises"
            );
        }
        // The mean is over completed evaluations, so it can't be below the best.
        let mean = r[col("mean")];
        assert!(mean.is_nan() || mean >= r[col("best")]);
    }

    let s = json(&a.join("summary.json"));
    #[rustfmt::skip]
    let keys = [
        "best_cost", "ise_v", "ise_theta", "evaluations", "pruned_evaluations", "pruned_steps",
        "failed_evaluations", "failures", "wall_seconds", "evaluations_per_second", "seed",
        "threads", "particles", "iterations", "method",
    ];
    assert_keys_present(&s, "summary.json", &keys);
    assert_eq!(s["evaluations"], 24);
    assert_eq!(
        (s["seed"].clone(), s["threads"].clone()),
        (3.into(), 1.into())
    );
    assert_eq!(json(&b.join("summary.json"))["threads"], 2);
    assert_eq!(
        (s["particles"].clone(), s["iterations"].clone()),
        (6.into(), 4.into())
    );
    assert_eq!(
        s["method"]["code"], 2,
        "the scenario's method (circular.toml: 2)"
    );
    let pruned: f64 = rows.iter().map(|r| r[col("pruned")]).sum();
    assert_eq!(s["pruned_evaluations"].as_f64().unwrap(), pruned);
    assert_failures_add_up(&s);
    // The cost is ISE_v + ISE_θ (eq. 27–28) and the last convergence row's best.
    let (best, v, t) = (
        s["best_cost"].as_f64().unwrap(),
        s["ise_v"].as_f64().unwrap(),
        s["ise_theta"].as_f64().unwrap(),
    );
    assert_eq!(best, v + t);
    assert_eq!(best, rows[3][col("best")]);
    assert_eq!(s["best_cost_reproduced"], true);
    assert!(v >= FLOOR_V, "ISE_v {v} below the sampling floor");

    // The checkpoint is the completed run.
    let ck = Checkpoint::load(&a.join("checkpoint.json")).unwrap();
    assert_eq!(ck.state.iteration, 4);
    assert_eq!(ck.state.gbest_cost, best);
}

#[test]
fn simulate_with_the_written_gains_reproduces_the_tuned_ise() {
    let (tmp, sc) = small_scenario();
    let dir = tmp.path().join("tune");
    tune(&sc, 6, 4, &dir, &["--seed", "11"]);
    let s = json(&dir.join("summary.json"));
    let gains = dir.join("gains.toml");
    let text = std::fs::read_to_string(&gains).unwrap();
    let keys = [
        "method = 2",
        "fast_tolerance = 0.000001",
        "Ts = 0.001",
        "derivative_filter",
    ];
    assert_contains_all(&text, &keys, "gains.toml");
    // In-process and through the FMU's C ABI: the same ISE, bit for bit.
    for (name, extra) in [("in-process", &["--in-process"][..]), ("fmu", &[][..])] {
        let out = tmp.path().join(name);
        let mut args = vec!["--gains", gains.to_str().unwrap(), "--output-interval", "1"];
        args.extend_from_slice(extra);
        simulate_ok("circular", &args, &out);
        let sim = json(&out.join("summary.json"));
        assert_eq!(sim["diverged"], false);
        assert_eq!(sim["ise_v"], s["ise_v"], "{name}");
        assert_eq!(sim["ise_theta"], s["ise_theta"], "{name}");
        assert_eq!(sim["velocity"], s["velocity"], "{name}: same parameters");
        assert_eq!(sim["azimuth"], s["azimuth"], "{name}: same parameters");
    }
}

#[test]
fn pruning_and_integer_pid_through_the_cli() {
    let (tmp, sc) = small_scenario();
    let (on, off) = (tmp.path().join("on"), tmp.path().join("off"));
    tune(&sc, 6, 4, &on, &["--seed", "7"]);
    tune(&sc, 6, 4, &off, &["--seed", "7", "--no-prune"]);
    // Exact pruning: the same gains and the same best cost in every iteration.
    assert_eq!(read(&on.join("gains.toml")), read(&off.join("gains.toml")));
    let ((h, a), (_, b)) = (convergence(&on), convergence(&off));
    let best = h.iter().position(|c| c == "best").unwrap();
    let pruned = h.iter().position(|c| c == "pruned").unwrap();
    for (x, y) in a.iter().zip(&b) {
        assert_eq!(x[best].to_bits(), y[best].to_bits());
        assert_eq!(y[pruned], 0.0, "--no-prune prunes nothing");
    }
    let (son, soff) = (
        json(&on.join("summary.json")),
        json(&off.join("summary.json")),
    );
    assert!(son["pruned_steps"].as_u64().unwrap() > 0, "{son}");
    assert_eq!(soff["pruned_steps"], 0);
    assert_eq!(son["best_cost"], soff["best_cost"]);

    // --pid: λ = μ = 1 in both loops.
    let pid = tmp.path().join("pid");
    tune(&sc, 6, 4, &pid, &["--pid"]);
    let g = fopid_robot::gains::GainsFile::load(&pid.join("gains.toml")).unwrap();
    for t in [&g.velocity, &g.azimuth] {
        assert_eq!((t.lambda, t.mu), (Some(1.0), Some(1.0)));
    }
    assert_eq!(json(&pid.join("summary.json"))["integer_pid"], true);
}

#[test]
fn resume_after_a_completed_run_and_after_sigkill_gives_the_uninterrupted_result() {
    let (tmp, sc) = small_scenario();
    let full = tmp.path().join("full");
    tune(&sc, 6, 20, &full, &["--seed", "5"]);

    // A completed run resumes to itself.
    let done = tmp.path().join("done");
    std::fs::create_dir_all(&done).unwrap();
    std::fs::copy(full.join("checkpoint.json"), done.join("checkpoint.json")).unwrap();
    tune(&sc, 6, 20, &done, &["--seed", "5", "--resume"]);
    for f in ["gains.toml", "convergence.csv", "checkpoint.json"] {
        assert_eq!(read(&full.join(f)), read(&done.join(f)), "{f}");
    }
    assert_eq!(
        json(&done.join("summary.json"))["resumed_from_iteration"],
        20
    );

    // A run SIGKILLed mid-way resumes to the bit-identical result.
    let killed = tmp.path().join("killed");
    let mut child = spawn_quiet(&[
        "tune",
        "--scenario",
        &sc,
        "--particles",
        "6",
        "--iterations",
        "20",
        "--seed",
        "5",
        "--threads",
        "1",
        "--out",
        killed.to_str().unwrap(),
    ]);
    let path = killed.join("checkpoint.json");
    kill_at_checkpoint(&mut child, &path, 2);
    // The checkpoint left behind is complete (atomic replacement) and mid-run.
    let k = Checkpoint::load(&path).unwrap().state.iteration;
    assert!((2..20).contains(&k), "killed at iteration {k}");
    tune(&sc, 6, 20, &killed, &["--seed", "5", "--resume"]);
    for f in ["gains.toml", "convergence.csv", "checkpoint.json"] {
        assert_eq!(read(&full.join(f)), read(&killed.join(f)), "{f}");
    }
    let s = json(&killed.join("summary.json"));
    assert_eq!(s["resumed_from_iteration"].as_u64().unwrap(), k as u64);
    assert_eq!(
        s["evaluations"], 120,
        "the counters continue across the kill"
    );
    println!("killed after iteration {k} of 20; resumed run identical");
}

#[test]
fn checkpoints_are_never_overwritten_and_mismatches_are_named() {
    let (tmp, sc) = small_scenario();
    let dir = tmp.path().join("run");
    let d = dir.to_str().unwrap();
    tune(&sc, 6, 4, &dir, &["--seed", "1"]);
    let before = read(&dir.join("checkpoint.json"));
    let base = [
        "tune",
        "--scenario",
        sc.as_str(),
        "--particles",
        "6",
        "--iterations",
        "4",
        "--out",
        d,
    ];
    let with = |extra: &[&'static str]| {
        let mut v = base.to_vec();
        v.extend_from_slice(extra);
        v
    };
    // Without --resume an existing checkpoint is an error (the run is kept).
    fails_naming(&with(&["--seed", "1"]), &["checkpoint.json", "--resume"]);
    // --resume with another configuration: the differing field is named.
    fails_naming(&with(&["--seed", "2", "--resume"]), &["seed", "1", "2"]);
    fails_naming(
        &with(&["--seed", "1", "--resume", "--pid"]),
        &["lambda_v", "fixed"],
    );
    fails_naming(
        &with(&["--seed", "1", "--resume", "--method", "3"]),
        &[".method", "\"Oustaloup\"", "RefinedOustaloup"],
    );
    let other = tmp.path().join("other.toml");
    let text = std::fs::read_to_string(&sc)
        .unwrap()
        .replace("m = -60.0", "m = -30.0");
    std::fs::write(&other, text).unwrap();
    let mut args = with(&["--seed", "1", "--resume"]);
    args[2] = other.to_str().unwrap();
    fails_naming(&args, &["reference.circular.m", "-60", "-30"]);
    assert_eq!(
        read(&dir.join("checkpoint.json")),
        before,
        "never overwritten"
    );

    // --resume without a checkpoint.
    let empty = tmp.path().join("empty");
    let mut args = base.to_vec();
    args[8] = empty.to_str().unwrap();
    args.push("--resume");
    fails_naming(&args, &["no checkpoint", "without --resume"]);
}

#[test]
fn bad_scenarios_settings_and_plants_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    // `fopid tune --scenario SCENARIO EXTRA… --out OUT` fails naming every needle.
    let tune_fails = |scenario: &str, extra: &[&str], needles: &[&str]| {
        let mut args = vec!["tune", "--scenario", scenario];
        args.extend_from_slice(extra);
        args.extend(["--out", out.to_str().unwrap()]);
        fails_naming(&args, needles);
    };
    let builtins = "circular, linear, sinusoidal, bending, square";
    tune_fails("nosuch", &[], &["nosuch", builtins]);
    let circular = String::from_utf8(fopid(&["scenarios", "--show", "circular"]).stdout).unwrap();
    // (file, what is added to the circular scenario, EXTRA, what the error must name)
    #[rustfmt::skip]
    let cases: [(&str, &str, &[&str], &[&str]); 4] = [
        ("key.toml", "[pso]\nparticle = 3\n", &[],
            &["key `pso.particle`", "unknown field `particle`"]),
        ("coord.toml", "[pso.bounds]\nkp = [0.0, 1.0]\n", &[], &["\"kp\"", "kp_v"]),
        ("bounds.toml", "[pso.bounds]\nki_theta = [5.0, 1.0]\n", &[], &["ki_theta", "[5, 1]"]),
        ("pid.toml", "[pso.bounds]\nmu_v = [0.2, 0.9]\n", &["--pid"], &["mu_v", "fixed value 1"]),
    ];
    for (name, added, extra, needles) in cases {
        tune_fails(
            &write_file(tmp.path(), name, format!("{circular}\n{added}")),
            extra,
            needles,
        );
    }
    tune_fails(
        "circular",
        &["--particles", "0"],
        &["particles", "at least 1"],
    );
    tune_fails("circular", &["--method", "9"], &["method = 9"]);
    assert!(!out.join("checkpoint.json").exists());
}

#[test]
fn rapier_plant_tunes_reproducibly_and_its_gains_reproduce_the_ise() {
    let (tmp, sc) = small_scenario();
    let (a, _) = tune_on_1_and_2_threads(tmp.path(), "r", &sc, (4, 2), &["--plant", "rapier"]);
    let s = json(&a.join("summary.json"));
    assert_eq!(s["plant"], "rapier");
    assert_eq!(s["best_cost_reproduced"], true);
    let out = tmp.path().join("sim");
    let gains = a.join("gains.toml");
    #[rustfmt::skip]
    let args = [
        "--plant", "rapier", "--in-process", "--gains", gains.to_str().unwrap(),
        "--output-interval", "1",
    ];
    simulate_ok("circular", &args, &out);
    let sim = json(&out.join("summary.json"));
    assert_eq!(
        (&sim["ise_v"], &sim["ise_theta"]),
        (&s["ise_v"], &s["ise_theta"])
    );
    // The plant is part of the run: resuming it with the paper's plant is refused.
    let e = fails_naming(
        &[
            "tune",
            "--scenario",
            &sc,
            "--particles",
            "4",
            "--iterations",
            "2",
            "--plant",
            "paper",
            "--resume",
            "--out",
            a.to_str().unwrap(),
        ],
        &["plant", "rapier", "paper"],
    );
    assert!(e.contains("another run"), "{e}");
}

/// The paper's budget (Table 1: 2400 evaluations) in the default swarm (80 particles × 30
/// iterations) on the circular scenario with the paper's plant, default bounds (Table 2
/// inside) and seed.
#[test]
#[cfg_attr(
    debug_assertions,
    ignore = "paper-scale: 2400 runs of 60 000 steps; run with --release"
)]
fn paper_scale_run_beats_the_paper_and_reaches_the_sampling_floor() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("paper");
    let start = Instant::now();
    fopid_ok(&[
        "tune",
        "--scenario",
        "circular",
        "--out",
        out.to_str().unwrap(),
    ]);
    let wall = start.elapsed().as_secs_f64();
    let s = json(&out.join("summary.json"));
    assert_eq!(
        (s["particles"].clone(), s["iterations"].clone()),
        (
            fopid_robot::pso_settings::DEFAULT_PARTICLES.into(),
            fopid_robot::pso_settings::DEFAULT_ITERATIONS.into()
        )
    );
    assert_eq!(s["evaluations"], 2400);
    assert_eq!(s["plant"], "paper");
    let (v, t) = (
        s["ise_v"].as_f64().unwrap(),
        s["ise_theta"].as_f64().unwrap(),
    );
    println!(
        "paper-scale tune: ISE_v = {v:.6e} ({:.2} % above the floor {FLOOR_V:e}), ISE_theta = \
         {t:.3e}; {} pruned, {} failed of 2400; {wall:.1} s wall",
        100.0 * (v / FLOOR_V - 1.0),
        s["pruned_evaluations"],
        s["failed_evaluations"]
    );
    // The paper's reported values (§7, circular path, 1 ms sampled loop).
    assert!(v < 1.3e-3 && t < 1e-3, "{s}");
    // The physical floor and 15 % above it.
    assert!(v >= FLOOR_V, "ISE_v {v} below the sampling floor");
    assert!(
        v <= 1.15 * FLOOR_V,
        "ISE_v {v} not within 15 % of {FLOOR_V}"
    );
    assert_eq!(s["best_cost_reproduced"], true);
    // With the default clamp boundary the swarm stays in the stable region and about half of
    // the 2400 runs improve their particle's best, so they run all 60 000 steps (exact pruning
    // cannot stop them): ~1 min on two idle cores, more on a shared machine.
    assert!(wall < 600.0, "took {wall} s");
}
