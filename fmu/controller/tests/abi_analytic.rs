//! Analytic checks THROUGH THE C ABI of the built `libfopid_controller_fmu.so`: the controller's output,
//! read through `fmi2GetReal` after `fmi2DoStep`, against closed-form truths.
//!
//! Truths (standard fractional calculus):
//! - D^-λ of a unit step = t^λ/Γ(1+λ); D^μ of a unit step = t^-μ/Γ(1−μ); D^μ t = t^(1−μ)/Γ(2−μ).
//! - The exact Grünwald–Letnikov sums of these inputs have closed forms (partial sums of the
//!   binomial weights w_j = (−1)^j C(α, j)): Σ_{j≤k} w_j = Γ(k+1−α)/(Γ(1−α)Γ(k+1)), and for a
//!   ramp Σ_{j≤k} w_j (k−j) = Γ(k+1−α)/(Γ(2−α)Γ(k)).
//! - Step response of 1/(s^α + 1): y = 1 − E_α(−t^α), computed by
//!   `fmu/src/core/mittag_leffler_reference.rs` (included below; the same file the core's unit
//!   tests use): the power series of E_α, and e^{x²} erfc(x) for α = 1/2.
//!
//! Every run uses communication steps h = Ts and h = 10·Ts (inputs held over the step): the
//! FMU must commit the same samples, so u at common points is bit-identical.

mod common;
#[path = "../../src/core/mittag_leffler_reference.rs"]
mod mittag_leffler_reference;

use common::open_loop;
use libm::{lgamma, tgamma};

const TS: f64 = 1e-3;
/// A pure half-derivative controller (u = D^0.5 e) at sample time [`TS`].
const HALF_DERIVATIVE: &[(&str, f64)] = &[
    ("Kp", 0.0),
    ("Ki", 0.0),
    ("Kd", 1.0),
    ("mu", 0.5),
    ("Ts", TS),
];

fn relative_error(value: f64, truth: f64) -> f64 {
    (value - truth).abs() / truth.abs()
}

/// Σ_{j=0..k} w_j(α) = Γ(k+1−α)/(Γ(1−α)Γ(k+1)) times Ts^-α (GL of a unit step, order α).
fn gl_step(alpha: f64, k: usize) -> f64 {
    let k = k as f64;
    let ratio = (lgamma(k + 1.0 - alpha) - lgamma(k + 1.0)).exp();
    // Γ(1−α) may be negative (α ∈ (1, 2)); tgamma keeps the sign.
    ratio / tgamma(1.0 - alpha) * TS.powf(-alpha)
}

/// Σ_{j=0..k} w_j(α)·(k−j)·Ts times Ts^-α (GL of the ramp t, order α).
fn gl_ramp(alpha: f64, k: usize) -> f64 {
    let k = k as f64;
    (lgamma(k + 1.0 - alpha) - lgamma(k)).exp() / tgamma(2.0 - alpha) * TS.powf(1.0 - alpha)
}

/// Run an open loop with comm steps Ts and 10·Ts; return u at the sample times `times`
/// (from both runs, asserted bit-identical).
fn at_times(
    reals: &[(&str, f64)],
    integers: &[(&str, i32)],
    times: &[f64],
    input: impl Fn(f64) -> (f64, f64) + Copy,
) -> Vec<f64> {
    let t_end = times.iter().cloned().fold(0.0, f64::max);
    let samples = (t_end / TS).round() as usize;
    let fine = open_loop(reals, integers, TS, samples, input);
    let coarse = open_loop(reals, integers, 10.0 * TS, samples / 10, input);
    times
        .iter()
        .map(|&t| {
            let k = (t / TS).round() as usize;
            let u = fine[k];
            assert_eq!(
                u.to_bits(),
                coarse[k / 10].to_bits(),
                "h = Ts and h = 10 Ts disagree at t = {t}"
            );
            u
        })
        .collect()
}

fn integral_of_step(lambda: f64, method: i32) -> Vec<f64> {
    at_times(
        &[
            ("Kp", 0.0),
            ("Ki", 1.0),
            ("Kd", 0.0),
            ("lambda", lambda),
            ("Ts", TS),
        ],
        &[("method", method)],
        &[1.0, 5.0],
        |_| (1.0, 0.0),
    )
}

#[test]
fn fractional_integral_of_a_step_full_memory_gl() {
    for lambda in [0.5, 0.87, 1.135] {
        let u = integral_of_step(lambda, 1);
        for (&t, &u) in [1.0_f64, 5.0].iter().zip(&u) {
            let k = (t / TS).round() as usize;
            // The exact GL sum (closed form), to rounding.
            let exact_gl = gl_step(-lambda, k);
            assert!(
                relative_error(u, exact_gl) < 1e-9,
                "λ = {lambda}, t = {t}: u = {u}, closed-form GL sum {exact_gl}"
            );
            // The continuous truth t^λ/Γ(1+λ): GL is first order, with leading relative
            // error λ(λ+1)·Ts/(2t) (from Γ(k+1+λ)/Γ(k+1) = k^λ(1 + λ(λ+1)/(2k) + …)).
            let truth = t.powf(lambda) / tgamma(1.0 + lambda);
            let bound = (1e-3_f64).max(1.1 * lambda * (lambda + 1.0) * TS / (2.0 * t));
            let err = relative_error(u, truth);
            println!(
                "GL   λ = {lambda:5}, t = {t}: u = {u:.9}, t^λ/Γ(1+λ) = {truth:.9}, rel. error {err:.2e}"
            );
            assert!(
                err < bound,
                "λ = {lambda}, t = {t}: error {err:.3e} > {bound:.3e}"
            );
        }
    }
}

