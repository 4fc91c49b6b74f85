//! The checked-in `modelDescription/Navigator.xml` and `modelDescription/RobotWorld.xml` are
//! exactly what the packager writes for the default scenario `square_obstacles`
//! ([`package::navigator_description`], [`package::robot_world_description`]: the models'
//! variable tables are the one source of truth). A difference fails; regenerate the files with
//! `cargo run --release -p fopid-orchestrator --example write_model_descriptions`.

use crate::common::assert_contains_all;
use fopid_robot::scenario::Scenario;
use fopid_ssp::package;
use fopid_test_support::fmu::{REGENERATE_MODEL_DESCRIPTIONS, assert_equals_checked_in};

/// The scenario the checked-in descriptions are for (`fopid fmu`'s default).
const DEFAULT_SCENARIO: &str = "square_obstacles";

fn check(file: &str, generated: &str) {
    assert_equals_checked_in(
        &format!("modelDescription/{file}"),
        generated,
        REGENERATE_MODEL_DESCRIPTIONS,
    );
}

fn scenario() -> Scenario {
    Scenario::load(DEFAULT_SCENARIO).unwrap()
}

#[test]
fn checked_in_navigator_description_equals_the_generated_one() {
    let xml = package::navigator_description(&scenario()).unwrap();
    // Independent of the generator: the connections RobotWorld → Navigator are name to name,
    // and the Navigator's outputs are direct feedthrough.
    let needles = [
        r#"name="x" valueReference="10""#,
        r#"name="scan_index" valueReference="18""#,
        r#"name="range_0" valueReference="1000""#,
        r#"name="v_d" valueReference="200""#,
        r#"name="theta_d" valueReference="201""#,
        r#"name="unreachable" valueReference="204""#,
        r#"name="scenario" valueReference="130""#,
        r#"dependenciesKind="dependent"#,
    ];
    assert_contains_all(&xml, &needles, "the description");
    check("Navigator.xml", &xml);
}

#[test]
fn checked_in_robot_world_description_equals_the_generated_one() {
    let xml = package::robot_world_description(&scenario()).unwrap();
    check("RobotWorld.xml", &xml);
}
