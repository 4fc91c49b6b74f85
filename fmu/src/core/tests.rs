//! Unit tests of the controller core against independent truths: published GL weights, the
//! Gamma-function closed forms of fractional integrals/derivatives, the Mittag-Leffler step
//! response of 1/(s^α + 1), the ideal Bode plot of s^α, exact solutions of first-order linear
//! recursions, and a state-space realisation of the Oustaloup cascades. The core's contracts
//! are tested in `contract_tests`.

use super::*;
use nalgebra::{Complex, DMatrix, DVector};

fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// A controller whose I-term is Ki·D^-λ e with Ki = 1 (Kp = Kd = 0).
pub(super) fn integral_params(lambda: f64, method: Method, memory_length: u32) -> Parameters {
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

pub(super) const ALL_METHODS: [Method; 4] = [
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
