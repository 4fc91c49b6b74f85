//! Tests of the fast full-memory GL method (`method` = 4, [`super::fast_gl`]) against
//! independent truths: full-memory GL (the exact discrete operator, `method` = 1), the GL
//! weight recurrence, the Gamma-function closed forms of I^λ 1 and D^0.5 t, and the
//! Gamma-function closed form of the weights.

use super::fast_gl::{ExactWeights, FastKernel};
use super::*;
use rand::{Rng, SeedableRng};

fn gamma(x: f64) -> f64 {
    libm::tgamma(x)
}

fn rel(a: f64, b: f64) -> f64 {
    (a / b - 1.0).abs()
}

/// Sample period of every test here.
const TS: f64 = 1e-3;

/// Fast-GL parameters with only the I-term (α < 0: λ = −α) or the D-term (α > 0: μ = α).
fn operator_params(alpha: f64, method: Method, tolerance: f64, horizon: f64) -> Parameters {
    let mut p = Parameters {
        kp: 0.0,
        ki: 0.0,
        kd: 0.0,
        method,
        ts: TS,
        fast_tolerance: tolerance,
        fast_horizon: horizon,
        ..Default::default()
    };
    if alpha < 0.0 {
        p.ki = 1.0;
        p.lambda = -alpha;
    } else {
        p.kd = 1.0;
        p.mu = alpha;
    }
    p
}

/// The operator's output (I- or D-term) at every sample for the input e.
fn run(p: &Parameters, e: &[f64]) -> Vec<f64> {
    let mut c = Controller::new(p.clone()).unwrap();
    e.iter()
        .map(|&x| {
            let out = c.commit(x, 0.0);
            if p.ki != 0.0 { out.i_term } else { out.d_term }
        })
        .collect()
}

/// The test inputs over 60 s at 1 ms: step, ramp, sine, and a closed-loop-like error (a damped
/// oscillation with a slow drift and seeded noise).
fn signals() -> Vec<(&'static str, Vec<f64>)> {
    let n = 60_000;
    let t = |k: usize| k as f64 * TS;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(2024);
    let recorded: Vec<f64> = (0..n)
        .map(|k| {
            let t = t(k);
            (-0.4 * t).exp() * (2.5 * t).cos()
                + 0.05 * (1.0 - (-0.05 * t).exp())
                + 0.01 * (rng.random::<f64>() - 0.5)
        })
        .collect();
    vec![
        ("step", vec![1.0; n]),
        ("ramp", (0..n).map(t).collect()),
        ("sine", (0..n).map(|k| (2.0 * t(k)).sin()).collect()),
        ("recorded", recorded),
    ]
}

/// Fast GL tracks full-memory GL to its tolerance: on step, ramp, sine and a recorded
/// closed-loop-like error over 60 s at 1 ms, max|fast − full| / max|full| ≤ 10 ×
/// `fast_tolerance` for tolerances 1e-4, 1e-6 and 1e-9, both with the horizon set to the run
/// length (60 s) and with the default (0 → 3600 s). The full-memory reference is computed
/// once per signal (O(k²): 1.8e9 multiply-adds).
fn fast_matches_full_memory(alpha: f64) {
    for (name, e) in signals() {
        let full = run(
            &operator_params(alpha, Method::GrunwaldLetnikov, 1e-6, 0.0),
            &e,
        );
        let scale = full.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        for tolerance in [1e-4, 1e-6, 1e-9] {
            for horizon in [60.0, 0.0] {
                let p = operator_params(alpha, Method::FastGrunwaldLetnikov, tolerance, horizon);
                let fast = run(&p, &e);
                let diff = fast
                    .iter()
                    .zip(&full)
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()));
                let ratio = diff / scale;
                println!(
                    "α={alpha} {name} tol={tolerance:e} horizon={horizon}: {ratio:.2e} × max|full| = {scale:.4}"
                );
                assert!(
                    ratio <= 10.0 * tolerance,
                    "α={alpha} {name} tol={tolerance:e} horizon={horizon}: {ratio:e}"
                );
            }
        }
    }
}

#[test]
fn fast_matches_full_memory_alpha_m1_135() {
    fast_matches_full_memory(-1.135);
}

