//! Unit tests of the controller core against independent truths: published GL weights, the
//! Gamma-function closed forms of fractional integrals/derivatives, the Mittag-Leffler step
//! response of 1/(s^α + 1), the ideal Bode plot of s^α, and exact solutions of first-order
//! linear recursions.

use super::*;
use nalgebra::{Complex, DMatrix, DVector};

fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// A controller whose I-term is Ki·D^-λ e with Ki = 1 (Kp = Kd = 0).
fn integral_params(lambda: f64, method: Method, memory_length: u32) -> Parameters {
    Parameters {
        kp: 0.0,
        ki: 1.0,
        kd: 0.0,
        lambda,
        method,
        memory_length,
        ..Default::default()
    }
}

/// A controller whose D-term is D^μ e (Kp = Ki = 0, Kd = 1).
fn derivative_params(mu: f64, method: Method, memory_length: u32) -> Parameters {
    Parameters {
        kp: 0.0,
        ki: 0.0,
        kd: 1.0,
        mu,
        method,
        memory_length,
        ..Default::default()
    }
}

/// The I-term at each time in `times` (ascending) for e(t) = 1, t ≥ 0 (sample 0 included).
fn step_integral(params: &Parameters, times: &[f64]) -> Vec<f64> {
    let mut c = Controller::new(params.clone()).unwrap();
    let mut out = Vec::new();
    for &t in times {
        let kt = (t / params.ts).round() as u64;
        while c.sample_index() < kt {
            c.commit(1.0, 0.0);
        }
        out.push(c.evaluate(1.0, 0.0).i_term);
    }
    out
}

const ALL_METHODS: [Method; 4] = [
    Method::GrunwaldLetnikov,
    Method::Oustaloup,
    Method::RefinedOustaloup,
    Method::FastGrunwaldLetnikov,
];

/// w_j = (−1)^j C(α, j), from the recurrence w_0 = 1, w_j = w_{j−1}(1 − (α + 1)/j) worked by
/// hand: α = 0.5 gives 1, −1/2, −1/8, −1/16, −5/128; α = −0.5 gives 1, 1/2, 3/8, 5/16, 35/128
/// (exact binary fractions, so the comparison is to rounding).
#[test]
fn gl_weights_match_published_values() {
    let w = gl_weights(0.5, 5);
    let want = [1.0, -0.5, -0.125, -0.0625, -0.0390625];
    for (a, b) in w.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{w:?}");
    }
    let w = gl_weights(-0.5, 5);
    let want = [1.0, 0.5, 0.375, 0.3125, 0.2734375];
    for (a, b) in w.iter().zip(want) {
        assert!((a - b).abs() < 1e-15, "{w:?}");
    }
}

/// The recurrence equals the binomial closed form w_j = Γ(j − α)/(Γ(−α) Γ(j + 1)).
#[test]
fn gl_weights_match_gamma_closed_form() {
    for alpha in [-1.135, -0.87, -0.5, 0.13, 0.5, 0.9, 1.5] {
        let w = gl_weights(alpha, 120);
        for (j, wj) in w.iter().enumerate().skip(1) {
            let (lg_num, s_num) = libm::lgamma_r(j as f64 - alpha);
            let (lg_den, s_den) = libm::lgamma_r(-alpha);
            let closed =
                (s_num * s_den) as f64 * (lg_num - lg_den - libm::lgamma(j as f64 + 1.0)).exp();
            assert!(
                (wj - closed).abs() <= 1e-12 * closed.abs().max(1e-300),
                "alpha {alpha} j {j}: {wj} vs {closed}"
            );
        }
    }
}

/// D^0.5 of x(t) = t is t^0.5/Γ(1.5) (1.128379 at t = 1). Full-memory GL with x(0) = 0 is
/// first-order accurate; at Ts = 1 ms the error is below 2e-4 relative (measured 1.25e-4).
#[test]
fn gl_half_derivative_of_ramp() {
    for method in [Method::GrunwaldLetnikov] {
        let p = derivative_params(0.5, method, 0);
        let mut c = Controller::new(p.clone()).unwrap();
        let n = (1.0 / p.ts).round() as u64;
        while c.sample_index() < n {
            let t = c.sample_index() as f64 * p.ts;
            c.commit(t, 0.0);
        }
        let d = c.evaluate(1.0, 0.0).d_term;
        let exact = 1.0 / gamma(1.5);
        // Γ(3/2) = √π/2, so the truth at t = 1 is 2/√π = 1.1283791670955126.
        assert!((exact - std::f64::consts::FRAC_2_SQRT_PI).abs() < 1e-15);
        assert!(rel(d, exact) < 2e-4, "{d} vs {exact}");
    }
}

