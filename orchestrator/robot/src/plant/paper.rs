//! The paper's robot: the linear dynamics of eq. 14 plus the kinematics of eq. 5.
//!
//! # Model
//! State x = [v, φ, φ̇] (eq. 14; the paper labels the state `[φ, v, θ]`, but its A and B
//! matrices make row 1 the velocity v and rows 2–3 the azimuth φ and its rate), inputs
//! u = [u_r, u_l]:
//!
//! ```text
//!     | a1 0  0 |       | b1  b1 |
//! A = | 0  0  1 |,  B = | 0   0  |,   a1 = −2c/(Mr²+2Iw),   b1 = kr/(Mr²+2Iw),
//!     | 0  0  a2|       | b2 −b2 |    a2 = −2cl²/(Iv r²+2Iw l²), b2 = +krl/(Iv r²+2Iw l²).
//! ```
//!
//! **Sign of b2.** The paper prints b2 = −krl/(Iv r²+2Iw l²). That contradicts its own eq. 9,
//! Iv φ̈ = (D_r − D_l)·l: the right wheel pushing harder must turn the robot counter-clockwise
//! (φ̈ > 0 for u_r > u_l, φ measured counter-clockwise from the x axis as in eq. 5). We take
//! b2 > 0, so φ̈ = a2 φ̇ + b2 (u_r − u_l) = a2 φ̇ + 2 b2 u_φ with eq. 16–17.
//!
//! With the paper's numbers (§7: M = 24 kg, Iv = 0.4732 kg m², Iw = 0.0198 kg m², l = 0.36 m,
//! r = 0.057 m, c = 0.15833 kg m²/s, k = 1.7): a1 ≈ −2.693, a2 ≈ −6.153, b1 ≈ 0.824, b2 ≈ 5.230.
//!
//! # Discretisation
//! The linear part is discretised **exactly** for inputs held over the step (zero-order
//! hold): with the augmented matrix M = [[A, B], [0, 0]] (5×5), exp(M τ) = [[Φ(τ), Γ(τ)],
//! [0, I]] and x(t+τ) = Φ(τ) x(t) + Γ(τ) u for every τ ∈ [0, h]. The matrix exponentials
//! (nalgebra's Padé scaling-and-squaring) are computed once per step size h and cached.
//!
//! # Kinematics (eq. 5)
//! Within a step v(τ) and φ(τ) are not constant (first-order responses), so the exact
//! unicycle arc for a mean v, ω is *not* exact. Instead x(t+h) − x(t) = ∫₀ʰ v(τ) cos φ(τ) dτ
//! (and sin for y) is computed by 5-point Gauss–Legendre quadrature, evaluating v and φ at
//! the interior nodes with the exact ZOH solution Φ(τ_j), Γ(τ_j) (precomputed with h).
//! The integrand is analytic, so the quadrature is spectrally accurate: its error is
//! ≈ 3.9e-13 · h¹¹ · |f⁽¹⁰⁾| with |f⁽¹⁰⁾| ≲ |v| ρ¹⁰ (ρ the largest of |a1|, |a2|, |ω|), i.e.
//! far below 1e-15 m per step at h = 1 ms and still ≈ 1e-13 m for h = 0.1 s, ρ = 10 s⁻¹.
//! The result is exact for constant v, ω (circle) and for the transients alike.
//!
//! # Motor
//! With `[robot.motor]` ([`rapier_world::motor`]) the inputs are the terminal voltages
//! commanded to the two motor drivers. Each step the driver's current limit and supply shape
//! them from the wheel speeds at the step start, φ̇_r,l = (v ± l φ̇)/r, and the shaped
//! voltages are held over the step. Without inductance (L = 0) the motor only changes the
//! constants of eq. 11 (k → G k_t/R, c → c + G² k_t²/R), so eq. 14 keeps its three states and
//! its exact ZOH. With L > 0 the armature currents join the state,
//!
//! ```text
//! x = [v, φ, φ̇, i_r, i_l],   (Mr² + 2Iw) v̇ = −2c v + r G k_t (i_r + i_l),
//! (Iv r² + 2Iw l²) φ̈ = −2c l² φ̇ + r l G k_t (i_r − i_l),
//! L di_r,l/dt = V_r,l − R i_r,l − k_t G (v ± l φ̇)/r,
//! ```
//!
//! still linear, so the electrical pole is exact too: the same ZOH with a 7×7 exponential.
use nalgebra::{Matrix3, Matrix3x2, SMatrix, SVector, Vector2, Vector3};
use serde::{Deserialize, Serialize};

