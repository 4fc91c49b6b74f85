//! The wheel–ground model: the motor states of eq. 11 and the traction solve.
//!
//! Each wheel i ∈ {r, l} is a 1-DOF state φ̇_i obeying eq. 11, I_w φ̈_i + c φ̇_i = k u_i − r D_i,
//! integrated over a step by the trapezoidal rule (Crank–Nicolson, A-stable, second order):
//!
//! ```text
//! φ̇_i' = a_i − β D_i,   a_i = (φ̇_i (I_w/dt − c/2) + k u_i) / (I_w/dt + c/2),
//!                        β   = r / (I_w/dt + c/2).
//! ```
//!
//! The chassis (mass M, yaw inertia I_v, eq. 9–10) is integrated by rapier, which adds
//! dt·F/M and dt·τ/I_v to the velocities for forces held over the step. With the traction
//! forces D_i along the predicted end-of-step heading t' and applied at the wheel contact
//! points ∓l·n (n the current lateral unit vector; see [`crate::World`]), the end-of-step
//! velocities are v_f' = v_f + dt (D_r + D_l)/M along t' and ω' = ω + dt l cos δ (D_r − D_l)/I_v,
//! δ = θ' − θ the heading change over the step.
//!
//! **No-slip solve.** Both rim speeds equal the contact-point speeds at the end of the step,
//! r φ̇_r' = v_f' + l ω' and r φ̇_l' = v_f' − l ω'. With m = dt/M, j = dt l² cos δ / I_v,
//! b = r β this is the symmetric 2×2 system
//!
//! ```text
//! | b+m+j  m−j  | |D_r|   | r a_r − v_f − l ω |
//! | m−j    b+m+j| |D_l| = | r a_l − v_f + l ω |,   det = (b + 2m)(b + 2j) > 0.
//! ```
//!
//! Summing and subtracting the rows, and eliminating D with eq. 9–10, gives exactly the
//! trapezoidal rule applied to eq. 14, v' − v = dt [a1 (v + v')/2 + b1 (u_r + u_l)] and the same
//! for ω with a2, b2 (up to cos δ = 1 − O(ω² dt²)): with grip, the world follows the paper's
//! linear model to O(dt²).
//!
//! **Friction.** |D_i| ≤ μ N, N = M g / 2. A wheel whose no-slip force exceeds it slides: its
//! force is fixed at ±μN (the sign of the force it needed) and the other wheel's equation is
//! re-solved with it (a small active-set loop). The lateral force cancels the sideways velocity
//! in the predicted end-of-step frame, L_r + L_l = −M (V·n')/dt, split evenly, each capped by
//! what the friction circle leaves, √((μN)² − D_i²).
use crate::RobotParameters;

/// The trapezoidal coefficients of one step of eq. 11: φ̇_i' = a_i − β D_i.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct WheelStep {
    /// a_r, a_l, rad/s.
    pub a: [f64; 2],
    /// β, rad/s per N.
    pub beta: f64,
}

impl WheelStep {
    /// Coefficients for a step of `dt` from wheel speeds `phidot` with inputs `u` ([right, left]).
    pub fn new(p: &RobotParameters, dt: f64, phidot: [f64; 2], u: [f64; 2]) -> Self {
        let den = p.inertia_w / dt + 0.5 * p.c;
        let num = p.inertia_w / dt - 0.5 * p.c;
        WheelStep {
            a: [
                (phidot[0] * num + p.k * u[0]) / den,
                (phidot[1] * num + p.k * u[1]) / den,
            ],
            beta: p.r / den,
        }
    }

    /// The wheel speeds at the end of the step under traction forces `d`.
    pub fn end_speeds(&self, d: [f64; 2]) -> [f64; 2] {
        [self.a[0] - self.beta * d[0], self.a[1] - self.beta * d[1]]
    }
}

/// The chassis state a traction solve starts from, in the predicted end-of-step frame.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ChassisState {
    /// Chassis velocity along the predicted heading t', m/s.
    pub v_forward: f64,
    /// Chassis velocity along the predicted lateral axis n', m/s.
    pub v_lateral: f64,
    /// Yaw rate ω, rad/s.
    pub omega: f64,
    /// cos δ, δ the predicted heading change over the step.
    pub cos_delta: f64,
}