/// I^λ of a unit step is t^λ/Γ(1+λ). Full-memory GL with the step sampled at t = 0 (x_0 = 1)
/// has the first-order error T^λ C(k+λ, k) / (t^λ/Γ(1+λ)) − 1 ≈ λ(λ+1)T/(2t): within 0.1 % at
/// t = 5 s for every λ, at t = 1 s within 1.1·λ(λ+1)T/(2t) (0.12 % for λ = 1.135). Oustaloup
/// and refined Oustaloup (N = 5, band [1e-3, 1e3]) within 0.5 % (target 1 %).
#[test]
fn integral_of_step_matches_gamma_formula() {
    let times = [1.0, 5.0];
    for method in ALL_METHODS {
        for lambda in [0.5, 0.87, 1.135] {
            let p = integral_params(lambda, method, 0);
            let got = step_integral(&p, &times);
            for (&t, &v) in times.iter().zip(&got) {
                let exact = t.powf(lambda) / gamma(1.0 + lambda);
                let err = rel(v, exact);
                let tol = match method {
                    Method::GrunwaldLetnikov if t >= 5.0 => 1e-3,
                    Method::GrunwaldLetnikov => 1.1 * lambda * (lambda + 1.0) * p.ts / (2.0 * t),
                    _ => 5e-3,
                };
                assert!(
                    err < tol,
                    "{method:?} λ={lambda} t={t}: {v} vs {exact} ({err:.2e})"
                );
            }
        }
    }
}

/// With the step starting just after t = 0 (x_0 = 0) the GL error term changes to
/// ≈ λ(λ−1)T/(2t): full-memory GL is then within 0.02 % at t = 1 and 5 s.
#[test]
fn integral_of_delayed_step_is_within_0_02_percent() {
    for lambda in [0.5, 0.87, 1.135] {
        let p = integral_params(lambda, Method::GrunwaldLetnikov, 0);
        let mut c = Controller::new(p.clone()).unwrap();
        c.commit(0.0, 0.0);
        for t in [1.0f64, 5.0] {
            let kt = (t / p.ts).round() as u64;
            while c.sample_index() < kt {
                c.commit(1.0, 0.0);
            }
            let v = c.evaluate(1.0, 0.0).i_term;
            let exact = t.powf(lambda) / gamma(1.0 + lambda);
            assert!(rel(v, exact) < 2e-4, "λ={lambda} t={t}: {v} vs {exact}");
        }
    }
}

/// Split full-memory GL (n integrators + GL of order n − λ) equals direct GL of order −λ,
/// T^λ Σ w_j(−λ) e_{k−j}, on an arbitrary signal.
#[test]
fn full_memory_split_equals_direct_gl() {
    for lambda in [0.5, 0.87, 1.0, 1.135, 1.9] {
        let p = integral_params(lambda, Method::GrunwaldLetnikov, 0);
        let mut c = Controller::new(p.clone()).unwrap();
        let n = 3000;
        let e: Vec<f64> = (0..n)
            .map(|k| (0.013 * k as f64).sin() + 0.3 * (0.11 * k as f64).cos() + 0.2)
            .collect();
        let w = gl_weights(-lambda, n);
        for k in 0..n {
            let got = c.commit(e[k], 0.0).i_term;
            let direct: f64 = (0..=k).map(|j| w[j] * e[k - j]).sum::<f64>() * p.ts.powf(lambda);
            assert!(
                (got - direct).abs() <= 1e-11 * direct.abs().max(1e-3),
                "λ={lambda} k={k}: {got} vs {direct}"
            );
        }
    }
}

/// A 0.2 s short memory (L = 200 at Ts = 1 ms) still has integral action thanks to the split:
/// the I-term of a step keeps growing and passes the plateau (0.2)^λ/Γ(1+λ) that an unsplit
/// short-memory GL integral would stop at.
#[test]
fn short_memory_keeps_integral_action() {
    for lambda in [0.5, 0.87, 1.135] {
        let p = integral_params(lambda, Method::GrunwaldLetnikov, 200);
        let v = step_integral(&p, &[2.5, 5.0, 7.5, 10.0]);
        let plateau = 0.2f64.powf(lambda) / gamma(1.0 + lambda);
        assert!(v[0] > plateau, "λ={lambda}: {v:?} vs plateau {plateau}");
        for w in v.windows(2) {
            assert!(w[1] > w[0], "λ={lambda}: not increasing {v:?}");
        }
        // An unsplit short-memory GL integral (the classic one) plateaus: T^λ Σ_{j≤L} w_j(−λ).
        let unsplit: f64 = gl_weights(-lambda, 201).iter().sum::<f64>() * p.ts.powf(lambda);
        assert!(rel(unsplit, plateau) < 0.01, "{unsplit} vs {plateau}");
        assert!(v[1] > 2.0 * unsplit);
        if lambda == 0.5 {
            // The split with short memory written out for λ = 0.5: one backward-rectangle
            // integrator, z_k = T(k + 1) for the step (samples 0..k summed), then GL of order
            // 1 − λ = 0.5 over the last L + 1 = 201 samples, T^-0.5 Σ_{j=0..200} w_j z_{k−j}
            // with w_j = w_{j−1}(1 − 1.5/j). At t = 5 s (k = 5000) this is 6.5573…, the value
            // the short-memory split really computes — not the true I^0.5 of a step, 2.52.
            let k = 5000_usize;
            let (mut w, mut sum) = (1.0_f64, 0.0_f64);
            for j in 0..=200_usize {
                if j > 0 {
                    w *= 1.0 - 1.5 / j as f64;
                }
                sum += w * p.ts * (k + 1 - j) as f64;
            }
            let expected = sum * p.ts.powf(-0.5);
            assert!(rel(v[1], expected) < 1e-9, "{} vs {expected}", v[1]);
        }
    }
}

