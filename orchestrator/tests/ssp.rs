//! The closed loop as FMUs alone: `fopid ssp` writes the scenario's loop as an SSP 1.0
//! archive (RobotWorld.fmu, Navigator.fmu, two FopidController.fmu), and our SSP master runs
//! it through the C ABI of each. Truth: the native master (`fopid simulate --plant rapier`),
//! which drives the rapier plant and the navigator directly and only the controllers through
//! their FMU. With Gauss–Seidel coupling both run the same calls in the same order, so the
//! final pose and both ISEs (eq. 27–28) must agree **to the bit**. With Jacobi coupling every
//! feedthrough FMU acts one step late: the run must still complete, and differ.
use crate::common;

use fopid_cosim::master::Controllers;
use fopid_cosim::simulation::{SimulationRequest, simulate};
use fopid_importer::Fmu;
use fopid_robot::scenario::{PlantKind, Scenario};
use fopid_ssp::robot_loop::{AZIMUTH, VELOCITY, WORLD, write_robot_loop_ssp};
use fopid_ssp::{Coupling, System};

fn value(run: &fopid_ssp::SystemRun, name: &str) -> f64 {
    run.last
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{name} is not recorded"))
        .1
}

fn ise(run: &fopid_ssp::SystemRun, component: &str) -> f64 {
    run.ise
        .iter()
        .find(|(n, _)| n == component)
        .unwrap_or_else(|| panic!("no ISE for {component}"))
        .1
}

/// Native run vs the SSP with Gauss–Seidel coupling, over the scenario's first `seconds`.
fn gauss_seidel_equals_native(name: &str, seconds: f64) {
    let dir = tempfile::tempdir().unwrap();
    let mut scenario = Scenario::load(name).unwrap();
    scenario.plant = PlantKind::Rapier;
    scenario.duration = seconds;
    let resolved = scenario.resolve(name).unwrap();
    let ssp = write_robot_loop_ssp(dir.path(), &resolved).unwrap();
    assert_eq!(ssp.file_name().unwrap(), format!("{name}.ssp").as_str());

    let native_dir = dir.path().join("native");
    std::fs::create_dir_all(&native_dir).unwrap();
    let fmu = fopid_ssp::package::package_fmu(dir.path()).unwrap();
    let controllers = Controllers::Fmu {
        fmu: Fmu::open(&fmu).unwrap(),
        logging_on: false,
    };
    let native = simulate(
        &SimulationRequest {
            resolved: &resolved,
            controllers: &controllers,
            controllers_label: "fmu".into(),
            record_every: resolved.steps,
            format: fopid_cosim::trajectory::TrajectoryFormat::Csv,
            write_scenario: false,
        },
        &native_dir,
    )
    .unwrap()
    .run;

    let mut system = System::open(&ssp).unwrap();
    let h = resolved.scenario.communication_step;
    let run = system
        .run(Coupling::GaussSeidel, h, resolved.steps, 0)
        .unwrap();
    let o = native.final_outputs;
    for (signal, native_value) in [
        ("x", o.x),
        ("y", o.y),
        ("theta", o.theta),
        ("v", o.v),
        ("omega", o.omega),
    ] {
        let ours = value(&run, &format!("{WORLD}.{signal}"));
        assert_eq!(
            ours.to_bits(),
            native_value.to_bits(),
            "{name}: final {signal}: SSP {ours} vs native {native_value}"
        );
    }
    assert_eq!(
        ise(&run, VELOCITY).to_bits(),
        native.ise_v.to_bits(),
        "{name}: ISE_v"
    );
    assert_eq!(
        ise(&run, AZIMUTH).to_bits(),
        native.ise_theta.to_bits(),
        "{name}: ISE_theta"
    );
    // The run moved the robot (not two idle systems compared): both loops turn it round
    // (circular once, the square four corners) back near its start.
    assert!(o.theta.abs() > 3.0, "{name}: {o:?}");

    // Jacobi: each feedthrough FMU one step late; a different, still sensible run.
    let mut system = System::open(&ssp).unwrap();
    let jacobi = system.run(Coupling::Jacobi, h, resolved.steps, 0).unwrap();
    let (jx, jy) = (value(&jacobi, "world.x"), value(&jacobi, "world.y"));
    assert!(jx.is_finite() && jy.is_finite());
    assert_ne!((jx.to_bits(), jy.to_bits()), (o.x.to_bits(), o.y.to_bits()));
    eprintln!(
        "{name} ({seconds} s): native = SSP/Gauss-Seidel: ({:.6}, {:.6}), ISE {:.6e} / {:.6e}; \
         Jacobi: ({jx:.6}, {jy:.6}), ISE {:.6e} / {:.6e}",
        o.x,
        o.y,
        native.ise_v,
        native.ise_theta,
        ise(&jacobi, VELOCITY),
        ise(&jacobi, AZIMUTH)
    );
}

#[test]
fn circular_as_fmus_alone_is_the_native_run_to_the_bit() {
    gauss_seidel_equals_native("circular", 60.0);
}

#[test]
fn square_obstacles_as_fmus_alone_is_the_native_run_to_the_bit() {
    // The whole 200 s: round the square and its three obstacles (navigation, range scans,
    // replans) to the goal.
    gauss_seidel_equals_native("square_obstacles", 200.0);
}

/// `fopid simulate --scenario NAME --coupling jacobi` runs the loop of FMUs through the SSP
/// master (the numbers of a direct [`System::run`] with Jacobi coupling), and refuses the
/// paper's plant, which is not an FMU, with a message saying what to do.
#[test]
fn the_cli_runs_a_scenario_with_jacobi_coupling_through_the_fmus() {
    let dir = tempfile::tempdir().unwrap();
    let refused = common::simulate(
        "circular",
        &["--coupling", "jacobi"],
        &dir.path().join("paper"),
    );
    assert!(!refused.status.success());
    let text = common::stderr(&refused);
    assert!(text.contains("--plant rapier"), "{text}");

    let out = dir.path().join("jacobi");
    let jacobi_on_rapier = [
        "--plant",
        "rapier",
        "--coupling",
        "jacobi",
        "--output-interval",
        "1",
    ];
    common::simulate_ok("circular", &jacobi_on_rapier, &out);
    let summary = common::json(&out.join("summary.json"));
    assert_eq!(summary["coupling"], "jacobi");
    let mut system = System::open(&out.join("circular.ssp")).unwrap();
    let run = system.run(Coupling::Jacobi, 1e-3, 60_000, 0).unwrap();
    assert_eq!(
        summary["ise"]["velocity"].as_f64().unwrap().to_bits(),
        ise(&run, VELOCITY).to_bits()
    );
    assert_eq!(
        summary["last"]["world.x"].as_f64().unwrap().to_bits(),
        value(&run, "world.x").to_bits()
    );
    // One CSV row a second and the last point.
    let rows = std::fs::read_to_string(out.join("signals.csv"))
        .unwrap()
        .lines()
        .count();
    assert_eq!(rows, 1 + 61);
}
