//! `fopid reproduce` with a tiny budget on the paper's plant: the report and its numbers
//! against independent truths (the sampling floor of ISE_v, the analytic sampled stability
//! limit, the paper's values), resuming, and bad arguments.
use crate::common::{fopid, json};
use std::path::Path;

use fopid_studies::reproduction::{sampled_kp_limit, spread};

/// Communication step and controller sample time of the paper's experiments, s.
const H: f64 = 1e-3;

/// The paper's robot (§7, after Altamiro 2004): M = 24 kg, r = 0.057 m, Iw = 0.0198 kg m²,
/// viscous friction c = 0.15833, driving gain k = 1.7. Eq. 14, row 1: v̇ = a1 v + b1 (u_r + u_l)
/// with a1 = −2c/(Mr² + 2Iw) ≈ −2.693 1/s and b1 = kr/(Mr² + 2Iw) ≈ 0.824.
const PAPER_A1: f64 = -2.0 * 0.15833 / (24.0 * 0.057 * 0.057 + 2.0 * 0.0198);
const PAPER_B1: f64 = 1.7 * 0.057 / (24.0 * 0.057 * 0.057 + 2.0 * 0.0198);

/// The velocity channel sampled with a zero-order hold, u_r = u_l = u held over [t_n, t_n + h):
/// v_{n+1} = Φ v_n + Γ u_n. Computed here by integrating v̇ = a1 v + 2 b1 u over one step with
/// classical RK4 (10 000 substeps; the closed forms are Φ = e^{a1 h} and
/// Γ = 2 b1 (e^{a1 h} − 1)/a1, which this does not use): Φ from v = 1, u = 0, Γ from v = 0,
/// u = 1. A P loop u_n = Kp (v_d − v_n) has the pole Φ − Γ·Kp, which leaves the unit circle
/// at −1, i.e. at Kp = (1 + Φ)/Γ.
fn paper_velocity_zoh(h: f64) -> (f64, f64) {
    let step = |v0: f64, u: f64| {
        let f = |v: f64| PAPER_A1 * v + 2.0 * PAPER_B1 * u;
        let n = 10_000;
        let dt = h / n as f64;
        let mut v = v0;
        for _ in 0..n {
            let k1 = f(v);
            let k2 = f(v + 0.5 * dt * k1);
            let k3 = f(v + 0.5 * dt * k2);
            let k4 = f(v + dt * k3);
            v += dt / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        }
        v
    };
    (step(1.0, 0.0), step(0.0, 1.0))
}

/// The latest time at which Table 2's velocity loop can be declared diverged, s.
///
/// With P alone (Kp1 = 5789, beyond the limit (1 + Φ)/Γ ≈ 1213), e_n = v_d − v_n follows
/// e_{n+1} = (Φ − Γ Kp1) e_n + (1 − Φ) v_d from e_0 = v_d = 0.25 m/s (robot at rest): the pole
/// Φ − Γ Kp1 ≈ −8.5 flips the sign of the error and multiplies it by 8.5 every step. The
/// master stops at the first t_n with |v_n| = |v_d − e_n| above max_speed (100 m/s, the
/// scenarios' default limit); iterating the recursion gives that n. Table 2's other velocity
/// terms only hasten it: on an error growing like p^n with p ≈ −8.5 a linear operator acts as
/// its transfer function at z = p, and there the derivative's is real and positive (GL:
/// ((1 − 1/p)/h)^0.9; Oustaloup: the filter at the real, positive s = (2/h)(p − 1)/(p + 1)),
/// so Kd1 = 56 adds to the P gain, while the integral's is positive and small (Ki1 = 150 times
/// about h^0.87). So the run must be diverged no later than the P-only time (the
/// test fails if that reasoning is wrong).
fn table2_divergence_deadline(phi: f64, gamma: f64) -> f64 {
    let (kp1, v_d, max_speed): (f64, f64, f64) = (5789.0, 0.25, 100.0);
    let pole = phi - gamma * kp1;
    assert!(pole < -1.0, "Kp1 is beyond the sampled limit: pole {pole}");
    let mut e = v_d;
    for n in 0..100 {
        if (v_d - e).abs() > max_speed {
            return n as f64 * H;
        }
        e = pole * e + (1.0 - phi) * v_d;
    }
    panic!("the P-only loop did not pass max_speed");
}