#[test]
fn fast_matches_full_memory_alpha_m0_87() {
    fast_matches_full_memory(-0.87);
}

#[test]
fn fast_matches_full_memory_alpha_m0_5() {
    fast_matches_full_memory(-0.5);
}

#[test]
fn fast_matches_full_memory_alpha_0_3() {
    fast_matches_full_memory(0.3);
}

#[test]
fn fast_matches_full_memory_alpha_0_5() {
    fast_matches_full_memory(0.5);
}

#[test]
fn fast_matches_full_memory_alpha_0_9() {
    fast_matches_full_memory(0.9);
}

#[test]
fn fast_matches_full_memory_alpha_1_2() {
    fast_matches_full_memory(1.2);
}

/// The GL recurrence w_j = w_{j−1}(1 − (γ+1)/j) up to n (rounding drift ≤ ~n·1e-16 relative).
fn recurrence(order: f64, n: usize) -> Vec<f64> {
    gl_weights(order, n + 1)
}

/// The kernel applies every weight w_0..w_N within `fast_tolerance` (relative) of the exact
/// GL weight, checked at every j up to N = 60 000 (not only on the design's verification grid),
/// for orders across (−1, 0) and the tolerances 1e-4, 1e-6, 1e-9; w_0..w_{W−1} are exact.
#[test]
fn compressed_weights_within_tolerance_at_every_j() {
    let n = 60_000usize;
    for order in [-0.001, -0.1, -0.135, -0.3, -0.5, -0.7, -0.8, -0.87, -0.999] {
        let exact = recurrence(order, n);
        for tolerance in [1e-4, 1e-6, 1e-9] {
            let k = FastKernel::design(order, n as u64, tolerance).unwrap();
            let mut worst = 0.0f64;
            for (j, wj) in exact.iter().enumerate() {
                let e = rel(k.weight(j as u64), *wj);
                if j < k.window() {
                    assert_eq!(k.weight(j as u64), *wj, "head weight {j}");
                }
                worst = worst.max(e);
            }
            println!(
                "order {order} tol {tolerance:e}: K = {}, max rel error {worst:.2e} (design found {:.2e})",
                k.terms(),
                k.verified_error()
            );
            // 1e-11: the recurrence's own rounding drift over 60 000 steps.
            assert!(
                worst <= tolerance + 1e-11,
                "order {order} tol {tolerance:e}: {worst:e}"
            );
        }
    }
}

/// With `fast_horizon` = 0 and no stop time the kernel covers 3600 s: weights at Ts = 1 ms are
/// within tolerance out to j = 3.6e6 (every 1009th j checked against the recurrence).
#[test]
fn default_horizon_covers_an_hour() {
    let p = operator_params(-0.5, Method::FastGrunwaldLetnikov, 1e-6, 0.0);
    assert_eq!(p.fast_horizon_samples(), 3_600_000);
    let c = Controller::new(p).unwrap();
    let k = c.fast_kernels().0.unwrap();
    assert_eq!(k.horizon(), 3_600_000);
    let mut w = 1.0f64;
    let mut worst = 0.0f64;
    for j in 1..=3_600_000u64 {
        w *= 1.0 - (-0.5 + 1.0) / j as f64;
        if j % 1009 == 0 || j == 3_600_000 {
            worst = worst.max(rel(k.weight(j), w));
        }
    }
    println!(
        "horizon 3600 s: K = {}, max rel error {worst:.2e}",
        k.terms()
    );
    assert!(worst <= 1e-6 + 1e-10, "{worst:e}");
    // A 60 s horizon needs fewer terms.
    let short = FastKernel::design(-0.5, 60_000, 1e-6).unwrap();
    assert!(short.terms() < k.terms());
}

