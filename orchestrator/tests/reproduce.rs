//! `fopid reproduce` with a tiny budget on the paper's plant: the report and its numbers
//! against independent truths (the sampling floor of ISE_v, the analytic sampled stability
//! limit, the paper's values), resuming, and bad arguments.
use std::path::Path;
use std::process::{Command, Output};

use fopid_orchestrator::cli::reproduce::{sampled_kp_limit, spread};

fn fopid(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_fopid"))
        .args(args)
        .env("RUST_BACKTRACE", "0")
        .output()
        .expect("fopid runs")
}

fn json(path: &Path) -> serde_json::Value {
    serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap()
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
    // Table 2 diverges at the second step in both experiments (docs/scenarios.md), and the
    // report's stability limit is the analytic one for the paper's robot: a1 ≈ −2.693,
    // b1 ≈ 0.824 (DESIGN.md) give (1 + Φ)/Γ ≈ 1213 at 1 ms.
    for t in j["table2"].as_array().unwrap() {
        assert_eq!(t["diverged"], true, "{t}");
        assert!((t["time"].as_f64().unwrap() - 0.002).abs() < 1e-12, "{t}");
    }
    let limit = j["sampled_kp_limit_paper_robot_1ms"].as_f64().unwrap();
    assert!((limit - sampled_kp_limit(-2.693, 0.824, 1e-3)).abs() < 0.01 * limit);
    assert!((limit - 1213.0).abs() < 5.0, "{limit}");

    // Every tuned run: ISE_v at or above the sampling floor v_d²·h = 0.25²·1e-3 (the first
    // sample's error cannot be removed), and the table shows the paper's values.
    let runs = j["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4, "{runs:?}");
    for r in runs {
        let v = r["ise_v"].as_f64().unwrap();
        assert!(v >= 0.25 * 0.25 * 1e-3 * (1.0 - 1e-12), "{r}");
        assert!(r["ise_theta"].as_f64().unwrap() >= 0.0);
        if r["mode"] == "pid" {
            assert_eq!(r["gains"]["lambda_v"], 1.0, "integer PID: λ = μ = 1: {r}");
            assert_eq!(r["gains"]["mu_theta"], 1.0, "{r}");
        }
    }
    assert!(
        md.contains("| circular | 1.300e-3 / 1.000e-3 | diverges at t = 0.002 s"),
        "{md}"
    );
    assert!(md.contains("| linear | 1.000e-3 / 4.500e-3 |"), "{md}");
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
        (&["--seeds", "0"][..], "--seeds must be at least 1"),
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
