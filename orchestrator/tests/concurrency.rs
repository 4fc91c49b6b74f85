//! Many FMU instances at once in one process: an FMI 2.0 instance owns all its state (FMI 2.0
//! §2.1.5: no mutable global state), and each loop below is wired only to itself, hence
//! running 16 closed loops side by side on 16 threads must give every sample bit for bit what
//! the same 16 loops give one after the other.
//!
//! One `RobotWorld.fmu` and one `FopidController.fmu` are opened through our importer (one
//! `dlopen` each: every instance calls the same loaded library, so a global variable in either
//! would be shared by all of them). Each loop is the master's closed loop ([`Master`]) over a
//! RobotWorld instance (the plant, through [`WorldFmu`]) and two controller instances
//! ([`FmuController`]): 16 worlds, 32 controllers. The loops differ: the paper's five path
//! references in turn (the world instance's `scenario` parameter set to the same built-in),
//! each from a start pose shifted by the loop's index, so a value leaking from one instance
//! into another would change that loop's samples.
//!
//! Run with `cargo test --release -p fopid-orchestrator --test suite concurrency::` (the FMU
//! binaries built first: `cargo build --release -p fopid-robot-world-fmu`).
use std::sync::{Arc, Condvar, Mutex};
use std::time::{Duration, Instant};

use fopid_cosim::master::{ClosedLoop, FmuController, Master, RunOptions, StepRecord};
use fopid_importer::{Fmu, Instance};
use fopid_robot::plant::{Plant, PlantError, PlantOutputs};
use fopid_robot::reference::Reference;
use fopid_robot::scenario::{BUILTINS, PlantKind, ResolvedScenario, Scenario};
use fopid_ssp::package::{self, FmuBinary};

use crate::common::our_fmu;

/// Loops run at once.
const LOOPS: usize = 16;
/// Simulated time of each loop, s (10 000 steps of the scenarios' h = 1 ms): long enough
/// (about 70 ms of computing per loop) that the scheduler interleaves the 16 threads on a
/// 2-core machine instead of running each to its end in one time slice.
const DURATION: f64 = 10.0;

/// A RobotWorld instance as the master's plant: `wheel_inputs = true` (the master's u_r, u_l
/// of eq. 16–17 go straight to the wheels), outputs read after initialisation and after every
/// `fmi2DoStep` (t_n = n·h from the step count n, as the master counts).
struct WorldFmu {
    instance: Instance,
    /// v, θ, ω, x, y.
    outputs_vr: [u32; 5],
    /// u_r, u_l.
    inputs_vr: [u32; 2],
    steps: u64,
    outputs: PlantOutputs,
}

impl WorldFmu {
    /// An instance of `fmu` on the built-in scenario `s.name` (its `scenario` parameter), from
    /// the start pose `s.initial`, initialised for an experiment ending at `stop`.
    fn new(fmu: &Arc<Fmu>, s: &Scenario, stop: f64) -> Self {
        let mut instance = fmu.instantiate(&s.name, false).unwrap();
        let vr = |name: &str| fmu.value_reference(name).unwrap();
        instance.set_string(&[vr("scenario")], &[&s.name]).unwrap();
        let pose = [vr("x0"), vr("y0"), vr("theta0")];
        let start = [s.initial.x, s.initial.y, s.initial.theta];
        instance.set_real(&pose, &start).unwrap();
        instance
            .set_boolean(&[vr("wheel_inputs")], &[true])
            .unwrap();
        instance.setup_experiment(None, 0.0, Some(stop)).unwrap();
        instance.enter_initialization_mode().unwrap();
        instance.exit_initialization_mode().unwrap();
        let mut world = WorldFmu {
            instance,
            outputs_vr: ["v", "theta", "omega", "x", "y"].map(vr),
            inputs_vr: [vr("u_r"), vr("u_l")],
            steps: 0,
            outputs: PlantOutputs::default(),
        };
        world.read_outputs();
        world
    }

    fn read_outputs(&mut self) {
        let mut y = [0.0; 5];
        self.instance.get_real(&self.outputs_vr, &mut y).unwrap();
        let [v, theta, omega, x, y] = y;
        self.outputs = PlantOutputs {
            v,
            theta,
            omega,
            x,
            y,
        };
    }
}

