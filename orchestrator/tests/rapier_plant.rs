//! The rapier plant adapter against the paper's model (with enough friction for the wheels not
//! to slip, the rapier robot must follow eq. 14's trajectory) and the adapter's own contract (outputs, errors, every scenario runs on it).
//!
//! Simulation-heavy: run with `cargo test --release -p fopid-orchestrator --test suite rapier_plant::`.
use std::sync::{Arc, Mutex};

use fopid_cosim::master::{
    self, ClosedLoop, Controllers, InProcessController, Master, RunOptions, RunSummary, Stop,
};
use fopid_robot::plant::{ContactSummary, Plant, PlantError, PlantOutputs, RapierRobot, Sensing};
use fopid_robot::reference::Reference;
use fopid_robot::scenario::{BUILTINS, PlantKind, ResolvedScenario, Scenario};

/// Slip bookkeeping of a run: number of steps in which a wheel slid, and the last such time.
#[derive(Debug, Default, Clone, Copy)]
struct Slip {
    steps: u64,
    last: f64,
}

/// The rapier plant, recording after every step whether a wheel's traction hit μN.
struct Watched {
    inner: RapierRobot,
    slip: Arc<Mutex<Slip>>,
}

impl Plant for Watched {
    fn outputs(&self) -> PlantOutputs {
        self.inner.outputs()
    }
    fn advance(&mut self, u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError> {
        self.inner.advance(u_r, u_l, h)?;
        let w = self.inner.world();
        if w.traction().sliding.iter().any(|&s| s) {
            let mut s = self.slip.lock().unwrap();
            s.steps += 1;
            s.last = w.time();
        }
        Ok(())
    }
    fn sensing(&self) -> Option<Sensing<'_>> {
        self.inner.sensing()
    }
    fn contacts(&self) -> Option<ContactSummary> {
        self.inner.contacts()
    }
}

fn resolve(s: Scenario) -> ResolvedScenario {
    let name = s.name.clone();
    s.resolve(&name).expect("valid scenario")
}

/// Run a scenario on the rapier plant (friction μ) through a master built by hand around the
/// watched plant, in-process controllers.
fn run_rapier(name: &str, mu: f64) -> (RunSummary, Slip) {
    let mut s = Scenario::load(name).unwrap();
    s.plant = PlantKind::Rapier;
    let r = resolve(s);
    let mut desc = r.scenario.world_description();
    desc.mu = mu;
    let slip = Arc::new(Mutex::new(Slip::default()));
    let plant = Watched {
        inner: RapierRobot::new(&desc).unwrap(),
        slip: slip.clone(),
    };
    let reference = Reference::new(r.scenario.reference.clone(), &plant.outputs()).unwrap();
    let mut m = Master::new(ClosedLoop {
        plant: Box::new(plant),
        reference,
        velocity: Box::new(
            InProcessController::new("velocity", r.velocity.clone(), Some(r.stop_time())).unwrap(),
        ),
        azimuth: Box::new(
            InProcessController::new("azimuth", r.azimuth.clone(), Some(r.stop_time())).unwrap(),
        ),
        h: r.scenario.communication_step,
        steps: r.steps,
        limits: r.scenario.limits,
        wrap_azimuth: r.azimuth.wrap_error,
        avoidance: None,
        navigator: None,
        goal: r.scenario.goal_point(),
    })
    .unwrap();
    let summary = m.run(RunOptions::default(), &mut |_| Ok(())).unwrap();
    let slip = *slip.lock().unwrap();
    (summary, slip)
}

fn run_paper(name: &str) -> RunSummary {
    let r = resolve(Scenario::load(name).unwrap());
    let mut m = master::from_scenario(&r, &Controllers::InProcess).unwrap();
    m.run(RunOptions::default(), &mut |_| Ok(())).unwrap()
}

fn distance(a: &PlantOutputs, b: &PlantOutputs) -> f64 {
    (a.x - b.x).hypot(a.y - b.y)
}

