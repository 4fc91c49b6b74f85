//! `fopid check`: a scenario validated without a run, and printed as a run uses it. The printed
//! file is the same run: simulated, it writes the trajectory of the original byte for byte.
use crate::common::{fails_naming, fopid_ok, simulate_ok, stderr, temp_file, write_file};
use fopid_robot::scenario::{PlantKind, Scenario};

/// The trajectory.csv of `fopid simulate --scenario FILE EXTRA --in-process`.
fn trajectory(scenario: &str, extra: &[&str], out: &std::path::Path) -> Vec<u8> {
    simulate_ok(scenario, &[extra, &["--in-process"]].concat(), out);
    std::fs::read(out.join("trajectory.csv")).unwrap()
}

/// The minimal scenario (both plants) and a built-in with a gains file: what `fopid check`
/// prints loads, is what the library resolves, and runs exactly as the original (every
/// default filled in changes nothing); the warnings go to stderr, the TOML alone to stdout.
#[test]
fn check_prints_the_scenario_a_run_uses_and_it_runs_the_same() {
    let (tmp, minimal) = temp_file("minimal.toml", super::minimal::MINIMAL);
    let gains = write_file(
        tmp.path(),
        "gains.toml",
        "[velocity]\nKp = 20.0\nKi = 50.0\n[azimuth]\nKp = 10.0\nKd = 1.0\n",
    );
    let cases: [(&str, &[&str]); 3] = [
        (&minimal, &["--plant", "paper"]),
        (&minimal, &["--plant", "rapier"]),
        ("circular", &["--plant", "rapier", "--gains", &gains]),
    ];
    for (i, (scenario, extra)) in cases.into_iter().enumerate() {
        let o = fopid_ok(&[&["check", scenario], extra].concat());
        let printed = String::from_utf8(o.stdout).unwrap();
        let resolved = write_file(tmp.path(), &format!("resolved{i}.toml"), &printed);
        // The library's resolved scenario, read back from what was printed.
        let mut expected = Scenario::load(scenario).unwrap();
        expected.plant = if extra.contains(&"rapier") {
            PlantKind::Rapier
        } else {
            PlantKind::Paper
        };
        if extra.contains(&"--gains") {
            let g = fopid_robot::gains::GainsFile::load(std::path::Path::new(&gains)).unwrap();
            expected = expected.with_gains(&g);
        }
        assert_eq!(
            Scenario::from_toml(&printed, "printed").unwrap(),
            expected.resolved("x").unwrap(),
            "{scenario} {extra:?}"
        );
        let e = stderr(&fopid_ok(&[&["check", scenario], extra].concat()));
        if scenario == minimal {
            assert!(e.contains("no gains for the velocity loop"), "{e}");
        } else {
            assert_eq!(e, "", "{scenario}");
        }
        // The same run: the printed file alone against the original with its options.
        let a = trajectory(scenario, extra, &tmp.path().join(format!("a{i}")));
        let b = trajectory(&resolved, &[], &tmp.path().join(format!("b{i}")));
        assert!(
            a == b,
            "{scenario} {extra:?}: the resolved file runs differently"
        );
    }
}

/// An invalid scenario fails as `fopid simulate` would, naming the key, and prints nothing on
/// stdout; `--defaults` prints the defaults table of docs/scenarios.md.
#[test]
fn check_refuses_a_bad_scenario_and_prints_the_defaults_table() {
    let (_tmp, bad) = temp_file(
        "bad.toml",
        super::minimal::MINIMAL.replace("duration = 60.0", "duration = 60.0\nstep = 0.01"),
    );
    let e = fails_naming(&["check", &bad], &["step", "line 3"]);
    assert!(!e.contains("panicked"), "{e}");
    let o = crate::common::fopid(&["check", &bad]);
    assert!(o.stdout.is_empty());
    let o = fopid_ok(&["check", "--defaults"]);
    assert_eq!(
        String::from_utf8(o.stdout).unwrap(),
        fopid_robot::scenario_defaults::defaults_table()
    );
}
