//! Unit tests of the controller core's contracts: output limits and anti-windup, error
//! wrapping, the evaluate/commit protocol, gain changes, and the checks of parameters and of
//! saved states.

use super::tests::{ALL_METHODS, integral_params};
use super::*;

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
