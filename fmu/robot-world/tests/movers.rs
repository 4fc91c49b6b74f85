//! `RobotWorld.fmu` of a world with moving obstacles through the real C ABI, against
//! independent truths: the native plant ([`RapierRobot`]) of the same scenario driven with the
//! same inputs gives the same mover poses to the bit; the ball's straight line x0 + v t before
//! its first contact; `obstacle_motion = false` keeps every mover at its start; and a scenario
//! without movers keeps exactly the static world's variables.
use std::path::{Path, PathBuf};
use std::sync::Arc;

use fopid_importer::{Fmu, Instance};
use fopid_robot::plant::{Plant, RapierRobot, wheel_inputs};
use fopid_robot::scenario::Scenario;
use fopid_ssp::package::{self, FmuBinary};
use rapier_world::Motion;

const DT: f64 = 1e-3;

/// The documented example with three movers (a ball, a cart on a loop, a random walker).
fn example() -> Scenario {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../orchestrator/scenarios/examples/moving_obstacles.toml"
    );
    Scenario::load(path).unwrap()
}

fn package(dir: &Path, scenario: &Scenario) -> PathBuf {
    let library = package::locate_library(FmuBinary::RobotWorld)
        .expect("cargo test builds libfopid_robot_world_fmu.so for this crate's tests");
    package::write_robot_world_fmu(dir, &library, scenario).unwrap()
}

/// An instance, `obstacle_motion` set first when given.
fn start(fmu: &Arc<Fmu>, motion: Option<bool>) -> Instance {
    let mut inst = fmu.instantiate("world", true).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    if let Some(m) = motion {
        let vr = fmu.value_reference("obstacle_motion").unwrap();
        inst.set_boolean(&[vr], &[m]).unwrap();
    }
    inst.exit_initialization_mode().unwrap();
    inst
}

const MOVERS: [&str; 3] = ["ball", "cart", "walker"];

/// `<name>.x`, `<name>.y` of every mover, as read through the ABI.
fn fmu_movers(fmu: &Fmu, inst: &mut Instance) -> Vec<[f64; 2]> {
    MOVERS
        .iter()
        .map(|name| {
            let vrs = [
                fmu.value_reference(&format!("{name}.x")).unwrap(),
                fmu.value_reference(&format!("{name}.y")).unwrap(),
            ];
            let mut xy = [0.0; 2];
            inst.get_real(&vrs, &mut xy).unwrap();
            xy
        })
        .collect()
}

fn native_movers(plant: &RapierRobot) -> Vec<[f64; 2]> {
    plant
        .world()
        .moving_obstacles()
        .map(|(_, p, _)| [p.x, p.y])
        .collect()
}

/// A slow drive along the first side (u_v = 0.5, u_φ = 0), so the robot and the ball meet
/// only after the check of the ball's straight line.
fn step(fmu: &Fmu, inst: &mut Instance, plant: &mut RapierRobot, n: usize) {
    let (u_v, u_phi) = (0.5, 0.0);
    let vrs = [
        fmu.value_reference("u_v").unwrap(),
        fmu.value_reference("u_phi").unwrap(),
    ];
    inst.set_real(&vrs, &[u_v, u_phi]).unwrap();
    inst.do_step(n as f64 * DT, DT, true).unwrap();
    let (u_r, u_l) = wheel_inputs(u_v, u_phi);
    plant.advance(u_r, u_l, DT).unwrap();
}