impl Plant for WorldFmu {
    fn outputs(&self) -> PlantOutputs {
        self.outputs
    }

    fn advance(&mut self, u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError> {
        self.instance
            .set_real(&self.inputs_vr, &[u_r, u_l])
            .unwrap();
        let t = self.steps as f64 * h;
        self.instance.do_step(t, h, true).unwrap();
        self.steps += 1;
        self.read_outputs();
        Ok(())
    }
}

/// RobotWorld.fmu packaged from this build (its resources' scenario: `circular` on the
/// rapier plant, whose 9 rays every paper scenario shares) into a temporary directory kept
/// alive by the guard, opened once.
fn world_fmu() -> (tempfile::TempDir, Arc<Fmu>) {
    let dir = tempfile::tempdir().unwrap();
    let library = package::locate_library(FmuBinary::RobotWorld).unwrap_or_else(|e| {
        panic!("{e}\n(build it first: cargo build --release -p fopid-robot-world-fmu)")
    });
    let mut scenario = Scenario::load("circular").unwrap();
    scenario.plant = PlantKind::Rapier;
    let path = package::write_robot_world_fmu(dir.path(), &library, &scenario).unwrap();
    (dir, Fmu::open(&path).unwrap())
}

/// Loop `k`: paper scenario k mod 5 on the rapier plant for [`DURATION`], its start pose
/// shifted by (3 cm, −2 cm, 0.05 rad) per round of five.
fn loop_scenario(k: usize) -> ResolvedScenario {
    let builtin = &BUILTINS[k % BUILTINS.len()];
    let mut s = Scenario::from_toml(builtin.toml, builtin.name).unwrap();
    s.plant = PlantKind::Rapier;
    s.duration = DURATION;
    let round = (k / BUILTINS.len()) as f64;
    s.initial.x += 0.03 * round;
    s.initial.y -= 0.02 * round;
    s.initial.theta += 0.05 * round;
    s.resolve(builtin.name).unwrap()
}

/// A meeting point for [`LOOPS`] threads with a time-out, so that a loop that fails before
/// it arrives leaves the others a clear failure instead of a hang.
struct Rendezvous {
    arrived: Mutex<usize>,
    all_here: Condvar,
}

impl Rendezvous {
    /// How long a thread waits for the others, s: the 16 loops take well under a second.
    const PATIENCE: Duration = Duration::from_secs(60);

    fn new() -> Rendezvous {
        Rendezvous {
            arrived: Mutex::new(0),
            all_here: Condvar::new(),
        }
    }

