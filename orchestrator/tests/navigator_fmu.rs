//! `Navigator.fmu` through the real C ABI (the orchestrator's importer), against the native
//! master as the independent truth:
//! - the closed loop made of FMUs (RobotWorld.fmu → Navigator.fmu → two FOPID loops →
//!   RobotWorld.fmu), Gauss–Seidel in the master's order, gives every step's v_d, θ_d, the
//!   steering flag and the final pose bit for bit as `master::from_scenario` on the rapier
//!   plant (a navigated obstacle scenario, a tracking one without obstacles, and one whose
//!   goal the navigator proves unreachable, logged once);
//! - FMU states (clone as fmi2GetFMUstate does, serialised through the C ABI) continue bit
//!   for bit;
//! - bad input: NaN input, unknown value reference, an input changed after the outputs were
//!   read, a scenario with another ray count, a missing scenario file, a step before
//!   initialisation.
//!
//! The FMU binaries must be built first (same profile as the tests):
//! `cargo build --release -p fopid-robot-world-fmu -p fopid-navigator-fmu`.

use std::path::Path;
use std::sync::Arc;

use fopid_cosim::master::{
    self, ControllerBackend, Controllers, InProcessController, RunOptions, Stop,
};
use fopid_fmu::fmi2::description::VarType;
use fopid_fmu::fmi2::shell::{Fmi2Model, deserialize_state, serialize_state};
use fopid_fmu::fmi2::state::ModelState;
use fopid_importer::{FmiError, Fmu, Instance};
use fopid_robot::fmu_models::navigator::NavigatorModel;
use fopid_robot::fmu_models::signals::WorldSignal;
use fopid_robot::scenario::{PlantKind, ResolvedScenario, Scenario};
use fopid_ssp::package::{self, FmuBinary};

/// The two FMUs of a scenario, packaged into a temporary directory (kept alive here).
struct Fmus {
    _dir: tempfile::TempDir,
    world: Arc<Fmu>,
    navigator: Arc<Fmu>,
}

fn library(binary: FmuBinary) -> std::path::PathBuf {
    package::locate_library(binary).unwrap_or_else(|e| {
        panic!(
            "{e}\n(build the FMU binaries first: cargo build --release -p \
             fopid-robot-world-fmu -p fopid-navigator-fmu)"
        )
    })
}

fn package_fmus(scenario: &Scenario) -> Fmus {
    let dir = tempfile::tempdir().unwrap();
    let world = package::write_robot_world_fmu(
        &dir.path().join("world"),
        &library(FmuBinary::RobotWorld),
        scenario,
    )
    .unwrap();
    let navigator = package::write_navigator_fmu(
        &dir.path().join("navigator"),
        &library(FmuBinary::Navigator),
        scenario,
    )
    .unwrap();
    Fmus {
        world: Fmu::open(&world).unwrap(),
        navigator: Fmu::open(&navigator).unwrap(),
        _dir: dir,
    }
}

fn resolve(name: &str) -> ResolvedScenario {
    let mut s = Scenario::load(name).unwrap();
    s.plant = PlantKind::Rapier;
    s.resolve(name).unwrap()
}

fn start(instance: &mut Instance) {
    instance.setup_experiment(None, 0.0, None).unwrap();
    instance.enter_initialization_mode().unwrap();
    instance.exit_initialization_mode().unwrap();
}

/// The text of an FMU error with the FMU's logged messages.
fn says(e: &FmiError, needles: &[&str]) {
    let text = format!("{e} {:?}", e.messages());
    for n in needles {
        assert!(text.contains(n), "{n:?} not in: {text}");
    }
}

/// The value references of the connections RobotWorld → Navigator, by name.
struct Wiring {
    world_reals: Vec<u32>,
    nav_reals: Vec<u32>,
    world_scan_index: u32,
    nav_scan_index: u32,
    v_d: u32,
    theta_d: u32,
    flags: [u32; 3],
    u_v: u32,
    u_phi: u32,
    /// Positions of v and θ in the real connections.
    v_at: usize,
    theta_at: usize,
}

