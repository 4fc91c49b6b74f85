//! The checked-in `modelDescription/Navigator.xml` and `modelDescription/RobotWorld.xml` are
//! exactly what the packager writes for the default scenario `square_obstacles`
//! ([`package::navigator_description`], [`package::robot_world_description`]: the models'
//! variable tables are the one source of truth). Regenerate with
//! `UPDATE_MODEL_DESCRIPTION=1 cargo test --release -p fopid-orchestrator --test
//! model_descriptions`.

use std::path::PathBuf;

use fopid_robot::scenario::Scenario;
use fopid_ssp::package;

/// The scenario the checked-in descriptions are for (`fopid fmu`'s default).
const DEFAULT_SCENARIO: &str = "square_obstacles";

fn checked_in_path(file: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("..")
        .join("modelDescription")
        .join(file)
}

fn check(file: &str, generated: &str) {
    let path = checked_in_path(file);
    let hint = "regenerate it with: UPDATE_MODEL_DESCRIPTION=1 cargo test --release -p \
                fopid-orchestrator --test model_descriptions";
    if std::env::var_os("UPDATE_MODEL_DESCRIPTION").is_some_and(|v| v == "1") {
        std::fs::write(&path, generated).unwrap_or_else(|e| panic!("write {file}: {e}"));
    }
    let checked_in = std::fs::read_to_string(&path)
        .unwrap_or_else(|e| panic!("cannot read {}: {e}\n{hint}", path.display()));
    if checked_in != generated {
        let first_difference = checked_in
            .lines()
            .zip(generated.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b)
            .map(|(i, (a, b))| format!("line {}:\n  checked in: {a}\n  generated:  {b}", i + 1))
            .unwrap_or_else(|| {
                format!(
                    "one is a prefix of the other ({} vs {} lines)",
                    checked_in.lines().count(),
                    generated.lines().count()
                )
            });
        panic!(
            "{} differs from the generated model description; first difference at \
             {first_difference}\n{hint}",
            path.display()
        );
    }
}

fn scenario() -> Scenario {
    Scenario::load(DEFAULT_SCENARIO).unwrap()
}

#[test]
fn checked_in_navigator_description_equals_the_generated_one() {
    let xml = package::navigator_description(&scenario()).unwrap();
    // Independent of the generator: the connections RobotWorld → Navigator are name to name,
    // and the Navigator's outputs are direct feedthrough.
    for needle in [
        r#"name="x" valueReference="10""#,
        r#"name="scan_index" valueReference="18""#,
        r#"name="range_0" valueReference="1000""#,
        r#"name="v_d" valueReference="200""#,
        r#"name="theta_d" valueReference="201""#,
        r#"name="unreachable" valueReference="204""#,
        r#"name="scenario" valueReference="130""#,
        r#"dependenciesKind="dependent"#,
    ] {
        assert!(xml.contains(needle), "{needle} not in the description");
    }
    check("Navigator.xml", &xml);
}

#[test]
fn checked_in_robot_world_description_equals_the_generated_one() {
    let xml = package::robot_world_description(&scenario()).unwrap();
    check("RobotWorld.xml", &xml);
}
