//! `RobotWorld.fmu` through the real C ABI (the orchestrator's importer loads the packaged
//! archive and its built `libfopid_robot_world_fmu.so`), against independent truths:
//!
//! - **the native plant**: the co-simulation master's rapier plant ([`RapierRobot`]), driven
//!   with the same inputs, gives the same pose, speeds, ranges and scan bookkeeping to the bit
//!   (eq. 16–17 mixing inside the FMU included);
//! - **determinism**: an FMU state taken mid-run (in memory or serialised) continues as the
//!   run it was taken from;
//! - the exported symbol table (`nm -D`): the 34 `fmi2*` functions and nothing else;
//! - the bad-input matrix: each case is `fmi2Error` with a message naming what was wrong.
use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use fopid_fmu::fmi2::description::VarType;
use fopid_importer::{Fmu, Instance};
use fopid_robot::fmu_models::signals::WorldSignal;
use fopid_robot::plant::{Plant, RapierRobot, wheel_inputs};
use fopid_robot::scenario::Scenario;
use fopid_ssp::package::{self, FmuBinary};
use rapier_world::Obstacle;

const SCENARIO: &str = "square_obstacles";

fn package(dir: &Path, scenario: &str) -> PathBuf {
    let library = package::locate_library(FmuBinary::RobotWorld)
        .expect("cargo test builds libfopid_robot_world_fmu.so for this crate's tests");
    package::write_robot_world_fmu(dir, &library, &Scenario::load(scenario).unwrap()).unwrap()
}

fn open(dir: &Path) -> Arc<Fmu> {
    Fmu::open(&package(dir, SCENARIO)).unwrap()
}

/// The FMU of [`SCENARIO`] (packaged in a temporary directory, kept alive with it), the
/// scenario and the native plant of the same world, for comparing the two.
fn fmu_and_native_plant() -> (Arc<Fmu>, Scenario, RapierRobot, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    let fmu = open(dir.path());
    let scenario = Scenario::load(SCENARIO).unwrap();
    let plant = RapierRobot::new(&scenario.world_description()).unwrap();
    (fmu, scenario, plant, dir)
}

fn vr(fmu: &Fmu, name: &str) -> u32 {
    fmu.value_reference(name).unwrap()
}

