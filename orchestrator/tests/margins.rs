//! Stability margins of the loops against integer-order closed forms (the fractional case is
//! checked against a numeric Bode evaluation in the Python suite, tests/python/test_margins.py).
//!
//! Plants (paper eq. 14 with eq. 16–17): velocity G_v = K/(s + p), K = 2 b1, p = −a1; azimuth
//! G_φ = K/(s (s + p)), K = 2 b2, p = −a2.
use crate::common::{assert_crossover_without_gain_limit, integer_pid, rel, square_motor};
use fopid_robot::plant::RobotParameters;
use fopid_studies::loop_robustness::margins::{LinearPlant, Loop, margins};
use rapier_world::DcMotor;

#[test]
fn pi_cancelling_the_velocity_pole_is_an_integrator() {
    // Ki = Kp p cancels the pole: L = Kp K / s, so ω_c = Kp K, PM = 90°, GM = ∞ and
    // |S| = ω/√(ω² + ω_c²) < 1 rises to its supremum 1 at high frequency.
    let p = RobotParameters::default();
    let (k, pole) = (2.0 * p.b1(), -p.a1());
    let kp = 10.0;
    let m = margins(
        &LinearPlant::new(&p),
        Loop::Velocity,
        &integer_pid(kp, kp * pole, 0.0),
    );
    assert_crossover_without_gain_limit(&m.crossings, kp * k, 90.0, "Ki = Kp p");
    assert!(
        m.sensitivity_peak <= 1.0 && m.sensitivity_peak > 0.9999,
        "{m:?}"
    );
}

#[test]
fn proportional_azimuth_loop_has_the_second_order_margins() {
    // L = Kp K/(s (s + p)): |L| = 1 at ω_c² = (−p² + √(p⁴ + 4 (Kp K)²))/2 and
    // PM = 90° − atan(ω_c/p); the phase tends to −180° without reaching it: GM = ∞.
    let p = RobotParameters::default();
    let (k, pole) = (2.0 * p.b2(), -p.a2());
    for kp in [0.5, 5.0, 50.0] {
        let g = kp * k;
        let wc = ((-pole * pole + (pole.powi(4) + 4.0 * g * g).sqrt()) / 2.0).sqrt();
        let m = margins(
            &LinearPlant::new(&p),
            Loop::Azimuth,
            &integer_pid(kp, 0.0, 0.0),
        );
        let pm = 90.0 - (wc / pole).atan().to_degrees();
        assert_crossover_without_gain_limit(&m.crossings, wc, pm, &format!("Kp {kp}"));
        // Ms against a dense evaluation of the closed form |s (s + p) / (s (s + p) + g)|.
        let ms = (0..2_000_000)
            .map(|i| {
                let w = 1e-2 * 10f64.powf(i as f64 * 5.0 / 2e6);
                let (re, im) = (-w * w, w * pole); // s (s + p) at s = jω
                ((re * re + im * im) / ((re + g).powi(2) + im * im)).sqrt()
            })
            .fold(0.0, f64::max);
        assert!(
            rel(m.sensitivity_peak, ms) < 1e-6,
            "Kp {kp}: {} vs {ms}",
            m.sensitivity_peak
        );
    }
}

#[test]
fn integral_control_of_the_motor_driven_velocity_has_the_classic_gain_margin() {
    // With an armature inductance the velocity loop is second order,
    // v/V = K / (s² + (p1 + p2) s + p1 p2) with (per unit of the sum voltage on both wheels)
    //   p1 + p2 = R/L − a1,  p1 p2 = −a1 R/L + 2 β g/(r L),  K = 2 β/L,
    //   β = r g/(M r² + 2 I_w), g = G k_t, a1 = −2c/(M r² + 2 I_w).
    // Pure integral control L(s) = Ki K/(s (s + p1)(s + p2)) crosses −180° at ω_p = √(p1 p2)
    // with GM = p1 p2 (p1 + p2)/(Ki K).
    // The documented example's motor (orchestrator/scenarios/examples/square_motor.toml).
    let motor = square_motor();
    assert!(motor.inductance > 0.0);
    let p = RobotParameters {
        motor: Some(motor),
        ..RobotParameters::default()
    };
    let g = motor.gear_ratio * motor.torque_constant;
    let inertia = p.mass * p.r * p.r + 2.0 * p.inertia_w;
    let beta = p.r * g / inertia;
    let a1 = -2.0 * p.c / inertia;
    let (r_a, l_a) = (motor.resistance, motor.inductance);
    let sum = r_a / l_a - a1;
    let product = -a1 * r_a / l_a + 2.0 * beta * g / (p.r * l_a);
    let k = 2.0 * beta / l_a;
    let plant = LinearPlant::new(&p);
    assert_eq!(plant.states(), 5);
    let ki = 50.0;
    let m = margins(&plant, Loop::Velocity, &integer_pid(0.0, ki, 0.0));
    assert!(
        rel(m.crossings.phase_crossover.unwrap(), product.sqrt()) < 1e-9,
        "{m:?}"
    );
    assert!(
        rel(m.crossings.gain_margin, product * sum / (ki * k)) < 1e-8,
        "{m:?}"
    );
    // Without inductance the same loop is first order: no phase crossover.
    let resistive = RobotParameters {
        motor: Some(DcMotor {
            inductance: 0.0,
            ..motor
        }),
        ..p
    };
    let m = margins(
        &LinearPlant::new(&resistive),
        Loop::Velocity,
        &integer_pid(0.0, ki, 0.0),
    );
    assert_eq!(m.crossings.gain_margin, f64::INFINITY);
}
