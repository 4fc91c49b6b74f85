//! The paper's robot model against analytic solutions and an independent integrator.
use fopid_robot::plant::{
    InitialState, PaperRobot, Plant, PlantError, PlantOutputs, RobotParameters,
};

fn robot(initial: InitialState) -> PaperRobot {
    PaperRobot::new(RobotParameters::default(), initial).expect("paper parameters are valid")
}

/// Step the robot `n` times with inputs (u_v, u_φ) through eq. 16–17.
fn run(robot: &mut PaperRobot, u_v: f64, u_phi: f64, h: f64, n: usize) {
    for _ in 0..n {
        robot.advance(u_v + u_phi, u_v - u_phi, h).unwrap();
    }
}

#[test]
fn coefficients_match_the_papers_numbers() {
    let p = RobotParameters::default();
    // Hand evaluation of eq. 14's formulas with §7's numbers:
    // Mr² + 2Iw = 24·0.057² + 0.0396 = 0.117576; Iv r² + 2Iw l² = 0.0015374 + 0.0051322.
    assert!((p.a1() - (-2.693)).abs() < 1e-3, "a1 = {}", p.a1());
    assert!((p.a2() - (-6.153)).abs() < 1e-3, "a2 = {}", p.a2());
    assert!((p.b1() - 0.824).abs() < 1e-3, "b1 = {}", p.b1());
    assert!((p.b2().abs() - 5.230).abs() < 1e-3, "b2 = {}", p.b2());
    // Physical law: at steady state the wheel torque k·u balances the viscous friction
    // c·v/r of each wheel, so v∞ = k r u / c, whatever the inertias.
    let v_inf = -2.0 * p.b1() / p.a1();
    assert!((v_inf - p.k * p.r / p.c).abs() < 1e-12);
}

#[test]
fn right_wheel_pushing_harder_turns_counter_clockwise() {
    // eq. 9: Iv φ̈ = (D_r − D_l) l, so u_r > u_l must give φ̈ > 0 (the sign of b2).
    let mut r = robot(InitialState::default());
    r.advance(1.0, 0.5, 1e-3).unwrap();
    let o = r.outputs();
    assert!(o.omega > 0.0 && o.theta > 0.0, "{o:?}");
    run(&mut r, 0.75, 0.25, 1e-3, 2000);
    let o = r.outputs();
    assert!(
        o.y > 0.0,
        "turning left while driving forward must give y > 0: {o:?}"
    );
}

/// The step response from rest of ẏ = a y + 2 b u (eq. 8, 9 with a constant input u): y(t) =
/// y∞ (1 − e^{a t}) and ∫y = y∞ (t + (1 − e^{a t})/a), y∞ = −2 b u / a.
fn step_response(a: f64, b: f64, u: f64, t: f64) -> (f64, f64) {
    let y_inf = -2.0 * b * u / a;
    let rise = 1.0 - (a * t).exp();
    (y_inf * rise, y_inf * (t + rise / a))
}

/// Steps the robot from rest with (u_v, u_φ) for 10 s at h = 1 ms, calling `check(t, outputs)`
/// after every step.
fn from_rest_for_10_s(u_v: f64, u_phi: f64, mut check: impl FnMut(f64, PlantOutputs)) {
    let h = 1e-3;
    let mut r = robot(InitialState::default());
    for n in 1..=10_000 {
        run(&mut r, u_v, u_phi, h, 1);
        check(n as f64 * h, r.outputs());
    }
}

#[test]
fn velocity_is_the_first_order_step_response() {
    let p = RobotParameters::default();
    from_rest_for_10_s(0.8, 0.0, |t, o| {
        // Straight line along +x: x(t) = ∫ v, a transient the mean-velocity arc would get
        // wrong by O(h²) per step.
        let (v, x) = step_response(p.a1(), p.b1(), 0.8, t);
        assert!((o.v - v).abs() < 1e-12, "t = {t}: v = {} vs {v}", o.v);
        assert!((o.x - x).abs() < 1e-10, "t = {t}: x = {} vs {x}", o.x);
        assert_eq!(o.y, 0.0);
        assert_eq!(o.theta, 0.0);
    });
}

#[test]
fn azimuth_is_the_analytic_solution_for_constant_u_phi() {
    let p = RobotParameters::default();
    from_rest_for_10_s(0.0, 0.05, |t, o| {
        // φ̈ = a2 φ̇ + 2 b2 u_φ from rest: φ̇ = ω∞ (1 − e^{a2 t}), φ = ω∞ (t + (1 − e^{a2 t})/a2).
        let (w, phi) = step_response(p.a2(), p.b2(), 0.05, t);
        assert!(
            (o.omega - w).abs() < 1e-12,
            "t = {t}: ω = {} vs {w}",
            o.omega
        );
        assert!(
            (o.theta - phi).abs() < 1e-11,
            "t = {t}: φ = {} vs {phi}",
            o.theta
        );
        // Turning on the spot (u_v = 0): v stays 0, the robot does not move.
        assert_eq!((o.v, o.x, o.y), (0.0, 0.0, 0.0));
    });
}