#[test]
fn the_movers_through_the_abi_are_the_native_worlds_to_the_bit() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = example();
    let fmu = Fmu::open(&package(dir.path(), &scenario)).unwrap();
    let mut inst = start(&fmu, None);
    let mut plant = RapierRobot::new(&scenario.world_description()).unwrap();
    let world = scenario.world.as_ref().unwrap();
    let ball = &world.obstacles[0];
    let (Some(Motion::ConstantVelocity { velocity }), [x0, y0]) = (ball.motion(), ball.center())
    else {
        panic!("the example's first obstacle is the constant-velocity ball")
    };
    let mut before = fmu_movers(&fmu, &mut inst);
    assert_eq!(before, native_movers(&plant), "t = 0");
    let mut moved = [0.0_f64; 3];
    for n in 0..15_000 {
        step(&fmu, &mut inst, &mut plant, n);
        let now = fmu_movers(&fmu, &mut inst);
        assert_eq!(now, native_movers(&plant), "after step {n}");
        for k in 0..3 {
            moved[k] += (now[k][0] - before[k][0]).hypot(now[k][1] - before[k][1]);
        }
        before = now;
        // The ball's straight line, for its first 3 s: it meets nothing before. The robot
        // (0.42 m) drives along y = 0 at ~0.3 m/s, more than 1 m from the ball's centre
        // (0.25 m) until t = 5 s; the walker (0.2 m) starts 2.5 m away and the two close in at
        // 0.3 + 0.3 m/s at most, 1.8 m in 3 s; the cart and the box are farther.
        if n < 3000 {
            let t = (n + 1) as f64 * DT;
            let ball = before[0];
            let (x, y) = (x0 + velocity[0] * t, y0 + velocity[1] * t);
            assert!((ball[0] - x).abs() < 1e-11 && (ball[1] - y).abs() < 1e-11);
        }
    }
    // Each mover moved: the cart at 0.2 m/s for 15 s is 3 m along its loop.
    assert!(moved.iter().all(|&d| d > 0.5), "{moved:?}");
    assert!((moved[1] - 3.0).abs() < 1e-6, "cart moved {}", moved[1]);
}

#[test]
fn obstacle_motion_false_keeps_every_mover_at_its_start() {
    let dir = tempfile::tempdir().unwrap();
    let scenario = example();
    let fmu = Fmu::open(&package(dir.path(), &scenario)).unwrap();
    let vr = fmu.value_reference("obstacle_motion").unwrap();
    let mut inst = start(&fmu, Some(false));
    let mut flag = [true];
    inst.get_boolean(&[vr], &mut flag).unwrap();
    assert!(!flag[0]);
    let starts: Vec<[f64; 2]> = scenario
        .world
        .as_ref()
        .unwrap()
        .obstacles
        .iter()
        .filter(|o| o.motion().is_some())
        .map(|o| o.center())
        .collect();
    let mut plant = RapierRobot::new(&scenario.world_description()).unwrap();
    plant.set_obstacle_motion(false);
    for n in 0..3000 {
        step(&fmu, &mut inst, &mut plant, n);
    }
    let at = fmu_movers(&fmu, &mut inst);
    for (k, (a, s)) in at.iter().zip(&starts).enumerate() {
        assert!(
            (a[0] - s[0]).abs() < 1e-12 && (a[1] - s[1]).abs() < 1e-12,
            "{}: {a:?}, start {s:?}",
            MOVERS[k]
        );
    }
    // The default is true.
    let mut on = start(&fmu, None);
    on.get_boolean(&[vr], &mut flag).unwrap();
    assert!(flag[0]);
}

#[test]
fn a_static_scenario_has_no_mover_variables_and_other_movers_are_refused() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = Fmu::open(&package(
        dir.path(),
        &Scenario::load("square_obstacles").unwrap(),
    ))
    .unwrap();
    assert!(fmu.value_reference("obstacle_motion").is_err());
    assert!(
        fmu.model_description()
            .model_variables
            .iter()
            .all(|v| !v.name.contains('.')),
        "a static world's FMU lists no <name>.x"
    );
    // The example's FMU refuses a scenario with other movers (here: none), naming the way out.
    let scenario = example();
    let mover_fmu = Fmu::open(&package(&dir.path().join("movers"), &scenario)).unwrap();
    let mut inst = mover_fmu.instantiate("world", true).unwrap();
    let vr = mover_fmu.value_reference("scenario").unwrap();
    let e = inst
        .set_string(&[vr], &["square_obstacles"])
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("moving obstacles") && e.contains("fopid fmu --model robot-world"),
        "{e}"
    );
}