fn wiring(world: &Instance, nav: &Instance, rays: usize) -> Wiring {
    // The Real signals of the world → navigator table (the scan index is the Integer one).
    let mut names: Vec<String> = WorldSignal::ALL
        .iter()
        .filter(|s| s.var_type() == VarType::Real)
        .map(|s| s.name().to_string())
        .collect();
    names.extend((0..rays).map(|i| format!("range_{i}")));
    let vr = |i: &Instance, n: &str| i.value_reference(n).unwrap();
    Wiring {
        world_reals: names.iter().map(|n| vr(world, n)).collect(),
        nav_reals: names.iter().map(|n| vr(nav, n)).collect(),
        world_scan_index: vr(world, "scan_index"),
        nav_scan_index: vr(nav, "scan_index"),
        v_d: vr(nav, "v_d"),
        theta_d: vr(nav, "theta_d"),
        flags: [
            vr(nav, "arrived"),
            vr(nav, "steering"),
            vr(nav, "unreachable"),
        ],
        u_v: vr(world, "u_v"),
        u_phi: vr(world, "u_phi"),
        v_at: 3,
        theta_at: 2,
    }
}

/// What the Navigator saw and said at one communication point.
#[derive(Debug, Clone, PartialEq)]
struct Point {
    reals: Vec<f64>,
    scan_index: i32,
    v_d: f64,
    theta_d: f64,
    /// arrived, steering, unreachable.
    flags: [bool; 3],
}

/// Plant outputs → Navigator inputs, then the Navigator's outputs.
fn navigator_point(world: &mut Instance, nav: &mut Instance, w: &Wiring) -> Point {
    let mut reals = vec![0.0; w.world_reals.len()];
    world.get_real(&w.world_reals, &mut reals).unwrap();
    let mut index = [0];
    world
        .get_integer(&[w.world_scan_index], &mut index)
        .unwrap();
    nav.set_real(&w.nav_reals, &reals).unwrap();
    nav.set_integer(&[w.nav_scan_index], &index).unwrap();
    let mut sp = [0.0; 2];
    nav.get_real(&[w.v_d, w.theta_d], &mut sp).unwrap();
    let mut flags = [false; 3];
    nav.get_boolean(&w.flags, &mut flags).unwrap();
    Point {
        reals,
        scan_index: index[0],
        v_d: sp[0],
        theta_d: sp[1],
        flags,
    }
}

/// The run of the FMU loop: every point (the last one at T, read without a step when the
/// loop completed) and the final pose.
struct FmuRun {
    points: Vec<Point>,
    final_pose: [f64; 3],
    stopped_unreachable_at: Option<u64>,
    navigator_log: Vec<String>,
}

/// RobotWorld.fmu + Navigator.fmu + the two controllers of a scenario, started, stepped in
/// the native master's order (plant outputs → reference layer → controller inputs →
/// controller outputs → plant inputs → doSteps), Gauss–Seidel.
struct FmuLoop {
    world: Instance,
    nav: Instance,
    wiring: Wiring,
    velocity: InProcessController,
    azimuth: InProcessController,
    h: f64,
    /// Declared last so the instances are freed before their FMUs.
    _fmus: Fmus,
}

impl FmuLoop {
    /// Packages and starts the loop of `r` (resolved from `name`); `nav_logging` turns the
    /// Navigator's logging on.
    fn start(name: &str, r: &ResolvedScenario, nav_logging: bool) -> Self {
        let fmus = package_fmus(&Scenario::load(name).unwrap());
        let rays = r.scenario.world_description().sensors.count;
        let mut world = fmus.world.instantiate("world", false).unwrap();
        let mut nav = fmus
            .navigator
            .instantiate("navigator", nav_logging)
            .unwrap();
        start(&mut world);
        start(&mut nav);
        let wiring = wiring(&world, &nav, rays);
        let velocity =
            InProcessController::new("velocity", r.velocity.clone(), Some(r.stop_time())).unwrap();
        let azimuth =
            InProcessController::new("azimuth", r.azimuth.clone(), Some(r.stop_time())).unwrap();
        FmuLoop {
            world,
            nav,
            wiring,
            velocity,
            azimuth,
            h: r.scenario.communication_step,
            _fmus: fmus,
        }
    }

