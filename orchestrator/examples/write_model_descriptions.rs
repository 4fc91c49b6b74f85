//! Rewrites the checked-in model descriptions in `modelDescription/` from the code (the
//! variable tables are the one source of truth): `FopidController.xml` (FMI 2.0),
//! `FopidController.fmi3.xml` (FMI 3.0), and `Navigator.xml` and `RobotWorld.xml` as the
//! packager writes them for the default scenario `square_obstacles`.
//!
//! `cargo run --release -p fopid-orchestrator --example write_model_descriptions`
//!
//! The golden-file tests (`fmu/tests/model_description.rs`,
//! `fmu/tests/fmi3_model_description.rs`, `orchestrator/tests/model_descriptions.rs`) only
//! compare, so a change to a description is always a deliberate run of this command.

use fopid_robot::scenario::Scenario;
use fopid_ssp::package;
use fopid_test_support::workspace_root;

/// The scenario the checked-in Navigator and RobotWorld descriptions are for (`fopid fmu`'s
/// default).
const DEFAULT_SCENARIO: &str = "square_obstacles";

fn main() -> anyhow::Result<()> {
    let scenario = Scenario::load(DEFAULT_SCENARIO)?;
    let files = [
        (
            "FopidController.xml",
            fopid_fmu::model_description::model_description(),
        ),
        (
            "FopidController.fmi3.xml",
            fopid_fmu::model_description::fmi3_model_description(),
        ),
        ("Navigator.xml", package::navigator_description(&scenario)?),
        (
            "RobotWorld.xml",
            package::robot_world_description(&scenario)?,
        ),
    ];
    let dir = workspace_root().join("modelDescription");
    for (file, xml) in files {
        let path = dir.join(file);
        std::fs::write(&path, xml)?;
        println!("wrote {}", path.display());
    }
    Ok(())
}
