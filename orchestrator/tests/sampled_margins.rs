//! The sampled-loop robustness analysis (`fopid_studies::loop_robustness::sampled`) against
//! closed forms, and its verdict against the sampled loop itself (the master's run).
//!
//! Velocity plant (paper eq. 14 with eq. 16–17): G_v = k/(s + p), k = 2 b1, p = −a1. Its
//! zero-order hold at Ts: x_{k+1} = ad x_k + bd u_k with ad = e^{a1 Ts},
//! bd = k ∫₀^Ts e^{a1 τ} dτ = 2 b1 (ad − 1)/a1, so G_zoh(z) = bd/(z − ad).
use crate::common::{assert_crossover_without_gain_limit, integer_pid, rel, square_motor};
use fopid_fmu::core::{Method, Parameters};
use fopid_robot::plant::RobotParameters;
use fopid_studies::loop_robustness::margins::{LinearPlant, Loop, controller_response, margins};
use fopid_studies::loop_robustness::sampled::{
    Complex, SampledLoop, gl_operator, phase_slope, sampled_margins,
};

type C64 = Complex<f64>;

/// The sampling interval of the closed-form tests, s (the default controllers' Ts).
const TS: f64 = 1e-3;

/// The default robot's plant and (ad, bd) of its velocity loop's zero-order hold at [`TS`]
/// (module docs).
fn zoh_velocity() -> (LinearPlant, f64, f64) {
    let p = RobotParameters::default();
    let ad = (p.a1() * TS).exp();
    (LinearPlant::new(&p), ad, 2.0 * p.b1() * (ad - 1.0) / p.a1())
}

#[test]
fn proportional_velocity_loop_continuous_margins_are_first_order() {
    // L = K k/(s + p): |L| = 1 at ω_c = √((Kk)² − p²), PM = 180° − atan(ω_c/p), the phase never
    // reaches −180° (GM = ∞) and |S| = |s + p|/|s + p + Kk| rises to its supremum 1 as ω → ∞.
    let p = RobotParameters::default();
    let (k, pole) = (2.0 * p.b1(), -p.a1());
    for kp in [5.0, 50.0, 5789.0] {
        let m = margins(
            &LinearPlant::new(&p),
            Loop::Velocity,
            &integer_pid(kp, 0.0, 0.0),
        );
        let wc = ((kp * k).powi(2) - pole * pole).sqrt();
        let pm = 180.0 - (wc / pole).atan().to_degrees();
        assert_crossover_without_gain_limit(&m.crossings, wc, pm, &format!("Kp {kp}"));
        let at_edge = 1e5 / (1e5 * 1e5 + (pole + kp * k).powi(2)).sqrt()
            * (1.0 + (pole / 1e5).powi(2)).sqrt();
        assert!(
            rel(m.sensitivity_peak, at_edge) < 1e-9,
            "{m:?} vs {at_edge}"
        );
    }
}

