//! Open-loop motion and the nonholonomic (no side-slip) residual, against the analytic solution
//! of the paper's eq. 11 and eq. 14.
use rapier_world::{Obstacle, RobotParameters, World, WorldDescription};

const DT: f64 = 1e-3;

fn world_with(robot: RobotParameters) -> World {
    World::new(&WorldDescription {
        robot,
        ..WorldDescription::default()
    })
    .unwrap()
}

/// Eq. 14's first-order response from rest to a constant input u (ẏ = a y + 2 b u): the final
/// value y∞ = −2 b u / a, y(t) = y∞ (1 − e^{a t}) and ∫y = y∞ (t − (1 − e^{a t}) / (−a)).
struct FirstOrder {
    a: f64,
    inf: f64,
}

impl FirstOrder {
    fn new(a: f64, b: f64, u: f64) -> Self {
        FirstOrder {
            a,
            inf: -2.0 * b * u / a,
        }
    }

    /// [`FirstOrder::new`], after checking its final value −2 b u / a against `closed_form`
    /// (the paper's expression of it in the robot's constants).
    fn with_final_value(a: f64, b: f64, u: f64, closed_form: f64) -> Self {
        let response = Self::new(a, b, u);
        assert!(
            (response.inf - closed_form).abs() < 1e-12,
            "y∞ = {} vs {closed_form}",
            response.inf
        );
        response
    }

    fn value(&self, t: f64) -> f64 {
        self.inf * (1.0 - (self.a * t).exp())
    }

    fn integral(&self, t: f64) -> f64 {
        self.inf * (t - (1.0 - (self.a * t).exp()) / (-self.a))
    }
}

/// Lifted robot (μ = 0): each wheel is I_w φ̈ + c φ̇ = k u alone, so
/// φ̇(t) = (k u / c)(1 − exp(−t c / I_w)): free-running speed k u / c, time constant I_w / c.
#[test]
fn lifted_wheels_run_at_k_u_over_c_with_time_constant_iw_over_c() {
    let p = RobotParameters::default();
    let mut w = World::new(&WorldDescription {
        mu: 0.0,
        ..WorldDescription::default()
    })
    .unwrap();
    let (u_r, u_l) = (1.5, -0.75);
    let tau = p.inertia_w / p.c;
    let mut worst = 0.0_f64;
    let mut crossing = None;
    let n = 2000; // 2 s = 16 τ
    for i in 1..=n {
        let before = w.wheel_speeds()[0];
        w.step(u_r, u_l, DT).unwrap();
        let t = i as f64 * DT;
        for (speed, u) in w.wheel_speeds().into_iter().zip([u_r, u_l]) {
            let exact = p.k * u / p.c * (1.0 - (-t / tau).exp());
            worst = worst.max((speed - exact).abs() / (p.k * u / p.c).abs());
        }
        let target = (1.0 - (-1.0_f64).exp()) * p.k * u_r / p.c;
        let after = w.wheel_speeds()[0];
        if crossing.is_none() && after >= target {
            // linear interpolation of the 63.2 % crossing time
            crossing = Some(t - DT * (after - target) / (after - before));
        }
    }
    let speeds = w.wheel_speeds();
    assert!(
        (speeds[0] / (p.k * u_r / p.c) - 1.0).abs() < 1e-3,
        "{speeds:?}"
    );
    assert!(
        (speeds[1] / (p.k * u_l / p.c) - 1.0).abs() < 1e-3,
        "{speeds:?}"
    );
    assert!(
        worst < 1e-5,
        "largest relative deviation from the exponential: {worst}"
    );
    let crossing = crossing.unwrap();
    assert!(
        (crossing / tau - 1.0).abs() < 0.01,
        "τ = {crossing} vs {tau}"
    );
    eprintln!(
        "lifted: φ̇ = {:.6} (k u/c = {:.6}), τ = {crossing:.6} s (I_w/c = {tau:.6}), max rel. dev. {worst:.2e}",
        speeds[0],
        p.k * u_r / p.c
    );
    // No traction: the chassis has not moved.
    let pose = w.pose();
    assert!(pose.x.abs() < 1e-12 && pose.y.abs() < 1e-12 && pose.theta.abs() < 1e-12);
}