/// The design's exact weights (recurrence, then the Bernoulli-polynomial series for
/// ln Γ(j+a) − ln Γ(j+1)) equal the closed form Γ(j+a)/(Γ(a)Γ(j+1)) (libm lgamma, whose own
/// error grows like j·1e-16) and the plain recurrence to 1e-12 up to j = 200 000.
#[test]
fn exact_weights_match_closed_form_and_recurrence() {
    for order in [-0.01, -0.135, -0.5, -0.87, -0.99] {
        let a = -order;
        let w = ExactWeights::new(order);
        let rec = recurrence(order, 200_000);
        for j in [
            0u64, 1, 2, 10, 1000, 1024, 1025, 1500, 10_000, 77_777, 200_000,
        ] {
            let closed =
                (libm::lgamma(j as f64 + a) - libm::lgamma(a) - libm::lgamma(j as f64 + 1.0)).exp();
            assert!(
                rel(w.weight(j), closed) < 1e-13 + 4e-16 * libm::lgamma(j as f64 + 1.0).abs(),
                "{order} {j}"
            );
            assert!(rel(w.weight(j), rec[j as usize]) < 1e-12, "{order} {j}");
        }
    }
}

/// Fast GL against the Gamma closed form: I^λ of a unit step at t = 1, 5 and 60 s vs
/// t^λ/Γ(1+λ). As for full-memory GL (tests.rs), the discrete operator itself has the
/// first-order error ≈ λ(λ+1)Ts/(2t) for a step sampled at t = 0 (0.121 % for λ = 1.135 at
/// t = 1 s), so the bound is 0.1 % or 1.1·λ(λ+1)Ts/(2t) where that is larger; with the step
/// starting just after t = 0 (e_0 = 0) the error term is λ(λ−1)Ts/(2t): within 0.02 % or 1.1
/// times that term (0.04 % for λ = 1.5, 0.09 % for λ = 1.9 at t = 1 s); lgamma's own absolute
/// error is a few ulp of |lgamma(j+1)|.
#[test]
fn step_integral_matches_gamma_formula() {
    for lambda in [0.3, 0.5, 0.87, 1.135, 1.5, 1.9] {
        for delayed in [false, true] {
            let p = operator_params(-lambda, Method::FastGrunwaldLetnikov, 1e-6, 60.0);
            let mut c = Controller::new(p).unwrap();
            if delayed {
                c.commit(0.0, 0.0);
            }
            for t in [1.0f64, 5.0, 60.0] {
                let kt = (t / TS).round() as u64;
                while c.sample_index() < kt {
                    c.commit(1.0, 0.0);
                }
                let v = c.evaluate(1.0, 0.0).i_term;
                let exact = t.powf(lambda) / gamma(1.0 + lambda);
                let tol = if delayed {
                    2e-4f64.max(1.1 * lambda * (lambda - 1.0).abs() * TS / (2.0 * t))
                } else {
                    1e-3f64.max(1.1 * lambda * (lambda + 1.0) * TS / (2.0 * t))
                };
                let err = rel(v, exact);
                println!("λ={lambda} delayed={delayed} t={t}: {v} vs {exact} ({err:.2e})");
                assert!(
                    err < tol,
                    "λ={lambda} delayed={delayed} t={t}: {v} vs {exact}"
                );
            }
        }
    }
}

/// Fast GL against the Gamma closed form: D^0.5 of x(t) = t is t^0.5/Γ(1.5): within 2e-3
/// (and 2e-4 relative) at t = 1 and 60 s.
#[test]
fn half_derivative_of_ramp() {
    let p = operator_params(0.5, Method::FastGrunwaldLetnikov, 1e-6, 60.0);
    let mut c = Controller::new(p).unwrap();
    for t in [1.0f64, 60.0] {
        let kt = (t / TS).round() as u64;
        while c.sample_index() < kt {
            let x = c.sample_index() as f64 * TS;
            c.commit(x, 0.0);
        }
        let d = c.evaluate(t, 0.0).d_term;
        let exact = t.sqrt() / gamma(1.5);
        println!("D^0.5 t at t={t}: {d} vs {exact}");
        assert!(
            (d - exact).abs() < 2e-3 && rel(d, exact) < 2e-4,
            "t={t}: {d} vs {exact}"
        );
    }
}