/// The part of ISE_θ no controller can remove, rad² s. Linear (eq. 30): θ_d = π/6 from t = 0
/// while the robot starts at heading 0, so the first sample alone gives (π/6)²·h. Circular
/// (eq. 29): θ_d(0) = 0 = θ(0), so u_φ(0) = 0 and the heading is still 0 after the first step
/// (the robot starts at rest), while θ_d(h) = 2πh/m with m = −60: the second sample gives
/// (2πh/60)²·h.
fn ise_theta_floor(scenario: &str) -> f64 {
    use std::f64::consts::PI;
    match scenario {
        "linear" => (PI / 6.0).powi(2) * H,
        "circular" => (2.0 * PI * H / 60.0).powi(2) * H,
        other => panic!("no floor for {other}"),
    }
}

const TINY: [&str; 10] = [
    "--seeds",
    "1",
    "--plants",
    "paper",
    "--scenarios",
    "circular,linear",
    "--particles",
    "48",
    "--iterations",
    "5",
];

#[test]
fn tiny_reproduction_reports_table2_fopid_and_pid_and_resumes() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("repro");
    let mut args = vec!["reproduce", "--out", out.to_str().unwrap()];
    args.extend(TINY);
    let o = fopid(&args);
    let stdout = String::from_utf8_lossy(&o.stdout).into_owned();
    assert!(
        o.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert_eq!(
        stdout.matches("] paper ").count(),
        4,
        "2 experiments × 2 modes:\n{stdout}"
    );

    let j = json(&out.join("reproduction.json"));
    let md = std::fs::read_to_string(out.join("reproduction.md")).unwrap();
    // The report's stability limit is the one derived here from the paper's robot
    // (≈ 1213 at 1 ms), and Table 2's Kp1 = 5789 beyond it makes the velocity loop diverge
    // by the time the sampled P loop alone would (see `table2_divergence_deadline`).
    let limit = j["sampled_kp_limit_paper_robot_1ms"].as_f64().unwrap();
    let (phi, gamma) = paper_velocity_zoh(H);
    let expected = (1.0 + phi) / gamma;
    assert!(
        (limit - expected).abs() < 1e-9 * expected,
        "{limit} vs {expected}"
    );
    let deadline = table2_divergence_deadline(phi, gamma);
    let mut md_rows = 0;
    for t in j["table2"].as_array().unwrap() {
        assert_eq!(t["diverged"], true, "{t}");
        let time = t["time"].as_f64().unwrap();
        let steps = time / H;
        // Detected on the sample grid, after the first step (the robot starts at rest, within
        // every limit) and no later than the P-only deadline; by the speed check, as the
        // velocity loop is the one beyond its limit.
        assert!(
            (steps - steps.round()).abs() < 1e-9 && steps.round() >= 1.0,
            "{t}"
        );
        assert!(time <= deadline + 1e-12, "{t}: later than {deadline} s");
        let reason = t["reason"].as_str().unwrap();
        assert!(
            reason.starts_with("|v| = ") && reason.contains("max_speed"),
            "{t}"
        );
        // The report's table shows this time.
        let scenario = t["scenario"].as_str().unwrap();
        let row = md
            .lines()
            .find(|l| l.starts_with(&format!("| {scenario} |")))
            .unwrap_or_else(|| panic!("no row for {scenario}:\n{md}"));
        assert!(row.contains(&format!("diverges at t = {time} s")), "{row}");
        md_rows += 1;
    }
    assert_eq!(md_rows, 2, "one Table 2 run per experiment");
    // The program's own formula agrees with the ZOH computed here at other sample times too.
    for h in [1e-4, 1e-3, 1e-2] {
        let (phi, gamma) = paper_velocity_zoh(h);
        let ours = (1.0 + phi) / gamma;
        let program = sampled_kp_limit(PAPER_A1, PAPER_B1, h);
        assert!(
            (program - ours).abs() < 1e-9 * ours,
            "h = {h}: {program} vs {ours}"
        );
    }

    // Every tuned run: ISE_v and ISE_θ at or above their sampling floors, and their sum is
    // the best cost the PSO found (re-simulated by `tune`); the table shows the paper's values.
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4, "{runs:?}");
    for r in runs {
        let v = r["ise_v"].as_f64().unwrap();
        let theta = r["ise_theta"].as_f64().unwrap();
        // The first sample's velocity error v_d − 0 cannot be removed: ISE_v ≥ v_d²·h.
        assert!(v >= 0.25 * 0.25 * H * (1.0 - 1e-12), "{r}");
        assert!(
            theta >= ise_theta_floor(r["scenario"].as_str().unwrap()) * (1.0 - 1e-12),
            "{r}"
        );
        let dir = Path::new(r["dir"].as_str().unwrap());
        let summary = json(&dir.join("summary.json"));
        assert_eq!(summary["best_cost_reproduced"], true, "{summary}");
        let best = summary["best_cost"].as_f64().unwrap();
        assert!((v + theta - best).abs() <= 1e-12 * best, "{r} vs {summary}");
        if r["mode"] == "pid" {
            assert_eq!(r["gains"]["lambda_v"], 1.0, "integer PID: λ = μ = 1: {r}");
            assert_eq!(r["gains"]["mu_theta"], 1.0, "{r}");
        }
    }
    // The paper's ISE_v / ISE_θ (its Tables for the circular and linear experiments).
    assert!(
        md.contains("| circular | 1.300e-3 / 1.000e-3 | diverges at t = "),
        "{md}"
    );
    assert!(
        md.contains("| linear | 1.000e-3 / 4.500e-3 | diverges at t = "),
        "{md}"
    );
    // The ratio in the summary is the ratio of the medians of the runs (one seed each).
    for s in j["summary"].as_array().unwrap() {
        let cost = |mode: &str| {
            runs.iter()
                .find(|r| r["mode"] == mode && r["scenario"] == s["scenario"])
                .map(|r| r["ise_v"].as_f64().unwrap() + r["ise_theta"].as_f64().unwrap())
                .unwrap()
        };
        let ratio = s["ise_ratio_fopid_over_pid"].as_f64().unwrap();
        assert!(
            (ratio - cost("fopid") / cost("pid")).abs() < 1e-12 * ratio,
            "{s}"
        );
    }
    assert!(md.contains("## FOPID vs integer PID"));
    assert!(out.join("plots/paper_circular_convergence.svg").is_file());

    // Again: everything is finished, nothing is tuned, the runs are the same.
    let o = fopid(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let again = String::from_utf8_lossy(&o.stdout).into_owned();
    assert_eq!(again.matches("] paper ").count(), 0, "{again}");
    assert_eq!(json(&out.join("reproduction.json"))["runs"], j["runs"]);

    // Another budget into the same directory is refused, naming the run.
    let mut other = args.clone();
    let i = other.iter().position(|a| *a == "48").unwrap();
    other[i] = "8";
    let o = fopid(&other);
    let e = String::from_utf8_lossy(&o.stderr);
    assert!(!o.status.success() && e.contains("tuned with"), "{e}");
}