/// The ground forces of one step.
#[derive(Debug, Clone, Copy, PartialEq, Default, serde::Serialize, serde::Deserialize)]
pub struct Traction {
    /// Longitudinal forces D_r, D_l along t', N (on the chassis; −r D_i on the wheel).
    pub d: [f64; 2],
    /// Lateral forces L_r, L_l along n', N.
    pub lateral: [f64; 2],
    /// Whether each wheel's longitudinal force hit the friction limit (the wheel slides).
    pub sliding: [bool; 2],
}

/// Solve the no-slip conditions for D_r, D_l, cap by friction, then the lateral forces.
/// `d_max` is the friction limit μN of one wheel's ground force, N.
pub(crate) fn solve_traction(
    p: &RobotParameters,
    d_max: f64,
    dt: f64,
    wheel: &WheelStep,
    s: &ChassisState,
) -> Traction {
    let b = p.r * wheel.beta;
    let m = dt / p.mass;
    let j = dt * p.l * p.l * s.cos_delta / p.inertia_v;
    let diag = b + m + j;
    let off = m - j;
    let rhs = [
        p.r * wheel.a[0] - s.v_forward - p.l * s.omega,
        p.r * wheel.a[1] - s.v_forward + p.l * s.omega,
    ];
    let mut d;
    let mut sliding = [false; 2];
    // Unconstrained solve via the sum and difference modes.
    let sum = (rhs[0] + rhs[1]) / (b + 2.0 * m);
    let diff = (rhs[0] - rhs[1]) / (b + 2.0 * j);
    d = [0.5 * (sum + diff), 0.5 * (sum - diff)];
    // Active set: fix the worst violator at the limit, re-solve the other, repeat.
    for _ in 0..2 {
        let excess = [d[0].abs() - d_max, d[1].abs() - d_max];
        let worst = if excess[0] >= excess[1] { 0 } else { 1 };
        let other = 1 - worst;
        if excess[worst] <= 0.0 || sliding[worst] {
            break;
        }
        sliding[worst] = true;
        d[worst] = d_max.copysign(d[worst]);
        if !sliding[other] {
            d[other] = (rhs[other] - off * d[worst]) / diag;
            if d[other].abs() > d_max {
                sliding[other] = true;
                d[other] = d_max.copysign(d[other]);
            }
        }
    }
    let lateral_total = -p.mass * s.v_lateral / dt;
    let mut lateral = [0.5 * lateral_total; 2];
    for i in 0..2 {
        let room = (d_max * d_max - d[i] * d[i]).max(0.0).sqrt();
        lateral[i] = lateral[i].clamp(-room, room);
    }
    Traction {
        d,
        lateral,
        sliding,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::WorldDescription;

    /// μN of the default world.
    fn d_max() -> f64 {
        WorldDescription::default().max_wheel_force()
    }

    fn chassis(v: f64, omega: f64) -> ChassisState {
        ChassisState {
            v_forward: v,
            v_lateral: 0.0,
            omega,
            cos_delta: 1.0,
        }
    }

    /// The solve satisfies both no-slip conditions it was built from (checked by substituting
    /// back into the chassis and wheel updates, not through the solve's own algebra).
    #[test]
    fn no_slip_conditions_hold_after_the_solve() {
        let p = RobotParameters::default();
        let dt = 1e-3;
        let (v, w) = (0.3, -0.7);
        let phidot = [(v + p.l * w) / p.r, (v - p.l * w) / p.r];
        let wheel = WheelStep::new(&p, dt, phidot, [2.0, 0.5]);
        let t = solve_traction(&p, d_max(), dt, &wheel, &chassis(v, w));
        assert_eq!(t.sliding, [false, false]);
        let v1 = v + dt * (t.d[0] + t.d[1]) / p.mass;
        let w1 = w + dt * p.l * (t.d[0] - t.d[1]) / p.inertia_v;
        let ph = wheel.end_speeds(t.d);
        assert!((p.r * ph[0] - (v1 + p.l * w1)).abs() < 1e-13);
        assert!((p.r * ph[1] - (v1 - p.l * w1)).abs() < 1e-13);
    }

    /// One step of the coupled solve is the trapezoidal rule of the paper's eq. 14
    /// (v' − v = dt [a1 (v+v')/2 + b1 (u_r+u_l)], same for ω with a2, b2).
    #[test]
    fn coupled_step_is_the_trapezoidal_rule_of_eq_14() {
        let p = RobotParameters::default();
        let dt = 1e-2;
        let (v, w) = (0.2, 0.4);
        let u = [1.3, -0.4];
        let phidot = [(v + p.l * w) / p.r, (v - p.l * w) / p.r];
        let wheel = WheelStep::new(&p, dt, phidot, u);
        let t = solve_traction(&p, d_max(), dt, &wheel, &chassis(v, w));
        let v1 = v + dt * (t.d[0] + t.d[1]) / p.mass;
        let w1 = w + dt * p.l * (t.d[0] - t.d[1]) / p.inertia_v;
        let v_trap = (v * (1.0 + 0.5 * dt * p.a1()) + dt * p.b1() * (u[0] + u[1]))
            / (1.0 - 0.5 * dt * p.a1());
        let w_trap = (w * (1.0 + 0.5 * dt * p.a2()) + dt * p.b2() * (u[0] - u[1]))
            / (1.0 - 0.5 * dt * p.a2());
        assert!((v1 - v_trap).abs() < 1e-14, "{v1} vs {v_trap}");
        assert!((w1 - w_trap).abs() < 1e-14, "{w1} vs {w_trap}");
    }

    /// With μ = 0 nothing is transmitted: the wheels spin freely (eq. 11 with D = 0), whose
    /// trapezoidal steady state is exactly k u / c.
    #[test]
    fn lifted_wheels_transmit_nothing() {
        let p = RobotParameters::default();
        let wheel = WheelStep::new(&p, 1e-3, [0.0, 0.0], [1.0, -1.0]);
        let t = solve_traction(&p, 0.0, 1e-3, &wheel, &chassis(0.0, 0.0));
        assert_eq!(t.d, [0.0, 0.0]);
        assert_eq!(t.sliding, [true, true]);
        let steady = WheelStep::new(&p, 1e-3, [p.k / p.c, 0.0], [1.0, 0.0]);
        assert!((steady.a[0] - p.k / p.c).abs() < 1e-12);
    }

    /// A wheel needing more than μN slides at exactly μN; the other keeps its no-slip
    /// condition.
    #[test]
    fn friction_limit_caps_one_wheel_and_resolves_the_other() {
        let p = RobotParameters::default();
        let dt = 1e-3;
        // Right wheel spinning fast on a robot at rest, left wheel at rest.
        let wheel = WheelStep::new(&p, dt, [200.0, 0.0], [0.0, 0.0]);
        let t = solve_traction(&p, d_max(), dt, &wheel, &chassis(0.0, 0.0));
        assert_eq!(t.sliding, [true, false]);
        assert_eq!(t.d[0], d_max());
        let v1 = dt * (t.d[0] + t.d[1]) / p.mass;
        let w1 = dt * p.l * (t.d[0] - t.d[1]) / p.inertia_v;
        let ph = wheel.end_speeds(t.d);
        assert!((p.r * ph[1] - (v1 - p.l * w1)).abs() < 1e-13);
    }

    /// The lateral force removes the sideways velocity, within the friction circle.
    #[test]
    fn lateral_force_cancels_sideways_velocity_within_the_friction_circle() {
        let p = RobotParameters::default();
        let dt = 1e-3;
        let wheel = WheelStep::new(&p, dt, [0.0, 0.0], [0.0, 0.0]);
        let mut s = chassis(0.0, 0.0);
        s.v_lateral = 1e-3;
        let t = solve_traction(&p, d_max(), dt, &wheel, &s);
        let sum = t.lateral[0] + t.lateral[1];
        assert!((s.v_lateral + dt * sum / p.mass).abs() < 1e-15);
        s.v_lateral = 1.0; // needs 24 kN: capped at μN per wheel
        let t = solve_traction(&p, d_max(), dt, &wheel, &s);
        assert!((t.lateral[0] + d_max()).abs() < 1e-9);
    }
}