/// Memory is O(W + K) whatever k: the saved state has the same size after 1 000 and 60 000
/// samples (full-memory GL's grows with k), and its K matches the kernel's.
#[test]
fn state_size_is_independent_of_k() {
    let p = Parameters {
        ki: 1.0,
        kd: 0.1,
        lambda: 1.135,
        mu: 0.7,
        method: Method::FastGrunwaldLetnikov,
        ..Default::default()
    };
    let mut c = Controller::new(p).unwrap();
    let sizes = |c: &Controller| -> Vec<usize> {
        let st = c.state();
        st.integral
            .iter()
            .chain(&st.derivative)
            .map(|s| match s {
                StageState::FastGl { window, modes } => window.len() + modes.len(),
                _ => 1,
            })
            .collect()
    };
    for k in 0..60_000 {
        c.commit((k as f64 * 1e-3).sin(), 0.0);
        if k == 999 {
            let at_1000 = sizes(&c);
            let (ki, kd) = c.fast_kernels();
            let expect = FAST_WINDOW + ki.unwrap().terms();
            assert!(at_1000.contains(&expect), "{at_1000:?}");
            assert!(at_1000.contains(&(FAST_WINDOW + kd.unwrap().terms())));
        }
    }
    let st = c.state();
    assert_eq!(
        st.integral.len(),
        2,
        "one integrator + the kernel for λ = 1.135"
    );
    assert_eq!(
        st.derivative.len(),
        2,
        "one difference + the kernel for μ = 0.7"
    );
    let (ki, kd) = c.fast_kernels();
    assert_eq!(
        sizes(&c),
        vec![
            1,
            FAST_WINDOW + ki.unwrap().terms(),
            1,
            FAST_WINDOW + kd.unwrap().terms()
        ]
    );
}

/// Integer orders leave no kernel: λ = 1 is one integrator, μ = 1 one difference, exactly
/// full-memory GL's results.
#[test]
fn integer_orders_are_exact() {
    let e: Vec<f64> = (0..2000).map(|k| (0.01 * k as f64).sin() + 0.2).collect();
    for alpha in [-1.0, 1.0] {
        let fast = run(
            &operator_params(alpha, Method::FastGrunwaldLetnikov, 1e-6, 0.0),
            &e,
        );
        let full = run(
            &operator_params(alpha, Method::GrunwaldLetnikov, 1e-6, 0.0),
            &e,
        );
        for (a, b) in fast.iter().zip(&full) {
            assert!(
                (a - b).abs() <= 1e-12 * b.abs().max(1.0),
                "α={alpha}: {a} vs {b}"
            );
        }
        let c = Controller::new(operator_params(
            alpha,
            Method::FastGrunwaldLetnikov,
            1e-6,
            0.0,
        ))
        .unwrap();
        assert_eq!(c.fast_kernels(), (None, None));
    }
}

/// fast_tolerance and fast_horizon are checked, and the message names them.
#[test]
fn bad_fast_parameters_are_named() {
    let d = || Parameters {
        method: Method::FastGrunwaldLetnikov,
        ..Default::default()
    };
    let cases = [
        (
            Parameters {
                fast_tolerance: 0.0,
                ..d()
            },
            "fast_tolerance",
        ),
        (
            Parameters {
                fast_tolerance: 1e-11,
                ..d()
            },
            "fast_tolerance",
        ),
        (
            Parameters {
                fast_tolerance: 0.5,
                ..d()
            },
            "fast_tolerance",
        ),
        (
            Parameters {
                fast_tolerance: f64::NAN,
                ..d()
            },
            "fast_tolerance",
        ),
        (
            Parameters {
                fast_horizon: -1.0,
                ..d()
            },
            "fast_horizon",
        ),
        (
            Parameters {
                fast_horizon: f64::NAN,
                ..d()
            },
            "fast_horizon",
        ),
        (
            Parameters {
                fast_horizon: f64::INFINITY,
                ..d()
            },
            "fast_horizon",
        ),
        // 1e10 s at 1 ms = 1e13 samples > 1e12.
        (
            Parameters {
                fast_horizon: 1e10,
                ..d()
            },
            "fast_horizon",
        ),
    ];
    for (p, name) in cases {
        let msg = Controller::new(p.clone()).unwrap_err().to_string();
        assert!(msg.starts_with(name), "{p:?}: {msg}");
        assert!(matches!(
            p.validate(),
            Err(ParameterError::OutOfRange { name: n, .. }) if n == name
        ));
    }
    // The edges of the accepted ranges work.
    for (tol, horizon) in [(1e-10, 1e9), (1e-2, 1e-3)] {
        let p = Parameters {
            fast_tolerance: tol,
            fast_horizon: horizon,
            lambda: 0.5,
            mu: 0.5,
            ..d()
        };
        let c = Controller::new(p).unwrap();
        let k = c.fast_kernels().0.unwrap();
        assert!(k.verified_error() <= tol, "{tol:e}: {}", k.verified_error());
    }
    assert!(FastKernel::design(0.5, 1000, 1e-6).is_err());
    assert!(FastKernel::design(-1.0, 1000, 1e-6).is_err());
}

