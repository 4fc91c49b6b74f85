//! The DC motor of `[robot.motor]` in both plants against the motor's closed-form behaviour:
//! the free-running speed G k_t V/(R c + G² k_t²), the first-order velocity step response of
//! the resistive motor, the stall torque G k_t min(V/R, i_max), and the armature current's
//! rise with the electrical time constant L/R; then the supply limit in closed loop.
//!
//! Derivations (wheel i, gear ratio G, torque constant k_t = k_e, resistance R, inductance L):
//! with L = 0 the armature current is (V − k_t G φ̇)/R, so eq. 11 becomes
//! I_w φ̈ + (c + G²k_t²/R) φ̇ = (G k_t/R) V − r D. For a robot driven straight (both wheels at
//! V) the chassis adds M r²/2 per wheel to the inertia (eq. 10), so
//! v(t) = v_∞ (1 − e^(−t/τ_m)), τ_m = (M r² + 2 I_w)/(2 c_V), v_∞ = r φ̇_nl.
use crate::common::rel;
use fopid_cosim::master::{Controllers, RunOptions, from_scenario};
use fopid_robot::plant::{InitialState, PaperRobot, Plant, RapierRobot, RobotParameters};
use fopid_robot::scenario::{PlantKind, Scenario};
use rapier_world::{DcMotor, WorldDescription};

/// The documented example scenario with motors.
const EXAMPLE: &str = concat!(
    env!("CARGO_MANIFEST_DIR"),
    "/scenarios/examples/square_motor.toml"
);

/// The documented example's motor, read from the example (the one place its constants live).
fn example_motor() -> DcMotor {
    Scenario::load(EXAMPLE).unwrap().robot.motor.unwrap()
}

fn robot_with(motor: DcMotor) -> RobotParameters {
    RobotParameters {
        motor: Some(motor),
        ..RobotParameters::default()
    }
}

fn paper(motor: DcMotor) -> PaperRobot {
    PaperRobot::new(robot_with(motor), InitialState::default()).unwrap()
}

fn rapier(motor: DcMotor) -> RapierRobot {
    let description = WorldDescription {
        robot: robot_with(motor),
        ..WorldDescription::default()
    };
    RapierRobot::new(&description).unwrap()
}

fn run(plant: &mut dyn Plant, u: [f64; 2], h: f64, steps: u64) {
    for _ in 0..steps {
        plant.advance(u[0], u[1], h).unwrap();
    }
}

#[test]
fn free_running_speed_is_g_kt_v_over_r_c_plus_g2_kt2() {
    let p = RobotParameters::default();
    for inductance in [0.0, 8.2e-5] {
        let m = DcMotor {
            inductance,
            ..example_motor()
        };
        let g = m.gear_ratio * m.torque_constant;
        let expected = g * 12.0 / (m.resistance * p.c + g * g);
        assert!(rel(m.no_load_speed(12.0, p.c), expected) < 1e-15);
        // 2 s is > 100 mechanical time constants (τ_m ≈ 11 ms for this motor).
        let mut robot = paper(m);
        run(&mut robot, [12.0, 12.0], 1e-3, 2000);
        let w = robot.wheel_speeds();
        assert!(
            rel(w[0], expected) < 1e-9,
            "paper L={inductance}: {w:?} vs {expected}"
        );
        assert!(rel(robot.outputs().v, expected * p.r) < 1e-9);
        let mut world = rapier(m);
        run(&mut world, [12.0, 12.0], 1e-3, 2000);
        let w = world.world().wheel_speeds();
        assert!(
            rel(w[0], expected) < 1e-6,
            "world L={inductance}: {w:?} vs {expected}"
        );
        assert!(rel(w[1], expected) < 1e-6);
        // Free running, the current only overcomes the viscous friction: c φ̇ = G k_t i.
        let i = world.world().motor_currents()[0];
        assert!(rel(i, p.c * expected / g) < 1e-5, "{i}");
    }
}

