//! proptest properties of the controller core (`fopid_fmu::core`, paper eq. 22–23): linearity,
//! superposition of the three terms, output limits (docs/robustness.md).
//!
//! Truths used (physics/maths of the law, not the implementation):
//! * linearity: every discrete operator of eq. 22 (GL full/short memory, Oustaloup, refined
//!   Oustaloup, fast GL, the split integrators and the derivative filter) is a linear
//!   time-invariant filter of e with zero initial state, so without saturation
//!   u(a·e1 + b·e2) = a·u(e1) + b·u(e2) sample by sample;
//! * superposition of the three terms of eq. 22: u = p_term + i_term + d_term, p_term = Kp·e;
//! * output limits: u_min ≤ u ≤ u_max for any gains, orders and inputs, and `saturated`
//!   says exactly when the limit was active.

use fopid_fmu::core::{Controller, Method, Parameters};
use proptest::prelude::*;

fn method() -> impl Strategy<Value = Method> {
    prop_oneof![
        Just(Method::GrunwaldLetnikov),
        Just(Method::Oustaloup),
        Just(Method::RefinedOustaloup),
        Just(Method::FastGrunwaldLetnikov),
    ]
}

prop_compose! {
    /// Any valid controller without output limits.
    fn parameters()(
        kp in -5.0..5.0f64,
        ki in -5.0..5.0f64,
        kd in -0.5..0.5f64,
        lambda in 0.05..1.95f64,
        mu in 0.05..1.95f64,
        method in method(),
        memory_length in prop_oneof![Just(0u32), 1u32..40],
        derivative_filter in prop_oneof![Just(0.0f64), 0.001..0.05f64],
        ts in prop_oneof![Just(1e-3f64), 1e-4..1e-2f64],
    ) -> Parameters {
        Parameters {
            kp, ki, kd, lambda, mu, method, memory_length, derivative_filter, ts,
            ..Parameters::default()
        }
    }
}

/// u (and the outputs) of a fresh controller fed with error sequence e (setpoint e, y = 0).
fn run(params: &Parameters, e: &[f64]) -> Vec<fopid_fmu::core::Output> {
    let mut c = Controller::new(params.clone()).expect("valid parameters");
    e.iter().map(|&x| c.commit(x, 0.0)).collect()
}

fn scale(u: &[f64]) -> f64 {
    u.iter().fold(0.0f64, |m, x| m.max(x.abs()))
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn linear_in_e(
        params in parameters(),
        e1 in prop::collection::vec(-10.0..10.0f64, 1..60),
        e2seed in prop::collection::vec(-10.0..10.0f64, 60),
        a in -3.0..3.0f64,
        b in -3.0..3.0f64,
    ) {
        let e2 = &e2seed[..e1.len()];
        let combined: Vec<f64> = e1.iter().zip(e2).map(|(x, y)| a * x + b * y).collect();
        let u1: Vec<f64> = run(&params, &e1).iter().map(|o| o.u).collect();
        let u2: Vec<f64> = run(&params, e2).iter().map(|o| o.u).collect();
        let u3: Vec<f64> = run(&params, &combined).iter().map(|o| o.u).collect();
        let tol = 1e-9 * (a.abs() * scale(&u1) + b.abs() * scale(&u2)) + 1e-12;
        for k in 0..e1.len() {
            let want = a * u1[k] + b * u2[k];
            prop_assert!((u3[k] - want).abs() <= tol,
                "sample {k}: u(a e1 + b e2) = {} but a u(e1) + b u(e2) = {want} (tol {tol}, {params:?})", u3[k]);
        }
    }

    #[test]
    fn u_is_the_sum_of_the_three_terms(
        params in parameters(),
        e in prop::collection::vec(-10.0..10.0f64, 1..80),
    ) {
        for (k, (o, &x)) in run(&params, &e).iter().zip(&e).enumerate() {
            prop_assert!(!o.saturated);
            prop_assert_eq!(o.error, x);
            prop_assert_eq!(o.p_term, params.kp * x);
            let sum = o.p_term + o.i_term + o.d_term;
            let tol = 1e-12 * (o.p_term.abs() + o.i_term.abs() + o.d_term.abs()) + 1e-300;
            prop_assert!((o.u - sum).abs() <= tol,
                "sample {k}: u = {} but p + i + d = {sum} ({params:?})", o.u);
        }
    }

    #[test]
    fn output_limits_always_hold(
        params in parameters(),
        gain in prop_oneof![Just(1.0f64), 1e3..1e6f64],
        lo in -50.0..0.0f64,
        width in 0.0..80.0f64,
        setpoints in prop::collection::vec(-1e3..1e3f64, 1..80),
        measurements in prop::collection::vec(-1e3..1e3f64, 80),
    ) {
        let params = Parameters {
            kp: params.kp * gain, ki: params.ki * gain, kd: params.kd * gain,
            u_min: lo, u_max: lo + width, ..params
        };
        let mut c = Controller::new(params.clone()).expect("valid parameters");
        for (k, (&r, &y)) in setpoints.iter().zip(&measurements).enumerate() {
            let o = c.commit(r, y);
            prop_assert!(params.u_min <= o.u && o.u <= params.u_max,
                "sample {k}: u = {} outside [{}, {}] ({params:?})", o.u, params.u_min, params.u_max);
            let unlimited = o.p_term + o.i_term + o.d_term;
            let outside = unlimited < params.u_min || unlimited > params.u_max;
            // `saturated` is exactly "the unlimited control was outside the limits".
            if outside { prop_assert!(o.saturated, "sample {k}: {unlimited} outside but not saturated"); }
            if !o.saturated { prop_assert_eq!(o.u, unlimited); }
        }
    }
}
