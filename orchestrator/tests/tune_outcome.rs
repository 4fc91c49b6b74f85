//! What a tuning answers in a world with a goal and obstacles, and what the Monte-Carlo
//! blames: a tune never returns gains whose re-simulated run misses the goal or touches an
//! obstacle (checked by `fopid simulate`, not by the tuner's numbers), a missed goal is a
//! failed evaluation counted with its reason, a `--gains` start is never lost, the scenario's
//! method is kept, and the Monte-Carlo counts navigation failures apart from control failures.
//!
//! Run with `cargo test --release -p fopid-orchestrator --test suite tune_outcome::`.
use std::path::Path;
use std::process::Output;

use crate::common::{
    assert_failures_add_up, fopid, fopid_ok, json, simulate_ok, stderr, write_file,
};

use fopid_pso::Checkpoint;
use fopid_robot::scenario::{ResolvedScenario, Scenario};
use fopid_studies::loop_robustness::{MonteCarlo, MonteCarloReport, Outcome};

/// `fopid tune --scenario SCENARIO --particles P --iterations I --threads 2 EXTRA… --out
/// DIR` (not asserted to succeed).
fn tune(scenario: &str, (p, i): (usize, usize), extra: &[&str], out: &Path) -> Output {
    let budget = format!("--particles {p} --iterations {i} --threads 2");
    let mut args = vec!["tune", "--scenario", scenario];
    args.extend(budget.split(' '));
    args.extend_from_slice(extra);
    args.extend(["--out", out.to_str().unwrap()]);
    fopid(&args)
}

/// The built-in scenario `name` as TOML with `extra` appended (tables after the scenario's).
fn scenario_with(dir: &Path, name: &str, extra: &str) -> String {
    let text = String::from_utf8(fopid_ok(&["scenarios", "--show", name]).stdout).unwrap();
    write_file(dir, &format!("{name}.toml"), text + "\n" + extra)
}

/// A gains file that sets nothing: laid over a scenario it gives the scenario's own gains.
fn scenario_gains(dir: &Path) -> String {
    write_file(dir, "own.toml", "[velocity]\n[azimuth]\n")
}

/// The circular scenario (paper plant) with the search box narrowed to the 1 ms loop's
/// stable region (as tune_cli.rs), plus `extra`.
fn small_circular(dir: &Path, extra: &str) -> String {
    scenario_with(
        dir,
        "circular",
        &format!(
            "[pso.bounds]\nkp_v = [0.0, 1000.0]\nkd_v = [0.0, 1.0]\n\
             kp_theta = [0.0, 1000.0]\nkd_theta = [0.0, 2.0]\n{extra}"
        ),
    )
}

/// The failures of a run by reason, from its checkpoint (written even when every
/// evaluation failed).
fn failures(dir: &Path) -> std::collections::BTreeMap<String, u64> {
    Checkpoint::load(&dir.join("checkpoint.json"))
        .unwrap()
        .state
        .counters
        .failures
}

#[test]
fn an_obstacle_world_tune_returns_gains_that_reach_the_goal_without_touching() {
    // box_on_path: a 0.8 × 1.2 m box across the straight path (0,0) → (8,0), rapier plant,
    // 80 s. Most of a random swarm touches the box or stops short; the first particle starts
    // at the scenario's own gains, which pass (docs/obstacles.md), so the swarm has an answer.
    let tmp = tempfile::tempdir().unwrap();
    let sc = scenario_with(
        tmp.path(),
        "box_on_path",
        "[pso.bounds]\nkp_v = [0.0, 100.0]\nki_v = [0.0, 300.0]\nkd_v = [0.0, 2.0]\n\
         kp_theta = [0.0, 50.0]\nki_theta = [0.0, 10.0]\nkd_theta = [0.0, 5.0]\n",
    );
    let out = tmp.path().join("tune");
    let o = tune(
        &sc,
        (6, 2),
        &["--gains", &scenario_gains(tmp.path()), "--seed", "5"],
        &out,
    );
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json(&out.join("summary.json"));

    // The independent check: `fopid simulate` with the written gains, through the FMU.
    let sim_dir = tmp.path().join("sim");
    simulate_ok(
        &sc,
        &["--gains", out.join("gains.toml").to_str().unwrap()],
        &sim_dir,
    );
    let sim = json(&sim_dir.join("summary.json"));
    assert_eq!(sim["goal_reached"], true, "{sim}");
    assert_eq!(sim["collisions"], 0, "{sim}");
    assert!(sim["min_clearance"].as_f64().unwrap() > 0.0, "{sim}");
    assert_eq!(
        sim["ise"], s["best_cost"],
        "the tuned cost is the simulated ISE"
    );

    // The summary says the same, and names every failure with a reason.
    let outcome = &s["outcome"];
    assert_eq!(outcome["goal_reached"], true);
    assert_eq!(outcome["collisions"], 0);
    assert_eq!(outcome["min_clearance"], sim["min_clearance"]);
    assert_eq!(outcome["max_abs_u"], sim["max_abs_u"]);
    assert_eq!(outcome["failure"], serde_json::Value::Null);
    assert_failures_add_up(&s);
    let stdout = String::from_utf8(o.stdout).unwrap();
    assert!(stdout.contains("goal reached at t = "), "{stdout}");
    assert!(stdout.contains("min clearance"), "{stdout}");
}