#[test]
fn sampled_proportional_velocity_loop_has_the_first_order_closed_forms() {
    // L(z) = K bd/(z − ad), closed-loop root c = ad − K bd: stable iff |c| < 1.
    // - Im L = 0 only at θ = 0, π; at z = −1, L = −K bd/(1 + ad): GM = (1 + ad)/(K bd), ω_p = π/Ts.
    // - |L| = 1 where |e^{jθ} − ad| = K bd: cos θ_c = (1 + ad² − (K bd)²)/(2 ad) (when
    //   K bd/(1 − ad) > 1), PM = 180° − arg(e^{jθ_c} − ad).
    // - |S|² = (1 − 2 ad x + ad²)/(1 − 2 c x + c²), x = cos θ: a ratio of linear functions of x,
    //   monotone on [−1, 1], so Ms = max((1 − ad)/|1 − c|, (1 + ad)/|1 + c|); likewise
    //   |T| = K bd/|z − c| gives Mt = K bd/(1 − |c|) (a stable loop).
    let (plant, ad, bd) = zoh_velocity();
    let deadbeat = ad / bd;
    for kp in [5.0, 100.0, 0.5 * deadbeat, deadbeat, 1.5 * deadbeat] {
        let m = sampled_margins(&plant, Loop::Velocity, &integer_pid(kp, 0.0, 0.0));
        let g = kp * bd;
        let c = ad - g;
        assert!(m.stable && m.warnings.is_empty(), "Kp {kp}: {m:?}");
        assert!(m.encirclement_count.abs() < 0.01, "Kp {kp}: {m:?}");
        assert!(
            rel(m.crossings.gain_margin, (1.0 + ad) / g) < 1e-9,
            "Kp {kp}: {m:?}"
        );
        assert!(
            rel(
                m.crossings.phase_crossover.unwrap(),
                std::f64::consts::PI / TS
            ) < 1e-12
        );
        let theta = ((1.0 + ad * ad - g * g) / (2.0 * ad)).acos();
        assert!(
            rel(m.crossings.gain_crossover.unwrap(), theta / TS) < 1e-9,
            "Kp {kp}: {m:?}"
        );
        let pm = 180.0 - (C64::from_polar(1.0, theta) - ad).arg().to_degrees();
        assert!(
            (m.crossings.phase_margin_deg.unwrap() - pm).abs() < 1e-6,
            "Kp {kp}: {m:?} vs {pm}"
        );
        let ms = ((1.0 - ad) / (1.0 - c).abs()).max((1.0 + ad) / (1.0 + c).abs());
        assert!(rel(m.sensitivity_peak, ms) < 1e-9, "Kp {kp}: {m:?} vs {ms}");
        let mt = g / (1.0 - c.abs());
        assert!(
            rel(m.complementary_peak, mt) < 1e-9,
            "Kp {kp}: {m:?} vs {mt}"
        );
        assert_eq!(m.crossings.lower_gain_margin, None);
    }
    // Beyond (1 + ad)/bd the root c < −1: unstable (one root outside), GM < 1 reported.
    let m = sampled_margins(
        &plant,
        Loop::Velocity,
        &integer_pid(1.2 * (1.0 + ad) / bd, 0.0, 0.0),
    );
    assert!(!m.stable && m.unstable_roots == 1, "{m:?}");
    assert!((m.encirclement_count - 1.0).abs() < 0.01, "{m:?}");
}

#[test]
fn sampled_pi_velocity_loop_gain_margin_is_at_the_nyquist_limit() {
    // PI with GL order 1: the GL integral of order 1 is Ts/(1 − z⁻¹), Ts/2 at z = −1, so
    // L(−1) = −(Kp + Ki Ts/2) bd/(1 + ad) is real and GM = 1/|L(−1)|.
    let (plant, ad, bd) = zoh_velocity();
    let (kp, ki) = (100.0, 2000.0);
    let m = sampled_margins(&plant, Loop::Velocity, &integer_pid(kp, ki, 0.0));
    assert!(m.stable && m.warnings.is_empty(), "{m:?}");
    let l_nyquist = (kp + ki * TS / 2.0) * bd / (1.0 + ad);
    assert!(
        rel(m.crossings.gain_margin, 1.0 / l_nyquist) < 1e-9,
        "{m:?}"
    );
}