/// Test 3. Without wheel slip the rapier world is the paper's eq. 14 + eq. 5 (rapier-world's
/// crate docs derive it), so the same controller gains must bring both plants to the same
/// place. Grip that never saturates (μ = 10; checked: not one sliding step) isolates the
/// numerical difference (trapezoidal wheel/chassis update and rapier's symplectic position
/// update vs the exact ZOH + Gauss–Legendre paper plant): both scenarios end within 1 cm.
///
/// With the default grip μ = 0.8 both scenarios start with the wheels sliding: from rest the
/// velocity loop's first outputs (u_v ≈ Kp·v_d) demand M·b1·2u_v ≫ the friction limit
/// 2·μ·M·g/2 = 188 N. For the circular scenario (v_d = 0.25 m/s) that lasts 38 ms and the end
/// points still agree within 1 cm; for the sinusoidal one (v_d = 1 m/s, u_v ≈ 28 → ≈ 1100 N)
/// it lasts longer and the robot, which steers open-loop in position (only v and θ are
/// controlled), keeps the few centimetres it lost — physics the paper's model (infinite grip)
/// does not have. The μ = 10 run of the same scenario proves the difference is the slip.
#[test]
fn no_slip_agreement_with_the_paper_plant_on_circular_and_sinusoidal() {
    // (scenario, μ, whether the wheels slide, whether the end points agree within 1 cm)
    for (name, mu, slides, within_1cm) in [
        ("circular", 10.0, false, true),
        ("sinusoidal", 10.0, false, true),
        ("circular", 0.8, true, true),
        ("sinusoidal", 0.8, true, false),
    ] {
        let paper = run_paper(name);
        let (rapier, slip) = run_rapier(name, mu);
        assert_eq!(paper.stop, Stop::Completed);
        assert_eq!(rapier.stop, Stop::Completed);
        let d = distance(&paper.final_outputs, &rapier.final_outputs);
        let dtheta = paper.final_outputs.theta - rapier.final_outputs.theta;
        println!(
            "{name:<10} mu = {mu:>4}: final positions {d:.3e} m apart, headings {dtheta:.2e} rad, \
             {} sliding steps (last at t = {:.3} s)",
            slip.steps, slip.last
        );
        if slides {
            // Only in the start-up transient.
            assert!(slip.steps > 0, "{name}: expected start-up wheel slip");
            assert!(slip.last < 1.0, "{name}: slip after the start: {slip:?}");
        } else {
            assert_eq!(slip.steps, 0, "{name}, mu = {mu}: grip saturated {slip:?}");
        }
        if within_1cm {
            assert!(d < 0.01, "{name}, mu = {mu}: {d} m apart");
            assert!(dtheta.abs() < 1e-3, "{name}, mu = {mu}: {dtheta} rad apart");
        } else {
            assert!(d > 0.01, "{name}, mu = {mu}: the slip should show: {d} m");
        }
    }
}

/// Every built-in paper scenario runs on the rapier plant (`--plant rapier`), stably and
/// ending where the paper plant ends to within a few centimetres (the sinusoidal start-up
/// makes the wheels slide, see above).
#[test]
fn every_paper_scenario_runs_on_the_rapier_plant() {
    for b in &BUILTINS {
        let paper = run_paper(b.name);
        let mut s = Scenario::from_toml(b.toml, b.name).unwrap();
        s.plant = PlantKind::Rapier;
        let r = resolve(s);
        let mut m = master::from_scenario(&r, &Controllers::InProcess).unwrap();
        let rapier = m.run(RunOptions::default(), &mut |_| Ok(())).unwrap();
        assert_eq!(rapier.stop, Stop::Completed, "{}", b.name);
        let d = distance(&paper.final_outputs, &rapier.final_outputs);
        println!(
            "{:<10}: rapier vs paper final positions {d:.3e} m apart",
            b.name
        );
        assert!(d < 0.1, "{}: {d}", b.name);
        // Open plane without obstacles: no collisions, clearance ∞ (reported as such).
        let c = rapier.contacts.expect("the rapier plant reports contacts");
        assert_eq!(c.collisions, 0);
        assert_eq!(c.min_clearance, f64::INFINITY);
        assert!(paper.contacts.is_none(), "the paper plant has no obstacles");
    }
}