#[test]
fn resistive_motor_step_response_is_first_order_with_the_back_emf_damping() {
    let m = DcMotor {
        current_limit: f64::INFINITY,
        inductance: 0.0,
        ..example_motor()
    };
    let p = RobotParameters::default();
    let g = m.gear_ratio * m.torque_constant;
    let c_v = p.c + g * g / m.resistance;
    let tau_m = (p.mass * p.r * p.r + 2.0 * p.inertia_w) / (2.0 * c_v);
    // 1.5 V: the start's traction force M v̇(0)/2 = 76 N stays under μ M g/2 = 94 N (no slip).
    let v_inf = p.r * g * 1.5 / (m.resistance * p.c + g * g);
    let mut robot = paper(m);
    let mut world = rapier(m);
    for n in 1..=40 {
        robot.advance(1.5, 1.5, 1e-3).unwrap();
        world.advance(1.5, 1.5, 1e-3).unwrap();
        assert!(world.world().traction().sliding.iter().all(|s| !s));
        let t = n as f64 * 1e-3;
        let v = v_inf * (1.0 - (-t / tau_m).exp());
        // The paper plant's ZOH is exact.
        assert!(
            rel(robot.outputs().v, v) < 1e-10,
            "paper t = {t}: {} vs {v}",
            robot.outputs().v
        );
        // The world's trapezoidal rule: error O((h/τ_m)²) ≈ 1e-2 relative at h/τ_m ≈ 0.09,
        // shrinking as the response settles.
        assert!(
            rel(world.outputs().v, v) < 1e-2,
            "world t = {t}: {} vs {v}",
            world.outputs().v
        );
    }
}

#[test]
fn stall_torque_is_g_kt_times_the_current_limit() {
    // i_max = 3 A: the wheel force G k_t i_max / r = 68 N stays under the friction limit
    // μ M g / 2 = 94 N, so the wheels grip and the chassis takes the whole torque.
    let m = DcMotor {
        current_limit: 3.0,
        inductance: 0.0,
        ..example_motor()
    };
    let p = RobotParameters::default();
    let torque = m.gear_ratio * m.torque_constant * 3.0;
    assert_eq!(m.stall_torque(24.0), torque);
    // Unlimited, 24 V at stall would draw 24/0.299 = 80 A.
    assert!(m.stall_torque(24.0) < m.gear_ratio * m.torque_constant * 24.0 / m.resistance);
    // From rest both wheels push with the stall torque: (M r² + 2 I_w) v̇ = 2 r τ_s (eq. 10–11).
    let accel = 2.0 * p.r * torque / (p.mass * p.r * p.r + 2.0 * p.inertia_w);
    let h = 1e-6;
    let mut robot = paper(m);
    robot.advance(24.0, 24.0, h).unwrap();
    assert_eq!(robot.applied_inputs(), [m.resistance * 3.0; 2]);
    assert!(
        rel(robot.outputs().v / h, accel) < 1e-3,
        "{}",
        robot.outputs().v / h
    );
    let mut world = rapier(m);
    world.advance(24.0, 24.0, h).unwrap();
    assert!(
        rel(world.outputs().v / h, accel) < 1e-3,
        "{}",
        world.outputs().v / h
    );
    assert!(world.world().traction().sliding.iter().all(|s| !s));
}

#[test]
fn armature_current_rises_with_the_electrical_time_constant() {
    // A chassis so heavy it barely moves: the armature sees a locked rotor, so
    // i(t) = (V/R)(1 − e^(−t R/L)).
    let m = DcMotor {
        current_limit: f64::INFINITY,
        ..example_motor()
    };
    let heavy = RobotParameters {
        mass: 1e9,
        inertia_v: 1e9,
        inertia_w: 1e3,
        motor: Some(m),
        ..RobotParameters::default()
    };
    let tau_e = m.electrical_time_constant();
    assert!(rel(tau_e, 8.2e-5 / 0.299) < 1e-15);
    for (t, steps) in [(tau_e, 1_u64), (3.0 * tau_e, 30)] {
        let expected = (2.0 / m.resistance) * (1.0 - (-t / tau_e).exp());
        let mut robot = PaperRobot::new(heavy, InitialState::default()).unwrap();
        run(&mut robot, [2.0, 2.0], t / steps as f64, steps);
        let i = robot.motor_currents().unwrap();
        assert!(
            rel(i[0], expected) < 1e-6,
            "paper t = {t}: {i:?} vs {expected}"
        );
        let description = WorldDescription {
            robot: heavy,
            ..WorldDescription::default()
        };
        let mut world = RapierRobot::new(&description).unwrap();
        run(&mut world, [2.0, 2.0], t / steps as f64, steps);
        let i = world.world().motor_currents();
        assert!(
            rel(i[0], expected) < 1e-6,
            "world t = {t}: {i:?} vs {expected}"
        );
    }
}