#[test]
fn encirclement_count_is_the_number_of_closed_loop_eigenvalues_outside_the_circle() {
    // With a P controller the sampled closed loop is x_{k+1} = (Ad − K Bd d e) x_k (u_k =
    // −K y_k, held over the step): its eigenvalues outside the unit circle must be Z. Ad, Bd
    // from a Taylor series of the augmented exponential here (independent of nalgebra's
    // Padé `exp`), for both loops and the 5-state motor-driven plant.
    let motor = Some(square_motor());
    for robot in [
        RobotParameters::default(),
        RobotParameters {
            motor,
            ..RobotParameters::default()
        },
    ] {
        let plant = LinearPlant::new(&robot);
        let (a, b) = plant.state_space();
        let n = a.nrows();
        let ts = 1e-3;
        let mut m = a.clone().resize(n + 2, n + 2, 0.0);
        m.view_mut((0, 0), (n, n)).copy_from(&(&a * ts));
        m.view_mut((0, n), (n, 2)).copy_from(&(&b * ts));
        // e^M = (e^{M/2^s})^{2^s}, e^{M/2^s} by 30 Taylor terms.
        let s = 10;
        let small = &m / f64::powi(2.0, s);
        let mut identity = m.map(|_| 0.0);
        identity.fill_diagonal(1.0);
        let (mut term, mut e) = (identity.clone(), identity);
        for k in 1..30 {
            term = &term * &small / k as f64;
            e += &term;
        }
        for _ in 0..s {
            e = &e * &e;
        }
        let ad = e.view((0, 0), (n, n)).into_owned();
        let bd = e.view((0, n), (n, 2)).into_owned();
        for which in [Loop::Velocity, Loop::Azimuth] {
            let (row, dir) = which.output_and_direction();
            let input = bd.column(0) * dir[0] + bd.column(1) * dir[1];
            for kp in [1.0, 30.0, 300.0, 1000.0, 3000.0, 10000.0] {
                let mut closed = ad.clone();
                for i in 0..n {
                    closed[(i, row)] -= kp * input[i];
                }
                let outside = closed
                    .complex_eigenvalues()
                    .iter()
                    .filter(|l| l.norm() > 1.0 + 1e-12)
                    .count() as i64;
                let sm = sampled_margins(&plant, which, &integer_pid(kp, 0.0, 0.0));
                assert_eq!(
                    sm.unstable_roots, outside,
                    "{which:?} Kp {kp} ({n} states): {sm:?}"
                );
                assert!(
                    (sm.encirclement_count - outside as f64).abs() < 0.01,
                    "{which:?} Kp {kp}: {sm:?}"
                );
            }
        }
    }
}

#[test]
fn papers_table2_gains_are_unstable_sampled_and_diverge_in_the_master() {
    // The continuous analysis calls Table 2's velocity loop robust (GM ∞, PM ≈ 89° at a
    // crossover beyond π/Ts); sampled, its Kp1 = 5789 alone is far above the P loop's limit
    // (1 + ad)/bd ≈ 1212. The run through the master diverges within milliseconds; the
    // built-in gains (stable sampled) run to the end.
    use fopid_cosim::master::{Controllers, Stop, from_scenario};
    use fopid_robot::gains::GainsFile;
    use fopid_robot::scenario::Scenario;
    use fopid_studies::loop_robustness::{loop_margins, loop_sampled_margins};
    let table2 = Scenario::load("circular")
        .unwrap()
        .with_gains(&GainsFile::paper_table2())
        .resolve("circular")
        .unwrap();
    let robot = &table2.scenario.robot;
    let sampled = loop_sampled_margins(robot, &table2.velocity, &table2.azimuth);
    let continuous = loop_margins(robot, &table2.velocity, &table2.azimuth);
    assert!(
        !sampled[0].stable && sampled[0].unstable_roots >= 1,
        "{:?}",
        sampled[0]
    );
    assert!(continuous[0].crossings.gain_crossover.unwrap() > sampled[0].nyquist_frequency);
    assert!(
        sampled[0].warnings.is_empty(),
        "the count is an integer: {:?}",
        sampled[0]
    );
    let mut master = from_scenario(&table2, &Controllers::InProcess).unwrap();
    let run = master.run_unrecorded(None).unwrap();
    match run.stop {
        Stop::Diverged { time, .. } => assert!(time <= 0.01, "diverged only at {time} s"),
        other => panic!("expected divergence, got {other:?}"),
    }
    for name in ["circular", "square"] {
        let mut builtin = Scenario::load(name).unwrap();
        builtin.duration = 5.0;
        let builtin = builtin.resolve(name).unwrap();
        let robot = &builtin.scenario.robot;
        let sampled = loop_sampled_margins(robot, &builtin.velocity, &builtin.azimuth);
        assert!(sampled.iter().all(|m| m.stable), "{name}: {sampled:?}");
        let mut master = from_scenario(&builtin, &Controllers::InProcess).unwrap();
        let run = master.run_unrecorded(None).unwrap();
        assert_eq!(run.stop, Stop::Completed, "{name}");
    }
}