#[test]
fn bad_reproduce_arguments_are_clear_errors() {
    let tmp = tempfile::tempdir().unwrap();
    let d = tmp.path().to_str().unwrap();
    for (extra, expect) in [
        (&["--plants", "mars"][..], "unknown plant \"mars\""),
        (
            &["--scenarios", "slalom"][..],
            "not one of the paper's experiments",
        ),
        (&["--seeds", "0"][..], "seeds must be at least 1"),
    ] {
        let mut a = vec!["reproduce", "--out", d];
        a.extend(extra);
        let o = fopid(&a);
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(!o.status.success() && e.contains(expect), "{extra:?}: {e}");
    }
}

#[test]
fn spread_is_median_and_range() {
    let s = spread(&[3.0, 1.0, 2.0]).unwrap();
    assert_eq!((s.median, s.min, s.max, s.n), (2.0, 1.0, 3.0, 3));
    assert_eq!(spread(&[4.0, 1.0, 3.0, 2.0]).unwrap().median, 2.5);
    assert!(spread(&[]).is_none());
    assert!(spread(&[1.0, f64::NAN]).is_none());
}

/// The limits study's velocity bound is the sampled P limit of the motor-driven plant: a P
/// loop on the paper plant with the example motor (supply and current limit lifted, so the
/// loop is linear) settles just below it and grows just above it.
#[test]
fn the_limits_studys_velocity_bound_is_the_sampled_stability_limit() {
    use fopid_robot::plant::{InitialState, PaperRobot, Plant};
    use fopid_robot::scenario::PlantKind;
    use fopid_studies::reproduction::{Study, experiment_scenario};
    let (text, scenario) =
        experiment_scenario("circular", PlantKind::Paper, Study::Limits).unwrap();
    assert!(text.contains("[robot.motor]") && text.contains("effort_weight"));
    let motor = scenario.robot.motor.expect("the limits study has motors");
    let pso = scenario.pso.clone().unwrap();
    assert!(pso.cost_function().effort_weight > 0.0);
    let kp_limit = pso.bounds["kp_v"][1];
    let linear = fopid_robot::plant::RobotParameters {
        motor: Some(rapier_world::DcMotor {
            v_max: 1e9,
            current_limit: f64::INFINITY,
            inductance: 0.0,
            ..motor
        }),
        ..scenario.robot
    };
    // The step-to-step change of the error at the end: the pole Φ − Γ Kp near −1 makes the
    // error alternate; inside the unit circle the alternation dies out (the error settles at
    // the P loop's offset), outside it grows.
    let error_after = |kp: f64| {
        let mut robot = PaperRobot::new(linear, InitialState::default()).unwrap();
        let (mut e, mut change) = (0.0, 0.0);
        for _ in 0..2000 {
            let next = 0.1 - robot.outputs().v;
            change = next - e;
            e = next;
            robot.advance(kp * e, kp * e, H).unwrap();
        }
        f64::abs(change)
    };
    assert!(
        error_after(0.98 * kp_limit) < 1e-3,
        "{}",
        error_after(0.98 * kp_limit)
    );
    assert!(
        error_after(1.02 * kp_limit) > 1.0,
        "{}",
        error_after(1.02 * kp_limit)
    );
}

