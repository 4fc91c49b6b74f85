//! The `fopid navbench` command line: bad input refused with the reason, one world run end to
//! end with every file written.

use fopid_navigation::MapSource;
use fopid_robot::scenario::Scenario;
use fopid_studies::navbench::generate;
use fopid_studies::navbench::{self, RobotClass, Tier};

use crate::common;

#[test]
fn cli_rejects_bad_input_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().to_str().unwrap();
    for (args, want) in [
        (
            vec!["--worlds", "0"],
            "invalid value '0' for '--worlds <N>'",
        ),
        (
            vec!["--tiers", "pillars,caves"],
            "invalid value 'caves' for '--tiers",
        ),
        (vec!["--modes", "known,known"], "mode known is given twice"),
        (
            vec!["--classes", "disc,box,disc"],
            "class disc is given twice",
        ),
    ] {
        let mut all = vec!["navbench", "--out", out];
        all.extend(args);
        let o = common::fopid(&all);
        assert!(!o.status.success(), "{all:?}");
        let e = common::stderr(&o);
        assert!(e.contains(want), "{all:?}: {e}");
    }
}

/// One world end to end through the command line: the files, the summary, and the written
/// scenario equal to the library's.
#[test]
fn cli_runs_one_world_and_writes_every_file() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("bench");
    let o = common::fopid(&[
        "navbench",
        "--worlds",
        "1",
        "--tiers",
        "mixed",
        "--classes",
        "disc",
        "--modes",
        "known",
        "--threads",
        "1",
        "--seed",
        "7",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", common::stderr(&o));
    let stdout = String::from_utf8_lossy(&o.stdout);
    assert!(
        stdout.contains("navbench: 1 runs of 1 worlds (seed 7)"),
        "{stdout}"
    );
    assert!(stdout.contains("disc  known"), "{stdout}");
    let json = common::json(&out.join("navbench.json"));
    assert_eq!(json["runs"][0]["world"], "disc-mixed-000");
    assert_eq!(json["request"]["seed"], 7);
    let world = generate::generate(RobotClass::Disc, Tier::Mixed, 7, 0).unwrap();
    let file = out.join("worlds/navbench-disc-mixed-000-known.toml");
    let s = Scenario::load(file.to_str().unwrap()).unwrap();
    let want = navbench::scenario_for(&world, MapSource::Known, &navbench::template().unwrap());
    assert_eq!(s, want.unwrap());
    assert!(out.join("navbench.md").exists() && out.join("contact_sheet.svg").exists());
}