#[test]
fn phase_slope_of_known_loops() {
    // C(s) = K s^−α has the constant phase −απ/2: dφ/d ln ω = 0 (FOMCON's flat phase).
    let integral = Parameters {
        kp: 0.0,
        ki: 3.0,
        lambda: 0.7,
        ..Parameters::default()
    };
    let l = |w: f64| controller_response(&integral, w);
    for w in [0.1, 10.0, 1e3] {
        assert!(phase_slope(&l, w, f64::INFINITY).abs() < 1e-9);
    }
    // With the first-order velocity plant k/(s + p): φ = −απ/2 − atan(ω/p), so
    // dφ/d ln ω = −(ω/p)/(1 + (ω/p)²).
    let p = RobotParameters::default();
    let plant = LinearPlant::new(&p);
    let pole = -p.a1();
    let l = |w: f64| controller_response(&integral, w) * plant.response(Loop::Velocity, w);
    for w in [0.1 * pole, pole, 7.0 * pole] {
        let x = w / pole;
        let want = -x / (1.0 + x * x);
        assert!(
            (phase_slope(&l, w, f64::INFINITY) - want).abs() < 1e-8,
            "ω {w}"
        );
    }
    // The sampled GL operator ((1 − e^{−jθ})/Ts)^α: 1 − e^{−jθ} = 2j sin(θ/2) e^{−jθ/2}, phase
    // α(π/2 − θ/2) with θ = ω Ts, so dφ/d ln ω = −α ω Ts/2. Checked on the operator's defining
    // series Ts^−α Σ_j w_j e^{−jθj} (GL weights w_j = (−1)^j binom(α, j), from the core),
    // α = 1.5 so that the weights decay like j^−2.5 and 2·10⁵ terms leave < 1e-7.
    let (alpha, ts) = (1.5, 1e-3);
    let weights = fopid_fmu::core::gl_weights(alpha, 200_000);
    let series = |w: f64| {
        let theta = w * ts;
        let sum: C64 = weights
            .iter()
            .enumerate()
            .map(|(j, wj)| C64::from_polar(*wj, -theta * j as f64))
            .sum();
        sum * ts.powf(-alpha)
    };
    for w in [100.0, 1000.0, 3000.0] {
        let closed = gl_operator(alpha, w * ts, ts);
        assert!((series(w) - closed).norm() < 1e-6 * closed.norm(), "ω {w}");
        let phase = alpha * (std::f64::consts::FRAC_PI_2 - 0.5 * w * ts);
        assert!((closed.arg() - phase).abs() < 1e-12);
        let slope = phase_slope(&series, w, std::f64::consts::PI / ts);
        assert!(
            (slope + alpha * w * ts / 2.0).abs() < 1e-5,
            "ω {w}: {slope}"
        );
    }
}

#[test]
fn fast_gl_is_analysed_as_full_memory_gl_and_oustaloup_by_its_own_response() {
    // Method 4 is full-memory GL within fast_tolerance: the same response, with a note.
    let p = RobotParameters::default();
    let plant = LinearPlant::new(&p);
    let c = Parameters {
        kp: 20.0,
        ki: 50.0,
        lambda: 0.8,
        kd: 0.3,
        mu: 0.6,
        derivative_filter: 0.01,
        ..Parameters::default()
    };
    let fast = Parameters {
        method: Method::FastGrunwaldLetnikov,
        ..c.clone()
    };
    let (a, b) = (
        SampledLoop::new(&plant, Loop::Velocity, &c),
        SampledLoop::new(&plant, Loop::Velocity, &fast),
    );
    for w in [0.01, 1.0, 100.0, 3000.0] {
        assert_eq!(a.response(w), b.response(w));
    }
    assert!(
        sampled_margins(&plant, Loop::Velocity, &fast)
            .approximation
            .is_some()
    );
    // Oustaloup (method 2) inside its band [1e-3, 1e3] rad/s is close to the GL response well
    // below the Nyquist limit (both approximate s^α there).
    let oustaloup = Parameters {
        method: Method::Oustaloup,
        ..c.clone()
    };
    let o = SampledLoop::new(&plant, Loop::Velocity, &oustaloup);
    for w in [0.1, 1.0, 10.0] {
        assert!(
            rel(o.response(w).norm(), a.response(w).norm()) < 0.05,
            "ω {w}"
        );
    }
}
