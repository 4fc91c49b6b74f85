//! Sample timing through the C ABI: the controller samples at t_k = startTime + k·Ts whatever
//! the communication steps (canHandleVariableCommunicationStepSize="true"), with direct
//! feedthrough at sample times and a zero-order hold in between.
//!
//! Truth: the definition of a sampled controller (u_k computed from the inputs at t_k, held
//! until t_{k+1}) and the closed-form GL sum of a unit step, Ts^λ Γ(k+1+λ)/(Γ(1+λ)Γ(k+1)).

mod common;

use common::*;
use libm::{lgamma, tgamma};

const TS: f64 = 1e-3;

#[test]
fn outputs_in_initialization_mode_follow_the_inputs() {
    let inst = Instance::new("init-mode");
    assert_eq!(inst.setup(0.0, None), fmi2OK);
    assert_eq!(inst.set_reals(&[("Kp", 2.5)]), fmi2OK);
    // SAFETY: a live component.
    assert_eq!(unsafe { (api().enter_initialization_mode)(inst.c) }, fmi2OK);
    assert_eq!(
        inst.set_reals(&[("setpoint", 3.0), ("measurement", 1.0)]),
        fmi2OK
    );
    assert_eq!(inst.real("u"), 5.0);
    assert_eq!(inst.real("error"), 2.0);
    assert_eq!(inst.real("p_term"), 5.0);
    // SAFETY: a live component.
    assert_eq!(unsafe { (api().exit_initialization_mode)(inst.c) }, fmi2OK);
    assert_eq!(inst.real("u"), 5.0);
}

#[test]
fn between_samples_the_output_is_held_and_at_samples_it_feeds_through() {
    // P controller, Kp = 1: u_k = e(t_k). Communication step Ts/2, a new setpoint every step.
    let inst = Instance::new("hold");
    inst.initialize(&[("Kp", 1.0), ("Ts", TS)], &[]);
    let h = TS / 2.0;
    let mut last_sample_error = f64::NAN;
    for n in 0..40 {
        let t = n as f64 * h;
        let setpoint = (n * n) as f64 * 0.01;
        assert_eq!(inst.set_reals(&[("setpoint", setpoint)]), fmi2OK);
        let u = inst.real("u");
        if n % 2 == 0 {
            // t is a sample time: direct feedthrough of the current input.
            assert_eq!(u, setpoint, "t = {t}");
            last_sample_error = setpoint;
        } else {
            // Between samples: held from the last sample, whatever the input does now.
            assert_eq!(u, last_sample_error, "t = {t}");
        }
        inst.step(t, h);
    }
}

#[test]
fn irregular_communication_steps_commit_exactly_the_samples_of_a_regular_run() {
    // Fractional integral of a unit step (λ = 0.87, full-memory GL); constant inputs, so any
    // step pattern must visit the same samples and give bit-identical u at sample times.
    let lambda = 0.87;
    let params = [("Kp", 0.0), ("Ki", 1.0), ("lambda", lambda), ("Ts", TS)];
    let inst = Instance::new("irregular");
    inst.initialize(&params, &[("method", 1)]);
    assert_eq!(inst.set_reals(&[("setpoint", 1.0)]), fmi2OK);
    // Step sizes in units of Ts (sum 200); t = (Σ steps so far)·Ts is computed as a master
    // would, and is a sample time when the running sum is an integer.
    let pattern = [0.3, 0.7, 1.5, 0.5, 3.0, 0.25, 0.25, 0.5, 10.0, 2.0, 1.0];
    let mut units = 0.0_f64;
    let mut checked = 0;
    while units < 200.0 {
        for &du in &pattern {
            let t = units * TS;
            if (units - units.round()).abs() < 1e-9 {
                let k = units.round();
                // Closed-form GL sum of a unit step at sample k.
                let exact = (lgamma(k + 1.0 + lambda) - lgamma(k + 1.0)).exp()
                    / tgamma(1.0 + lambda)
                    * TS.powf(lambda);
                let u = inst.real("u");
                assert!(
                    (u - exact).abs() <= 1e-12 * exact,
                    "sample {k} at t = {t}: u = {u}, exact GL {exact}"
                );
                checked += 1;
            }
            inst.step(t, du * TS);
            units += du;
        }
    }
    assert!(checked > 40, "only {checked} sample times visited");
}

#[test]
fn start_time_shifts_the_sample_grid() {
    // With startTime = 10 s the samples are at 10 + k·Ts: an integrator (λ = 1, backward
    // rectangle) of a unit step reads (k+1)·Ts at t = 10 + k·Ts.
    let inst = Instance::new("start-time");
    assert_eq!(inst.setup(10.0, Some(10.1)), fmi2OK);
    assert_eq!(
        inst.set_reals(&[("Kp", 0.0), ("Ki", 1.0), ("lambda", 1.0), ("Ts", 0.01)]),
        fmi2OK
    );
    // SAFETY: a live component.
    unsafe {
        assert_eq!((api().enter_initialization_mode)(inst.c), fmi2OK);
        assert_eq!((api().exit_initialization_mode)(inst.c), fmi2OK);
    }
    assert_eq!(inst.set_reals(&[("setpoint", 1.0)]), fmi2OK);
    for n in 0..10 {
        let t = 10.0 + n as f64 * 0.01;
        let u = inst.real("u");
        assert!(
            (u - (n + 1) as f64 * 0.01).abs() < 1e-12,
            "t = {t}: u = {u}"
        );
        inst.step(t, 0.01);
    }
    // The stop time 10.1 is reached exactly (within tolerance), not exceeded.
    assert_eq!(inst.do_step(10.1, 0.01), fmi2Error);
}