/// Straight run u_r = u_l = u: v(t) = v∞ (1 − e^{a1 t}) with v∞ = −2 b1 u / a1 = k r u / c
/// (eq. 14), x(t) = v∞ (t − (1 − e^{a1 t}) / (−a1)) (eq. 5 with θ = 0).
#[test]
fn straight_run_follows_eq_14_speed_time_constant_and_distance() {
    let p = RobotParameters::default();
    let mut w = world_with(p);
    let u = 1.2;
    let speed = FirstOrder::with_final_value(p.a1(), p.b1(), u, p.k * p.r * u / p.c);
    let v_inf = speed.inf;
    let mut worst = 0.0_f64;
    let mut crossing = None;
    let n = 4000;
    for i in 1..=n {
        let before = w.forward_speed();
        w.step(u, u, DT).unwrap();
        let t = i as f64 * DT;
        let v = w.forward_speed();
        let exact = speed.value(t);
        worst = worst.max((v - exact).abs() / v_inf);
        let target = (1.0 - (-1.0_f64).exp()) * v_inf;
        if crossing.is_none() && v >= target {
            crossing = Some(t - DT * (v - target) / (v - before));
        }
        // the wheels roll without slipping
        let [pr, pl] = w.wheel_speeds();
        assert!((p.r * pr - v).abs() < 1e-9 && (p.r * pl - v).abs() < 1e-9);
    }
    assert!(worst < 1e-5, "largest deviation from eq. 14: {worst} of v∞");
    let tau = -1.0 / p.a1();
    let crossing = crossing.unwrap();
    assert!(
        (crossing / tau - 1.0).abs() < 0.01,
        "τ = {crossing} vs {tau}"
    );
    eprintln!(
        "straight: τ = {crossing:.6} s (−1/a1 = {tau:.6}), max |v − v_exact| = {worst:.2e} v∞"
    );
    let t = n as f64 * DT;
    let x_exact = speed.integral(t);
    let pose = w.pose();
    assert!(
        (pose.x - x_exact).abs() < 1e-3,
        "x = {} vs {x_exact}",
        pose.x
    );
    assert!(pose.y.abs() < 1e-12 && pose.theta.abs() < 1e-12);
    // Steady wheel speed k u / c (the free-running speed: no traction needed at steady state).
    let [pr, _] = w.wheel_speeds();
    assert!((pr / (p.k * u / p.c) - 1.0).abs() < 0.01);
}

/// Opposite inputs u_r = −u_l = u: spin in place with ω(t) = ω∞ (1 − e^{a2 t}),
/// ω∞ = −2 b2 u / a2 = k r u / (c l) (eq. 14 row 3, with b2 > 0: counter-clockwise).
#[test]
fn opposite_inputs_spin_in_place_at_the_paper_rate() {
    let p = RobotParameters::default();
    let mut w = world_with(p);
    let u = 0.8;
    let rate = FirstOrder::with_final_value(p.a2(), p.b2(), u, p.k * p.r * u / (p.c * p.l));
    let omega_inf = rate.inf;
    let mut worst = 0.0_f64;
    let mut theta_exact_worst = 0.0_f64;
    for i in 1..=2000 {
        w.step(u, -u, DT).unwrap();
        let t = i as f64 * DT;
        let exact = rate.value(t);
        worst = worst.max((w.omega() - exact).abs() / omega_inf);
        let theta_exact = rate.integral(t);
        theta_exact_worst = theta_exact_worst.max((w.pose().theta - theta_exact).abs());
    }
    assert!(worst < 1e-5, "largest deviation from eq. 14: {worst} of ω∞");
    eprintln!(
        "spin: ω(2 s) = {:.6} (ω∞ = {omega_inf:.6}), max |ω − ω_exact| = {worst:.2e} ω∞, max heading error {theta_exact_worst:.2e} rad",
        w.omega()
    );
    assert!(
        theta_exact_worst < 1e-3,
        "heading error {theta_exact_worst} rad"
    );
    assert!((w.omega() / omega_inf - 1.0).abs() < 0.01);
    let pose = w.pose();
    assert!(pose.x.hypot(pose.y) < 1e-9, "the centre drifted: {pose:?}");
}