#[test]
fn fractional_integral_of_a_step_oustaloup_within_one_percent() {
    for method in [2, 3] {
        for lambda in [0.5, 0.87, 1.135] {
            let u = integral_of_step(lambda, method);
            for (&t, &u) in [1.0_f64, 5.0].iter().zip(&u) {
                let truth = t.powf(lambda) / tgamma(1.0 + lambda);
                let err = relative_error(u, truth);
                println!(
                    "method {method} λ = {lambda:5}, t = {t}: u = {u:.6}, truth {truth:.6}, rel. error {err:.2e}"
                );
                assert!(
                    err < 1e-2,
                    "method {method}, λ = {lambda}, t = {t}: error {err:.3e}"
                );
            }
        }
    }
}

#[test]
fn half_derivative_of_a_ramp_full_memory_gl() {
    // D^0.5 t = t^0.5/Γ(1.5); at t = 1: 2/√π = 1.128379…. The ramp is sampled at every
    // controller sample (h = Ts): a coarser step would hold it as a staircase.
    let steps = 5000;
    let u = open_loop(HALF_DERIVATIVE, &[("method", 1)], TS, steps, |t| (t, 0.0));
    // Γ(1.5) = (1/2)Γ(1/2) = √π/2, so 1/Γ(1.5) = 2/√π = 1.128379….
    assert!((1.0 / tgamma(1.5) - std::f64::consts::FRAC_2_SQRT_PI).abs() < 1e-15);
    for t in [1.0, 5.0] {
        let k = (t / TS).round() as usize;
        let exact_gl = gl_ramp(0.5, k);
        assert!(
            relative_error(u[k], exact_gl) < 1e-9,
            "t = {t}: {} vs {exact_gl}",
            u[k]
        );
        let truth = t.sqrt() / tgamma(1.5);
        let err = relative_error(u[k], truth);
        println!(
            "D^0.5 ramp, t = {t}: u = {:.9}, truth {truth:.9}, rel. error {err:.2e}",
            u[k]
        );
        assert!(err < 1e-3, "t = {t}: error {err:.3e}");
    }
}

#[test]
fn half_derivative_of_a_step_with_held_inputs() {
    // D^0.5 of a unit step = t^-0.5/Γ(0.5), inputs constant so h = 10·Ts is exact too.
    let u = at_times(HALF_DERIVATIVE, &[("method", 1)], &[1.0, 5.0], |_| {
        (1.0, 0.0)
    });
    for (&t, &u) in [1.0_f64, 5.0].iter().zip(&u) {
        let k = (t / TS).round() as usize;
        assert!(relative_error(u, gl_step(0.5, k)) < 1e-9, "t = {t}");
        let truth = t.powf(-0.5) / tgamma(0.5);
        let err = relative_error(u, truth);
        assert!(err < 1e-3, "t = {t}: error {err:.3e}");
    }
}

/// Closed loop with a unit plant y = u and the controller Ki·D^-α e (Ki = 1): the loop
/// transfer function is 1/(s^α + 1). The algebraic loop (u depends on y at the same sample,
/// direct feedthrough) is solved exactly through the ABI: u is affine in the measurement, so
/// two reads at measurement 0 and 1 give u(m) = u0 − g·m, and y = u0/(1 + g).
fn mittag_leffler_step(alpha: f64, times: &[f64]) -> Vec<f64> {
    let inst = common::Instance::new("mittag-leffler");
    inst.initialize(
        &[
            ("Kp", 0.0),
            ("Ki", 1.0),
            ("Kd", 0.0),
            ("lambda", alpha),
            ("Ts", TS),
        ],
        &[("method", 1)],
    );
    let samples = (times.iter().cloned().fold(0.0, f64::max) / TS).round() as usize;
    let mut y = Vec::with_capacity(samples + 1);
    for k in 0..=samples {
        let t = k as f64 * TS;
        assert_eq!(
            inst.set_reals(&[("setpoint", 1.0), ("measurement", 0.0)]),
            0
        );
        let u0 = inst.real("u");
        assert_eq!(inst.set_reals(&[("measurement", 1.0)]), 0);
        let g = u0 - inst.real("u");
        let yk = u0 / (1.0 + g);
        assert_eq!(inst.set_reals(&[("measurement", yk)]), 0);
        let u = inst.real("u");
        assert!(
            (u - yk).abs() <= 1e-12 * yk.abs().max(1.0),
            "loop not closed: u {u}, y {yk}"
        );
        y.push(yk);
        if k < samples {
            inst.step(t, TS);
        }
    }
    times
        .iter()
        .map(|&t| y[(t / TS).round() as usize])
        .collect()
}

#[test]
fn closed_loop_step_response_matches_mittag_leffler() {
    let times = mittag_leffler_reference::TIMES;
    // y(t) = 1 − E_α(−t^α) for α = 0.5, 0.8, 1.2, computed independently of the FMU.
    for (alpha, truth) in mittag_leffler_reference::table() {
        let y = mittag_leffler_step(alpha, &times);
        for ((t, y), truth) in times.iter().zip(&y).zip(truth) {
            let err = (y - truth).abs();
            println!(
                "α = {alpha}, t = {t}: y = {y:.8}, 1 − E_α(−t^α) = {truth:.8}, |error| {err:.2e}"
            );
            // Full-memory GL is first order in Ts: at Ts = 1 ms the errors are ten times those
            // of the core's unit test at 0.1 ms (measured ≤ 6.2e-4, at α = 1.2, t = 0.5 s).
            assert!(err < 1e-3, "α = {alpha}, t = {t}: y = {y}, truth {truth}");
        }
    }
}
