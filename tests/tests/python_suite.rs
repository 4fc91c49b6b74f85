//! Runs the Python interop suite (`tests/python`, see its README) inside `cargo test`.
//!
//! Packages the FMU just built by this cargo invocation as `FopidController.fmu` into a
//! temporary directory, then runs `target/venv/bin/python -m pytest tests/python -q` from the
//! workspace root with `FOPID_FMU` naming it. Third-party tools (fmpy, fmu-manipulation-toolbox)
//! check the FMU against the FMI 2.0 standard (validation, bad input, threads and state, paths
//! and logging) and against independent references (a numpy Grünwald–Letnikov, analytic
//! responses, other masters: fmpy's SSP runner, libcosim).
//!
//! The FMI 3.0 FMU (`fopid_ssp::package::write_fmu3`) goes into the same directory
//! as `FOPID_FMU3`, and the paper's five scenarios are simulated with the FMI 2.0 FMU into
//! `FOPID_SCENARIO_RUNS` (one `trajectory.csv` + `summary.json` each): `test_fmi3.py` drives
//! both FMUs with those closed-loop inputs and compares the outputs bit for bit.
//!
//! `RobotWorld.fmu` and `Navigator.fmu` for the built-in scenario `square_obstacles` go in as
//! `FOPID_ROBOT_WORLD_FMU` and `FOPID_NAVIGATOR_FMU` (`test_robot_world.py`: validation, fmpy, libcosim, a third-party
//! controller FMU driving it).
//!
//! `RobotWorld.fmu` for the example with moving obstacles
//! (`orchestrator/scenarios/examples/moving_obstacles.toml`) goes in as
//! `FOPID_ROBOT_WORLD_MOVERS_FMU`, and the native world's mover poses under a straight-run input
//! as `FOPID_MOVER_RUNS/native.json` with the ball's centre and velocity from the scenario
//! (`test_robot_world.py`: fmpy's mover outputs equal them; the ball is on its straight line).
//!
//! `square_obstacles` recorded every step as `trajectory.csv` and as `trajectory.arrow` goes
//! in as `FOPID_ARROW_RUNS` (`test_arrow.py`: pyarrow reads the Arrow file, the same numbers).
//!
//! `box_on_path` simulated and exported as `run.mcap` (`fopid_cosim::mcap_export`) goes in as
//! `FOPID_MCAP_RUNS` (`test_mcap.py`: the mcap package reads every channel back, Foxglove's
//! schema names, the poses, scans, signals, plans and map of the results directory).
//!
//! The moving-obstacles example and `square_obstacles` simulated with `replay.html`
//! (`fopid_cosim::replay`) go in as `FOPID_REPLAY_RUNS`, and Debian's chromium
//! (`tests/python/setup-chromium` installs it when missing) as `FOPID_CHROMIUM`
//! (`test_replay.py`: the page in headless chromium through playwright).
//!
//! The margins of three gain sets (`fopid_studies::loop_robustness::loop_margins`) go in
//! as `FOPID_MARGIN_RUNS` (`test_margins.py`: recomputed with numpy and scipy from the plant
//! constants and the gains).
//!
//! The sampled frequency responses of two gain sets (`frequency_response.csv` of
//! `fopid_studies::loop_robustness::FrequencyPictures`, with the Bode and Nyquist pictures) go
//! in as `FOPID_FREQUENCY_RUNS` (`test_frequency_response.py`: python-control's ZOH
//! discretisation and discrete transfer functions for the integer case, numpy and scipy's
//! matrix exponential with the Grünwald–Letnikov operators for the fractional one).
//!
//! These inputs are independent deterministic runs, prepared on one thread per core
//! ([`run_jobs`]) while chromium is set up beside them; pytest starts when all are written.
//!
//! The venv is built on first use (`tests/python/setup-venv`, pinned versions); when it cannot
//! be built this test fails, it never skips. The suite's output is printed, so cargo shows it
//! when the test fails.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Duration;

use fopid_cosim::trajectory::TrajectoryFormat;
use fopid_robot::scenario::Scenario;
use fopid_ssp::package::{FmuBinary, PackageError};