/// The frequency response of every discrete operator vs the ideal s^α: |H| = ω^α (20α dB/dec)
/// and ∠H = α·90°, over [1e-2, 1e2] rad/s at Ts = 1 ms. Returns (max |dB error|, max |deg error|).
fn bode_errors(c: &Controller, alpha: f64) -> (f64, f64) {
    let mut worst = (0.0f64, 0.0f64);
    for i in 0..=80 {
        let omega = 10f64.powf(-2.0 + 4.0 * i as f64 / 80.0);
        let h = if alpha < 0.0 {
            c.integral_response(omega)
        } else {
            c.derivative_response(omega)
        };
        let ideal = Complex::from_polar(omega.powf(alpha), alpha * std::f64::consts::FRAC_PI_2);
        let ratio = h / ideal;
        worst.0 = worst.0.max((20.0 * ratio.norm().log10()).abs());
        worst.1 = worst.1.max(ratio.arg().to_degrees().abs());
    }
    worst
}

fn operator_controller(alpha: f64, method: Method, memory: u32) -> Controller {
    let p = if alpha < 0.0 {
        integral_params(-alpha, method, memory)
    } else {
        derivative_params(alpha, method, memory)
    };
    Controller::new(p).unwrap()
}

const BODE_ORDERS: [f64; 6] = [-1.135, -0.87, -0.5, 0.5, 0.9, 1.5];

/// Bode accuracy per method (the table in docs/accuracy.md is printed by this test with
/// `--nocapture`). GL full memory: T^-α(1 − e^{−jωT})^α = (jω)^α · sinc(ωT/2)^α · e^{−jαωT/2},
/// so its magnitude error is below 0.01 dB and its phase error is |α|·ωT/2 (≤ 3.3° at 100 rad/s
/// for α = −1.135). Oustaloup N = 5 on [1e-3, 1e3]: ≤ 0.06 dB, ≤ 6° (the band edge ωh = 1e3 is
/// only one decade above 1e2); refined: ≤ 0.02 dB, ≤ 0.2° (+ the ωT/2 lag of the backward
/// difference for μ ≥ 1). Short-memory GL is listed for information: far below 1/(L·T) it is
/// not s^α (the accuracy table quotes it).
#[test]
fn bode_of_each_operator() {
    let omega_max: f64 = 100.0;
    for &alpha in &BODE_ORDERS {
        for (method, memory, name) in [
            (Method::GrunwaldLetnikov, 0, "GL full"),
            (Method::GrunwaldLetnikov, 1000, "GL L=1000"),
            (Method::Oustaloup, 0, "Oustaloup"),
            (Method::RefinedOustaloup, 0, "refined"),
            (Method::FastGrunwaldLetnikov, 0, "fast GL"),
        ] {
            let c = operator_controller(alpha, method, memory);
            let (db, deg) = bode_errors(&c, alpha);
            println!("bode {name:>10} alpha {alpha:>6}: {db:.4} dB {deg:.3} deg");
            let (db_tol, deg_tol) = match (method, memory) {
                (Method::GrunwaldLetnikov, 0) => (
                    0.01,
                    alpha.abs() * (omega_max * 1e-3 / 2.0).to_degrees() + 1e-6,
                ),
                // Fast GL: full-memory GL's bound, plus 1e-3° for its 1e-6 weight error.
                (Method::FastGrunwaldLetnikov, _) => (
                    0.01,
                    alpha.abs() * (omega_max * 1e-3 / 2.0).to_degrees() + 1e-3,
                ),
                (Method::GrunwaldLetnikov, _) => continue,
                (Method::Oustaloup, _) => (0.06, 6.0),
                (Method::RefinedOustaloup, _) if alpha < 1.0 => (0.02, 0.2),
                // μ ≥ 1: a backward difference adds its ωT/2 phase lag.
                (Method::RefinedOustaloup, _) => {
                    (0.02, 0.2 + (omega_max * 1e-3 / 2.0).to_degrees())
                }
            };
            assert!(
                db < db_tol && deg < deg_tol,
                "{name} α={alpha}: {db} dB {deg}°"
            );
        }
    }
}