#[test]
fn steady_state_motion_is_an_exact_circle_for_60_s() {
    let p = RobotParameters::default();
    let (v, w) = (0.25, -2.0 * std::f64::consts::PI / 60.0); // the circular scenario's
    let u_v = -p.a1() * v / (2.0 * p.b1());
    let u_phi = -p.a2() * w / (2.0 * p.b2());
    let mut r = robot(InitialState {
        v,
        omega: w,
        ..InitialState::default()
    });
    let radius = v / w;
    let h = 1e-3;
    let mut worst: f64 = 0.0;
    for n in 1..=60_000 {
        run(&mut r, u_v, u_phi, h, 1);
        if n % 100 == 0 {
            let t = n as f64 * h;
            let o = r.outputs();
            let (xa, ya) = (radius * (w * t).sin(), radius * (1.0 - (w * t).cos()));
            worst = worst.max(((o.x - xa).powi(2) + (o.y - ya).powi(2)).sqrt());
        }
    }
    assert!(
        worst <= 1e-9,
        "largest distance from the analytic circle: {worst:e} m"
    );
    // After one full period the robot is back at the start.
    let o = r.outputs();
    assert!(o.x.hypot(o.y) <= 1e-9, "{o:?}");
}

/// Right-hand side of the full model (eq. 14 + eq. 5), state [v, φ, φ̇, x, y].
fn rhs(p: &RobotParameters, s: [f64; 5], u_r: f64, u_l: f64) -> [f64; 5] {
    [
        p.a1() * s[0] + p.b1() * (u_r + u_l),
        s[2],
        p.a2() * s[2] + p.b2() * (u_r - u_l),
        s[0] * s[1].cos(),
        s[0] * s[1].sin(),
    ]
}

#[test]
fn coupled_transient_matches_a_fine_runge_kutta_solution() {
    // Both v and φ change inside every step: compare with classic RK4 at a 100× finer step
    // (its global error ~ h⁴ is far below the tolerance).
    let p = RobotParameters::default();
    let inputs = |t: f64| -> (f64, f64) {
        // Piecewise-constant inputs changing every 0.25 s (what a sampled controller does).
        let k = (t / 0.25 + 1e-9).floor();
        (0.6 + 0.3 * (0.7 * k).sin(), 0.6 - 0.4 * (1.3 * k).cos())
    };
    let h = 0.01;
    let mut r = robot(InitialState::default());
    let mut s = [0.0; 5];
    let sub = 100;
    let hr = h / sub as f64;
    for n in 0..500 {
        let (u_r, u_l) = inputs(n as f64 * h);
        r.advance(u_r, u_l, h).unwrap();
        for _ in 0..sub {
            let add = |s: [f64; 5], k: [f64; 5], c: f64| std::array::from_fn(|i| s[i] + c * k[i]);
            let k1 = rhs(&p, s, u_r, u_l);
            let k2 = rhs(&p, add(s, k1, hr / 2.0), u_r, u_l);
            let k3 = rhs(&p, add(s, k2, hr / 2.0), u_r, u_l);
            let k4 = rhs(&p, add(s, k3, hr), u_r, u_l);
            s = std::array::from_fn(|i| {
                s[i] + hr / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
    }
    let o = r.outputs();
    let got = [o.v, o.theta, o.omega, o.x, o.y];
    for i in 0..5 {
        assert!(
            (got[i] - s[i]).abs() < 1e-9,
            "state {i}: {} vs RK4 {}",
            got[i],
            s[i]
        );
    }
    assert!(
        o.y.abs() > 0.1 && o.x.abs() > 0.5,
        "the test must exercise turning: {o:?}"
    );
}

#[test]
fn zoh_is_exact_whatever_the_step() {
    // Constant inputs: 1000 steps of 1 ms and 20 steps of 50 ms reach the same state.
    let mut fine = robot(InitialState::default());
    let mut coarse = robot(InitialState::default());
    run(&mut fine, 0.4, 0.02, 1e-3, 1000);
    run(&mut coarse, 0.4, 0.02, 0.05, 20);
    let (a, b) = (fine.outputs(), coarse.outputs());
    for (x, y) in [
        (a.v, b.v),
        (a.theta, b.theta),
        (a.omega, b.omega),
        (a.x, b.x),
        (a.y, b.y),
    ] {
        assert!((x - y).abs() < 1e-12, "{a:?} vs {b:?}");
    }
}

#[test]
fn bad_input_is_a_clear_error() {
    let mut r = robot(InitialState::default());
    let e = r.advance(f64::NAN, 0.0, 1e-3).unwrap_err();
    assert!(e.to_string().contains("u_r"), "{e}");
    let e = r.advance(0.0, f64::INFINITY, 1e-3).unwrap_err();
    assert!(e.to_string().contains("u_l"), "{e}");
    for h in [0.0, -1e-3, f64::NAN, f64::INFINITY] {
        let e = r.advance(0.0, 0.0, h).unwrap_err();
        assert!(matches!(e, PlantError::Step(_)), "{e}");
        assert!(e.to_string().contains("plant step h ="), "{e}");
    }
    assert_eq!(
        r.outputs(),
        Default::default(),
        "failed calls must not move the robot"
    );
    let bad = RobotParameters {
        r: -0.057,
        ..RobotParameters::default()
    };
    let e = PaperRobot::new(bad, InitialState::default()).unwrap_err();
    assert!(e.to_string().contains("r = -0.057"), "{e}");
    let e = PaperRobot::new(
        RobotParameters::default(),
        InitialState {
            theta: f64::NAN,
            ..InitialState::default()
        },
    )
    .unwrap_err();
    assert!(e.to_string().contains("theta"), "{e}");
}