#[test]
fn a_small_inductance_tends_to_the_resistive_motor() {
    // Singular perturbation: as L → 0 the 5-state model (exact ZOH) approaches the 3-state one.
    let resistive = DcMotor {
        inductance: 0.0,
        ..example_motor()
    };
    let mut gap = Vec::new();
    for inductance in [1e-5, 1e-6] {
        let mut a = paper(resistive);
        let mut b = paper(DcMotor {
            inductance,
            ..resistive
        });
        run(&mut a, [12.0, 4.0], 1e-3, 500);
        run(&mut b, [12.0, 4.0], 1e-3, 500);
        let (oa, ob) = (a.outputs(), b.outputs());
        gap.push((oa.x - ob.x).hypot(oa.y - ob.y));
    }
    // The gap shrinks with L (first order: L/R is the lag the current adds).
    assert!(gap[1] < 0.2 * gap[0] && gap[1] < 1e-5, "{gap:?}");
}

#[test]
fn no_trajectory_exceeds_the_supply() {
    for plant in [PlantKind::Paper, PlantKind::Rapier] {
        let mut s = Scenario::load(EXAMPLE).unwrap();
        s.plant = plant;
        s.duration = 10.0;
        // Hard gains, to drive the loops into the limits.
        s.velocity.Kp = Some(500.0);
        s.azimuth.Kp = Some(500.0);
        let resolved = s.resolve("square_motor").unwrap();
        // The FMU's limits are the supply.
        assert_eq!(
            (resolved.velocity.u_min, resolved.velocity.u_max),
            (-24.0, 24.0)
        );
        assert_eq!(
            (resolved.azimuth.u_min, resolved.azimuth.u_max),
            (-24.0, 24.0)
        );
        let mut master = from_scenario(&resolved, &Controllers::InProcess).unwrap();
        let mut peak = [0.0_f64; 4];
        let mut saturated = 0;
        let summary = master
            .run(
                RunOptions {
                    record_every: 1,
                    cost_bound: None,
                    goal_hold: None,
                },
                &mut |r| {
                    for (p, u) in peak.iter_mut().zip([r.u_v, r.u_phi, r.u_r, r.u_l]) {
                        *p = p.max(u.abs());
                    }
                    saturated += usize::from(r.u_r.abs() == 24.0);
                    Ok(())
                },
            )
            .unwrap();
        assert!(peak.iter().all(|&p| p <= 24.0), "{plant:?}: {peak:?}");
        assert!(summary.max_abs_u <= 24.0);
        assert!(
            saturated > 0,
            "{plant:?}: the hard gains never reached the supply"
        );
    }
}

#[test]
fn output_limits_beyond_the_supply_are_refused() {
    let mut s = Scenario::load(EXAMPLE).unwrap();
    s.azimuth.u_max = Some(30.0);
    let e = s.clone().resolve("m").unwrap_err().to_string();
    assert!(
        e.contains("[azimuth] u_max = 30") && e.contains("±24 V"),
        "{e}"
    );
    s.azimuth.u_max = None;
    s.velocity.u_min = Some(-25.0);
    let e = s.clone().resolve("m").unwrap_err().to_string();
    assert!(e.contains("[velocity] u_min = -25"), "{e}");
    // Tighter limits stay.
    s.velocity.u_min = Some(-12.0);
    let r = s.resolve("m").unwrap();
    assert_eq!((r.velocity.u_min, r.velocity.u_max), (-12.0, 24.0));
    // A bad motor constant is named.
    let text = std::fs::read_to_string(EXAMPLE).unwrap();
    let bad = text.replace("resistance = 0.299", "resistance = -1.0");
    let e = Scenario::from_toml(&bad, "bad.toml")
        .unwrap_err()
        .to_string();
    assert!(e.contains("motor.resistance = -1"), "{e}");
}