/// Least-squares fit of y ≈ Im(H e^{jωt}) + c0 + c1 τ + c2 τ² over the samples given (the
/// polynomial absorbs the slowly varying transient); returns H.
fn fit_sinusoid(ts: f64, omega: f64, k0: usize, y: &[f64]) -> Complex<f64> {
    let m = y.len();
    let a = DMatrix::from_fn(m, 5, |r, col| {
        let t = (k0 + r) as f64 * ts;
        let tau = r as f64 / m as f64;
        match col {
            0 => (omega * t).sin(),
            1 => (omega * t).cos(),
            2 => 1.0,
            3 => tau,
            _ => tau * tau,
        }
    });
    let x = a
        .svd(true, true)
        .solve(&DVector::from_column_slice(y), 1e-14)
        .unwrap();
    Complex::new(x[0], x[1])
}

/// Drive sin(ωt) through the actual controller and fit amplitude/phase from the last periods:
/// the implementation realises the frequency response reported by
/// `integral_response`/`derivative_response` (which the Bode test compares with s^α).
#[test]
fn sinusoid_through_implementation_matches_response() {
    for &alpha in &[-1.135, -0.5, 0.5, 0.9] {
        for method in ALL_METHODS {
            let omegas: &[f64] = match method {
                Method::GrunwaldLetnikov => &[10.0, 100.0],
                _ => &[0.3, 10.0, 100.0],
            };
            for &omega in omegas {
                let mut c = operator_controller(alpha, method, 0);
                let ts = c.params().ts;
                let period = 2.0 * std::f64::consts::PI / omega;
                let n_total = (20.0 * period / ts) as usize;
                let n_fit = (2.0 * period / ts) as usize;
                let mut y = Vec::with_capacity(n_fit);
                for k in 0..n_total {
                    let out = c.commit((omega * k as f64 * ts).sin(), 0.0);
                    if k >= n_total - n_fit {
                        y.push(if alpha < 0.0 { out.i_term } else { out.d_term });
                    }
                }
                let h_fit = fit_sinusoid(ts, omega, n_total - n_fit, &y);
                let h = if alpha < 0.0 {
                    c.integral_response(omega)
                } else {
                    c.derivative_response(omega)
                };
                let err = (h_fit - h).norm() / h.norm();
                assert!(
                    err < 2e-3,
                    "{method:?} α={alpha} ω={omega}: fit {h_fit} vs {h} ({err:.2e})"
                );
            }
        }
    }
}

/// Closed loop y = Ki·D^-α(r − y), Ki = 1, unit step r: the loop s^-α/(1 + s^-α) = 1/(s^α + 1),
/// whose step response is 1 − E_α(−t^α) (computed by [`mittag_leffler_reference`]: power
/// series, and e^{x²} erfc(x) for α = 1/2). The algebraic loop
/// y_k = u_k(r − y_k) is solved exactly with the controller's affine form.
fn closed_loop(alpha: f64, method: Method, ts: f64, times: &[f64]) -> Vec<f64> {
    let p = Parameters {
        ts,
        ..integral_params(alpha, method, 0)
    };
    let mut c = Controller::new(p).unwrap();
    let mut out = Vec::new();
    for &t in times {
        let kt = (t / ts).round() as u64;
        loop {
            let (u0, slope) = c.affine_in_measurement(1.0);
            let y = u0 / (1.0 - slope);
            if c.sample_index() == kt {
                let u = c.evaluate(1.0, y).u;
                assert!((u - y).abs() < 1e-12 * y.abs().max(1.0));
                out.push(y);
                break;
            }
            c.commit(1.0, y);
        }
    }
    out
}

const ML_TIMES: [f64; 4] = mittag_leffler_reference::TIMES;

/// Full-memory GL and fast GL (`method` = 4) at Ts = 1e-4: within 1e-4 of the Mittag-Leffler
/// values (measured ≤ 6.2e-5).
#[test]
fn closed_loop_gl_matches_mittag_leffler() {
    for method in [Method::GrunwaldLetnikov, Method::FastGrunwaldLetnikov] {
        for (alpha, want) in mittag_leffler_reference::table() {
            let got = closed_loop(alpha, method, 1e-4, &ML_TIMES);
            for ((t, g), w) in ML_TIMES.iter().zip(&got).zip(want) {
                println!("{method:?} α={alpha} t={t}: {g} vs {w} ({:.1e})", g - w);
                assert!(
                    (g - w).abs() < 1e-4,
                    "{method:?} α={alpha} t={t}: {g} vs {w}"
                );
            }
        }
    }
}

