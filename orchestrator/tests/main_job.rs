//! The main job (`fopid` with no subcommand) end to end with the hidden tiny budget
//! `--quick`: every file is written, the FMU run reproduces the tuner's in-process cost, and
//! a second invocation resumes the finished tuning instead of redoing it.
use crate::common::{fopid, json};

#[test]
fn quick_main_job_writes_every_file_and_the_fmu_run_matches_the_tuned_cost() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("results");
    let o = fopid(&["--quick", "--out", out.to_str().unwrap()]);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "stdout:\n{stdout}\nstderr:\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    for f in [
        "FopidController.fmu",
        "scenario.toml",
        "gains.toml",
        "trajectory.csv",
        "summary.json",
        "main_job.json",
        "replay.html",
        "xy.svg",
        "errors.svg",
        "torques.svg",
        "ranges.svg",
        "convergence.svg",
        "bode_velocity.svg",
        "bode_azimuth.svg",
        "nyquist_velocity.svg",
        "nyquist_azimuth.svg",
        "frequency_response.csv",
        "tune/gains.toml",
        "tune/convergence.csv",
        "tune/checkpoint.json",
        "tune/summary.json",
    ] {
        let p = out.join(f);
        assert!(
            p.is_file() && p.metadata().unwrap().len() > 0,
            "{f} missing or empty"
        );
        assert!(stdout.contains(f.rsplit('/').next().unwrap()) || f.starts_with("tune/"));
    }
    // The table is printed.
    for h in [
        "ISE_v",
        "ISE_theta",
        "collisions",
        "goal",
        "PSO-tuned FOPID",
    ] {
        assert!(stdout.contains(h), "no {h:?} in the table:\n{stdout}");
    }
    // The FMU (through the C ABI, rapier world) reproduces the cost the PSO found
    // in-process for the same gains, bit for bit.
    let sim = json(&out.join("summary.json"));
    let tune = json(&out.join("tune/summary.json"));
    assert_eq!(sim["plant"], "rapier");
    assert!(
        sim["controllers"].as_str().unwrap().starts_with("fmu:"),
        "{sim}"
    );
    assert_eq!(
        sim["ise"].as_f64().unwrap().to_bits(),
        tune["best_cost"].as_f64().unwrap().to_bits(),
        "FMU run {} vs PSO best {}",
        sim["ise"],
        tune["best_cost"]
    );
    assert_eq!(tune["evaluations"], 6, "3 particles × 2 iterations");
    // OUT/scenario.toml is the job's input: the built-in scenario's own (hand-tuned) gains,
    // not the tuned ones, and the table's baseline row is what `fopid simulate` computes
    // for that file in-process.
    let written: toml::Table =
        toml::from_str(&std::fs::read_to_string(out.join("scenario.toml")).unwrap()).unwrap();
    let builtin = fopid(&["scenarios", "--show", "square_obstacles"]);
    let builtin: toml::Table = toml::from_str(&String::from_utf8_lossy(&builtin.stdout)).unwrap();
    for table in ["velocity", "azimuth"] {
        assert_eq!(written[table], builtin[table], "[{table}] of scenario.toml");
    }
    let base_dir = tmp.path().join("baseline");
    let o = fopid(&[
        "simulate",
        "--scenario",
        out.join("scenario.toml").to_str().unwrap(),
        "--in-process",
        "--out",
        base_dir.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let report = json(&out.join("main_job.json"));
    let base = json(&base_dir.join("summary.json"));
    assert_eq!(report["rows"][0]["ise"], base["ise"], "baseline row");
    assert_ne!(
        report["rows"][0]["ise"], report["rows"][1]["ise"],
        "baseline = tuned?"
    );
    assert_eq!(
        std::fs::read(out.join("gains.toml")).unwrap(),
        std::fs::read(out.join("tune/gains.toml")).unwrap()
    );
    // The trajectory covers the (quick) 10 s scenario with a row every 10 ms.
    let csv = std::fs::read_to_string(out.join("trajectory.csv")).unwrap();
    let columns = fopid_cosim::plot::numeric_columns(&csv, "trajectory.csv").unwrap();
    let (name, time) = &columns[0];
    assert_eq!(name, "time");
    let t_end = time[time.len() - 1];
    assert!((t_end - 10.0).abs() < 1e-9, "last row at {t_end}");
    assert_eq!(time.len(), 1001, "rows at 0, 0.01, …, 10 s");
    let report = json(&out.join("main_job.json"));
    assert_eq!(report["rows"].as_array().unwrap().len(), 2);

    // Again into the same directory: the finished tuning is resumed (no new evaluations).
    let o = fopid(&["--quick", "--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again = json(&out.join("tune/summary.json"));
    assert_eq!(again["best_cost"], tune["best_cost"]);
    assert_eq!(again["evaluations_this_invocation"], 0, "{again}");
}

#[test]
fn main_job_rejects_an_unusable_output_directory() {
    let tmp = tempfile::tempdir().unwrap();
    let file = tmp.path().join("a file");
    std::fs::write(&file, "x").unwrap();
    let o = fopid(&["--quick", "--out", file.to_str().unwrap()]);
    assert!(!o.status.success());
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(e.contains("a file"), "{e}");
}

/// The main job's tuning (its scenario, budget and seed) with an effort weight and the
/// constraint max |u| ≤ 24 (a 24 V motor's supply) as a penalty: the tuned gains drive the
/// whole 200 s run with every wheel input inside ±24, still without touching anything and
/// reaching the goal. Without them the main job's gains peak at about 36.
#[test]
fn an_effort_aware_tune_of_the_main_job_stays_in_a_24_v_range() {
    use fopid_cosim::master::{Controllers, RunOptions, from_scenario};
    use fopid_orchestrator::cli::main_job::{ITERATIONS, PARTICLES, SEED, scenario_text};
    use fopid_robot::scenario::Scenario;
    use fopid_studies::tuning::{TuneRequest, tune};
    let mut scenario = Scenario::from_toml(&scenario_text(false).unwrap(), "main job").unwrap();
    let pso = scenario.pso.as_mut().unwrap();
    pso.effort_weight = Some(1e-5);
    pso.max_abs_u = Some(24.0);
    // The 24 V bound is a hard limit here: a penalty would let a slightly better ISE buy a
    // slightly larger input (24.185 V was seen), so the bound rejects instead.
    pso.constraints = Some(fopid_robot::cost::ConstraintHandling::Reject);
    let tmp = tempfile::tempdir().unwrap();
    let request = TuneRequest {
        particles: Some(PARTICLES),
        iterations: Some(ITERATIONS),
        seed: Some(SEED),
        ..TuneRequest::new(scenario.clone(), "main job + effort")
    };
    let outcome = tune(&request, tmp.path(), &mut fopid_pso::NoObserver).unwrap();
    let resolved = scenario
        .with_gains(&outcome.gains)
        .resolve("tuned")
        .unwrap();
    let run = from_scenario(&resolved, &Controllers::InProcess)
        .unwrap()
        .run(
            RunOptions {
                record_every: 0,
                cost_bound: None,
                goal_hold: None,
            },
            &mut |_| Ok(()),
        )
        .unwrap();
    println!(
        "effort-aware main-job tune: max |u| = {:.2}, ISE = {:.4}, collisions = {:?}",
        run.max_abs_u,
        run.ise,
        run.contacts.as_ref().map(|c| c.collisions)
    );
    assert!(run.max_abs_u <= 24.0, "{}", run.max_abs_u);
    assert_eq!(run.contacts.unwrap().collisions, 0);
    assert!(run.goal.unwrap().reached);
}