    /// What the Navigator sees and says at the current communication point.
    fn point(&mut self) -> Point {
        navigator_point(&mut self.world, &mut self.nav, &self.wiring)
    }

    /// The controllers on the point `p` read at step `n`, their outputs into the plant, then
    /// every doStep.
    fn step(&mut self, n: u64, p: &Point) {
        let (time, h, w) = (n as f64 * self.h, self.h, &self.wiring);
        let u_v = self.velocity.evaluate(p.v_d, p.reals[w.v_at]).unwrap();
        let u_phi = self
            .azimuth
            .evaluate(p.theta_d, p.reals[w.theta_at])
            .unwrap();
        self.world
            .set_real(&[w.u_v, w.u_phi], &[u_v, u_phi])
            .unwrap();
        self.velocity.do_step(time, h).unwrap();
        self.azimuth.do_step(time, h).unwrap();
        self.nav.do_step(time, h, true).unwrap();
        self.world.do_step(time, h, true).unwrap();
    }
}

/// The FMU loop of `name` to T or to the Navigator's unreachable verdict, with its log.
fn run_fmu_loop(name: &str) -> FmuRun {
    let r = resolve(name);
    let mut fmu_loop = FmuLoop::start(name, &r, true);
    let mut points = Vec::new();
    let mut stopped_unreachable_at = None;
    for n in 0..r.steps {
        let p = fmu_loop.point();
        // flags[2]: unreachable.
        if p.flags[2] {
            points.push(p);
            stopped_unreachable_at = Some(n);
            break;
        }
        fmu_loop.step(n, &p);
        points.push(p);
    }
    if stopped_unreachable_at.is_none() {
        points.push(fmu_loop.point());
    }
    let last = &points.last().unwrap().reals;
    let final_pose = [last[0], last[1], last[2]];
    let navigator_log = fmu_loop
        .nav
        .take_log()
        .into_iter()
        .map(|l| l.message)
        .collect();
    FmuRun {
        points,
        final_pose,
        stopped_unreachable_at,
        navigator_log,
    }
}

/// The native master's run of the same scenario on the rapier plant: (v_d, θ_d, avoiding)
/// per recorded row, the final pose, the summary's stop and goal verdict.
struct NativeRun {
    rows: Vec<(f64, f64, bool)>,
    final_pose: [f64; 3],
    stop: Stop,
    reached: Option<bool>,
}

fn run_native(name: &str) -> NativeRun {
    let r = resolve(name);
    let mut m = master::from_scenario(&r, &Controllers::InProcess).unwrap();
    let mut rows = Vec::new();
    let summary = m
        .run(RunOptions::default(), &mut |rec| {
            rows.push((rec.reference.v_d, rec.reference.theta_d, rec.avoiding));
            Ok(())
        })
        .unwrap();
    let o = summary.final_outputs;
    NativeRun {
        rows,
        final_pose: [o.x, o.y, o.theta],
        stop: summary.stop,
        reached: summary.goal.map(|g| g.reached),
    }
}

fn bits(x: f64) -> u64 {
    x.to_bits()
}

fn assert_same_run(name: &str) -> (FmuRun, NativeRun) {
    let fmu = run_fmu_loop(name);
    let native = run_native(name);
    assert_eq!(
        fmu.points.len(),
        native.rows.len(),
        "{name}: number of points"
    );
    for (n, (p, &(v_d, theta_d, avoiding))) in fmu.points.iter().zip(&native.rows).enumerate() {
        assert!(
            bits(p.v_d) == bits(v_d) && bits(p.theta_d) == bits(theta_d),
            "{name}, point {n}: FMU (v_d, θ_d) = ({}, {}), native ({v_d}, {theta_d})",
            p.v_d,
            p.theta_d
        );
        assert_eq!(p.flags[1], avoiding, "{name}, point {n}: steering");
    }
    for i in 0..3 {
        assert_eq!(
            bits(fmu.final_pose[i]),
            bits(native.final_pose[i]),
            "{name}: final pose {:?} vs {:?}",
            fmu.final_pose,
            native.final_pose
        );
    }
    (fmu, native)
}