/// Oustaloup and refined Oustaloup at Ts = 1e-3: within 1e-3 and 5e-4 of the Mittag-Leffler
/// values (measured ≤ 8.2e-4 and ≤ 3.6e-4, worst at α = 1.2, t = 2 s and α = 1.2, t = 0.5 s).
/// The error is mostly that of the filter, not of the sampling: N = 5 poles and zeros on
/// [1e-3, 1e3] rad/s approximate s^α with a magnitude and phase ripple (`bode_of_each_operator`
/// bounds it by 0.06 dB / 6° for plain Oustaloup and 0.02 dB / 0.2° refined, over
/// [1e-2, 1e2] rad/s), and the loop 1/(s^α + 1) passes that relative error of the operator, near
/// its crossover ω ≈ 1 rad/s, into y at the 1e-4 to 1e-3 level.
#[test]
fn closed_loop_oustaloup_matches_mittag_leffler() {
    for (method, tol) in [(Method::Oustaloup, 1e-3), (Method::RefinedOustaloup, 5e-4)] {
        for (alpha, want) in mittag_leffler_reference::table() {
            let got = closed_loop(alpha, method, 1e-3, &ML_TIMES);
            for ((t, g), w) in ML_TIMES.iter().zip(&got).zip(want) {
                println!("{method:?} α={alpha} t={t}: {g} vs {w} ({:.1e})", g - w);
                assert!(
                    (g - w).abs() < tol,
                    "{method:?} α={alpha} t={t}: {g} vs {w}"
                );
            }
        }
    }
}

/// Output limits hold; while saturated and winding up, the integral path does not change; once
/// the error reverses the output leaves saturation at once, whereas an integrator that kept
/// integrating (no anti-windup, output clamped outside) stays saturated for ≈ the wind-up time.
#[test]
fn saturation_and_anti_windup() {
    for method in ALL_METHODS {
        let p = Parameters {
            kp: 0.5,
            ki: 2.0,
            lambda: 0.8,
            method,
            u_min: -1.0,
            u_max: 1.0,
            ..Default::default()
        };
        let mut c = Controller::new(p.clone()).unwrap();
        let unlimited = Parameters {
            u_min: -1e12,
            u_max: 1e12,
            ..p.clone()
        };
        let mut free = Controller::new(unlimited).unwrap();
        // Phase 1: error 1 for 3 s: saturates at u_max.
        let mut frozen_state = None;
        for _ in 0..3000 {
            let out = c.commit(1.0, 0.0);
            free.commit(1.0, 0.0);
            assert!(out.u <= p.u_max && out.u >= p.u_min);
            if out.integrator_frozen {
                let st = c.state();
                if let Some(prev) = &frozen_state {
                    // Frozen for consecutive samples: integral path unchanged.
                    let prev: &ControllerState = prev;
                    assert_eq!(prev.integral, st.integral);
                    assert_eq!(prev.integral_hold, st.integral_hold);
                }
                frozen_state = Some(st);
            }
        }
        assert!(frozen_state.is_some(), "{method:?}: never froze");
        // Phase 2: error −0.2: samples until u < u_max.
        let leave = |ctl: &mut Controller, clamp: bool| {
            for k in 0..100_000 {
                let out = ctl.commit(-0.2, 0.0);
                let u = if clamp { out.u.clamp(-1.0, 1.0) } else { out.u };
                if u < 0.999 {
                    return k;
                }
            }
            100_000
        };
        let with_aw = leave(&mut c, false);
        let without = leave(&mut free, true);
        assert!(
            with_aw <= 5,
            "{method:?}: {with_aw} samples to leave saturation"
        );
        assert!(without > 1000, "{method:?}: {without}");
    }
}

/// First-order derivative filter τ: the filtered D^1 of a ramp of slope s is s(1 − e^{−t/τ})
/// exactly (the filter is exact for the piecewise-constant slope of the first difference).
#[test]
fn derivative_filter_on_ramp() {
    for method in ALL_METHODS {
        let tau = 0.05;
        let slope = 2.0;
        let p = Parameters {
            derivative_filter: tau,
            ..derivative_params(1.0, method, 0)
        };
        let mut c = Controller::new(p.clone()).unwrap();
        for k in 0..500u64 {
            let t = k as f64 * p.ts;
            let d = c.commit(slope * t, 0.0).d_term;
            let exact = slope * (1.0 - (-t / tau).exp());
            assert!((d - exact).abs() < 1e-9, "{method:?} k={k}: {d} vs {exact}");
        }
    }
}