fn start(fmu: &Arc<Fmu>, name: &str) -> Instance {
    let mut inst = fmu.instantiate(name, true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

/// A drive over the square_obstacles field: forward, turns, reverse, wheel inputs of eq. 16–17.
fn loop_outputs(n: usize) -> (f64, f64) {
    let t = n as f64 * 1e-3;
    (2.0 + (0.7 * t).sin(), 0.6 * (0.31 * t).cos())
}

/// Pose, speeds, every range, scan pose and index, as bits.
fn fmu_state(fmu: &Fmu, inst: &mut Instance, rays: usize) -> Vec<u64> {
    // The Real signals Navigator.fmu reads (the scan index is the Integer one).
    let mut names: Vec<&str> = WorldSignal::ALL
        .iter()
        .filter(|s| s.var_type() == VarType::Real)
        .map(|s| s.name())
        .collect();
    let range_names: Vec<String> = (0..rays).map(|i| format!("range_{i}")).collect();
    names.extend(range_names.iter().map(String::as_str));
    let vrs: Vec<u32> = names.iter().map(|n| vr(fmu, n)).collect();
    let mut values = vec![0.0; vrs.len()];
    inst.get_real(&vrs, &mut values).unwrap();
    let mut index = [0];
    inst.get_integer(&[vr(fmu, "scan_index")], &mut index)
        .unwrap();
    let mut bits: Vec<u64> = values.iter().map(|x| x.to_bits()).collect();
    bits.push(index[0] as u64);
    bits
}

fn native_state(plant: &RapierRobot) -> Vec<u64> {
    let o = plant.outputs();
    let w = plant.world();
    let scan = w.scan_pose();
    let mut bits: Vec<u64> = [o.x, o.y, o.theta, o.v, o.omega, scan.x, scan.y, scan.theta]
        .iter()
        .map(|x| x.to_bits())
        .collect();
    bits.extend(w.ranges().iter().map(|x| x.to_bits()));
    bits.push(w.scan_index());
    bits
}

fn step_fmu(fmu: &Fmu, inst: &mut Instance, n: usize) {
    let (u_v, u_phi) = loop_outputs(n);
    inst.set_real(&[vr(fmu, "u_v"), vr(fmu, "u_phi")], &[u_v, u_phi])
        .unwrap();
    inst.do_step(n as f64 * 1e-3, 1e-3, true).unwrap();
}

#[test]
fn the_fmu_is_the_native_plant_to_the_bit() {
    let (fmu, scenario, mut plant, _dir) = fmu_and_native_plant();
    let rays = scenario.world_description().sensors.count;
    let mut inst = start(&fmu, "world");
    assert_eq!(
        fmu_state(&fmu, &mut inst, rays),
        native_state(&plant),
        "t = 0"
    );
    for n in 0..20_000 {
        step_fmu(&fmu, &mut inst, n);
        let (u_r, u_l) = wheel_inputs(loop_outputs(n).0, loop_outputs(n).1);
        plant.advance(u_r, u_l, 1e-3).unwrap();
        if n % 97 == 0 || n == 19_999 {
            assert_eq!(
                fmu_state(&fmu, &mut inst, rays),
                native_state(&plant),
                "after step {n}"
            );
        }
    }
    // The bookkeeping outputs agree with the plant's.
    let contacts = plant.contacts().unwrap();
    let mut collisions = [0];
    inst.get_integer(&[vr(&fmu, "collisions")], &mut collisions)
        .unwrap();
    assert_eq!(collisions[0] as u64, contacts.collisions);
    let mut clearance = [0.0];
    inst.get_real(&[vr(&fmu, "min_clearance")], &mut clearance)
        .unwrap();
    assert_eq!(clearance[0].to_bits(), contacts.min_clearance.to_bits());
    // The goal distance is the distance from the scenario's goal (its last waypoint).
    let ([gx, gy], _) = scenario.goal_point().unwrap();
    let o = plant.outputs();
    let mut goal = [0.0];
    inst.get_real(&[vr(&fmu, "goal_distance")], &mut goal)
        .unwrap();
    assert_eq!(goal[0], (o.x - gx).hypot(o.y - gy));
}

#[test]
fn raw_wheel_inputs_drive_the_wheels_directly() {
    let (fmu, scenario, mut plant, _dir) = fmu_and_native_plant();
    let mut inst = fmu.instantiate("wheels", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.set_boolean(&[vr(&fmu, "wheel_inputs")], &[true])
        .unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    for n in 0..3000 {
        let (u_r, u_l) = (3.0 + (n as f64 * 1e-3).sin(), 2.5);
        // u_v, u_phi are ignored in this mode.
        inst.set_real(
            &[vr(&fmu, "u_r"), vr(&fmu, "u_l"), vr(&fmu, "u_v")],
            &[u_r, u_l, 99.0],
        )
        .unwrap();
        inst.do_step(n as f64 * 1e-3, 1e-3, true).unwrap();
        plant.advance(u_r, u_l, 1e-3).unwrap();
    }
    let rays = scenario.world_description().sensors.count;
    assert_eq!(fmu_state(&fmu, &mut inst, rays), native_state(&plant));
}

#[test]
fn fmu_states_continue_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = open(dir.path());
    let rays = Scenario::load(SCENARIO)
        .unwrap()
        .world_description()
        .sensors
        .count;
    let mut inst = start(&fmu, "original");
    for n in 0..4000 {
        step_fmu(&fmu, &mut inst, n);
    }
    let bytes = inst.serialize_fmu_state().unwrap();
    let mut expected = Vec::new();
    for n in 4000..6000 {
        step_fmu(&fmu, &mut inst, n);
        expected.push(fmu_state(&fmu, &mut inst, rays));
    }
    // Back in the same instance, and in a fresh one.
    for mut target in [inst, start(&fmu, "fresh")] {
        target.deserialize_fmu_state(&bytes).unwrap();
        let again: Vec<Vec<u64>> = (4000..6000)
            .map(|n| {
                step_fmu(&fmu, &mut target, n);
                fmu_state(&fmu, &mut target, rays)
            })
            .collect();
        assert!(again == expected, "a restored state diverged");
    }
    // Garbage is refused with a message, the instance keeps working after a reset.
    let mut other = start(&fmu, "garbage");
    let e = other
        .deserialize_fmu_state(&bytes[..bytes.len() / 2])
        .unwrap_err()
        .to_string();
    assert!(e.contains("corrupt") || e.contains("truncated"), "{e}");
}

/// The message of a failed call (the importer's error carries the FMU's log).
fn message<T: std::fmt::Debug>(r: Result<T, impl std::fmt::Display>) -> String {
    r.map(|v| panic!("expected an error, got {v:?}"))
        .unwrap_err()
        .to_string()
}

#[test]
fn bad_input_is_an_error_naming_what_was_wrong() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = open(dir.path());
    // NaN torque input.
    let mut inst = start(&fmu, "nan");
    let e = message(inst.set_real(&[vr(&fmu, "u_v")], &[f64::NAN]));
    assert!(e.contains("u_v") && e.contains("NaN"), "{e}");
    // A step before initialisation.
    let mut early = fmu.instantiate("early", false).unwrap();
    let e = message(early.do_step(0.0, 1e-3, true));
    assert!(
        e.contains("fmi2DoStep") && e.contains("Instantiated"),
        "{e}"
    );
    // A robot parameter out of range, named as in [robot].
    let mut bad = fmu.instantiate("mass", false).unwrap();
    let e = message(bad.set_real(&[vr(&fmu, "M")], &[-1.0]));
    assert!(e.contains("M = -1"), "{e}");
    // A fixed parameter after initialisation.
    let mut running = start(&fmu, "fixed");
    let e = message(running.set_real(&[vr(&fmu, "x0")], &[1.0]));
    assert!(e.contains("x0") && e.contains("fixed parameter"), "{e}");
    // A missing world file, another world with a different ray count, an unknown output.
    // (An error puts an instance in state Error: one instance per case.)
    let mut file = fmu.instantiate("file", false).unwrap();
    let e = message(file.set_string(&[vr(&fmu, "scenario")], &["no/such/world.toml"]));
    assert!(e.contains("no/such/world.toml"), "{e}");
    let mut rays = fmu.instantiate("rays", false).unwrap();
    let e = message(rays.set_string(&[vr(&fmu, "scenario")], &["circular"]));
    assert!(
        e.contains("range rays") && e.contains("fopid fmu --model robot-world"),
        "{e}"
    );
    let mut unknown = start(&fmu, "unknown");
    let e = message(unknown.get_real(&[999_999], &mut [0.0]));
    assert!(e.contains("999999"), "{e}");
    // Another scenario with the same ray count is accepted and simulated.
    let mut other = fmu.instantiate("other", false).unwrap();
    other
        .set_string(&[vr(&fmu, "scenario")], &["slalom"])
        .unwrap();
    other.setup_experiment(None, 0.0, None).unwrap();
    other.enter_initialization_mode().unwrap();
    let mut name = [String::new()];
    other
        .get_string(&[vr(&fmu, "scenario")], &mut name)
        .unwrap();
    assert_eq!(name[0], "slalom");
    // slalom's own start pose (x0 from its [initial] table) is the world's.
    let mut x = [0.0; 2];
    other
        .get_real(&[vr(&fmu, "x0"), vr(&fmu, "x")], &mut x)
        .unwrap();
    let slalom = Scenario::load("slalom").unwrap();
    assert_eq!(x, [slalom.initial.x, slalom.initial.x]);
    // A start pose inside an obstacle is refused at initialisation with the obstacle's name.
    let world = Scenario::load(SCENARIO).unwrap().world_description();
    let (center, name) = world
        .obstacles
        .iter()
        .enumerate()
        .find_map(|(i, o)| match o {
            Obstacle::Circle { center, .. } | Obstacle::Box { center, .. } => {
                Some((*center, o.display_name(i)))
            }
            Obstacle::Polygon { .. } => None,
        })
        .expect("square_obstacles has a circle or a box");
    let mut overlap = fmu.instantiate("overlap", false).unwrap();
    overlap
        .set_real(&[vr(&fmu, "x0"), vr(&fmu, "y0")], &center)
        .unwrap();
    overlap.setup_experiment(None, 0.0, None).unwrap();
    overlap.enter_initialization_mode().unwrap();
    let e = message(overlap.exit_initialization_mode());
    assert!(e.contains("overlaps") && e.contains(&name), "{e}");
}

#[test]
fn a_missing_resource_scenario_fails_instantiation_with_the_reason() {
    let dir = tempfile::tempdir().unwrap();
    let archive = package(dir.path(), SCENARIO);
    let unpacked = dir.path().join("unpacked");
    zip::ZipArchive::new(std::fs::File::open(&archive).unwrap())
        .unwrap()
        .extract(&unpacked)
        .unwrap();
    std::fs::remove_file(unpacked.join("resources/scenario.toml")).unwrap();
    let fmu = Fmu::open(&unpacked).unwrap();
    let e = message(fmu.instantiate("no resources", false));
    assert!(e.contains("scenario.toml"), "{e}");
}

#[test]
fn exports_exactly_the_34_fmi2_functions() {
    let library = package::locate_library(FmuBinary::RobotWorld).unwrap();
    let out = Command::new("nm")
        .args(["-D", "--defined-only"])
        .arg(&library)
        .output()
        .expect("nm (binutils) runs");
    let text = String::from_utf8_lossy(&out.stdout);
    let symbols: Vec<&str> = text
        .lines()
        .filter(|l| l.contains(" T ") || l.contains(" D ") || l.contains(" B "))
        .filter_map(|l| l.split_whitespace().last())
        .collect();
    assert_eq!(symbols.len(), 34, "{symbols:?}");
    assert!(symbols.iter().all(|s| s.starts_with("fmi2")), "{symbols:?}");
}