#[test]
fn fmu_loop_matches_the_native_master_bit_for_bit_around_obstacles() {
    let (fmu, native) = assert_same_run("square_obstacles");
    assert_eq!(native.stop, Stop::Completed);
    // The navigator really worked here: it changed the reference at some points.
    assert!(fmu.points.iter().any(|p| p.flags[1]), "never steered");
    // `arrived` at T is the master's goal verdict.
    let arrived = fmu.points.last().unwrap().flags[0];
    assert_eq!(Some(arrived), native.reached);
    assert!(arrived, "square_obstacles reaches its goal");
}

#[test]
fn fmu_loop_matches_the_native_master_bit_for_bit_without_obstacles() {
    let (fmu, native) = assert_same_run("circular");
    assert_eq!(native.stop, Stop::Completed);
    assert!(fmu.points.iter().all(|p| !p.flags[1]), "nothing to avoid");
}

#[test]
fn unreachable_goal_stops_both_loops_at_the_same_point_and_is_logged_once() {
    let fmu = run_fmu_loop("unreachable");
    let native = run_native("unreachable");
    let Stop::Unreachable { time, reason } = &native.stop else {
        panic!("native stop {:?}", native.stop);
    };
    let h = resolve("unreachable").scenario.communication_step;
    let n = fmu
        .stopped_unreachable_at
        .expect("the FMU said unreachable");
    assert_eq!(bits(n as f64 * h), bits(*time));
    // The native master records the rows before the stop; the FMU loop read one more.
    assert_eq!(fmu.points.len(), native.rows.len() + 1);
    for (p, &(v_d, theta_d, _)) in fmu.points.iter().zip(&native.rows) {
        assert_eq!((bits(p.v_d), bits(p.theta_d)), (bits(v_d), bits(theta_d)));
    }
    let logged: Vec<_> = fmu
        .navigator_log
        .iter()
        .filter(|m| m.contains("unreachable"))
        .collect();
    assert_eq!(logged.len(), 1, "{:?}", fmu.navigator_log);
    assert!(
        logged[0].contains(reason.as_str()),
        "{logged:?} vs {reason}"
    );
}

// ------------------------------------------------------------------------------- FMU state

/// The Navigator's inputs of the first `steps` points of the FMU loop of `name`.
fn recorded_points(name: &str, steps: u64) -> Vec<Point> {
    let mut fmu_loop = FmuLoop::start(name, &resolve(name), false);
    let mut points = Vec::new();
    for n in 0..steps {
        let p = fmu_loop.point();
        fmu_loop.step(n, &p);
        points.push(p);
    }
    points
}

/// Feed one recorded point to an in-process model and read its outputs.
fn feed(model: &mut NavigatorModel, p: &Point) -> (f64, f64, [bool; 3]) {
    use fopid_fmu::fmi2::description::Value;
    let vars = model.variables().to_vec();
    let state = ModelState::StepComplete;
    for (var, &x) in vars
        .iter()
        .filter(|v| {
            v.var_type == fopid_fmu::fmi2::description::VarType::Real
                && v.causality == fopid_fmu::fmi2::description::Causality::Input
        })
        .zip(&p.reals)
    {
        model.set(var, Value::Real(x), state).unwrap();
    }
    let index = vars.iter().find(|v| v.name == "scan_index").unwrap();
    model
        .set(index, Value::Integer(p.scan_index), state)
        .unwrap();
    let get = |m: &mut NavigatorModel, name: &str| {
        let var = vars.iter().find(|v| v.name == name).unwrap();
        m.get(var).unwrap()
    };
    let real = |v| match v {
        Value::Real(x) => x,
        other => panic!("{other:?}"),
    };
    let boolean = |v| match v {
        Value::Boolean(b) => b,
        other => panic!("{other:?}"),
    };
    (
        real(get(model, "v_d")),
        real(get(model, "theta_d")),
        [
            boolean(get(model, "arrived")),
            boolean(get(model, "steering")),
            boolean(get(model, "unreachable")),
        ],
    )
}