#[test]
fn wrap_error_to_pi() {
    use std::f64::consts::PI;
    let c = Controller::new(Parameters {
        wrap_error: true,
        ..Default::default()
    })
    .unwrap();
    let e = c.evaluate(3.5, 0.0).error;
    assert!((e - (3.5 - 2.0 * PI)).abs() < 1e-12, "{e}");
    assert!((c.evaluate(-3.5, 0.0).error - (2.0 * PI - 3.5)).abs() < 1e-12);
    assert!((c.evaluate(0.0, 7.0).error - (2.0 * PI - 7.0)).abs() < 1e-12);
    assert_eq!(wrap_to_pi(PI), PI);
    assert_eq!(wrap_to_pi(-PI), PI);
    assert_eq!(wrap_to_pi(1.0), 1.0);
    let plain = Controller::new(Parameters::default()).unwrap();
    assert_eq!(plain.evaluate(3.5, 0.0).error, 3.5);
}

/// P-term and the O(1) evaluate protocol: evaluate changes nothing and equals commit's result;
/// the affine form matches evaluate.
#[test]
fn evaluate_is_pure_and_affine() {
    for method in ALL_METHODS {
        let p = Parameters {
            kp: 1.5,
            ki: 0.7,
            kd: 0.05,
            lambda: 1.135,
            mu: 0.6,
            method,
            memory_length: 100,
            derivative_filter: 0.01,
            ..Default::default()
        };
        let mut c = Controller::new(p).unwrap();
        for k in 0..400 {
            let sp = (0.01 * k as f64).sin();
            let m = 0.3 * (0.02 * k as f64).cos();
            let a = c.evaluate(sp, m);
            let b = c.evaluate(sp, m);
            assert_eq!(a, b);
            assert_eq!(a.p_term, 1.5 * (sp - m));
            let (u0, slope) = c.affine_in_measurement(sp);
            assert!((u0 + slope * m - a.u).abs() < 1e-12 * a.u.abs().max(1.0));
            assert_eq!(c.commit(sp, m), a);
            assert_eq!(c.sample_index(), k + 1);
        }
        c.reset();
        assert_eq!(c.sample_index(), 0);
        assert_eq!(c.evaluate(1.0, 0.0).i_term, c.evaluate(1.0, 0.0).i_term);
        let fresh = Controller::new(c.params().clone()).unwrap();
        assert_eq!(c.state(), fresh.state());
    }
}

fn bad_name(p: Parameters) -> &'static str {
    match Controller::new(p) {
        Err(ParameterError::OutOfRange { name, .. }) => name,
        other => panic!("expected OutOfRange, got {other:?}"),
    }
}

#[test]
fn bad_parameters_are_named() {
    let d = Parameters::default;
    let cases: Vec<(Parameters, &str)> = vec![
        (
            Parameters {
                kp: f64::NAN,
                ..d()
            },
            "Kp",
        ),
        (
            Parameters {
                ki: f64::INFINITY,
                ..d()
            },
            "Ki",
        ),
        (
            Parameters {
                kd: f64::NEG_INFINITY,
                ..d()
            },
            "Kd",
        ),
        (Parameters { lambda: 0.0, ..d() }, "lambda"),
        (Parameters { lambda: 2.0, ..d() }, "lambda"),
        (
            Parameters {
                lambda: f64::NAN,
                ..d()
            },
            "lambda",
        ),
        (Parameters { mu: -0.1, ..d() }, "mu"),
        (Parameters { mu: 2.5, ..d() }, "mu"),
        (Parameters { ts: 0.0, ..d() }, "Ts"),
        (Parameters { ts: -1e-3, ..d() }, "Ts"),
        (
            Parameters {
                ts: f64::INFINITY,
                ..d()
            },
            "Ts",
        ),
        (
            Parameters {
                memory_length: MAX_MEMORY_LENGTH + 1,
                ..d()
            },
            "memory_length",
        ),
        (
            Parameters {
                oustaloup_order: 0,
                ..d()
            },
            "oustaloup_order",
        ),
        (
            Parameters {
                oustaloup_order: 21,
                ..d()
            },
            "oustaloup_order",
        ),
        (
            Parameters {
                omega_low: 0.0,
                ..d()
            },
            "omega_low",
        ),
        (
            Parameters {
                omega_high: 1e-4,
                ..d()
            },
            "omega_high",
        ),
        (
            Parameters {
                omega_high: f64::NAN,
                ..d()
            },
            "omega_high",
        ),
        (
            Parameters {
                method: Method::Oustaloup,
                omega_low: 10.0,
                ts: 1.0,
                ..d()
            },
            "omega_low",
        ),
        (
            Parameters {
                u_min: 1.0,
                u_max: 1.0,
                ..d()
            },
            "u_max",
        ),
        (
            Parameters {
                u_min: f64::NEG_INFINITY,
                ..d()
            },
            "u_min",
        ),
        (
            Parameters {
                derivative_filter: -1.0,
                ..d()
            },
            "derivative_filter",
        ),
        (
            Parameters {
                derivative_filter: f64::NAN,
                ..d()
            },
            "derivative_filter",
        ),
    ];
    for (p, name) in cases {
        assert_eq!(bad_name(p.clone()), name, "{p:?}");
        let msg = Controller::new(p).unwrap_err().to_string();
        assert!(msg.starts_with(name), "{msg}");
    }
    assert_eq!(Method::from_code(5), Err(ParameterError::UnknownMethod(5)));
    assert_eq!(Method::from_code(0), Err(ParameterError::UnknownMethod(0)));
    assert_eq!(Method::from_code(4), Ok(Method::FastGrunwaldLetnikov));
    assert_eq!(Method::from_code(2), Ok(Method::Oustaloup));
}