/// Stall against a wall: the chassis is held, so eq. 11 at steady state gives a ground
/// force per wheel D = (k u − c φ̇)/r, which rapier's contact solver must balance:
/// contact force = 2 (k u − c φ̇)/r ≈ 2 k u / r (φ̇ ≈ 0 at stall).
#[test]
fn stall_force_against_a_wall_is_two_k_u_over_r() {
    let p = RobotParameters::default();
    let radius = match WorldDescription::default().chassis {
        rapier_world::Chassis::Disc { radius } => radius,
        _ => unreachable!(),
    };
    let mut w = World::new(&WorldDescription {
        robot: p,
        obstacles: vec![
            Obstacle::rectangle([radius + 0.03 + 0.1, 0.0], [0.1, 2.0], 0.0).named("wall"),
        ],
        ..WorldDescription::default()
    })
    .unwrap();
    let u = 1.0;
    assert!(p.k * u / p.r < w.max_wheel_force(), "the test needs grip");
    let mut force_sum = 0.0;
    let mut phidot_sum = 0.0;
    let mut samples = 0;
    for i in 0..3000 {
        w.step(u, u, DT).unwrap();
        if i >= 2500 {
            force_sum += w.contact_force();
            phidot_sum += 0.5 * (w.wheel_speeds()[0] + w.wheel_speeds()[1]);
            samples += 1;
        }
    }
    let force = force_sum / samples as f64;
    let phidot = phidot_sum / samples as f64;
    let law = 2.0 * (p.k * u - p.c * phidot) / p.r;
    let stall = 2.0 * p.k * u / p.r;
    eprintln!(
        "stall: contact force {force:.4} N, 2(ku − cφ̇)/r = {law:.4} N (φ̇ = {phidot:.5} rad/s), 2ku/r = {stall:.4} N"
    );
    assert!(
        (force / law - 1.0).abs() < 0.01,
        "{force} N vs 2(ku − cφ̇)/r = {law} N"
    );
    assert!(
        (force / stall - 1.0).abs() < 0.01,
        "{force} N vs 2ku/r = {stall} N"
    );
    assert!(
        w.forward_speed().abs() < 1e-3,
        "still moving: {}",
        w.forward_speed()
    );
    assert!(
        w.pose().x < 0.03 + 1e-2,
        "went into the wall: {:?}",
        w.pose()
    );
}

/// Physics test 2: driving an open-loop circle at 1 ms, |ẋ sin θ − ẏ cos θ| ≤ 1e-4 m/s at
/// every step, and the circle matches an independent RK4 integration of eq. 14 + eq. 5.
#[test]
fn open_loop_circle_is_nonholonomic_and_matches_the_paper_model() {
    let p = RobotParameters::default();
    let mut w = world_with(p);
    let (u_v, u_phi) = (1.0, 0.05); // eq. 16–17
    let (u_r, u_l) = (u_v + u_phi, u_v - u_phi);
    // Reference: RK4 on [v, θ, ω, x, y] at dt/10.
    let f = |s: [f64; 5]| {
        [
            p.a1() * s[0] + p.b1() * (u_r + u_l),
            s[2],
            p.a2() * s[2] + p.b2() * (u_r - u_l),
            s[0] * s[1].cos(),
            s[0] * s[1].sin(),
        ]
    };
    let mut s = [0.0; 5];
    let h = DT / 10.0;
    let mut worst_residual = 0.0_f64;
    let mut worst_position = 0.0_f64;
    let seconds = 30;
    for _ in 0..seconds * 1000 {
        w.step(u_r, u_l, DT).unwrap();
        for _ in 0..10 {
            let k1 = f(s);
            let k2 = f(std::array::from_fn(|i| s[i] + 0.5 * h * k1[i]));
            let k3 = f(std::array::from_fn(|i| s[i] + 0.5 * h * k2[i]));
            let k4 = f(std::array::from_fn(|i| s[i] + h * k3[i]));
            s = std::array::from_fn(|i| {
                s[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i])
            });
        }
        let pose = w.pose();
        let [xd, yd] = w.velocity();
        let residual = (xd * pose.theta.sin() - yd * pose.theta.cos()).abs();
        worst_residual = worst_residual.max(residual);
        worst_position = worst_position.max((pose.x - s[3]).hypot(pose.y - s[4]));
    }
    assert!(
        worst_residual <= 1e-4,
        "nonholonomic residual {worst_residual} m/s"
    );
    assert!(
        worst_position < 1e-3,
        "distance to the paper model {worst_position} m"
    );
    // The robot did go round: radius v∞/ω∞ = l u_v / u_φ = 7.2 m, ω∞ ≈ 0.085 rad/s, so
    // ≈ 2.5 rad in 30 s (the reference s[1] is independent of the world).
    assert!(s[1] > 2.4, "{s:?}");
    assert!(
        (w.pose().theta - s[1]).abs() < 1e-4,
        "{:?} vs {s:?}",
        w.pose()
    );
    eprintln!(
        "nonholonomic residual max {worst_residual:.3e} m/s, position vs eq. 14 + 5 max {worst_position:.3e} m"
    );
}

/// The same inputs give bit-identical trajectories.
#[test]
fn deterministic() {
    let run = || {
        let mut w = world_with(RobotParameters::default());
        for i in 0..500 {
            let t = i as f64 * DT;
            w.step(1.0 + t.sin(), 1.0 - t.cos(), DT).unwrap();
        }
        (w.pose(), w.wheel_speeds(), w.velocity())
    };
    assert_eq!(run(), run());
}