fn in_process_model(fmus: &Fmus) -> NavigatorModel {
    let uri = fmus.navigator.resource_location().to_string();
    let mut m = NavigatorModel::instantiate(Some(&uri)).unwrap();
    m.setup_experiment(0.0, None).unwrap();
    m.exit_initialization().unwrap();
    m
}

#[test]
fn fmu_states_continue_bit_for_bit() {
    let name = "square_obstacles";
    // Long enough for plans and several scans (20 Hz) before and after the cut.
    let (cut, total) = (2500, 4000);
    let points = recorded_points(name, total);
    assert!(points.iter().any(|p| p.flags[1]), "the navigator steered");
    let fmus = package_fmus(&Scenario::load(name).unwrap());
    let h = resolve(name).scenario.communication_step;

    // In process: clone (what fmi2GetFMUstate keeps) and the serialised state, both taken
    // after the outputs at the cut were read but before its doStep.
    let mut m = in_process_model(&fmus);
    for (n, p) in points[..cut].iter().enumerate() {
        let out = feed(&mut m, p);
        assert_eq!((bits(out.0), bits(out.1)), (bits(p.v_d), bits(p.theta_d)));
        m.do_step(n as f64 * h, h).unwrap();
    }
    let read_at_cut = feed(&mut m, &points[cut]);
    let cloned = m.clone();
    let bytes = serialize_state(ModelState::StepComplete, &m).unwrap();
    let (state, restored) = deserialize_state::<NavigatorModel>(&bytes, &m.guid()).unwrap();
    assert_eq!(state, ModelState::StepComplete);
    for mut copy in [m, cloned, restored] {
        // The point at the cut was read already: same outputs again, then on.
        assert_eq!(feed(&mut copy, &points[cut]), read_at_cut);
        for (n, p) in points.iter().enumerate().skip(cut) {
            if n > cut {
                let out = feed(&mut copy, p);
                assert_eq!(
                    (bits(out.0), bits(out.1), out.2),
                    (bits(p.v_d), bits(p.theta_d), p.flags),
                    "point {n}"
                );
            }
            copy.do_step(n as f64 * h, h).unwrap();
        }
    }

    // Through the C ABI: serialise after the doStep of the cut, deserialise into another
    // instance, go on there.
    let mut a = fmus.navigator.instantiate("a", false).unwrap();
    start(&mut a);
    let w = {
        let world = fmus.world.instantiate("w", false).unwrap();
        wiring(
            &world,
            &a,
            resolve(name).scenario.world_description().sensors.count,
        )
    };
    let through = |i: &mut Instance, p: &Point| {
        i.set_real(&w.nav_reals, &p.reals).unwrap();
        i.set_integer(&[w.nav_scan_index], &[p.scan_index]).unwrap();
        let mut sp = [0.0; 2];
        i.get_real(&[w.v_d, w.theta_d], &mut sp).unwrap();
        (bits(sp[0]), bits(sp[1]))
    };
    for (n, p) in points[..=cut].iter().enumerate() {
        assert_eq!(through(&mut a, p), (bits(p.v_d), bits(p.theta_d)));
        a.do_step(n as f64 * h, h, true).unwrap();
    }
    let bytes = a.serialize_fmu_state().unwrap();
    let mut b = fmus.navigator.instantiate("b", false).unwrap();
    start(&mut b);
    b.deserialize_fmu_state(&bytes).unwrap();
    for (n, p) in points.iter().enumerate().skip(cut + 1) {
        assert_eq!(
            through(&mut b, p),
            (bits(p.v_d), bits(p.theta_d)),
            "point {n}"
        );
        b.do_step(n as f64 * h, h, true).unwrap();
    }
    // Garbage is refused, and the instance is not harmed beyond the error state.
    let mut c = fmus.navigator.instantiate("c", false).unwrap();
    start(&mut c);
    let e = c
        .deserialize_fmu_state(&bytes[..bytes.len() / 2])
        .unwrap_err();
    says(&e, &["corrupt or truncated"]);
}

