//! `[pso.robustness]`: robustness specs of the sampled loops as tuning constraints, checked
//! before each candidate's run. A tune under specs returns gains that meet them when
//! `fopid robustness` re-checks the gains file (the same sampled analysis, computed again from
//! the gains alone); unknown keys are refused by name; a resume with other specs is refused.
use crate::common::{fails_naming, fopid_ok, json, temp_file, write_file};

/// The circular scenario (paper plant), 10 s, with a box around stable gains and `specs`.
fn circular_with(specs: &str) -> String {
    let circular = std::fs::read_to_string(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/scenarios/circular.toml"
    ))
    .unwrap()
    .replace("duration = 60.0", "duration = 10.0");
    format!(
        "{circular}\n[pso]\nconstraints = \"reject\"\n\n[pso.bounds]\n\
         kp_v = [0.0, 600.0]\nki_v = [0.0, 300.0]\nkd_v = [0.0, 1.0]\n\
         lambda_v = [0.5, 1.2]\nmu_v = [0.5, 1.2]\nkp_theta = [0.0, 50.0]\n\
         ki_theta = [0.0, 10.0]\nkd_theta = [0.0, 5.0]\nlambda_theta = [0.5, 1.2]\n\
         mu_theta = [0.5, 1.2]\n\n[pso.robustness]\n{specs}\n"
    )
}

const SPECS: &str = "pm_min = 45.0\nms_max = 1.4\nno_conditional_stability = true";

#[test]
fn a_tune_under_robustness_specs_returns_gains_that_meet_them() {
    let (dir, scenario) = temp_file("circular_specs.toml", circular_with(SPECS));
    let out = dir.path().join("tune");
    let tune = [
        "tune",
        "--scenario",
        &scenario,
        "--particles",
        "10",
        "--iterations",
        "10",
        "--method",
        "4",
        "--seed",
        "0",
        "--threads",
        "2",
        "--out",
        out.to_str().unwrap(),
    ];
    let o = fopid_ok(&tune);
    let text = String::from_utf8_lossy(&o.stdout);
    println!("{text}");
    // Candidates that violate a spec fail before their run, named by spec.
    assert!(text.contains("robustness spec violated"), "{text}");
    let gains = out.join("gains.toml");
    let rob = dir.path().join("robustness");
    fopid_ok(&[
        "robustness",
        "--scenario",
        &scenario,
        "--gains",
        gains.to_str().unwrap(),
        "--draws",
        "1",
        "--out",
        rob.to_str().unwrap(),
    ]);
    let report = json(&rob.join("robustness.json"));
    for m in report["sampled_margins"].as_array().unwrap() {
        println!(
            "{}: PM {}°, Ms {}, lower GM {}",
            m["loop"], m["phase_margin_deg"], m["sensitivity_peak"], m["lower_gain_margin"]
        );
        assert_eq!(m["stable"], true, "{m}");
        assert!(m["phase_margin_deg"].as_f64().unwrap() >= 45.0, "{m}");
        assert!(m["sensitivity_peak"].as_f64().unwrap() <= 1.4, "{m}");
        assert!(m["lower_gain_margin"].is_null(), "{m}");
    }
    // Stable sampled, the tuned gains run to the end.
    assert_eq!(report["monte_carlo"]["failures"], 0, "{report}");

    // A resume with other specs belongs to another problem.
    let other = write_file(
        dir.path(),
        "circular_other_specs.toml",
        circular_with("pm_min = 45.0\nms_max = 1.5\nno_conditional_stability = true"),
    );
    let mut resume = tune.to_vec();
    resume[2] = &other;
    resume.push("--resume");
    fails_naming(&resume, &["robustness_specs", "ms_max"]);
}

#[test]
fn unknown_robustness_spec_keys_are_refused_by_name() {
    let (dir, scenario) = temp_file(
        "bad_specs.toml",
        circular_with("pm_min = 45.0\ngain_margin = 6.0"),
    );
    let out = dir.path().join("out");
    fails_naming(
        &[
            "tune",
            "--scenario",
            &scenario,
            "--iterations",
            "1",
            "--out",
            out.to_str().unwrap(),
        ],
        &["gain_margin"],
    );
}