/// The adapter's outputs are the world's pose, forward speed and yaw rate; a constant equal
/// input drives the robot straight to the free-running speed of eq. 14, v = −2 b1 u / a1
/// (grip not saturated: small input).
#[test]
fn adapter_outputs_follow_eq_14_straight_line() {
    let s = Scenario::load("circular").unwrap();
    let desc = s.world_description();
    let p = s.robot;
    let mut plant = RapierRobot::new(&desc).unwrap();
    let u = 0.2;
    for _ in 0..20_000 {
        plant.advance(u, u, 1e-3).unwrap();
    }
    let o = plant.outputs();
    let v_inf = -2.0 * p.b1() * u / p.a1();
    assert!((o.v - v_inf).abs() < 1e-6 * v_inf, "{} vs {v_inf}", o.v);
    assert!(
        o.theta.abs() < 1e-9 && o.omega.abs() < 1e-9 && o.y.abs() < 1e-9,
        "{o:?}"
    );
    // x(t) = v∞ (t − (1 − e^{a1 t})/(−a1)) for the first-order response from rest.
    let t = 20.0;
    let x = v_inf * (t - (1.0 - (p.a1() * t).exp()) / -p.a1());
    assert!((o.x - x).abs() < 1e-4, "{} vs {x}", o.x);
    assert!(plant.sensing().is_none(), "no [world] table: no sensors");
}

#[test]
fn adapter_rejects_bad_steps_and_inputs_by_name() {
    let s = Scenario::load("circular").unwrap();
    let mut plant = RapierRobot::new(&s.world_description()).unwrap();
    let e = plant.advance(0.0, 0.0, 0.0).unwrap_err();
    assert!(matches!(e, PlantError::Step(_)), "{e}");
    let e = plant.advance(f64::NAN, 0.0, 1e-3).unwrap_err();
    assert!(e.to_string().contains("u_r"), "{e}");
    let e = plant.advance(0.0, f64::INFINITY, 1e-3).unwrap_err();
    assert!(e.to_string().contains("u_l"), "{e}");
}

#[test]
fn rapier_scenarios_with_bad_worlds_are_clear_errors() {
    let base = Scenario::load("box_on_path").unwrap();
    let text = toml::to_string(&base).unwrap();
    // The start pose inside the box.
    let bad = text.replace("[initial]\nx = 0.0", "[initial]\nx = 4.0");
    assert_ne!(bad, text, "the serialised scenario has an [initial] table");
    let e = Scenario::from_toml(&bad, "start-in-box").unwrap_err();
    assert!(e.to_string().contains("overlaps box"), "{e}");
    // A moving start cannot be honoured by the world (it starts at rest).
    let bad = text.replace("\nv = 0.0\n", "\nv = 0.3\n");
    let e = Scenario::from_toml(&bad, "moving-start").unwrap_err();
    assert!(
        e.to_string().contains("v = 0.3") && e.to_string().contains("at rest"),
        "{e}"
    );
    // A non-convex polygon is named.
    let bad = format!(
        "{text}\n[[world.obstacles]]\nshape = \"polygon\"\nname = \"star\"\n\
         vertices = [[0.0, 3.0], [1.0, 3.0], [0.5, 3.2], [1.0, 3.5], [0.0, 3.5]]\n"
    );
    let e = Scenario::from_toml(&bad, "star").unwrap_err();
    assert!(e.to_string().contains("star"), "{e}");
    // A typo in the world table names the key.
    let bad = text.replace("[world.arena]", "[world.arena]\nx_mni = 1.0");
    let e = Scenario::from_toml(&bad, "typo").unwrap_err();
    assert!(e.to_string().contains("x_mni"), "{e}");
}