#[test]
fn set_gains_validates_and_keeps_history() {
    let mut c = Controller::new(integral_params(0.5, Method::GrunwaldLetnikov, 0)).unwrap();
    for _ in 0..100 {
        c.commit(1.0, 0.0);
    }
    let before = c.evaluate(1.0, 0.0).i_term;
    assert!(matches!(
        c.set_gains(1.0, f64::NAN, 0.0),
        Err(ParameterError::OutOfRange { name: "Ki", .. })
    ));
    assert_eq!(c.params().ki, 1.0);
    c.set_gains(0.0, 3.0, 0.0).unwrap();
    assert!((c.evaluate(1.0, 0.0).i_term - 3.0 * before).abs() < 1e-12);
    let k = c.sample_index();
    let err = c.try_commit(f64::NAN, 0.0).unwrap_err();
    assert_eq!(err.name, "setpoint");
    assert_eq!(
        c.try_commit(1.0, f64::INFINITY).unwrap_err().name,
        "measurement"
    );
    assert_eq!(c.sample_index(), k);
    assert!(err.to_string().contains("setpoint"));
}

fn state_roundtrip_params() -> Vec<Parameters> {
    let base = Parameters {
        kp: 1.2,
        ki: 0.8,
        kd: 0.1,
        lambda: 1.135,
        mu: 0.7,
        derivative_filter: 0.02,
        u_min: -2.0,
        u_max: 2.0,
        ..Default::default()
    };
    vec![
        base.clone(),
        Parameters {
            memory_length: 50,
            ..base.clone()
        },
        Parameters {
            method: Method::Oustaloup,
            mu: 1.4,
            ..base.clone()
        },
        Parameters {
            method: Method::RefinedOustaloup,
            lambda: 0.6,
            ..base.clone()
        },
        Parameters {
            method: Method::FastGrunwaldLetnikov,
            ..base.clone()
        },
        Parameters {
            method: Method::FastGrunwaldLetnikov,
            lambda: 0.6,
            mu: 1.4,
            fast_tolerance: 1e-9,
            fast_horizon: 10.0,
            ..base.clone()
        },
        Parameters {
            wrap_error: true,
            derivative_filter: 0.0,
            ..base
        },
    ]
}

/// state() → postcard → from_state continues bit-identically.
#[test]
fn state_roundtrip_is_bit_identical() {
    for p in state_roundtrip_params() {
        let mut a = Controller::new(p.clone()).unwrap();
        let input = |k: usize| {
            (
                3.0 * (0.004 * k as f64).sin(),
                0.5 * (0.0013 * k as f64).cos(),
            )
        };
        for k in 0..1500 {
            let (s, m) = input(k);
            a.commit(s, m);
        }
        let bytes = postcard::to_allocvec(&a.state()).unwrap();
        let st: ControllerState = postcard::from_bytes(&bytes).unwrap();
        let mut b = Controller::from_state(p.clone(), st).unwrap();
        assert_eq!(b.sample_index(), 1500);
        for k in 1500..3000 {
            let (s, m) = input(k);
            let (x, y) = (a.commit(s, m), b.commit(s, m));
            assert_eq!(x.u.to_bits(), y.u.to_bits(), "{p:?} k={k}");
            assert_eq!(x, y);
        }
        assert_eq!(a.state(), b.state());
    }
}