/// The paper's five experiments (path tracking eq. 29–31, path planning eq. 20–21).
const PAPER_SCENARIOS: [&str; 5] = ["circular", "linear", "sinusoidal", "bending", "square"];

/// The scenarios whose loops go to libcosim and fmpy.ssp as SSP archives of FMUs alone.
const SSP_SCENARIOS: [&str; 2] = ["circular", "square_obstacles"];

/// The scenario `RobotWorld.fmu` is packaged with for the suite.
const ROBOT_WORLD_SCENARIO: &str = "square_obstacles";

/// The example with moving obstacles (a ball, a cart on a loop, a random walker).
const MOVERS_EXAMPLE: &str = "orchestrator/scenarios/examples/moving_obstacles.toml";

/// The native world's straight run for the mover test: u_v, u_φ held, `steps` steps on the
/// 1 ms grid of h.
const MOVER_RUN: (f64, f64, f64, usize) = (0.2, 0.0, 1e-3, 6000);

/// The whole suite takes seconds; this only guards against a hung interpreter.
const TIMEOUT: Duration = Duration::from_secs(600);

/// The FMU of `binary` for [`ROBOT_WORLD_SCENARIO`], written into `dir` by `write` (the
/// packager's writer of that binary) from this build's library.
fn scenario_fmu(
    binary: FmuBinary,
    dir: &Path,
    write: fn(&Path, &Path, &Scenario) -> Result<PathBuf, PackageError>,
) -> PathBuf {
    fopid_ssp::package::locate_library(binary)
        .and_then(|library| {
            let scenario =
                Scenario::load(ROBOT_WORLD_SCENARIO).expect("the built-in scenario loads");
            write(dir, &library, &scenario)
        })
        .unwrap_or_else(|e| panic!("cannot package the {binary:?} FMU: {e}"))
}

/// The native rapier plant of `scenario` stepped [`MOVER_RUN`]: `native.json` in `dir` with the
/// input, the step, the movers' names and their centres after every step (t = 0 first). The
/// steps are fmpy's `simulate_fmu` schedule, t_{n+1} − t_n with t_n = n·h in double (not
/// always h to the last bit), so that the two worlds see the same step sizes.
fn write_native_mover_run(scenario: &Scenario, dir: &Path) {
    use fopid_robot::plant::{Plant, RapierRobot, wheel_inputs};
    let (u_v, u_phi, h, steps) = MOVER_RUN;
    let mut plant = RapierRobot::new(&scenario.world_description()).expect("the world builds");
    let world = scenario.world.as_ref().expect("the example has a world");
    let names: Vec<String> = world
        .obstacles
        .iter()
        .enumerate()
        .filter(|(_, o)| o.motion().is_some())
        .map(|(i, o)| o.display_name(i))
        .collect();
    let centres = |p: &RapierRobot| -> Vec<[f64; 2]> {
        p.world()
            .moving_obstacles()
            .map(|(_, pose, _)| [pose.x, pose.y])
            .collect()
    };
    let mut rows = vec![centres(&plant)];
    let (u_r, u_l) = wheel_inputs(u_v, u_phi);
    for n in 0..steps {
        let step = (n + 1) as f64 * h - n as f64 * h;
        plant.advance(u_r, u_l, step).expect("the world steps");
        rows.push(centres(&plant));
    }
    // The ball's centre and velocity as the scenario gives them (the straight-line truth).
    let ball = &world.obstacles[0];
    let motion = serde_json::to_value(ball.motion()).expect("a motion serialises");
    assert_eq!(
        motion["kind"], "constant_velocity",
        "{MOVERS_EXAMPLE}: the first obstacle is the constant-velocity ball"
    );
    let velocity = &motion["velocity"];
    let json = serde_json::json!({
        "u_v": u_v, "u_phi": u_phi, "h": h, "steps": steps, "names": names, "centres": rows,
        "ball": {"center": ball.center(), "velocity": velocity},
    });
    std::fs::create_dir_all(dir).expect("cannot create the mover-run directory");
    std::fs::write(dir.join("native.json"), json.to_string()).expect("cannot write native.json");
}