/// A Jacobi-style master (libcosim, fmpy's `simulate_fmu`) reads the outputs right after
/// `fmi2DoStep`, before it sets the inputs of the new point: that read is a preview, the
/// inputs may still change, and the outputs read after they are set are the Gauss–Seidel
/// loop's bit for bit.
#[test]
fn reads_before_the_inputs_of_a_point_are_previews() {
    let name = "square_obstacles";
    let points = recorded_points(name, 1500);
    let fmus = package_fmus(&Scenario::load(name).unwrap());
    let h = resolve(name).scenario.communication_step;
    let mut nav = navigator_instance(&fmus);
    let world = fmus.world.instantiate("w", false).unwrap();
    let w = wiring(
        &world,
        &nav,
        resolve(name).scenario.world_description().sensors.count,
    );
    let mut previews_differ = 0;
    for (n, p) in points.iter().enumerate() {
        let mut before = [0.0; 2];
        nav.get_real(&[w.v_d, w.theta_d], &mut before).unwrap();
        nav.set_real(&w.nav_reals, &p.reals).unwrap();
        nav.set_integer(&[w.nav_scan_index], &[p.scan_index])
            .unwrap();
        let mut after = [0.0; 2];
        nav.get_real(&[w.v_d, w.theta_d], &mut after).unwrap();
        assert_eq!(
            (bits(after[0]), bits(after[1])),
            (bits(p.v_d), bits(p.theta_d)),
            "point {n}"
        );
        previews_differ += usize::from(before != after);
        nav.do_step(n as f64 * h, h, true).unwrap();
    }
    // The previews were made from the previous point's inputs: the loop moved, so some differ.
    assert!(previews_differ > 0);
}

// ------------------------------------------------------------------------------- bad input

fn navigator_instance(fmus: &Fmus) -> Instance {
    let mut i = fmus.navigator.instantiate("navigator", false).unwrap();
    start(&mut i);
    i
}

#[test]
fn bad_inputs_are_refused_with_a_message() {
    let scenario = Scenario::load("square_obstacles").unwrap();
    let fmus = package_fmus(&scenario);

    // NaN input, named.
    let mut i = navigator_instance(&fmus);
    let x = i.value_reference("x").unwrap();
    let e = i.set_real(&[x], &[f64::NAN]).unwrap_err();
    says(&e, &["input x = NaN is not a finite number"]);
    let range = i.value_reference("range_7").unwrap();
    assert_eq!(range, 1007);
    let mut i = navigator_instance(&fmus);
    let e = i.set_real(&[range], &[f64::INFINITY]).unwrap_err();
    says(&e, &["range_7"]);

    // Unknown value references (one past the last ray, a gap).
    let mut i = navigator_instance(&fmus);
    let rays = scenario.world_description().sensors.count as u32;
    for vr in [1000 + rays, 19] {
        let e = i.get_real(&[vr], &mut [0.0]).unwrap_err();
        says(&e, &[&format!("unknown value reference {vr}")]);
        i = navigator_instance(&fmus);
    }

    // An input changed after the outputs were read at the same point; the same value again
    // is fine, and after the doStep the inputs may change.
    let mut i = navigator_instance(&fmus);
    let v_d = i.value_reference("v_d").unwrap();
    let start_x = scenario.initial.x;
    i.set_real(&[x], &[start_x]).unwrap();
    i.get_real(&[v_d], &mut [0.0]).unwrap();
    i.set_real(&[x], &[start_x]).unwrap();
    let e = i.set_real(&[x], &[start_x + 0.01]).unwrap_err();
    says(&e, &["x", "once per communication point"]);
    let mut i = navigator_instance(&fmus);
    i.get_real(&[v_d], &mut [0.0]).unwrap();
    i.do_step(0.0, 1e-3, true).unwrap();
    i.set_real(&[x], &[start_x + 0.01]).unwrap();

    // A step before initialisation: the shell's state machine.
    let mut i = fmus.navigator.instantiate("early", false).unwrap();
    let e = i.do_step(0.0, 1e-3, true).unwrap_err();
    says(&e, &["Illegal call sequence", "fmi2DoStep"]);
}

