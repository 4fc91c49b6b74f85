//! The Monte-Carlo robustness test and `fopid robustness`: draws reproducible whatever the
//! thread count and the number of draws, a zero spread giving the nominal run exactly, the
//! factors inside their range, and the command's files and errors.
use crate::common::{fails_naming, fopid_ok, json};

use fopid_robot::scenario::{ResolvedScenario, Scenario};
use fopid_studies::loop_robustness::{MonteCarlo, Outcome};

fn short_circular() -> ResolvedScenario {
    let mut s = Scenario::load("circular").unwrap();
    s.duration = 5.0;
    s.resolve("circular").unwrap()
}

fn in_pool<T: Send>(threads: usize, f: impl FnOnce() -> T + Send) -> T {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
        .install(f)
}

#[test]
fn draws_are_reproducible_and_a_zero_spread_is_the_nominal_run() {
    let study = |draws, spread| MonteCarlo {
        resolved: short_circular(),
        draws,
        spread,
        seed: 7,
    };
    let one = in_pool(1, || study(4, 0.2).run_all().unwrap());
    let two = in_pool(2, || study(4, 0.2).run_all().unwrap());
    assert_eq!(one, two);
    // Draw i does not depend on how many draws there are.
    let fewer = study(2, 0.2).run_all().unwrap();
    assert_eq!(fewer.draws[..], one.draws[..2]);
    for d in &one.draws {
        assert!(
            d.factors[..5].iter().all(|f| (0.8..=1.2).contains(f)),
            "{d:?}"
        );
        assert_eq!(d.factors[5..], [1.0, 1.0], "no motor: its constants stay");
        assert!(d.factors[..5].iter().any(|&f| f != 1.0));
        assert_eq!(d.outcome, Outcome::Passed, "{d:?}");
    }
    let ises: Vec<f64> = one.draws.iter().map(|d| d.ise).collect();
    assert!(
        ises.iter().any(|&i| i != one.nominal_ise),
        "the parameters changed nothing"
    );
    // With no spread every draw is the nominal robot: the same run to the bit.
    let fixed = study(3, 0.0).run_all().unwrap();
    for d in &fixed.draws {
        assert_eq!(d.ise.to_bits(), fixed.nominal_ise.to_bits());
    }
    assert_eq!(fixed.spread.as_ref().unwrap().max_over_nominal, 1.0);
    // Bad settings are named.
    let e = study(3, 1.5).run_all().unwrap_err().to_string();
    assert!(e.contains("spread = 1.5"), "{e}");
    let e = study(0, 0.1).run_all().unwrap_err().to_string();
    assert!(e.contains("draws"), "{e}");
}

#[test]
fn the_robustness_command_writes_its_table_json_and_plot() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("r");
    let out_s = out.to_str().unwrap();
    let o = fopid_ok(&[
        "robustness",
        "--scenario",
        "circular",
        "--draws",
        "3",
        "--out",
        out_s,
    ]);
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("| Velocity |") && text.contains("| Azimuth |"),
        "{text}"
    );
    let report = json(&out.join("robustness.json"));
    assert_eq!(report["monte_carlo"]["draws"].as_array().unwrap().len(), 3);
    assert!(
        report["continuous_margins"][1]["phase_margin_deg"]
            .as_f64()
            .is_some()
    );
    assert!(report["sampled_margins"][1]["stable"].as_bool().unwrap());
    let table = std::fs::read_to_string(out.join("robustness.md")).unwrap();
    assert!(
        table.contains("| Azimuth |") && table.contains("Monte-Carlo"),
        "{table}"
    );
    let csv = std::fs::read_to_string(out.join("draws.csv")).unwrap();
    assert_eq!(csv.lines().count(), 4, "{csv}");
    assert!(csv.starts_with("draw,M,Iv,Iw,c,mu,"));
    let svg = std::fs::read_to_string(out.join("robustness.svg")).unwrap();
    assert!(svg.contains("<svg") && svg.contains("nominal parameters"));
    // The frequency pictures and their table: each loop's rows end at the Nyquist limit
    // π/Ts (Ts = 1 ms), and |S| = 1/|1 + L|, |T| = |L|/|1 + L| of the tabulated L. (The
    // values themselves are checked against python-control in tests/python.)
    for (name, needle) in [
        ("bode_velocity.svg", "Nyquist limit"),
        ("bode_azimuth.svg", "phase margin PM"),
        ("nyquist_velocity.svg", "critical point"),
        ("nyquist_azimuth.svg", "Ms circle"),
    ] {
        let svg = std::fs::read_to_string(out.join(name)).unwrap();
        assert!(svg.contains("<svg") && svg.contains(needle), "{name}");
    }
    let table = std::fs::read_to_string(out.join("frequency_response.csv")).unwrap();
    let mut lines = table.lines();
    assert_eq!(
        lines.next(),
        Some("omega,loop,re_L,im_L,mag_L_db,phase_L_deg,mag_S,mag_T")
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    for which in ["velocity", "azimuth"] {
        let last = rows.iter().rfind(|r| r[1] == which).unwrap();
        let omega: f64 = last[0].parse().unwrap();
        assert!(
            (omega * 1e-3 / std::f64::consts::PI - 1.0).abs() < 1e-12,
            "{last:?}"
        );
    }
    for r in &rows {
        let v: Vec<f64> = [2, 3, 6, 7]
            .iter()
            .map(|&i| r[i].parse().unwrap())
            .collect();
        let (l, one_plus) = (v[0].hypot(v[1]), (1.0 + v[0]).hypot(v[1]));
        assert!((v[2] * one_plus - 1.0).abs() < 1e-12, "{r:?}");
        assert!((v[3] * one_plus / l - 1.0).abs() < 1e-12, "{r:?}");
    }
    let bad = dir.path().join("bad");
    fails_naming(
        &[
            "robustness",
            "--scenario",
            "circular",
            "--spread",
            "1.5",
            "--out",
            bad.to_str().unwrap(),
        ],
        &["spread = 1.5"],
    );
    assert!(!bad.exists(), "nothing is written for a refused study");
}