/// For test_gains_fmu.py, in `dir/velocity` and `dir/azimuth`: the controller FMU with that
/// loop's table of a gains file as its start values (`fopid fmu --gains FILE --loop LOOP`), the
/// parameters the table gives the loop (`start.json`) and the library's controller with them
/// (`library.csv`: a setpoint step at 0.05 s and a 3 Hz sine measurement, 400 samples, the
/// inputs set at t_k, u read, then a step of Ts, as a master drives the FMU).
fn write_gains_runs(dir: &Path) {
    use fopid_fmu::controller::model::Model;
    // The built-in scenarios' gains (Oustaloup, a derivative filter on the velocity loop).
    let gains = fopid_robot::gains::GainsFile::from_toml(
        "[velocity]\nKp = 28.3\nKi = 133.0\nlambda = 0.58\nKd = 0.34\nmu = 1.03\nmethod = 2\n\
         derivative_filter = 0.02\n[azimuth]\nKp = 13.2\nKi = 2.94\nlambda = 0.855\nKd = 1.16\n\
         mu = 0.8\nmethod = 2\n",
        "gains",
    )
    .expect("the gains file parses");
    let library = fopid_ssp::package::locate_library(FmuBinary::Controller)
        .expect("the controller library is built");
    for (name, table, wrap) in [
        ("velocity", &gains.velocity, false),
        ("azimuth", &gains.azimuth, true),
    ] {
        let params = table.to_parameters(name, wrap).expect("valid gains");
        let out = dir.join(name);
        fopid_ssp::package::write_controller_fmu_with_start_values(
            &out,
            FmuBinary::Controller,
            &library,
            &params,
            fopid_ssp::package::DebugInfo::Strip,
        )
        .unwrap_or_else(|e| panic!("cannot package the {name} FMU: {e}"));
        std::fs::write(
            out.join("start.json"),
            fopid_robot::gains::parameters_json(&params).to_string(),
        )
        .expect("cannot write start.json");
        let mut model = Model::running(params.clone(), None).expect("the controller starts");
        let mut csv = String::from("t,setpoint,measurement,u\n");
        for k in 0..400 {
            let t = k as f64 * params.ts;
            let setpoint = if t >= 0.05 { 1.0 } else { 0.0 };
            let measurement = 0.3 * (2.0 * std::f64::consts::PI * 3.0 * t).sin();
            model
                .set_inputs(setpoint, measurement)
                .expect("finite inputs");
            let u = model.u().expect("u");
            model.do_step(t, params.ts).expect("a step");
            csv += &format!("{t:?},{setpoint:?},{measurement:?},{u:?}\n");
        }
        std::fs::write(out.join("library.csv"), csv).expect("cannot write library.csv");
    }
}

/// `name` (a built-in scenario) simulated in-process into `dir` (created), a row every
/// `record_every` steps, the trajectory as `format`, with `scenario.toml` when `write_scenario`.
fn in_process_run(
    name: &str,
    dir: &Path,
    record_every: u64,
    format: fopid_cosim::trajectory::TrajectoryFormat,
    write_scenario: bool,
) -> fopid_robot::scenario::ResolvedScenario {
    use fopid_cosim::simulation::{SimulationRequest, simulate};
    let resolved = Scenario::load(name)
        .and_then(|s| s.resolve(name))
        .expect("the built-in scenario resolves");
    std::fs::create_dir_all(dir).expect("cannot create the run directory");
    simulate(
        &SimulationRequest {
            resolved: &resolved,
            controllers: &fopid_cosim::master::Controllers::InProcess,
            controllers_label: "in-process".into(),
            record_every,
            format,
            write_scenario,
        },
        dir,
    )
    .unwrap_or_else(|e| panic!("cannot simulate {name} as {format:?}: {e:#}"));
    resolved
}