#[test]
fn scenarios_with_other_rays_or_missing_files_are_refused() {
    let scenario = Scenario::load("square_obstacles").unwrap();
    let fmus = package_fmus(&scenario);
    let dir = tempfile::tempdir().unwrap();

    // Another ray count than the packaged table.
    let mut other = scenario.clone();
    let world = other
        .world
        .as_mut()
        .expect("square_obstacles has a [world]");
    world.sensors.count += 1;
    let path = dir.path().join("more_rays.toml");
    std::fs::write(&path, other.to_toml().unwrap()).unwrap();
    let mut i = fmus.navigator.instantiate("rays", false).unwrap();
    let vr = i.value_reference("scenario").unwrap();
    let e = i.set_string(&[vr], &[path.to_str().unwrap()]).unwrap_err();
    let count = scenario.world_description().sensors.count;
    says(
        &e,
        &[
            &format!("has {} range rays", count + 1),
            &format!("packaged with {count}"),
            "fopid fmu --model navigator",
        ],
    );
    // The same ray count is accepted (another built-in with the table's rays would be too).
    let mut i = fmus.navigator.instantiate("same", false).unwrap();
    let same = dir.path().join("same_rays.toml");
    std::fs::write(&same, scenario.to_toml().unwrap()).unwrap();
    i.set_string(&[vr], &[same.to_str().unwrap()]).unwrap();
    start(&mut i);

    // A missing scenario file: instantiate fails with the message.
    let resources = Path::new(fmus.navigator.directory()).join("resources/scenario.toml");
    std::fs::remove_file(&resources).unwrap();
    let e = fmus.navigator.instantiate("missing", true).unwrap_err();
    says(&e, &["scenario.toml"]);
    // And a missing file named by the parameter.
    let fmus = package_fmus(&scenario);
    let mut i = fmus.navigator.instantiate("named", false).unwrap();
    let e = i
        .set_string(&[vr], &["/nonexistent/nowhere.toml"])
        .unwrap_err();
    says(&e, &["nowhere.toml"]);
}

// ------------------------------------------------------------------------------- packaging

/// `fopid fmu --model navigator --scenario NAME` writes Navigator.fmu with the scenario's
/// description and the scenario itself as resources/scenario.toml; FMI 3.0 is refused.
#[test]
fn fopid_fmu_packages_the_navigator_of_a_scenario() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let run = |extra: &[&str]| {
        std::process::Command::new(env!("CARGO_BIN_EXE_fopid"))
            .args([
                "fmu",
                "--model",
                "navigator",
                "--scenario",
                "circular",
                "--out",
            ])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    let ok = run(&[]);
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let path = out.join(package::NAVIGATOR_FILE_NAME);
    assert_eq!(
        String::from_utf8_lossy(&ok.stdout).trim(),
        path.display().to_string()
    );
    let fmu = Fmu::open(&path).unwrap();
    assert_eq!(fmu.co_simulation().model_identifier, "Navigator");
    let circular = Scenario::load("circular").unwrap();
    let xml = std::fs::read_to_string(fmu.directory().join("modelDescription.xml")).unwrap();
    assert_eq!(xml, package::navigator_description(&circular).unwrap());
    let packaged =
        std::fs::read_to_string(fmu.directory().join("resources/scenario.toml")).unwrap();
    assert_eq!(
        Scenario::from_toml(&packaged, "packaged")
            .unwrap()
            .to_toml()
            .unwrap(),
        circular.to_toml().unwrap()
    );
    let refused = run(&["--fmi-version", "3"]);
    assert!(!refused.status.success());
    assert!(
        String::from_utf8_lossy(&refused.stderr).contains("FMI 2.0 FMU only"),
        "{}",
        String::from_utf8_lossy(&refused.stderr)
    );
}