#[test]
fn the_limits_study_reports_robustness_and_keeps_its_own_directory() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("limits");
    let out_s = out.to_str().unwrap();
    let args = [
        "reproduce",
        "--limits",
        "--plants",
        "paper",
        "--scenarios",
        "circular",
        "--seeds",
        "1",
        "--particles",
        "4",
        "--iterations",
        "2",
        "--out",
        out_s,
    ];
    let o = fopid(&args);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let md = std::fs::read_to_string(out.join("reproduction.md")).unwrap();
    assert!(md.contains("Robustness under the limits"), "{md}");
    assert!(
        md.contains("| paper | circular | FOPID |") && md.contains("| paper | circular | PID |")
    );
    for mode in ["fopid", "pid"] {
        let run = out.join(format!("runs/paper/circular/{mode}/seed0"));
        let r = json(&run.join("robustness.json"));
        assert_eq!(r["monte_carlo"]["draws"].as_array().unwrap().len(), 10);
        assert!(run.join("robustness.svg").exists());
        // The cost the PSO minimised is J, not the ISE: its parts are in the summary.
        let s = json(&run.join("summary.json"));
        let parts = &s["cost"];
        let j = parts["total"].as_f64().unwrap();
        assert_eq!(s["best_cost"].as_f64().unwrap(), j);
        let ise = s["ise_v"].as_f64().unwrap() + s["ise_theta"].as_f64().unwrap();
        assert!(j > ise && parts["effort"].as_f64().unwrap() > 0.0, "{s}");
    }
    // The paper's study refuses this directory, and the limits study refuses the paper's.
    let o = fopid(&[
        "reproduce",
        "--report-only",
        "--plants",
        "paper",
        "--out",
        out_s,
    ]);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("holds the limits study"));
}