/// fast_horizon = 0 takes the experiment's length from fmi2SetupExperiment; an explicit value
/// or an undefined/empty experiment leaves it alone.
#[test]
fn horizon_from_experiment() {
    let p = Parameters::default();
    assert_eq!(p.with_experiment(0.0, Some(60.0)).fast_horizon, 60.0);
    assert_eq!(p.with_experiment(10.0, Some(70.0)).fast_horizon, 60.0);
    assert_eq!(p.with_experiment(0.0, None).fast_horizon, 0.0);
    assert_eq!(p.with_experiment(5.0, Some(5.0)).fast_horizon, 0.0);
    let set = Parameters {
        fast_horizon: 5.0,
        ..Default::default()
    };
    assert_eq!(set.with_experiment(0.0, Some(60.0)).fast_horizon, 5.0);
    assert_eq!(
        p.with_experiment(0.0, Some(60.0)).fast_horizon_samples(),
        60_000
    );
    assert_eq!(p.fast_horizon_samples(), 3_600_000);
}

/// Saved fast-GL states are checked: wrong sizes, non-finite values, states before the window
/// is full, and a stage of the wrong kind are rejected with a message, never a panic.
#[test]
fn bad_fast_states_are_rejected() {
    let p = Parameters {
        ki: 1.0,
        kd: 0.1,
        lambda: 0.7,
        mu: 0.6,
        method: Method::FastGrunwaldLetnikov,
        ..Default::default()
    };
    let mut c = Controller::new(p.clone()).unwrap();
    for k in 0..200 {
        c.commit((k as f64 * 0.01).sin(), 0.0);
    }
    let good = c.state();
    assert!(Controller::from_state(p.clone(), good.clone()).is_ok());
    let mutate = |f: &dyn Fn(&mut Vec<f64>, &mut Vec<f64>)| {
        let mut st = good.clone();
        if let StageState::FastGl { window, modes } = &mut st.integral[0] {
            f(window, modes);
        } else {
            panic!(
                "expected the kernel stage first for λ < 1: {:?}",
                st.integral
            );
        }
        Controller::from_state(p.clone(), st)
    };
    type Mutation = Box<dyn Fn(&mut Vec<f64>, &mut Vec<f64>)>;
    let cases: Vec<(&str, Mutation)> = vec![
        ("states", Box::new(|_, m| m.push(0.0))),
        (
            "states",
            Box::new(|_, m| {
                m.pop();
            }),
        ),
        ("not finite", Box::new(|_, m| m[3] = f64::NAN)),
        ("not finite", Box::new(|w, _| w[0] = f64::INFINITY)),
        ("at most", Box::new(|w, _| w.push(1.0))),
        ("non-zero", Box::new(|w, _| w.truncate(3))),
    ];
    for (needle, f) in cases {
        let e = mutate(&*f).unwrap_err().to_string();
        assert!(e.contains(needle), "{needle}: {e}");
    }
    // The derivative path needs exactly min(k, W) samples.
    let mut st = good.clone();
    if let StageState::FastGl { window, modes } = &mut st.derivative[1] {
        window.truncate(5);
        modes.iter_mut().for_each(|m| *m = 0.0);
    }
    let e = Controller::from_state(p.clone(), st)
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected 16"), "{e}");
    // A short-memory GL state for a fast stage.
    let mut st = good.clone();
    st.integral[0] = StageState::Gl {
        history: vec![0.0; 5],
    };
    let e = Controller::from_state(p.clone(), st)
        .unwrap_err()
        .to_string();
    assert!(e.contains("expected a fast GL stage state"), "{e}");
    // The same state under a tolerance with a different K is refused.
    let other = Parameters {
        fast_tolerance: 1e-9,
        ..p.clone()
    };
    let e = Controller::from_state(other, good).unwrap_err().to_string();
    assert!(e.contains("K for these parameters"), "{e}");
}