use super::{Plant, PlantError, PlantOutputs, check_inputs_and_step_size};
use rapier_world::{DcMotor, RobotParameters};

/// The matrices A (3×3) and B (3×2) of eq. 14 for the state [v, φ, φ̇].
pub fn state_space(p: &RobotParameters) -> (Matrix3<f64>, Matrix3x2<f64>) {
    let (a1, a2, b1, b2) = (p.a1(), p.a2(), p.b1(), p.b2());
    let a = Matrix3::new(a1, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, a2);
    let b = Matrix3x2::new(b1, b1, 0.0, 0.0, b2, -b2);
    (a, b)
}

/// Initial state of the robot; scenario table `[initial]` (all default to 0: at rest at
/// the origin facing +x).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct InitialState {
    /// x, m.
    pub x: f64,
    /// y, m.
    pub y: f64,
    /// Azimuth θ, rad.
    pub theta: f64,
    /// Linear velocity v, m/s.
    pub v: f64,
    /// Azimuth rate ω, rad/s.
    pub omega: f64,
}

impl InitialState {
    fn validate(&self) -> Result<(), PlantError> {
        for (name, value) in [
            ("x", self.x),
            ("y", self.y),
            ("theta", self.theta),
            ("v", self.v),
            ("omega", self.omega),
        ] {
            if !value.is_finite() {
                return Err(PlantError::Initial { name, value });
            }
        }
        Ok(())
    }
}

/// Gauss–Legendre nodes on [−1, 1] (5 points) and their weights.
const GL_NODES: [f64; 5] = [
    -0.906_179_845_938_664,
    -0.538_469_310_105_683_1,
    0.0,
    0.538_469_310_105_683_1,
    0.906_179_845_938_664,
];
const GL_WEIGHTS: [f64; 5] = [
    0.236_926_885_056_189_1,
    0.478_628_670_499_366_5,
    0.568_888_888_888_888_9,
    0.478_628_670_499_366_5,
    0.236_926_885_056_189_1,
];

/// The exact ZOH transition over one step h and at the quadrature nodes inside it, for a
/// linear state of dimension N whose rows 1–2 are v and φ.
#[derive(Debug, Clone)]
struct Discretisation<const N: usize> {
    h: f64,
    phi: SMatrix<f64, N, N>,
    gamma: SMatrix<f64, N, 2>,
    /// Rows 1–2 (v, φ) of Φ(τ_j) and Γ(τ_j) at the Gauss–Legendre nodes τ_j.
    node_phi: [SMatrix<f64, 2, N>; 5],
    node_gamma: [nalgebra::Matrix2<f64>; 5],
}

impl<const N: usize> Discretisation<N> {
    /// `transition(τ)` = (Φ(τ), Γ(τ)), the blocks of exp([[A, B], [0, 0]] τ).
    fn new(transition: impl Fn(f64) -> (SMatrix<f64, N, N>, SMatrix<f64, N, 2>), h: f64) -> Self {
        let (phi, gamma) = transition(h);
        let mut node_phi = [SMatrix::<f64, 2, N>::zeros(); 5];
        let mut node_gamma = [nalgebra::Matrix2::zeros(); 5];
        for (j, xi) in GL_NODES.iter().enumerate() {
            let (p, g) = transition(0.5 * h * (1.0 + xi));
            node_phi[j] = p.fixed_view::<2, N>(0, 0).into_owned();
            node_gamma[j] = g.fixed_view::<2, 2>(0, 0).into_owned();
        }
        Discretisation {
            h,
            phi,
            gamma,
            node_phi,
            node_gamma,
        }
    }

    /// One step from `s0` with `u` held: the next state and the displacement (dx, dy) of
    /// eq. 5 by the quadrature of the module docs.
    fn advance(&self, s0: &SVector<f64, N>, u: &Vector2<f64>) -> (SVector<f64, N>, f64, f64) {
        let (mut dx, mut dy) = (0.0, 0.0);
        for ((p, g), w) in self.node_phi.iter().zip(&self.node_gamma).zip(GL_WEIGHTS) {
            let vp = p * s0 + g * u;
            let (sin, cos) = vp[1].sin_cos();
            dx += w * vp[0] * cos;
            dy += w * vp[0] * sin;
        }
        let next = self.phi * s0 + self.gamma * u;
        (next, 0.5 * self.h * dx, 0.5 * self.h * dy)
    }
}