/// Debian's chromium for the replay page's test: `tests/python/setup-chromium` (installs it
/// with apt-get when it is missing) prints its path.
fn chromium(root: &Path) -> PathBuf {
    let out = Command::new(root.join("tests/python/setup-chromium"))
        .output()
        .expect("cannot run tests/python/setup-chromium");
    assert!(
        out.status.success(),
        "tests/python/setup-chromium failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let path = String::from_utf8_lossy(&out.stdout);
    PathBuf::from(path.lines().last().unwrap_or_default().trim())
}

/// One preparation of the suite's inputs: it writes its own directory and reads nothing another
/// one writes, so the preparations may run in any order, at the same time.
type Job<'a> = Box<dyn FnOnce() + Send + 'a>;

/// Runs `jobs` on one thread per core (two workers take them in the order listed, so the
/// longest go first). The simulations are deterministic and share no state, so every file they
/// write is the same as in a run one after another; this only uses the second core while the
/// suite is prepared. A panic in a job fails the test with its message once every job is done.
fn run_jobs(jobs: Vec<Job<'_>>) {
    let queue = std::sync::Mutex::new(jobs.into_iter());
    let busy = std::sync::Mutex::new(Vec::new());
    let workers = std::thread::available_parallelism().map_or(2, |n| n.get());
    std::thread::scope(|scope| {
        for _ in 0..workers {
            scope.spawn(|| {
                loop {
                    // The guard is dropped before the job runs, so the others keep taking jobs.
                    let job = queue.lock().unwrap_or_else(|e| e.into_inner()).next();
                    let Some(job) = job else { break };
                    let started = std::time::Instant::now();
                    job();
                    busy.lock()
                        .unwrap_or_else(|e| e.into_inner())
                        .push(started.elapsed());
                }
            });
        }
    });
    let busy = busy.into_inner().unwrap_or_else(|e| e.into_inner());
    println!(
        "{} preparations, {:.1} s one after another, the longest {:.1} s",
        busy.len(),
        busy.iter().sum::<std::time::Duration>().as_secs_f64(),
        busy.iter().max().copied().unwrap_or_default().as_secs_f64()
    );
}

/// The paper's five scenarios through the FMU at `fmu`, every step recorded, into `runs/<name>`
/// (`trajectory.csv`, `summary.json`, `scenario.toml`).
fn write_paper_runs(fmu: &Path, runs: &Path) {
    use fopid_cosim::simulation::{SimulationRequest, simulate};
    let controllers = fopid_cosim::master::Controllers::Fmu {
        fmu: fopid_importer::Fmu::open(fmu)
            .unwrap_or_else(|e| panic!("cannot open {}: {e}", fmu.display())),
        logging_on: false,
    };
    for name in PAPER_SCENARIOS {
        let resolved = Scenario::load(name)
            .and_then(|s| s.resolve(name))
            .unwrap_or_else(|e| panic!("cannot load scenario {name}: {e}"));
        std::fs::create_dir_all(runs.join(name)).expect("cannot create the run directory");
        simulate(
            &SimulationRequest {
                resolved: &resolved,
                controllers: &controllers,
                controllers_label: format!("fmu:{}", fmu.display()),
                record_every: 1,
                format: TrajectoryFormat::Csv,
                write_scenario: true,
            },
            &runs.join(name),
        )
        .unwrap_or_else(|e| panic!("cannot simulate scenario {name}: {e:#}"));
    }
}

/// box_on_path (navigated, range rays, a disc chassis) simulated into `dir` and exported as
/// `run.mcap`, for test_mcap.py to read back with the mcap package and compare with the
/// directory.
fn write_mcap_run(dir: &Path) {
    let h = Scenario::load("box_on_path")
        .expect("the built-in scenario loads")
        .communication_step;
    let every = fopid_cosim::simulation::record_every(None, h).expect("the default interval");
    let resolved = in_process_run("box_on_path", dir, every, TrajectoryFormat::Csv, true);
    fopid_cosim::mcap_export::export(dir, &resolved.scenario)
        .unwrap_or_else(|e| panic!("cannot export box_on_path as MCAP: {e}"));
}

/// `scenario` (a built-in name or a file) simulated into `dir` at the default recording
/// interval with its `replay.html`, for test_replay.py.
fn write_replay_run(scenario: &str, dir: &Path) {
    let h = Scenario::load(scenario)
        .expect("the scenario loads")
        .communication_step;
    let every = fopid_cosim::simulation::record_every(None, h).expect("the default interval");
    let resolved = in_process_run(scenario, dir, every, TrajectoryFormat::Csv, true);
    fopid_cosim::replay::write_replay(dir, &resolved.scenario)
        .unwrap_or_else(|e| panic!("cannot write the replay page of {scenario}: {e}"));
}

/// Stability margins of fractional loops into `margin_runs/<label>.json`, for test_margins.py
/// to recompute from the plant constants and gains with numpy and scipy: the paper's square
/// (the built-in FOPID gains, derivative filter), circular with the paper's Table 2 gains, and
/// the example with DC motors (inductance: the 5-state plant).
fn write_margin_runs(root: &Path, margin_runs: &Path) {
    std::fs::create_dir_all(margin_runs).expect("cannot create the margins directory");
    for (label, scenario) in [
        ("square", fopid_robot::scenario::Scenario::load("square")),
        (
            "circular-table2",
            fopid_robot::scenario::Scenario::load("circular")
                .map(|s| s.with_gains(&fopid_robot::gains::GainsFile::paper_table2())),
        ),
        (
            "square-motor",
            fopid_robot::scenario::Scenario::load(
                &root
                    .join("orchestrator/scenarios/examples/square_motor.toml")
                    .display()
                    .to_string(),
            ),
        ),
    ] {
        let resolved = scenario
            .and_then(|s| s.resolve(label))
            .unwrap_or_else(|e| panic!("cannot load {label}: {e}"));
        let margins = fopid_studies::loop_robustness::loop_margins(
            &resolved.scenario.robot,
            &resolved.velocity,
            &resolved.azimuth,
        );
        let gains = |p: &fopid_fmu::core::Parameters| {
            serde_json::json!({
                "kp": p.kp, "ki": p.ki, "lambda": p.lambda, "kd": p.kd, "mu": p.mu,
                "derivative_filter": p.derivative_filter,
            })
        };
        // The sampled loops with full-memory GL operators (the scenarios' Oustaloup filters
        // are not rebuilt in Python), for the sampled part of test_margins.py.
        let full_gl = |p: &fopid_fmu::core::Parameters| fopid_fmu::core::Parameters {
            method: fopid_fmu::core::Method::GrunwaldLetnikov,
            memory_length: 0,
            ..p.clone()
        };
        let sampled = fopid_studies::loop_robustness::loop_sampled_margins(
            &resolved.scenario.robot,
            &full_gl(&resolved.velocity),
            &full_gl(&resolved.azimuth),
        );
        let json = serde_json::json!({
            "robot": resolved.scenario.robot,
            "velocity": gains(&resolved.velocity),
            "azimuth": gains(&resolved.azimuth),
            "margins": margins,
            "ts": [resolved.velocity.ts, resolved.azimuth.ts],
            "sampled_margins_full_gl": sampled,
        });
        std::fs::write(
            margin_runs.join(format!("{label}.json")),
            serde_json::to_string_pretty(&json).expect("json"),
        )
        .expect("cannot write the margins");
    }
}

/// The sampled frequency responses (`fopid_studies::loop_robustness::FrequencyPictures`:
/// frequency_response.csv and the Bode and Nyquist pictures) of the square scenario's robot
/// into `frequency_runs/<label>`, for test_frequency_response.py to recompute with
/// python-control and numpy: the integer case (λ = μ = 1, no derivative filter, Ts = 10 ms)
/// and the fractional one (the built-in gains with their 20 ms derivative filter, Ts = 1 ms),
/// both with full-memory Grünwald–Letnikov operators.
fn write_frequency_runs(frequency_runs: &Path) {
    for (label, integer) in [("square-integer", true), ("square-fractional", false)] {
        let resolved = fopid_robot::scenario::Scenario::load("square")
            .and_then(|s| s.resolve("square"))
            .expect("the built-in scenario resolves");
        let controller = |p: &fopid_fmu::core::Parameters| {
            let mut p = p.clone();
            p.method = fopid_fmu::core::Method::GrunwaldLetnikov;
            p.memory_length = 0;
            if integer {
                (p.lambda, p.mu, p.derivative_filter, p.ts) = (1.0, 1.0, 0.0, 0.01);
            }
            p
        };
        let (velocity, azimuth) = (
            controller(&resolved.velocity),
            controller(&resolved.azimuth),
        );
        let dir = frequency_runs.join(label);
        std::fs::create_dir_all(&dir).expect("cannot create the frequency-response directory");
        fopid_studies::loop_robustness::FrequencyPictures::new(
            label,
            &resolved.scenario.robot,
            &velocity,
            &azimuth,
        )
        .write(&dir)
        .unwrap_or_else(|e| panic!("cannot write the frequency responses of {label}: {e}"));
        let gains = |p: &fopid_fmu::core::Parameters| {
            serde_json::json!({
                "kp": p.kp, "ki": p.ki, "lambda": p.lambda, "kd": p.kd, "mu": p.mu,
                "derivative_filter": p.derivative_filter, "ts": p.ts,
            })
        };
        let json = serde_json::json!({
            "integer": integer,
            "robot": resolved.scenario.robot,
            "velocity": gains(&velocity),
            "azimuth": gains(&azimuth),
        });
        std::fs::write(
            dir.join("loops.json"),
            serde_json::to_string_pretty(&json).expect("json"),
        )
        .expect("cannot write the loops");
    }
}
/// The interop loop (tests/interop/SystemStructure.ssd) with `fmu` as `ssp_runs/FopidLoop.ssp`,
/// run by our SSP master with libcosim's coupling into `FopidLoop-jacobi`, for
/// test_ssp_master.py to compare with libcosim itself.
fn write_fopid_loop_run(root: &Path, fmu: &Path, ssp_runs: &Path) {
    let loop_ssp = fopid_ssp::package::write_archive(
        ssp_runs,
        "FopidLoop.ssp",
        &[
            fopid_ssp::package::ArchiveEntry {
                name: "SystemStructure.ssd".into(),
                bytes: std::fs::read(root.join("tests/interop/SystemStructure.ssd"))
                    .expect("tests/interop/SystemStructure.ssd"),
                mode: 0o644,
            },
            fopid_ssp::package::ArchiveEntry {
                name: "resources/FopidController.fmu".into(),
                bytes: std::fs::read(fmu).expect("the packaged FMU"),
                mode: 0o644,
            },
        ],
    )
    .expect("cannot write FopidLoop.ssp");
    fopid_ssp::simulate_ssp(
        &loop_ssp,
        fopid_ssp::Coupling::Jacobi,
        None,
        1,
        &ssp_runs.join("FopidLoop-jacobi"),
    )
    .unwrap_or_else(|e| panic!("our SSP master cannot run FopidLoop.ssp: {e}"));
}

/// The loop of the built-in `name` on the rapier plant as FMUs alone, `ssp_runs/<name>.ssp`
/// (written here, before any run reads it), and the three runs of it by our master that
/// test_ssp_robot_loop.py compares with libcosim and fmpy.ssp, as jobs: both couplings
/// (`<name>-gauss-seidel`, `<name>-jacobi`) and Jacobi on libcosim's nanosecond time base
/// (`<name>-jacobi-ns`: libcosim's run exactly).
fn robot_loop_jobs(name: &'static str, ssp_runs: &Path) -> Vec<Job<'static>> {
    let mut scenario = Scenario::load(name).expect("built-in");
    scenario.plant = fopid_robot::scenario::PlantKind::Rapier;
    let resolved = scenario.resolve(name).expect("resolves");
    let ssp = fopid_ssp::robot_loop::write_robot_loop_ssp(ssp_runs, &resolved)
        .unwrap_or_else(|e| panic!("cannot write {name}.ssp: {e}"));
    let (steps, h) = (resolved.steps, resolved.scenario.communication_step);
    let mut jobs: Vec<Job<'static>> = Vec::new();
    for (coupling, dir) in [
        (fopid_ssp::Coupling::GaussSeidel, "gauss-seidel"),
        (fopid_ssp::Coupling::Jacobi, "jacobi"),
    ] {
        let (ssp, out) = (ssp.clone(), ssp_runs.join(format!("{name}-{dir}")));
        jobs.push(Box::new(move || {
            fopid_ssp::simulate_ssp(&ssp, coupling, None, steps, &out)
                .unwrap_or_else(|e| panic!("our SSP master cannot run {name}.ssp: {e}"));
        }));
    }
    let out = ssp_runs.join(format!("{name}-jacobi-ns"));
    jobs.push(Box::new(move || {
        let mut system = fopid_ssp::System::open(&ssp).expect("opens");
        let run = system
            .run_with(
                fopid_ssp::Coupling::Jacobi,
                fopid_ssp::TimeBase::Nanoseconds,
                h,
                steps,
                0,
            )
            .unwrap_or_else(|e| panic!("{name}.ssp on nanoseconds: {e}"));
        let last: std::collections::BTreeMap<&str, f64> =
            run.last.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let ise: std::collections::BTreeMap<&str, f64> =
            run.ise.iter().map(|(k, v)| (k.as_str(), *v)).collect();
        let json = format!(
            "{{\"last\": {}, \"ise\": {}}}",
            serde_json::to_string(&last).expect("json"),
            serde_json::to_string(&ise).expect("json")
        );
        std::fs::create_dir_all(&out).expect("dir");
        std::fs::write(out.join("summary.json"), json).expect("write");
    }));
    jobs
}

#[test]
fn python_interop_suite_passes() {
    let root = fopid_tests::workspace_root();
    let python = fopid_tests::venv_python();

    let work = tempfile::tempdir().expect("cannot create a temporary directory");
    let fmu = fopid_tests::package_fmu(work.path())
        .unwrap_or_else(|e| panic!("cannot package FopidController.fmu: {e}"));
    let fmu3 = fopid_ssp::package::locate_fmi3_library()
        .and_then(|library| fopid_ssp::package::write_fmu3(&work.path().join("fmi3"), &library))
        .unwrap_or_else(|e| panic!("cannot package the FMI 3.0 FopidController.fmu: {e}"));
    let robot_world = scenario_fmu(
        FmuBinary::RobotWorld,
        &work.path().join("robot-world"),
        fopid_ssp::package::write_robot_world_fmu,
    );
    let navigator = scenario_fmu(
        FmuBinary::Navigator,
        &work.path().join("navigator"),
        fopid_ssp::package::write_navigator_fmu,
    );
    let movers = Scenario::load(&root.join(MOVERS_EXAMPLE).display().to_string())
        .expect("the moving-obstacles example loads");
    let robot_world_movers = fopid_ssp::package::locate_library(FmuBinary::RobotWorld)
        .and_then(|library| {
            fopid_ssp::package::write_robot_world_fmu(
                &work.path().join("robot-world-movers"),
                &library,
                &movers,
            )
        })
        .unwrap_or_else(|e| panic!("cannot package RobotWorld.fmu of {MOVERS_EXAMPLE}: {e}"));
    let mover_runs = work.path().join("mover-runs");
    let runs = work.path().join("scenario-runs");
    let arrow_runs = work.path().join("arrow-runs");
    let mcap_runs = work.path().join("mcap-runs");
    let margin_runs = work.path().join("margin-runs");
    let frequency_runs = work.path().join("frequency-runs");
    let ssp_runs = work.path().join("ssp-runs");
    let gains_runs = work.path().join("gains-runs");
    let replay_runs = work.path().join("replay-runs");
    let movers_file = root.join(MOVERS_EXAMPLE).display().to_string();
    // The SSP archives first (written here): the runs of each read it.
    let [circular_loop, square_loop] = SSP_SCENARIOS.map(|name| robot_loop_jobs(name, &ssp_runs));
    // square_obstacles (the rapier world, navigated, 200 s) is the longest to simulate: its
    // runs go first, so that no long one is left for the end on one core.
    let mut jobs: Vec<Job<'_>> = square_loop;
    // square_obstacles (the rapier world, range columns) recorded every step as CSV and as
    // Arrow, for test_arrow.py to read the Arrow file with pyarrow and compare.
    for format in [TrajectoryFormat::Csv, TrajectoryFormat::Arrow] {
        let dir = arrow_runs.join(format.file_name());
        jobs.push(Box::new(move || {
            in_process_run("square_obstacles", &dir, 1, format, false);
        }));
    }
    // The moving-obstacles example and square_obstacles with their replay pages.
    for (name, scenario) in [
        ("square_obstacles", "square_obstacles"),
        ("moving_obstacles", movers_file.as_str()),
    ] {
        let dir = replay_runs.join(name);
        jobs.push(Box::new(move || write_replay_run(scenario, &dir)));
    }
    jobs.extend(circular_loop);
    jobs.push(Box::new(|| write_mcap_run(&mcap_runs.join("box_on_path"))));
    jobs.push(Box::new(|| write_paper_runs(&fmu, &runs)));
    jobs.push(Box::new(|| write_native_mover_run(&movers, &mover_runs)));
    jobs.push(Box::new(|| write_fopid_loop_run(&root, &fmu, &ssp_runs)));
    jobs.push(Box::new(|| write_margin_runs(&root, &margin_runs)));
    jobs.push(Box::new(|| write_frequency_runs(&frequency_runs)));
    jobs.push(Box::new(|| write_gains_runs(&gains_runs)));
    let started = std::time::Instant::now();
    // The browser's set-up (apt-get on a machine without chromium) waits on the network and
    // dpkg, not on the cores: it runs beside the simulations.
    let browser = std::thread::spawn({
        let root = root.clone();
        move || chromium(&root)
    });
    run_jobs(jobs);
    let chromium = browser
        .join()
        .unwrap_or_else(|e| std::panic::resume_unwind(e));
    println!(
        "the suite's inputs prepared in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    let mut pytest = Command::new(&python);
    pytest
        .args([
            "-m",
            "pytest",
            "tests/python",
            "-q",
            "-rA",
            "--durations=20",
        ])
        .arg("--basetemp")
        .arg(work.path().join("pytest-tmp"))
        .current_dir(&root)
        .env("FOPID_FMU", &fmu)
        .env("FOPID_FMU3", &fmu3)
        .env("FOPID_ROBOT_WORLD_FMU", &robot_world)
        .env("FOPID_ROBOT_WORLD_MOVERS_FMU", &robot_world_movers)
        .env("FOPID_MOVER_RUNS", &mover_runs)
        .env("FOPID_NAVIGATOR_FMU", &navigator)
        .env("FOPID_SSP_RUNS", &ssp_runs)
        .env("FOPID_SCENARIO_RUNS", &runs)
        .env("FOPID_ARROW_RUNS", &arrow_runs)
        .env("FOPID_MCAP_RUNS", &mcap_runs)
        .env("FOPID_MARGIN_RUNS", &margin_runs)
        .env("FOPID_FREQUENCY_RUNS", &frequency_runs)
        .env("FOPID_GAINS_RUNS", &gains_runs)
        .env("FOPID_REPLAY_RUNS", &replay_runs)
        .env("FOPID_CHROMIUM", &chromium)
        .env("PYTHONDONTWRITEBYTECODE", "1")
        .env_remove("PYTHONPATH");
    let what = format!("pytest ({})", python.display());
    let log = work.path().join("pytest.log");
    let (status, output) = fopid_tests::run_logged(pytest, &what, &log, TIMEOUT);
    match status {
        None => panic!("pytest did not finish within {TIMEOUT:?}; output above"),
        Some(status) => assert!(
            status.success(),
            "the Python interop suite failed ({status}) on {}; pytest output above",
            fmu.display()
        ),
    }
    // pytest's closing line, e.g. "54 passed in 4.61s": the suite really ran tests.
    assert!(
        output.lines().any(|l| l.contains(" passed")),
        "pytest reported no passed test; output above"
    );
}