#[test]
fn a_completed_run_that_misses_the_goal_is_a_failed_evaluation_with_its_reason() {
    // The goal (1002, 0) lies beyond the divergence limit max_distance = 1000 m, which bounds
    // max(|x|, |y|) at every step and at the end: a completed run ends at x ≤ 1000, at least
    // 2 m from the goal, more than its 0.1 m tolerance. So with the goal required, every
    // evaluation that completes fails as "goal missed"; without it the same evaluations
    // complete. One iteration: no particle has a best yet, so nothing is pruned and both
    // runs evaluate the same six random positions.
    let tmp = tempfile::tempdir().unwrap();
    let goal = "[goal]\nposition = [1002.0, 0.0]\ntolerance = 0.1\n";
    let required = small_circular(tmp.path(), goal);
    let lax_dir = tmp.path().join("lax");
    std::fs::create_dir(&lax_dir).unwrap();
    let lax = small_circular(&lax_dir, &format!("{goal}[pso]\nrequire_goal = false\n"));
    let (a, b) = (tmp.path().join("required"), tmp.path().join("lax_out"));
    tune(&required, (6, 1), &["--seed", "3"], &a);
    let o = tune(&lax, (6, 1), &["--seed", "3"], &b);
    assert!(o.status.success(), "{}", stderr(&o));
    let completed = json(&b.join("summary.json"))["completed_evaluations"]
        .as_u64()
        .unwrap();
    assert!(completed > 0, "the test needs completed runs");
    let (fa, fb) = (failures(&a), failures(&b));
    assert_eq!(
        fa.get("goal missed at the time limit"),
        Some(&completed),
        "{fa:?}"
    );
    // The other failures (divergences) are the same evaluations in both runs.
    let mut others = fa.clone();
    others.remove("goal missed at the time limit");
    assert_eq!(others, fb);
    // A resume with the rule changed is refused, naming it.
    let o = tune(&lax, (6, 1), &["--seed", "3", "--resume"], &a);
    assert!(!o.status.success());
    assert!(
        stderr(&o).contains("run_rules.require_goal"),
        "{}",
        stderr(&o)
    );
}