/// Defines `$name`, the blocks (Φ, Γ) of exp(M τ) with M = [[A, B], [0, 0]] for `$n` states
/// and 2 inputs: an `$s` × `$s` exponential, `$s` = `$n` + 2.
macro_rules! block_exponential {
    ($(#[$doc:meta])* $name:ident, $n:literal, $s:literal) => {
        $(#[$doc])*
        fn $name(
            a: &SMatrix<f64, $n, $n>,
            b: &SMatrix<f64, $n, 2>,
            tau: f64,
        ) -> (SMatrix<f64, $n, $n>, SMatrix<f64, $n, 2>) {
            let mut m = SMatrix::<f64, $s, $s>::zeros();
            m.fixed_view_mut::<$n, $n>(0, 0).copy_from(&(a * tau));
            m.fixed_view_mut::<$n, 2>(0, $n).copy_from(&(b * tau));
            let e = m.exp();
            (
                e.fixed_view::<$n, $n>(0, 0).into_owned(),
                e.fixed_view::<$n, 2>(0, $n).into_owned(),
            )
        }
    };
}

block_exponential! {
    /// The blocks of exp(M τ) for the 3-state model of eq. 14 (a 5×5 exponential).
    transition3, 3, 5
}
block_exponential! {
    /// The blocks of exp(M τ) for the 5-state model with armature currents (a 7×7 exponential).
    transition5, 5, 7
}

/// The state of eq. 14 extended by the armature currents [v, φ, φ̇, i_r, i_l] of a motor
/// with inductance L > 0 (module docs, *Motor*).
pub fn state_space_with_currents(
    p: &RobotParameters,
    m: &DcMotor,
) -> (SMatrix<f64, 5, 5>, SMatrix<f64, 5, 2>) {
    let mass = p.mass * p.r * p.r + 2.0 * p.inertia_w;
    let yaw = p.inertia_v * p.r * p.r + 2.0 * p.inertia_w * p.l * p.l;
    let g = m.gear_ratio * m.torque_constant;
    let (l_a, r_a) = (m.inductance, m.resistance);
    let mut a = SMatrix::<f64, 5, 5>::zeros();
    a[(0, 0)] = p.a1();
    a[(0, 3)] = p.r * g / mass;
    a[(0, 4)] = p.r * g / mass;
    a[(1, 2)] = 1.0;
    a[(2, 2)] = p.a2();
    a[(2, 3)] = p.r * p.l * g / yaw;
    a[(2, 4)] = -p.r * p.l * g / yaw;
    // L di/dt = V − R i − k_t G (v ± l φ̇)/r, right wheel +, left wheel −.
    for (row, side) in [(3, 1.0), (4, -1.0)] {
        a[(row, 0)] = -g / (p.r * l_a);
        a[(row, 2)] = -side * g * p.l / (p.r * l_a);
        a[(row, row)] = -r_a / l_a;
    }
    let mut b = SMatrix::<f64, 5, 2>::zeros();
    b[(3, 0)] = 1.0 / l_a;
    b[(4, 1)] = 1.0 / l_a;
    (a, b)
}

/// The linear part of the model: eq. 14 (no motor, or a motor with L = 0 folded into k and
/// c), or eq. 14 with the armature currents (a motor with L > 0).
#[derive(Debug, Clone)]
// A plant holds exactly one of these; boxing the larger variant would only add an indirection
// to every step.
#[allow(clippy::large_enum_variant)]
enum Linear {
    /// [v, φ, φ̇].
    Rigid {
        a: Matrix3<f64>,
        b: Matrix3x2<f64>,
        state: Vector3<f64>,
        cache: Option<Discretisation<3>>,
    },
    /// [v, φ, φ̇, i_r, i_l].
    Electric {
        a: SMatrix<f64, 5, 5>,
        b: SMatrix<f64, 5, 2>,
        state: SVector<f64, 5>,
        cache: Option<Discretisation<5>>,
    },
}

/// One step of `h` from `state` with `u` held: the discretisation for h (made from
/// `transition` and cached unless the cache already is for this h), then the state update;
/// returns the displacement (dx, dy) of eq. 5.
fn step<const N: usize>(
    cache: &mut Option<Discretisation<N>>,
    transition: impl Fn(f64) -> (SMatrix<f64, N, N>, SMatrix<f64, N, 2>),
    state: &mut SVector<f64, N>,
    u: &Vector2<f64>,
    h: f64,
) -> (f64, f64) {
    let d = match cache {
        Some(d) if d.h.to_bits() == h.to_bits() => d,
        stale => stale.insert(Discretisation::new(transition, h)),
    };
    let (next, dx, dy) = d.advance(state, u);
    *state = next;
    (dx, dy)
}

/// The paper's robot model (eq. 14 + eq. 5) as a [`Plant`], with an optional DC motor per
/// wheel (`[robot.motor]`, module docs).
#[derive(Debug, Clone)]
pub struct PaperRobot {
    params: RobotParameters,
    linear: Linear,
    x: f64,
    y: f64,
    /// The voltages the drivers applied over the last step (the inputs without a motor).
    applied: [f64; 2],
}

impl PaperRobot {
    /// A robot with these parameters in this initial state; checks both. The motor's
    /// armature currents start at 0.
    pub fn new(params: RobotParameters, initial: InitialState) -> Result<Self, PlantError> {
        params.validate()?;
        initial.validate()?;
        let linear = match &params.motor {
            Some(m) if m.inductance > 0.0 => {
                let (a, b) = state_space_with_currents(&params, m);
                let mut state = SVector::<f64, 5>::zeros();
                state[0] = initial.v;
                state[1] = initial.theta;
                state[2] = initial.omega;
                Linear::Electric {
                    a,
                    b,
                    state,
                    cache: None,
                }
            }
            motor => {
                let driven = motor.as_ref().map_or(params, |m| m.driven(&params));
                let (a, b) = state_space(&driven);
                Linear::Rigid {
                    a,
                    b,
                    state: Vector3::new(initial.v, initial.theta, initial.omega),
                    cache: None,
                }
            }
        };
        Ok(PaperRobot {
            params,
            linear,
            x: initial.x,
            y: initial.y,
            applied: [0.0; 2],
        })
    }

    /// The parameters in use.
    pub fn params(&self) -> &RobotParameters {
        &self.params
    }

    /// [v, θ, ω] now.
    fn rigid_state(&self) -> [f64; 3] {
        match &self.linear {
            Linear::Rigid { state, .. } => [state[0], state[1], state[2]],
            Linear::Electric { state, .. } => [state[0], state[1], state[2]],
        }
    }

    /// Wheel speeds [φ̇_r, φ̇_l] = [(v + l ω)/r, (v − l ω)/r], rad/s (rolling without slip).
    pub fn wheel_speeds(&self) -> [f64; 2] {
        let [v, _, omega] = self.rigid_state();
        let p = &self.params;
        [(v + p.l * omega) / p.r, (v - p.l * omega) / p.r]
    }

    /// Armature currents [i_r, i_l] of the motors now, A: the states of a motor with
    /// inductance, (V − k_t G φ̇)/R over the last step of one without; `None` without motors.
    pub fn motor_currents(&self) -> Option<[f64; 2]> {
        let m = self.params.motor.as_ref()?;
        Some(match &self.linear {
            Linear::Electric { state, .. } => [state[3], state[4]],
            Linear::Rigid { .. } => {
                let w = self.wheel_speeds();
                [
                    m.current(self.applied[0], w[0]),
                    m.current(self.applied[1], w[1]),
                ]
            }
        })
    }

    /// The wheel inputs applied over the last step [u_r, u_l]: the drivers' voltages with
    /// motors (current limit, then supply; [`rapier_world::motor`]), the inputs without.
    pub fn applied_inputs(&self) -> [f64; 2] {
        self.applied
    }
}

impl Plant for PaperRobot {
    fn outputs(&self) -> PlantOutputs {
        let [v, theta, omega] = self.rigid_state();
        PlantOutputs {
            v,
            theta,
            omega,
            x: self.x,
            y: self.y,
        }
    }

    fn advance(&mut self, u_r: f64, u_l: f64, h: f64) -> Result<(), PlantError> {
        check_inputs_and_step_size(u_r, u_l, h)?;
        let applied = match &self.params.motor {
            None => [u_r, u_l],
            Some(m) => {
                let w = self.wheel_speeds();
                [m.applied_voltage(u_r, w[0]), m.applied_voltage(u_l, w[1])]
            }
        };
        let u = Vector2::new(applied[0], applied[1]);
        let (dx, dy) = match &mut self.linear {
            Linear::Rigid { a, b, state, cache } => {
                step(cache, |tau| transition3(a, b, tau), state, &u, h)
            }
            Linear::Electric { a, b, state, cache } => {
                step(cache, |tau| transition5(a, b, tau), state, &u, h)
            }
        };
        self.x += dx;
        self.y += dy;
        self.applied = applied;
        Ok(())
    }

    fn input_limit(&self) -> Option<f64> {
        self.params.motor.map(|m| m.v_max)
    }
}