/// Garbage and mismatched states are rejected with an error, never a panic.
#[test]
fn bad_states_are_rejected() {
    let p = state_roundtrip_params();
    let mut c = Controller::new(p[1].clone()).unwrap();
    for k in 0..200 {
        c.commit((k as f64).sin(), 0.0);
    }
    let good = c.state();
    let reject = |params: &Parameters, st: ControllerState| {
        assert!(matches!(
            Controller::from_state(params.clone(), st),
            Err(StateError::Mismatch(_))
        ));
    };
    // Wrong history length (short memory holds 50).
    let mut st = good.clone();
    if let StageState::Gl { history } = st.integral.last_mut().unwrap() {
        history.push(0.0);
    }
    reject(&p[1], st);
    // Non-finite values.
    let mut st = good.clone();
    st.integral_hold = f64::NAN;
    reject(&p[1], st);
    let mut st = good.clone();
    if let StageState::Integrator { z, .. } = &mut st.integral[0] {
        *z = f64::INFINITY;
    }
    reject(&p[1], st);
    // Derivative history length must equal min(k, L).
    let mut st = good.clone();
    if let StageState::Gl { history } = &mut st.derivative[0] {
        history.pop();
    }
    reject(&p[1], st);
    // More history than samples committed.
    let mut st = good.clone();
    st.sample_index = 10;
    reject(&p[1], st);
    // A state for other parameters (GL vs Oustaloup stage kinds / counts).
    reject(&p[2], good.clone());
    reject(&p[0], {
        let mut st = good.clone();
        st.integral.pop();
        st
    });
    // Invalid parameters.
    assert!(matches!(
        Controller::from_state(
            Parameters {
                lambda: 3.0,
                ..p[1].clone()
            },
            good.clone()
        ),
        Err(StateError::Parameters(_))
    ));
    // Garbage bytes: either postcard rejects them or from_state does; no panic.
    let bytes = postcard::to_allocvec(&good).unwrap();
    let mut seed = 12345u64;
    for trial in 0..2000 {
        let mut b = bytes.clone();
        seed = seed
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        let n = (seed >> 33) as usize % b.len();
        match trial % 3 {
            0 => b.truncate(n),
            1 => b[n] ^= (seed >> 20) as u8 | 1,
            _ => b = (0..n).map(|i| (seed >> (i % 50)) as u8).collect(),
        }
        if let Ok(st) = postcard::from_bytes::<ControllerState>(&b) {
            let _ = Controller::from_state(p[1].clone(), st);
        }
    }
}

/// The runtime cascade's product-of-sections response equals the response of its nalgebra
/// state-space realisation C(zI − A)⁻¹B + D (two different realisations of the same filter).
#[test]
fn cascade_state_space_matches_sections() {
    for refined in [false, true] {
        for alpha in [0.13, 0.5, 0.865] {
            let f = oustaloup::Cascade::new(alpha, 5, 1e-3, 900.0, 1e-3, refined);
            let (a, b, c, d) = f.state_space();
            let n = a.nrows();
            for omega in [1e-3, 1e-2, 1.0, 100.0, 1000.0] {
                let z = Complex::from_polar(1.0, omega * 1e-3);
                let m =
                    DMatrix::<Complex<f64>>::identity(n, n) * z - a.map(|v| Complex::new(v, 0.0));
                let x = m.lu().solve(&b.map(|v| Complex::new(v, 0.0))).unwrap();
                let ss = (c.map(|v| Complex::new(v, 0.0)) * x)[(0, 0)] + d;
                let direct = f.response(z);
                assert!(
                    (ss - direct).norm() <= 1e-9 * direct.norm(),
                    "{ss} vs {direct}"
                );
            }
        }
    }
}

/// The refined correction factor with complex poles (low ωh) is realised as one second-order
/// section; its discrete response still matches the continuous design at low frequency.
#[test]
fn refined_with_complex_correction_poles() {
    // b ωh < 2 d √(α(1−α)) → complex poles: ωh = 0.5, α = 0.5.
    let (sections, _) = oustaloup::continuous_design(0.5, 3, 1e-4, 0.5, true);
    assert!(sections.iter().any(|s| s.den[0] != 0.0));
    let f = oustaloup::Cascade::new(0.5, 3, 1e-4, 0.5, 1e-3, true);
    let (cont, gain) = oustaloup::continuous_design(0.5, 3, 1e-4, 0.5, true);
    for omega in [1e-3, 1e-2, 1e-1] {
        let s = Complex::new(0.0, omega);
        let hc = cont
            .iter()
            .fold(Complex::new(gain, 0.0), |acc, cs| acc * cs.response(s));
        let hd = f.response(Complex::from_polar(1.0, omega * 1e-3));
        assert!((hc - hd).norm() < 1e-6 * hc.norm(), "{hc} vs {hd}");
    }
}