/// The plant alone in a loop (no controllers): the box_on_path world with its 36 rays and the
/// open plane without sensors, driven by constant unequal inputs. Physics check: the robot
/// settles on the circle of eq. 14's steady state, radius v∞/ω∞ with v∞ = −b1 (u_r + u_l)/a1,
/// ω∞ = −b2 (u_r − u_l)/a2 (grip not saturated). Prints the cost per step (release build).
#[test]
fn plant_alone_settles_on_the_eq_14_circle_and_reports_its_cost() {
    let (u_r, u_l, dt, steps) = (0.3, 0.1, 1e-3, 40_000);
    for name in ["box_on_path", "circular"] {
        let s = Scenario::load(name).unwrap();
        let p = s.robot;
        let mut plant = RapierRobot::new(&s.world_description()).unwrap();
        let rays = plant.sensing().map_or(0, |s| s.ranges.len());
        let centre = |o: &PlantOutputs, radius: f64| {
            (o.x - radius * o.theta.sin(), o.y + radius * o.theta.cos())
        };
        let v = -p.b1() * (u_r + u_l) / p.a1();
        let w = -p.b2() * (u_r - u_l) / p.a2();
        let radius = v / w;
        let start = std::time::Instant::now();
        let mut centres = Vec::new();
        for k in 1..=steps {
            plant.advance(u_r, u_l, dt).unwrap();
            if k % (steps / 2) == 0 {
                centres.push(centre(&plant.outputs(), radius));
            }
        }
        let us = start.elapsed().as_secs_f64() * 1e6 / steps as f64;
        let o = plant.outputs();
        assert!(
            (o.v - v).abs() < 1e-6 && (o.omega - w).abs() < 1e-6,
            "{o:?}"
        );
        // Eq. 5 on a circle: the centre (x − R sin θ, y + R cos θ) stays put (t = 20 s, 40 s).
        let (c1, c2) = (centres[0], centres[1]);
        assert!(
            (c1.0 - c2.0).hypot(c1.1 - c2.1) < 1e-4,
            "{name}: {c1:?} vs {c2:?}"
        );
        assert_eq!(plant.contacts().unwrap().collisions, 0);
        println!("{name:<12} ({rays:>2} rays): {us:.2} µs per plant step (dt = 1 ms)");
    }
}

/// The adapter's sensing is the world's held scan: the scan index steps every 50 plant steps
/// of 1 ms (the default 20 Hz, scan k at t = k/20 s), the scan pose is the plant's own
/// outputs (x, y, θ) at the step that cast it and stays there until the next scan, and the
/// readings are the world's.
#[test]
fn sensing_carries_the_held_scan_and_its_pose() {
    let s = Scenario::load("box_on_path").unwrap();
    let desc = s.world_description();
    assert_eq!(desc.sensors.rate, 20.0);
    let mut plant = RapierRobot::new(&desc).unwrap();
    let first = plant.sensing().unwrap();
    assert_eq!(first.scan_index, 0);
    let o = plant.outputs();
    assert_eq!(
        (first.scan_pose.x, first.scan_pose.y, first.scan_pose.theta),
        (o.x, o.y, o.theta)
    );
    let mut held = (o.x, o.y, o.theta);
    for n in 1..=1000_u64 {
        plant.advance(0.3, 0.1, 1e-3).unwrap();
        let sensing = plant.sensing().unwrap();
        let world = plant.world();
        assert_eq!(sensing.scan_index, n / 50, "step {n}");
        assert_eq!(sensing.scan_index, world.scan_index());
        assert_eq!(sensing.scan_pose, world.scan_pose());
        assert_eq!(sensing.ranges, world.ranges());
        let scan = (
            sensing.scan_pose.x,
            sensing.scan_pose.y,
            sensing.scan_pose.theta,
        );
        let o = plant.outputs();
        if n % 50 == 0 {
            held = (o.x, o.y, o.theta);
        } else {
            // Held from an earlier step while the robot drives on.
            assert_ne!((o.x, o.y, o.theta), held, "step {n}");
        }
        assert_eq!(scan, held, "step {n}");
    }
}