    /// Arrive and wait for every loop; whether all [`LOOPS`] were here at once.
    fn arrive(&self) -> bool {
        let mut n = self.arrived.lock().unwrap();
        *n += 1;
        self.all_here.notify_all();
        let (n, _) = self
            .all_here
            .wait_timeout_while(n, Self::PATIENCE, |n| *n < LOOPS)
            .unwrap();
        *n >= LOOPS
    }
}

/// Every recorded row of one loop's run, as the bits of its numbers (and the steering flag),
/// followed by the run's ISE_v and ISE_θ. With `halfway`, the loop meets the others there
/// after half its steps and records whether all of them were there ([`Rendezvous::arrive`]).
fn run_loop(
    world: &Arc<Fmu>,
    controller: &Arc<Fmu>,
    r: &ResolvedScenario,
    mut halfway: Option<(&Rendezvous, &mut bool)>,
) -> Vec<u64> {
    let s = &r.scenario;
    let stop = r.stop_time();
    let plant = WorldFmu::new(world, s, stop);
    let reference = Reference::new(s.reference.clone(), &plant.outputs()).unwrap();
    let fmu_controller = |name: &str, params| {
        Box::new(FmuController::new(controller, name, params, 0.0, Some(stop), false).unwrap())
    };
    let mut master = Master::new(ClosedLoop {
        plant: Box::new(plant),
        reference,
        velocity: fmu_controller("velocity", &r.velocity),
        azimuth: fmu_controller("azimuth", &r.azimuth),
        h: s.communication_step,
        steps: r.steps,
        limits: s.limits,
        wrap_azimuth: r.azimuth.wrap_error,
        avoidance: None,
        navigator: None,
        goal: s.goal_point(),
    })
    .unwrap();
    let mut bits = Vec::new();
    let mut rows = 0;
    let summary = master
        .run(RunOptions::default(), &mut |row: &StepRecord| {
            bits.extend(row_bits(row));
            rows += 1;
            if rows == r.steps / 2
                && let Some((rendezvous, together)) = halfway.take()
            {
                *together = rendezvous.arrive();
            }
            Ok(())
        })
        .unwrap();
    assert_eq!(summary.steps, r.steps, "{}: {:?}", s.name, summary.stop);
    bits.extend([summary.ise_v.to_bits(), summary.ise_theta.to_bits()]);
    bits
}

/// Words per recorded row: its 16 numbers and the steering flag.
const ROW: usize = 17;

fn row_bits(r: &StepRecord) -> [u64; ROW] {
    let (p, q) = (&r.plant, &r.reference);
    let numbers = [
        r.time, p.v, p.theta, p.omega, p.x, p.y, q.v_d, q.theta_d, q.x_ref, q.y_ref, r.u_v,
        r.u_phi, r.u_r, r.u_l, r.e_v, r.e_theta,
    ];
    let mut bits = [u64::from(r.avoiding); ROW];
    for (b, x) in bits.iter_mut().zip(numbers) {
        *b = x.to_bits();
    }
    bits
}

/// 16 closed loops of FMUs (16 RobotWorld and 32 FopidController instances of one loaded
/// library each) on 16 threads at once give every recorded sample bit for bit what the same
/// loops give one at a time; all 16 are running at one instant (each waits for the others
/// halfway through its run: on 2 cores a timing check of overlap failed when another test
/// held the cores, the last thread starting 25 ms after the first had ended), and the 16 loops
/// differ from each other (so a crossed wire would show).
#[test]
fn sixteen_fmu_loops_on_threads_equal_the_loops_one_at_a_time() {
    let (_controller_dir, controller) = our_fmu();
    let (_world_dir, world) = world_fmu();
    let scenarios: Vec<ResolvedScenario> = (0..LOOPS).map(loop_scenario).collect();
    let halfway = Rendezvous::new();
    let started = Instant::now();
    let concurrent: Vec<(Vec<u64>, bool)> = std::thread::scope(|scope| {
        let threads: Vec<_> = scenarios
            .iter()
            .map(|r| {
                let (world, controller, halfway) = (&world, &controller, &halfway);
                scope.spawn(move || {
                    let mut together = false;
                    let bits = run_loop(world, controller, r, Some((halfway, &mut together)));
                    (bits, together)
                })
            })
            .collect();
        threads.into_iter().map(|t| t.join().unwrap()).collect()
    });
    let parallel_time = started.elapsed();
    let started = Instant::now();
    let one_at_a_time: Vec<Vec<u64>> = scenarios
        .iter()
        .map(|r| run_loop(&world, &controller, r, None))
        .collect();
    let sequential_time = started.elapsed();
    println!(
        "{LOOPS} loops of {DURATION} s: on {LOOPS} threads {parallel_time:.2?}, one at a time \
         {sequential_time:.2?}"
    );

    let together = concurrent.iter().filter(|c| c.1).count();
    assert_eq!(
        together, LOOPS,
        "only {together} of the {LOOPS} loops were halfway through their runs at one instant"
    );
    for (k, ((bits, _), alone)) in concurrent.iter().zip(&one_at_a_time).enumerate() {
        let name = &scenarios[k].scenario.name;
        assert_eq!(bits.len(), alone.len(), "loop {k} ({name})");
        if let Some(i) = (0..bits.len()).find(|&i| bits[i] != alone[i]) {
            panic!(
                "loop {k} ({name}): word {i} (row {}, field {}) is {} on a thread, {} alone",
                i / ROW,
                i % ROW,
                f64::from_bits(bits[i]),
                f64::from_bits(alone[i])
            );
        }
    }
    for k in 0..LOOPS {
        for j in 0..k {
            assert_ne!(one_at_a_time[k], one_at_a_time[j], "loops {j} and {k}");
        }
    }
}