#[test]
fn a_gains_start_is_never_lost_and_is_clamped_into_the_box() {
    // Particle 0 starts at the scenario's own gains, so after one iteration the global best is
    // at most their cost; that cost is what `fopid simulate` of the scenario gives.
    let tmp = tempfile::tempdir().unwrap();
    let sc = small_circular(tmp.path(), "");
    let own = scenario_gains(tmp.path());
    let sim_dir = tmp.path().join("sim");
    simulate_ok(&sc, &["--in-process"], &sim_dir);
    let given = json(&sim_dir.join("summary.json"))["ise"].as_f64().unwrap();
    let out = tmp.path().join("tune");
    let o = tune(&sc, (4, 1), &["--gains", &own, "--seed", "9"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json(&out.join("summary.json"));
    assert!(
        s["best_cost"].as_f64().unwrap() <= given,
        "{} > {given}",
        s["best_cost"]
    );
    assert_eq!(s["start"]["kp_v"], 28.3, "the scenario's velocity Kp");
    // The same command gives the same bits.
    let again = tmp.path().join("again");
    tune(&sc, (4, 1), &["--gains", &own, "--seed", "9"], &again);
    for f in ["gains.toml", "convergence.csv", "checkpoint.json"] {
        assert_eq!(
            std::fs::read(out.join(f)).unwrap(),
            std::fs::read(again.join(f)).unwrap(),
            "{f}"
        );
    }
    // The start is part of the run: resuming without it is refused.
    let o = tune(&sc, (4, 1), &["--seed", "9", "--resume"], &out);
    assert!(!o.status.success());
    assert!(stderr(&o).contains("scenario start is"), "{}", stderr(&o));
    // Outside the box (kp_v ≤ 1000): clamped onto the face, with a warning.
    let wild = write_file(tmp.path(), "wild.toml", "[velocity]\nKp = 5000.0\n");
    let out = tmp.path().join("wild");
    let o = tune(&sc, (4, 1), &["--gains", &wild, "--seed", "9"], &out);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("kp_v = 5000 lies outside"),
        "{}",
        stderr(&o)
    );
    assert_eq!(json(&out.join("summary.json"))["start"]["kp_v"], 1000.0);
}

#[test]
fn a_tune_keeps_the_scenarios_method_or_says_why_not() {
    // circular.toml sets method = 2 (Oustaloup) in both loops.
    let tmp = tempfile::tempdir().unwrap();
    let sc = small_circular(tmp.path(), "");
    let kept = tmp.path().join("kept");
    assert!(tune(&sc, (3, 1), &["--seed", "2"], &kept).status.success());
    let s = json(&kept.join("summary.json"));
    for lp in ["velocity", "azimuth"] {
        assert_eq!(s["methods"][lp]["code"], 2, "{lp}");
        assert_eq!(s["methods"][lp]["source"], "scenario", "{lp}");
        assert_eq!(s[lp]["method"], 2, "{lp}: the tuned parameters");
    }
    assert_eq!(s["methods"]["notes"].as_array().unwrap().len(), 0);
    let gains = std::fs::read_to_string(kept.join("gains.toml")).unwrap();
    assert!(gains.contains("method = 2"), "{gains}");
    assert!(!gains.contains("method = 4"), "{gains}");
    // --method overrides it, and the note says so (printed and in summary.json).
    let flag = tmp.path().join("flag");
    let o = tune(&sc, (3, 1), &["--seed", "2", "--method", "4"], &flag);
    assert!(o.status.success(), "{}", stderr(&o));
    let s = json(&flag.join("summary.json"));
    assert_eq!(s["methods"]["velocity"]["source"], "request");
    let notes = s["methods"]["notes"].as_array().unwrap();
    assert_eq!(notes.len(), 2, "{notes:?}");
    assert!(
        notes[0]
            .as_str()
            .unwrap()
            .contains("method = 2 (Oustaloup)")
    );
    assert!(
        String::from_utf8(o.stdout)
            .unwrap()
            .contains("note: [velocity] method = 2")
    );
    // [pso] method comes before the controller tables.
    let table = tmp.path().join("table");
    std::fs::create_dir(&table).unwrap();
    let sc3 = small_circular(&table, "[pso]\nmethod = 3\n");
    let out = table.join("out");
    assert!(tune(&sc3, (3, 1), &["--seed", "2"], &out).status.success());
    let s = json(&out.join("summary.json"));
    assert_eq!(s["methods"]["azimuth"]["code"], 3);
    assert_eq!(s["methods"]["azimuth"]["source"], "pso_table");
}

/// `draws` Monte-Carlo draws of ±10 % (seed 1) of `resolved`.
fn monte_carlo(resolved: ResolvedScenario, draws: usize) -> MonteCarloReport {
    MonteCarlo {
        resolved,
        draws,
        spread: 0.1,
        seed: 1,
    }
    .run_all()
    .unwrap()
}

/// Assert how many Monte-Carlo draws failed by navigation and how many by control.
fn assert_blame(report: &MonteCarloReport, navigation: usize, control: usize) {
    assert_eq!(
        (report.navigation_failures, report.control_failures),
        (navigation, control),
        "{:?}",
        report.draws
    );
}

#[test]
fn the_monte_carlo_blames_navigation_for_an_unreachable_goal_and_control_for_a_divergence() {
    // unreachable.toml: the goal (5, 0) is inside a closed box; the navigator stops every run
    // once its sensed map proves that, whatever the robot's mass or friction: every draw is a
    // navigation failure, none a control failure.
    let unreachable = Scenario::load("unreachable").unwrap();
    let report = monte_carlo(unreachable.resolve("unreachable").unwrap(), 2);
    assert_blame(&report, 2, 0);
    assert!(matches!(report.nominal, Outcome::NavigationFailure(_)));
    // A divergent gain set: the velocity loop is a pure P controller (Ki = Kd = 0), so its
    // first output is Kp · e_v(0) = 28.3 · 0.25 m/s ≈ 7.1, far past max_control = 1: every
    // draw stops as diverged at t = 0, a control failure.
    let mut circular = Scenario::load("circular").unwrap();
    circular.duration = 2.0;
    circular.limits.max_control = 1.0;
    circular.velocity.Ki = Some(0.0);
    circular.velocity.Kd = Some(0.0);
    let report = monte_carlo(circular.resolve("circular").unwrap(), 3);
    assert_blame(&report, 0, 3);
    for d in &report.draws {
        let Outcome::ControlFailure(why) = &d.outcome else {
            panic!("{d:?}")
        };
        assert!(why.starts_with("diverged at t = 0 s"), "{why}");
        assert!(
            d.outcome
                .csv_field()
                .starts_with("\"control failure: diverged")
        );
    }
}
